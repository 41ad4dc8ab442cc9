//! Forward dynamics by the articulated-body algorithm (RBDA table 7.1) in
//! local coordinates: `S` constant (a unit column for revolute and prismatic
//! joints about frame axes), articulated inertias symmetric (upper triangle
//! computed, lower shared). A unit column `e_r` of `S` makes row and column
//! `r` of the articulated inertia passed to the parent exactly zero; the
//! products that recur (`c`, `D^-1 U^T`, `D^-1 u`, product entries of `I^A`)
//! are kept whole, so each costs one multiplication where it is used.

use super::blocks::Blocks6;
use super::ltdl::Ltdl;
use super::motion::Motion;
use super::spatial::{SM, SV};
use crate::symbolic::{Ctx, Expr, Node};

/// One joint's projection in the inward pass: `U = I^A S`, `D^-1`, `u`,
/// and for a joint with a parent `P = D^-1 U^T` and `D^-1 u`.
struct Projection {
    u_cols: Vec<SV>,
    d: Option<Pivot>,
    u_resid: Vec<Expr>,
    solved: Option<Solved>,
}

/// `P = D^-1 U^T` (one row per joint coordinate) and `D^-1 u`.
struct Solved {
    p_rows: Vec<SV>,
    du: Vec<Expr>,
}

/// Local accelerations `nu'` for local generalized forces `tau` and
/// external forces `f_ext` (per link).
pub fn aba(ctx: &mut Ctx, motion: &Motion, tau: &[Expr], f_ext: &[SV]) -> Vec<Expr> {
    let n = motion.links.len();
    // Pass 1: c_i = v_i x v_J, I^A_i = I_i, p^A_i = v_i x* I_i v_i - f_ext_i (RBDA table 7.1)
    let mut bias_acc = Vec::with_capacity(n);
    let mut art_inertia: Vec<SM> = Vec::with_capacity(n);
    let mut art_bias = Vec::with_capacity(n);
    for (i, link) in motion.links.iter().enumerate() {
        // c kept whole: I^a c multiplies each entry once (not qd w I^a_rc)
        let c = ctx.cross_motion(link.vel, link.v_joint);
        bias_acc.push(c.map(|x| ctx.whole_unsigned(x)));
        art_inertia.push(ctx.rbi_matrix(&link.inertia));
        let gyro = ctx.rbi_gyroscopic(&link.inertia, link.vel);
        art_bias.push(ctx.sv_sub(gyro, f_ext[i]));
    }
    // Pass 2, inward: U = I^A S, D = S^T U, u = tau - S^T p^A; the parent
    // gets X^T (I^A - U D^-1 U^T) X and X^T (p^A + I^a c + U D^-1 u).
    let mut proj: Vec<Option<Projection>> = (0..n).map(|_| None).collect();
    for (i, link) in motion.links.iter().enumerate().rev() {
        // I^A entries that are products stay one factor (`0.6 s t` is `0.6 (s t)`)
        art_inertia[i] = art_inertia[i].map(|row| row.map(|x| whole_product(ctx, x)));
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
        let d = (k > 0).then(|| Pivot::factor(ctx, &d_mat, link.parent.is_none(), &name));
        let mut solved = None;
        if let Some(p) = link.parent {
            let (ia, pa) = match &d {
                Some(d) => {
                    let tau_j: Vec<Expr> = link.v_index.iter().map(|&k| tau[k]).collect();
                    let proj = Projected { s: &link.s, u_cols: &u_cols, d, u_resid: &u_resid, tau: &tau_j };
                    let sol = proj.solve(ctx);
                    let out = proj.articulated(ctx, &art_inertia[i], art_bias[i], bias_acc[i], &sol);
                    solved = Some(sol);
                    out
                }
                // no joint coordinates: p^a = p^A + I^A c
                None => {
                    let ic = ctx.sm_vec(&art_inertia[i], bias_acc[i]);
                    (art_inertia[i], ctx.sv_add(art_bias[i], ic))
                }
            };
            let ia_p = ctx.jx_sym_back(&link.x, &ia);
            art_inertia[p] = ctx.sm_add(&art_inertia[p], &ia_p);
            let pa_p = ctx.jx_force_back(&link.x, pa);
            art_bias[p] = ctx.sv_add(art_bias[p], pa_p);
        }
        proj[i] = Some(Projection { u_cols, d, u_resid, solved });
    }
    outward(ctx, motion, &proj, &bias_acc, tau.len())
}

/// A link's spatial acceleration `a = a_early + S nu'` as the outward pass
/// keeps it: `a_early` (known before the joint's own `nu'`) and, for a
/// one-coordinate joint, the late term `(S, nu')` apart, so that the
/// children add `(X S) nu'` last instead of waiting for it before `X a`.
struct Acc {
    early: SV,
    late: Option<(SV, Expr)>,
}

/// Pass 3, outward: `a' = X a_p + c`, `nu' = D^-1 (u - U^T a')` (or
/// `D^-1 u - P a'` with `P = D^-1 U^T` from pass 2), `a = a' + S nu'`.
/// With `a_p = e + S_p nu'_p`, `X a_p = X e + (X S_p) nu'_p` and
/// `P a' = P (X e + c) + (P X S_p) nu'_p`: the parent's `nu'_p` enters each
/// by one multiply-add, so a level of the chain costs that instead of a
/// transform and a dot product.
fn outward(ctx: &mut Ctx, motion: &Motion, proj: &[Option<Projection>], bias_acc: &[SV], nv: usize) -> Vec<Expr> {
    let mut acc: Vec<Acc> = Vec::with_capacity(motion.links.len());
    let mut nu_dot = vec![ctx.zero(); nv];
    for (i, link) in motion.links.iter().enumerate() {
        let (early_p, late_p) = match link.parent {
            Some(p) => (acc[p].early, acc[p].late),
            None => (motion.a0, None),
        };
        let xe = ctx.jx_motion(&link.x, early_p);
        let a_early = ctx.sv_add(xe, bias_acc[i]);
        // (X S_p, nu'_p), kept whole: one factor of every entry below
        let late = late_p.map(|(s, x)| {
            let xs = ctx.jx_motion(&link.x, s);
            (xs.map(|e| ctx.whole_unsigned(e)), x)
        });
        let a_prime = match late {
            Some((xs, x)) => {
                let t = ctx.sv_scale(x, xs);
                ctx.sv_add(a_early, t)
            }
            None => a_early,
        };
        let pr = proj[i].as_ref().expect("every link projected in pass 2");
        let qdd = pr.accelerations(ctx, a_early, late, a_prime);
        let mut a = a_prime;
        for ((col, x), &k) in link.s.iter().zip(&qdd).zip(&link.v_index) {
            nu_dot[k] = ctx.name(*x, format!("nu_dot_aba_{k}"));
            if link.s.len() > 1 {
                let term = ctx.sv_scale(*x, *col);
                a = ctx.sv_add(a, term);
            }
        }
        let late = (link.s.len() == 1).then(|| (link.s[0], nu_dot[link.v_index[0]]));
        acc.push(Acc { early: a, late });
    }
    nu_dot
}

impl Projection {
    /// The joint's `nu'` from `a' = a_early + (X S_p) nu'_p`: `D^-1 u - P a'`
    /// with `P a'` as `P a_early + (P X S_p) nu'_p`, or a solve of
    /// `D nu' = u - U^T a'` where `P` was not formed (a root).
    fn accelerations(&self, ctx: &mut Ctx, a_early: SV, late: Option<(SV, Expr)>, a_prime: SV) -> Vec<Expr> {
        match (&self.solved, &self.d) {
            (Some(sol), _) => sol
                .p_rows
                .iter()
                .zip(&sol.du)
                .map(|(p, du)| {
                    let mut pa = ctx.sv_dot(*p, a_early);
                    if let Some((xs, x)) = late {
                        let k = ctx.sv_dot(*p, xs);
                        let k = ctx.whole_unsigned(k);
                        let kx = ctx.mul(k, x);
                        pa = ctx.add(pa, kx);
                    }
                    ctx.sub(*du, pa)
                })
                .collect(),
            (None, Some(d)) => {
                let rhs: Vec<Expr> = self
                    .u_cols
                    .iter()
                    .zip(&self.u_resid)
                    .map(|(u, r)| {
                        let ua = ctx.sv_dot(*u, a_prime);
                        ctx.sub(*r, ua)
                    })
                    .collect();
                d.solve(ctx, &rhs)
            }
            (None, None) => Vec::new(),
        }
    }
}

/// A joint's factored `D = S^T I^A S`: by 3x3 blocks for a free root joint
/// (its solve is on the critical path of the whole outward pass), `L^T D L`
/// otherwise.
enum Pivot {
    Ltdl(Ltdl),
    Blocks(Blocks6),
}

impl Pivot {
    /// Blocks (one division on the path) where `L^T D L` would chain three
    /// or more pivots: the sparse roots of four_body and
    /// solar_array_deployment chain three, and the blocks cost them 26-35
    /// operations for 14-20 cycles of path (solar 7-10 % faster, four_body
    /// unchanged). A root that chains fewer keeps its factorisation.
    fn factor(ctx: &mut Ctx, d: &[Vec<Expr>], root: bool, tag: &str) -> Pivot {
        if root && d.len() == 6 && pivot_chain(ctx, d) >= 3 {
            Pivot::Blocks(Blocks6::factor(ctx, d, tag))
        } else {
            Pivot::Ltdl(Ltdl::factor(ctx, d, tag))
        }
    }

    fn solve(&self, ctx: &mut Ctx, b: &[Expr]) -> Vec<Expr> {
        match self {
            Pivot::Ltdl(f) => f.solve(ctx, b),
            Pivot::Blocks(f) => f.solve(ctx, b),
        }
    }
}

/// One joint's `S`, `U = I^A S`, factored `D = S^T U`, `u = tau - S^T p^A`
/// and its generalized forces `tau`.
struct Projected<'a> {
    s: &'a [SV],
    u_cols: &'a [SV],
    d: &'a Pivot,
    u_resid: &'a [Expr],
    tau: &'a [Expr],
}

impl Projected<'_> {
    /// `P = D^-1 U^T` and `D^-1 u`, each entry kept whole: computed once, one
    /// factor of every product below. Where column `m` of `S` is the unit
    /// `e_r`, `U^T e_r = S^T I^A S_m = D e_m`, so column `r` of `P` is `e_m`.
    fn solve(&self, ctx: &mut Ctx) -> Solved {
        let k = self.u_cols.len();
        let units: Vec<Option<usize>> = self.s.iter().map(|s| unit_index(ctx, s)).collect();
        let (z, o) = (ctx.zero(), ctx.one());
        let cols: Vec<Vec<Expr>> = (0..6)
            .map(|s| match units.iter().position(|&u| u == Some(s)) {
                Some(m) => (0..k).map(|r| if r == m { o } else { z }).collect(),
                None => {
                    let col: Vec<Expr> = (0..k).map(|r| self.u_cols[r][s]).collect();
                    self.d.solve(ctx, &col)
                }
            })
            .collect();
        let p_rows = (0..k).map(|m| [0, 1, 2, 3, 4, 5].map(|s| ctx.whole_unsigned(cols[s][m]))).collect();
        let du = self.d.solve(ctx, self.u_resid).into_iter().map(|x| ctx.whole_unsigned(x)).collect();
        Solved { p_rows, du }
    }

    /// `I^a = I^A - U P` (symmetric) and `p^a = p^A + I^a c + U D^-1 u`.
    /// Where `S` has a unit column `e_r`, `S^T I^a = 0` and `S^T p^a = tau`
    /// make row and column `r` of `I^a` zero and `p^a_r = tau` (exactly:
    /// `p^A_r + u` with `u = tau - p^A_r`, one operation fewer and no rounding).
    fn articulated(&self, ctx: &mut Ctx, ia_full: &SM, pa_full: SV, c: SV, sol: &Solved) -> (SM, SV) {
        let units: Vec<(usize, usize)> = self.s.iter().enumerate().filter_map(|(m, s)| unit_index(ctx, s).map(|r| (r, m))).collect();
        let free = |r: usize| !units.iter().any(|&(u, _)| u == r);
        let u = self.u_cols;
        let z = ctx.zero();
        let mut ia = [[z; 6]; 6];
        for r in (0..6).filter(|&r| free(r)) {
            for col in (r..6).filter(|&c| free(c)) {
                let terms: Vec<Expr> = u.iter().zip(&sol.p_rows).map(|(u, p)| ctx.mul(u[r], p[col])).collect();
                let s = ctx.sum(&terms);
                ia[r][col] = ctx.sub(ia_full[r][col], s);
                ia[col][r] = ia[r][col];
            }
        }
        let ic = ctx.sm_vec(&ia, c);
        let mut pa = ctx.sv_add(pa_full, ic);
        for (col, x) in u.iter().zip(&sol.du) {
            let term = ctx.sv_scale(*x, *col);
            pa = ctx.sv_add(pa, term);
        }
        for &(r, m) in &units {
            pa[r] = self.tau[m];
        }
        (ia, pa)
    }
}

/// The longest chain of pivots of `L^T D L` (RBDA table 6.3: pivot `i`
/// waits for pivot `k` where `h_ki` is non-zero after fill-in), each a
/// division on the critical path.
fn pivot_chain(ctx: &Ctx, d: &[Vec<Expr>]) -> usize {
    let n = d.len();
    let mut nz: Vec<Vec<bool>> = d.iter().map(|row| row.iter().map(|&x| !ctx.is_zero(x)).collect()).collect();
    let mut chain = vec![1; n];
    for k in (0..n).rev() {
        for i in (0..k).rev() {
            if nz[k][i] {
                chain[i] = chain[i].max(chain[k] + 1);
                // fill-in: row i takes row k's pattern left of the diagonal (i < k)
                let (lower, upper) = nz.split_at_mut(k);
                lower[i].iter_mut().zip(&upper[0]).take(i + 1).for_each(|(a, b)| *a |= *b);
            }
        }
    }
    chain.into_iter().max().unwrap_or(0)
}

/// `r` if `s` is the unit vector `e_r`.
fn unit_index(ctx: &Ctx, s: &SV) -> Option<usize> {
    let r = s.iter().position(|&x| x == ctx.one())?;
    s.iter().enumerate().all(|(i, &x)| i == r || ctx.is_zero(x)).then_some(r)
}

/// `x`, marked whole if it is a product.
fn whole_product(ctx: &mut Ctx, x: Expr) -> Expr {
    if matches!(ctx.node(x), Node::Mul(_)) { ctx.whole_unsigned(x) } else { x }
}

