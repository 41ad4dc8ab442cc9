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
}
