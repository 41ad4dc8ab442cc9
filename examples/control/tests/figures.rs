//! The figures the control examples print, asserted.

use eomgen_control_examples::{arm, lqr, slew};
use eomgen_models::planar_2dof_manipulator::Planar2dofManipulator;
use eomgen_models::satellite_three_link_arm::SatelliteThreeLinkArm;
use eomgen_runtime::Dynamics;

#[test]
fn slew_settles_on_target_and_conserves_momentum() {
    let spec = slew::SlewSpec::default();
    let f = slew::run(&spec).expect("slew runs");
    assert!(
        f.final_pointing_error_deg < 0.01,
        "final error {} deg",
        f.final_pointing_error_deg
    );
    assert!(f.final_rate < 1e-5, "final rate {}", f.final_rate);
    // Second-order estimate 4 / (zeta wn) = 22 s for the 2 % band.
    assert!(
        f.settling_time > 10.0 && f.settling_time < 40.0,
        "settling time {}",
        f.settling_time
    );
    // The wheels absorbed the slew momentum: they left their 10 rad/s bias.
    assert!(
        f.peak_wheel_speed > 15.0 && f.peak_wheel_speed < 200.0,
        "peak wheel speed {}",
        f.peak_wheel_speed
    );
    assert!(
        f.momentum_drift_rel < 1e-8,
        "angular momentum drift {}",
        f.momentum_drift_rel
    );
    assert!(
        f.linear_momentum_max < 1e-9,
        "linear momentum {}",
        f.linear_momentum_max
    );
}

#[test]
fn slew_wheel_axes_come_from_the_mass_matrix() {
    let mut q = [0.0; 10];
    q[6] = 1.0;
    let axes = slew::wheel_axes(
        &eomgen_models::satellite_three_wheels::SatelliteThreeWheels::new(),
        &q,
    );
    assert!(
        (axes - nalgebra::Matrix3::identity()).amax() < 1e-12,
        "{axes}"
    );
}

#[test]
fn computed_torque_commands_the_arm_acceleration_exactly() {
    // At an arbitrary moving state, the torque of the reduced law gives the
    // commanded arm acceleration through the full generated forward dynamics.
    let model = SatelliteThreeLinkArm::new();
    let c = arm::ComputedTorque {
        model,
        reference: arm::default_reference(),
        kp: 16.0,
        kd: 8.0,
    };
    let quat = eomgen_runtime::rotation::quat_normalize(&[0.1, -0.06, 0.02, 1.0]);
    let q = [
        0.1, -0.2, 0.3, quat[0], quat[1], quat[2], quat[3], 0.4, -0.5, 0.9,
    ];
    let v = [0.01, 0.02, -0.03, 0.02, -0.01, 0.015, 0.3, -0.2, 0.4];
    let norm_q = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
    assert!((norm_q - 1.0).abs() < 1e-12);
    let t = 1.3;
    let x: Vec<f64> = q.iter().chain(&v).copied().collect();
    let mut u = [0.0; 3];
    c.control(t, &x, &mut u);
    let vdot = model.forward_dynamics(&q, &v, &u);
    let (qd, qd_dot, qd_ddot) = c.reference.at(t);
    for i in 0..3 {
        let command = qd_ddot[i] + c.kd * (qd_dot[i] - v[6 + i]) + c.kp * (qd[i] - q[7 + i]);
        assert!(
            (vdot[6 + i] - command).abs() < 1e-9 * (1.0 + command.abs()),
            "joint {i}: {} vs {command}",
            vdot[6 + i]
        );
    }
}

#[test]
fn arm_tracks_while_the_bus_reacts_and_momentum_stays_zero() {
    let f = arm::run(arm::default_reference(), [0.1, -0.2, 0.5], 4.0, 20.0, 5.0)
        .expect("tracking runs");
    assert!(f.initial_error > 0.05);
    assert!(
        f.tracking_error_after_transient < 1e-3,
        "tracking error {}",
        f.tracking_error_after_transient
    );
    assert!(
        f.final_tracking_error < 1e-6,
        "final tracking error {}",
        f.final_tracking_error
    );
    // The free bus moves in reaction, by a fraction of a degree to degrees.
    assert!(
        f.bus_attitude_disturbance_deg > 0.05 && f.bus_attitude_disturbance_deg < 20.0,
        "{}",
        f.bus_attitude_disturbance_deg
    );
    assert!(
        f.arm_momentum_scale > 0.1,
        "arm momentum scale {}",
        f.arm_momentum_scale
    );
    assert!(
        f.angular_momentum_max < 1e-9 * f.arm_momentum_scale,
        "|H| {}",
        f.angular_momentum_max
    );
    assert!(
        f.linear_momentum_max < 1e-9,
        "|p| {}",
        f.linear_momentum_max
    );
}

#[test]
fn upright_is_an_unstable_equilibrium_with_the_links_up() {
    let m = Planar2dofManipulator::new();
    assert!(eomgen_control_examples::norm(&m.bias(&lqr::UPRIGHT, &[0.0; 2])) < 1e-12);
    let v_up = m.potential_energy(&lqr::UPRIGHT);
    for dq in [[0.1, 0.0], [-0.1, 0.0], [0.0, 0.1], [0.0, -0.1]] {
        let q = [lqr::UPRIGHT[0] + dq[0], lqr::UPRIGHT[1] + dq[1]];
        assert!(m.potential_energy(&q) < v_up, "V is not maximal at upright");
    }
}

#[test]
fn symbolic_linearization_matches_finite_differences_of_generated_code() {
    let m = Planar2dofManipulator::new();
    let (q, v, u) = ([lqr::UPRIGHT[0] + 0.2, -0.3], [0.4, -0.1], [0.5, -0.2]);
    let (a, b) = lqr::linearize(&q, &v, &u);
    let f = |q: [f64; 2], v: [f64; 2], u: [f64; 2]| {
        let vd = m.forward_dynamics(&q, &v, &u);
        [v[0], v[1], vd[0], vd[1]]
    };
    let h = 1e-6;
    for c in 0..4 {
        let (mut xp, mut xm) = ([q[0], q[1], v[0], v[1]], [q[0], q[1], v[0], v[1]]);
        xp[c] += h;
        xm[c] -= h;
        let fp = f([xp[0], xp[1]], [xp[2], xp[3]], u);
        let fm = f([xm[0], xm[1]], [xm[2], xm[3]], u);
        for r in 0..4 {
            let fd = (fp[r] - fm[r]) / (2.0 * h);
            assert!(
                (a[(r, c)] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                "A[{r}][{c}] = {} vs {fd}",
                a[(r, c)]
            );
        }
    }
    for c in 0..2 {
        let (mut up, mut um) = (u, u);
        up[c] += h;
        um[c] -= h;
        let (fp, fm) = (f(q, v, up), f(q, v, um));
        for r in 0..4 {
            let fd = (fp[r] - fm[r]) / (2.0 * h);
            assert!(
                (b[(r, c)] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                "B[{r}][{c}] = {} vs {fd}",
                b[(r, c)]
            );
        }
    }
}

#[test]
fn lqr_recovers_from_a_five_degree_disturbance() {
    let f = lqr::run([100.0, 100.0, 1.0, 1.0], 1.0, 5.0, 10.0, 5.0).expect("LQR runs");
    assert!(
        f.open_loop_max_real > 0.5,
        "upright should be unstable: {}",
        f.open_loop_max_real
    );
    assert!(
        f.care.relative_residual < 1e-10,
        "CARE residual {}",
        f.care.relative_residual
    );
    assert!(
        f.care.p.clone().cholesky().is_some(),
        "P not positive definite"
    );
    assert!(
        f.closed_loop.iter().all(|(re, _)| *re < 0.0),
        "{:?}",
        f.closed_loop
    );
    assert!(
        f.max_shoulder_excursion_deg > 4.999 && f.max_shoulder_excursion_deg < 10.0,
        "{}",
        f.max_shoulder_excursion_deg
    );
    assert!(
        f.error_after_check_time < 1e-3,
        "error after 5 s: {}",
        f.error_after_check_time
    );
    assert!(f.final_error < 1e-6, "final error {}", f.final_error);
}

#[test]
fn rk4_step_jacobians_from_the_generated_linearize_match_finite_differences() {
    use eomgen_control_examples::ilqr::{Input, NU, NX, State, step, step_jacobians};
    let model = Planar2dofManipulator::new();
    let (x, u) = (State::new(0.3, -1.1, 0.7, -0.4), Input::new(2.0, -1.5));
    let h = 0.02;
    let (fx, fu) = step_jacobians(&model, &x, &u, h);
    let eps = 1e-6;
    for c in 0..NX + NU {
        let (mut xp, mut xm, mut up, mut um) = (x, x, u, u);
        if c < NX {
            xp[c] += eps;
            xm[c] -= eps;
        } else {
            up[c - NX] += eps;
            um[c - NX] -= eps;
        }
        let column = (step(&model, &xp, &up, h) - step(&model, &xm, &um, h)) / (2.0 * eps);
        for r in 0..NX {
            let exact = if c < NX { fx[(r, c)] } else { fu[(r, c - NX)] };
            // Central differences: error ~ eps^2 f''' and ~ 1e-16 / eps rounding.
            assert!(
                (exact - column[r]).abs() <= 1e-7 * (1.0 + exact.abs()),
                "d step_{r} / d {c}: {exact} vs {}",
                column[r]
            );
        }
    }
}

#[test]
fn ilqr_swings_the_arm_up_with_decreasing_cost() {
    use eomgen_control_examples::ilqr::{HANGING, Problem, State, UPRIGHT, run, track};
    let p = Problem::default();
    let f = run(&p).expect("iLQR runs");
    assert!(
        f.costs.windows(2).all(|w| w[1] < w[0]),
        "cost must fall at every accepted iteration: {:?}",
        f.costs
    );
    assert!(
        f.costs[f.costs.len() - 1] < 1e-4 * f.costs[0],
        "costs {:?}",
        f.costs
    );
    assert!(f.final_error < 1e-3, "final state error {}", f.final_error);
    assert!(
        f.peak_torque > 1.0 && f.peak_torque < 200.0,
        "peak torque {}",
        f.peak_torque
    );
    // The policy (torques plus the last backward pass's feedback) also swings
    // the arm up under a 10x finer integration and from a start 2° off: the
    // solution is the arm's, not the coarse RK4 grid's or the exact start's.
    for start in [HANGING, [HANGING[0] + 2f64.to_radians(), 0.0, 0.0, 0.0]] {
        let end = track(&p, &f, &State::from(start), 10);
        let miss = eomgen_runtime::linalg::max_abs((0..4).map(|i| end[i] - UPRIGHT[i]));
        assert!(
            miss < 1e-3,
            "from {start:?} the tracked swing-up ends {miss} from upright"
        );
    }
}
