//! The direct (closed-form) model `M(q) vdot + h(q, v) = Q(q, v, u)`.
//!
//! Per body, the Newton-Euler equations about the CoM (thesis eq. 2.27-2.28:
//! `p' = m r_S''`, `L' = I omega' + omega x I omega`) are projected on the
//! partial velocities and summed over bodies (thesis eq. 2.26), which
//! eliminates the joint constraint forces (thesis §4.4):
//!
//! `sum_i [ J_Ti^T (m_i a_Si - F_i) + J_Ri^T (I_i omega_i' + omega_i x I_i omega_i - M_i) ] = 0`.
//!
//! With `a_Si = J_Ti vdot + beta_i` and `omega_i' = J_Ri vdot + sigma_i`:
//! `M = sum(J_T^T m J_T + J_R^T I J_R)` (thesis eq. 4.x, §4.5), `h` collects
//! `beta`, `sigma`, the gyroscopic terms and gravity, and `Q` the applied
//! forces through their points' Jacobians (thesis eq. 2.21-2.22).
//!
//! Translational columns are kept in two parts (see `direct_kinematics`): constant
//! columns `a_c` of the root joint's translation in `JI` axes and columns `b_c`
//! in root-body axes, the true column being `a_c + R_J b_c`. Products are
//! formed part by part so that `R_J^T R_J = 1` is used exactly, not computed.

use std::collections::BTreeMap;

use super::direct_kinematics::{BodyKinematics, Kinematics, ParamTable, PointMotion, Tree};
use crate::model::{LoadKind, Model, ParamRef};
use crate::symbolic::{Ctx, Expr, M3, Sym, V3};

/// Terms of a sum, collected before one `Ctx::sum` per entry.
#[derive(Default)]
struct Terms(Vec<Expr>);

impl Terms {
    fn push(&mut self, e: Expr) {
        self.0.push(e);
    }
    fn finish(&self, ctx: &mut Ctx) -> Expr {
        ctx.sum(&self.0)
    }
}

/// Per-tree sums that are rotated once by `R_J` instead of once per body.
#[derive(Default)]
struct TreeSums {
    /// `sum_i m_i`.
    mass: Terms,
    /// `sum_i m_i b_ic` per column `c` (root-body axes).
    moment: BTreeMap<usize, [Terms; 3]>,
    /// `sum_i m_i beta_i` (root-body axes).
    beta: [Terms; 3],
}

/// The thesis's direct model: `M`, `h` and `Q` by partial velocities.
pub struct DirectModel {
    /// `M(q)`, nv x nv, symmetric (both triangles share nodes).
    pub mass_matrix: Vec<Vec<Expr>>,
    /// `h(q, v)`.
    pub bias: Vec<Expr>,
    /// `Q(q, v, u)`.
    pub generalized_forces: Vec<Expr>,
}

/// Derive the direct model into `ctx` (O(n^2..3): derive it only when asked).
pub fn derive_direct(ctx: &mut Ctx, model: &Model, params: &ParamTable) -> DirectModel {
    let kin = Kinematics::new(ctx, model, params);
    let mut sums = Projection::new(model.nv(), kin.trees.len());
    // Gravity in each tree's JI axes (constant) and root-body axes.
    let gravity = params.vec3(ctx, model, ParamRef::Gravity);
    let gravity_inner: Vec<V3> = kin.trees.iter().map(|t| ctx.mat_t_vec(&t.r_inner, gravity)).collect();
    let gravity_root: Vec<V3> =
        kin.trees.iter().zip(&gravity_inner).map(|(t, g)| ctx.mat_t_vec(&t.r_joint, *g)).collect();
    for b in 0..model.bodies.len() {
        let m = params.get(ctx, model, ParamRef::Mass(b));
        let inertia = params.inertia(ctx, model, b);
        let com = params.vec3(ctx, model, |k| ParamRef::Com(b, k));
        let pm = kin.point_motion(ctx, b, com);
        sums.add_translation(ctx, &pm, m, gravity_root[pm.tree]);
        sums.add_rotation(ctx, &kin.bodies[b], &inertia);
    }
    for ((tree, tree_sums), g_inner) in kin.trees.iter().zip(&sums.trees).zip(&gravity_inner) {
        if !tree.d_cols.is_empty() {
            add_root_columns(ctx, tree, tree_sums, *g_inner, &mut sums.mass, &mut sums.bias);
        }
    }
    let (mass_matrix, bias) = sums.finish(ctx);
    let generalized_forces = generalized_forces(ctx, model, params, &kin);
    DirectModel { mass_matrix, bias, generalized_forces }
}

/// The terms of `M` (upper triangle) and `h` as the bodies are projected,
/// and the per-tree sums for the root joints' constant columns.
struct Projection {
    mass: BTreeMap<(usize, usize), Terms>,
    bias: Vec<Terms>,
    trees: Vec<TreeSums>,
}

impl Projection {
    fn new(nv: usize, trees: usize) -> Projection {
        Projection {
            mass: BTreeMap::new(),
            bias: (0..nv).map(|_| Terms::default()).collect(),
            trees: (0..trees).map(|_| TreeSums::default()).collect(),
        }
    }

    /// Translational part of one body: `m (b_c . b_c')`, `b_c . m (beta - g)`
    /// (thesis eq. 2.28 with gravity as applied force) and its tree sums.
    fn add_translation(&mut self, ctx: &mut Ctx, pm: &PointMotion, m: Expr, gravity_root: V3) {
        let t = pm.tree;
        for (i, (c, bc)) in pm.cols.iter().enumerate() {
            for (c2, bc2) in &pm.cols[i..] {
                let d = ctx.dot(*bc, *bc2);
                let md = ctx.mul(m, d);
                self.mass.entry((*c, *c2)).or_default().push(md);
            }
            let entry = self.trees[t].moment.entry(*c).or_default();
            for k in 0..3 {
                let mb = ctx.mul(m, bc[k]);
                entry[k].push(mb);
            }
        }
        self.trees[t].mass.push(m);
        let residual = ctx.v_sub(pm.bias, gravity_root);
        let force = ctx.v_scale(m, residual);
        for (c, bc) in &pm.cols {
            let e = ctx.dot(*bc, force);
            self.bias[*c].push(e);
        }
        for k in 0..3 {
            let mb = ctx.mul(m, pm.bias[k]);
            self.trees[t].beta[k].push(mb);
        }
    }

    /// Rotational part of one body: `J_R^T I J_R` and `J_R^T (I sigma + omega x I omega)`.
    fn add_rotation(&mut self, ctx: &mut Ctx, bk: &BodyKinematics, inertia: &M3) {
        let i_cols: Vec<(usize, V3)> = bk.jac_rot.iter().map(|(c, col)| (*c, ctx.mat_vec(inertia, *col))).collect();
        for (i, (c, col)) in bk.jac_rot.iter().enumerate() {
            for (c2, icol2) in &i_cols[i..] {
                let d = ctx.dot(*col, *icol2);
                self.mass.entry((*c, *c2)).or_default().push(d);
            }
        }
        let i_omega = ctx.mat_vec(inertia, bk.omega);
        let gyro = ctx.cross(bk.omega, i_omega);
        let i_sigma = ctx.mat_vec(inertia, bk.omega_bias);
        let torque = ctx.v_add(i_sigma, gyro);
        for (c, col) in &bk.jac_rot {
            let e = ctx.dot(*col, torque);
            self.bias[*c].push(e);
        }
    }

    /// `M` (symmetric, both triangles sharing nodes) and `h`, each entry named.
    fn finish(&self, ctx: &mut Ctx) -> (Vec<Vec<Expr>>, Vec<Expr>) {
        let zero = ctx.zero();
        let nv = self.bias.len();
        let mut mass_matrix = vec![vec![zero; nv]; nv];
        for ((r, c), terms) in &self.mass {
            let e = terms.finish(ctx);
            let e = ctx.name(e, format!("m_direct_{r}_{c}"));
            mass_matrix[*r][*c] = e;
            mass_matrix[*c][*r] = e;
        }
        let bias = (self.bias.iter().enumerate())
            .map(|(i, t)| {
                let e = t.finish(ctx);
                ctx.name(e, format!("h_direct_{i}"))
            })
            .collect();
        (mass_matrix, bias)
    }
}

/// Tree sums against the root joint's constant columns `a_c`: `M` gets
/// `(sum m) a_c . a_c'` and `a_c . R_J (sum m b_c')`, `h` gets
/// `a_c . (R_J (sum m beta) - (sum m) g)`.
fn add_root_columns(
    ctx: &mut Ctx,
    tree: &Tree,
    sums: &TreeSums,
    g_inner: V3,
    mass: &mut BTreeMap<(usize, usize), Terms>,
    bias: &mut [Terms],
) {
    let total = sums.mass.finish(ctx);
    for (i, (c, ac)) in tree.d_cols.iter().enumerate() {
        for (c2, ac2) in &tree.d_cols[i..] {
            let d = ctx.dot(*ac, *ac2);
            let md = ctx.mul(total, d);
            mass.entry((*c, *c2)).or_default().push(md);
        }
    }
    for (c2, moment) in &sums.moment {
        let moment = [0, 1, 2].map(|k| moment[k].finish(ctx));
        let turned = ctx.mat_vec(&tree.r_joint, moment);
        for (c, ac) in &tree.d_cols {
            let d = ctx.dot(*ac, turned);
            let key = if c < c2 { (*c, *c2) } else { (*c2, *c) };
            mass.entry(key).or_default().push(d);
        }
    }
    let beta = [0, 1, 2].map(|k| sums.beta[k].finish(ctx));
    let beta_inner = ctx.mat_vec(&tree.r_joint, beta);
    let weight = ctx.v_scale(total, g_inner);
    let residual = ctx.v_sub(beta_inner, weight);
    for (c, ac) in &tree.d_cols {
        let e = ctx.dot(*ac, residual);
        bias[*c].push(e);
    }
}

/// `Q(q, v, u)`: joint inputs, springs and dampers, and loads projected on
/// the Jacobians of their points (thesis eq. 2.21-2.22).
fn generalized_forces(ctx: &mut Ctx, model: &Model, params: &ParamTable, kin: &Kinematics) -> Vec<Expr> {
    let nv = model.nv();
    let mut q_terms: Vec<Terms> = (0..nv).map(|_| Terms::default()).collect();
    // Inputs, springs and dampers act on their own coordinates.
    for (terms, tau) in q_terms.iter_mut().zip(super::forces::joint_forces(ctx, model, params)) {
        if !ctx.is_zero(tau) {
            terms.push(tau);
        }
    }
    for (load, u0) in model.loads.iter().zip(model.load_input_offsets()) {
        let b = load.body;
        match load.kind {
            LoadKind::Force { point, direction } => {
                let u = ctx.sym(Sym::U(u0 as u32));
                let dir = ctx.v3(direction);
                let f_body = ctx.v_scale(u, dir);
                let point = ctx.v3(point);
                let pm = kin.point_motion(ctx, b, point);
                let f_root = ctx.mat_vec(&kin.bodies[b].rot_tree, f_body);
                for (c, bc) in &pm.cols {
                    let e = ctx.dot(*bc, f_root);
                    q_terms[*c].push(e);
                }
                let tree = &kin.trees[pm.tree];
                if !tree.d_cols.is_empty() {
                    let f_inner = ctx.mat_vec(&tree.r_joint, f_root);
                    for (c, ac) in &tree.d_cols {
                        let e = ctx.dot(*ac, f_inner);
                        q_terms[*c].push(e);
                    }
                }
            }
            LoadKind::Torque => {
                let tau = [0, 1, 2].map(|k| ctx.sym(Sym::U((u0 + k) as u32)));
                for (c, col) in &kin.bodies[b].jac_rot {
                    let e = ctx.dot(*col, tau);
                    q_terms[*c].push(e);
                }
            }
        }
    }
    q_terms
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let e = t.finish(ctx);
            ctx.name(e, format!("q_direct_{i}"))
        })
        .collect()
}

