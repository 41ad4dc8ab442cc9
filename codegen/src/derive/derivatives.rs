//! Partial derivatives of the dynamics on the tangent state (the chart of
//! docs/model-format.md, "Linearization"; [`super::linearize`]).
//!
//! Inverse dynamics `ID(q, v, vdot) = Phi^T tau(q, nu, nu')` (RNEA in local
//! coordinates, `nu = Phi v`, `nu' = Phi vdot + Phi' v`) is differentiated in
//! closed form along the recursion ([`super::rnea_derivatives`], Carpentier &
//! Mansard, RSS 2018; of its two ways to sum the bodies' inertia rates,
//! [`Rates`], the one with fewer operations after CSE is kept), then carried
//! to the contract coordinates by the chain rule through the joint models'
//! coordinate maps (`Phi`, `Phi' v`, which only the free joint makes depend
//! on `q`), whose small expressions are differentiated symbolically. The central gravity field's wrenches, the
//! only applied forces of `ID` that depend on `q`, are differentiated in
//! forward mode and carried inward like loads. Forward dynamics then follow
//! from `ID(q, v, FD(q, v, u)) = Q(q, v, u)`: `d FD = M^-1 (dQ - dID)` at
//! `vdot = FD`, solved with the `L^T D L` factors of the mass matrix that the
//! direct forward dynamics already computes (shared nodes, so CSE computes
//! them once; an input acting on one coordinate takes its column of `M^-1`
//! from the same factors where that is cheaper; the back substitutions
//! collect equal entries of `L` where that is cheaper, `Ltdl::solve_shared`);
//! `dQ` (inputs, springs, dampers, loads) is forward mode. Two exact identities keep work out of
//! the solves: the part `Phi^T M_nu dnu'` of `dID` (the local accelerations'
//! own change at fixed `vdot`, nonzero along a free joint's attitude) comes
//! back from `M_nu^-1` as `dnu'` itself, so it is subtracted after the solve
//! instead of solved for; and `tau = Phi^-T Q` at `vdot = FD` (the equation
//! that defines FD), so the coordinate map's own term `dPhi^T tau` is formed
//! from `Q`. A column whose remaining right-hand side is structurally zero
//! (a free base's position without a field or loads, and, without forces on
//! the base, its attitude) then costs no solve.

use rustc_hash::FxHashMap as HashMap;

use super::linearize::{tangent_directions, tangent_rate_rows};
use super::ltdl::Ltdl;
use super::motion::Motion;
use super::params::ParamTable;
use super::rnea_derivatives::{Rates, rnea_derivatives};
use super::spatial::SV;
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
    let nv = model.nv();
    let dirs = tangent_directions(ctx, model);
    let factors = Ltdl::factor(ctx, dynamics.m_local, "");
    let dq = ForceColumns::new(ctx, model, motion, dynamics.forces, &dirs);
    // The cheaper of the two ways to sum the bodies' inertia rates (`Rates`),
    // by the operations of `ID`'s derivatives (choosing by `FD`'s instead
    // changed no model of BENCHMARKS.md, "Derivative operations (session 9)").
    let candidates = [Rates::PerBody, Rates::Composite].map(|rates| {
        let id = inverse_dynamics_columns(ctx, model, motion, dynamics, &dirs, rates);
        let (dq, dv) = id.contract(ctx, motion, dynamics.m_local);
        let flat: Vec<Expr> = dq.iter().chain(&dv).flatten().copied().collect();
        (crate::outputs::op_counts(ctx, &flat).total(), id, dq, dv)
    });
    let [a, b] = candidates;
    let (_, id, did_dq, did_dv) = if b.0 < a.0 { b } else { a };
    // The solves with and without the back substitution's shared products
    // (`Ltdl::solve_shared`), whichever has fewer operations (plain on ties).
    let solves = [false, true].map(|shared| {
        let solver = Solver { factors: &factors, shared };
        let (dvdot_dq, dvdot_dv) = forward_columns(ctx, motion, dynamics, solver, &id, &dq);
        let (dvdot_dq, dvdot_dv) = (transpose(ctx, &dvdot_dq, nv), transpose(ctx, &dvdot_dv, nv));
        let dvdot_du = input_columns(ctx, motion, solver, &dq.u, nv);
        let flat: Vec<Expr> = [&dvdot_dq, &dvdot_dv, &dvdot_du].into_iter().flatten().flatten().copied().collect();
        (crate::outputs::op_counts(ctx, &flat).total(), dvdot_dq, dvdot_dv, dvdot_du)
    });
    let [plain, shared] = solves;
    let (_, dvdot_dq, dvdot_dv, dvdot_du) = if shared.0 < plain.0 { shared } else { plain };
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

/// Columns of `dQ` (one directional derivative of `Q` per coordinate), and
/// per tangent direction `(d Phi / d q~)^T Phi^-T Q`, which is `dPhi^T tau`
/// at `vdot = FD` (where `Phi^T tau = Q`, the equation that defines FD).
struct ForceColumns {
    q: Vec<Vec<Expr>>,
    v: Vec<Vec<Expr>>,
    u: Vec<Vec<Expr>>,
    q_extra: Vec<Vec<Expr>>,
}

impl ForceColumns {
    fn new(ctx: &mut Ctx, model: &Model, motion: &Motion, forces: &[Expr], dirs: &[HashMap<Sym, Expr>]) -> Self {
        let (v_dirs, u_dirs) = (seeds(ctx, model.nv(), Sym::V), seeds(ctx, model.nu(), Sym::U));
        ForceColumns {
            q: columns(ctx, forces, dirs),
            v: columns(ctx, forces, &v_dirs),
            u: columns(ctx, forces, &u_dirs),
            q_extra: map_rates_t(ctx, motion, forces, dirs),
        }
    }
}

/// Columns of `d FD / d q~` and `d FD / d v`: `dFD = M^-1 (dQ - dID)` at
/// `vdot = FD` with `M^-1 = Phi^-1 M_nu^-1 Phi^-T` and
/// `dID = Phi^T (d tau + M_nu dnu') + dPhi^T tau` ([`IdColumns`]): the local
/// accelerations change by `M_nu^-1 (Phi^-T (dQ - dPhi^T tau) - d tau) - dnu'`,
/// so `dnu'` (nonzero along a free joint's attitude) costs no solve, and a
/// column whose remaining right-hand side is structurally zero none at all.
fn forward_columns(
    ctx: &mut Ctx,
    motion: &Motion,
    dynamics: &DynamicsExprs<'_>,
    solver: Solver<'_>,
    id: &IdColumns,
    dq: &ForceColumns,
) -> (Vec<Vec<Expr>>, Vec<Vec<Expr>>) {
    let nv = dynamics.forward.len();
    let at_forward: HashMap<Sym, Expr> = (0..nv).map(|i| (Sym::A(i as u32), dynamics.forward[i])).collect();
    let flat: Vec<Expr> = [&id.q_local, &id.q_rate, &id.v_local, &id.v_rate].into_iter().flatten().flatten().copied().collect();
    let at_fd: Vec<Vec<Expr>> = ctx.subs_all(&flat, &at_forward).chunks(nv).map(<[Expr]>::to_vec).collect();
    let [q_local, q_rate, v_local, v_rate] = [0, 1, 2, 3].map(|k| &at_fd[k * nv..(k + 1) * nv]);
    let column = |ctx: &mut Ctx, dq: &[Expr], extra: Option<&[Expr]>, local: &[Expr], rate: &[Expr]| {
        let b: Vec<Expr> = match extra {
            Some(e) => dq.iter().zip(e).map(|(a, e)| ctx.sub(*a, *e)).collect(),
            None => dq.to_vec(),
        };
        let b = motion.local_force(ctx, &b);
        let rhs: Vec<Expr> = b.iter().zip(local).map(|(a, l)| ctx.sub(*a, *l)).collect();
        let x = solver.solve_or_zero(ctx, &rhs);
        let x: Vec<Expr> = x.iter().zip(rate).map(|(a, r)| ctx.sub(*a, *r)).collect();
        to_contract_rates(ctx, motion, x)
    };
    let q = (0..nv).map(|c| column(ctx, &dq.q[c], Some(&dq.q_extra[c]), &q_local[c], &q_rate[c])).collect();
    let v = (0..nv).map(|c| column(ctx, &dq.v[c], None, &v_local[c], &v_rate[c])).collect();
    (q, v)
}

/// Columns of `d ID / d q~` and `d ID / d v` in three parts:
/// `d ID = Phi^T (d tau + M_nu dnu') + dPhi^T tau`, `d tau` the derivative
/// of the local generalized forces at fixed local accelerations, `dnu'` that
/// of the local accelerations at fixed `vdot` (`d (Phi vdot + Phi' v)`), and
/// `dPhi^T tau` the coordinate map's own (both zero but at a free joint).
/// Kept apart because forward dynamics need `M_nu^-1 M_nu dnu' = dnu'`
/// without a solve.
pub struct IdColumns {
    /// Per tangent direction, `d tau / d q~` at fixed `nu'` (local, nv).
    pub q_local: Vec<Vec<Expr>>,
    /// Per tangent direction, `d nu' / d q~` at fixed `vdot` (local, nv).
    pub q_rate: Vec<Vec<Expr>>,
    /// Per tangent direction, `(d Phi / d q~)^T tau` (contract, nv).
    pub q_extra: Vec<Vec<Expr>>,
    /// Per velocity coordinate, `d tau / d v` at fixed `nu'` (local, nv).
    pub v_local: Vec<Vec<Expr>>,
    /// Per velocity coordinate, `d nu' / d v` at fixed `vdot` (local, nv).
    pub v_rate: Vec<Vec<Expr>>,
}

impl IdColumns {
    /// The contract columns `d ID / d q~`, `d ID / d v` (`m`: `M_nu`).
    pub fn contract(&self, ctx: &mut Ctx, motion: &Motion, m: &[Vec<Expr>]) -> (Vec<Vec<Expr>>, Vec<Vec<Expr>>) {
        let whole = |ctx: &mut Ctx, local: &[Expr], rate: &[Expr]| {
            let mut l = local.to_vec();
            add_mat_vec(ctx, &mut l, m, rate);
            motion.contract_force(ctx, &l)
        };
        let q = (0..self.q_local.len())
            .map(|c| {
                let l = whole(ctx, &self.q_local[c], &self.q_rate[c]);
                l.iter().zip(&self.q_extra[c]).map(|(a, b)| ctx.add(*a, *b)).collect()
            })
            .collect();
        let v = (0..self.v_local.len()).map(|c| whole(ctx, &self.v_local[c], &self.v_rate[c])).collect();
        (q, v)
    }
}

/// [`IdColumns`] (one `q~` column per tangent direction of `dirs`) by the
/// closed-form RNEA derivatives and the chain rule through the coordinate
/// maps (module docs): `d tau = d tau/d theta Phi dq~ + d tau/d nu dnu + M_nu dnu'`.
pub fn inverse_dynamics_columns(
    ctx: &mut Ctx,
    model: &Model,
    motion: &Motion,
    dynamics: &DynamicsExprs<'_>,
    dirs: &[HashMap<Sym, Expr>],
    rates: Rates,
) -> IdColumns {
    let nv = model.nv();
    let vdot: Vec<Expr> = (0..nv).map(|i| ctx.sym(Sym::A(i as u32))).collect();
    let nu_dot = motion.local_acceleration(ctx, &vdot);
    let nu = local_velocities(ctx, motion, nv);
    let params = ParamTable::new(ctx, model);
    let f_grav = super::gravity::Field::new(ctx, model, &params).wrenches(ctx, model, &params, motion);
    let rd = rnea_derivatives(ctx, motion, &nu_dot, f_grav.as_deref(), rates);
    let phi = coordinate_map(ctx, motion, &nu_dot);
    let tau_local = motion.local_force(ctx, dynamics.inverse);
    let (mut q_local, mut q_rate, mut q_extra) = (Vec::with_capacity(nv), Vec::with_capacity(nv), Vec::with_capacity(nv));
    for (c, seeds) in dirs.iter().enumerate() {
        let dnu = ctx.directional_all(&nu, seeds);
        let phi_c: Vec<Expr> = (0..nv).map(|r| phi[r][c]).collect();
        let mut local = mat_vec(ctx, &rd.dtau_dtheta, &phi_c);
        add_mat_vec(ctx, &mut local, &rd.dtau_dnu, &dnu);
        if let Some(fg) = &f_grav {
            // - sum J^T d f_ext: the central field's wrenches move with q
            let dfg: Vec<SV> = fg.iter().map(|w| sv(&ctx.directional_all(w, seeds))).collect();
            let dtau = super::forces::projected_loads(ctx, motion, &dfg, nv);
            local = local.iter().zip(&dtau).map(|(a, b)| ctx.sub(*a, *b)).collect();
        }
        q_local.push(local);
        q_rate.push(ctx.directional_all(&nu_dot, seeds));
        q_extra.push(map_rate_t(ctx, motion, &phi, &tau_local, seeds));
    }
    let (mut v_local, mut v_rate) = (Vec::with_capacity(nv), Vec::with_capacity(nv));
    for k in 0..nv {
        let dnu = ctx.diff_all(&nu, Sym::V(k as u32));
        v_local.push(mat_vec(ctx, &rd.dtau_dnu, &dnu));
        v_rate.push(ctx.diff_all(&nu_dot, Sym::V(k as u32)));
    }
    IdColumns { q_local, q_rate, q_extra, v_local, v_rate }
}

/// `Phi = d nu' / d vdot` (nv x nv, block-diagonal by joint).
fn coordinate_map(ctx: &mut Ctx, motion: &Motion, nu_dot: &[Expr]) -> Vec<Vec<Expr>> {
    let mut phi = vec![vec![ctx.zero(); nu_dot.len()]; nu_dot.len()];
    for link in &motion.links {
        for &r in &link.v_index {
            for &c in &link.v_index {
                phi[r][c] = ctx.diff(nu_dot[r], Sym::A(c as u32));
            }
        }
    }
    phi
}

/// `(d Phi / d q~)^T tau` along the tangent direction `seeds` (zero but at a free joint).
fn map_rate_t(
    ctx: &mut Ctx,
    motion: &Motion,
    phi: &[Vec<Expr>],
    tau: &[Expr],
    seeds: &HashMap<Sym, Expr>,
) -> Vec<Expr> {
    let mut out = vec![ctx.zero(); tau.len()];
    for link in &motion.links {
        for &k in &link.v_index {
            for &r in &link.v_index {
                let d = ctx.directional_all(&[phi[r][k]], seeds)[0];
                if !ctx.is_zero(d) {
                    let t = ctx.mul(d, tau[r]);
                    out[k] = ctx.add(out[k], t);
                }
            }
        }
    }
    out
}

/// Per tangent direction of `dirs`, `(d Phi / d q~)^T Phi^-T tau` for
/// contract generalized forces `tau` ([`map_rate_t`] of the local ones).
fn map_rates_t(ctx: &mut Ctx, motion: &Motion, tau: &[Expr], dirs: &[HashMap<Sym, Expr>]) -> Vec<Vec<Expr>> {
    let nv = tau.len();
    let vdot: Vec<Expr> = (0..nv).map(|i| ctx.sym(Sym::A(i as u32))).collect();
    let nu_dot = motion.local_acceleration(ctx, &vdot);
    let phi = coordinate_map(ctx, motion, &nu_dot);
    let local = motion.local_force(ctx, tau);
    dirs.iter().map(|seeds| map_rate_t(ctx, motion, &phi, &local, seeds)).collect()
}

/// `M_nu^-1` from the `L^T D L` factors, by [`Ltdl::solve`] and
/// [`Ltdl::inverse_columns`] or, `shared`, by their variants that collect
/// the products of equal entries of `L` ([`Ltdl::solve_shared`]).
#[derive(Clone, Copy)]
struct Solver<'a> {
    factors: &'a Ltdl,
    shared: bool,
}

impl Solver<'_> {
    fn solve(self, ctx: &mut Ctx, b: &[Expr]) -> Vec<Expr> {
        if self.shared { self.factors.solve_shared(ctx, b) } else { self.factors.solve(ctx, b) }
    }

    fn inverse_columns(self, ctx: &mut Ctx, cols: &[usize]) -> Vec<Vec<Expr>> {
        if self.shared { self.factors.inverse_columns_shared(ctx, cols) } else { self.factors.inverse_columns(ctx, cols) }
    }

    /// `M_nu^-1 b`, structurally zero (no operations) when `b` is.
    fn solve_or_zero(self, ctx: &mut Ctx, b: &[Expr]) -> Vec<Expr> {
        if b.iter().all(|x| ctx.is_zero(*x)) {
            return b.to_vec();
        }
        self.solve(ctx, b)
    }
}

/// `nu` of every joint, indexed like `v`.
fn local_velocities(ctx: &Ctx, motion: &Motion, nv: usize) -> Vec<Expr> {
    let mut out = vec![ctx.zero(); nv];
    for link in &motion.links {
        for (&k, e) in link.v_index.iter().zip(&link.nu) {
            out[k] = *e;
        }
    }
    out
}

/// `A x`, skipping structurally zero entries of `x`.
fn mat_vec(ctx: &mut Ctx, a: &[Vec<Expr>], x: &[Expr]) -> Vec<Expr> {
    let mut out = vec![ctx.zero(); a.len()];
    add_mat_vec(ctx, &mut out, a, x);
    out
}

/// `y += A x`, skipping structurally zero entries of `x`.
fn add_mat_vec(ctx: &mut Ctx, y: &mut [Expr], a: &[Vec<Expr>], x: &[Expr]) {
    let nz: Vec<usize> = (0..x.len()).filter(|&k| !ctx.is_zero(x[k])).collect();
    if nz.is_empty() {
        return;
    }
    for (r, out) in y.iter_mut().enumerate() {
        let mut terms = vec![*out];
        for &k in &nz {
            terms.push(ctx.mul(a[r][k], x[k]));
        }
        *out = ctx.sum(&terms);
    }
}

fn sv(x: &[Expr]) -> SV {
    [x[0], x[1], x[2], x[3], x[4], x[5]]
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

/// `d vdot / d u = M^-1 dQ/du` (nv x nu), from the columns of `dQ/du`: by
/// one solve per column, or, where a column is local `c e_k` (an input
/// acting on one coordinate), as `c` times column `k` of `M_nu^-1` built
/// symmetrically ([`Ltdl::inverse_columns`]) or, where every input acts on
/// one coordinate, row by row ([`Ltdl::inverse_by_rows`]); the one with
/// fewer operations.
fn input_columns(ctx: &mut Ctx, motion: &Motion, solver: Solver<'_>, dq_du: &[Vec<Expr>], nv: usize) -> Vec<Vec<Expr>> {
    let rhs: Vec<Vec<Expr>> = dq_du.iter().map(|col| motion.local_force(ctx, col)).collect();
    let solved: Vec<Vec<Expr>> = rhs.iter().map(|b| solve_local(ctx, motion, solver, b)).collect();
    let single = |b: &[Expr]| {
        let mut nz = b.iter().enumerate().filter(|(_, x)| !ctx.is_zero(**x));
        match (nz.next(), nz.next()) {
            (Some((k, &c)), None) => Some((k, c)),
            _ => None,
        }
    };
    let units: Vec<Option<(usize, Expr)>> = rhs.iter().map(|b| single(b)).collect();
    let mut ks: Vec<usize> = units.iter().flatten().map(|&(k, _)| k).collect();
    ks.sort_unstable();
    ks.dedup();
    if ks.len() < 2 {
        return transpose(ctx, &solved, nv);
    }
    let inv = solver.inverse_columns(ctx, &ks);
    let by_inverse: Vec<Vec<Expr>> = units
        .iter()
        .zip(&solved)
        .map(|(u, x)| match u {
            Some((k, c)) => {
                let col = &inv[ks.binary_search(k).expect("k collected above")];
                let x: Vec<Expr> = col.iter().map(|e| ctx.mul(*c, *e)).collect();
                to_contract_rates(ctx, motion, x)
            }
            None => x.clone(),
        })
        .collect();
    let ops = |ctx: &Ctx, cols: &[Vec<Expr>]| crate::outputs::op_counts(ctx, &cols.concat()).total();
    let mut best = if ops(ctx, &by_inverse) < ops(ctx, &solved) { by_inverse } else { solved };
    if let Some(by_rows) = by_rows_of_inverse(ctx, motion, solver, &units)
        && ops(ctx, &by_rows) < ops(ctx, &best)
    {
        best = by_rows;
    }
    transpose(ctx, &best, nv)
}

/// `d vdot / d u` as [`input_columns`]'s columns of `M_nu^-1` taken from
/// [`Ltdl::inverse_by_rows`] where every input acts on one coordinate
/// (none: some input does not).
fn by_rows_of_inverse(
    ctx: &mut Ctx,
    motion: &Motion,
    solver: Solver<'_>,
    units: &[Option<(usize, Expr)>],
) -> Option<Vec<Vec<Expr>>> {
    let units: Vec<(usize, Expr)> = units.iter().copied().collect::<Option<_>>()?;
    let inv = solver.factors.inverse_by_rows(ctx);
    let cols = units.into_iter().map(|(k, c)| {
        let x: Vec<Expr> = inv[k].iter().map(|e| ctx.mul(c, *e)).collect();
        to_contract_rates(ctx, motion, x)
    });
    Some(cols.collect())
}

/// `Phi^-1 M_nu^-1 b` for a local right-hand side `b` (`M^-1 = Phi^-1 M_nu^-1 Phi^-T`
/// for the contract `M = Phi^T M_nu Phi`).
fn solve_local(ctx: &mut Ctx, motion: &Motion, solver: Solver<'_>, b: &[Expr]) -> Vec<Expr> {
    let x = solver.solve(ctx, b);
    to_contract_rates(ctx, motion, x)
}

/// `Phi^-1 x`: local accelerations `x` in contract coordinates.
fn to_contract_rates(ctx: &mut Ctx, motion: &Motion, mut x: Vec<Expr>) -> Vec<Expr> {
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

#[cfg(test)]
#[path = "derivatives_tests.rs"]
mod tests;
