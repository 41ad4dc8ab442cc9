//! Between the contract's velocity coordinates `v` (docs/model-format.md)
//! and the local ones `nu = Phi v` in which the algorithms run: per joint,
//! `nu' = Phi vdot + Phi' v`, generalized forces `tau = Phi^T f`, and
//! `M = Phi^T M_nu Phi`. `Phi` is the identity except for the free joint's
//! translation rate ([`Phi::RotateLinear`]).

use super::motion::{Link, Motion};
use crate::joint::Phi;
use crate::symbolic::{Ctx, Expr, M3};

/// `P x` on the first three entries (the linear part of a free joint).
fn rotate_first3(ctx: &mut Ctx, p: &M3, x: &[Expr], transpose: bool) -> Vec<Expr> {
    let head = [x[0], x[1], x[2]];
    let turned = if transpose { ctx.mat_t_vec(p, head) } else { ctx.mat_vec(p, head) };
    let mut out = turned.to_vec();
    out.extend(&x[3..]);
    out
}

/// Gather the entries of `x` (a full nv vector) at the link's coordinates.
pub fn gather(link: &Link, x: &[Expr]) -> Vec<Expr> {
    link.v_index.iter().map(|&k| x[k]).collect()
}

impl Motion {
    /// Local accelerations of every joint from contract accelerations `vdot`:
    /// `nu' = Phi vdot + Phi' v` (nv, indexed like `v`).
    pub fn local_acceleration(&self, ctx: &mut Ctx, vdot: &[Expr]) -> Vec<Expr> {
        let mut out = vdot.to_vec();
        for link in &self.links {
            let a = gather(link, vdot);
            let phi_a = match &link.phi {
                Phi::Identity => a,
                Phi::RotateLinear(p) => rotate_first3(ctx, p, &a, false),
            };
            for ((&k, x), b) in link.v_index.iter().zip(phi_a).zip(&link.nu_bias) {
                out[k] = ctx.add(x, *b);
            }
        }
        out
    }

    /// Contract accelerations from local ones: `vdot = Phi^-1 (nu' - Phi' v)`.
    pub fn contract_acceleration(&self, ctx: &mut Ctx, nu_dot: &[Expr]) -> Vec<Expr> {
        let mut out = nu_dot.to_vec();
        for link in &self.links {
            let a: Vec<Expr> = link.v_index.iter().zip(&link.nu_bias).map(|(&k, b)| ctx.sub(nu_dot[k], *b)).collect();
            let back = match &link.phi {
                Phi::Identity => a,
                Phi::RotateLinear(p) => rotate_first3(ctx, p, &a, true),
            };
            for (&k, x) in link.v_index.iter().zip(back) {
                out[k] = x;
            }
        }
        out
    }

    /// Contract generalized forces from local ones: `tau = Phi^T f`.
    pub fn contract_force(&self, ctx: &mut Ctx, f: &[Expr]) -> Vec<Expr> {
        self.map_forces(ctx, f, true)
    }

    /// Local generalized forces from contract ones: `f = Phi^-T tau`.
    pub fn local_force(&self, ctx: &mut Ctx, tau: &[Expr]) -> Vec<Expr> {
        self.map_forces(ctx, tau, false)
    }

    fn map_forces(&self, ctx: &mut Ctx, x: &[Expr], to_contract: bool) -> Vec<Expr> {
        let mut out = x.to_vec();
        for link in &self.links {
            if let Phi::RotateLinear(p) = &link.phi {
                let local = gather(link, x);
                // Phi^T = P^T on the linear part; Phi^-T = P (P is a rotation).
                let mapped = rotate_first3(ctx, p, &local, to_contract);
                for (&k, y) in link.v_index.iter().zip(mapped) {
                    out[k] = y;
                }
            }
        }
        out
    }

    /// `M = Phi^T M_nu Phi`. A free joint's translation block `m 1` is kept
    /// as it is (`P^T (m 1) P = m 1` for a rotation `P`).
    // Row and column indices of one matrix, rotated in blocks of three.
    #[allow(clippy::needless_range_loop)]
    pub fn contract_mass_matrix(&self, ctx: &mut Ctx, m: &[Vec<Expr>]) -> Vec<Vec<Expr>> {
        let n = m.len();
        let mut out = m.to_vec();
        for link in &self.links {
            let Phi::RotateLinear(p) = &link.phi else { continue };
            let lin: Vec<usize> = link.v_index[..3].to_vec();
            let scalar_block = is_scalar_block(ctx, &out, &lin);
            for c in 0..n {
                if scalar_block && lin.contains(&c) {
                    continue;
                }
                // Rows: P^T applied to the column of the three linear rows.
                let col = [out[lin[0]][c], out[lin[1]][c], out[lin[2]][c]];
                let turned = ctx.mat_t_vec(p, col);
                for (k, &r) in lin.iter().enumerate() {
                    out[r][c] = turned[k];
                }
            }
            for r in 0..n {
                if scalar_block && lin.contains(&r) {
                    continue;
                }
                let row = [out[r][lin[0]], out[r][lin[1]], out[r][lin[2]]];
                let turned = ctx.mat_t_vec(p, row);
                for (k, &c) in lin.iter().enumerate() {
                    out[r][c] = turned[k];
                }
            }
        }
        out
    }
}

/// Is the block `m[idx][idx]` structurally `s 1`?
fn is_scalar_block(ctx: &Ctx, m: &[Vec<Expr>], idx: &[usize]) -> bool {
    let d = m[idx[0]][idx[0]];
    idx.iter().all(|&r| idx.iter().all(|&c| if r == c { m[r][c] == d } else { ctx.is_zero(m[r][c]) }))
}
