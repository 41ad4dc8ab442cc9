//! Linearization of `xdot = f(x, u)` for control, from symbolic derivatives
//! of the DAG (not finite differences).
//!
//! Tangent-space form. A quaternion has 4 coordinates but 3 degrees of
//! freedom, so `A` is written on the tangent state
//! `x~ = [dq~, v]` of dimension `2 nv`: revolute, prismatic and free-joint
//! position coordinates are perturbed directly, and each quaternion `q0` by a
//! 3-parameter attitude error `dtheta` in the child frame,
//! `q = q0 ⊗ [dtheta / 2, 1]` (right perturbation, first order). Then
//! `dtheta' = omega + 1/2 dtheta x omega`, so at `dtheta = 0`
//! `d dtheta' / d dtheta = -1/2 [omega]x` and `d dtheta' / d omega = 1`,
//! and `d vdot / d dtheta = (d vdot / d q) (d q / d dtheta)` with
//! `d q / d dtheta = 1/2 [qs 1 + [qv]x ; -qv^T]`. The matrices are usable
//! by LQR as they are; `A` for `x = [q, v]` itself would be rank-deficient.

use crate::model::Model;
use crate::symbolic::{Ctx, Expr, Sym};

/// Symbolic Jacobians of the forward dynamics.
pub struct Jacobians {
    /// `d vdot / d q`, nv x nq.
    pub dvdot_dq: Vec<Vec<Expr>>,
    /// `d vdot / d v`, nv x nv.
    pub dvdot_dv: Vec<Vec<Expr>>,
    /// `d vdot / d u`, nv x nu.
    pub dvdot_du: Vec<Vec<Expr>>,
}

impl Jacobians {
    /// Derivatives of the forward dynamics `vdot` with respect to every `q[i]`, `v[i]` and `u[i]`.
    pub fn new(ctx: &mut Ctx, vdot: &[Expr], nq: usize, nv: usize, nu: usize) -> Jacobians {
        let jac = |ctx: &mut Ctx, n: usize, sym: fn(u32) -> Sym| -> Vec<Vec<Expr>> {
            let cols: Vec<Vec<Expr>> = (0..n).map(|k| ctx.diff_all(vdot, sym(k as u32))).collect();
            (0..vdot.len()).map(|r| (0..n).map(|c| cols[c][r]).collect()).collect()
        };
        Jacobians { dvdot_dq: jac(ctx, nq, Sym::Q), dvdot_dv: jac(ctx, nv, Sym::V), dvdot_du: jac(ctx, nu, Sym::U) }
    }

    /// All entries, row-major: `dvdot_dq`, then `dvdot_dv`, then `dvdot_du`.
    pub fn flat(&self) -> Vec<Expr> {
        self.dvdot_dq.iter().chain(&self.dvdot_dv).chain(&self.dvdot_du).flatten().copied().collect()
    }
}

/// Dense row-major matrices `A` (2nv x 2nv) and `B` (2nv x nu) in the tangent form.
#[derive(Debug, Clone, PartialEq)]
pub struct TangentLinearization {
    /// `A = d x~' / d x~` on the tangent state `x~ = [dq~, v]`, 2nv x 2nv.
    pub a: Vec<Vec<f64>>,
    /// `B = d x~' / d u`, 2nv x nu.
    pub b: Vec<Vec<f64>>,
}

/// Assemble `A`, `B` at `(q, v)` from the values of [`Jacobians::flat`].
pub fn tangent_form(model: &Model, q: &[f64], v: &[f64], jac_values: &[f64]) -> TangentLinearization {
    let (nq, nv, nu) = (model.nq(), model.nv(), model.nu());
    let dq = |r: usize, c: usize| jac_values[r * nq + c];
    let dv = |r: usize, c: usize| jac_values[nv * nq + r * nv + c];
    let du = |r: usize, c: usize| jac_values[nv * nq + nv * nv + r * nu + c];

    // E = d q / d dq~ (nq x nv) and the rows of d dq~' / d [dq~, v].
    let mut e = vec![vec![0.0; nv]; nq];
    let mut a = vec![vec![0.0; 2 * nv]; 2 * nv];
    for (qi, vi) in direct_pairs(model) {
        e[qi][vi] = 1.0;
        a[vi][nv + vi] = 1.0;
    }
    for (q0, v0) in model.quaternion_slots() {
        let [x, y, z, w] = [q[q0], q[q0 + 1], q[q0 + 2], q[q0 + 3]];
        // d q / d dtheta = 1/2 [w 1 + [qv]x ; -qv^T]
        let block = [[w, -z, y], [z, w, -x], [-y, x, w], [-x, -y, -z]];
        for (r, row) in block.iter().enumerate() {
            for (c, val) in row.iter().enumerate() {
                e[q0 + r][v0 + c] = 0.5 * val;
            }
        }
        // d dtheta' / d dtheta = -1/2 [omega]x, d dtheta' / d omega = 1
        let om = [v[v0], v[v0 + 1], v[v0 + 2]];
        let skew = [[0.0, -om[2], om[1]], [om[2], 0.0, -om[0]], [-om[1], om[0], 0.0]];
        for r in 0..3 {
            for c in 0..3 {
                a[v0 + r][v0 + c] = -0.5 * skew[r][c];
            }
            a[v0 + r][nv + v0 + r] = 1.0;
        }
    }
    for r in 0..nv {
        for c in 0..nv {
            a[nv + r][c] = (0..nq).map(|k| dq(r, k) * e[k][c]).sum();
            a[nv + r][nv + c] = dv(r, c);
        }
    }
    let mut b = vec![vec![0.0; nu]; 2 * nv];
    for (r, row) in b[nv..].iter_mut().enumerate() {
        for (c, entry) in row.iter_mut().enumerate() {
            *entry = du(r, c);
        }
    }
    TangentLinearization { a, b }
}

/// Apply a tangent perturbation `dq~` (length nv) to `q`: the inverse of the
/// chart used by [`tangent_form`] (`q0 ⊗ exp(dtheta / 2)` for quaternions).
pub fn retract(model: &Model, q: &[f64], dq: &[f64]) -> Vec<f64> {
    let mut out = q.to_vec();
    for (qi, vi) in direct_pairs(model) {
        out[qi] += dq[vi];
    }
    for (q0, v0) in model.quaternion_slots() {
        let th = [dq[v0], dq[v0 + 1], dq[v0 + 2]];
        let angle = (th[0] * th[0] + th[1] * th[1] + th[2] * th[2]).sqrt();
        let (sh, ch) = (angle * 0.5).sin_cos();
        let k = if angle > 1e-300 { sh / angle } else { 0.5 };
        let d = [th[0] * k, th[1] * k, th[2] * k, ch];
        let p = [out[q0], out[q0 + 1], out[q0 + 2], out[q0 + 3]];
        // Hamilton product p ⊗ d, scalar-last
        let prod = [
            p[3] * d[0] + d[3] * p[0] + p[1] * d[2] - p[2] * d[1],
            p[3] * d[1] + d[3] * p[1] + p[2] * d[0] - p[0] * d[2],
            p[3] * d[2] + d[3] * p[2] + p[0] * d[1] - p[1] * d[0],
            p[3] * d[3] - p[0] * d[0] - p[1] * d[1] - p[2] * d[2],
        ];
        out[q0..q0 + 4].copy_from_slice(&prod);
    }
    out
}

/// Per velocity index `k`, the seeds of the tangent direction `k` for
/// [`Ctx::directional_all`]: `q[i]` moves by 1 for a coordinate perturbed
/// directly; a quaternion moves along column `c` of
/// `d q / d dtheta = 1/2 [qs 1 + [qv]x ; -qv^T]` (the chart of [`tangent_form`]).
pub fn tangent_directions(ctx: &mut Ctx, model: &Model) -> Vec<rustc_hash::FxHashMap<Sym, Expr>> {
    let mut dirs = vec![rustc_hash::FxHashMap::default(); model.nv()];
    for (qi, vi) in direct_pairs(model) {
        dirs[vi].insert(Sym::Q(qi as u32), ctx.one());
    }
    for (q0, v0) in model.quaternion_slots() {
        let [x, y, z, w] = [0, 1, 2, 3].map(|k| ctx.sym(Sym::Q((q0 + k) as u32)));
        let [nx, ny, nz] = [x, y, z].map(|e| ctx.neg(e));
        let block = [[w, nz, y], [z, w, nx], [ny, x, w], [nx, ny, nz]];
        for (r, row) in block.iter().enumerate() {
            for (c, val) in row.iter().enumerate() {
                let half = ctx.scale(0.5, *val);
                dirs[v0 + c].insert(Sym::Q((q0 + r) as u32), half);
            }
        }
    }
    dirs
}

/// `d dq~' / d [dq~, v]` at `dq~ = 0`, nv x 2nv: the tangent rates of
/// [`tangent_form`] (`v` for direct coordinates, `omega + 1/2 dtheta x omega`
/// for quaternion errors).
pub fn tangent_rate_rows(ctx: &mut Ctx, model: &Model) -> Vec<Vec<Expr>> {
    let nv = model.nv();
    let mut a = vec![vec![ctx.zero(); 2 * nv]; nv];
    for (_, vi) in direct_pairs(model) {
        a[vi][nv + vi] = ctx.one();
    }
    for (_, v0) in model.quaternion_slots() {
        let om = [0, 1, 2].map(|k| ctx.sym(Sym::V((v0 + k) as u32)));
        let half = om.map(|w| ctx.scale(0.5, w));
        let neg_half = om.map(|w| ctx.scale(-0.5, w));
        // -1/2 [omega]x
        let rows = [
            [None, Some(half[2]), Some(neg_half[1])],
            [Some(neg_half[2]), None, Some(half[0])],
            [Some(half[1]), Some(neg_half[0]), None],
        ];
        for (r, row) in rows.iter().enumerate() {
            for (c, e) in row.iter().enumerate() {
                if let Some(e) = e {
                    a[v0 + r][v0 + c] = *e;
                }
            }
            a[v0 + r][nv + v0 + r] = ctx.one();
        }
    }
    a
}

/// `(q index, v index)` of every coordinate perturbed directly: all but the
/// quaternions and their rates, in order, one to one (joint-model facts).
fn direct_pairs(model: &Model) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for (joint, s) in model.joints.iter().zip(model.joint_slots()) {
        let m = joint.kind.model();
        let skip_q = |k: &usize| m.quaternion_at().is_some_and(|at| (at..at + 4).contains(k));
        let skip_v = |k: &usize| m.quaternion_rate_at().is_some_and(|at| (at..at + 3).contains(k));
        let qs = (0..m.q_names().len()).filter(|k| !skip_q(k));
        let vs = (0..m.v_names().len()).filter(|k| !skip_v(k));
        out.extend(qs.zip(vs).map(|(a, b)| (s.q + a, s.v + b)));
    }
    out
}
