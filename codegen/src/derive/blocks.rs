//! Solve of a symmetric positive-definite 6x6 system by 3x3 blocks (Schur
//! complement), each 3x3 inverse by its adjugate over one determinant. Used
//! for the articulated inertia of a free root joint: `L^T D L` would put six
//! divisions one after another on the critical path of forward dynamics
//! (each pivot waits for the one before); this puts two, and the cofactors
//! of each block are independent of each other. It costs about 50 more
//! operations than the factorisation and one solve.

use crate::symbolic::{Ctx, Expr};

type M3 = [[Expr; 3]; 3];

/// `D = [[A, B], [B^T, C]]` prepared for solves: `C^-1`, `W = B C^-1` and
/// the Schur complement's inverse `(A - W B^T)^-1`.
pub struct Blocks6 {
    c_inv: M3,
    w: M3,
    s_inv: M3,
}

impl Blocks6 {
    /// Prepare `m` (6x6, symmetric); `tag` prefixes the names of the parts.
    pub fn factor(ctx: &mut Ctx, m: &[Vec<Expr>], tag: &str) -> Blocks6 {
        let block = |r0: usize, c0: usize| -> M3 { std::array::from_fn(|r| std::array::from_fn(|c| m[r0 + r][c0 + c])) };
        let (a, b, c) = (block(0, 0), block(0, 3), block(3, 3));
        let c_inv = inverse_sym3(ctx, &c, &format!("{tag}c_inv"));
        // W = B C^-1, kept whole: it multiplies both the complement and every solve
        let w: M3 = std::array::from_fn(|r| {
            std::array::from_fn(|k| {
                let terms: Vec<Expr> = (0..3).map(|j| ctx.mul(b[r][j], c_inv[j][k])).collect();
                let s = ctx.sum(&terms);
                let s = ctx.whole(s);
                ctx.name(s, format!("{tag}w_{r}{k}"))
            })
        });
        // S = A - W B^T (symmetric: upper triangle computed, lower shared)
        let mut s = a;
        for r in 0..3 {
            for k in r..3 {
                let terms: Vec<Expr> = (0..3).map(|j| ctx.mul(w[r][j], b[k][j])).collect();
                let wb = ctx.sum(&terms);
                s[r][k] = ctx.sub(a[r][k], wb);
                s[k][r] = s[r][k];
            }
        }
        let s_inv = inverse_sym3(ctx, &s, &format!("{tag}s_inv"));
        Blocks6 { c_inv, w, s_inv }
    }

    /// `x = D^-1 b`: `x_1 = S^-1 (b_1 - W b_2)`, `x_2 = C^-1 b_2 - W^T x_1`.
    pub fn solve(&self, ctx: &mut Ctx, b: &[Expr]) -> Vec<Expr> {
        let (b1, b2) = (&b[..3], &b[3..]);
        let wb2 = mat_vec(ctx, &self.w, b2);
        let y1: Vec<Expr> = (0..3).map(|r| ctx.sub(b1[r], wb2[r])).collect();
        let x1 = mat_vec(ctx, &self.s_inv, &y1);
        let w_t: M3 = std::array::from_fn(|r| std::array::from_fn(|c| self.w[c][r]));
        let cb2 = mat_vec(ctx, &self.c_inv, b2);
        let wx1 = mat_vec(ctx, &w_t, &x1);
        let x1: Vec<Expr> = x1.into_iter().map(|x| ctx.whole_unsigned(x)).collect();
        let x2: Vec<Expr> = (0..3).map(|r| ctx.sub(cb2[r], wx1[r])).collect();
        x1.into_iter().chain(x2).collect()
    }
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

/// The inverse of a symmetric 3x3 matrix as `adj(m) / det(m)`, each entry
/// kept whole and named `{tag}_{r}{c}`.
// Upper-triangle loops over (r, c), each entry mirrored to (c, r).
#[allow(clippy::needless_range_loop)]
fn inverse_sym3(ctx: &mut Ctx, m: &M3, tag: &str) -> M3 {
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
    let inv_det = ctx.powi(det, -1);
    let inv_det = ctx.name(inv_det, format!("{tag}_inv_det"));
    let mut out = adj;
    for r in 0..3 {
        for c in r..3 {
            let e = ctx.mul(adj[r][c], inv_det);
            let e = ctx.whole_unsigned(e);
            out[r][c] = ctx.name(e, format!("{tag}_{r}{c}"));
            out[c][r] = out[r][c];
        }
    }
    out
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
