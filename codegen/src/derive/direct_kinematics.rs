//! Kinematics of the direct (partial-velocity) model, thesis ch. 2 and 4:
//! every body as expressions: rotations, positions, angular
//! velocities, the Jacobians (partial velocities) `J_T = d v / d v_gen`,
//! `J_R = d omega / d v_gen` (thesis eq. 2.14-2.15) and the velocity-product
//! ("bias") accelerations that `M vdot` leaves out.
//!
//! Frames. Each tree hanging from `world` by a root joint `r` is described in
//! two frames: the root joint's inner frame `JI_r` (fixed in the inertial
//! frame) and the mechanical frame of its child `c_r`. A body point `P` is at
//!
//! `r_P = s_r + R_o (d(q_r) + R_J(q_r) rho_P)`,
//!
//! with `s_r`, `R_o` the root joint's `parent_point` and `orientation`,
//! `d`, `R_J` its motion, and `rho_P` the point relative to the origin of
//! `F_JO` in `c_r` axes, which depends only on the joints inside the tree.
//! Its velocity in `JI_r` axes is `d' + R_J w_P` with `w_P = omega_r x rho_P +
//! rho_P'` (derivatives of components in `c_r`). Keeping the two parts apart
//! lets the direct model form `J_T^T J_T` without the product `R_J^T R_J` of
//! the free joint's attitude (thesis eq. 2.23-2.25: each term of eq. 2.26 may
//! be evaluated in the frame where it is simplest). Angular quantities of a
//! body are in its own mechanical axes, where its inertia is constant.
//!
//! Structural zeros come from the topology: a body's Jacobian columns are
//! formed only for the joints on its chain to `world` (its ancestry).


pub use super::params::ParamTable;
use crate::model::{BodyId, Model, ParamRef, Parent};
use crate::symbolic::{Ctx, Expr, M3, Sym, V3};

/// One tree hanging from `world` by its root joint.
pub struct Tree {
    /// Index of the root joint in [`Model::joints`].
    pub root_joint: usize,
    /// The root joint's child `c_r`.
    pub root_body: BodyId,
    /// `parent_point` of the root joint (inertial frame).
    pub offset: V3,
    /// `R_{I,JI}`: the root joint's constant `orientation`.
    pub r_inner: M3,
    /// `R_{JI,JO}(q_r)`: the root joint's rotation.
    pub r_joint: M3,
    /// `d(q_r)`: origin of `F_JO` in `JI` axes.
    pub d: V3,
    /// `d' = sum_c d_cols[c] v_c`: constant columns in `JI` axes (free, prismatic root).
    pub d_cols: Vec<(usize, V3)>,
    /// Angular velocity of the root body relative to `JI` (= inertial), in its own axes.
    pub omega: V3,
}

/// Motion of one body point, split as in the module comment.
pub struct PointMotion {
    /// Index of the point's tree in [`Kinematics::trees`].
    pub tree: usize,
    /// `rho_P`: position relative to the root joint's `F_JO`, root-body axes.
    pub rho: V3,
    /// `w_P = omega_r x rho_P + rho_P'`, root-body axes.
    pub w: V3,
    /// Nonzero columns `d w_P / d v_c` (root-body axes), in increasing `c`.
    pub cols: Vec<(usize, V3)>,
    /// Velocity-product acceleration `omega_r x w_P + (d w_P / d q) qdot`, root-body axes.
    pub bias: V3,
}

/// Kinematics of one body.
pub struct BodyKinematics {
    /// Index of the body's tree in [`Kinematics::trees`].
    pub tree: usize,
    /// `R_{I,B}`.
    pub rot_world: M3,
    /// `R_{c_r,B}`: rotation from this body's axes to its root body's axes.
    pub rot_tree: M3,
    /// Mechanical-frame origin relative to the root joint's `F_JO`, root-body axes.
    pub origin_tree: V3,
    /// Absolute angular velocity in body axes.
    pub omega: V3,
    /// Nonzero columns of `J_R = d omega / d v` (body axes), in increasing `c`.
    pub jac_rot: Vec<(usize, V3)>,
    /// `omega' - J_R vdot`: velocity-product angular acceleration (body axes).
    pub omega_bias: V3,
    /// Velocity coordinates of the joints on the chain from `world` to this body.
    pub ancestry_v: Vec<usize>,
    /// Position coordinates of the joints inside the tree on that chain.
    pub ancestry_q: Vec<usize>,
}

/// The direct model's kinematics of a whole model (see the module docs).
pub struct Kinematics {
    /// One per root joint, in joint order.
    pub trees: Vec<Tree>,
    /// One per body, in [`Model::bodies`] order.
    pub bodies: Vec<BodyKinematics>,
    /// `qdot(q, v)`, thesis eq. 3.42 for quaternions.
    pub qdot: Vec<Expr>,
}

/// `R_{JI,JO}`, `d`, `qdot` and the relative angular velocity (in `JO` axes)
/// of a joint, from its joint model.
struct JointMotion {
    rotation: M3,
    translation: V3,
    omega_rel: V3,
    qdot: Vec<Expr>,
}

/// Where one joint sits: its constant orientation `R_o` in the parent, its
/// points on parent and child, and its own coordinates.
struct JointPlace<'a> {
    joint: usize,
    r_inner: M3,
    parent_point: V3,
    child_point: V3,
    own_v: Vec<usize>,
    own_q: Vec<usize>,
    name: &'a str,
}

impl JointPlace<'_> {
    /// The child of a joint to the world: the root body of a new tree.
    fn root_body(self, ctx: &mut Ctx, child: BodyId, motion: &JointMotion, qdot: &[Expr], trees: &mut Vec<Tree>) -> BodyKinematics {
        // d' = sum_c d_cols[c] v_c, from the joint's own translation
        let d_dot = time_derivative_q(ctx, motion.translation, &self.own_q, qdot);
        let d_cols = columns(ctx, d_dot, &self.own_v);
        let rot_world = ctx.mat_mul(&self.r_inner, &motion.rotation);
        let rot_world = named(ctx, rot_world, &format!("r_{}", self.name));
        trees.push(Tree {
            root_joint: self.joint,
            root_body: child,
            offset: self.parent_point,
            r_inner: self.r_inner,
            r_joint: motion.rotation,
            d: motion.translation,
            d_cols,
            omega: motion.omega_rel,
        });
        let omega = ctx.name_v3(motion.omega_rel, &format!("omega_{}", self.name));
        BodyKinematics {
            tree: trees.len() - 1,
            rot_world,
            rot_tree: ctx.m3_identity(),
            origin_tree: ctx.v_neg(self.child_point),
            omega,
            jac_rot: Vec::new(),
            omega_bias: ctx.v3_zero(),
            ancestry_v: self.own_v,
            ancestry_q: Vec::new(),
        }
    }

    /// The child of a joint on body `parent`, in `parent`'s tree.
    fn child_body(self, ctx: &mut Ctx, parent: &BodyKinematics, motion: &JointMotion) -> BodyKinematics {
        // R_{p,B} = R_o R_J
        let r_rel = ctx.mat_mul(&self.r_inner, &motion.rotation);
        let rot_tree = ctx.mat_mul(&parent.rot_tree, &r_rel);
        let rot_world = ctx.mat_mul(&parent.rot_world, &r_rel);
        let rot_world = named(ctx, rot_world, &format!("r_{}", self.name));
        // origin_B = origin_p + R_{c,p} (s + R_o d) - R_{c,B} c
        let inner_d = ctx.mat_vec(&self.r_inner, motion.translation);
        let jo = ctx.v_add(self.parent_point, inner_d);
        let jo_tree = ctx.mat_vec(&parent.rot_tree, jo);
        let cp_tree = ctx.mat_vec(&rot_tree, self.child_point);
        let origin_tree = ctx.v_add(parent.origin_tree, jo_tree);
        let origin_tree = ctx.v_sub(origin_tree, cp_tree);
        // omega_B = R_{p,B}^T omega_p + omega_rel
        let carried = ctx.mat_t_vec(&r_rel, parent.omega);
        let omega = ctx.v_add(carried, motion.omega_rel);
        let omega = ctx.name_v3(omega, &format!("omega_{}", self.name));
        let mut ancestry_v = parent.ancestry_v.clone();
        ancestry_v.extend(self.own_v);
        let mut ancestry_q = parent.ancestry_q.clone();
        ancestry_q.extend(self.own_q);
        BodyKinematics {
            tree: parent.tree,
            rot_world,
            rot_tree,
            origin_tree,
            omega,
            jac_rot: Vec::new(),
            omega_bias: ctx.v3_zero(),
            ancestry_v,
            ancestry_q,
        }
    }
}

fn q_sym(ctx: &mut Ctx, i: usize) -> Expr {
    ctx.sym(Sym::Q(i as u32))
}

fn v_sym(ctx: &mut Ctx, i: usize) -> Expr {
    ctx.sym(Sym::V(i as u32))
}

fn joint_motion(ctx: &mut Ctx, model: &Model, j: usize, q0: usize, v0: usize) -> JointMotion {
    let joint = &model.joints[j];
    let jm = joint.kind.model();
    let q: Vec<Expr> = (0..jm.q_names().len()).map(|k| q_sym(ctx, q0 + k)).collect();
    let v: Vec<Expr> = (0..jm.v_names().len()).map(|k| v_sym(ctx, v0 + k)).collect();
    let calc = jm.calc(ctx, joint.axis, &q, &v);
    // The angular part of S nu (Phi leaves angular rates alone).
    let mut omega_rel = ctx.v3_zero();
    for (col, vk) in calc.s.iter().zip(&v) {
        let term = ctx.v_scale(*vk, [col[0], col[1], col[2]]);
        omega_rel = ctx.v_add(omega_rel, term);
    }
    JointMotion { rotation: calc.rotation, translation: calc.translation, omega_rel, qdot: calc.qdot }
}

impl Kinematics {
    /// Rotations, positions, angular velocities, Jacobian columns and bias
    /// accelerations of every body of `model`.
    pub fn new(ctx: &mut Ctx, model: &Model, params: &ParamTable) -> Kinematics {
        let slots = model.joint_slots();
        let motions: Vec<JointMotion> =
            (0..model.joints.len()).map(|j| joint_motion(ctx, model, j, slots[j].q, slots[j].v)).collect();
        let qdot: Vec<Expr> = motions.iter().flat_map(|m| m.qdot.iter().copied()).collect();
        let mut trees: Vec<Tree> = Vec::new();
        let mut partial: Vec<Option<BodyKinematics>> = (0..model.bodies.len()).map(|_| None).collect();
        for (j, joint) in model.joints.iter().enumerate() {
            let place = JointPlace {
                joint: j,
                r_inner: ctx.m3(crate::model::quat_to_matrix(joint.orientation)),
                parent_point: params.vec3(ctx, model, |k| ParamRef::ParentPoint(j, k)),
                child_point: params.vec3(ctx, model, |k| ParamRef::ChildPoint(j, k)),
                own_v: (slots[j].v..slots[j].v + joint.kind.nv()).collect(),
                own_q: (slots[j].q..slots[j].q + joint.kind.nq()).collect(),
                name: &model.bodies[joint.child].name,
            };
            let body = match joint.parent {
                Parent::World => place.root_body(ctx, joint.child, &motions[j], &qdot, &mut trees),
                Parent::Body(p) => {
                    let parent = partial[p].as_ref().expect("validated: parent before child");
                    place.child_body(ctx, parent, &motions[j])
                }
            };
            partial[joint.child] = Some(body);
        }
        let mut bodies: Vec<BodyKinematics> =
            partial.into_iter().map(|b| b.expect("validated: every body has a joint")).collect();
        for (b, body) in bodies.iter_mut().enumerate() {
            // J_R = d omega / d v (thesis eq. 2.15); omega is linear in v.
            body.jac_rot = columns(ctx, body.omega, &body.ancestry_v);
            // omega' = J_R vdot + (d omega / d q) qdot: the second part is the bias.
            let bias = time_derivative_q(ctx, body.omega, &body.ancestry_q, &qdot);
            body.omega_bias = ctx.name_v3(bias, &format!("alpha_bias_{}", model.bodies[b].name));
        }
        Kinematics { trees, bodies, qdot }
    }

    /// Motion of the body point `point` (mechanical frame of `body`).
    pub fn point_motion(&self, ctx: &mut Ctx, body: BodyId, point: V3) -> PointMotion {
        let bk = &self.bodies[body];
        let tree = &self.trees[bk.tree];
        let arm = ctx.mat_vec(&bk.rot_tree, point);
        let rho = ctx.v_add(bk.origin_tree, arm);
        // rho' = (d rho / d q) qdot over the joints inside the tree
        let rho_dot = time_derivative_q(ctx, rho, &bk.ancestry_q, &self.qdot);
        let spin = ctx.cross(tree.omega, rho);
        let w = ctx.v_add(spin, rho_dot);
        let cols = columns(ctx, w, &bk.ancestry_v);
        let transport = ctx.cross(tree.omega, w);
        let w_dot_q = time_derivative_q(ctx, w, &bk.ancestry_q, &self.qdot);
        let bias = ctx.v_add(transport, w_dot_q);
        PointMotion { tree: bk.tree, rho, w, cols, bias }
    }

    /// Inertial position of a point with motion `pm`: `s + R_o (d + R_J rho)`.
    pub fn world_position(&self, ctx: &mut Ctx, pm: &PointMotion) -> V3 {
        let tree = &self.trees[pm.tree];
        let turned = ctx.mat_vec(&tree.r_joint, pm.rho);
        let inner = ctx.v_add(tree.d, turned);
        let rotated = ctx.mat_vec(&tree.r_inner, inner);
        ctx.v_add(tree.offset, rotated)
    }

    /// Inertial velocity of a point with motion `pm`: `R_o (d' + R_J w)`.
    pub fn world_velocity(&self, ctx: &mut Ctx, pm: &PointMotion) -> V3 {
        let inner = self.inner_velocity(ctx, pm);
        ctx.mat_vec(&self.trees[pm.tree].r_inner, inner)
    }

    /// Velocity of a point in the root joint's `JI` axes: `d' + R_J w`.
    pub fn inner_velocity(&self, ctx: &mut Ctx, pm: &PointMotion) -> V3 {
        let tree = &self.trees[pm.tree];
        let mut d_dot = ctx.v3_zero();
        for (c, col) in &tree.d_cols {
            let vc = v_sym(ctx, *c);
            let term = ctx.v_scale(vc, *col);
            d_dot = ctx.v_add(d_dot, term);
        }
        let turned = ctx.mat_vec(&tree.r_joint, pm.w);
        ctx.v_add(d_dot, turned)
    }
}

/// Nonzero columns `d x / d v_c` for `c` in `coords`.
fn columns(ctx: &mut Ctx, x: V3, coords: &[usize]) -> Vec<(usize, V3)> {
    coords
        .iter()
        .filter_map(|&c| {
            let col = [0, 1, 2].map(|k| ctx.diff(x[k], Sym::V(c as u32)));
            (!col.iter().all(|e| ctx.is_zero(*e))).then_some((c, col))
        })
        .collect()
}

/// `sum_k (d x / d q_k) qdot_k` over the coordinates `coords`.
fn time_derivative_q(ctx: &mut Ctx, x: V3, coords: &[usize], qdot: &[Expr]) -> V3 {
    let mut out = ctx.v3_zero();
    for &k in coords {
        let d = ctx.diff_all(&x, Sym::Q(k as u32));
        let d = [d[0], d[1], d[2]];
        let term = ctx.v_scale(qdot[k], d);
        out = ctx.v_add(out, term);
    }
    out
}

fn named(ctx: &mut Ctx, m: M3, name: &str) -> M3 {
    super::motion::name_matrix(ctx, &m, name);
    m
}
