//! Prismatic joint: translation `displacement` along the constant unit `axis` of `F_JI`.

use super::{JointCalc, JointModel, Phi, Rigid};
use crate::derive::spatial::join;
use crate::model::IDENTITY3;
use crate::symbolic::{Ctx, Expr};

pub struct Prismatic;

impl JointModel for Prismatic {
    fn q_names(&self) -> &'static [&'static str] {
        &["displacement"]
    }
    fn v_names(&self) -> &'static [&'static str] {
        &["rate"]
    }
    fn input_name(&self) -> Option<&'static str> {
        Some("force")
    }
    fn neutral_q(&self) -> &'static [f64] {
        &[0.0]
    }
    fn q_units(&self) -> &'static [&'static str] {
        &["m"]
    }
    fn v_units(&self) -> &'static [&'static str] {
        &["m/s"]
    }
    fn v_is_rate_of(&self) -> &'static [Option<usize>] {
        &[Some(0)]
    }
    fn input_unit(&self) -> &'static str {
        "N"
    }
    fn takes_axis(&self) -> bool {
        true
    }
    fn spring_units(&self) -> [&'static str; 3] {
        ["N/m", "N s/m", "m"]
    }
    fn pose(&self, axis: [f64; 3], q: &[f64]) -> Rigid {
        (IDENTITY3, axis.map(|a| a * q[0]))
    }
    fn calc(&self, ctx: &mut Ctx, axis: [f64; 3], q: &[Expr], v: &[Expr]) -> JointCalc {
        let axis_e = ctx.v3(axis);
        let zero = ctx.v3_zero();
        JointCalc {
            rotation: ctx.m3_identity(),
            translation: ctx.v_scale(q[0], axis_e),
            s: vec![join(zero, axis_e)],
            phi: Phi::Identity,
            qdot: vec![v[0]],
        }
    }
}
