//! Spherical joint: attitude of `F_JO` in `F_JI` by a scalar-last unit
//! quaternion; velocity = angular velocity in `F_JO` axes.

use super::{JointCalc, JointModel, Phi, Rigid, quat4, quaternion_rate, unit6, vec3};
use crate::model::quat_to_matrix;
use crate::symbolic::{Ctx, Expr};

pub struct Spherical;

impl JointModel for Spherical {
    fn q_names(&self) -> &'static [&'static str] {
        &["qx", "qy", "qz", "qs"]
    }
    fn v_names(&self) -> &'static [&'static str] {
        &["wx", "wy", "wz"]
    }
    fn quaternion_at(&self) -> Option<usize> {
        Some(0)
    }
    fn quaternion_rate_at(&self) -> Option<usize> {
        Some(0)
    }
    fn neutral_q(&self) -> &'static [f64] {
        &[0.0, 0.0, 0.0, 1.0]
    }
    fn q_units(&self) -> &'static [&'static str] {
        &["1", "1", "1", "1"]
    }
    fn v_units(&self) -> &'static [&'static str] {
        &["rad/s", "rad/s", "rad/s"]
    }
    fn v_is_rate_of(&self) -> &'static [Option<usize>] {
        &[None, None, None]
    }
    fn pose(&self, _axis: [f64; 3], q: &[f64]) -> Rigid {
        (quat_to_matrix([q[0], q[1], q[2], q[3]]), [0.0; 3])
    }
    fn calc(&self, ctx: &mut Ctx, _axis: [f64; 3], q: &[Expr], v: &[Expr]) -> JointCalc {
        let quat = quat4(q);
        JointCalc {
            rotation: ctx.quat_matrix(quat),
            translation: ctx.v3_zero(),
            s: (0..3).map(|k| unit6(ctx, k)).collect(),
            phi: Phi::Identity,
            qdot: quaternion_rate(ctx, quat, vec3(v)).to_vec(),
        }
    }
}
