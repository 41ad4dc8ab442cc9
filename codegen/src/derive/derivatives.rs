//! Partial derivatives of the dynamics on the tangent state (the chart of
//! docs/model-format.md, "Linearization"; [`super::linearize`]).
//!
//! Inverse dynamics `ID(q, v, vdot) = Phi^T tau(q, nu, nu')` (RNEA in local
//! coordinates, `nu = Phi v`, `nu' = Phi vdot + Phi' v`) is differentiated in
//! closed form along the recursion ([`super::rnea_derivatives`], Carpentier &
//! Mansard, RSS 2018), then carried to the contract coordinates by the chain
//! rule through the joint models' coordinate maps (`Phi`, `Phi' v`, which
//! only the free joint makes depend on `q`), whose small expressions are
//! differentiated symbolically. The central gravity field's wrenches, the
//! only applied forces of `ID` that depend on `q`, are differentiated in
//! forward mode and carried inward like loads. Forward dynamics then follow
//! from `ID(q, v, FD(q, v, u)) = Q(q, v, u)`: `d FD = M^-1 (dQ - dID)` at
//! `vdot = FD`, solved with the `L^T D L` factors of the mass matrix that the
//! direct forward dynamics already computes (shared nodes, so CSE computes
//! them once); `dQ` (inputs, springs, dampers, loads) is forward mode.

use rustc_hash::FxHashMap as HashMap;

use super::linearize::{tangent_directions, tangent_rate_rows};
use super::ltdl::Ltdl;
use super::motion::Motion;
use super::params::ParamTable;
use super::rnea_derivatives::rnea_derivatives;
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
    let (nv, nu) = (model.nv(), model.nu());
    let dirs = tangent_directions(ctx, model);
    // Columns: one directional derivative of the whole vector per coordinate.
    let (v_dirs, u_dirs) = (seeds(ctx, nv, Sym::V), seeds(ctx, nu, Sym::U));
    let (did_dq, did_dv) = inverse_dynamics_columns(ctx, model, motion, dynamics, &dirs);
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

/// Columns of `d ID / d q~` (one per tangent direction of `dirs`) and of
/// `d ID / d v`, by the closed-form RNEA derivatives and the chain rule
/// through the coordinate maps (module docs):
/// `d ID = Phi^T (d tau/d theta Phi dq~ + d tau/d nu dnu + M_nu dnu') + dPhi^T tau`.
pub fn inverse_dynamics_columns(
    ctx: &mut Ctx,
    model: &Model,
    motion: &Motion,
    dynamics: &DynamicsExprs<'_>,
    dirs: &[HashMap<Sym, Expr>],
) -> (Vec<Vec<Expr>>, Vec<Vec<Expr>>) {
    let nv = model.nv();
    let vdot: Vec<Expr> = (0..nv).map(|i| ctx.sym(Sym::A(i as u32))).collect();
    let nu_dot = motion.local_acceleration(ctx, &vdot);
    let nu = local_velocities(ctx, motion, nv);
    let params = ParamTable::new(ctx, model);
    let f_grav = super::gravity::Field::new(ctx, model, &params).wrenches(ctx, model, &params, motion);
    let rd = rnea_derivatives(ctx, motion, &nu_dot, f_grav.as_deref());
    // Phi = d nu' / d vdot, block-diagonal by joint
    let mut phi = vec![vec![ctx.zero(); nv]; nv];
    for link in &motion.links {
        for &r in &link.v_index {
            for &c in &link.v_index {
                phi[r][c] = ctx.diff(nu_dot[r], Sym::A(c as u32));
            }
        }
    }
    let tau_local = motion.local_force(ctx, dynamics.inverse);
    let m = dynamics.m_local;
    let mut cols_q = Vec::with_capacity(nv);
    for (c, seeds) in dirs.iter().enumerate() {
        let dnu = ctx.directional_all(&nu, seeds);
        let dnu_dot = ctx.directional_all(&nu_dot, seeds);
        let phi_c: Vec<Expr> = (0..nv).map(|r| phi[r][c]).collect();
        let mut local = mat_vec(ctx, &rd.dtau_dtheta, &phi_c);
        add_mat_vec(ctx, &mut local, &rd.dtau_dnu, &dnu);
        add_mat_vec(ctx, &mut local, m, &dnu_dot);
        if let Some(fg) = &f_grav {
            // - sum J^T d f_ext: the central field's wrenches move with q
            let dfg: Vec<SV> = fg.iter().map(|w| sv(&ctx.directional_all(w, seeds))).collect();
            let dtau = super::forces::projected_loads(ctx, motion, &dfg, nv);
            local = local.iter().zip(&dtau).map(|(a, b)| ctx.sub(*a, *b)).collect();
        }
        let mut col = motion.contract_force(ctx, &local);
        // + (d Phi / d q~_c)^T tau
        for link in &motion.links {
            for &k in &link.v_index {
                for &r in &link.v_index {
                    let d = ctx.directional_all(&[phi[r][k]], seeds)[0];
                    if !ctx.is_zero(d) {
                        let t = ctx.mul(d, tau_local[r]);
                        col[k] = ctx.add(col[k], t);
                    }
                }
            }
        }
        cols_q.push(col);
    }
    let mut cols_v = Vec::with_capacity(nv);
    for k in 0..nv {
        let dnu = ctx.diff_all(&nu, Sym::V(k as u32));
        let dnu_dot = ctx.diff_all(&nu_dot, Sym::V(k as u32));
        let mut local = mat_vec(ctx, &rd.dtau_dnu, &dnu);
        add_mat_vec(ctx, &mut local, m, &dnu_dot);
        cols_v.push(motion.contract_force(ctx, &local));
    }
    (cols_q, cols_v)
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
