//! The joint-space mass matrix by the composite-rigid-body algorithm (RBDA
//! table 6.2), in local coordinates; composites stay rigid-body inertias
//! `(m, h, I)`, so a free root's translation block is exactly `m 1`.

use super::motion::Motion;
use super::spatial::Rbi;
use crate::symbolic::{Ctx, Expr};

/// `M_nu(q)` (nv x nv, symmetric, both triangles share nodes).
pub fn crba(ctx: &mut Ctx, motion: &Motion, nv: usize) -> Vec<Vec<Expr>> {
    let mut composite: Vec<Rbi> = motion.links.iter().map(|l| l.inertia).collect();
    for (i, link) in motion.links.iter().enumerate().rev() {
        // I^c_p += X_i^T I^c_i X_i
        if let Some(p) = link.parent {
            let moved = ctx.jx_rbi_back(&link.x, &composite[i]);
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
                f = ctx.jx_force_back(&motion.links[j].x, f);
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
