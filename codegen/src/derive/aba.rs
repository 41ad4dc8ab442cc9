//! Forward dynamics by the articulated-body algorithm (RBDA table 7.1) in
//! local coordinates: `S` constant (a unit column for revolute and prismatic
//! joints about frame axes), articulated inertias symmetric (upper triangle
//! computed, lower shared).

use super::ltdl::Ltdl;
use super::motion::Motion;
use super::spatial::{SM, SV};
use crate::symbolic::{Ctx, Expr, Node};

/// One joint's projection in the inward pass: `U = I^A S`, `D^-1`, `u`.
struct Projection {
    u_cols: Vec<SV>,
    d: Option<Ltdl>,
    u_resid: Vec<Expr>,
}

/// Local accelerations `nu'` for local generalized forces `tau` and
/// external forces `f_ext` (per link).
pub fn aba(ctx: &mut Ctx, motion: &Motion, tau: &[Expr], f_ext: &[SV]) -> Vec<Expr> {
    let n = motion.links.len();
    // Pass 1: c_i = v_i x v_J, I^A_i = I_i, p^A_i = v_i x* I_i v_i - f_ext_i
    let mut bias_acc = Vec::with_capacity(n);
    let mut art_inertia: Vec<SM> = Vec::with_capacity(n);
    let mut art_bias = Vec::with_capacity(n);
    for (i, link) in motion.links.iter().enumerate() {
        bias_acc.push(ctx.cross_motion(link.vel, link.v_joint));
        art_inertia.push(ctx.rbi_matrix(&link.inertia));
        let iv = ctx.rbi_mul(&link.inertia, link.vel);
        let gyro = ctx.cross_force(link.vel, iv);
        art_bias.push(ctx.sv_sub(gyro, f_ext[i]));
    }
    // Pass 2, inward: U = I^A S, D = S^T U, u = tau - S^T p^A; the parent
    // gets X^T (I^A - U D^-1 U^T) X and X^T (p^A + I^a c + U D^-1 u).
    let mut proj: Vec<Option<Projection>> = (0..n).map(|_| None).collect();
    for (i, link) in motion.links.iter().enumerate().rev() {
        let u_cols: Vec<SV> = link.s.iter().map(|s| ctx.sm_vec(&art_inertia[i], *s)).collect();
        let k = link.s.len();
        let d_mat: Vec<Vec<Expr>> = (0..k).map(|r| (0..k).map(|c| ctx.sv_dot(link.s[r], u_cols[c])).collect()).collect();
        let u_resid: Vec<Expr> = (0..k)
            .map(|r| {
                let sp = ctx.sv_dot(link.s[r], art_bias[i]);
                ctx.sub(tau[link.v_index[r]], sp)
            })
            .collect();
        let name = format!("aba_{}_", link.joint);
        let d = (k > 0).then(|| Ltdl::factor(ctx, &d_mat, &name));
        if let Some(p) = link.parent {
            let (ia, pa) = articulated(ctx, &art_inertia[i], art_bias[i], bias_acc[i], &u_cols, d.as_ref(), &u_resid);
            let ia_p = ctx.jx_sym_back(&link.x, &ia);
            art_inertia[p] = ctx.sm_add(&art_inertia[p], &ia_p);
            let pa_p = ctx.jx_force_back(&link.x, pa);
            art_bias[p] = ctx.sv_add(art_bias[p], pa_p);
        }
        proj[i] = Some(Projection { u_cols, d, u_resid });
    }
    // Pass 3, outward: a' = X a_p + c, nu' = D^-1 (u - U^T a'), a = a' + S nu'
    let mut acc: Vec<SV> = Vec::with_capacity(n);
    let mut nu_dot = vec![ctx.zero(); tau.len()];
    for (i, link) in motion.links.iter().enumerate() {
        let a_p = link.parent.map_or(motion.a0, |p| acc[p]);
        let xa = ctx.jx_motion(&link.x, a_p);
        let a_prime = ctx.sv_add(xa, bias_acc[i]);
        let pr = proj[i].as_ref().expect("every link projected in pass 2");
        let mut a = a_prime;
        if let Some(d) = &pr.d {
            let rhs: Vec<Expr> = pr
                .u_cols
                .iter()
                .zip(&pr.u_resid)
                .map(|(u, r)| {
                    let ua = ctx.sv_dot(*u, a_prime);
                    ctx.sub(*r, ua)
                })
                .collect();
            let qdd = d.solve(ctx, &rhs);
            for ((col, x), &k) in link.s.iter().zip(&qdd).zip(&link.v_index) {
                nu_dot[k] = ctx.name(*x, format!("nu_dot_aba_{k}"));
                let term = ctx.sv_scale(*x, *col);
                a = ctx.sv_add(a, term);
            }
        }
        acc.push(a);
    }
    nu_dot
}

/// `I^a = I^A - U D^-1 U^T` (symmetric) and `p^a = p^A + I^a c + U D^-1 u`.
fn articulated(
    ctx: &mut Ctx,
    ia_full: &SM,
    pa_full: SV,
    c: SV,
    u_cols: &[SV],
    d: Option<&Ltdl>,
    u_resid: &[Expr],
) -> (SM, SV) {
    let mut ia = *ia_full;
    let mut pa = pa_full;
    if let Some(d) = d {
        let k = u_cols.len();
        // D^-1 U^T, one column per spatial coordinate
        let rows: Vec<Vec<Expr>> = (0..6)
            .map(|s| {
                let col: Vec<Expr> = (0..k).map(|r| u_cols[r][s]).collect();
                d.solve(ctx, &col)
            })
            .collect();
        for r in 0..6 {
            for col in r..6 {
                let terms: Vec<Expr> = (0..k).map(|m| ctx.mul(u_cols[m][r], rows[col][m])).collect();
                let s = ctx.sum(&terms);
                ia[r][col] = ctx.sub(ia_full[r][col], s);
                ia[col][r] = ia[r][col];
            }
        }
        let du = d.solve(ctx, u_resid);
        for (col, x) in u_cols.iter().zip(&du) {
            let term = scale_shared(ctx, *x, *col);
            pa = ctx.sv_add(pa, term);
        }
    }
    let ic = ctx.sm_vec(&ia, c);
    (ia, ctx.sv_add(pa, ic))
}

/// `x col`, with `x` kept whole (one mul per entry) except in the entries
/// where the flat product cancels (`D (D^-1 u) = u` in the joint's own row).
fn scale_shared(ctx: &mut Ctx, x: Expr, col: SV) -> SV {
    let flat = ctx.sv_scale(x, col);
    let cancels = flat.map(|p| !matches!(ctx.node(p), Node::Mul(f) if f.len() > 2));
    let x = ctx.whole(x);
    let shared = ctx.sv_scale(x, col);
    [0, 1, 2, 3, 4, 5].map(|i| if cancels[i] { flat[i] } else { shared[i] })
}
