//! Dense symmetric positive-definite solves for mass matrices, no allocation.

/// The matrix was not (numerically) symmetric positive definite: a pivot at
/// `index` was not positive and finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotPositiveDefinite {
    /// Index of the failing pivot.
    pub index: usize,
}

impl core::fmt::Display for NotPositiveDefinite {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "matrix is not positive definite (pivot {} is not positive)",
            self.index
        )
    }
}

/// `max |x|` over `values` (0 for none), NaN if any value is NaN.
/// `f64::max` drops a NaN operand, so `fold(0.0, f64::max)` over residuals or
/// drifts would report a NaN as agreement; every such maximum in the runtime,
/// its tests and the examples goes through here.
pub fn max_abs(values: impl IntoIterator<Item = f64>) -> f64 {
    values.into_iter().fold(0.0, |m: f64, x| {
        if m.is_nan() || x.is_nan() {
            f64::NAN
        } else {
            m.max(x.abs())
        }
    })
}

/// Solves `A x = b` in place for symmetric positive-definite `A` (`n × n`,
/// row-major in `a`, only the lower triangle is read) by Cholesky
/// factorisation `A = L Lᵀ` (Golub & Van Loan, Alg. 4.2.1). On return `a`
/// holds `L` in its lower triangle and `b` holds `x`.
pub fn cholesky_solve_in_place(a: &mut [f64], b: &mut [f64]) -> Result<(), NotPositiveDefinite> {
    let n = b.len();
    if a.len() != n * n {
        return Err(NotPositiveDefinite { index: 0 });
    }
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return Err(NotPositiveDefinite { index: j });
        }
        let ljj = libm::sqrt(d);
        a[j * n + j] = ljj;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / ljj;
        }
    }
    // L y = b
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    // Lᵀ x = y
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k * n + i] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    Ok(())
}

/// `M⁻¹ b` for a symmetric positive-definite `N × N` matrix (see
/// [`cholesky_solve_in_place`]).
pub fn cholesky_solve<const N: usize>(
    mut m: [[f64; N]; N],
    mut b: [f64; N],
) -> Result<[f64; N], NotPositiveDefinite> {
    cholesky_solve_in_place(m.as_flattened_mut(), &mut b)?;
    Ok(b)
}

/// `M v` for a square matrix.
pub fn mat_vec<const N: usize>(m: &[[f64; N]; N], v: &[f64; N]) -> [f64; N] {
    core::array::from_fn(|i| m[i].iter().zip(v).map(|(a, b)| a * b).sum())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_abs_is_the_largest_magnitude_and_keeps_nan() {
        assert_eq!(max_abs([1.0, -3.0, 2.0]), 3.0);
        assert_eq!(max_abs([]), 0.0);
        // At any position, unlike `fold(0.0, f64::max)`, which gives 2 here.
        assert!(max_abs([f64::NAN, 2.0]).is_nan());
        assert!(max_abs([2.0, f64::NAN]).is_nan());
        assert_eq!(max_abs([1.0, f64::NEG_INFINITY]), f64::INFINITY);
    }

    #[test]
    fn solves_spd_system_and_rejects_indefinite() {
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let x_true = [1.0, -2.0, 0.5];
        let b = mat_vec(&m, &x_true);
        let x = cholesky_solve(m, b).unwrap();
        for i in 0..3 {
            assert!((x[i] - x_true[i]).abs() < 1e-14, "{x:?}");
        }
        let indefinite = [[1.0, 2.0], [2.0, 1.0]];
        assert_eq!(
            cholesky_solve(indefinite, [1.0, 1.0]),
            Err(NotPositiveDefinite { index: 1 })
        );
        let nan = [[f64::NAN]];
        assert!(cholesky_solve(nan, [1.0]).is_err());
    }
}
