//! Applied forces: joint-level generalized forces (inputs, springs,
//! dampers) and the model's loads as spatial forces on their bodies.

use super::motion::Motion;
use super::params::ParamTable;
use super::spatial::{SV, join};
use crate::model::{LoadKind, Model, ParamRef};
use crate::symbolic::{Ctx, Expr, Sym};

/// Joint-level generalized forces in contract coordinates (nv): inputs,
/// springs and dampers; loads enter as spatial forces instead.
pub fn joint_forces(ctx: &mut Ctx, model: &Model, params: &ParamTable) -> Vec<Expr> {
    let mut tau = vec![ctx.zero(); model.nv()];
    for (j, (joint, s)) in model.joints.iter().zip(model.joint_slots()).enumerate() {
        let mut terms = Vec::new();
        if let Some(u) = s.u {
            terms.push(ctx.sym(Sym::U(u as u32)));
        }
        if joint.spring.is_some() && joint.kind.nv() == 1 {
            let k = params.get(ctx, model, ParamRef::Stiffness(j));
            let c = params.get(ctx, model, ParamRef::Damping(j));
            let rest = params.get(ctx, model, ParamRef::Rest(j));
            let q = ctx.sym(Sym::Q(s.q as u32));
            let v = ctx.sym(Sym::V(s.v as u32));
            let stretch = ctx.sub(q, rest);
            let ks = ctx.mul(k, stretch);
            let cv = ctx.mul(c, v);
            let f = ctx.add(ks, cv);
            terms.push(ctx.neg(f));
        }
        if !terms.is_empty() {
            tau[s.v] = ctx.sum(&terms);
        }
    }
    tau
}

/// Spring potential `sum 1/2 k (q - rest)^2`.
pub fn spring_potential(ctx: &mut Ctx, model: &Model, params: &ParamTable) -> Vec<Expr> {
    let half = ctx.num(0.5);
    let mut out = Vec::new();
    for (j, (joint, s)) in model.joints.iter().zip(model.joint_slots()).enumerate() {
        if joint.spring.is_some() && joint.kind.nv() == 1 {
            let k = params.get(ctx, model, ParamRef::Stiffness(j));
            let rest = params.get(ctx, model, ParamRef::Rest(j));
            let q = ctx.sym(Sym::Q(s.q as u32));
            let stretch = ctx.sub(q, rest);
            let sq = ctx.powi(stretch, 2);
            out.push(ctx.product(&[half, k, sq]));
        }
    }
    out
}

/// The loads as spatial forces at each link's `F_JO` origin, `F_JO` axes
/// (indexed by link): a force `u d` at point `p` (mechanical frame) acts at
/// `p - c`; torques are free vectors.
pub fn external_forces(ctx: &mut Ctx, model: &Model, motion: &Motion) -> Vec<SV> {
    let mut f = vec![ctx.sv_zero(); motion.links.len()];
    for (load, u0) in model.loads.iter().zip(model.load_input_offsets()) {
        let link = motion.link_of_body[load.body];
        let wrench = match load.kind {
            LoadKind::Force { point, direction } => {
                let u = ctx.sym(Sym::U(u0 as u32));
                let dir = ctx.v3(direction);
                let force = ctx.v_scale(u, dir);
                let p = ctx.v3(point);
                let arm = ctx.v_sub(p, motion.links[link].child_point);
                let moment = ctx.cross(arm, force);
                join(moment, force)
            }
            LoadKind::Torque => {
                let tau = [0, 1, 2].map(|k| ctx.sym(Sym::U((u0 + k) as u32)));
                join(tau, ctx.v3_zero())
            }
        };
        f[link] = ctx.sv_add(f[link], wrench);
    }
    f
}

/// `sum_b J_b^T f_b` in local coordinates: the loads carried inward to
/// every joint and projected on its `S` (the backward pass of RNEA alone).
pub fn projected_loads(ctx: &mut Ctx, motion: &Motion, f_ext: &[SV], nv: usize) -> Vec<Expr> {
    let mut acc = f_ext.to_vec();
    let mut out = vec![ctx.zero(); nv];
    for (i, link) in motion.links.iter().enumerate().rev() {
        for (col, &k) in link.s.iter().zip(&link.v_index) {
            out[k] = ctx.sv_dot(*col, acc[i]);
        }
        if let Some(p) = link.parent {
            let back = ctx.jx_force_back(&link.x, acc[i]);
            acc[p] = ctx.sv_add(acc[p], back);
        }
    }
    out
}
