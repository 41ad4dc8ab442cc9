//! Gravity, the one place the algorithms take it from (docs/model-format.md,
//! "Orbit environment"):
//!
//! - uniform gravity `g` is a fictitious acceleration `a_0 = [0; -g]` of the
//!   base (RBDA §5.3), and its potential is `-m g . r_S`;
//! - a central field (`[gravity] central`) acts on every body at its own
//!   centre of mass `r` (inertial frame): the point-mass force
//!   `-mu m r/|r|^3`, the J2 force about the inertial z axis, and the
//!   gravity-gradient torque `3 mu/|r|^5 (r x I_c r)` about the CoM. These are
//!   wrenches per link (at `F_JO`'s origin, `F_JO` axes, like the loads); with
//!   them `a_0 = 0`. Its potential is the matching
//!   `-mu m/|r| + mu m J2 R^2 (3 z^2/|r|^2 - 1)/(2 |r|^3)
//!    - mu/(2 |r|^3) (tr I_c - 3 r^T I_c r/|r|^2)`.
//!
//! The second-order term's own force (of relative size `I/(m |r|^2)`, 1e-14
//! in low orbit) is not applied, as the contract says: only the torque.

use super::direct::DirectModel;
use super::motion::{Link, Motion};
use super::params::ParamTable;
use super::spatial::{SV, join};
use crate::model::{CentralGravity, Model, ParamRef};
use crate::symbolic::{Ctx, Expr, M3, V3};

/// The model's gravity field as expressions.
pub enum Field {
    /// Uniform gravity (zero in free space), inertial frame.
    Uniform(V3),
    /// A central body at the inertial origin.
    Central(Central),
}

/// The central field's parameters as expressions.
pub struct Central {
    mu: Expr,
    /// `mu J2 R^2`, when J2 is given.
    mu_j2_r2: Option<Expr>,
    gradient: bool,
}

/// A body's centre of mass in the field: `r` (inertial), `|r|^-1` and `d`.
struct AtCom {
    r: V3,
    inv_r: Expr,
    /// The CoM in `F_JO` coordinates, `com - child_point`.
    d: V3,
}

impl Field {
    /// The field of `model`; symbolic parameters stay symbols.
    pub fn new(ctx: &mut Ctx, model: &Model, params: &ParamTable) -> Field {
        match model.central_gravity {
            None => Field::Uniform(params.vec3(ctx, model, ParamRef::Gravity)),
            Some(c) => Field::Central(Central::new(ctx, model, params, &c)),
        }
    }

    /// `a_0`: the base's fictitious acceleration, `[0; -g]` (RBDA §5.3); zero in a central field.
    pub fn base_acceleration(&self, ctx: &mut Ctx) -> SV {
        match self {
            Field::Uniform(g) => join(ctx.v3_zero(), ctx.v_neg(*g)),
            Field::Central(_) => ctx.sv_zero(),
        }
    }

    /// The central field's wrench on every link (`F_JO` origin and axes),
    /// or `None` for uniform gravity (it is in `a_0`).
    pub fn wrenches(&self, ctx: &mut Ctx, model: &Model, params: &ParamTable, motion: &Motion) -> Option<Vec<SV>> {
        let Field::Central(c) = self else { return None };
        Some(motion.links.iter().map(|link| c.wrench(ctx, model, params, link)).collect())
    }

    /// The potential of one link's body; `m_rs` is `m r_S` (inertial).
    pub fn potential(&self, ctx: &mut Ctx, model: &Model, params: &ParamTable, link: &Link, m_rs: V3) -> Expr {
        match self {
            Field::Uniform(g) => {
                let weight = ctx.dot(*g, m_rs);
                ctx.neg(weight)
            }
            Field::Central(c) => c.potential(ctx, model, params, link),
        }
    }
}

impl Central {
    fn new(ctx: &mut Ctx, model: &Model, params: &ParamTable, c: &CentralGravity) -> Central {
        let mu = params.get(ctx, model, ParamRef::GravityMu);
        let mu_j2_r2 = c.j2.map(|_| {
            let j2 = params.get(ctx, model, ParamRef::J2Coefficient);
            let radius = params.get(ctx, model, ParamRef::J2Radius);
            let r2 = ctx.powi(radius, 2);
            ctx.product(&[mu, j2, r2])
        });
        Central { mu, mu_j2_r2, gradient: c.gradient }
    }

    fn at_com(ctx: &mut Ctx, model: &Model, params: &ParamTable, link: &Link) -> AtCom {
        let com = params.vec3(ctx, model, |k| ParamRef::Com(link.body, k));
        let d = ctx.v_sub(com, link.child_point);
        let rd = ctx.mat_vec(&link.rot, d);
        let r = ctx.v_add(link.origin, rd);
        let r2 = ctx.dot(r, r);
        let rn = ctx.sqrt(r2);
        let inv_r = ctx.powi(rn, -1);
        let name = &model.bodies[link.body].name;
        ctx.name(inv_r, format!("inv_r_{name}"));
        AtCom { r, inv_r, d }
    }

    /// `[n; f]` at `F_JO`'s origin: `f = R^T m a(r)`, `n = d x f + tau_gg`.
    fn wrench(&self, ctx: &mut Ctx, model: &Model, params: &ParamTable, link: &Link) -> SV {
        let at = Self::at_com(ctx, model, params, link);
        let m = params.get(ctx, model, ParamRef::Mass(link.body));
        let a = self.acceleration(ctx, &at);
        let ma = ctx.v_scale(m, a);
        let f = ctx.mat_t_vec(&link.rot, ma);
        let mut n = ctx.cross(at.d, f);
        if self.gradient {
            let i_c = params.inertia(ctx, model, link.body);
            let tau = self.gradient_torque(ctx, &link.rot, &i_c, &at);
            n = ctx.v_add(n, tau);
        }
        join(n, f)
    }

    /// `-mu r/|r|^3` plus J2: `-3/2 mu J2 R^2/|r|^5 [x (1 - 5 z^2/|r|^2), y (..), z (3 - 5 z^2/|r|^2)]`
    /// (Vallado eq. 8-30).
    fn acceleration(&self, ctx: &mut Ctx, at: &AtCom) -> V3 {
        let inv_r3 = ctx.powi(at.inv_r, 3);
        let k = ctx.mul(self.mu, inv_r3);
        let mut a = ctx.v_scale(k, at.r);
        a = ctx.v_neg(a);
        if let Some(c) = self.mu_j2_r2 {
            let inv_r2 = ctx.powi(at.inv_r, 2);
            let z2 = ctx.powi(at.r[2], 2);
            let s = ctx.product(&[z2, inv_r2]);
            let five_s = ctx.scale(5.0, s);
            let one = ctx.one();
            let xy = ctx.sub(one, five_s);
            let three = ctx.num(3.0);
            let zf = ctx.sub(three, five_s);
            let inv_r5 = ctx.powi(at.inv_r, 5);
            let k = ctx.product(&[c, inv_r5]);
            let k = ctx.scale(-1.5, k);
            let j2 = [ctx.product(&[k, xy, at.r[0]]), ctx.product(&[k, xy, at.r[1]]), ctx.product(&[k, zf, at.r[2]])];
            a = ctx.v_add(a, j2);
        }
        a
    }

    /// `3 mu/|r|^5 (r_l x I_c r_l)` with `r_l = R^T r` (link axes).
    fn gradient_torque(&self, ctx: &mut Ctx, rot: &M3, i_c: &M3, at: &AtCom) -> V3 {
        let r_l = ctx.mat_t_vec(rot, at.r);
        let ir = ctx.mat_vec(i_c, r_l);
        let c = ctx.cross(r_l, ir);
        let inv_r5 = ctx.powi(at.inv_r, 5);
        let k = ctx.mul(self.mu, inv_r5);
        let k = ctx.scale(3.0, k);
        ctx.v_scale(k, c)
    }

    fn potential(&self, ctx: &mut Ctx, model: &Model, params: &ParamTable, link: &Link) -> Expr {
        let at = Self::at_com(ctx, model, params, link);
        let m = params.get(ctx, model, ParamRef::Mass(link.body));
        let point = ctx.product(&[self.mu, m, at.inv_r]);
        let mut terms = vec![ctx.neg(point)];
        let inv_r2 = ctx.powi(at.inv_r, 2);
        let inv_r3 = ctx.powi(at.inv_r, 3);
        if let Some(c) = self.mu_j2_r2 {
            // mu m J2 R^2 (3 z^2/|r|^2 - 1) / (2 |r|^3)
            let z2 = ctx.powi(at.r[2], 2);
            let s = ctx.product(&[z2, inv_r2]);
            let three_s = ctx.scale(3.0, s);
            let one = ctx.one();
            let p2 = ctx.sub(three_s, one);
            let t = ctx.product(&[c, m, p2, inv_r3]);
            terms.push(ctx.scale(0.5, t));
        }
        if self.gradient {
            // -mu/(2|r|^3) (tr I_c - 3 r_l^T I_c r_l/|r|^2)
            let i_c = params.inertia(ctx, model, link.body);
            let r_l = ctx.mat_t_vec(&link.rot, at.r);
            let ir = ctx.mat_vec(&i_c, r_l);
            let rir = ctx.dot(r_l, ir);
            let q = ctx.product(&[rir, inv_r2]);
            let three_q = ctx.scale(3.0, q);
            let tr = ctx.sum(&[i_c[0][0], i_c[1][1], i_c[2][2]]);
            let bracket = ctx.sub(tr, three_q);
            let t = ctx.product(&[self.mu, inv_r3, bracket]);
            terms.push(ctx.scale(-0.5, t));
        }
        ctx.sum(&terms)
    }
}

/// Per-link external forces plus the central field's wrenches, if any.
pub fn with_wrenches(ctx: &mut Ctx, f_ext: &[SV], gravity: Option<&[SV]>) -> Vec<SV> {
    match gravity {
        None => f_ext.to_vec(),
        Some(g) => f_ext.iter().zip(g).map(|(f, w)| ctx.sv_add(*f, *w)).collect(),
    }
}

/// The direct model's `h` with the central field's generalized forces,
/// `h -= sum_b J_b^T f_b`: the direct model has only uniform gravity of its own.
pub fn add_to_direct(ctx: &mut Ctx, motion: &Motion, gravity: Option<&[SV]>, direct: &mut DirectModel) {
    let Some(g) = gravity else { return };
    let local = super::forces::projected_loads(ctx, motion, g, direct.bias.len());
    let q = motion.contract_force(ctx, &local);
    for (h, q) in direct.bias.iter_mut().zip(q) {
        *h = ctx.sub(*h, q);
    }
}
