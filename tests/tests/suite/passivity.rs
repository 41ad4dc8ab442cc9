//! Lagrangian structure of the derived `h` for fixed-base chains (where
//! `v = qdot`): `N = Mdot - 2C` is skew-symmetric, tested as `x^T N x = 0`
//! for random `x`, with
//!
//! - `Mdot` from central finite differences of the *reference* mass matrix
//!   along `v` (independent of the derivation), and
//! - `C` from the *derived* `h` alone: its velocity-quadratic part
//!   `h2(v) = h(q, v) - h(q, 0) = C(q, v) v` is a quadratic form whose
//!   polarization gives the Christoffel matrix column by column,
//!   `C e_j = (h2(v + e_j) - h2(v - e_j)) / 4` (exact for a quadratic).
//!
//! So a wrong Coriolis/centrifugal term in `h` breaks the identity, while
//! `(N + N^T) = 0` with `C` from the Christoffel sums of `M` would hold for any `M`.

use eomgen::derive::derive;
use eomgen::model::{JointKind, Model};
use eomgen::symbolic::{Env, Tape};
use eomgen_tests::random::{random_model, random_state, rng};
use nalgebra::{DMatrix, DVector};
use rand::Rng;

/// Finite-difference step for `Mdot` and the relative tolerance of `x^T N x`
/// (central differences: error O(step^2) times the third derivative of M).
const STEP: f64 = 1e-5;
const TOL: f64 = 1e-7;

/// A random tree with every joint made a 1-dof joint: fixed base, `v = qdot`.
fn fixed_base_model(seed: u64) -> Model {
    let mut model = random_model(seed);
    for j in &mut model.joints {
        if matches!(j.kind, JointKind::Free | JointKind::Spherical) {
            j.kind = JointKind::Revolute;
            j.axis = [0.0, 0.6, 0.8];
            j.actuated = true;
        }
    }
    model
}

/// `Mdot = dM/dq . v` by central differences of the reference `M`.
fn mdot(model: &Model, q: &DVector<f64>, v: &DVector<f64>) -> DMatrix<f64> {
    let m = |q: DVector<f64>| eomgen_tests::mass_matrix(model, q.as_slice());
    (m(q + v * STEP) - m(q - v * STEP)) / (2.0 * STEP)
}

/// The Christoffel matrix `C(q, v)` by polarization of `h2 = h(q, .) - h(q, 0)`.
fn christoffel_from_h(h: &dyn Fn(&[f64]) -> DVector<f64>, v: &DVector<f64>, coriolis_scale: f64) -> DMatrix<f64> {
    let n = v.len();
    let h0 = h(&vec![0.0; n]);
    let h2 = |w: DVector<f64>| (h(w.as_slice()) - &h0) * coriolis_scale;
    let mut c = DMatrix::zeros(n, n);
    for j in 0..n {
        let e = DVector::from_fn(n, |i, _| if i == j { 1.0 } else { 0.0 });
        c.set_column(j, &((h2(v + &e) - h2(v - &e)) / 4.0));
    }
    c
}

/// `max |x^T (Mdot - 2C) x| / (|x|^2 (1 + |Mdot|))` over random `x`, at random
/// states of a fixed-base `model` whose derived `h` is evaluated with `p`.
/// `coriolis_scale` scales the velocity terms of `h` (1 = as derived).
fn worst_skew_residual(model: &Model, p: &[f64], seed: u64, coriolis_scale: f64) -> f64 {
    let d = derive(model);
    assert_eq!(model.nv(), model.nq(), "fixed base");
    let tape = Tape::new(&d.ctx, &d.bias);
    let mut r = rng(seed);
    let mut worst = 0.0_f64;
    for _ in 0..5 {
        let (q, v) = random_state(model, &mut r);
        let h = |w: &[f64]| DVector::from_vec(tape.eval(&Env { q: q.as_slice(), v: w, p, ..Default::default() }));
        let n = mdot(model, &q, &v) - christoffel_from_h(&h, &v, coriolis_scale) * 2.0;
        let scale = 1.0 + n.amax();
        for _ in 0..10 {
            let x = DVector::from_fn(model.nv(), |_, _| r.random_range(-1.0..1.0));
            let residual = (x.transpose() * &n * &x)[(0, 0)] / (x.norm_squared() * scale);
            assert!(residual.is_finite(), "seed {seed}: x^T N x = {residual}");
            worst = worst.max(residual.abs());
        }
    }
    worst
}

#[test]
fn mdot_minus_two_c_is_skew_symmetric_on_random_chains() {
    for seed in 0..30 {
        let model = fixed_base_model(seed);
        let worst = worst_skew_residual(&model, &[], seed, 1.0);
        assert!(worst < TOL, "seed {seed}: x^T (Mdot - 2C) x / |x|^2 = {worst:e}");
    }
}

#[test]
fn mdot_minus_two_c_is_skew_symmetric_on_the_fixed_base_bundled_models() {
    for name in ["planar_2dof_manipulator", "gantry_telescope"] {
        let path = format!("{}/../models/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let model = eomgen::model::load_file(&path).unwrap();
        let p = eomgen_tests::params::values(&model);
        let worst = worst_skew_residual(&model, &p, 1, 1.0);
        assert!(worst < TOL, "{name}: {worst:e}");
    }
}

/// The test can fail: 1 % too much Coriolis/centrifugal force in `h` breaks it.
#[test]
fn a_wrong_coriolis_term_breaks_skew_symmetry() {
    let mut failures = 0;
    for seed in 0..10 {
        let model = fixed_base_model(seed);
        if model.nv() < 2 {
            continue;
        }
        let worst = worst_skew_residual(&model, &[], seed, 1.01);
        failures += usize::from(worst > 100.0 * TOL);
    }
    assert!(failures >= 8, "only {failures} of 10 perturbed models fail");
}
