//! Energy, momentum and centre of mass of the system, from the spatial
//! velocities and poses of [`Motion`] (O(n)).

use super::forces::spring_potential;
use super::gravity::Field;
use super::motion::Motion;
use super::params::ParamTable;
use super::spatial::split;
use crate::model::Model;
use crate::symbolic::{Ctx, Expr, V3};

/// Energies, momenta and centre of mass of the whole system, from the state's velocities.
pub struct Energies {
    /// `T = 1/2 sum v_i . I_i v_i`.
    pub kinetic: Expr,
    /// Gravity ([`Field::potential`]) and springs.
    pub potential: Expr,
    /// Total linear momentum, inertial frame.
    pub linear_momentum: V3,
    /// Total angular momentum about the inertial origin, inertial frame.
    pub angular_momentum: V3,
    /// System centre of mass, inertial frame.
    pub com: V3,
}

impl Energies {
    /// Sums over the links of `motion` (built with [`Frame::State`](super::motion::Frame::State), so that momenta include the root translation rates).
    pub fn new(ctx: &mut Ctx, model: &Model, params: &ParamTable, motion: &Motion) -> Energies {
        let field = Field::new(ctx, model, params);
        let half = ctx.num(0.5);
        let (mut kinetic, mut potential) = (Vec::new(), spring_potential(ctx, model, params));
        let (mut lin, mut ang, mut first, mut mass) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for link in &motion.links {
            let b = &link.inertia;
            let momentum = ctx.rbi_mul(b, link.vel);
            let vm = ctx.sv_dot(link.vel, momentum);
            kinetic.push(ctx.mul(half, vm));
            // Centre of mass: o + R (h / m), so m r_S = m o + R h.
            let m_o = ctx.v_scale(b.m, link.origin);
            let rh = ctx.mat_vec(&link.rot, b.h);
            let m_rs = ctx.v_add(m_o, rh);
            potential.push(field.potential(ctx, model, params, link, m_rs));
            // [n; l] at F_JO's origin -> inertial: l_w = R l, n_w = R n + o x l_w
            let (n, l) = split(momentum);
            let l_w = ctx.mat_vec(&link.rot, l);
            let n_rot = ctx.mat_vec(&link.rot, n);
            let o_l = ctx.cross(link.origin, l_w);
            lin.push(l_w);
            ang.push(ctx.v_add(n_rot, o_l));
            first.push(m_rs);
            mass.push(b.m);
        }
        let total = ctx.sum(&mass);
        let inv_total = ctx.powi(total, -1);
        let sum3 = |ctx: &mut Ctx, xs: &[V3]| [0, 1, 2].map(|k| ctx.sum(&xs.iter().map(|x| x[k]).collect::<Vec<_>>()));
        let first = sum3(ctx, &first);
        Energies {
            kinetic: ctx.sum(&kinetic),
            potential: ctx.sum(&potential),
            linear_momentum: sum3(ctx, &lin),
            angular_momentum: sum3(ctx, &ang),
            com: ctx.v_scale(inv_total, first),
        }
    }
}
