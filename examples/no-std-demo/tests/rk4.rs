//! `no_std_demo::rk4_step` against an independent value: the end state of the
//! same initial-value problem solved by the runtime's adaptive DOP853 at
//! tolerance 1e-13 (a different integrator, on the std build of the model).
//! Classical RK4 has a local error of order h^5, so halving the step divides
//! the error by about 32; a wrong stage weight or a missing stage drops the
//! order and fails this.

use eomgen_runtime::simulate::{Integrator, SimulationOptions, simulate};
use eomgen_runtime::{Dynamics, DynamicsSystem};
use eomgen_tests::compare::check_close;

/// The state after `h` from `(q, v)` with `u` held, by DOP853.
fn accurate<M, const NQ: usize, const NV: usize, const NU: usize>(model: M, q: &[f64; NQ], v: &[f64; NV], u: &[f64; NU], h: f64) -> Vec<f64>
where
    M: Dynamics<NQ, NV, NU>,
{
    let x0: Vec<f64> = q.iter().chain(v).copied().collect();
    let options = SimulationOptions::new(h, Integrator::adaptive(1e-13)).with_output_interval(h);
    let traj = simulate(&mut DynamicsSystem::new(model), &x0, |_, _, out: &mut [f64]| out.copy_from_slice(u), &options)
        .unwrap_or_else(|e| panic!("{e}"));
    traj.state(traj.len() - 1).to_vec()
}

/// Error of one `rk4_step` of size `h` against [`accurate`].
fn step_error<A, B, const NQ: usize, const NV: usize, const NU: usize>(
    no_std: &A,
    std_model: B,
    (q, v, u): ([f64; NQ], [f64; NV], [f64; NU]),
    h: f64,
) -> f64
where
    A: Dynamics<NQ, NV, NU>,
    B: Dynamics<NQ, NV, NU>,
{
    let (mut qs, mut vs) = (q, v);
    no_std_demo::rk4_step(no_std, &mut qs, &mut vs, &u, h);
    let ours: Vec<f64> = qs.iter().chain(&vs).copied().collect();
    check_close(&ours, &accurate(std_model, &q, &v, &u, h), f64::INFINITY).unwrap_or_else(|m| panic!("h = {h}: {m}"))
}

/// Errors at `h` and `h / 2`: small, not zero, and in the ratio of a local
/// error of order 5 (32; 20..45 allows for the next-order term).
fn assert_fourth_order(label: &str, e_h: f64, e_half: f64) {
    let ratio = e_h / e_half;
    assert!(e_half > 0.0 && e_h < 1e-6, "{label}: errors {e_h:e}, {e_half:e}");
    assert!((20.0..45.0).contains(&ratio), "{label}: error ratio {ratio} for a halved step ({e_h:e} / {e_half:e})");
}

#[test]
fn rk4_step_on_the_planar_arm_is_fourth_order() {
    use eomgen_models::planar_2dof_manipulator::Planar2dofManipulator as Std;
    use no_std_demo::planar_2dof_manipulator::Planar2dofManipulator;
    let state = ([0.3, -0.5], [0.8, -1.1], [2.0, -0.7]);
    let m = Planar2dofManipulator::new();
    let (e_h, e_half) = (step_error(&m, Std::new(), state, 0.02), step_error(&m, Std::new(), state, 0.01));
    assert_fourth_order("planar arm", e_h, e_half);
}

#[test]
fn rk4_step_on_the_spherical_pair_is_fourth_order_with_renormalised_quaternions() {
    use eomgen_models::two_body_spherical::TwoBodySpherical as Std;
    use no_std_demo::two_body_spherical::TwoBodySpherical;
    let m = TwoBodySpherical::new();
    let mut q = [0.1, -0.2, 0.3, 0.1, 0.2, -0.3, 0.9, 0.3, -0.1, 0.2, 0.9];
    eomgen_runtime::normalize_quaternions(&mut q, TwoBodySpherical::QUATERNIONS);
    let v = [0.05, -0.02, 0.01, 0.4, -0.3, 0.6, 1.2, -0.8, 0.5];
    let state = (q, v, []);
    let (e_h, e_half) = (step_error(&m, Std::new(), state, 0.02), step_error(&m, Std::new(), state, 0.01));
    assert_fourth_order("spherical pair", e_h, e_half);
}
