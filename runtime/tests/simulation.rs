//! Physics invariants and driver behaviour on hand-written systems.

mod common;

use common::{Gyrostat, RigidBody};
use eomgen_runtime::integrate::AdaptiveMethod;
use eomgen_runtime::linalg::max_abs;
use eomgen_runtime::simulate::{
    ColumnNames, InputMode, Integrator, SimulationErrorKind, SimulationOptions, Trajectory,
    simulate, simulate_with_progress,
};
use eomgen_runtime::{Dynamics, DynamicsSystem, System};

fn no_input(_t: f64, _x: &[f64], u: &mut [f64]) {
    u.fill(0.0);
}

fn gyrostat_x0() -> Vec<f64> {
    let q0 = eomgen_runtime::rotation::quat_normalize(&[0.1, -0.2, 0.3, 0.9]);
    let mut x = q0.to_vec();
    x.extend([0.0, 0.5, -1.0]); // wheel angles
    x.extend([0.05, -0.03, 0.1, 50.0, -30.0, 20.0]);
    x
}

#[test]
fn gyrostat_conserves_energy_and_inertial_momentum_over_1000_s() {
    let mut sys = DynamicsSystem::new(Gyrostat::example());
    for (method, output) in [
        (AdaptiveMethod::Dop853, Some(1.0)),
        (AdaptiveMethod::Dopri5, Some(1.0)),
        (AdaptiveMethod::Dop853, None),
    ] {
        let mut options = SimulationOptions::new(
            1000.0,
            Integrator::Adaptive {
                method,
                rtol: 1e-12,
                atol: 1e-12,
            },
        );
        options.output_interval = output;
        let traj = simulate(&mut sys, &gyrostat_x0(), no_input, &options).unwrap();
        let s = traj.summary();
        println!("{method:?}, output every {output:?} s:\n{s}");
        if output.is_some() {
            assert_eq!(s.samples, 1001);
        } else {
            assert_eq!(s.samples as u64, s.stats.steps + 1);
        }
        assert_eq!(s.t_final, 1000.0);
        assert!(
            s.energy.max_rel < 1e-9,
            "energy drift {:e}",
            s.energy.max_rel
        );
        assert!(
            s.angular_momentum_norm.max_rel < 1e-9,
            "|H| drift {:e}",
            s.angular_momentum_norm.max_rel
        );
        for c in s.angular_momentum {
            assert!(c.max_rel < 1e-9, "H component drift {:e}", c.max_rel);
        }
        assert!(
            s.max_quaternion_norm_error < 1e-12,
            "{:e}",
            s.max_quaternion_norm_error
        );
        // The body rates really move (the test is not trivially static).
        let w_end = &traj.v(traj.len() - 1)[..3];
        assert!(
            (w_end[0] - 0.05).abs() + (w_end[1] + 0.03).abs() > 1e-3,
            "{w_end:?}"
        );
    }
}

/// Torque-free axisymmetric body (I1 = I2): ω1 = a cos λt, ω2 = a sin λt,
/// ω3 = const, λ = (I3 − I1)/I1 · ω3 (body-frame nutation).
#[test]
fn rk4_converges_at_order_four_on_axisymmetric_nutation() {
    let (i1, i3, a, w3) = (10.0, 15.0, 0.3, 1.0);
    let lambda = (i3 - i1) / i1 * w3;
    let t_end = 20.0;
    let x0 = [0.0, 0.0, 0.0, 1.0, a, 0.0, w3];
    let mut body = RigidBody::new([i1, i1, i3]);
    let reference = {
        let o = SimulationOptions::new(
            t_end,
            Integrator::Adaptive {
                method: AdaptiveMethod::Dop853,
                rtol: 1e-14,
                atol: 1e-14,
            },
        );
        simulate(&mut body, &x0, no_input, &o)
            .unwrap()
            .final_state()
            .to_vec()
    };
    let analytic = [a * (lambda * t_end).cos(), a * (lambda * t_end).sin(), w3];
    for i in 0..3 {
        assert!(
            (reference[4 + i] - analytic[i]).abs() < 1e-12,
            "reference vs analytic"
        );
    }
    let mut rate_errors = vec![];
    let mut state_errors = vec![];
    for step in [0.2, 0.1, 0.05] {
        let o = SimulationOptions::new(t_end, Integrator::Rk4 { step }).with_renormalization(false);
        let traj = simulate(&mut body, &x0, no_input, &o).unwrap();
        assert_eq!(traj.stats.steps, (t_end / step).round() as u64);
        let x = traj.final_state();
        rate_errors.push(max_abs((0..3).map(|i| x[4 + i] - analytic[i])));
        state_errors.push(max_abs(x.iter().zip(&reference).map(|(a, b)| a - b)));
    }
    println!("RK4 rate errors {rate_errors:?}, full-state errors {state_errors:?}");
    for e in [&rate_errors, &state_errors] {
        for w in e.windows(2) {
            let ratio = w[0] / w[1];
            assert!(
                (ratio - 16.0).abs() < 1.5,
                "error ratio {ratio} (errors {e:?})"
            );
        }
    }
}

#[test]
fn quaternion_renormalisation_keeps_unit_norm_and_drift_without_it_is_measured() {
    let mut body = RigidBody::new([2.0, 3.0, 4.0]);
    let x0 = [0.0, 0.0, 0.0, 1.0, 0.3, 1.0, -0.2];
    let rk4 = |renorm| {
        SimulationOptions::new(200.0, Integrator::Rk4 { step: 0.05 }).with_renormalization(renorm)
    };
    let with = simulate(&mut body, &x0, no_input, &rk4(true))
        .unwrap()
        .summary();
    let without = simulate(&mut body, &x0, no_input, &rk4(false))
        .unwrap()
        .summary();
    println!(
        "RK4 h = 0.05, 200 s: norm error with renormalisation {:e} (per-step correction {:e}), without {:e}",
        with.max_quaternion_norm_error,
        with.stats.max_quaternion_correction,
        without.max_quaternion_norm_error
    );
    assert!(with.max_quaternion_norm_error < 1e-14);
    assert!(with.stats.max_quaternion_correction > 0.0);
    assert!(without.max_quaternion_norm_error > 10.0 * with.stats.max_quaternion_correction);
    // Adaptive at 1e-12 without renormalisation drifts slowly; with it, stays at round-off.
    let ark = |renorm| {
        SimulationOptions::new(
            200.0,
            Integrator::Adaptive {
                method: AdaptiveMethod::Dop853,
                rtol: 1e-12,
                atol: 1e-12,
            },
        )
        .with_renormalization(renorm)
    };
    let with = simulate(&mut body, &x0, no_input, &ark(true))
        .unwrap()
        .summary();
    let without = simulate(&mut body, &x0, no_input, &ark(false))
        .unwrap()
        .summary();
    println!(
        "DOP853 1e-12, 200 s: norm error with {:e} (per-step correction {:e}), without {:e}",
        with.max_quaternion_norm_error,
        with.stats.max_quaternion_correction,
        without.max_quaternion_norm_error
    );
    assert!(with.max_quaternion_norm_error < 1e-14);
    assert!(without.max_quaternion_norm_error < 1e-9);
}

/// Motor torques are internal: inertial angular momentum stays constant while
/// the energy changes by the motor work ∫ Σ u_k Ω_k dt. Positive u spins the
/// wheel up (contract: positive u accelerates q positively) and the bus back.
#[test]
fn wheel_torques_conserve_momentum_and_do_work() {
    let mut sys = DynamicsSystem::new(Gyrostat::example());
    let mut x0 = vec![0.0, 0.0, 0.0, 1.0];
    x0.extend([0.0; 9]);
    let controller = |t: f64, _x: &[f64], u: &mut [f64]| {
        u[0] = 0.01 * t.sin();
        u[1] = -0.02;
        u[2] = 0.005 * (2.0 * t).cos();
    };
    let options =
        SimulationOptions::new(10.0, Integrator::adaptive(1e-12)).with_output_interval(0.001);
    let traj = simulate(&mut sys, &x0, controller, &options).unwrap();
    let s = traj.summary();
    let h_final = traj.angular_momentum.last().unwrap();
    assert!(
        h_final.iter().all(|h| h.abs() < 1e-12),
        "momentum from rest stays zero: {h_final:?}"
    );
    // Work of the motors, trapezoid rule on the recorded samples.
    let power = |i: usize| {
        (0..3)
            .map(|k| traj.input(i)[k] * traj.v(i)[3 + k])
            .sum::<f64>()
    };
    let work: f64 = (1..traj.len())
        .map(|i| 0.5 * (power(i - 1) + power(i)) * (traj.times[i] - traj.times[i - 1]))
        .sum();
    let de = traj.energy.last().unwrap() - traj.energy[0];
    assert!(de > 1e-4, "the motors did work: {de:e}");
    assert!((de - work).abs() < 1e-6 * de, "ΔE {de:e} vs work {work:e}");
    assert!(s.energy.max_rel > 0.0);

    // Sign: a positive torque on the x wheel from rest spins it positively and the bus negatively about x.
    let mut sys = DynamicsSystem::new(Gyrostat::example());
    let push = |_t: f64, _x: &[f64], u: &mut [f64]| u.copy_from_slice(&[0.1, 0.0, 0.0]);
    let traj = simulate(
        &mut sys,
        &x0,
        push,
        &SimulationOptions::new(1.0, Integrator::Rk4 { step: 0.01 }),
    )
    .unwrap();
    let v = traj.v(traj.len() - 1);
    assert!(
        v[3] > 0.0 && v[0] < 0.0,
        "wheel rate {} bus rate {}",
        v[3],
        v[0]
    );
}

#[test]
fn output_grid_sample_and_hold_and_progress() {
    let mut body = RigidBody::new([2.0, 3.0, 4.0]);
    let x0 = [0.0, 0.0, 0.0, 1.0, 0.3, 1.0, -0.2];
    // Output grid that does not divide t_end: last sample is t_end itself.
    let o = SimulationOptions::new(1.05, Integrator::Rk4 { step: 0.03 }).with_output_interval(0.1);
    let traj = simulate(&mut body, &x0, no_input, &o).unwrap();
    assert_eq!(traj.len(), 12);
    for (i, t) in traj.times.iter().enumerate().take(11) {
        assert!((t - 0.1 * i as f64).abs() < 1e-12, "{t}");
    }
    assert_eq!(*traj.times.last().unwrap(), 1.05);

    // Sample and hold: the controller runs at t0 and every 0.1 s only.
    let mut calls = 0;
    let controller = |t: f64, _x: &[f64], u: &mut [f64]| {
        calls += 1;
        u.copy_from_slice(&[t, 0.0, 0.0]);
    };
    let o = SimulationOptions::new(1.0, Integrator::adaptive(1e-9))
        .with_input_mode(InputMode::SampleAndHold { period: 0.1 });
    let traj = simulate(&mut body, &x0, controller, &o).unwrap();
    assert_eq!(calls, 11);
    for i in 0..traj.len() {
        let held_since = (traj.times[i] / 0.1 + 1e-9).floor() * 0.1;
        assert!(
            (traj.input(i)[0] - held_since).abs() < 1e-9,
            "t {} u {}",
            traj.times[i],
            traj.input(i)[0]
        );
    }

    // Progress reports and cancellation.
    let mut seen = vec![];
    let o = SimulationOptions::new(10.0, Integrator::Rk4 { step: 0.1 });
    let err = simulate_with_progress(&mut body, &x0, no_input, &o, &mut |p| {
        seen.push(p.fraction());
        p.steps < 5
    })
    .unwrap_err();
    assert_eq!(err.kind, SimulationErrorKind::Cancelled { t: 0.5 });
    assert_eq!(err.partial.len(), 6);
    assert_eq!(seen.len(), 5);
    assert!((seen[4] - 0.05).abs() < 1e-12);
}

#[test]
fn invalid_inputs_are_errors_not_panics() {
    let mut body = RigidBody::new([2.0, 3.0, 4.0]);
    let x0 = [0.0, 0.0, 0.0, 1.0, 0.3, 1.0, -0.2];
    let ok = SimulationOptions::new(1.0, Integrator::Rk4 { step: 0.1 });
    let invalid = |r: Result<Trajectory, _>| {
        matches!(
            r.map_err(|e: eomgen_runtime::simulate::SimulationError| e.kind),
            Err(SimulationErrorKind::InvalidInput(_))
        )
    };
    assert!(invalid(simulate(&mut body, &x0[..6], no_input, &ok)));
    assert!(invalid(simulate(&mut body, &[f64::NAN; 7], no_input, &ok)));
    assert!(invalid(simulate(
        &mut body,
        &x0,
        no_input,
        &SimulationOptions::new(-1.0, Integrator::Rk4 { step: 0.1 })
    )));
    assert!(invalid(simulate(
        &mut body,
        &x0,
        no_input,
        &SimulationOptions::new(1.0, Integrator::Rk4 { step: 0.0 })
    )));
    assert!(invalid(simulate(
        &mut body,
        &x0,
        no_input,
        &SimulationOptions::new(1.0, Integrator::adaptive(-1.0))
    )));
    assert!(invalid(simulate(
        &mut body,
        &x0,
        no_input,
        &ok.clone().with_output_interval(0.0)
    )));
    let mut bad_max_step = SimulationOptions::new(1.0, Integrator::adaptive(1e-8));
    bad_max_step.max_step = Some(-1.0);
    assert!(invalid(simulate(&mut body, &x0, no_input, &bad_max_step)));
    // max_step is honoured.
    bad_max_step.max_step = Some(0.01);
    let traj = simulate(&mut body, &x0, no_input, &bad_max_step).unwrap();
    assert!(
        traj.stats.steps >= 100
            && traj
                .times
                .windows(2)
                .all(|w| w[1] - w[0] <= 0.01 * (1.0 + 1e-12))
    );
    assert!(invalid(simulate(
        &mut body,
        &x0,
        no_input,
        &ok.clone()
            .with_input_mode(InputMode::SampleAndHold { period: f64::NAN })
    )));

    // A system that blows up: the error says so and keeps the samples.
    let blow_up = |_t: f64, _x: &[f64], u: &mut [f64]| u.fill(f64::INFINITY);
    let err = simulate(&mut body, &x0, blow_up, &ok).unwrap_err();
    assert!(
        matches!(err.kind, SimulationErrorKind::Integration(_)),
        "{err}"
    );
    assert_eq!(err.partial.len(), 1);

    // The adapter fills NaN instead of panicking on wrong slice lengths.
    let mut sys = DynamicsSystem::new(Gyrostat::example());
    let mut dx = [0.0; 13];
    sys.derivative(&[1.0; 12], &[0.0; 3], &mut dx);
    assert!(dx.iter().all(|v| v.is_nan()));
    assert!(sys.kinetic_energy(&[0.0; 3]).is_nan());
}

#[test]
fn adapter_matches_the_model_and_reports_names() {
    let model = Gyrostat::example();
    assert_eq!(eomgen_runtime::check_layout::<Gyrostat, 7, 6, 3>(), Ok(()));
    assert!(eomgen_runtime::check_layout_of(7, 6, &[4]).is_err());
    assert!(eomgen_runtime::check_layout_of(8, 6, &[0, 2]).is_err());
    assert!(eomgen_runtime::check_layout_of(8, 6, &[0, 4]).is_ok());
    assert!(eomgen_runtime::check_layout_of(7, 5, &[0]).is_err());
    let mut sys = DynamicsSystem::new(model.clone());
    assert_eq!((sys.nq(), sys.nv(), sys.nu(), sys.nx()), (7, 6, 3, 13));
    assert_eq!(sys.quaternions(), &[0]);
    assert_eq!(sys.name(), "gyrostat");
    assert_eq!(sys.v_name(3), Some("wheel_x.rate"));
    assert_eq!(sys.u_name(3), None);
    let x = gyrostat_x0();
    let (q, v): ([f64; 7], [f64; 6]) = (x[..7].try_into().unwrap(), x[7..].try_into().unwrap());
    let mut dx = [0.0; 13];
    sys.derivative(&x, &[0.1, 0.2, 0.3], &mut dx);
    assert_eq!(&dx[..7], &model.qdot(&q, &v));
    // Layout rule: wheel angle rates are the wheel rates; the quaternion follows eq. 3.42.
    assert_eq!(&dx[4..7], &v[3..]);
    let qd =
        eomgen_runtime::rotation::quat_derivative(&[q[0], q[1], q[2], q[3]], &[v[0], v[1], v[2]]);
    assert_eq!(&dx[..4], &qd);
    let vdot = model.forward_dynamics(&q, &v, &[0.1, 0.2, 0.3]);
    assert_eq!(&dx[7..], &vdot);
    // M v̇ + h = Q holds for the default Cholesky forward dynamics.
    let m = model.mass_matrix(&q);
    let (h, f) = (
        model.bias(&q, &v),
        model.generalized_forces(&q, &v, &[0.1, 0.2, 0.3]),
    );
    for i in 0..6 {
        let mv: f64 = (0..6).map(|j| m[i][j] * vdot[j]).sum();
        assert!((mv + h[i] - f[i]).abs() < 1e-12, "row {i}");
    }
    // Kinetic energy default ½ vᵀ M v equals the gyrostat's ½ ωᵀJω + Σ ½ Iw ((a·ω + Ω)² − (a·ω)²).
    let p = model.params();
    let w = [v[0], v[1], v[2]];
    let jw = eomgen_runtime::rotation::mat3_vec(&p.inertia, &w);
    let mut ke = 0.5 * eomgen_runtime::rotation::dot(&w, &jw);
    for k in 0..3 {
        let aw = eomgen_runtime::rotation::dot(&p.wheel_axes[k], &w);
        ke += 0.5 * p.wheel_inertia[k] * ((aw + v[3 + k]).powi(2) - aw * aw);
    }
    assert!((sys.kinetic_energy(&x) - ke).abs() < 1e-12 * ke);
    let names = ColumnNames::from_system(&sys);
    assert_eq!(names.q[3], "base.qs");
    assert_eq!(names.u[2], "wheel_s.torque");
    let body = RigidBody::new([1.0, 1.0, 1.0]);
    assert_eq!(ColumnNames::from_system(&body).v, ["v0", "v1", "v2"]);
}

#[test]
fn csv_round_trip() {
    let mut sys = DynamicsSystem::new(Gyrostat::example());
    let o = SimulationOptions::new(2.0, Integrator::Rk4 { step: 0.01 }).with_output_interval(0.5);
    let controller = |t: f64, _x: &[f64], u: &mut [f64]| u.copy_from_slice(&[0.01 * t, 0.0, -0.01]);
    let traj = simulate(&mut sys, &gyrostat_x0(), controller, &o).unwrap();
    let path = std::env::temp_dir().join(format!("eomgen-runtime-csv-{}.csv", std::process::id()));
    traj.write_csv(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).ok();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[..5],
        ["t", "base.qx", "base.qy", "base.qz", "base.qs"]
    );
    assert_eq!(header[8..11], ["base.wx", "base.wy", "base.wz"]);
    assert_eq!(
        header[14..17],
        ["wheel_x.torque", "wheel_y.torque", "wheel_s.torque"]
    );
    assert_eq!(
        header[17..],
        [
            "kinetic_energy",
            "potential_energy",
            "energy",
            "linear_momentum.x",
            "linear_momentum.y",
            "linear_momentum.z",
            "angular_momentum.x",
            "angular_momentum.y",
            "angular_momentum.z"
        ]
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 5);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), header.len());
        assert_eq!(row[0], traj.times[i]);
        assert_eq!(&row[1..14], traj.state(i));
        assert_eq!(&row[14..17], traj.input(i));
        assert_eq!(row[19], traj.energy[i]);
        assert_eq!(row[23..26], traj.angular_momentum[i]);
    }
    assert_eq!(rows[4][14], 0.02);
    // An inconsistent hand-made trajectory is an error, not a panic.
    let mut broken = traj.clone();
    broken.energy.pop();
    assert!(broken.write_csv_to(&mut Vec::new(), &traj.names).is_err());
    let _ = broken.summary();
    let _ = Trajectory::default().summary();
    // Mismatched names are an error.
    let bad = ColumnNames {
        q: vec!["a".into()],
        ..Default::default()
    };
    assert!(traj.write_csv_to(&mut Vec::new(), &bad).is_err());
}

/// Dzhanibekov tumbling (spin near the intermediate axis, flipping every few
/// seconds) is a harder case: fast, strongly nonlinear, 1000 s.
#[test]
fn intermediate_axis_tumbling_conserves_invariants_over_1000_s() {
    let mut body = RigidBody::new([1.0, 2.0, 3.0]);
    let x0 = [0.0, 0.0, 0.0, 1.0, 0.01, 2.0, 0.01];
    let o = SimulationOptions::new(1000.0, Integrator::adaptive(1e-12)).with_output_interval(0.5);
    let traj = simulate(&mut body, &x0, no_input, &o).unwrap();
    let s = traj.summary();
    println!("tumbling rigid body, DOP853 1e-12:\n{s}");
    let sign_changes = (1..traj.len())
        .filter(|&i| traj.v(i)[1].signum() != traj.v(i - 1)[1].signum())
        .count();
    assert!(
        sign_changes > 20,
        "the body tumbles: {sign_changes} flips of ω_y"
    );
    assert!(s.energy.max_rel < 1e-9, "{:e}", s.energy.max_rel);
    assert!(s.angular_momentum_norm.max_rel < 1e-9);
    assert!(
        s.angular_momentum.iter().all(|c| c.max_rel < 1e-9),
        "{:?}",
        s.angular_momentum
    );
    assert!(s.max_quaternion_norm_error < 1e-12);
}

/// Dense output: natural steps, samples from the continuous extension, close to
/// the step-onto-every-sample result and with the same conservation.
#[test]
fn interpolated_output_matches_stepping_onto_samples() {
    for method in [AdaptiveMethod::Dop853, AdaptiveMethod::Dopri5] {
        let mut sys = DynamicsSystem::new(Gyrostat::example());
        let base = SimulationOptions::new(
            200.0,
            Integrator::Adaptive {
                method,
                rtol: 1e-12,
                atol: 1e-12,
            },
        )
        .with_output_interval(0.05);
        let controller = |t: f64, _x: &[f64], u: &mut [f64]| {
            u.copy_from_slice(&[1e-3 * (0.1 * t).sin(), 0.0, 0.0])
        };
        let exact = simulate(&mut sys, &gyrostat_x0(), controller, &base).unwrap();
        let dense = simulate(
            &mut sys,
            &gyrostat_x0(),
            controller,
            &base.clone().with_interpolated_output(true),
        )
        .unwrap();
        assert_eq!(exact.times.len(), 4001);
        assert_eq!(dense.times.len(), exact.times.len());
        let mut worst: f64 = 0.0;
        for i in 0..exact.len() {
            assert!((exact.times[i] - dense.times[i]).abs() < 1e-12);
            for (a, b) in exact.state(i).iter().zip(dense.state(i)) {
                worst = worst.max((a - b).abs() / a.abs().max(1.0));
            }
            assert!((exact.input(i)[0] - dense.input(i)[0]).abs() < 1e-12);
        }
        let (se, sd) = (exact.summary(), dense.summary());
        println!(
            "{method:?}: stepping onto samples {} steps, dense output {} steps; max state difference {worst:e}; \
             dense: |H| drift {:e}, |q|-1 {:e}",
            se.stats.steps,
            sd.stats.steps,
            sd.angular_momentum_norm.max_rel,
            sd.max_quaternion_norm_error
        );
        assert!(
            sd.stats.steps * 5 < se.stats.steps,
            "{} vs {}",
            sd.stats.steps,
            se.stats.steps
        );
        assert!(worst < 1e-9, "{method:?}: {worst:e}");
        assert!(sd.angular_momentum_norm.max_rel < 1e-9);
        assert!(sd.max_quaternion_norm_error < 1e-15);
        assert_eq!(dense.times.last(), Some(&200.0));
    }
}

/// Output and sample grids whose points differ by rounding (3·0.1 ≠ 0.3,
/// 3·0.3 ≠ 0.9) must not produce sliver steps or step-size errors.
#[test]
fn nearly_coincident_grid_points_are_merged() {
    let mut body = RigidBody::new([2.0, 3.0, 4.0]);
    let x0 = [0.0, 0.0, 0.0, 1.0, 0.3, 1.0, -0.2];
    let hold = |t: f64, _x: &[f64], u: &mut [f64]| u.copy_from_slice(&[0.01 * t, 0.0, 0.0]);
    for integrator in [Integrator::adaptive(1e-10), Integrator::Rk4 { step: 0.01 }] {
        for interpolate in [false, true] {
            let o = SimulationOptions::new(0.9, integrator)
                .with_output_interval(0.1)
                .with_input_mode(InputMode::SampleAndHold { period: 0.3 })
                .with_interpolated_output(interpolate);
            let traj = simulate(&mut body, &x0, hold, &o)
                .unwrap_or_else(|e| panic!("{integrator:?}: {e}"));
            assert_eq!(traj.len(), 10, "{integrator:?} {:?}", traj.times);
            assert_eq!(*traj.times.last().unwrap(), 0.9);
            assert!(
                traj.times.windows(2).all(|w| w[1] - w[0] > 0.099),
                "{:?}",
                traj.times
            );
        }
    }
}

/// A model with no coordinates (only fixed joints) simulates without trouble.
#[test]
fn empty_system() {
    struct Empty;
    impl System for Empty {
        fn nq(&self) -> usize {
            0
        }
        fn nv(&self) -> usize {
            0
        }
        fn nu(&self) -> usize {
            0
        }
        fn quaternions(&self) -> &[usize] {
            &[]
        }
        fn derivative(&mut self, _x: &[f64], _u: &[f64], _dx: &mut [f64]) {}
        fn kinetic_energy(&mut self, _x: &[f64]) -> f64 {
            0.0
        }
        fn potential_energy(&mut self, _x: &[f64]) -> f64 {
            -1.0
        }
        fn linear_momentum(&mut self, _x: &[f64]) -> [f64; 3] {
            [0.0; 3]
        }
        fn angular_momentum(&mut self, _x: &[f64]) -> [f64; 3] {
            [0.0; 3]
        }
    }
    for integrator in [Integrator::adaptive(1e-9), Integrator::Rk4 { step: 0.1 }] {
        let traj = simulate(
            &mut Empty,
            &[],
            no_input,
            &SimulationOptions::new(1.0, integrator),
        )
        .unwrap();
        assert_eq!(*traj.times.last().unwrap(), 1.0);
        assert!(traj.final_state().is_empty());
        assert_eq!(traj.summary().energy.initial, -1.0);
        let mut csv = Vec::new();
        traj.write_csv_to(&mut csv, &traj.names).unwrap();
        assert!(
            String::from_utf8(csv)
                .unwrap()
                .starts_with("t,kinetic_energy,")
        );
    }
}

#[test]
fn a_run_stopped_by_its_limits_says_why_and_keeps_what_it_recorded() {
    let mut sys = DynamicsSystem::new(Gyrostat::example());
    let adaptive = Integrator::Adaptive { method: AdaptiveMethod::Dopri5, rtol: 1e-10, atol: 1e-10 };

    // The step limit: three accepted steps, each recorded after the initial sample.
    let mut o = SimulationOptions::new(100.0, adaptive);
    o.max_steps = 3;
    let err = simulate(&mut sys, &gyrostat_x0(), no_input, &o).unwrap_err();
    let SimulationErrorKind::MaxSteps { t, t_end, limit, h } = err.kind else { panic!("{:?}", err.kind) };
    assert_eq!((t_end, limit), (100.0, 3));
    assert!(t > 0.0 && t < 100.0 && h > 0.0, "t {t}, h {h}");
    assert_eq!(err.partial.len(), 4);
    assert_eq!(err.partial.stats.steps, 3);
    assert_eq!(err.partial.times.last().copied(), Some(t));
    assert!(err.to_string().contains("step limit of 3 steps"), "{err}");

    // A natural adaptive step below `min_step` (the tolerance asks for smaller ones).
    let mut o = SimulationOptions::new(100.0, adaptive);
    o.min_step = 50.0;
    let err = simulate(&mut sys, &gyrostat_x0(), no_input, &o).unwrap_err();
    let SimulationErrorKind::StepTooSmall { t, h, min_step } = err.kind else { panic!("{:?}", err.kind) };
    assert_eq!((t, min_step), (0.0, 50.0));
    assert!(h > 0.0 && h < 50.0, "h {h}");
    assert_eq!(err.partial.len(), 1, "only the initial sample");
    assert!(err.partial.stats.evaluations > 0);
}
