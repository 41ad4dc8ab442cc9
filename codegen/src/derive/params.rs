//! The model's parameters as expressions: symbols for the symbolic ones
//! (`[parameters] symbolic`), numbers for the rest.

use std::collections::HashMap;

use crate::model::{BodyId, Model, ParamRef};
use crate::symbolic::{Ctx, Expr, M3, Sym, V3};

/// Expressions of the model's parameters: symbols for the symbolic ones,
/// numbers for the rest.
pub struct ParamTable {
    symbolic: HashMap<ParamRef, Expr>,
}

impl ParamTable {
    /// Symbols `Sym::P(i)` for `model.parameters()` in order; every other parameter is a number.
    pub fn new(ctx: &mut Ctx, model: &Model) -> ParamTable {
        let symbolic = model
            .parameters()
            .iter()
            .enumerate()
            .map(|(i, p)| (p.target, ctx.sym(Sym::P(i as u32))))
            .collect();
        ParamTable { symbolic }
    }

    /// Parameter `p`: its symbol if symbolic, else its value from the model.
    pub fn get(&self, ctx: &mut Ctx, model: &Model, p: ParamRef) -> Expr {
        match self.symbolic.get(&p) {
            Some(&e) => e,
            None => ctx.num(model.param_value(p)),
        }
    }

    /// The three parameters `f(0)`, `f(1)`, `f(2)` as a vector.
    pub fn vec3(&self, ctx: &mut Ctx, model: &Model, f: impl Fn(usize) -> ParamRef) -> V3 {
        [0, 1, 2].map(|k| self.get(ctx, model, f(k)))
    }

    /// Inertia tensor of a body about its CoM, mechanical axes.
    pub fn inertia(&self, ctx: &mut Ctx, model: &Model, b: BodyId) -> M3 {
        let principal = model.bodies[b].inertia.principal;
        let mut entry = |r: usize, c: usize| {
            let (r, c) = (r.min(c), r.max(c));
            if principal && r != c {
                ctx.zero()
            } else {
                self.get(ctx, model, ParamRef::Inertia(b, r, c))
            }
        };
        [0, 1, 2].map(|r| [0, 1, 2].map(|c| entry(r, c)))
    }
}

