//! Fixed joint: no coordinates; `F_JO` coincides with `F_JI`.

use super::{JointCalc, JointModel, Phi, Rigid};
use crate::model::IDENTITY3;
use crate::symbolic::{Ctx, Expr};

pub struct Fixed;

impl JointModel for Fixed {
    fn q_names(&self) -> &'static [&'static str] {
        &[]
    }
    fn v_names(&self) -> &'static [&'static str] {
        &[]
    }
    fn neutral_q(&self) -> &'static [f64] {
        &[]
    }
    fn q_units(&self) -> &'static [&'static str] {
        &[]
    }
    fn v_units(&self) -> &'static [&'static str] {
        &[]
    }
    fn v_is_rate_of(&self) -> &'static [Option<usize>] {
        &[]
    }
    fn pose(&self, _axis: [f64; 3], _q: &[f64]) -> Rigid {
        (IDENTITY3, [0.0; 3])
    }
    fn calc(&self, ctx: &mut Ctx, _axis: [f64; 3], _q: &[Expr], _v: &[Expr]) -> JointCalc {
        JointCalc {
            rotation: ctx.m3_identity(),
            translation: ctx.v3_zero(),
            s: Vec::new(),
            phi: Phi::Identity,
            qdot: Vec::new(),
        }
    }
}
