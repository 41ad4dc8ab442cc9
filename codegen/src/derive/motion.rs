//! Shared spatial kinematics of the tree, computed once for every algorithm:
//! per link (joint and the body it moves) the joint model's motion, the
//! Plücker transform `X_i = X_J X_T` from the parent's frame, the constant
//! motion subspace `S_i`, the local velocities `nu_i = Phi_i v`, the body's
//! spatial velocity and inertia, all in the link's `F_JO` coordinates (RBDA
//! ch. 4-5: "quantities in joint-frame coordinates, so that `S` is a unit
//! column"), and its pose in the inertial frame.

use super::params::ParamTable;
use super::spatial::{JointXform, Rbi, SV, Xform};
use crate::joint::Phi;
use crate::model::{BodyId, Model, ParamRef, Parent};
use crate::symbolic::{Ctx, Expr, M3, Sym, V3};

/// One joint and the body it moves.
pub struct Link {
    /// Index of the joint in [`Model::joints`].
    pub joint: usize,
    /// The body the joint moves (its child).
    pub body: BodyId,
    /// The link of the parent body (`None` for a root joint).
    pub parent: Option<usize>,
    /// Plücker transform from the parent link's `F_JO` (the inertial frame for a root joint) to this link's `F_JO`.
    pub x: JointXform,
    /// Motion subspace columns (local velocity coordinates), `F_JO` coordinates.
    pub s: Vec<SV>,
    /// Indices in `v` of this joint's velocity coordinates.
    pub v_index: Vec<usize>,
    /// The joint model's map from contract velocities `v` to local velocities `nu`.
    pub phi: Phi,
    /// `nu = Phi v`.
    pub nu: Vec<Expr>,
    /// `Phi' v`: local accelerations are `nu' = Phi vdot + Phi' v`.
    pub nu_bias: Vec<Expr>,
    /// `v_J = S nu`.
    pub v_joint: SV,
    /// Spatial velocity of the body, `F_JO` coordinates.
    pub vel: SV,
    /// The body's inertia at `F_JO`'s origin.
    pub inertia: Rbi,
    /// `R_{I,JI}`: inertial axes of the joint's inner frame.
    pub rot_inner: M3,
    /// `R_{I,JO}` = `R_{I,B}` (the mechanical frame has `F_JO`'s axes).
    pub rot: M3,
    /// `F_JO`'s origin, inertial frame.
    pub origin: V3,
    /// `origin - origin of the parent link` (inertial axes; from the inertial
    /// origin for a root): lets sums along a chain avoid `a - a` differences.
    pub offset: V3,
    /// The joint's `child_point` (mechanical origin is at `-c` in `F_JO`).
    pub child_point: V3,
}

/// The kinematics of every link of a model, in one DAG (see the module docs).
pub struct Motion {
    /// In joint order (parents before children).
    pub links: Vec<Link>,
    /// The link of each body.
    pub link_of_body: Vec<usize>,
    /// `qdot(q, v)`.
    pub qdot: Vec<Expr>,
    /// Uniform gravity as a fictitious acceleration of the inertial frame,
    /// `[0; -g]` (zero in a central field: [`super::gravity`]).
    pub a0: SV,
}

/// Which velocities a [`Motion`] carries.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// The state's velocities (energies, momenta).
    State,
    /// The root free joints' translation rates set to zero: every dynamics
    /// output (`h`, `ID`, `vdot`, reactions) is independent of them, since
    /// the forces depend on positions only and the inertial frame may move
    /// at any constant velocity (Galilean invariance), so their terms would
    /// only cancel in the generated code.
    Dynamics,
}

impl Motion {
    /// Transforms, velocities, inertias and poses of every link, parents first, with the velocities of `frame`.
    pub fn new(ctx: &mut Ctx, model: &Model, params: &ParamTable, frame: Frame) -> Motion {
        let mut links: Vec<Link> = Vec::with_capacity(model.joints.len());
        let mut link_of_body = vec![usize::MAX; model.bodies.len()];
        let mut qdot = Vec::with_capacity(model.nq());
        for (j, slots) in model.joint_slots().into_iter().enumerate() {
            let link = Self::link(ctx, model, params, (j, slots, frame), &links, &link_of_body, &mut qdot);
            link_of_body[link.body] = j;
            links.push(link);
        }
        let a0 = super::gravity::Field::new(ctx, model, params).base_acceleration(ctx);
        Motion { links, link_of_body, qdot, a0 }
    }

    #[allow(clippy::too_many_arguments)]
    fn link(
        ctx: &mut Ctx,
        model: &Model,
        params: &ParamTable,
        (j, slots, frame): (usize, crate::model::JointSlots, Frame),
        links: &[Link],
        link_of_body: &[usize],
        qdot: &mut Vec<Expr>,
    ) -> Link {
        let joint = &model.joints[j];
        let jm = joint.kind.model();
        let q: Vec<Expr> = (0..jm.q_names().len()).map(|k| ctx.sym(Sym::Q((slots.q + k) as u32))).collect();
        let mut v: Vec<Expr> = (0..jm.v_names().len()).map(|k| ctx.sym(Sym::V((slots.v + k) as u32))).collect();
        let calc = jm.calc(ctx, joint.axis, &q, &v);
        qdot.extend(&calc.qdot);
        let parent = match joint.parent {
            Parent::World => None,
            Parent::Body(p) => Some(link_of_body[p]),
        };
        if frame == Frame::Dynamics && parent.is_none() && matches!(calc.phi, Phi::RotateLinear(_)) {
            v[..3].fill(ctx.zero());
        }
        let name = &model.bodies[joint.child].name;
        // X_T: parent frame (parent's F_JO, or inertial) to F_JI.
        let r_o = ctx.m3(snap_rotation(crate::model::quat_to_matrix(joint.orientation)));
        let s_point = params.vec3(ctx, model, |k| ParamRef::ParentPoint(j, k));
        let tree_r = match parent {
            Some(p) => ctx.v_sub(s_point, links[p].child_point),
            None => s_point,
        };
        let tree = Xform { e: ctx.transpose(&r_o), r: tree_r };
        let x = JointXform { tree, joint: Xform { e: ctx.transpose(&calc.rotation), r: calc.translation } };
        let (nu, nu_bias) = local_velocities(ctx, &calc.phi, &v);
        let (v_joint, vel) = spatial_velocity(ctx, &x, parent.map(|p| links[p].vel), &calc.s, &nu, name);
        let child_point = params.vec3(ctx, model, |k| ParamRef::ChildPoint(j, k));
        let inertia = body_inertia(ctx, model, params, joint.child, child_point);
        let (rot_inner, rot, origin, arm_w) =
            placement(ctx, parent.map(|p| &links[p]), &r_o, tree_r, calc.translation, &calc.rotation, name);
        let v_index = (slots.v..slots.v + v.len()).collect();
        Link {
            joint: j,
            body: joint.child,
            parent,
            x,
            s: calc.s,
            v_index,
            phi: calc.phi,
            nu,
            nu_bias,
            v_joint,
            vel,
            inertia,
            rot_inner,
            rot,
            origin,
            offset: arm_w,
            child_point,
        }
    }

    /// The links from `link` up to its root, `link` first.
    pub fn chain(&self, link: usize) -> Vec<usize> {
        let mut out = vec![link];
        while let Some(p) = self.links[*out.last().expect("non-empty")].parent {
            out.push(p);
        }
        out
    }
}

/// `v_J = S nu` and the link's spatial velocity `v = X v_parent + v_J`
/// (RBDA table 5.1, `v_i = X_i v_p + S_i qdot_i`), its entries named.
fn spatial_velocity(ctx: &mut Ctx, x: &JointXform, parent_vel: Option<SV>, s: &[SV], nu: &[Expr], name: &str) -> (SV, SV) {
    let mut v_joint = ctx.sv_zero();
    for (col, n) in s.iter().zip(nu) {
        let term = ctx.sv_scale(*n, *col);
        v_joint = ctx.sv_add(v_joint, term);
    }
    let vel = match parent_vel {
        Some(pv) => {
            let carried = ctx.jx_motion(x, pv);
            ctx.sv_add(carried, v_joint)
        }
        None => v_joint,
    };
    // products kept whole: a velocity entry feeds many products
    let vel = vel.map(|e| if matches!(ctx.node(e), crate::symbolic::Node::Mul(_)) { ctx.whole_unsigned(e) } else { e });
    for (e, k) in vel.iter().zip(["wx", "wy", "wz", "vx", "vy", "vz"]) {
        ctx.name(*e, format!("vel_{name}_{k}"));
    }
    (v_joint, vel)
}

/// The link's placement in the inertial frame: `R_{I,JI} = R_p R_o`,
/// `o = o_p + R_p (r_T + R_o d)`, `R_{I,JO} = R_{I,JI} R_J`; also the arm
/// `R_p (r_T + R_o d)` in inertial axes.
fn placement(
    ctx: &mut Ctx,
    parent: Option<&Link>,
    r_o: &M3,
    tree_r: V3,
    translation: V3,
    rotation: &M3,
    name: &str,
) -> (M3, M3, V3, V3) {
    let (rot_p, origin_p) = match parent {
        Some(p) => (p.rot, p.origin),
        None => (ctx.m3_identity(), ctx.v3_zero()),
    };
    let rot_inner = ctx.mat_mul(&rot_p, r_o);
    let od = ctx.mat_vec(r_o, translation);
    let arm = ctx.v_add(tree_r, od);
    let arm_w = ctx.mat_vec(&rot_p, arm);
    let origin = ctx.v_add(origin_p, arm_w);
    let rot = ctx.mat_mul(&rot_inner, rotation);
    name_matrix(ctx, &rot, &format!("r_{name}"));
    (rot_inner, rot, origin, arm_w)
}

/// `nu = Phi v` and `Phi' v` of one joint.
fn local_velocities(ctx: &mut Ctx, phi: &Phi, v: &[Expr]) -> (Vec<Expr>, Vec<Expr>) {
    match phi {
        Phi::Identity => (v.to_vec(), vec![ctx.zero(); v.len()]),
        Phi::RotateLinear(p) => {
            // nu_lin = P v_lin with P = R_J^T; (R_J^T)' = -[omega]x R_J^T.
            let lin = ctx.mat_vec(p, [v[0], v[1], v[2]]);
            let omega = [v[3], v[4], v[5]];
            let bias = ctx.cross(lin, omega);
            let mut nu = lin.to_vec();
            nu.extend(&v[3..]);
            let mut nu_bias = bias.to_vec();
            nu_bias.extend(std::iter::repeat_n(ctx.zero(), v.len() - 3));
            (nu, nu_bias)
        }
    }
}

/// The body's inertia at the origin of `F_JO` (at `c` in mechanical
/// coordinates, same axes): `h = m (c_S - c)`, parallel-axis theorem for `I`.
fn body_inertia(ctx: &mut Ctx, model: &Model, params: &ParamTable, b: BodyId, c: V3) -> Rbi {
    let m = params.get(ctx, model, ParamRef::Mass(b));
    let com = params.vec3(ctx, model, |k| ParamRef::Com(b, k));
    let i_c = params.inertia(ctx, model, b);
    let d = ctx.v_sub(com, c);
    let h = ctx.v_scale(m, d);
    let dd = ctx.dot(d, d);
    let i = [0, 1, 2].map(|r| {
        [0, 1, 2].map(|col| {
            let dij = ctx.mul(d[r], d[col]);
            let diag = if r == col { dd } else { ctx.zero() };
            let shift = ctx.sub(diag, dij);
            let m_shift = ctx.mul(m, shift);
            ctx.add(i_c[r][col], m_shift)
        })
    });
    Rbi { m, h, i }
}

/// Snap numeric-rotation residues: entries within 1e-15 of 0 or ±1 become exact.
pub fn snap_rotation(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    m.map(|row| row.map(crate::symbolic::snap_unit))
}

/// Name the entries of a matrix `<name>_<row><col>`.
pub fn name_matrix(ctx: &mut Ctx, m: &M3, name: &str) {
    for (i, row) in m.iter().enumerate() {
        for (j, e) in row.iter().enumerate() {
            ctx.name(*e, format!("{name}_{i}{j}"));
        }
    }
}
