//! Partial derivatives of the dynamics on the tangent state (the chart of
//! docs/model-format.md, "Linearization"; [`super::linearize`]).
//!
//! Inverse dynamics `ID(q, v, vdot) = M vdot + h` (RNEA) is differentiated
//! in forward mode along the recursion: every node of its DAG once per
//! tangent direction, so a derivative of a link's velocity, acceleration or
//! force is only formed where it is not structurally zero (the subtree of the
//! joint moved, then the path back to the root), O(n^2) in all (Carpentier &
//! Mansard, RSS 2018, differentiate the same recursion by hand). Forward
//! dynamics then follow from `ID(q, v, FD(q, v, u)) = Q(q, v, u)`:
//! `d FD = M^-1 (dQ - dID)` at `vdot = FD`, solved with the `L^T D L`
//! factors of the mass matrix that the direct forward dynamics already
//! computes (shared nodes, so CSE computes them once).

use rustc_hash::FxHashMap as HashMap;

use super::linearize::{tangent_directions, tangent_rate_rows};
use super::ltdl::Ltdl;
use super::motion::Motion;
use crate::joint::Phi;
use crate::model::Model;
use crate::symbolic::{Ctx, Expr, Sym};

/// The derivatives, as nv-row matrices (`Vec` of rows) in one [`Ctx`].
pub struct Derivatives {
    /// `d ID / d q~` (nv x nv), functions of `q, v` and `vdot` (`Sym::A`).
    pub did_dq: Vec<Vec<Expr>>,
    /// `d ID / d v` (nv x nv).
    pub did_dv: Vec<Vec<Expr>>,
    /// `d vdot / d q~` (nv x nv) of forward dynamics, functions of `q, v, u`.
    pub dvdot_dq: Vec<Vec<Expr>>,
    /// `d vdot / d v` (nv x nv).
    pub dvdot_dv: Vec<Vec<Expr>>,
    /// `d vdot / d u` (nv x nu).
    pub dvdot_du: Vec<Vec<Expr>>,
    /// `A` of `x~' = A x~ + B u~` on the tangent state `x~ = [dq~, v]` (2nv x 2nv).
    pub a: Vec<Vec<Expr>>,
    /// `B` (2nv x nu).
    pub b: Vec<Vec<Expr>>,
}

/// What the derivatives are taken of: expressions of [`super::Derived`].
pub struct DynamicsExprs<'a> {
    /// `ID(q, v, vdot)` in contract coordinates, `vdot` as `Sym::A`.
    pub inverse: &'a [Expr],
    /// `Q(q, v, u)`.
    pub forces: &'a [Expr],
    /// `vdot(q, v, u)` by the direct route (CRBA and the `L^T D L` of `m_local`).
    pub forward: &'a [Expr],
    /// `M_nu(q)`, the mass matrix in local coordinates the direct route factors.
    pub m_local: &'a [Vec<Expr>],
}

/// Derive every derivative of `dynamics` for `model` with the kinematics `motion`.
pub fn derivatives(ctx: &mut Ctx, model: &Model, motion: &Motion, dynamics: &DynamicsExprs<'_>) -> Derivatives {
    let (nv, nu) = (model.nv(), model.nu());
    let dirs = tangent_directions(ctx, model);
    // Columns: one directional derivative of the whole vector per coordinate.
    let (v_dirs, u_dirs) = (seeds(ctx, nv, Sym::V), seeds(ctx, nu, Sym::U));
    let did_dq = columns(ctx, dynamics.inverse, &dirs);
    let did_dv = columns(ctx, dynamics.inverse, &v_dirs);
    let dq_dq = columns(ctx, dynamics.forces, &dirs);
    let dq_dv = columns(ctx, dynamics.forces, &v_dirs);
    let dq_du = columns(ctx, dynamics.forces, &u_dirs);

    // dFD = M^-1 (dQ - dID|_{vdot = FD})
    let at_forward: HashMap<Sym, Expr> = (0..nv).map(|i| (Sym::A(i as u32), dynamics.forward[i])).collect();
    let flat: Vec<Expr> = did_dq.iter().chain(&did_dv).flatten().copied().collect();
    let did_at_forward = ctx.subs_all(&flat, &at_forward);
    let (did_dq_fd, did_dv_fd) = did_at_forward.split_at(nv * nv);
    let factors = Ltdl::factor(ctx, dynamics.m_local, "");
    let solve_columns = |ctx: &mut Ctx, dq: &[Vec<Expr>], did: Option<&[Expr]>| -> Vec<Vec<Expr>> {
        let cols: Vec<Vec<Expr>> = dq
            .iter()
            .enumerate()
            .map(|(c, col)| {
                let rhs: Vec<Expr> = match did {
                    Some(d) => col.iter().zip(&d[c * nv..(c + 1) * nv]).map(|(a, b)| ctx.sub(*a, *b)).collect(),
                    None => col.clone(),
                };
                solve_contract(ctx, motion, &factors, &rhs)
            })
            .collect();
        transpose(ctx, &cols, nv)
    };
    let dvdot_dq = solve_columns(ctx, &dq_dq, Some(did_dq_fd));
    let dvdot_dv = solve_columns(ctx, &dq_dv, Some(did_dv_fd));
    let dvdot_du = solve_columns(ctx, &dq_du, None);
    let (a, b) = tangent_system(ctx, model, &dvdot_dq, &dvdot_dv, &dvdot_du);
    Derivatives {
        did_dq: transpose(ctx, &did_dq, nv),
        did_dv: transpose(ctx, &did_dv, nv),
        dvdot_dq,
        dvdot_dv,
        dvdot_du,
        a,
        b,
    }
}

/// One seed map per coordinate `sym(0..n)`.
fn seeds(ctx: &mut Ctx, n: usize, sym: fn(u32) -> Sym) -> Vec<HashMap<Sym, Expr>> {
    (0..n).map(|k| [(sym(k as u32), ctx.one())].into_iter().collect()).collect()
}

/// `d f / d dir` for every direction: column `c` is the derivative of `f` along `dirs[c]`.
fn columns(ctx: &mut Ctx, f: &[Expr], dirs: &[HashMap<Sym, Expr>]) -> Vec<Vec<Expr>> {
    dirs.iter().map(|seeds| ctx.directional_all(f, seeds)).collect()
}

/// Rows of the matrix whose columns are `cols` (each of length `rows`).
fn transpose(ctx: &Ctx, cols: &[Vec<Expr>], rows: usize) -> Vec<Vec<Expr>> {
    (0..rows).map(|r| cols.iter().map(|c| c.get(r).copied().unwrap_or(ctx.zero())).collect()).collect()
}

/// `M^-1 b` for the contract `M = Phi^T M_nu Phi`: `Phi^-1 M_nu^-1 Phi^-T b`.
fn solve_contract(ctx: &mut Ctx, motion: &Motion, factors: &Ltdl, b: &[Expr]) -> Vec<Expr> {
    let local = motion.local_force(ctx, b);
    let mut x = factors.solve(ctx, &local);
    for link in &motion.links {
        // Phi^-1 = P^T on a free joint's linear rate (P is a rotation).
        if let Phi::RotateLinear(p) = &link.phi {
            let k = &link.v_index[..3];
            let back = ctx.mat_t_vec(p, [x[k[0]], x[k[1]], x[k[2]]]);
            for (&i, e) in k.iter().zip(back) {
                x[i] = e;
            }
        }
    }
    x
}

/// `A = [d dq~'/d x~; d vdot / d x~]` and `B = [0; d vdot / d u]`.
fn tangent_system(
    ctx: &mut Ctx,
    model: &Model,
    dvdot_dq: &[Vec<Expr>],
    dvdot_dv: &[Vec<Expr>],
    dvdot_du: &[Vec<Expr>],
) -> (Vec<Vec<Expr>>, Vec<Vec<Expr>>) {
    let nu = model.nu();
    let mut a = tangent_rate_rows(ctx, model);
    a.extend(dvdot_dq.iter().zip(dvdot_dv).map(|(q, v)| q.iter().chain(v).copied().collect()));
    let mut b = vec![vec![ctx.zero(); nu]; model.nv()];
    b.extend(dvdot_du.iter().cloned());
    (a, b)
}
