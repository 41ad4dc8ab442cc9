//! Derivations from a validated [`Model`] to symbolic equations of motion,
//! one algorithm per file, all on the shared kinematics of [`motion`]:
//!
//! - [`motion`]: joint models (`crate::joint`), transforms, velocities and
//!   poses of every link, once; `coords`: contract vs local velocities;
//! - [`crba`]: `M` by the composite-rigid-body algorithm (RBDA table 6.2);
//! - [`rnea`]: `h = ID(q, v, 0)` and inverse dynamics (RBDA table 5.1);
//! - [`aba`]: forward dynamics by the articulated-body algorithm (RBDA table 7.1);
//! - [`reactions`]: joint reactions (thesis §2.4); [`energy`], [`bodies`];
//! - [`gravity`]: uniform gravity (as `a_0`) or the central field's wrenches
//!   on every body, and the potential of either;
//! - [`direct`]: the thesis's partial-velocity model (ch. 4), only when asked
//!   ([`DeriveOptions::direct`]), for display and as a cross-check.

pub mod aba;
mod blocks;
pub mod bodies;
mod coords;
pub mod crba;
pub mod derivatives;
pub mod direct;
pub mod direct_kinematics;
pub mod energy;
pub mod forces;
pub mod gravity;
pub mod linearize;
mod ltdl;
pub mod motion;
pub mod params;
pub mod reactions;
pub mod rnea;
pub mod rnea_derivatives;
pub mod spatial;

use crate::model::{Model, Parameter};
use crate::symbolic::{Ctx, Expr, Sym};
pub use bodies::BodyOutputs;
pub use direct::DirectModel;
use ltdl::Ltdl;
use motion::Motion;
use params::ParamTable;

/// What to derive beyond the default set.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DeriveOptions {
    /// Also derive the thesis's direct (partial-velocity) model, O(n^2..3).
    pub direct: bool,
    /// Also derive the partial derivatives of the dynamics ([`derivatives`]), O(n^2).
    pub derivatives: bool,
}

/// Everything derived for one model, as expressions in one [`Ctx`].
///
/// Free symbols: `Sym::Q(i)` for `q[i]`, `Sym::V(i)` for `v[i]`, `Sym::U(i)`
/// for `u[i]`, `Sym::P(i)` for `params[i]` (in [`Derived::params`] order) and
/// `Sym::A(i)` for `vdot[i]` (inverse dynamics).
pub struct Derived {
    /// The arena every expression below lives in.
    pub ctx: Ctx,
    /// The model derived.
    pub model: Model,
    /// Symbolic parameters (fields of the generated `Params`), in `Sym::P` order.
    pub params: Vec<Parameter>,
    /// `M(q)` by CRBA, nv x nv, symmetric (both triangles share nodes).
    pub mass_matrix: Vec<Vec<Expr>>,
    /// `h(q, v) = ID(q, v, 0)` by RNEA: Coriolis, centrifugal, gyroscopic and gravity terms (nv).
    pub bias: Vec<Expr>,
    /// `Q(q, v, u)`: joint inputs, springs, dampers and loads (nv).
    pub generalized_forces: Vec<Expr>,
    /// `vdot` by CRBA and the sparse `L^T D L` of `M` that follows the tree (RBDA §6.5) (nv).
    pub forward_dynamics: Vec<Expr>,
    /// `vdot` by the articulated-body algorithm (nv), thesis ch. 5.
    pub forward_dynamics_recursive: Vec<Expr>,
    /// `ID(q, v, vdot) = M vdot + h` by recursive Newton-Euler, `vdot` as `Sym::A` (nv).
    pub inverse_dynamics: Vec<Expr>,
    /// Per joint `[fx, fy, fz, tx, ty, tz]`: what the parent transmits to the
    /// child (constraint plus actuation) at the origin of `F_JO`, in its axes.
    /// Functions of `q, v, u` and `vdot` (`Sym::A`): evaluate after forward dynamics.
    pub joint_reactions: Vec<[Expr; 6]>,
    /// `qdot(q, v)` (nq): quaternion kinematics, thesis eq. 3.42.
    pub qdot: Vec<Expr>,
    /// Kinetic energy `T(q, v)`.
    pub kinetic_energy: Expr,
    /// Potential energy `V(q)`: gravity and springs.
    pub potential_energy: Expr,
    /// Total linear momentum, inertial frame.
    pub linear_momentum: [Expr; 3],
    /// Total angular momentum about the inertial origin, inertial frame.
    pub angular_momentum: [Expr; 3],
    /// System centre of mass, inertial frame.
    pub com: [Expr; 3],
    /// Per body: mechanical-frame pose in the inertial frame and its 6 x nv
    /// geometric Jacobian (rows `[omega; v_origin]`, inertial axes).
    pub bodies: Vec<BodyOutputs>,
    /// The thesis's direct model, when [`DeriveOptions::direct`] asked for it.
    pub direct: Option<DirectModel>,
    /// The derivatives of the dynamics, when [`DeriveOptions::derivatives`] asked for them.
    pub derivatives: Option<derivatives::Derivatives>,
}

/// Derive the default set (CRBA, RNEA, ABA, reactions, energies, poses).
pub fn derive(model: &Model) -> Derived {
    derive_with(model, &DeriveOptions::default())
}

/// Derive every output of `model` in one DAG.
pub fn derive_with(model: &Model, opts: &DeriveOptions) -> Derived {
    // A little over the arena's size for the default outputs of a chain
    // (2 703 nodes for 8 links, 8 157 for 8 on a free base); it grows as
    // needed. Capped, so that a wide sparse tree does not reserve gigabytes.
    let nv = model.nv();
    let mut ctx = Ctx::with_capacity((48 * nv * nv + 32 * nv).min(1 << 20));
    let ctx = &mut ctx;
    let params = ParamTable::new(ctx, model);
    let motion = Motion::new(ctx, model, &params, motion::Frame::Dynamics);
    let loads = Loads::new(ctx, model, &params, &motion);
    let eq = Equations::new(ctx, model, &motion, &loads);

    let state_motion = Motion::new(ctx, model, &params, motion::Frame::State);
    let energy = energy::Energies::new(ctx, model, &params, &state_motion);
    let bodies = (0..model.bodies.len()).map(|b| motion.body_outputs(ctx, b, nv)).collect();
    let direct = opts.direct.then(|| {
        let mut d = direct::derive_direct(ctx, model, &params);
        gravity::add_to_direct(ctx, &motion, loads.gravity.as_deref(), &mut d);
        d
    });
    let derivatives = opts.derivatives.then(|| {
        let of = derivatives::DynamicsExprs {
            inverse: &eq.inverse_dynamics,
            forces: &eq.generalized_forces,
            forward: &eq.forward_dynamics,
            m_local: &eq.m_local,
        };
        derivatives::derivatives(ctx, model, &motion, &of)
    });
    Derived {
        model: model.clone(),
        params: model.parameters(),
        mass_matrix: eq.mass_matrix,
        bias: eq.bias,
        generalized_forces: eq.generalized_forces,
        forward_dynamics: eq.forward_dynamics,
        forward_dynamics_recursive: eq.forward_dynamics_recursive,
        inverse_dynamics: eq.inverse_dynamics,
        joint_reactions: eq.joint_reactions,
        qdot: state_motion.qdot.clone(),
        kinetic_energy: energy.kinetic,
        potential_energy: energy.potential,
        linear_momentum: energy.linear_momentum,
        angular_momentum: energy.angular_momentum,
        com: energy.com,
        bodies,
        direct,
        derivatives,
        ctx: std::mem::take(ctx),
    }
}

/// The loads on the links, in the links' coordinates of [`Motion`].
struct Loads {
    /// External forces and torques of the model file, per link.
    external: Vec<spatial::SV>,
    /// The central field's wrenches per link (`None`: none, or uniform gravity as `a_0`).
    gravity: Option<Vec<spatial::SV>>,
    /// `external` plus `gravity`.
    applied: Vec<spatial::SV>,
    /// Joint inputs, springs and dampers, indexed like `v`.
    joint: Vec<Expr>,
}

impl Loads {
    fn new(ctx: &mut Ctx, model: &Model, params: &ParamTable, motion: &Motion) -> Self {
        let external = forces::external_forces(ctx, model, motion);
        let gravity = gravity::Field::new(ctx, model, params).wrenches(ctx, model, params, motion);
        let applied = gravity::with_wrenches(ctx, &external, gravity.as_deref());
        let joint = forces::joint_forces(ctx, model, params);
        Loads { external, gravity, applied, joint }
    }
}

/// The equations of motion in contract coordinates, with CRBA's local `M_nu`.
struct Equations {
    m_local: Vec<Vec<Expr>>,
    mass_matrix: Vec<Vec<Expr>>,
    bias: Vec<Expr>,
    generalized_forces: Vec<Expr>,
    inverse_dynamics: Vec<Expr>,
    joint_reactions: Vec<[Expr; 6]>,
    forward_dynamics: Vec<Expr>,
    forward_dynamics_recursive: Vec<Expr>,
}

impl Equations {
    fn new(ctx: &mut Ctx, model: &Model, motion: &Motion, loads: &Loads) -> Self {
        let nv = model.nv();
        let f_grav = loads.gravity.as_deref();
        // M = Phi^T M_nu Phi (CRBA); h = Phi^T ID_nu(Phi' v); Q = tau + Phi^T J^T f_ext
        let m_local = crba::crba(ctx, motion, nv);
        let mass_matrix = {
            let m = motion.contract_mass_matrix(ctx, &m_local);
            named_matrix(ctx, m, "m")
        };
        let (h_local, _) = rnea::rnea(ctx, motion, &local_bias(motion, nv, ctx), f_grav);
        let bias = {
            let h = motion.contract_force(ctx, &h_local);
            named(ctx, h, "h")
        };
        let loads_local = forces::projected_loads(ctx, motion, &loads.external, nv);
        let projected = motion.contract_force(ctx, &loads_local);
        let q_terms: Vec<Expr> = loads.joint.iter().zip(&projected).map(|(a, b)| ctx.add(*a, *b)).collect();
        let generalized_forces = named(ctx, q_terms, "q");

        let vdot_syms: Vec<Expr> = (0..nv).map(|i| ctx.sym(Sym::A(i as u32))).collect();
        let nu_dot = motion.local_acceleration(ctx, &vdot_syms);
        let (id_local, _) = rnea::rnea(ctx, motion, &nu_dot, f_grav);
        let inverse_dynamics = {
            let t = motion.contract_force(ctx, &id_local);
            named(ctx, t, "tau")
        };
        let joint_reactions = reactions::joint_reactions(ctx, model, motion, &vdot_syms, &loads.applied);

        let tau_local = motion.local_force(ctx, &loads.joint);
        let forward_dynamics = crba_forward(ctx, motion, &m_local, &tau_local, &loads.applied);
        let nu_dot_aba = aba::aba(ctx, motion, &tau_local, &loads.applied);
        let forward_dynamics_recursive = {
            let a = motion.contract_acceleration(ctx, &nu_dot_aba);
            named(ctx, a, "vdot_aba")
        };
        Equations {
            m_local,
            mass_matrix,
            bias,
            generalized_forces,
            inverse_dynamics,
            joint_reactions,
            forward_dynamics,
            forward_dynamics_recursive,
        }
    }
}

/// `Phi' v` of every joint, indexed like `v`.
fn local_bias(motion: &Motion, nv: usize, ctx: &Ctx) -> Vec<Expr> {
    let mut out = vec![ctx.zero(); nv];
    for link in &motion.links {
        for (&k, b) in link.v_index.iter().zip(&link.nu_bias) {
            out[k] = *b;
        }
    }
    out
}

/// `vdot` by CRBA: `nu' = M_nu^-1 (tau_nu - ID_nu(q, v, 0; f_ext))` with the
/// sparse `L^T D L` (RBDA §6.5), then back to contract coordinates.
fn crba_forward(ctx: &mut Ctx, motion: &Motion, m_local: &[Vec<Expr>], tau: &[Expr], f_ext: &[spatial::SV]) -> Vec<Expr> {
    let zero = vec![ctx.zero(); tau.len()];
    let (c, _) = rnea::rnea(ctx, motion, &zero, Some(f_ext));
    let rhs: Vec<Expr> = tau.iter().zip(&c).map(|(t, c)| ctx.sub(*t, *c)).collect();
    let nu_dot = Ltdl::factor(ctx, m_local, "").solve(ctx, &rhs);
    let vdot = motion.contract_acceleration(ctx, &nu_dot);
    named(ctx, vdot, "vdot")
}

fn named(ctx: &mut Ctx, xs: Vec<Expr>, prefix: &str) -> Vec<Expr> {
    xs.into_iter().enumerate().map(|(i, e)| ctx.name(e, format!("{prefix}_{i}"))).collect()
}

fn named_matrix(ctx: &mut Ctx, m: Vec<Vec<Expr>>, prefix: &str) -> Vec<Vec<Expr>> {
    for (r, row) in m.iter().enumerate() {
        for (c, e) in row.iter().enumerate().skip(r) {
            ctx.name(*e, format!("{prefix}_{r}_{c}"));
        }
    }
    m
}

#[cfg(test)]
mod tests;

/// Operation counts after common-subexpression elimination of the main
/// functions, for the thesis §5.3 comparison of the direct and recursive models.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelStats {
    /// `M(q)` by CRBA.
    pub mass_matrix: crate::symbolic::OpCounts,
    /// `h(q, v)` by RNEA.
    pub bias: crate::symbolic::OpCounts,
    /// `vdot` by the direct model (M, h, Q and the sparse `L^T D L` solve).
    pub forward_direct: crate::symbolic::OpCounts,
    /// `vdot` by the articulated-body algorithm.
    pub forward_recursive: crate::symbolic::OpCounts,
    /// Recursive Newton-Euler inverse dynamics.
    pub inverse_dynamics: crate::symbolic::OpCounts,
}

/// Which forward-dynamics route costs fewer operations for a model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    /// CRBA `M`, RNEA `h` and the sparse `L^T D L` solve ([`Derived::forward_dynamics`]).
    Direct,
    /// The articulated-body algorithm ([`Derived::forward_dynamics_recursive`]).
    Recursive,
}

impl Derived {
    /// Put the thesis's direct model's `M`, `h` and `Q` in place of CRBA's,
    /// RNEA's and the projected loads, if it was derived (for display).
    pub fn use_direct_model(&mut self) {
        if let Some(direct) = self.direct.take() {
            self.mass_matrix = direct.mass_matrix;
            self.bias = direct.bias;
            self.generalized_forces = direct.generalized_forces;
        }
    }

    /// Operation counts of the main functions after CSE.
    pub fn stats(&self) -> ModelStats {
        let ops = |exprs: &[Expr]| crate::outputs::op_counts(&self.ctx, exprs);
        let mass: Vec<Expr> = self.mass_matrix.iter().flatten().copied().collect();
        ModelStats {
            mass_matrix: ops(&mass),
            bias: ops(&self.bias),
            forward_direct: ops(&self.forward_dynamics),
            forward_recursive: ops(&self.forward_dynamics_recursive),
            inverse_dynamics: ops(&self.inverse_dynamics),
        }
    }

    /// The forward-dynamics route with fewer operations (direct on ties).
    pub fn cheaper_forward_route(&self) -> Route {
        let ops = |exprs: &[Expr]| crate::outputs::op_counts(&self.ctx, exprs);
        crate::outputs::cheaper_route(ops(&self.forward_dynamics), ops(&self.forward_dynamics_recursive))
    }
}
