//! Symbolic `L^T D L` factorisation of a symmetric positive-definite matrix
//! (Featherstone, RBDA §6.5, table 6.3). For a tree whose coordinates are
//! ordered parents first it has no fill-in; structurally zero entries are
//! skipped, so the branch-induced sparsity of `M` costs nothing.

use crate::symbolic::{Ctx, Expr};

pub struct Ltdl {
    /// `L` (unit lower triangular) below the diagonal; the diagonal is unused.
    l: Vec<Vec<Expr>>,
    inv_d: Vec<Expr>,
}

impl Ltdl {
    /// Factor `m = L^T D L`; `tag` prefixes the names of the factors.
    // Indices as in RBDA table 6.3: rows k, i and j of one matrix.
    #[allow(clippy::needless_range_loop)]
    pub fn factor(ctx: &mut Ctx, m: &[Vec<Expr>], tag: &str) -> Ltdl {
        let n = m.len();
        let mut h: Vec<Vec<Expr>> = m.to_vec();
        let mut inv_d = vec![ctx.zero(); n];
        for k in (0..n).rev() {
            let inv = ctx.powi(h[k][k], -1);
            inv_d[k] = ctx.name(inv, format!("{tag}inv_d_{k}"));
            for i in (0..k).rev() {
                if ctx.is_zero(h[k][i]) {
                    continue;
                }
                // l_ki = h_ki / d_k, kept whole: each update below is one mul
                let a = ctx.mul(h[k][i], inv_d[k]);
                let a = ctx.whole(a);
                let a = ctx.name(a, format!("{tag}l_{k}_{i}"));
                for j in 0..=i {
                    if !ctx.is_zero(h[k][j]) {
                        let p = ctx.mul(h[k][j], a);
                        h[i][j] = ctx.sub(h[i][j], p);
                    }
                }
                h[k][i] = a;
            }
        }
        Ltdl { l: h, inv_d }
    }

    /// `x = m^-1 b`: `L^T z = b` (upward), `y = D^-1 z`, `L x = y` (downward).
    #[allow(clippy::needless_range_loop)]
    pub fn solve(&self, ctx: &mut Ctx, b: &[Expr]) -> Vec<Expr> {
        let n = b.len();
        let l = &self.l;
        let mut z = b.to_vec();
        for k in (0..n).rev() {
            for i in 0..k {
                if !ctx.is_zero(l[k][i]) {
                    let p = ctx.mul(l[k][i], z[k]);
                    z[i] = ctx.sub(z[i], p);
                }
            }
        }
        let mut x: Vec<Expr> = (0..n).map(|i| ctx.mul(z[i], self.inv_d[i])).collect();
        if n > 1 {
            // y = D^-1 z kept whole: the back substitution multiplies it by L
            x.iter_mut().for_each(|xi| *xi = ctx.whole(*xi));
        }
        for i in 0..n {
            for j in 0..i {
                if !ctx.is_zero(l[i][j]) {
                    let p = ctx.mul(l[i][j], x[j]);
                    x[i] = ctx.sub(x[i], p);
                }
            }
        }
        x
    }

    /// Columns `cols` of `m^-1 = G D^-1 G^T` with `G = L^-1` (unit lower
    /// triangular, `G_ik = -sum_{k <= j < i} l_ij G_jk`): entry `(i, j)` is
    /// `sum_{k <= min(i, j)} G_ik G_jk / d_k`, built once for `(i, j)` and
    /// `(j, i)`. For many unit right-hand sides this is about half the
    /// operations of as many solves, which do not share the symmetric half.
    // Indices i, j, k as in the formula: rows and columns of one matrix.
    #[allow(clippy::needless_range_loop)]
    pub fn inverse_columns(&self, ctx: &mut Ctx, cols: &[usize]) -> Vec<Vec<Expr>> {
        let n = self.inv_d.len();
        let (zero, one) = (ctx.zero(), ctx.one());
        let mut g = vec![vec![zero; n]; n];
        for k in 0..n {
            g[k][k] = one;
            for i in k + 1..n {
                let nonzero: Vec<usize> = (k..i).filter(|&j| !ctx.is_zero(self.l[i][j]) && !ctx.is_zero(g[j][k])).collect();
                let terms: Vec<Expr> = nonzero.into_iter().map(|j| ctx.mul(self.l[i][j], g[j][k])).collect();
                let s = ctx.sum(&terms);
                let s = ctx.neg(s);
                g[i][k] = ctx.whole_unsigned(s);
            }
        }
        // G_jk / d_k, kept whole: a factor of every entry of row or column j
        let y: Vec<Vec<Expr>> = (0..n)
            .map(|j| {
                (0..=j)
                    .map(|k| {
                        let e = ctx.mul(g[j][k], self.inv_d[k]);
                        ctx.whole_unsigned(e)
                    })
                    .collect()
            })
            .collect();
        let entry = |ctx: &mut Ctx, i: usize, j: usize| {
            let (lo, hi) = (i.min(j), i.max(j));
            let terms: Vec<Expr> = (0..=lo).map(|k| ctx.mul(g[hi][k], y[lo][k])).collect();
            ctx.sum(&terms)
        };
        cols.iter().map(|&j| (0..n).map(|i| entry(ctx, i, j)).collect()).collect()
    }
}
