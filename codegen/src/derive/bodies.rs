//! Poses and geometric Jacobians of every body's mechanical frame.

use super::motion::Motion;
use crate::joint::Phi;
use crate::model::BodyId;
use crate::symbolic::{Ctx, Expr, M3, V3};

/// Pose and geometric Jacobian of one body's mechanical frame.
pub struct BodyOutputs {
    /// Origin of the mechanical frame, inertial frame.
    pub position: V3,
    /// `R_{I,B}`.
    pub rotation: M3,
    /// 6 x nv, rows `[omega; v_origin]` in inertial axes: `[omega; v_O] = J v`.
    /// The Jacobian of a body point `p` is `[J_w; J_v - [R p]x J_w]`.
    pub jacobian: Vec<Vec<Expr>>,
}

impl Motion {
    /// Pose and geometric Jacobian of `body`'s mechanical frame (`nv` Jacobian columns).
    pub fn body_outputs(&self, ctx: &mut Ctx, body: BodyId, nv: usize) -> BodyOutputs {
        let link = &self.links[self.link_of_body[body]];
        // The mechanical origin is at -c in F_JO.
        let rc = ctx.mat_vec(&link.rot, link.child_point);
        let position = ctx.v_sub(link.origin, rc);
        let mut jacobian = vec![vec![ctx.zero(); nv]; 6];
        // arm = p - o_k, carried up the chain by the links' offsets (not as
        // the difference of two positions, which would print as `a - a`).
        let mut arm = ctx.v_neg(rc);
        for k in self.chain(self.link_of_body[body]) {
            for (c, (w, v_at)) in self.contract_columns(ctx, k) {
                // velocity of the body's origin: v_at(o_k) + w x (p - o_k)
                let turn = ctx.cross(w, arm);
                let v = ctx.v_add(v_at, turn);
                for r in 0..3 {
                    jacobian[r][c] = w[r];
                    jacobian[3 + r][c] = v[r];
                }
            }
            arm = ctx.v_add(arm, self.links[k].offset);
        }
        BodyOutputs { position, rotation: link.rot, jacobian }
    }

    /// The columns of the contract coordinates of link `k`, inertial axes:
    /// `(v index, (angular, linear velocity at F_JO's origin))`.
    fn contract_columns(&self, ctx: &mut Ctx, k: usize) -> Vec<(usize, (V3, V3))> {
        let link = &self.links[k];
        let mut out = Vec::new();
        for (i, (col, &c)) in link.s.iter().zip(&link.v_index).enumerate() {
            let in_inner = matches!(link.phi, Phi::RotateLinear(_)) && i < 3;
            let (w, v) = if in_inner {
                // A translation rate in F_JI axes: the column is R_{I,JI} e_i.
                (ctx.v3_zero(), [0, 1, 2].map(|r| link.rot_inner[r][i]))
            } else {
                let w = ctx.mat_vec(&link.rot, [col[0], col[1], col[2]]);
                let v = ctx.mat_vec(&link.rot, [col[3], col[4], col[5]]);
                (w, v)
            };
            out.push((c, (w, v)));
        }
        out
    }
}
