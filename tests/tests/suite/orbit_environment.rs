//! The orbit environment (docs/model-format.md, "Orbit environment") against
//! theory, through the tape interpreter (what `eomgen simulate` runs) and the
//! independent reference of tests/src:
//!
//! - the gravity-gradient torque on one body against `3 mu/|r|^5 r x I r` on
//!   random states, and on trees against a sum over the bodies of their
//!   torques times their angular velocities (virtual power, from the
//!   reference's poses only); every output against the reference on random
//!   orbiting trees and on the bundled orbit models;
//! - a Kepler orbit closes after one period to 1e-9 relative (tolerance 1e-12);
//! - small pitch librations in a circular orbit at `n sqrt(3 (Ix - Iz)/Iy)`, to 0.5 %;
//! - the J2 secular regression of the node `-3/2 n J2 (R/a)^2 cos i`, to 2 % over a day;
//! - energy within 1e-9 over ten orbits (with J2 and the gradient).

use crate::common;

use eomgen::derive::derive;
use eomgen::interp::Interpreted;
use eomgen::model::{BodySpec, CentralGravity, InitialSpec, J2, JointSpec, Model, ParamRef};
use eomgen_runtime::orbit::{Elements, attitude_relative_to_lvlh, elements_to_rv, period, rv_to_elements};
use eomgen_runtime::rotation::quat_to_dcm;
use eomgen_runtime::simulate::{Integrator, SimulationOptions, Trajectory, simulate};
use eomgen_tests::compare::{assert_close, max_abs, relative_error};
use eomgen_tests::random::{random_floating_model, random_state, rng};
use eomgen_tests::spatial::{Mat3, Vec3};
use eomgen_tests::{dynamics, kinematics};
use nalgebra::DVector;
use rand::Rng;

const MU: f64 = 3.986004418e14;
const EARTH_J2: J2 = J2 { coefficient: 1.08262668e-3, radius: 6378137.0 };

/// One free rigid body (CoM at the joint's origin) in a central field,
/// started on the orbit of `el`, Earth-pointing plus `pitch` about LVLH y.
fn rigid_satellite(inertia: [f64; 3], j2: Option<J2>, el: &Elements, pitch: f64) -> Model {
    let (s, c) = (0.5 * pitch).sin_cos();
    let mut init = InitialSpec::new("base");
    let (r, v) = elements_to_rv(MU, el);
    init = init.position(r).velocity(v);
    let mut m = Model::builder()
        .name("sat")
        .central_gravity(CentralGravity { mu: MU, j2, gradient: true })
        .body(BodySpec::new("bus", 100.0).inertia_principal(inertia))
        .joint(JointSpec::free("base", "world", "bus"))
        .initial(init)
        .build()
        .unwrap_or_else(|e| panic!("{e}"));
    // Attitude relative to LVLH, through the model file's keys' own resolution
    // (covered in codegen's tests): here by hand from the LVLH frame.
    let lvlh = eomgen_runtime::orbit::lvlh_frame(&r, &v);
    let r_ib = eomgen_runtime::rotation::mat3_mul(&lvlh, &quat_to_dcm(&[0.0, s, 0.0, c]));
    let q = eomgen_runtime::rotation::dcm_to_quat(&r_ib);
    let w_lvlh = eomgen_runtime::orbit::lvlh_angular_velocity(&r, &v);
    // Body rate = R_{B,LVLH} w_LVLH (at rest relative to LVLH).
    let r_bl = eomgen_runtime::rotation::mat3_transpose(&quat_to_dcm(&[0.0, s, 0.0, c]));
    let w = eomgen_runtime::rotation::mat3_vec(&r_bl, &w_lvlh);
    m.initial[0].q[3..7].copy_from_slice(&q);
    m.initial[0].v[3..6].copy_from_slice(&w);
    m
}

fn run(model: &Model, duration: f64, tol: f64, dt: f64) -> Trajectory {
    let mut sys = Interpreted::new(model);
    let (q, v) = model.initial_state();
    let x0: Vec<f64> = q.into_iter().chain(v).collect();
    let options = SimulationOptions::new(duration, Integrator::adaptive(tol))
        .with_output_interval(dt)
        .with_interpolated_output(true)
        .with_max_steps(2_000_000);
    simulate(&mut sys, &x0, |_, _, u: &mut [f64]| u.fill(0.0), &options).unwrap_or_else(|e| panic!("{e}"))
}

fn rv(traj: &Trajectory, i: usize) -> ([f64; 3], [f64; 3]) {
    let (q, v) = (traj.q(i), traj.v(i));
    ([q[0], q[1], q[2]], [v[0], v[1], v[2]])
}

#[test]
fn gradient_torque_on_one_body_is_the_formula() {
    let el = Elements { a: 7.0e6, ..Elements::default() };
    let mut model = rigid_satellite([20.0, 30.0, 45.0], Some(EARTH_J2), &el, 0.0);
    model.bodies[0].inertia = eomgen::model::Inertia::full(20.0, 30.0, 45.0, 1.5, -2.0, 0.7);
    let d = derive(&model);
    let mut r = rng(14);
    for _ in 0..50 {
        let (q, _) = random_state(&model, &mut r);
        let v = vec![0.0; 6];
        let h = common::eval(&d, &d.bias, q.as_slice(), &v, &[], &[]);
        let pos = Vec3::new(q[0], q[1], q[2]);
        let rot = eomgen_tests::spatial::quaternion_matrix(&q.as_slice()[3..7]);
        let r_b = rot.transpose() * pos;
        let i = Mat3::from(model.bodies[0].inertia.matrix());
        let torque = 3.0 * MU / pos.norm().powi(5) * r_b.cross(&(i * r_b));
        // h = -Q: the field's torque, body axes, is -h[3..6].
        assert_close("gradient torque", &[-h[3], -h[4], -h[5]], torque.as_slice(), 1e-10);
        assert!(torque.norm() > 1e-6, "a torque that matters: {torque}");
        // The force: point mass plus J2 (the reference's closed form).
        let c = model.central_gravity.expect("central");
        let f = 100.0 * eomgen_tests::gravity::acceleration(&c, &pos);
        assert_close("central force", &[-h[0], -h[1], -h[2]], f.as_slice(), 1e-12);
    }
}

/// `vee((R(+e) - R(-e)) R^T / 2e)`: a body's inertial angular velocity along `dv`.
fn angular_velocity(model: &Model, q: &DVector<f64>, dv: &DVector<f64>, body: usize) -> Vec3 {
    let e = 1e-6;
    let zero = DVector::zeros(dv.len());
    let (qp, _) = eomgen_tests::compare::advance(model, q, dv, &zero, e);
    let (qm, _) = eomgen_tests::compare::advance(model, q, dv, &zero, -e);
    let rot = |q: &DVector<f64>| kinematics::body_poses(model, q.as_slice())[body].rotation;
    let w = (rot(&qp) - rot(&qm)) * rot(q).transpose() / (2.0 * e);
    Vec3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]) * 0.5
}

/// A random floating tree in orbit (the random state puts its root 6600 to
/// 8000 km from the centre).
fn orbiting_tree(seed: u64, gradient: bool) -> Model {
    let mut m = random_floating_model(seed);
    m.central_gravity = Some(CentralGravity { mu: MU, j2: Some(EARTH_J2), gradient });
    m
}

#[test]
fn gradient_torques_on_a_tree_are_the_sum_over_its_bodies() {
    for seed in 300..306 {
        let (with, without) = (orbiting_tree(seed, true), orbiting_tree(seed, false));
        let (d_with, d_without) = (derive(&with), derive(&without));
        let mut r = rng(seed);
        for _ in 0..5 {
            let (q, _) = random_state(&with, &mut r);
            let nv = d_with.bias.len();
            let v = vec![0.0; nv];
            let h_with = common::eval(&d_with, &d_with.bias, q.as_slice(), &v, &[], &[]);
            let h_without = common::eval(&d_without, &d_without.bias, q.as_slice(), &v, &[], &[]);
            let poses = kinematics::body_poses(&with, q.as_slice());
            let dv = DVector::from_fn(nv, |_, _| r.random_range(-1.0..1.0));
            // Virtual power of the torques: sum_b tau_b . omega_b(dv) = -(h_with - h_without) . dv
            let mut power = 0.0;
            for (b, body) in with.bodies.iter().enumerate() {
                let rc = poses[b].point(&Vec3::from(body.com));
                let i = poses[b].rotation * Mat3::from(body.inertia.matrix()) * poses[b].rotation.transpose();
                let tau = eomgen_tests::gravity::gradient_torque(MU, &rc, &i);
                power += tau.dot(&angular_velocity(&with, &q, &dv, b));
            }
            let ours: f64 = -(0..nv).map(|k| (h_with[k] - h_without[k]) * dv[k]).sum::<f64>();
            let scale = power.abs().max(1e-9);
            assert!((ours - power).abs() < 1e-5 * scale, "seed {seed}: {ours} vs {power}");
        }
    }
}

#[test]
fn orbiting_trees_and_bundled_orbit_models_match_the_reference() {
    for seed in 310..320 {
        common::check_model(&derive(&orbiting_tree(seed, seed % 2 == 0)), seed, 10);
    }
    for name in ["gravity_gradient_boom", "satellite_three_link_arm_leo"] {
        let path = format!("{}/../models/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let model = eomgen::model::load_file(&path).unwrap_or_else(|e| panic!("{e}"));
        common::check_model(&derive(&model), 320, 50);
        // The reference's own ABA and CRBA agree too.
        let (q, v) = model.initial_state();
        let u = vec![0.0; model.nu()];
        let a = dynamics::forward_dynamics_aba(&model, &q, &v, &u);
        let b = dynamics::forward_dynamics_crba(&model, &q, &v, &u).expect("positive-definite M");
        assert!(relative_error(a.as_slice(), b.as_slice()) < 1e-10, "{name}");
    }
}

#[test]
fn a_kepler_orbit_closes_after_one_period() {
    let el = Elements { a: 7.2e6, e: 0.1, i: 0.7, raan: 0.3, argp: 1.1, nu: 0.4 };
    let model = rigid_satellite([20.0, 30.0, 45.0], None, &el, 0.0);
    let t = period(MU, el.a);
    let traj = run(&model, t, 1e-12, t / 4.0);
    let (r0, _) = rv(&traj, 0);
    let (r1, _) = rv(&traj, traj.len() - 1);
    let miss = Vec3::from(r1) - Vec3::from(r0);
    assert!(miss.norm() < 1e-9 * Vec3::from(r0).norm(), "missed by {} m", miss.norm());
    // Not trivially: a quarter period in, it is far away.
    let (rq, _) = rv(&traj, 1);
    assert!((Vec3::from(rq) - Vec3::from(r0)).norm() > 1e6);
}

/// Times where `x` crosses zero upwards, linearly interpolated.
fn upward_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    (1..x.len()).filter(|&k| x[k - 1] < 0.0 && x[k] >= 0.0).map(|k| t[k - 1] + (t[k] - t[k - 1]) * -x[k - 1] / (x[k] - x[k - 1])).collect()
}

#[test]
fn small_pitch_librations_have_the_theoretical_period() {
    let (ix, iy, iz) = (250.0, 300.0, 100.0);
    let el = Elements { a: 7.0e6, ..Elements::default() };
    let model = rigid_satellite([ix, iy, iz], None, &el, 0.01);
    let n = (MU / el.a.powi(3)).sqrt();
    let expected = 2.0 * std::f64::consts::PI / (n * (3.0 * (ix - iz) / iy).sqrt());
    let traj = run(&model, 3.2 * expected, 1e-11, 5.0);
    let mut pitch = Vec::with_capacity(traj.len());
    for i in 0..traj.len() {
        let (r, v) = rv(&traj, i);
        let q = traj.q(i);
        let e = attitude_relative_to_lvlh(&r, &v, &quat_to_dcm(&[q[3], q[4], q[5], q[6]]));
        assert!(e.roll.abs() < 1e-6 && e.yaw.abs() < 1e-6, "pure pitch: {e:?}");
        pitch.push(e.pitch);
    }
    assert!(pitch.iter().all(|p| p.is_finite()), "finite pitch");
    let amplitude = max_abs(&pitch);
    assert!((amplitude - 0.01).abs() < 1e-4, "amplitude {amplitude}");
    let up = upward_crossings(&traj.times, &pitch);
    assert!(up.len() >= 3, "{up:?}");
    let measured = (up[up.len() - 1] - up[0]) / (up.len() - 1) as f64;
    assert!((measured / expected - 1.0).abs() < 0.005, "period {measured} s, theory {expected} s");
}

#[test]
fn j2_turns_the_node_at_the_secular_rate() {
    let el = Elements { a: 7.0e6, e: 0.001, i: 0.9, raan: 0.5, argp: 0.0, nu: 0.0 };
    let model = rigid_satellite([20.0, 30.0, 45.0], Some(EARTH_J2), &el, 0.0);
    let day = 86400.0;
    let traj = run(&model, day, 1e-10, 20.0);
    // Least-squares slope of the osculating node: the short-period terms average out.
    let (mut st, mut so, mut stt, mut sto) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..traj.len() {
        let (r, v) = rv(&traj, i);
        let (t, o) = (traj.times[i], rv_to_elements(MU, &r, &v).raan);
        st += t;
        so += o;
        stt += t * t;
        sto += t * o;
    }
    let n_s = traj.len() as f64;
    let slope = (n_s * sto - st * so) / (n_s * stt - st * st);
    let n = (MU / el.a.powi(3)).sqrt();
    let theory = -1.5 * n * EARTH_J2.coefficient * (EARTH_J2.radius / el.a).powi(2) * el.i.cos();
    assert!((slope / theory - 1.0).abs() < 0.02, "node rate {slope:e} rad/s, theory {theory:e}");
}

#[test]
fn energy_is_conserved_over_ten_orbits() {
    // A tumbling rigid body on an eccentric orbit, with J2 and the gradient.
    let el = Elements { a: 7.0e6, e: 0.05, i: 0.9, raan: 0.2, argp: 0.3, nu: 0.0 };
    let mut model = rigid_satellite([20.0, 30.0, 45.0], Some(EARTH_J2), &el, 0.3);
    model.initial[0].v[3..6].copy_from_slice(&[0.01, -0.02, 0.015]);
    let ten = 10.0 * period(MU, el.a);
    let s = run(&model, ten, 1e-12, ten / 100.0).summary();
    assert!(s.energy.max_rel < 1e-9, "energy drift {:e}", s.energy.max_rel);
    // The bundled boom satellite without its damper, two bodies.
    let boom = format!("{}/../models/gravity_gradient_boom.toml", env!("CARGO_MANIFEST_DIR"));
    let boom = eomgen::model::load_file(&boom).unwrap_or_else(|e| panic!("{e}"));
    let undamped = boom.with_param_values(&[(ParamRef::Damping(1), 0.0)]).expect("valid");
    let s = run(&undamped, ten, 1e-12, ten / 100.0).summary();
    assert!(s.energy.max_rel < 1e-9, "boom energy drift {:e}", s.energy.max_rel);
    // With J2 only the z component of the angular momentum stays.
    let hz = s.angular_momentum[2];
    assert!(hz.max_rel < 1e-9, "H.z drift {:e}", hz.max_rel);
}
