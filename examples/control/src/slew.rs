//! Rest-to-rest attitude slew of `satellite_three_wheels` with its three
//! reaction wheels and a quaternion-feedback PD law (Wie, Weiss & Arapostathis
//! 1989, "Quaternion feedback regulator for spacecraft eigenaxis rotations"):
//!
//! `T = −Kp sign(q_e,s) q_e,vec − Kd ω`, `q_e = q_d* ⊗ q` (bus frame),
//!
//! with `Kp = 2 J ωn²`, `Kd = 2 ζ ωn J` (for small errors `q_e,vec ≈ θ/2`, so the
//! loop is `J θ'' + Kd θ' + (Kp/2) θ = 0`). The motor of wheel `i` applies
//! `+u_i a_i` to the wheel and `−u_i a_i` to the bus (docs/model-format.md,
//! "Signs"), so the bus torque is `T = −A u` and `u = −A⁻¹ T`. The wheel axes
//! `a_i` (bus frame) are read off the generated mass matrix: the coupling of
//! wheel rate `i` with the bus angular velocity is `M[wheel_i][ω] = I_spin,i a_iᵀ`.
//! Only internal torques act, so the inertial angular momentum is constant.

use eomgen_models::satellite_three_wheels::SatelliteThreeWheels;
use eomgen_runtime::linalg::max_abs;
use eomgen_runtime::rotation::{AxisAngle, Quat, axis_angle_to_quat, quat_conjugate, quat_mul};
use eomgen_runtime::simulate::{Integrator, SimulationOptions, simulate};
use eomgen_runtime::{Dynamics, DynamicsSystem};
use nalgebra::{Matrix3, Vector3};

use crate::{norm, quat_angle};

type Model = SatelliteThreeWheels;
const NQ: usize = Model::NQ;
const NV: usize = Model::NV;
/// Bus attitude quaternion in `q`, bus angular velocity and wheel rates in `v`.
const QUAT: usize = 3;
const OMEGA: usize = 3;
const WHEELS: usize = 6;

/// The slew to perform and the controller's tuning.
#[derive(Debug, Clone, Copy)]
pub struct SlewSpec {
    pub angle_deg: f64,
    /// Rotation axis in the initial bus frame (normalised here).
    pub axis: [f64; 3],
    /// Closed-loop natural frequency (rad/s) and damping ratio.
    pub natural_frequency: f64,
    pub damping: f64,
    /// Initial wheel rates relative to the bus (rad/s): momentum bias.
    pub wheel_bias: [f64; 3],
    pub duration: f64,
    /// Settling band, fraction of the slew angle.
    pub settling_band: f64,
}

impl Default for SlewSpec {
    fn default() -> Self {
        SlewSpec {
            angle_deg: 30.0,
            axis: [1.0, 2.0, 3.0],
            natural_frequency: 0.2,
            damping: 0.9,
            wheel_bias: [10.0, -10.0, 10.0],
            duration: 120.0,
            settling_band: 0.02,
        }
    }
}

/// What the slew achieved.
#[derive(Debug, Clone)]
pub struct SlewFigures {
    /// Gains `Kp` (N m), `Kd` (N m s) and the bus inertia `J` they were sized with (kg m², mean of the diagonal).
    pub kp: f64,
    pub kd: f64,
    pub inertia: f64,
    /// Last time the pointing error was outside the settling band (s).
    pub settling_time: f64,
    pub final_pointing_error_deg: f64,
    pub final_rate: f64,
    /// Largest |wheel rate| relative to the bus (rad/s), and largest |motor torque| (N m).
    pub peak_wheel_speed: f64,
    pub peak_wheel_torque: f64,
    /// |H(0)| and max |H(t) − H(0)| / |H(0)| (inertial angular momentum).
    pub angular_momentum: f64,
    pub momentum_drift_rel: f64,
    /// max |p(t)| of the total linear momentum (starts at zero).
    pub linear_momentum_max: f64,
    pub steps: u64,
}

/// Wheel axes (columns, bus frame) from `M[wheel_i][ω] = I_spin,i a_iᵀ`.
pub fn wheel_axes(model: &Model, q: &[f64; NQ]) -> Matrix3<f64> {
    let m = model.mass_matrix(q);
    let mut axes = Matrix3::zeros();
    for i in 0..3 {
        let row = Vector3::new(
            m[WHEELS + i][OMEGA],
            m[WHEELS + i][OMEGA + 1],
            m[WHEELS + i][OMEGA + 2],
        );
        axes.set_column(i, &row.normalize());
    }
    axes
}

/// The PD law: wheel motor torques for the state `x` and the target `q_d`.
#[derive(Debug, Clone)]
pub struct SlewController {
    pub target: Quat,
    pub kp: f64,
    pub kd: f64,
    /// `A⁻¹`, A = wheel axes as columns.
    axes_inv: Matrix3<f64>,
}

impl SlewController {
    /// Bus torque `T = −Kp sign(q_e,s) q_e,vec − Kd ω` (bus frame).
    pub fn bus_torque(&self, q_bus: &Quat, omega: &[f64; 3]) -> Vector3<f64> {
        let e = quat_mul(&quat_conjugate(&self.target), q_bus);
        let s = if e[3] < 0.0 { -1.0 } else { 1.0 };
        Vector3::new(
            -self.kp * s * e[0] - self.kd * omega[0],
            -self.kp * s * e[1] - self.kd * omega[1],
            -self.kp * s * e[2] - self.kd * omega[2],
        )
    }

    /// Motor torques `u = −A⁻¹ T` into `u[0..3]`; the other inputs stay zero.
    pub fn control(&self, x: &[f64], u: &mut [f64]) {
        let q_bus = [x[QUAT], x[QUAT + 1], x[QUAT + 2], x[QUAT + 3]];
        let omega = [x[NQ + OMEGA], x[NQ + OMEGA + 1], x[NQ + OMEGA + 2]];
        let wheel = -(self.axes_inv * self.bus_torque(&q_bus, &omega));
        u.fill(0.0);
        u[..3].copy_from_slice(wheel.as_slice());
    }
}

/// Run the slew from rest at the identity attitude.
pub fn run(spec: &SlewSpec) -> Result<SlewFigures, String> {
    let model = Model::new();
    let mut x0 = [0.0; NQ + NV];
    x0[QUAT + 3] = 1.0;
    x0[NQ + WHEELS..].copy_from_slice(&spec.wheel_bias);
    let q0: [f64; NQ] = x0[..NQ].try_into().map_err(|_| "state size")?;

    let (controller, inertia) = design(spec, &model, &q0)?;
    let (kp, kd, target) = (controller.kp, controller.kd, controller.target);

    let options = SimulationOptions::new(spec.duration, Integrator::adaptive(1e-11))
        .with_output_interval(0.05)
        .with_interpolated_output(true);
    let mut sys = DynamicsSystem::new(model);
    let traj = simulate(&mut sys, &x0, |_t, x, u| controller.control(x, u), &options)
        .map_err(|e| e.to_string())?;

    let error_of = |i: usize| {
        let q = traj.q(i);
        quat_angle(&quat_mul(
            &quat_conjugate(&target),
            &[q[QUAT], q[QUAT + 1], q[QUAT + 2], q[QUAT + 3]],
        ))
    };
    let band = spec.settling_band * spec.angle_deg.to_radians();
    let settling_time = (0..traj.len())
        .rev()
        .find(|&i| error_of(i) > band)
        .map_or(0.0, |i| traj.times[i]);
    let last = traj.len() - 1;
    let peak_wheel_speed =
        max_abs((0..traj.len()).flat_map(|i| traj.v(i)[WHEELS..WHEELS + 3].to_vec()));
    let peak_wheel_torque = max_abs((0..traj.len()).flat_map(|i| traj.input(i)[..3].to_vec()));
    let h0 = traj.angular_momentum[0];
    let h0_norm = norm(&h0);
    let momentum_drift_rel = max_abs(
        traj.angular_momentum
            .iter()
            .map(|h| norm(&[h[0] - h0[0], h[1] - h0[1], h[2] - h0[2]]) / h0_norm),
    );
    let linear_momentum_max = max_abs(traj.linear_momentum.iter().map(|p| norm(p)));
    Ok(SlewFigures {
        kp,
        kd,
        inertia,
        settling_time,
        final_pointing_error_deg: error_of(last).to_degrees(),
        final_rate: norm(&traj.v(last)[OMEGA..OMEGA + 3]),
        peak_wheel_speed,
        peak_wheel_torque,
        angular_momentum: h0_norm,
        momentum_drift_rel,
        linear_momentum_max,
        steps: traj.stats.steps,
    })
}

/// The slew controller of `spec` and the mean bus inertia its gains use.
fn design(spec: &SlewSpec, model: &Model, q0: &[f64; NQ]) -> Result<(SlewController, f64), String> {
    let axes = wheel_axes(model, q0);
    let axes_inv = axes.try_inverse().ok_or("wheel axes are not independent")?;
    let m = model.mass_matrix(q0);
    let inertia = (m[OMEGA][OMEGA] + m[OMEGA + 1][OMEGA + 1] + m[OMEGA + 2][OMEGA + 2]) / 3.0;
    let wn = spec.natural_frequency;
    let (kp, kd) = (2.0 * inertia * wn * wn, 2.0 * spec.damping * wn * inertia);

    let axis = Vector3::from(spec.axis).normalize();
    let target = axis_angle_to_quat(&AxisAngle {
        axis: [axis.x, axis.y, axis.z],
        angle: spec.angle_deg.to_radians(),
    });
    let controller = SlewController {
        target,
        kp,
        kd,
        axes_inv,
    };
    Ok((controller, inertia))
}
