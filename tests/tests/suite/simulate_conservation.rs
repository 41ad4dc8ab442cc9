//! The bundled satellite with three spinning momentum wheels, torque-free
//! (no gravity, all inputs zero), simulated for 1000 s from its `[initial]`
//! state with DOP853 at tolerance 1e-12: energy and inertial angular momentum
//! stay within 1e-9 relative, quaternions within 1e-12 of unit norm. Once
//! through the tape interpreter on the model file (what `eomgen simulate`
//! runs), once through the compiled generated code of `eomgen-models`; the
//! two trajectories agree to 1e-9 per state component, relative to that
//! component's largest magnitude over the run.

use eomgen::interp::Interpreted;
use eomgen_models::satellite_three_wheels::SatelliteThreeWheels;
use eomgen_runtime::simulate::{Integrator, SimulationOptions, Trajectory, simulate};
use eomgen_runtime::{DynamicsSystem, System};
use eomgen_tests::compare::{assert_close, max_abs};

const DURATION: f64 = 1000.0;
const TOL: f64 = 1e-12;
const DRIFT_LIMIT: f64 = 1e-9;
const QUATERNION_LIMIT: f64 = 1e-12;
/// Interpreted and compiled trajectories, per component relative to its
/// magnitude. The two evaluate the same expressions in different orders, so
/// each call differs in the last bit, and 1000 s of this gyroscopic system
/// amplify that: 4e-14 measured with one ordering, 2.3e-11 (base.y) after the
/// root's articulated inertia was solved by blocks. The bound is DOP853's
/// own global accuracy here (DRIFT_LIMIT): a difference in the physics is
/// orders of magnitude larger.
const TRAJECTORY_TOL: f64 = 1e-9;

fn model() -> eomgen::model::Model {
    let path = format!("{}/../models/satellite_three_wheels.toml", env!("CARGO_MANIFEST_DIR"));
    eomgen::model::load_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn initial_state(model: &eomgen::model::Model) -> Vec<f64> {
    let (q, v) = model.initial_state();
    q.into_iter().chain(v).collect()
}

fn options() -> SimulationOptions {
    // Every 1 s from the dense output: the step count stays the integrator's own.
    SimulationOptions::new(DURATION, Integrator::adaptive(TOL))
        .with_output_interval(1.0)
        .with_interpolated_output(true)
}

fn run(sys: &mut dyn System, x0: &[f64]) -> Trajectory {
    assert_eq!(sys.nu(), 7, "three wheel torques, the thruster, three magnetorquer axes");
    simulate(sys, x0, |_, _, u: &mut [f64]| u.fill(0.0), &options()).unwrap_or_else(|e| panic!("{e}"))
}

/// The invariants of a torque-free run, and that it moved.
fn assert_conserved(label: &str, traj: &Trajectory) {
    let s = traj.summary();
    assert_eq!(traj.len(), 1001, "{label}: samples at 0, 1, ..., 1000 s");
    assert!((s.t_final - DURATION).abs() < 1e-12, "{label}: t_final {}", s.t_final);
    assert!(s.energy.initial > 1.0, "{label}: the wheels spin, energy {}", s.energy.initial);
    assert!(s.angular_momentum_norm.initial > 1.0, "{label}: |H0| {}", s.angular_momentum_norm.initial);
    assert!(s.energy.max_rel < DRIFT_LIMIT, "{label}: energy drift {:e}", s.energy.max_rel);
    for (axis, d) in ["x", "y", "z"].iter().zip(&s.angular_momentum) {
        assert!(d.max_rel < DRIFT_LIMIT, "{label}: H.{axis} drift / |H0| {:e}", d.max_rel);
    }
    assert!(s.angular_momentum_norm.max_rel < DRIFT_LIMIT, "{label}: |H| drift {:e}", s.angular_momentum_norm.max_rel);
    // The wheels sit off the system CoM, so p0 != 0 (the bus starts at rest in translation).
    assert!(s.linear_momentum_norm.initial > 1e-3, "{label}: |p0| {:e}", s.linear_momentum_norm.initial);
    assert!(s.linear_momentum_norm.max_rel < DRIFT_LIMIT, "{label}: |p| drift {:e}", s.linear_momentum_norm.max_rel);
    assert!(
        s.max_quaternion_norm_error <= QUATERNION_LIMIT,
        "{label}: quaternion norm error {:e}",
        s.max_quaternion_norm_error
    );
    // Visible motion: the bus turned by more than 10° and the wheels by many turns.
    let q_end = traj.q(traj.len() - 1);
    let qs = q_end[6].abs();
    let bus_angle = 2.0 * qs.min(1.0).acos();
    assert!(bus_angle > 10f64.to_radians(), "{label}: bus turned by {bus_angle} rad only");
    for (i, wheel) in ["wheel_x", "wheel_y", "wheel_z"].iter().enumerate() {
        assert!(q_end[7 + i].abs() > 1000.0, "{label}: {wheel} angle {}", q_end[7 + i]);
    }
    // Adaptive steps, not one per sample.
    assert!(s.stats.steps < 1000, "{label}: {} steps for 1001 samples", s.stats.steps);
}

#[test]
fn interpreted_satellite_conserves_energy_and_momentum_over_1000_s() {
    let model = model();
    let mut sys = Interpreted::new(&model);
    let traj = run(&mut sys, &initial_state(&model));
    assert_conserved("interpreted", &traj);
}

#[test]
fn compiled_satellite_conserves_energy_and_momentum_over_1000_s() {
    let model = model();
    let mut sys = DynamicsSystem::new(SatelliteThreeWheels::new());
    let traj = run(&mut sys, &initial_state(&model));
    assert_conserved("compiled", &traj);
}

#[test]
fn interpreted_and_compiled_trajectories_agree() {
    let model = model();
    let x0 = initial_state(&model);
    let interpreted = run(&mut Interpreted::new(&model), &x0);
    let compiled = run(&mut DynamicsSystem::new(SatelliteThreeWheels::new()), &x0);
    assert_eq!(interpreted.names, compiled.names, "CSV columns");
    assert_eq!(interpreted.times, compiled.times);
    // Same expressions evaluated in a different order: rounding differences,
    // amplified by the step-size controller. Per state component, relative to
    // that component's own largest magnitude over the run (the bus rates are
    // 0.04 rad/s while the wheel angles pass 1000 rad), and the energies.
    // (See TRAJECTORY_TOL; an older bound, 1e-8 times max|x0| times the
    // duration, allowed 2e-4 absolute on rates of 0.04.)
    let names = interpreted.names.q.iter().chain(&interpreted.names.v);
    assert_eq!(names.clone().count(), x0.len());
    let magnitude = |i: usize| max_abs(&(0..compiled.len()).map(|k| compiled.state(k)[i]).collect::<Vec<_>>());
    for (i, name) in names.enumerate() {
        let a: Vec<f64> = (0..interpreted.len()).map(|k| interpreted.state(k)[i]).collect();
        let b: Vec<f64> = (0..compiled.len()).map(|k| compiled.state(k)[i]).collect();
        let scale = magnitude(i).max(1e-300);
        let scaled = |x: &[f64]| x.iter().map(|x| x / scale).collect::<Vec<f64>>();
        assert_close(&format!("{name} (relative to {scale:e})"), &scaled(&a), &scaled(&b), TRAJECTORY_TOL);
    }
    assert_close("energy", &interpreted.energy, &compiled.energy, 1e-12);
}
