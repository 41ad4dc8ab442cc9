//! Analytical derivatives of inverse dynamics (Carpentier & Mansard, RSS
//! 2018, "Analytical Derivatives of Rigid Body Dynamics Algorithms"; the
//! reference implementation is Pinocchio's `computeRNEADerivatives`,
//! `src/algorithm/rnea-derivatives.hxx`, whose names are used here).
//!
//! Pinocchio writes every quantity in the inertial frame; each of its
//! equations is a spatial cross product, an inertia action or a dot product,
//! all frame-covariant, so here each is written in the `F_JO` coordinates of
//! [`super::motion`], where `S` is a unit column and the velocities,
//! accelerations, composite inertias (CRBA) and forces (RNEA) are already in
//! the DAG. A joint's motion moves its subtree rigidly, so the derivative of
//! any subtree quantity is a cross product with the joint's column. A forward
//! pass forms per column the partial derivatives of the velocity and
//! acceleration; a backward pass the composite inertia `Ycrb`, its rate `C`
//! and momentum `H` (`doYcrb x = C x + x x* H`) and per column the force
//! derivatives, which are carried inward like CRBA's `F = Ycrb S`; each entry
//! is then one or two 6-vector dot products.
//!
//! The derivatives are of the local-coordinate RNEA of [`super::rnea`],
//! `tau(theta, nu, nu')`, with respect to `theta`, the displacement of each
//! joint along each column of its `S` (`X_i -> (1 - theta [S_k]x) X_i`), and
//! to the local velocities `nu`; `d tau / d nu' = M_nu` (CRBA). Applied
//! forces `f_ext` are taken as fixed in their link's frame; their own
//! dependence on `q` is the caller's (`super::derivatives`).

use super::crba::{back_stages, force_back, rbi_back};
use super::motion::Motion;
use super::rnea::{body_force, link_acceleration};
use super::spatial::{Rbi, SV, Xform};
use crate::symbolic::{Ctx, Expr};

/// Partial derivatives of the local inverse dynamics, nv x nv, rows `tau_nu`.
pub struct RneaDerivatives {
    /// `d tau / d theta`: columns are displacements along the columns of `S`.
    pub dtau_dtheta: Vec<Vec<Expr>>,
    /// `d tau / d nu`.
    pub dtau_dnu: Vec<Vec<Expr>>,
}

/// Per column of a link's `S`, forward pass (the link's coordinates).
struct Columns {
    /// `dVdq = v_parent x S`.
    dvdq: Vec<SV>,
    /// `dAdq = a_parent x S + v_parent x dVdq` (`a` with gravity, `a_gf`).
    dadq: Vec<SV>,
    /// `dAdv = v_i x S + dVdq`.
    dadv: Vec<SV>,
}

/// Per column of `S`, backward pass, in the coordinates of the link being
/// processed (carried inward with `X^T`).
#[derive(Clone, Copy)]
struct Forces {
    /// `dFda = Ycrb S` (CRBA's `F`).
    dfda: SV,
    /// `dYtJ = doYcrb^T S = C S - S x* H`.
    dytj: SV,
    /// `dFdq = doYcrb dVdq + Ycrb dAdq + S x* F` (the last term once the own rows are formed).
    dfdq: SV,
    /// `dFdv = doYcrb S + Ycrb dAdv`.
    dfdv: SV,
}

/// What a subtree passes to its parent (link coordinates).
#[derive(Clone, Copy)]
struct Composite {
    /// `Ycrb`: the composite inertia.
    y: Rbi,
    /// [`Rates::PerBody`]: `C = sum (v x* I - I v x)`, the bodies' inertia
    /// rates ([`Ctx::rbi_rate`]). [`Rates::Composite`]: `R`, the same sum
    /// with `w`, the bodies' velocity relative to this link, in place of `v`
    /// (the rate of `Ycrb`'s coordinates, zero for a rigid subtree), and
    /// `C = rate(Ycrb, v_i) + R`.
    r: Rbi,
    /// `H = sum I v`, the momentum.
    h: SV,
    /// `F = sum (I a_gf + v x* I v - f_ext)`, RNEA's force.
    f: SV,
}

/// How the bodies' inertia rates `C` of a subtree are summed: two ways to
/// the same value, whose costs differ with the model (numeric inertias make
/// the per-body rates cheap, symbolic ones the composite).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Rates {
    /// Each body's rate, carried inward like an inertia.
    PerBody,
    /// `rate(Ycrb, v_i)` plus the relative rate `R`, carried inward.
    Composite,
}

/// `d tau / d theta` and `d tau / d nu` for local accelerations `nu_dot` and
/// applied forces `f_ext` (per link, `F_JO` coordinates, or none).
pub fn rnea_derivatives(
    ctx: &mut Ctx,
    motion: &Motion,
    nu_dot: &[Expr],
    f_ext: Option<&[SV]>,
    rates: Rates,
) -> RneaDerivatives {
    let nv = nu_dot.len();
    let (cols, mut comp) = forward_pass(ctx, motion, nu_dot, f_ext, rates);
    let subtree = subtrees(motion);
    // CRBA's stages of `X^T` (one plane rotation where the joint's mounting
    // turns about its own axis): the composite inertias and `Ycrb S` are then
    // CRBA's own nodes, and every other carried quantity takes the cheaper stage
    let back: Vec<Vec<Xform>> = motion.links.iter().map(|l| back_stages(ctx, &l.x)).collect();
    let mut out =
        RneaDerivatives { dtau_dtheta: vec![vec![ctx.zero(); nv]; nv], dtau_dnu: vec![vec![ctx.zero(); nv]; nv] };
    // Per velocity index, its column's `Forces` in the current link's coordinates.
    let mut carried: Vec<Option<Forces>> = vec![None; nv];
    for (i, link) in motion.links.iter().enumerate().rev() {
        let own: Vec<Forces> = if link.s.is_empty() {
            Vec::new()
        } else {
            let c = match rates {
                Rates::PerBody => comp[i].r,
                Rates::Composite => {
                    // C = v_i x* Ycrb - Ycrb v_i x + R
                    let rate = ctx.rbi_rate(&comp[i].y, link.vel);
                    ctx.rbi_add(&rate, &comp[i].r)
                }
            };
            (0..link.s.len()).map(|k| column_forces(ctx, &comp[i], &c, link.s[k], &cols[i], k)).collect()
        };
        fill_rows(ctx, motion, i, &subtree[i], &cols[i], &own, &carried, &mut out);
        for (k, (f, &col)) in own.into_iter().zip(&link.v_index).enumerate() {
            // dFdq += S x* F: the subtree's force turns with it
            let turn = ctx.cross_force(link.s[k], comp[i].f);
            carried[col] = Some(Forces { dfdq: ctx.sv_add(f.dfdq, turn), ..f });
        }
        if let Some(p) = link.parent {
            carry_inward(ctx, motion, (i, p), (&subtree[i], &back[i]), rates, &mut carried, &mut comp);
        }
    }
    out
}

/// Carry link `i`'s subtree to its parent `p`: its columns' `Forces` and
/// the `Composite` sums, through `X_i^T` (its stages `back`).
fn carry_inward(
    ctx: &mut Ctx,
    motion: &Motion,
    (i, p): (usize, usize),
    (subtree, back): (&[usize], &[Xform]),
    rates: Rates,
    carried: &mut [Option<Forces>],
    comp: &mut [Composite],
) {
    let link = &motion.links[i];
    for &d in subtree {
        for &col in &motion.links[d].v_index {
            let f = carried[col].expect("set when its link was processed");
            let [dfda, dytj, dfdq, dfdv] = [f.dfda, f.dytj, f.dfdq, f.dfdv].map(|x| force_back(ctx, back, x));
            carried[col] = Some(Forces { dfda, dytj, dfdq, dfdv });
        }
    }
    // Ycrb_p += X^T Ycrb X (CRBA); R_p += X^T (R + rate(Ycrb, v_J)) X;
    // H_p += X^T H; F_p += X^T F (RNEA)
    let Composite { y, mut r, h, f } = comp[i];
    if rates == Rates::Composite {
        let joint_rate = ctx.rbi_rate(&y, link.v_joint);
        r = ctx.rbi_add(&r, &joint_rate);
    }
    let y = rbi_back(ctx, back, &y);
    comp[p].y = ctx.rbi_add(&comp[p].y, &y);
    if !is_zero_rbi(ctx, &r) {
        let r = rbi_back(ctx, back, &r);
        comp[p].r = ctx.rbi_add(&comp[p].r, &r);
    }
    let h = force_back(ctx, back, h);
    comp[p].h = ctx.sv_add(comp[p].h, h);
    let f = force_back(ctx, back, f);
    comp[p].f = ctx.sv_add(comp[p].f, f);
}

/// Is every entry of `b` structurally zero?
fn is_zero_rbi(ctx: &Ctx, b: &Rbi) -> bool {
    std::iter::once(&b.m).chain(&b.h).chain(b.i.iter().flatten()).all(|e| ctx.is_zero(*e))
}

/// The backward-pass vectors of column `k` of a link with composite `comp`
/// and bodies' rate `c`.
fn column_forces(ctx: &mut Ctx, comp: &Composite, c: &Rbi, s: SV, cols: &Columns, k: usize) -> Forces {
    let Composite { y, h, .. } = comp;
    // dFda = Ycrb S                                         (rnea-derivatives.hxx, backward step)
    let dfda = ctx.rbi_mul(y, s);
    // dYtJ = doYcrb^T S = C S - S x* H
    let cs = ctx.rbi_mul(c, s);
    let sh = ctx.cross_force(s, *h);
    let dytj = ctx.sv_sub(cs, sh);
    // dFdv = doYcrb S + Ycrb dAdv
    let ya = ctx.rbi_mul(y, cols.dadv[k]);
    let dys = ctx.sv_add(cs, sh);
    let dfdv = ctx.sv_add(dys, ya);
    // dFdq = doYcrb dVdq + Ycrb dAdq
    let cv = ctx.rbi_mul(c, cols.dvdq[k]);
    let vh = ctx.cross_force(cols.dvdq[k], *h);
    let ya = ctx.rbi_mul(y, cols.dadq[k]);
    let dyv = ctx.sv_add(cv, vh);
    let dfdq = ctx.sv_add(dyv, ya);
    Forces { dfda, dytj, dfdq, dfdv }
}

/// Entries of link `i`'s rows for the columns of its subtree, and of its
/// subtree's rows for `i`'s columns (`carried`: the descendants' columns in
/// `i`'s coordinates; `own`: `i`'s, before the turn term).
#[allow(clippy::too_many_arguments)]
fn fill_rows(
    ctx: &mut Ctx,
    motion: &Motion,
    i: usize,
    subtree: &[usize],
    cols: &Columns,
    own: &[Forces],
    carried: &[Option<Forces>],
    out: &mut RneaDerivatives,
) {
    let link = &motion.links[i];
    for &d in subtree {
        for (kd, &col) in motion.links[d].v_index.iter().enumerate() {
            let fd = if d == i { own[kd] } else { carried[col].expect("a descendant is done before its ancestors") };
            for (k, &row) in link.v_index.iter().enumerate() {
                // d tau_i / d q_d = S_i^T dFdq_d, d tau_i / d v_d = S_i^T dFdv_d
                out.dtau_dtheta[row][col] = ctx.sv_dot(link.s[k], fd.dfdq);
                out.dtau_dnu[row][col] = ctx.sv_dot(link.s[k], fd.dfdv);
            }
            if d == i {
                continue;
            }
            for (k, &c) in link.v_index.iter().enumerate() {
                // d tau_d / d q_i = dFda_d^T dAdq_i + dYtJ_d^T dVdq_i
                let a = ctx.sv_dot(fd.dfda, cols.dadq[k]);
                let b = ctx.sv_dot(fd.dytj, cols.dvdq[k]);
                out.dtau_dtheta[col][c] = ctx.add(a, b);
                // d tau_d / d v_i = dFda_d^T dAdv_i + dYtJ_d^T S_i
                let a = ctx.sv_dot(fd.dfda, cols.dadv[k]);
                let b = ctx.sv_dot(fd.dytj, link.s[k]);
                out.dtau_dnu[col][c] = ctx.add(a, b);
            }
        }
    }
}

/// Forward pass: per link the columns' velocity and acceleration
/// derivatives, and the body's inertia, rate, momentum and force (the
/// `Composite` before accumulation). Written as [`super::rnea`] writes it,
/// so that the shared nodes are the same.
fn forward_pass(
    ctx: &mut Ctx,
    motion: &Motion,
    nu_dot: &[Expr],
    f_ext: Option<&[SV]>,
    rates: Rates,
) -> (Vec<Columns>, Vec<Composite>) {
    let n = motion.links.len();
    let mut acc: Vec<SV> = Vec::with_capacity(n);
    let mut cols = Vec::with_capacity(n);
    let mut comp = Vec::with_capacity(n);
    for (i, link) in motion.links.iter().enumerate() {
        // v_p, a_p in the link's coordinates: X_i v_p, X_i a_p
        let (v_p, a_p) = match link.parent {
            Some(p) => (ctx.jx_motion(&link.x, motion.links[p].vel), ctx.jx_motion(&link.x, acc[p])),
            None => (ctx.sv_zero(), ctx.jx_motion(&link.x, motion.a0)),
        };
        acc.push(link_acceleration(ctx, link, a_p, nu_dot));
        let mut c = Columns { dvdq: Vec::new(), dadq: Vec::new(), dadv: Vec::new() };
        for s in &link.s {
            // dVdq = v_p x S; dAdq = a_p x S + v_p x dVdq; dAdv = v_i x S + dVdq
            let dv = ctx.cross_motion(v_p, *s);
            let as_ = ctx.cross_motion(a_p, *s);
            let vdv = ctx.cross_motion(v_p, dv);
            c.dadq.push(ctx.sv_add(as_, vdv));
            let vs = ctx.cross_motion(link.vel, *s);
            c.dadv.push(ctx.sv_add(vs, dv));
            c.dvdq.push(dv);
        }
        cols.push(c);
        let f = body_force(ctx, link, acc[i], f_ext.map(|fe| fe[i]));
        let iv = ctx.rbi_mul(&link.inertia, link.vel);
        let r = match rates {
            Rates::PerBody => ctx.rbi_rate(&link.inertia, link.vel),
            Rates::Composite => {
                let zero = ctx.zero();
                Rbi { m: zero, h: [zero; 3], i: [[zero; 3]; 3] }
            }
        };
        comp.push(Composite { y: link.inertia, r, h: iv, f });
    }
    (cols, comp)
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
    use super::Rates;
    use crate::derive::derivatives::{DynamicsExprs, inverse_dynamics_columns};
    use crate::derive::linearize::tangent_directions;
    use crate::derive::motion::{Frame, Motion};
    use crate::derive::params::ParamTable;
    use crate::derive::{crba, derive};
    use crate::model::Model;
    use crate::symbolic::{Ctx, Env, Expr, Sym, Tape};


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

    /// Closed-form `d ID / d q~`, `d ID / d v` (row-major) with `rates`, through
    /// the chain rule of `derivatives`; the motion, `M_nu` and `ID` are those
    /// `derive` made (the same nodes, rebuilt).
    fn closed_form(ctx: &mut Ctx, model: &Model, inverse: &[Expr], rates: Rates) -> Vec<Expr> {
        let params = ParamTable::new(ctx, model);
        let motion = Motion::new(ctx, model, &params, Frame::Dynamics);
        let m_local = crba::crba(ctx, &motion, model.nv());
        let of = DynamicsExprs { inverse, forces: &[], forward: &[], m_local: &m_local };
        let dirs = tangent_directions(ctx, model);
        let (cq, cv) = inverse_dynamics_columns(ctx, model, &motion, &of, &dirs, rates).contract(ctx, &motion, &m_local);
        let mut out = Vec::new();
        for cols in [&cq, &cv] {
            out.extend((0..model.nv()).flat_map(|r| cols.iter().map(move |c| c[r])));
        }
        out
    }

    /// Closed-form `d ID / d q~`, `d ID / d v`, both ways of summing the
    /// inertia rates, agree with forward mode over the unrolled RNEA on
    /// random states of every bundled model.
    #[test]
    fn closed_form_matches_forward_mode_on_bundled_models() {
        for (name, model) in crate::derive::tests::bundled_models() {
            let mut d = derive(&model);
            let inverse = d.inverse_dynamics.clone();
            let mut closed = closed_form(&mut d.ctx, &model, &inverse, Rates::PerBody);
            closed.extend(closed_form(&mut d.ctx, &model, &inverse, Rates::Composite));
            let mut forward = forward_mode(&mut d.ctx, &model, &inverse);
            forward.extend(forward.clone());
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
