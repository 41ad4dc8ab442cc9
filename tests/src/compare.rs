//! Comparison and finite-difference helpers for the cross-check tests.

use nalgebra::{DMatrix, DVector};

use crate::kinematics::qdot;
use eomgen::model::Model;

/// Why two lists of values do not agree (see [`check_close`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Mismatch {
    /// The lists differ in length.
    Length { a: usize, b: usize },
    /// Entry `index` is NaN or infinite on at least one side.
    NonFinite { index: usize, a: f64, b: f64 },
    /// The largest difference, at `index`, exceeds `tol` times the scale.
    Differ { index: usize, a: f64, b: f64, error: f64, tol: f64 },
}

impl std::fmt::Display for Mismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Mismatch::Length { a, b } => write!(f, "lengths differ: {a} vs {b}"),
            Mismatch::NonFinite { index, a, b } => write!(f, "entry {index} is not finite: {a} vs {b}"),
            Mismatch::Differ { index, a, b, error, tol } => {
                write!(f, "entry {index}: {a} vs {b}, relative error {error:e} > {tol:e}")
            }
        }
    }
}

/// The one comparison of the test suite: `a` and `b` agree if they have the
/// same length, every entry on both sides is finite, and
/// `max|a - b| / max(1, max|a|, max|b|) <= tol` (a relative error that
/// degrades to an absolute one for small values). Returns that error.
///
/// Explicit loops, not `f64::max` folds: `f64::max` drops a NaN operand, so a
/// fold over differences would count NaN as agreement.
pub fn check_close(a: &[f64], b: &[f64], tol: f64) -> Result<f64, Mismatch> {
    if a.len() != b.len() {
        return Err(Mismatch::Length { a: a.len(), b: b.len() });
    }
    let mut scale = 1.0_f64;
    for (index, (&x, &y)) in a.iter().zip(b).enumerate() {
        if !x.is_finite() || !y.is_finite() {
            return Err(Mismatch::NonFinite { index, a: x, b: y });
        }
        scale = scale.max(x.abs()).max(y.abs());
    }
    let (mut worst, mut at) = (0.0_f64, 0);
    for (index, (x, y)) in a.iter().zip(b).enumerate() {
        let d = (x - y).abs();
        if d > worst {
            (worst, at) = (d, index);
        }
    }
    let error = worst / scale;
    if error <= tol { Ok(error) } else { Err(Mismatch::Differ { index: at, a: a[at], b: b[at], error, tol }) }
}

/// [`check_close`] as an assertion: panics naming `what` and both lists.
#[track_caller]
pub fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    if let Err(m) = check_close(a, b, tol) {
        panic!("{what}: {m}\n  left  {a:?}\n  right {b:?}");
    }
}

/// The relative error of [`check_close`] with no tolerance:
/// `f64::INFINITY` if the lengths differ or any entry is not finite.
pub fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    check_close(a, b, f64::INFINITY).unwrap_or(f64::INFINITY)
}

/// `max |x_i|`, or `f64::INFINITY` if any entry is not finite: the size of a
/// residual for a `< tolerance` test (nalgebra's `amax` and `f64::max` folds
/// drop NaN, so a NaN residual would pass).
pub fn max_abs(x: &[f64]) -> f64 {
    let m = eomgen_runtime::linalg::max_abs(x.iter().copied());
    if m.is_finite() { m } else { f64::INFINITY }
}

/// [`relative_error`] of two matrices of the same shape.
pub fn relative_error_matrix(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    if a.shape() != b.shape() {
        return f64::INFINITY;
    }
    relative_error(a.as_slice(), b.as_slice())
}

/// The state after time `dt` along the tangent `(qdot(q, v), vdot)`, to first
/// order: `(q + dt qdot, v + dt vdot)` (quaternions not renormalised; every
/// function here normalises before building a rotation).
pub fn advance(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    vdot: &DVector<f64>,
    dt: f64,
) -> (DVector<f64>, DVector<f64>) {
    let rate = qdot(model, q.as_slice(), v.as_slice());
    (q + rate * dt, v + vdot * dt)
}

/// Central-difference time derivative of `f(q, v)` along `(qdot, vdot)`, step `dt`:
/// `(f(x + dt ẋ) - f(x - dt ẋ)) / (2 dt)`, error O(dt^2).
pub fn time_derivative<F>(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    vdot: &DVector<f64>,
    dt: f64,
    f: F,
) -> DVector<f64>
where
    F: Fn(&[f64], &[f64]) -> DVector<f64>,
{
    let (q_plus, v_plus) = advance(model, q, v, vdot, dt);
    let (q_minus, v_minus) = advance(model, q, v, vdot, -dt);
    (f(q_plus.as_slice(), v_plus.as_slice()) - f(q_minus.as_slice(), v_minus.as_slice()))
        / (2.0 * dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_entries_never_agree() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(matches!(check_close(&[1.0, bad], &[1.0, 2.0], 1.0), Err(Mismatch::NonFinite { index: 1, .. })));
            assert!(matches!(check_close(&[1.0, 2.0], &[1.0, bad], 1.0), Err(Mismatch::NonFinite { index: 1, .. })));
            assert!(matches!(check_close(&[bad], &[bad], f64::INFINITY), Err(Mismatch::NonFinite { .. })));
            assert_eq!(relative_error(&[bad, 0.0], &[bad, 0.0]), f64::INFINITY);
        assert_eq!(max_abs(&[0.0, bad]), f64::INFINITY);
        }
        // What the old fold did: NaN differences vanish in `f64::max`.
        let old = [f64::NAN, 0.0].iter().fold(0.0_f64, |m, x| m.max(*x));
        assert_eq!(old, 0.0);
    }

    #[test]
    fn one_perturbed_entry_is_found() {
        let a = [3.0, -200.0, 0.5];
        assert_eq!(check_close(&a, &a, 0.0), Ok(0.0));
        let mut b = a;
        b[2] += 1e-6;
        assert!(check_close(&a, &b, 1e-9).is_err_and(|m| matches!(m, Mismatch::Differ { index: 2, .. })));
        // Relative to the largest magnitude (200): 1e-6 / 200 = 5e-9.
        assert!((check_close(&a, &b, 1e-8).unwrap() - 5e-9).abs() < 1e-15);
        assert_eq!(check_close(&a, &a[..2], 1.0), Err(Mismatch::Length { a: 3, b: 2 }));
    }

    #[test]
    #[should_panic(expected = "h: entry 0 is not finite")]
    fn assert_close_panics_with_the_name() {
        assert_close("h", &[f64::NAN], &[0.0], 1.0);
    }
}
