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

    /// `y = D^-1 z` with `L^T z = b` (upward), each `y_i` kept whole where
    /// `n > 1`: the back substitution multiplies it by `L`.
    #[allow(clippy::needless_range_loop)]
    fn upward_scaled(&self, ctx: &mut Ctx, b: &[Expr]) -> Vec<Expr> {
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
        self.scale_by_inv_d(ctx, z)
    }

    /// `y = D^-1 z`, each `y_i` kept whole where `n > 1`: the back
    /// substitution multiplies it by `L`.
    fn scale_by_inv_d(&self, ctx: &mut Ctx, z: Vec<Expr>) -> Vec<Expr> {
        let n = z.len();
        let mut y: Vec<Expr> = (0..n).map(|i| ctx.mul(z[i], self.inv_d[i])).collect();
        if n > 1 {
            y.iter_mut().for_each(|yi| *yi = ctx.whole(*yi));
        }
        y
    }

    /// [`Ltdl::upward_scaled`] with each row's products of `L^T z = b`
    /// taken from the last column down, and a leading run of at least two
    /// that another row repeats (equal entries of `L` at the same columns,
    /// which parallel axes give: in UR5 rows 1..=3 all meet
    /// `l_4_3 z_4 + l_5_3 z_5`) summed once and kept whole, so the rows share it.
    fn upward_scaled_grouped(&self, ctx: &mut Ctx, b: &[Expr]) -> Vec<Expr> {
        let n = b.len();
        let mut z = b.to_vec();
        let mut runs: Vec<(Vec<Expr>, Expr)> = Vec::new();
        for i in (0..n).rev() {
            let row = self.column_entries(ctx, i);
            let run = (0..n).filter(|&j| j != i).map(|j| common_lead(&row, &self.column_entries(ctx, j))).max();
            let run = run.unwrap_or(0);
            let mut terms: Vec<Expr> = row.iter().map(|&(k, l)| ctx.mul(l, z[k])).collect();
            if run >= 2 {
                let lead: Vec<Expr> = terms.drain(..run).collect();
                let s = match runs.iter().find(|(t, _)| *t == lead) {
                    Some(&(_, s)) => s,
                    None => {
                        let s = signed_whole_sum(ctx, &lead);
                        runs.push((lead, s));
                        s
                    }
                };
                z[i] = ctx.sub(z[i], s);
            }
            // term by term, as `upward_scaled`: the products' signs merge into the row
            for p in terms {
                z[i] = ctx.sub(z[i], p);
            }
        }
        self.scale_by_inv_d(ctx, z)
    }

    /// The nonzero entries `(k, l_ki)` of column `i` of `L` below the
    /// diagonal, from the last row up.
    fn column_entries(&self, ctx: &Ctx, i: usize) -> Vec<(usize, Expr)> {
        let n = self.inv_d.len();
        (i + 1..n).rev().filter(|&k| !ctx.is_zero(self.l[k][i])).map(|k| (k, self.l[k][i])).collect()
    }

    /// `x = m^-1 b`: `L^T z = b` (upward), `y = D^-1 z`, `L x = y` (downward).
    #[allow(clippy::needless_range_loop)]
    pub fn solve(&self, ctx: &mut Ctx, b: &[Expr]) -> Vec<Expr> {
        let n = b.len();
        let l = &self.l;
        let mut x = self.upward_scaled(ctx, b);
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

    /// `x = m^-1 b` as [`Ltdl::solve`], with the back substitution's
    /// products collected ([`grouped_products`]): in `L x = y` the `x_j` that
    /// meet one node `l` of `L` in a row are summed before the product
    /// (`l (x_1 + x_2 + x_3)`; parallel joint axes give rows of `L` with equal
    /// entries), each sum kept whole, so rows with the same group share it.
    /// Kept apart from [`Ltdl::solve`] so that the forward dynamics' own
    /// solve keeps its nodes.
    #[allow(clippy::needless_range_loop)]
    pub fn solve_shared(&self, ctx: &mut Ctx, b: &[Expr]) -> Vec<Expr> {
        let n = b.len();
        let l = &self.l;
        let mut x = self.upward_scaled_grouped(ctx, b);
        for i in 0..n {
            let row: Vec<(Expr, Expr)> = (0..i).filter(|&j| !ctx.is_zero(l[i][j])).map(|j| (l[i][j], x[j])).collect();
            let terms = grouped_products(ctx, &row);
            if !terms.is_empty() {
                let s = ctx.sum(&terms);
                x[i] = ctx.sub(x[i], s);
            }
        }
        x
    }

    /// Columns `cols` of `m^-1 = G D^-1 G^T` with `G = L^-1` (unit lower
    /// triangular, `G_ik = -sum_{k <= j < i} l_ij G_jk`): entry `(i, j)` is
    /// `sum_{k <= min(i, j)} G_ik G_jk / d_k`, built once for `(i, j)` and
    /// `(j, i)`. For many unit right-hand sides this is about half the
    /// operations of as many solves, which do not share the symmetric half.
    pub fn inverse_columns(&self, ctx: &mut Ctx, cols: &[usize]) -> Vec<Vec<Expr>> {
        self.columns_of_inverse(ctx, cols, false)
    }

    /// [`Ltdl::inverse_columns`] with equal entries of a row of `L` (parallel
    /// axes) multiplying one sum of `G`'s entries ([`grouped_products`]).
    pub fn inverse_columns_shared(&self, ctx: &mut Ctx, cols: &[usize]) -> Vec<Vec<Expr>> {
        self.columns_of_inverse(ctx, cols, true)
    }

    /// All of `m^-1`, row by row from `m^-1 = L^-1 W` with `W = D^-1 L^-T`
    /// upper triangular: below the diagonal `x_ij = -sum_{k<i} l_ik x_kj`,
    /// on it `x_ii = 1/d_i - sum_{k<i} l_ik x_ki`, above it by symmetry.
    /// Equal entries of a row of `L` multiply one sum of the rows above
    /// ([`grouped_products`]), which the next row with the same entries
    /// shares: UR5's rows 4 and 5 both take `x_1j + x_2j + x_3j`.
    // Indices i, j, k as in the formula: rows and columns of one matrix.
    #[allow(clippy::needless_range_loop)]
    pub fn inverse_by_rows(&self, ctx: &mut Ctx) -> Vec<Vec<Expr>> {
        let n = self.inv_d.len();
        let mut x = vec![vec![ctx.zero(); n]; n];
        for i in 0..n {
            for j in 0..=i {
                let pairs: Vec<(Expr, Expr)> = (0..i)
                    .filter(|&k| !ctx.is_zero(self.l[i][k]) && !ctx.is_zero(x[k][j]))
                    .map(|k| (self.l[i][k], x[k][j]))
                    .collect();
                // `-sum`, term by term and kept whole with the sign that
                // costs no leading negation (`signed_whole_sum`)
                let mut terms: Vec<Expr> = grouped_products(ctx, &pairs).into_iter().map(|t| ctx.neg(t)).collect();
                if i == j {
                    terms.insert(0, self.inv_d[i]);
                }
                let e = if terms.is_empty() { ctx.zero() } else { signed_whole_sum(ctx, &terms) };
                x[i][j] = e;
                x[j][i] = e;
            }
        }
        x
    }

    // Indices i, j, k as in the formula: rows and columns of one matrix.
    #[allow(clippy::needless_range_loop)]
    fn columns_of_inverse(&self, ctx: &mut Ctx, cols: &[usize], grouped: bool) -> Vec<Vec<Expr>> {
        let n = self.inv_d.len();
        let (zero, one) = (ctx.zero(), ctx.one());
        let mut g = vec![vec![zero; n]; n];
        for k in 0..n {
            g[k][k] = one;
            for i in k + 1..n {
                let pairs: Vec<(Expr, Expr)> = (k..i)
                    .filter(|&j| !ctx.is_zero(self.l[i][j]) && !ctx.is_zero(g[j][k]))
                    .map(|j| (self.l[i][j], g[j][k]))
                    .collect();
                let terms = if grouped {
                    grouped_products(ctx, &pairs)
                } else {
                    pairs.into_iter().map(|(l, g)| ctx.mul(l, g)).collect()
                };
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

/// `sum(terms)` kept whole, as `-(-sum)` where the sum's own terms are all
/// negative: a whole sum of negative terms would cost a leading negation,
/// which the row subtracting it absorbs instead.
fn signed_whole_sum(ctx: &mut Ctx, terms: &[Expr]) -> Expr {
    let s = ctx.sum(terms);
    let negated: Vec<Expr> = terms.iter().map(|t| ctx.neg(*t)).collect();
    let n = ctx.sum(&negated);
    let ops = |ctx: &Ctx, e: Expr| crate::outputs::op_counts(ctx, &[e]).total();
    if ops(ctx, n) < ops(ctx, s) {
        let n = ctx.whole(n);
        ctx.neg(n)
    } else {
        ctx.whole(s)
    }
}

/// How many leading entries `a` and `b` have in common.
fn common_lead(a: &[(usize, Expr)], b: &[(usize, Expr)]) -> usize {
    a.iter().zip(b).take_while(|(x, y)| x == y).count()
}

/// The products `l x` of `pairs`, one per distinct `l` (in order of first
/// appearance): `l (x_a + x_b)` where `l` pairs with several `x`, the sum kept
/// whole so that other rows with the same group share it.
fn grouped_products(ctx: &mut Ctx, pairs: &[(Expr, Expr)]) -> Vec<Expr> {
    let mut groups: Vec<(Expr, Vec<Expr>)> = Vec::new();
    for &(l, x) in pairs {
        match groups.iter_mut().find(|(g, _)| *g == l) {
            Some((_, xs)) => xs.push(x),
            None => groups.push((l, vec![x])),
        }
    }
    groups
        .into_iter()
        .map(|(l, xs)| {
            let s = if xs.len() == 1 { xs[0] } else { ctx.sum(&xs) };
            let s = if xs.len() == 1 { s } else { ctx.whole(s) };
            ctx.mul(l, s)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::Ltdl;
    use crate::symbolic::{Ctx, Env, Expr, Sym, Tape};

    /// Symbolic factors of a 6x6 tree's matrix whose rows 4 and 5 of `L`
    /// repeat one entry over columns 1..=3 (what parallel axes give), with
    /// structural zeros, and a right-hand side with a zero.
    fn factors(ctx: &mut Ctx) -> (Ltdl, Vec<Expr>) {
        let n = 6;
        let mut next = 0;
        let mut p = |ctx: &mut Ctx| {
            next += 1;
            ctx.sym(Sym::P(next - 1))
        };
        let mut l = vec![vec![ctx.zero(); n]; n];
        for (k, row) in l.iter_mut().enumerate() {
            for (i, e) in row.iter_mut().enumerate().take(k) {
                *e = if (k, i) == (5, 4) { ctx.zero() } else { p(ctx) };
            }
        }
        for k in [4, 5] {
            for i in 2..=3 {
                l[k][i] = l[k][1];
            }
        }
        let inv_d = (0..n).map(|_| p(ctx)).collect();
        let mut b: Vec<Expr> = (0..n).map(|i| ctx.sym(Sym::V(i as u32))).collect();
        b[2] = ctx.zero();
        (Ltdl { l, inv_d }, b)
    }

    /// `solve_shared` (its upward pass sharing rows 1..=3's leading
    /// `l_5_1 z_5 + l_4_1 z_4`), `inverse_columns_shared` and
    /// `inverse_by_rows` give `solve`'s values at random factors, and
    /// `solve_shared` takes fewer operations on repeated entries.
    #[test]
    fn shared_solve_and_inverse_columns_agree_with_solve() {
        let mut ctx = Ctx::new();
        let (f, b) = factors(&mut ctx);
        let plain = f.solve(&mut ctx, &b);
        let shared = f.solve_shared(&mut ctx, &b);
        let (ops_plain, ops_shared) =
            (crate::outputs::op_counts(&ctx, &plain).total(), crate::outputs::op_counts(&ctx, &shared).total());
        assert!(ops_shared < ops_plain, "shared solve {ops_shared} ops, plain {ops_plain}");
        let units: Vec<Vec<Expr>> =
            (0..6).map(|j| (0..6).map(|i| if i == j { ctx.one() } else { ctx.zero() }).collect()).collect();
        let by_solve: Vec<Expr> = units.iter().flat_map(|e| f.solve(&mut ctx, e)).collect();
        let by_inverse: Vec<Expr> = f.inverse_columns_shared(&mut ctx, &[0, 1, 2, 3, 4, 5]).concat();
        let by_rows: Vec<Expr> = f.inverse_by_rows(&mut ctx).concat();
        let (want, got) = ([plain, by_solve.clone(), by_solve].concat(), [shared, by_inverse, by_rows].concat());
        let (tw, tg) = (Tape::new(&ctx, &want), Tape::new(&ctx, &got));
        let mut state = 7_u64;
        let mut rand = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..5 {
            let p: Vec<f64> = (0..40).map(|_| rand()).collect();
            let v: Vec<f64> = (0..6).map(|_| rand()).collect();
            let env = Env { p: &p, v: &v, ..Default::default() };
            for (k, (w, g)) in tw.eval(&env).iter().zip(tg.eval(&env)).enumerate() {
                let ok = (w - g).abs() <= 1e-12 * (1.0 + w.abs());
                assert!(ok, "entry {k}: want {w}, got {g}");
            }
        }
    }
}
