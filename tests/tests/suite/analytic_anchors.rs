//! Closed-form anchors through the whole pipeline: the model file, derived
//! and integrated by `eomgen simulate` (its library entry point
//! `simulate_file`, which writes the CSV a user gets), and the compiled
//! generated code of `eomgen-models` integrated by the runtime.
//!
//! - `axisymmetric_top`: torque-free axisymmetric body. Body rates
//!   `w1 + i w2 = (a + i b) e^{i Omega t}` with `Omega = (Ia - It) / It * w3`,
//!   `w3` constant; attitude `R(t) = Rot(H/|H|, |H| t / It) R0 Rot(z, -Omega t)`
//!   with the constant inertial angular momentum `H = R0 I w0`; position
//!   moves at the initial velocity.
//! - `bus_wheel`: a wheel on the bus's z axis through both centres of mass,
//!   zero total angular momentum, constant motor torque `tau`: the bus
//!   counter-rotates, `(Ib + Iw) wb + Iw wrel = 0`, with
//!   `wb(t) = wb0 - tau t / Ib` and bus yaw `wb0 t - tau t^2 / (2 Ib)`.

use std::path::PathBuf;

use eomgen::cli::simulate::{SimulateArgs, simulate_file};
use eomgen_models::{axisymmetric_top::AxisymmetricTop, bus_wheel::BusWheel};
use eomgen_runtime::simulate::{Integrator, SimulationOptions, Trajectory, simulate};
use eomgen_runtime::{Dynamics, DynamicsSystem};
use eomgen_tests::compare::assert_close;
use nalgebra::{Matrix3, Quaternion, Unit, UnitQuaternion, Vector3};

const DURATION: f64 = 10.0;
const TOL: f64 = 1e-9;

fn model_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models").join(format!("{name}.toml"))
}

/// `eomgen simulate MODEL --duration 10 --tol 1e-12 --dt 0.5 [--input ...]`.
fn simulate_cli(name: &str, inputs: &[&str]) -> Trajectory {
    let args = SimulateArgs {
        model: model_path(name),
        duration: DURATION,
        step: None,
        tol: Some(1e-12),
        method: None,
        output_interval: 0.5,
        output: Some(PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("anchor_{name}"))),
        inputs: inputs.iter().map(|s| s.to_string()).collect(),
        params: Vec::new(),
        plot: false,
        animate: false,
        max_steps: 1_000_000,
        min_step: None,
        quiet: true,
    };
    let outcome = simulate_file(&args).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(outcome.csv.exists(), "{name}: the CSV was written");
    outcome.trajectory
}

/// The compiled model from the file's initial state, same integrator settings.
fn simulate_compiled<M, const NQ: usize, const NV: usize, const NU: usize>(name: &str, model: M, u: [f64; NU]) -> Trajectory
where
    M: Dynamics<NQ, NV, NU>,
{
    let file = eomgen::model::load_file(model_path(name)).unwrap();
    let (q, v) = file.initial_state();
    let x0: Vec<f64> = q.into_iter().chain(v).collect();
    let options = SimulationOptions::new(DURATION, Integrator::adaptive(1e-12)).with_output_interval(0.5);
    simulate(&mut DynamicsSystem::new(model), &x0, |_, _, out: &mut [f64]| out.copy_from_slice(&u), &options)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The scalar-last quaternion `[x, y, z, w]` at `q[at..at + 4]`.
fn quaternion(q: &[f64], at: usize) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[at + 3], q[at], q[at + 1], q[at + 2]))
}

/// The closed-form state `[position, quaternion, velocity, body rates]` of the top at `t`.
fn top_closed_form(t: f64) -> Vec<f64> {
    let (it, ia) = (3.0, 5.0);
    let w0 = Vector3::new(0.3, -0.1, 2.0);
    let axis = Unit::new_normalize(Vector3::new(1.0, 2.0, 2.0));
    let r0 = UnitQuaternion::from_axis_angle(&axis, 40f64.to_radians());
    let omega = (ia - it) / it * w0.z;
    let (s, c) = (omega * t).sin_cos();
    let w = [w0.x * c - w0.y * s, w0.x * s + w0.y * c, w0.z];
    let h = r0 * (Matrix3::from_diagonal(&Vector3::new(it, it, ia)) * w0);
    let precession = UnitQuaternion::from_axis_angle(&Unit::new_normalize(h), h.norm() * t / it);
    let spin = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -omega * t);
    let r = (precession * r0 * spin).into_inner();
    let velocity = [0.1, -0.05, 0.02];
    let mut x: Vec<f64> = velocity.iter().map(|v| v * t).collect();
    x.extend([r.i, r.j, r.k, r.w]);
    x.extend(velocity);
    x.extend(w);
    x
}

/// Every sample of `traj` against `closed_form`, with the quaternion sign fixed.
fn assert_matches(label: &str, traj: &Trajectory, quaternion_at: usize, closed_form: &dyn Fn(f64) -> Vec<f64>) {
    assert_eq!(traj.len(), 21, "{label}: samples every 0.5 s");
    for (i, &t) in traj.times.iter().enumerate() {
        let want = closed_form(t);
        let mut got = traj.state(i).to_vec();
        // q and -q are the same attitude: compare the one nearer the closed form.
        let dot: f64 = (0..4).map(|k| got[quaternion_at + k] * want[quaternion_at + k]).sum();
        if dot < 0.0 {
            got[quaternion_at..quaternion_at + 4].iter_mut().for_each(|x| *x = -*x);
        }
        assert_close(&format!("{label} at t = {t}"), &got, &want, TOL);
    }
}

#[test]
fn torque_free_top_precesses_as_the_closed_form_through_simulate() {
    let traj = simulate_cli("axisymmetric_top", &[]);
    assert_matches("simulate", &traj, 3, &top_closed_form);
    // It moved: the body rates turned by Omega t = 13 rad, the attitude far from R0.
    let end = traj.state(traj.len() - 1);
    assert!(quaternion(end, 3).angle_to(&quaternion(traj.state(0), 3)) > 0.5);
}

#[test]
fn torque_free_top_precesses_as_the_closed_form_in_compiled_code() {
    let traj = simulate_compiled("axisymmetric_top", AxisymmetricTop::new(), []);
    assert_matches("compiled", &traj, 3, &top_closed_form);
}

/// The planted bug: the closed form with the precession rate 1 % off fails.
#[test]
fn a_wrong_precession_rate_is_caught() {
    let traj = simulate_compiled("axisymmetric_top", AxisymmetricTop::new(), []);
    let result = std::panic::catch_unwind(|| assert_matches("compiled", &traj, 3, &|t| top_closed_form(1.01 * t)));
    assert!(result.is_err());
}

const TAU: f64 = 0.2;

/// Bus wheel: `[position 3, bus quaternion 4, wheel angle, velocity 3, bus rates 3, wheel rate]`.
fn bus_wheel_closed_form(t: f64) -> Vec<f64> {
    let (ib, iw) = (10.0, 0.05);
    let wb0 = -iw * 20.0 / (ib + iw);
    let wb = wb0 - TAU * t / ib;
    let yaw = wb0 * t - TAU * t * t / (2.0 * ib);
    // (Ib + Iw) wb + Iw wrel = 0 at all times (zero momentum, internal torque).
    let wrel = -(ib + iw) * wb / iw;
    let rel_angle = -(ib + iw) * yaw / iw;
    let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw).into_inner();
    vec![0.0, 0.0, 0.0, r.i, r.j, r.k, r.w, rel_angle, 0.0, 0.0, 0.0, 0.0, 0.0, wb, wrel]
}

fn assert_counter_rotates(label: &str, traj: &Trajectory) {
    assert_matches(label, traj, 3, &bus_wheel_closed_form);
    for i in 0..traj.len() {
        let (wb, wrel) = (traj.v(i)[5], traj.v(i)[6]);
        assert!(wb < 0.0 && wrel > 0.0, "{label}: the bus turns against the wheel ({wb}, {wrel})");
    }
}

#[test]
fn a_spinning_wheel_makes_the_bus_counter_rotate_through_simulate() {
    assert_counter_rotates("simulate", &simulate_cli("bus_wheel", &[&format!("spin.torque={TAU}")]));
}

#[test]
fn a_spinning_wheel_makes_the_bus_counter_rotate_in_compiled_code() {
    assert_counter_rotates("compiled", &simulate_compiled("bus_wheel", BusWheel::new(), [TAU]));
}
