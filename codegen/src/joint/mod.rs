//! Joint models, one module per kind (as Pinocchio's `joint-*.hpp` and
//! spatial_v2's `jcalc`): the facts every consumer needs about a joint kind
//! (coordinates, names, quaternion slot, neutral configuration) and its
//! symbolic motion `calc(q, v)`. Nothing else in the crate matches on joint
//! kinds to know these facts.
//!
//! Frames (docs/model-format.md, "Frames"): a joint moves its outer frame
//! `F_JO` (fixed in the child, origin at `child_point`, child axes) relative
//! to its inner frame `F_JI` (fixed in the parent). The algorithms work in
//! `F_JO` coordinates, where every motion subspace `S` is constant; for the
//! free joint that needs the *local* linear velocity `R_J^T v_lin`, so the
//! joint model also says how its contract velocities `v` map to the local
//! ones `nu = Phi v` ([`Phi`]).

mod fixed;
mod free;
mod prismatic;
mod revolute;
mod spherical;

use crate::derive::spatial::SV;
use crate::model::JointKind;
use crate::symbolic::{Ctx, Expr, M3, V3};

/// A numeric rigid motion: rotation and translation.
pub type Rigid = ([[f64; 3]; 3], [f64; 3]);

/// The symbolic motion of one joint (RBDA §4.4, `jcalc`).
pub struct JointCalc {
    /// `R_{JI,JO}(q)`: outer axes in inner axes.
    pub rotation: M3,
    /// Origin of `F_JO` in `F_JI` coordinates.
    pub translation: V3,
    /// Constant motion subspace, one column per local velocity coordinate,
    /// in `F_JO` coordinates at its origin (`[angular; linear]`).
    pub s: Vec<SV>,
    /// `nu = Phi v`, the local velocity coordinates (`S nu` is the joint velocity).
    pub phi: Phi,
    /// `qdot(q, v)` of the joint's position coordinates.
    pub qdot: Vec<Expr>,
}

/// The map from a joint's contract velocities `v` to its local ones `nu`.
#[derive(Clone, Copy)]
pub enum Phi {
    /// `nu = v`.
    Identity,
    /// `nu = [P v[0..3]; v[3..]]` with the rotation `P = R_J^T` (free joint:
    /// translation rate given in `F_JI` axes, needed in `F_JO` axes).
    RotateLinear(M3),
}

/// What a kind of joint is: its coordinates and its motion.
pub trait JointModel: Sync {
    /// Names of the position coordinates, in state order (`<joint>.<name>`).
    fn q_names(&self) -> &'static [&'static str];
    /// Names of the velocity coordinates, in state order (`<joint>.<name>`).
    fn v_names(&self) -> &'static [&'static str];
    /// Offset, within the joint's `q`, of its scalar-last unit quaternion.
    fn quaternion_at(&self) -> Option<usize> {
        None
    }
    /// Offset, within the joint's `v`, of the angular velocity that drives the quaternion.
    fn quaternion_rate_at(&self) -> Option<usize> {
        None
    }
    /// The name of the joint's input when it is actuated (`torque`, `force`).
    fn input_name(&self) -> Option<&'static str> {
        None
    }
    /// The neutral configuration (zero displacement, identity attitude).
    fn neutral_q(&self) -> &'static [f64];
    /// Units of the position coordinates (`"1"` for quaternion entries).
    fn q_units(&self) -> &'static [&'static str];
    /// Units of the velocity coordinates.
    fn v_units(&self) -> &'static [&'static str];
    /// For each velocity coordinate, the offset within `q` of the position
    /// coordinate it is the time derivative of (`None` for angular velocities
    /// that drive a quaternion).
    fn v_is_rate_of(&self) -> &'static [Option<usize>];
    /// Unit of the joint's input when actuated.
    fn input_unit(&self) -> &'static str {
        "N m"
    }
    /// Whether the joint moves along or about an `axis` of the model file.
    fn takes_axis(&self) -> bool {
        false
    }
    /// Units of a spring on the joint: stiffness, damping and rest position.
    fn spring_units(&self) -> [&'static str; 3] {
        ["N m/rad", "N m s/rad", "rad"]
    }
    /// Numeric motion for this joint's coordinates `q`: `R_{JI,JO}` and the
    /// origin of `F_JO` in `F_JI` (the numeric counterpart of [`JointModel::calc`]).
    fn pose(&self, axis: [f64; 3], q: &[f64]) -> Rigid;
    /// Symbolic motion for position symbols `q` and velocity symbols `v` of
    /// this joint; `axis` is the unit axis in `F_JI` (revolute, prismatic).
    fn calc(&self, ctx: &mut Ctx, axis: [f64; 3], q: &[Expr], v: &[Expr]) -> JointCalc;
}

impl JointKind {
    /// The joint model of this kind.
    pub fn model(self) -> &'static dyn JointModel {
        match self {
            JointKind::Free => &free::Free,
            JointKind::Revolute => &revolute::Revolute,
            JointKind::Prismatic => &prismatic::Prismatic,
            JointKind::Spherical => &spherical::Spherical,
            JointKind::Fixed => &fixed::Fixed,
        }
    }

    /// Number of position coordinates.
    pub fn nq(self) -> usize {
        self.model().q_names().len()
    }

    /// Number of velocity coordinates.
    pub fn nv(self) -> usize {
        self.model().v_names().len()
    }

    /// Names of the position coordinates, in state order (`<joint>.<name>`).
    pub fn q_names(self) -> &'static [&'static str] {
        self.model().q_names()
    }

    /// Names of the velocity coordinates, in state order (`<joint>.<name>`).
    pub fn v_names(self) -> &'static [&'static str] {
        self.model().v_names()
    }

    /// Offset of the joint's quaternion within its `q`, if it has one.
    pub fn quaternion_at(self) -> Option<usize> {
        self.model().quaternion_at()
    }
}

/// `dq/dt = 1/2 q ⊗ [omega, 0]` (thesis eq. 3.42-3.43, scalar-last, Hamilton).
pub fn quaternion_rate(ctx: &mut Ctx, quat: [Expr; 4], omega: V3) -> [Expr; 4] {
    let qv = [quat[0], quat[1], quat[2]];
    let qs = quat[3];
    let half = ctx.num(0.5);
    let s_w = ctx.v_scale(qs, omega);
    let cross = ctx.cross(qv, omega);
    let vec = ctx.v_add(s_w, cross);
    let vec = ctx.v_scale(half, vec);
    let dot = ctx.dot(qv, omega);
    let scalar = ctx.scale(-0.5, dot);
    [vec[0], vec[1], vec[2], scalar]
}

/// The unit column `e_k` of a 6-vector.
fn unit6(ctx: &Ctx, k: usize) -> SV {
    let mut e = ctx.sv_zero();
    e[k] = ctx.one();
    e
}

fn quat4(q: &[Expr]) -> [Expr; 4] {
    [q[0], q[1], q[2], q[3]]
}

fn vec3(v: &[Expr]) -> V3 {
    [v[0], v[1], v[2]]
}
