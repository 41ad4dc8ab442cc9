//! The joint-space mass matrix by the composite-rigid-body algorithm (RBDA
//! table 6.2), in local coordinates; composites stay rigid-body inertias
//! `(m, h, I)`, so a free root's translation block is exactly `m 1`.

use super::motion::Motion;
use super::spatial::{JointXform, Rbi, SV, Xform};
use crate::symbolic::{Ctx, Expr};

/// `M_nu(q)` (nv x nv, symmetric, both triangles share nodes).
pub fn crba(ctx: &mut Ctx, motion: &Motion, nv: usize) -> Vec<Vec<Expr>> {
    let back: Vec<Vec<Xform>> = motion.links.iter().map(|l| back_stages(ctx, &l.x)).collect();
    let mut composite: Vec<Rbi> = motion.links.iter().map(|l| l.inertia).collect();
    for (i, link) in motion.links.iter().enumerate().rev() {
        // I^c_p += X_i^T I^c_i X_i
        if let Some(p) = link.parent {
            let moved = rbi_back(ctx, &back[i], &composite[i]);
            composite[p] = ctx.rbi_add(&composite[p], &moved);
        }
    }
    let mut m = vec![vec![ctx.zero(); nv]; nv];
    for (i, link) in motion.links.iter().enumerate() {
        for (col, &r) in link.s.iter().zip(&link.v_index) {
            // F = I^c_i S_i; H_ii = S_i^T F; then F = X_j^T F, H_ij = F^T S_j up the chain
            let mut f = ctx.rbi_mul(&composite[i], *col);
            for (col2, &c) in link.s.iter().zip(&link.v_index) {
                m[r][c] = ctx.sv_dot(*col2, f);
            }
            let mut j = i;
            while let Some(p) = motion.links[j].parent {
                f = force_back(ctx, &back[j], f);
                j = p;
                for (col2, &c) in motion.links[j].s.iter().zip(&motion.links[j].v_index) {
                    let e = ctx.sv_dot(*col2, f);
                    m[r][c] = e;
                    m[c][r] = e;
                }
            }
        }
    }
    m
}

/// The stages of `X^T` (child to parent), applied in order: `X_J^T`, then
/// `X_T^T`. Where the joint does not translate and both rotations turn about
/// the same frame axis (a constant orientation about the joint's own axis,
/// as a URDF `rpy` about the joint axis gives), one transform
/// `(E_J E_T, r_T)` instead, with the angle sum's cosine `c1 c2 - s1 s2` and
/// sine `c1 s2 + s1 c2` formed once: each force and inertia moved through
/// the joint then takes one plane rotation instead of two.
pub(super) fn back_stages(ctx: &mut Ctx, x: &JointXform) -> Vec<Xform> {
    let two_stage = vec![x.joint, x.tree];
    if !x.joint.r.iter().all(|&c| ctx.is_zero(c)) {
        return two_stage;
    }
    let (Some(pj), Some(pt)) = (ctx.plane_rotation(&x.joint.e), ctx.plane_rotation(&x.tree.e)) else {
        return two_stage;
    };
    if pj.k != pt.k {
        return two_stage;
    }
    let (c1c2, s1s2, c1s2, s1c2) = (ctx.mul(pj.c, pt.c), ctx.mul(pj.s, pt.s), ctx.mul(pj.c, pt.s), ctx.mul(pj.s, pt.c));
    let c = ctx.sub(c1c2, s1s2);
    let s = ctx.add(c1s2, s1c2);
    let (c, s) = (ctx.whole(c), ctx.whole(s));
    let (i, j, k) = (pj.i, pj.j, pj.k);
    let mut e = [[ctx.zero(); 3]; 3];
    e[k][k] = ctx.one();
    (e[i][i], e[j][j], e[i][j], e[j][i]) = (c, c, s, ctx.neg(s));
    vec![Xform { e, r: x.tree.r }]
}

/// `X^T f` through the stages `back` ([`back_stages`]).
pub(super) fn force_back(ctx: &mut Ctx, back: &[Xform], f: SV) -> SV {
    back.iter().fold(f, |f, x| ctx.x_force_back(x, f))
}

/// `X^T b X` through the stages `back` ([`back_stages`]).
pub(super) fn rbi_back(ctx: &mut Ctx, back: &[Xform], b: &Rbi) -> Rbi {
    back.iter().fold(*b, |b, x| ctx.rbi_back(x, &b))
}
