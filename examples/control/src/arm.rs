//! Computed-torque tracking of the three-link arm of `satellite_three_link_arm`
//! on its free-floating (unactuated) bus.
//!
//! Partition `v = [v_b, v_a]` (bus: 6, arm joints: 3). With `Q = Q₀(q, v) + [0; u]`
//! (`Q₀` = springs, dampers; zero here) and `h' = h − Q₀`:
//!
//! `M_bb v̇_b + M_ba v̇_a + h'_b = 0`, `M_ab v̇_b + M_aa v̇_a + h'_a = u`.
//!
//! Eliminating `v̇_b = −M_bb⁻¹ (M_ba v̇_a + h'_b)` leaves the arm governed by
//! the Schur complement (the "generalized Jacobian" dynamics of free-floating
//! manipulators, Umetani & Yoshida 1989):
//!
//! `M_eff v̇_a + h_eff = u`, `M_eff = M_aa − M_ab M_bb⁻¹ M_ba`, `h_eff = h'_a − M_ab M_bb⁻¹ h'_b`,
//!
//! so `u = M_eff (q̈_d + Kd ė + Kp e) + h_eff` with `e = q_d − q_a` makes
//! `ë + Kd ė + Kp e = 0` exactly. The bus reacts; momentum is conserved.

use eomgen_models::satellite_three_link_arm::SatelliteThreeLinkArm;
use eomgen_runtime::linalg::max_abs;
use eomgen_runtime::simulate::{Integrator, SimulationOptions, Trajectory, simulate};
use eomgen_runtime::{Dynamics, DynamicsSystem};
use nalgebra::{SMatrix, SVector};

use crate::{norm, quat_angle};

type Model = SatelliteThreeLinkArm;
pub const NQ: usize = Model::NQ;
pub const NV: usize = Model::NV;
pub const NU: usize = Model::NU;
const NB: usize = 6;
const NA: usize = 3;
/// Bus quaternion in `q`; arm angles in `q` and rates in `v`.
const QUAT: usize = 3;
const ARM_Q: usize = 7;
const ARM_V: usize = 6;

/// A smooth joint-space reference `q_d,i(t) = c_i + a_i sin(w_i t)`.
#[derive(Debug, Clone, Copy)]
pub struct Reference {
    pub center: [f64; 3],
    pub amplitude: [f64; 3],
    pub frequency: [f64; 3],
}

impl Reference {
    /// `(q_d, q̇_d, q̈_d)` at time `t`.
    pub fn at(&self, t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let mut out = ([0.0; 3], [0.0; 3], [0.0; 3]);
        for i in 0..3 {
            let (a, w) = (self.amplitude[i], self.frequency[i]);
            let (s, c) = (w * t).sin_cos();
            out.0[i] = self.center[i] + a * s;
            out.1[i] = a * w * c;
            out.2[i] = -a * w * w * s;
        }
        out
    }
}

/// The computed-torque law on the reduced arm dynamics.
#[derive(Debug, Clone)]
pub struct ComputedTorque {
    pub model: Model,
    pub reference: Reference,
    pub kp: f64,
    pub kd: f64,
}

/// `M_eff` and `h_eff` of the module docs at `(q, v)`; `None` if `M_bb` is not positive definite.
pub fn reduced_arm_dynamics(
    model: &Model,
    q: &[f64; NQ],
    v: &[f64; NV],
) -> Option<(SMatrix<f64, NA, NA>, SVector<f64, NA>)> {
    let mass = model.mass_matrix(q);
    let m = SMatrix::<f64, NV, NV>::from_fn(|r, c| mass[r][c]);
    let h = SVector::<f64, NV>::from(model.bias(q, v));
    let q0 = SVector::<f64, NV>::from(model.generalized_forces(q, v, &[0.0; NU]));
    let h = h - q0;
    let m_bb = m.fixed_view::<NB, NB>(0, 0).into_owned();
    let m_ba = m.fixed_view::<NB, NA>(0, NB).into_owned();
    let m_ab = m.fixed_view::<NA, NB>(NB, 0).into_owned();
    let m_aa = m.fixed_view::<NA, NA>(NB, NB).into_owned();
    let h_b = h.fixed_rows::<NB>(0).into_owned();
    let h_a = h.fixed_rows::<NA>(NB).into_owned();
    let chol = m_bb.cholesky()?;
    let m_eff = m_aa - m_ab * chol.solve(&m_ba); // M_aa − M_ab M_bb⁻¹ M_ba
    let h_eff = h_a - m_ab * chol.solve(&h_b); // h'_a − M_ab M_bb⁻¹ h'_b
    Some((m_eff, h_eff))
}

impl ComputedTorque {
    /// Joint torques at time `t` and state `x = [q, v]`.
    pub fn control(&self, t: f64, x: &[f64], u: &mut [f64]) {
        let (Ok(q), Ok(v)) = (
            <[f64; NQ]>::try_from(&x[..NQ]),
            <[f64; NV]>::try_from(&x[NQ..]),
        ) else {
            u.fill(f64::NAN);
            return;
        };
        let Some((m_eff, h_eff)) = reduced_arm_dynamics(&self.model, &q, &v) else {
            u.fill(f64::NAN);
            return;
        };
        let (qd, qd_dot, qd_ddot) = self.reference.at(t);
        let command = SVector::<f64, NA>::from_fn(|i, _| {
            let e = qd[i] - q[ARM_Q + i];
            let e_dot = qd_dot[i] - v[ARM_V + i];
            qd_ddot[i] + self.kd * e_dot + self.kp * e
        });
        let torque = m_eff * command + h_eff;
        u.copy_from_slice(torque.as_slice());
    }
}

/// What the tracking run achieved.
#[derive(Debug, Clone)]
pub struct ArmFigures {
    pub kp: f64,
    pub kd: f64,
    pub initial_error: f64,
    /// max |q_d − q_a| (rad, any joint) after `transient`.
    pub transient: f64,
    pub tracking_error_after_transient: f64,
    pub final_tracking_error: f64,
    /// Largest bus rotation away from its initial attitude (deg).
    pub bus_attitude_disturbance_deg: f64,
    /// Largest bus angular rate (rad/s).
    pub bus_rate_max: f64,
    pub peak_joint_torque: f64,
    /// max |H(t)| and max |p(t)| (start at rest: both zero), and the scale they
    /// compare with: max |M_ωa v_a|, the angular momentum the arm motion carries.
    pub angular_momentum_max: f64,
    pub linear_momentum_max: f64,
    pub arm_momentum_scale: f64,
    pub steps: u64,
}

/// Default reference: each joint swings about a mid position.
pub fn default_reference() -> Reference {
    Reference {
        center: [0.0, -0.3, 0.6],
        amplitude: [0.4, 0.3, 0.5],
        frequency: [0.5, 0.4, 0.6],
    }
}

/// Track `reference` for `duration` s from rest with the arm at `arm_start`.
pub fn run(
    reference: Reference,
    arm_start: [f64; 3],
    natural_frequency: f64,
    duration: f64,
    transient: f64,
) -> Result<ArmFigures, String> {
    let model = Model::new();
    check_input_map(&model)?;
    let (kp, kd) = (
        natural_frequency * natural_frequency,
        2.0 * natural_frequency,
    );
    let controller = ComputedTorque {
        model,
        reference,
        kp,
        kd,
    };

    let mut x0 = [0.0; NQ + NV];
    x0[QUAT + 3] = 1.0;
    x0[ARM_Q..ARM_Q + 3].copy_from_slice(&arm_start);
    let (qd0, _, _) = reference.at(0.0);
    let initial_error = max_abs((0..3).map(|i| (qd0[i] - arm_start[i]).abs()));

    let options = SimulationOptions::new(duration, Integrator::adaptive(1e-11))
        .with_output_interval(0.02)
        .with_interpolated_output(true);
    let mut sys = DynamicsSystem::new(model);
    let traj = simulate(
        &mut sys,
        &x0,
        |t, x, u| controller.control(t, x, u),
        &options,
    )
    .map_err(|e| e.to_string())?;

    Ok(figures(&controller, &traj, &x0, initial_error, transient))
}

/// The input must enter as `Q = Q₀ + [0; u]` for the elimination above.
fn check_input_map(model: &Model) -> Result<(), String> {
    let probe_q = {
        let mut q = [0.0; NQ];
        q[QUAT + 3] = 1.0;
        q
    };
    for k in 0..NU {
        let mut unit = [0.0; NU];
        unit[k] = 1.0;
        let f = model.generalized_forces(&probe_q, &[0.0; NV], &unit);
        let expected: Vec<f64> = (0..NV)
            .map(|i| if i == ARM_V + k { 1.0 } else { 0.0 })
            .collect();
        if f.iter().zip(&expected).any(|(a, b)| (a - b).abs() > 1e-12) {
            return Err(format!(
                "input {k} is not the generalized force of arm joint {k}"
            ));
        }
    }
    Ok(())
}

/// The figures of the tracking run `traj` of `controller` from `x0`.
fn figures(
    controller: &ComputedTorque,
    traj: &Trajectory,
    x0: &[f64; NQ + NV],
    initial_error: f64,
    transient: f64,
) -> ArmFigures {
    let (model, reference) = (&controller.model, &controller.reference);
    let error_at = |i: usize| {
        let (qd, _, _) = reference.at(traj.times[i]);
        let q = traj.q(i);
        max_abs((0..3).map(|k| qd[k] - q[ARM_Q + k]))
    };
    let after: Vec<usize> = (0..traj.len())
        .filter(|&i| traj.times[i] >= transient)
        .collect();
    let tracking_error_after_transient = max_abs(after.iter().map(|&i| error_at(i)));
    let q_bus0 = [x0[QUAT], x0[QUAT + 1], x0[QUAT + 2], x0[QUAT + 3]];
    let bus_attitude_disturbance_deg = max_abs((0..traj.len()).map(|i| {
        let q = traj.q(i);
        let qb = [q[QUAT], q[QUAT + 1], q[QUAT + 2], q[QUAT + 3]];
        let rel = eomgen_runtime::rotation::quat_mul(
            &eomgen_runtime::rotation::quat_conjugate(&q_bus0),
            &qb,
        );
        quat_angle(&rel).to_degrees()
    }));
    let bus_rate_max = max_abs((0..traj.len()).map(|i| norm(&traj.v(i)[3..6])));
    let peak_joint_torque = max_abs((0..traj.len()).flat_map(|i| traj.input(i).to_vec()));
    let angular_momentum_max = max_abs(traj.angular_momentum.iter().map(|h| norm(h)));
    let linear_momentum_max = max_abs(traj.linear_momentum.iter().map(|p| norm(p)));
    let arm_momentum_scale = max_abs((0..traj.len()).map(|i| {
        let q: [f64; NQ] = traj.q(i).try_into().unwrap_or([f64::NAN; NQ]);
        let m = model.mass_matrix(&q);
        let v = traj.v(i);
        let row = |r: usize| (0..NA).map(|k| m[r][ARM_V + k] * v[ARM_V + k]).sum::<f64>();
        norm(&[row(3), row(4), row(5)])
    }));
    ArmFigures {
        kp: controller.kp,
        kd: controller.kd,
        initial_error,
        transient,
        tracking_error_after_transient,
        final_tracking_error: error_at(traj.len() - 1),
        bus_attitude_disturbance_deg,
        bus_rate_max,
        peak_joint_torque,
        angular_momentum_max,
        linear_momentum_max,
        arm_momentum_scale,
        steps: traj.stats.steps,
    }
}
