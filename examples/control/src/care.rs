//! Continuous algebraic Riccati equation
//! `Aᵀ P + P A − P B R⁻¹ Bᵀ P + Q = 0` for LQR.
//!
//! Two stages, both classical:
//! 1. the matrix sign function of the Hamiltonian matrix
//!    `H = [A, −G; −Q, −Aᵀ]`, `G = B R⁻¹ Bᵀ`, by the scaled Newton iteration
//!    `Z ← (c Z + (c Z)⁻¹) / 2`, `c = |det Z|^(−1/2n)` (Byers 1987). With
//!    `W = sign(H)`, the stable invariant subspace `[I; P]` satisfies
//!    `W [I; P] = −[I; P]`, so `[W12; W22 + I] P = −[W11 + I; W21]`
//!    (least squares, Roberts 1971). Needs no stabilizing initial gain.
//! 2. Newton-Kleinman refinement (Kleinman 1968): with `K = R⁻¹ Bᵀ P`,
//!    solve the Lyapunov equation `(A − BK)ᵀ P' + P' (A − BK) = −(Q + Kᵀ R K)`
//!    (Kronecker form, fine for the small systems here) until `P` settles.

use nalgebra::DMatrix;

/// Why the Riccati equation could not be solved.
#[derive(Debug, Clone, PartialEq)]
pub enum CareError {
    /// Matrix sizes do not fit `A` n×n, `B` n×m, `Q` n×n, `R` m×m.
    Dimensions(String),
    /// `R` is not symmetric positive definite.
    RNotPositiveDefinite,
    /// The Hamiltonian has eigenvalues on (or too near) the imaginary axis:
    /// `(A, B)` not stabilizable or `(A, Q)` not detectable.
    NoStabilizingSolution(&'static str),
}

impl std::fmt::Display for CareError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CareError::Dimensions(s) => write!(f, "dimensions: {s}"),
            CareError::RNotPositiveDefinite => write!(f, "R is not symmetric positive definite"),
            CareError::NoStabilizingSolution(why) => write!(f, "no stabilizing solution: {why}"),
        }
    }
}

impl std::error::Error for CareError {}

/// The stabilizing solution and its LQR gain.
#[derive(Debug, Clone)]
pub struct CareSolution {
    /// `P = Pᵀ ≥ 0`.
    pub p: DMatrix<f64>,
    /// `K = R⁻¹ Bᵀ P`: `u = −K x` minimizes `∫ xᵀQx + uᵀRu dt`.
    pub k: DMatrix<f64>,
    /// `‖Aᵀ P + P A − P G P + Q‖_F / max(1, ‖Q‖_F)`.
    pub relative_residual: f64,
    pub sign_iterations: usize,
    pub newton_iterations: usize,
}

/// `Aᵀ P + P A − P B R⁻¹ Bᵀ P + Q`.
pub fn care_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let r_inv_bt = r.clone().cholesky()?.solve(&b.transpose());
    Some(a.transpose() * p + p * a - p * b * r_inv_bt * p + q)
}

/// Solve `Aᵀ P + P A = −C` for `P` (`A` n×n) through `(I ⊗ Aᵀ + Aᵀ ⊗ I) vec(P) = −vec(C)`
/// (column-major `vec`). `None` if `A` and `−A` share an eigenvalue.
pub fn lyapunov(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let at = a.transpose();
    let op = eye.kronecker(&at) + at.kronecker(&eye);
    let rhs = -DMatrix::from_column_slice(n * n, 1, c.as_slice());
    let x = op.lu().solve(&rhs)?;
    if x.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let p = DMatrix::from_column_slice(n, n, x.as_slice());
    Some((&p + p.transpose()) * 0.5)
}

/// The stabilizing solution of the CARE (see the module docs).
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<CareSolution, CareError> {
    check_dimensions(a, b, q, r)?;
    if (r - r.transpose()).amax() > 1e-12 * r.amax().max(1.0) {
        return Err(CareError::RNotPositiveDefinite);
    }
    let r_chol = r
        .clone()
        .cholesky()
        .ok_or(CareError::RNotPositiveDefinite)?;
    let r_inv_bt = r_chol.solve(&b.transpose());
    let g = b * &r_inv_bt;
    let q_sym = (q + q.transpose()) * 0.5;

    let (w, sign_iterations) = matrix_sign(hamiltonian(a, &g, &q_sym))?;
    let p0 = stable_subspace(&w)?;
    let (p, newton_iterations) = newton_kleinman(a, b, r, &r_inv_bt, &q_sym, p0);

    let k = &r_inv_bt * &p;
    let residual = a.transpose() * &p + &p * a - &p * &g * &p + &q_sym;
    let relative_residual = residual.norm() / q_sym.norm().max(1.0);
    check_solution(a, b, &k, relative_residual)?;
    Ok(CareSolution {
        p,
        k,
        relative_residual,
        sign_iterations,
        newton_iterations,
    })
}

/// `A` n×n, `B` n×m, `Q` n×n, `R` m×m with n > 0.
fn check_dimensions(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(), CareError> {
    let (n, m) = (a.nrows(), b.ncols());
    if a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) || n == 0 {
        return Err(CareError::Dimensions(format!(
            "A {:?}, B {:?}, Q {:?}, R {:?}",
            a.shape(),
            b.shape(),
            q.shape(),
            r.shape()
        )));
    }
    Ok(())
}

/// The Hamiltonian matrix `H = [A, −G; −Q, −Aᵀ]`.
fn hamiltonian(a: &DMatrix<f64>, g: &DMatrix<f64>, q_sym: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut h = DMatrix::<f64>::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q_sym));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    h
}

/// `sign(H)` by the scaled Newton iteration `Z ← (c Z + (c Z)⁻¹) / 2`,
/// `c = |det Z|^(−1/2n)` (Byers 1987), and the number of iterations.
fn matrix_sign(h: DMatrix<f64>) -> Result<(DMatrix<f64>, usize), CareError> {
    let n = h.nrows() / 2;
    let mut z = h;
    let mut iterations = 0;
    loop {
        iterations += 1;
        if iterations > 100 {
            return Err(CareError::NoStabilizingSolution(
                "sign iteration did not converge",
            ));
        }
        let det = z.determinant().abs();
        if !(det.is_finite() && det > 0.0) {
            return Err(CareError::NoStabilizingSolution("singular iterate"));
        }
        let c = det.powf(-1.0 / (2 * n) as f64);
        let z_inv = z
            .clone()
            .try_inverse()
            .ok_or(CareError::NoStabilizingSolution("singular iterate"))?;
        let next = (&z * c + z_inv / c) * 0.5;
        let change = (&next - &z).norm();
        let size = next.norm();
        z = next;
        if change <= 1e-13 * size {
            return Ok((z, iterations));
        }
    }
}

/// `P` of the stable invariant subspace `[I; P]` of `W = sign(H)`:
/// `[W12; W22 + I] P = −[W11 + I; W21]` in least squares (Roberts 1971).
fn stable_subspace(w: &DMatrix<f64>) -> Result<DMatrix<f64>, CareError> {
    let n = w.nrows() / 2;
    let eye = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::<f64>::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&w.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(w.view((n, n), (n, n)) + &eye));
    let mut rhs = DMatrix::<f64>::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(w.view((0, 0), (n, n)) + &eye)));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-w.view((n, 0), (n, n))));
    let p0 = lhs
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|_| CareError::NoStabilizingSolution("least squares for P failed"))?;
    Ok((&p0 + p0.transpose()) * 0.5)
}

/// Newton-Kleinman refinement of `p` (Kleinman 1968), and the number of
/// Lyapunov solves taken.
fn newton_kleinman(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    r: &DMatrix<f64>,
    r_inv_bt: &DMatrix<f64>,
    q_sym: &DMatrix<f64>,
    mut p: DMatrix<f64>,
) -> (DMatrix<f64>, usize) {
    let mut iterations = 0;
    for _ in 0..10 {
        let k = r_inv_bt * &p;
        let a_cl = a - b * &k;
        let c = q_sym + k.transpose() * r * &k;
        let Some(next) = lyapunov(&a_cl, &c) else {
            break;
        };
        iterations += 1;
        let change = (&next - &p).norm();
        let size = next.norm().max(1.0);
        p = next;
        // Quadratic convergence: stop once a step is at the round-off level.
        if change <= 1e-12 * size {
            break;
        }
    }
    (p, iterations)
}

/// A finite, stabilizing solution with a small residual.
fn check_solution(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    relative_residual: f64,
) -> Result<(), CareError> {
    if !relative_residual.is_finite() {
        return Err(CareError::NoStabilizingSolution("non-finite solution"));
    }
    // An uncontrollable unstable mode leaves [W12; W22 + I] rank deficient and
    // the least-squares P not stabilizing: check the closed loop.
    if (a - b * k)
        .complex_eigenvalues()
        .iter()
        .any(|ev| ev.re.is_nan() || ev.re >= 0.0)
    {
        return Err(CareError::NoStabilizingSolution("A - B K is not Hurwitz"));
    }
    if relative_residual > 1e-6 {
        return Err(CareError::NoStabilizingSolution(
            "Riccati residual too large",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(rows: usize, cols: usize, data: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(rows, cols, data)
    }

    #[test]
    fn scalar_closed_form() {
        // a = 1, b = 1, q = 1, r = 1: 2p − p² + 1 = 0, stabilizing p = 1 + √2.
        let s = solve_care(
            &m(1, 1, &[1.0]),
            &m(1, 1, &[1.0]),
            &m(1, 1, &[1.0]),
            &m(1, 1, &[1.0]),
        )
        .unwrap();
        assert!((s.p[(0, 0)] - (1.0 + 2f64.sqrt())).abs() < 1e-14, "{}", s.p);
    }

    #[test]
    fn double_integrator_closed_form() {
        // A = [0 1; 0 0], B = [0; 1], Q = I, R = 1: P = [√3 1; 1 √3], K = [1 √3].
        let s = solve_care(
            &m(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            &m(2, 1, &[0.0, 1.0]),
            &DMatrix::identity(2, 2),
            &m(1, 1, &[1.0]),
        )
        .unwrap();
        let r3 = 3f64.sqrt();
        let expected = m(2, 2, &[r3, 1.0, 1.0, r3]);
        assert!((&s.p - expected).amax() < 1e-13, "{}", s.p);
        assert!(
            (s.k[(0, 0)] - 1.0).abs() < 1e-13 && (s.k[(0, 1)] - r3).abs() < 1e-13,
            "{}",
            s.k
        );
        assert!(s.relative_residual < 1e-14);
    }

    #[test]
    fn unstable_coupled_system_is_stabilized() {
        let a = m(3, 3, &[0.5, 2.0, -1.0, 0.0, 1.5, 0.3, 4.0, -2.0, -0.2]);
        let b = m(3, 2, &[1.0, 0.0, 0.2, 0.7, 0.0, 1.0]);
        let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![10.0, 1.0, 0.1]));
        let r = m(2, 2, &[2.0, 0.3, 0.3, 1.0]);
        let s = solve_care(&a, &b, &q, &r).unwrap();
        assert!(
            s.relative_residual < 1e-12,
            "residual {}",
            s.relative_residual
        );
        let res = care_residual(&a, &b, &q, &r, &s.p).unwrap();
        assert!(res.amax() < 1e-10 * q.amax());
        assert!(
            s.p.clone().cholesky().is_some(),
            "P not positive definite: {}",
            s.p
        );
        let closed = &a - &b * &s.k;
        for ev in closed.complex_eigenvalues().iter() {
            assert!(ev.re < 0.0, "closed-loop eigenvalue {ev}");
        }
    }

    #[test]
    fn uncontrollable_unstable_mode_is_reported() {
        // x1' = x1 (unstable, no input), x2' = u.
        let err = solve_care(
            &m(2, 2, &[1.0, 0.0, 0.0, 0.0]),
            &m(2, 1, &[0.0, 1.0]),
            &DMatrix::identity(2, 2),
            &m(1, 1, &[1.0]),
        );
        assert!(err.is_err(), "{err:?}");
    }

    #[test]
    fn bad_inputs_are_errors() {
        let a = DMatrix::identity(2, 2);
        assert!(matches!(
            solve_care(&a, &m(3, 1, &[0.0; 3]), &a, &m(1, 1, &[1.0])),
            Err(CareError::Dimensions(_))
        ));
        assert!(matches!(
            solve_care(&a, &m(2, 1, &[0.0, 1.0]), &a, &m(1, 1, &[-1.0])),
            Err(CareError::RNotPositiveDefinite)
        ));
    }
}
