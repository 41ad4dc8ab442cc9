//! Solve of a symmetric positive-definite 6x6 system by 3x3 blocks (Schur
//! complement), each 3x3 inverse by its adjugate over one determinant. Used
//! for the articulated inertia of a free root joint: `L^T D L` would put six
//! divisions one after another on the critical path of forward dynamics
//! (each pivot waits for the one before). Here the complement is formed
//! from `adj(C)` and `det(C)` without dividing (`det(C) S`), so one division
//! lies on the path, `1 / det(det(C) S)`, while `1 / det(C)` runs beside it;
//! and each solve multiplies by the inverse determinants last, so the
//! divisions overlap the products by the adjugates. The cofactors of each
//! block are independent of each other. It costs about 50 more operations
//! than the factorisation and one solve.

use crate::symbolic::{Ctx, Expr};

type M3 = [[Expr; 3]; 3];

/// `D = [[A, B], [B^T, C]]` prepared for solves, with `d_C = det C` and
/// `W' = B adj(C) = d_C B C^-1`: the adjugate of `C`, `1 / d_C`, `W'`, and of
/// the scaled Schur complement `S' = d_C (A - B C^-1 B^T) = d_C A - W' B^T`
/// its adjugate and `1 / det S'`.
pub struct Blocks6 {
    adj_c: M3,
    det_c: Expr,
    inv_det_c: Expr,
    w: M3,
    adj_s: M3,
    inv_det_s: Expr,
}

impl Blocks6 {
    /// Prepare `m` (6x6, symmetric); `tag` prefixes the names of the parts.
    pub fn factor(ctx: &mut Ctx, m: &[Vec<Expr>], tag: &str) -> Blocks6 {
        let block = |r0: usize, c0: usize| -> M3 { std::array::from_fn(|r| std::array::from_fn(|c| m[r0 + r][c0 + c])) };
        let (a, b, c) = (block(0, 0), block(0, 3), block(3, 3));
        let (adj_c, det_c) = adjugate_sym3(ctx, &c);
        let det_c = ctx.name(det_c, format!("{tag}det_c"));
        let inv_det_c = inverse(ctx, det_c, &format!("{tag}c_inv_det"));
        // W' = B adj(C), kept whole: it multiplies both the complement and every solve
        let w: M3 = std::array::from_fn(|r| {
            std::array::from_fn(|k| {
                let terms: Vec<Expr> = (0..3).map(|j| ctx.mul(b[r][j], adj_c[j][k])).collect();
                let s = ctx.sum(&terms);
                let s = ctx.whole(s);
                ctx.name(s, format!("{tag}w_{r}{k}"))
            })
        });
        // S' = d_C A - W' B^T (symmetric: upper triangle computed, lower shared)
        let mut s = a;
        for r in 0..3 {
            for k in r..3 {
                let terms: Vec<Expr> = (0..3).map(|j| ctx.mul(w[r][j], b[k][j])).collect();
                let wb = ctx.sum(&terms);
                let da = ctx.mul(det_c, a[r][k]);
                s[r][k] = ctx.sub(da, wb);
                s[k][r] = s[r][k];
            }
        }
        let (adj_s, det_s) = adjugate_sym3(ctx, &s);
        let inv_det_s = inverse(ctx, det_s, &format!("{tag}s_inv_det"));
        Blocks6 { adj_c, det_c, inv_det_c, w, adj_s, inv_det_s }
    }

    /// `x = D^-1 b`: `x_1 = adj(S') (d_C b_1 - W' b_2) / det S'` (which is
    /// `S^-1 (b_1 - B C^-1 b_2)`) and `x_2 = (adj(C) b_2 - W'^T x_1) / d_C`.
    pub fn solve(&self, ctx: &mut Ctx, b: &[Expr]) -> Vec<Expr> {
        let (b1, b2) = (&b[..3], &b[3..]);
        let wb2 = mat_vec(ctx, &self.w, b2);
        let y1: Vec<Expr> = (0..3)
            .map(|r| {
                let db = ctx.mul(self.det_c, b1[r]);
                ctx.sub(db, wb2[r])
            })
            .collect();
        let x1: Vec<Expr> = mat_vec(ctx, &self.adj_s, &y1)
            .into_iter()
            .map(|x| {
                let x = ctx.whole(x);
                let x = ctx.mul(x, self.inv_det_s);
                ctx.whole_unsigned(x)
            })
            .collect();
        let w_t: M3 = std::array::from_fn(|r| std::array::from_fn(|c| self.w[c][r]));
        let cb2 = mat_vec(ctx, &self.adj_c, b2);
        let wx1 = mat_vec(ctx, &w_t, &x1);
        let x2: Vec<Expr> = (0..3)
            .map(|r| {
                let d = ctx.sub(cb2[r], wx1[r]);
                let d = ctx.whole(d);
                let x = ctx.mul(d, self.inv_det_c);
                ctx.whole_unsigned(x)
            })
            .collect();
        x1.into_iter().chain(x2).collect()
    }
}

/// `1 / x`, named `name`.
fn inverse(ctx: &mut Ctx, x: Expr, name: &str) -> Expr {
    let inv = ctx.powi(x, -1);
    ctx.name(inv, name.to_string())
}

/// `m x` for a 3x3 `m`.
fn mat_vec(ctx: &mut Ctx, m: &M3, x: &[Expr]) -> Vec<Expr> {
    (0..3)
        .map(|r| {
            let terms: Vec<Expr> = (0..3).map(|c| ctx.mul(m[r][c], x[c])).collect();
            ctx.sum(&terms)
        })
        .collect()
}

/// The adjugate of a symmetric 3x3 matrix (upper triangle computed, lower
/// shared) and its determinant.
// Upper-triangle loop over (r, c), each entry mirrored to (c, r).
#[allow(clippy::needless_range_loop)]
fn adjugate_sym3(ctx: &mut Ctx, m: &M3) -> (M3, Expr) {
    let z = ctx.zero();
    let mut adj = [[z; 3]; 3];
    for r in 0..3 {
        for c in r..3 {
            adj[r][c] = cofactor(ctx, m, r, c);
            adj[c][r] = adj[r][c];
        }
    }
    let terms: Vec<Expr> = (0..3).map(|c| ctx.mul(m[0][c], adj[0][c])).collect();
    let det = ctx.sum(&terms);
    (adj, det)
}

/// The signed cofactor of entry `(r, c)`: with the other rows and columns
/// taken in cyclic order, the 2x2 minor carries the sign `(-1)^(r+c)`.
fn cofactor(ctx: &mut Ctx, m: &M3, r: usize, c: usize) -> Expr {
    let (r1, r2) = others(r);
    let (c1, c2) = others(c);
    let p = ctx.mul(m[r1][c1], m[r2][c2]);
    let q = ctx.mul(m[r1][c2], m[r2][c1]);
    let d = ctx.sub(p, q);
    ctx.whole_unsigned(d)
}

/// The other two indices of `0..3` in cyclic order (`1, 2` for 0, `2, 0`
/// for 1, `0, 1` for 2), so that their 2x2 minor is the signed cofactor.
fn others(i: usize) -> (usize, usize) {
    ((i + 1) % 3, (i + 2) % 3)
}
