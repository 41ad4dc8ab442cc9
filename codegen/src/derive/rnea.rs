//! Inverse dynamics by the recursive Newton-Euler algorithm (RBDA table 5.1),
//! in local coordinates: `tau_nu = S^T f` for local accelerations `nu'`.

use super::motion::{Link, Motion};
use super::spatial::SV;
use crate::symbolic::{Ctx, Expr};

/// Local generalized forces `S^T f` (nv) and the spatial force each joint
/// transmits to its child (per link, `F_JO` coordinates), for local
/// accelerations `nu_dot` and external forces `f_ext` (per link, or none).
pub fn rnea(ctx: &mut Ctx, motion: &Motion, nu_dot: &[Expr], f_ext: Option<&[SV]>) -> (Vec<Expr>, Vec<SV>) {
    let n = motion.links.len();
    let mut acc: Vec<SV> = Vec::with_capacity(n);
    let mut force: Vec<SV> = Vec::with_capacity(n);
    for (i, link) in motion.links.iter().enumerate() {
        let a_p = link.parent.map_or(motion.a0, |p| acc[p]);
        let xa = ctx.jx_motion(&link.x, a_p);
        acc.push(link_acceleration(ctx, link, xa, nu_dot));
        force.push(body_force(ctx, link, acc[i], f_ext.map(|fe| fe[i])));
    }
    let mut tau = vec![ctx.zero(); nu_dot.len()];
    for (i, link) in motion.links.iter().enumerate().rev() {
        // tau_i = S_i^T f_i; f_p += X_i^T f_i
        for (col, &k) in link.s.iter().zip(&link.v_index) {
            tau[k] = ctx.sv_dot(*col, force[i]);
        }
        if let Some(p) = link.parent {
            let back = ctx.jx_force_back(&link.x, force[i]);
            force[p] = ctx.sv_add(force[p], back);
        }
    }
    (tau, force)
}

/// `a_i = X_i a_p + S_i nu'_i + v_i x v_J` from `xa_p = X_i a_p` (RBDA table 5.1).
pub(super) fn link_acceleration(ctx: &mut Ctx, link: &Link, xa_p: SV, nu_dot: &[Expr]) -> SV {
    let mut a = xa_p;
    for (col, &k) in link.s.iter().zip(&link.v_index) {
        let term = ctx.sv_scale(nu_dot[k], *col);
        a = ctx.sv_add(a, term);
    }
    let coriolis = ctx.cross_motion(link.vel, link.v_joint);
    ctx.sv_add(a, coriolis)
}

/// `f_i = I_i a_i + v_i x* I_i v_i - f_ext_i` (RBDA table 5.1), the gyroscopic
/// term by [`Ctx::rbi_gyroscopic`].
pub(super) fn body_force(ctx: &mut Ctx, link: &Link, a: SV, f_ext: Option<SV>) -> SV {
    let ia = ctx.rbi_mul(&link.inertia, a);
    let gyro = ctx.rbi_gyroscopic(&link.inertia, link.vel);
    let f = ctx.sv_add(ia, gyro);
    match f_ext {
        Some(fe) => ctx.sv_sub(f, fe),
        None => f,
    }
}
