//! LQR of `planar_2dof_manipulator` about its upright equilibrium.
//!
//! Gravity is `−y` and each link lies along its x axis at zero angle, so
//! both links point up (against gravity) at `q = [π/2, 0]`; there
//! `h(q, 0) = 0` (checked). `A`, `B` come from the generated `linearize`
//! (exact derivatives, compiled; the models crate opts in to them); for
//! revolute joints the tangent state is `[q − q_eq, v]`. The gain `K` from
//! the CARE ([`crate::care`]) then drives the full nonlinear generated dynamics.

use eomgen_models::planar_2dof_manipulator::Planar2dofManipulator;
use eomgen_runtime::linalg::max_abs;
use eomgen_runtime::simulate::{Integrator, SimulationOptions, Trajectory, simulate};
use eomgen_runtime::{Dynamics, DynamicsSystem};
use nalgebra::DMatrix;

use crate::care::{CareSolution, solve_care};

type Model = Planar2dofManipulator;
pub const NQ: usize = Model::NQ;
pub const NV: usize = Model::NV;
pub const NU: usize = Model::NU;

/// Upright: both links along +y.
pub const UPRIGHT: [f64; NQ] = [core::f64::consts::FRAC_PI_2, 0.0];

/// Tangent-form `A` (2nv × 2nv) and `B` (2nv × nu) at `(q, v, u)`: the
/// generated `linearize` of the model with the file's parameter values.
pub fn linearize(q: &[f64; NQ], v: &[f64; NV], u: &[f64; NU]) -> (DMatrix<f64>, DMatrix<f64>) {
    let (a, b) = Model::new().linearize(q, v, u);
    (
        DMatrix::from_fn(2 * NV, 2 * NV, |r, c| a[r][c]),
        DMatrix::from_fn(2 * NV, NU, |r, c| b[r][c]),
    )
}

/// The LQR design and its closed-loop run.
#[derive(Debug, Clone)]
pub struct LqrFigures {
    /// |h(q_eq, 0)|: zero at an equilibrium.
    pub equilibrium_bias: f64,
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    /// Open-loop eigenvalues (real parts; the upright is unstable).
    pub open_loop_max_real: f64,
    pub care: CareSolution,
    /// Closed-loop eigenvalues of `A − B K`, as (re, im).
    pub closed_loop: Vec<(f64, f64)>,
    pub disturbance_deg: f64,
    /// max |x~| (angles rad, rates rad/s) at and after `check_time`.
    pub check_time: f64,
    pub error_after_check_time: f64,
    pub final_error: f64,
    pub peak_torque: f64,
    /// Largest excursion of the shoulder from upright (deg).
    pub max_shoulder_excursion_deg: f64,
}

/// Design the LQR with weights `Q = diag(q_weights)`, `R = r I`, then recover
/// from a shoulder disturbance of `disturbance_deg`.
pub fn run(
    q_weights: [f64; 2 * NV],
    r_weight: f64,
    disturbance_deg: f64,
    duration: f64,
    check_time: f64,
) -> Result<LqrFigures, String> {
    let model = Model::new();
    let equilibrium_bias = crate::norm(&model.bias(&UPRIGHT, &[0.0; NV]));
    let (a, b) = linearize(&UPRIGHT, &[0.0; NV], &[0.0; NU]);
    let open_loop_max_real = max_real_part(&a);
    let q = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&q_weights));
    let r = DMatrix::identity(NU, NU) * r_weight;
    let care = solve_care(&a, &b, &q, &r).map_err(|e| e.to_string())?;
    let closed_loop = (&a - &b * &care.k)
        .complex_eigenvalues()
        .iter()
        .map(|e| (e.re, e.im))
        .collect();

    let traj = recover(model, care.k.clone(), disturbance_deg, duration)?;

    let error_at = |i: usize| {
        let x = traj.state(i);
        max_abs(
            (0..NQ)
                .map(|k| x[k] - UPRIGHT[k])
                .chain(x[NQ..].iter().copied()),
        )
    };
    let error_after_check_time = max_abs(
        (0..traj.len())
            .filter(|&i| traj.times[i] >= check_time)
            .map(error_at),
    );
    let peak_torque = max_abs((0..traj.len()).flat_map(|i| traj.input(i).to_vec()));
    let max_shoulder_excursion_deg =
        max_abs((0..traj.len()).map(|i| (traj.q(i)[0] - UPRIGHT[0]).abs().to_degrees()));
    Ok(LqrFigures {
        equilibrium_bias,
        a,
        b,
        open_loop_max_real,
        care,
        closed_loop,
        disturbance_deg,
        check_time,
        error_after_check_time,
        final_error: error_at(traj.len() - 1),
        peak_torque,
        max_shoulder_excursion_deg,
    })
}

/// The largest real part of the eigenvalues of `a`, NaN if any is NaN.
fn max_real_part(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|e| e.re)
        .fold(f64::NEG_INFINITY, |m, x| {
            if m.is_nan() || x.is_nan() {
                f64::NAN
            } else {
                m.max(x)
            }
        })
}

/// Simulate the closed loop `u = −K x~` from upright with the shoulder
/// displaced by `disturbance_deg`.
fn recover(
    model: Model,
    k: DMatrix<f64>,
    disturbance_deg: f64,
    duration: f64,
) -> Result<Trajectory, String> {
    let control = move |x: &[f64], u: &mut [f64]| {
        // u = u_eq − K x~, u_eq = 0 (h(q_eq, 0) = 0 and no springs)
        let dx: Vec<f64> = (0..NQ)
            .map(|i| x[i] - UPRIGHT[i])
            .chain(x[NQ..].iter().copied())
            .collect();
        for (i, ui) in u.iter_mut().enumerate() {
            *ui = -(0..2 * NV).map(|j| k[(i, j)] * dx[j]).sum::<f64>();
        }
    };
    let mut x0 = [0.0; NQ + NV];
    x0[..NQ].copy_from_slice(&UPRIGHT);
    x0[0] += disturbance_deg.to_radians();
    let options = SimulationOptions::new(duration, Integrator::adaptive(1e-11))
        .with_output_interval(0.01)
        .with_interpolated_output(true);
    let mut sys = DynamicsSystem::new(model);
    simulate(&mut sys, &x0, |_t, x, u| control(x, u), &options).map_err(|e| e.to_string())
}
