//! Free joint: position of `F_JO`'s origin in `F_JI` coordinates and a
//! scalar-last unit quaternion; velocity = translation rate in `F_JI` axes,
//! then angular velocity in `F_JO` axes (the contract's order).
//!
//! Locally (`F_JO` coordinates) the motion subspace is the identity, for the
//! local velocity `nu = [omega; R_J^T v_lin]` in spatial `[angular; linear]`
//! order: `S` maps the contract's `[v_lin, omega]` order to it, and
//! [`Phi::RotateLinear`] rotates the translation rate.

use super::{JointCalc, JointModel, Phi, Rigid, quat4, quaternion_rate, unit6, vec3};
use crate::model::quat_to_matrix;
use crate::symbolic::{Ctx, Expr};

pub struct Free;

impl JointModel for Free {
    fn q_names(&self) -> &'static [&'static str] {
        &["x", "y", "z", "qx", "qy", "qz", "qs"]
    }
    fn v_names(&self) -> &'static [&'static str] {
        &["vx", "vy", "vz", "wx", "wy", "wz"]
    }
    fn quaternion_at(&self) -> Option<usize> {
        Some(3)
    }
    fn quaternion_rate_at(&self) -> Option<usize> {
        Some(3)
    }
    fn neutral_q(&self) -> &'static [f64] {
        &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    }
    fn q_units(&self) -> &'static [&'static str] {
        &["m", "m", "m", "1", "1", "1", "1"]
    }
    fn v_units(&self) -> &'static [&'static str] {
        &["m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"]
    }
    fn v_is_rate_of(&self) -> &'static [Option<usize>] {
        &[Some(0), Some(1), Some(2), None, None, None]
    }
    fn pose(&self, _axis: [f64; 3], q: &[f64]) -> Rigid {
        (quat_to_matrix([q[3], q[4], q[5], q[6]]), [q[0], q[1], q[2]])
    }
    fn calc(&self, ctx: &mut Ctx, _axis: [f64; 3], q: &[Expr], v: &[Expr]) -> JointCalc {
        let quat = quat4(&q[3..]);
        let rotation = ctx.quat_matrix(quat);
        let mut qdot = v[0..3].to_vec();
        qdot.extend(quaternion_rate(ctx, quat, vec3(&v[3..])));
        // Contract columns: v[0..3] linear (unit linear columns), v[3..6] angular.
        let s = [3, 4, 5, 0, 1, 2].map(|k| unit6(ctx, k)).to_vec();
        JointCalc {
            translation: vec3(&q[0..3]),
            phi: Phi::RotateLinear(ctx.transpose(&rotation)),
            rotation,
            s,
            qdot,
        }
    }
}
