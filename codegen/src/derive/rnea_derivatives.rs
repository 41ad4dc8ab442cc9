//! Analytical derivatives of inverse dynamics (Carpentier & Mansard, RSS
//! 2018, "Analytical Derivatives of Rigid Body Dynamics Algorithms"; the
//! reference implementation is Pinocchio's `computeRNEADerivatives`,
//! `src/algorithm/rnea-derivatives.hxx`, whose names are used here).
//!
//! World-frame formulation: every spatial quantity of a link is expressed in
//! the inertial frame (`o` prefix), so a joint's motion moves its subtree
//! rigidly and the derivative of any subtree quantity is a spatial cross
//! product with the joint's column `J = X_{0,i} S`. A forward pass forms per
//! column the partial derivatives of the velocity and acceleration, a
//! backward pass the composite inertia `oYcrb`, its variation `doYcrb` and
//! the composite force; each entry of the derivative matrices is then one or
//! two 6-vector dot products. In all `O(n)` spatial operations per link plus
//! `O(n^2)` dot products.
//!
//! The derivatives are of the local-coordinate RNEA of [`super::rnea`],
//! `tau(theta, nu, nu')`, with respect to `theta`, the displacement of each
//! joint along each column of its `S` (`X_i -> (1 - theta [S_k]x) X_i`), and
//! to the local velocities `nu`; `d tau / d nu' = M_nu` (CRBA). Applied
//! forces `f_ext` are taken as fixed in their link's frame; their own
//! dependence on `q` is the caller's (`super::derivatives`).

use super::motion::Motion;
use super::spatial::{Rbi, SM, SV, Xform};
use crate::symbolic::{Ctx, Expr};

/// Partial derivatives of the local inverse dynamics, nv x nv, rows `tau_nu`.
pub struct RneaDerivatives {
    /// `d tau / d theta`: columns are displacements along the columns of `S`.
    pub dtau_dtheta: Vec<Vec<Expr>>,
    /// `d tau / d nu`.
    pub dtau_dnu: Vec<Vec<Expr>>,
}

/// Per column of a link's `S`: the forward-pass quantities (world frame).
struct Columns {
    /// `J = X_{0,i} S` (a column of the world-frame Jacobian).
    j: Vec<SV>,
    /// `dVdq = v_parent x J`.
    dvdq: Vec<SV>,
    /// `dAdq = a_gf_parent x J + v_parent x dVdq`.
    dadq: Vec<SV>,
    /// `dAdv = v_i x J + dVdq`.
    dadv: Vec<SV>,
}

/// Per column of a link's `S`: the backward-pass quantities (world frame).
struct Forces {
    /// `dFda = Ycrb J`.
    dfda: Vec<SV>,
    /// `dYtJ = doYcrb^T J`.
    dytj: Vec<SV>,
    /// `dFdq = doYcrb dVdq + Ycrb dAdq + J x* F` (the last term once the row is formed).
    dfdq: Vec<SV>,
    /// `dFdv = doYcrb J + Ycrb dAdv`.
    dfdv: Vec<SV>,
}

/// The composite (subtree) quantities a link passes to its parent.
struct Composite {
    /// `oYcrb`: composite inertia about the inertial origin.
    y: Rbi,
    /// `doYcrb`: its variation (see [`variation`]).
    dy: SM,
    /// `of`: the force the subtree needs, `sum (I a_gf + v x* I v - f_ext)`.
    f: SV,
}

/// `d tau / d theta` and `d tau / d nu` for local accelerations `nu_dot` and
/// applied forces `f_ext` (per link, `F_JO` coordinates, or none).
pub fn rnea_derivatives(ctx: &mut Ctx, motion: &Motion, nu_dot: &[Expr], f_ext: Option<&[SV]>) -> RneaDerivatives {
    let nv = nu_dot.len();
    let (cols, mut comp) = forward_pass(ctx, motion, nu_dot, f_ext);
    let subtree = subtrees(motion);
    let mut out =
        RneaDerivatives { dtau_dtheta: vec![vec![ctx.zero(); nv]; nv], dtau_dnu: vec![vec![ctx.zero(); nv]; nv] };
    let mut forces: Vec<Option<Forces>> = (0..motion.links.len()).map(|_| None).collect();
    for (i, link) in motion.links.iter().enumerate().rev() {
        let c = &cols[i];
        let Composite { y, dy, f } = &comp[i];
        let dfda: Vec<SV> = c.j.iter().map(|j| ctx.rbi_mul(y, *j)).collect();
        let dytj: Vec<SV> = c.j.iter().map(|j| ctx.sm_t_vec(dy, *j)).collect();
        let mut dfdq = Vec::with_capacity(c.j.len());
        let mut dfdv = Vec::with_capacity(c.j.len());
        for k in 0..c.j.len() {
            // dFdq = doYcrb dVdq + Ycrb dAdq                    (rnea-derivatives.hxx, backward step)
            let a = ctx.sm_vec(dy, c.dvdq[k]);
            let b = ctx.rbi_mul(y, c.dadq[k]);
            dfdq.push(ctx.sv_add(a, b));
            // dFdv = doYcrb J + Ycrb dAdv
            let a = ctx.sm_vec(dy, c.j[k]);
            let b = ctx.rbi_mul(y, c.dadv[k]);
            dfdv.push(ctx.sv_add(a, b));
        }
        forces[i] = Some(Forces { dfda, dytj, dfdq, dfdv });
        fill_rows(ctx, motion, i, &subtree[i], &cols, &forces, &mut out);
        let own = forces[i].as_mut().expect("set above");
        for (d, j) in own.dfdq.iter_mut().zip(&c.j) {
            // dFdq += J x* F: the subtree's force turns with it
            let turn = ctx.cross_force(*j, *f);
            *d = ctx.sv_add(*d, turn);
        }
        if let Some(p) = link.parent {
            // oYcrb_p += oYcrb_i, doYcrb_p += doYcrb_i, of_p += of_i
            let (y, dy, f) = (comp[i].y, comp[i].dy, comp[i].f);
            comp[p].y = ctx.rbi_add(&comp[p].y, &y);
            comp[p].dy = ctx.sm_add(&comp[p].dy, &dy);
            comp[p].f = ctx.sv_add(comp[p].f, f);
        }
    }
    out
}

/// Entries of link `i`'s rows for the columns of its subtree, and of its
/// subtree's rows for `i`'s columns.
fn fill_rows(
    ctx: &mut Ctx,
    motion: &Motion,
    i: usize,
    subtree: &[usize],
    cols: &[Columns],
    forces: &[Option<Forces>],
    out: &mut RneaDerivatives,
) {
    let link = &motion.links[i];
    let c = &cols[i];
    for &d in subtree {
        let fd = forces[d].as_ref().expect("a descendant is done before its ancestors");
        for (kd, &col) in motion.links[d].v_index.iter().enumerate() {
            for (k, &row) in link.v_index.iter().enumerate() {
                // d tau_i / d q_d = J_i^T dFdq_d, d tau_i / d v_d = J_i^T dFdv_d
                out.dtau_dtheta[row][col] = ctx.sv_dot(c.j[k], fd.dfdq[kd]);
                out.dtau_dnu[row][col] = ctx.sv_dot(c.j[k], fd.dfdv[kd]);
            }
        }
        if d == i {
            continue;
        }
        for (kd, &row) in motion.links[d].v_index.iter().enumerate() {
            for (k, &col) in link.v_index.iter().enumerate() {
                // d tau_d / d q_i = dFda_d^T dAdq_i + dYtJ_d^T dVdq_i
                let a = ctx.sv_dot(fd.dfda[kd], c.dadq[k]);
                let b = ctx.sv_dot(fd.dytj[kd], c.dvdq[k]);
                out.dtau_dtheta[row][col] = ctx.add(a, b);
                // d tau_d / d v_i = dFda_d^T dAdv_i + dYtJ_d^T J_i
                let a = ctx.sv_dot(fd.dfda[kd], c.dadv[k]);
                let b = ctx.sv_dot(fd.dytj[kd], c.j[k]);
                out.dtau_dnu[row][col] = ctx.add(a, b);
            }
        }
    }
}

/// Forward pass: world-frame velocities, accelerations, columns and the
/// per-body inertia, variation and force (`Composite` before accumulation).
fn forward_pass(ctx: &mut Ctx, motion: &Motion, nu_dot: &[Expr], f_ext: Option<&[SV]>) -> (Vec<Columns>, Vec<Composite>) {
    let n = motion.links.len();
    let mut ov: Vec<SV> = Vec::with_capacity(n);
    let mut oa_gf: Vec<SV> = Vec::with_capacity(n);
    let mut cols = Vec::with_capacity(n);
    let mut comp = Vec::with_capacity(n);
    for (i, link) in motion.links.iter().enumerate() {
        let (v_p, a_p) = match link.parent {
            Some(p) => (ov[p], oa_gf[p]),
            None => (ctx.sv_zero(), motion.a0),
        };
        // X_{i,0}: inertial coordinates to F_JO (E = R_{I,JO}^T, r = origin)
        let x0 = Xform { e: ctx.transpose(&link.rot), r: link.origin };
        // J = X_{0,i} S
        let j: Vec<SV> = link.s.iter().map(|s| ctx.x_motion_back(&x0, *s)).collect();
        // v_i = v_p + J nu;  a_i = a_p + J nu' + v_i x J nu         (RBDA table 5.1, world frame)
        let mut vj = ctx.sv_zero();
        let mut v = v_p;
        let mut a = a_p;
        for ((col, &k), nu) in j.iter().zip(&link.v_index).zip(&link.nu) {
            let t = ctx.sv_scale(*nu, *col);
            vj = ctx.sv_add(vj, t);
            let t = ctx.sv_scale(nu_dot[k], *col);
            a = ctx.sv_add(a, t);
        }
        v = ctx.sv_add(v, vj);
        let coriolis = ctx.cross_motion(v, vj);
        a = ctx.sv_add(a, coriolis);
        let mut dvdq = Vec::with_capacity(j.len());
        let mut dadq = Vec::with_capacity(j.len());
        let mut dadv = Vec::with_capacity(j.len());
        for col in &j {
            // dVdq = v_p x J; dAdq = a_gf_p x J + v_p x dVdq; dAdv = v_i x J + dVdq
            let dv = ctx.cross_motion(v_p, *col);
            let aj = ctx.cross_motion(a_p, *col);
            let vdv = ctx.cross_motion(v_p, dv);
            dadq.push(ctx.sv_add(aj, vdv));
            let dj = ctx.cross_motion(v, *col);
            dadv.push(ctx.sv_add(dj, dv));
            dvdq.push(dv);
        }
        // oI = X_{i,0}^T I X_{i,0}; oh = oI v; of = oI a_gf + v x* oh - f_ext
        let y = ctx.rbi_back(&x0, &link.inertia);
        let h = ctx.rbi_mul(&y, v);
        let ia = ctx.rbi_mul(&y, a);
        let gyro = ctx.cross_force(v, h);
        let mut f = ctx.sv_add(ia, gyro);
        if let Some(fe) = f_ext {
            let fe0 = ctx.x_force_back(&x0, fe[i]);
            f = ctx.sv_sub(f, fe0);
        }
        let dy = variation(ctx, &y, v, h);
        cols.push(Columns { j, dvdq, dadq, dadv });
        comp.push(Composite { y, dy, f });
        ov.push(v);
        oa_gf.push(a);
    }
    (cols, comp)
}

/// `doY x = v x* (I x) - I (v x x) + x x* h` with `h = I v`: the rate of
/// change of `I v` and of `I` carried by the velocity `v` (Pinocchio's
/// `Inertia::variation` plus `addForceCrossMatrix(oh)`), by columns.
fn variation(ctx: &mut Ctx, y: &Rbi, v: SV, h: SV) -> SM {
    let (z, o) = (ctx.zero(), ctx.one());
    let mut cols = [[z; 6]; 6];
    for (k, col) in cols.iter_mut().enumerate() {
        let mut e = [z; 6];
        e[k] = o;
        let ie = ctx.rbi_mul(y, e);
        let a = ctx.cross_force(v, ie);
        let ve = ctx.cross_motion(v, e);
        let b = ctx.rbi_mul(y, ve);
        let c = ctx.cross_force(e, h);
        let ab = ctx.sv_sub(a, b);
        *col = ctx.sv_add(ab, c);
    }
    [0, 1, 2, 3, 4, 5].map(|r| [0, 1, 2, 3, 4, 5].map(|c| cols[c][r]))
}

/// Per link, the links of its subtree (itself first), parents before children.
fn subtrees(motion: &Motion) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new(); motion.links.len()];
    for k in 0..motion.links.len() {
        for a in motion.chain(k) {
            out[a].push(k);
        }
    }
    for s in &mut out {
        s.sort_unstable();
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::derive::linearize::tangent_directions;
    use crate::derive::{DeriveOptions, derive_with};
    use crate::model::Model;
    use crate::symbolic::{Ctx, Env, Expr, Sym, Tape};

    /// The bundled models (models/*.toml).
    fn bundled() -> Vec<(String, Model)> {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .expect("models/ exists")
            .map(|e| e.expect("readable entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml") && p.file_name().is_some_and(|n| n != "Cargo.toml"))
            .collect();
        files.sort();
        assert!(files.len() >= 7, "expected the bundled models in {}", dir.display());
        files.iter().map(|f| (f.display().to_string(), crate::model::load_file(f).expect("bundled model loads"))).collect()
    }

    /// Forward-mode `d ID / d q~` and `d ID / d v` of the unrolled RNEA, row-major.
    fn forward_mode(ctx: &mut Ctx, model: &Model, inverse: &[Expr]) -> Vec<Expr> {
        let nv = model.nv();
        let dirs = tangent_directions(ctx, model);
        let cq: Vec<Vec<Expr>> = dirs.iter().map(|s| ctx.directional_all(inverse, s)).collect();
        let cv: Vec<Vec<Expr>> = (0..nv).map(|k| ctx.diff_all(inverse, Sym::V(k as u32))).collect();
        let mut out = Vec::new();
        for cols in [&cq, &cv] {
            out.extend((0..nv).flat_map(|r| cols.iter().map(move |c| c[r])));
        }
        out
    }

    fn lcg(state: &mut u64) -> f64 {
        *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// Closed-form `d ID / d q~`, `d ID / d v` (through `derivatives`) agree with
    /// forward mode over the unrolled RNEA on random states of every bundled model.
    #[test]
    fn closed_form_matches_forward_mode_on_bundled_models() {
        for (name, model) in bundled() {
            let mut d = derive_with(&model, &DeriveOptions { derivatives: true, ..Default::default() });
            let der = d.derivatives.take().expect("asked for");
            let mut closed: Vec<Expr> = der.did_dq.iter().flatten().copied().collect();
            closed.extend(der.did_dv.iter().flatten());
            let inverse = d.inverse_dynamics.clone();
            let forward = forward_mode(&mut d.ctx, &model, &inverse);
            let p: Vec<f64> = d.params.iter().map(|p| p.value).collect();
            let (tape_c, tape_f) = (Tape::new(&d.ctx, &closed), Tape::new(&d.ctx, &forward));
            let mut seed = 0x5eed_u64 ^ name.len() as u64;
            for _ in 0..3 {
                let mut q: Vec<f64> = (0..model.nq()).map(|_| lcg(&mut seed)).collect();
                for (j, s) in model.joints.iter().zip(model.joint_slots()) {
                    if let Some(at) = j.kind.quaternion_at() {
                        let quat = &mut q[s.q + at..s.q + at + 4];
                        let n = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
                        quat.iter_mut().for_each(|x| *x /= n);
                    }
                }
                let v: Vec<f64> = (0..model.nv()).map(|_| lcg(&mut seed)).collect();
                let a: Vec<f64> = (0..model.nv()).map(|_| lcg(&mut seed)).collect();
                let env = Env { q: &q, v: &v, p: &p, a: &a, ..Default::default() };
                let (xc, xf) = (tape_c.eval(&env), tape_f.eval(&env));
                let scale = 1.0 + xf.iter().map(|x| x.abs()).sum::<f64>() / xf.len().max(1) as f64;
                for (k, (c, f)) in xc.iter().zip(&xf).enumerate() {
                    let ok = c.is_finite() && f.is_finite() && (c - f).abs() <= 1e-9 * scale;
                    assert!(ok, "{name}: entry {k} of [dID/dq~; dID/dv]: closed form {c}, forward mode {f}");
                }
            }
        }
    }
}
