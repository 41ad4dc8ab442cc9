//! Revolute joint: rotation `angle` about the constant unit `axis` of `F_JI`.

use super::{JointCalc, JointModel, Phi, Rigid};
use crate::derive::spatial::join;
use crate::model::axis_angle_matrix;
use crate::symbolic::{Ctx, Expr};

pub struct Revolute;

impl JointModel for Revolute {
    fn q_names(&self) -> &'static [&'static str] {
        &["angle"]
    }
    fn v_names(&self) -> &'static [&'static str] {
        &["rate"]
    }
    fn input_name(&self) -> Option<&'static str> {
        Some("torque")
    }
    fn neutral_q(&self) -> &'static [f64] {
        &[0.0]
    }
    fn q_units(&self) -> &'static [&'static str] {
        &["rad"]
    }
    fn v_units(&self) -> &'static [&'static str] {
        &["rad/s"]
    }
    fn v_is_rate_of(&self) -> &'static [Option<usize>] {
        &[Some(0)]
    }
    fn takes_axis(&self) -> bool {
        true
    }
    fn pose(&self, axis: [f64; 3], q: &[f64]) -> Rigid {
        (axis_angle_matrix(axis, q[0]), [0.0; 3])
    }
    fn calc(&self, ctx: &mut Ctx, axis: [f64; 3], q: &[Expr], v: &[Expr]) -> JointCalc {
        let axis_e = ctx.v3(axis);
        let zero = ctx.v3_zero();
        JointCalc {
            rotation: ctx.axis_angle_matrix(axis, q[0]),
            translation: zero,
            // The axis is invariant under the rotation: the same in F_JI and F_JO.
            s: vec![join(axis_e, zero)],
            phi: Phi::Identity,
            qdot: vec![v[0]],
        }
    }
}
