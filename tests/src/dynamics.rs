//! Dynamics of the joint tree: RNEA (RBDA table 5.1), CRBA (table 6.2), ABA
//! (table 7.1), generalized forces and joint reactions, in the contract's
//! coordinates: `M(q) vdot + h(q, v) = Q(q, v, u)`.

use eomgen::model::{LoadKind, Model};
use nalgebra::{DMatrix, DVector, Matrix6xX};

use crate::joints::velocity_count;
use crate::kinematics::{TreeState, tree_state};
use crate::spatial::{Mat6, Vec3, Vec6, angular, cross_force, linear, spatial};

/// Gravity as the fictitious base acceleration `a_0 = -a_g = [0; -g]` (RBDA §5.3).
fn base_acceleration(model: &Model) -> Vec6 {
    spatial(&Vec3::zeros(), &(-Vec3::from(model.gravity)))
}

fn joint_slice<'a>(model: &Model, state: &TreeState, j: usize, v: &'a [f64]) -> &'a [f64] {
    let start = state.layout.v_offset[j];
    &v[start..start + velocity_count(model.joints[j].kind)]
}

/// `S^T f` for a 6 x n subspace.
fn project(s: &Matrix6xX<f64>, f: &Vec6) -> DVector<f64> {
    s.transpose() * f
}

/// Recursive Newton-Euler (RBDA table 5.1) with gravity via `a_0 = -a_g`:
/// returns the generalized forces `tau` and the spatial force `f_i` each
/// joint transmits from parent to child (child body coordinates).
/// `external[j]` is the external force on joint `j`'s child, body coordinates.
#[allow(clippy::needless_range_loop)] // indices follow RBDA's `i`, `λ(i)` notation
fn newton_euler(
    model: &Model,
    state: &TreeState,
    vdot: &[f64],
    external: &[Vec6],
) -> (DVector<f64>, Vec<Vec6>) {
    let n = model.joints.len();
    let a_base = base_acceleration(model);
    let mut acceleration: Vec<Vec6> = Vec::with_capacity(n);
    let mut force: Vec<Vec6> = Vec::with_capacity(n);
    for j in 0..n {
        let x = &state.parent_transform[j];
        let a_parent = match state.layout.parent_joint[j] {
            None => x.motion(&a_base),
            Some(p) => x.motion(&acceleration[p]),
        };
        let vdot_j = DVector::from_column_slice(joint_slice(model, state, j, vdot));
        // a_i = i_X_λ a_λ + S_i q̈_i + c_J + v_i × v_J (RBDA table 5.1).
        let a: Vec6 = a_parent + &state.subspace[j] * vdot_j + state.velocity_acceleration[j];
        let momentum = state.inertia[j] * state.velocity[j];
        // f_i = I_i a_i + v_i ×* I_i v_i - f_i^x (RBDA table 5.1).
        force.push(state.inertia[j] * a + cross_force(&state.velocity[j], &momentum) - external[j]);
        acceleration.push(a);
    }
    let mut tau = DVector::zeros(state.layout.nv);
    for j in (0..n).rev() {
        // τ_i = S_i^T f_i (RBDA table 5.1).
        let tau_j = project(&state.subspace[j], &force[j]);
        tau.rows_mut(state.layout.v_offset[j], tau_j.len())
            .copy_from(&tau_j);
        if let Some(p) = state.layout.parent_joint[j] {
            // f_λ += λ_X_i^* f_i (RBDA table 5.1).
            let transmitted = state.parent_transform[j].inverse_force(&force[j]);
            force[p] += transmitted;
        }
    }
    (tau, force)
}

fn check_length(name: &str, values: &[f64], expected: usize) {
    assert_eq!(
        values.len(),
        expected,
        "{name} has length {}, expected {expected}",
        values.len()
    );
}

/// External spatial force of the loads on every joint's child body, at the
/// body origin in body coordinates: force load `u d` at `p` gives `[p × u d; u d]`,
/// torque load `[τ; 0]` (contract, `[[loads]]`).
pub fn load_forces(model: &Model, state: &TreeState, u: &[f64]) -> Vec<Vec6> {
    check_length("u", u, state.layout.nu);
    let mut external = vec![Vec6::zeros(); model.joints.len()];
    for (index, load) in model.loads.iter().enumerate() {
        let at = state.layout.load_offset[index];
        let j = state.layout.joint_of_body[load.body];
        external[j] += match load.kind {
            LoadKind::Force { point, direction } => {
                let f = Vec3::from(direction) * u[at];
                spatial(&Vec3::from(point).cross(&f), &f)
            }
            LoadKind::Torque => spatial(&Vec3::new(u[at], u[at + 1], u[at + 2]), &Vec3::zeros()),
        };
    }
    external
}

/// Generalized forces applied inside the joints: actuator inputs `u`
/// (conjugate to the coordinate) and springs/dampers `-k (q - rest) - c q̇`.
pub fn joint_space_forces(model: &Model, q: &[f64], v: &[f64], u: &[f64]) -> DVector<f64> {
    let state = tree_state(model, q, Some(v));
    check_length("u", u, state.layout.nu);
    let mut tau = DVector::zeros(state.layout.nv);
    for (j, joint) in model.joints.iter().enumerate() {
        let (iq, iv) = (state.layout.q_offset[j], state.layout.v_offset[j]);
        if let Some(iu) = state.layout.u_offset[j] {
            tau[iv] += u[iu];
        }
        if let Some(spring) = joint.spring
            && velocity_count(joint.kind) == 1
        {
            tau[iv] += -spring.stiffness * (q[iq] - spring.rest) - spring.damping * v[iv];
        }
    }
    tau
}

/// Generalized forces of body forces: `Σ_i J_i^T f_i` by the backward pass of
/// RBDA table 5.1 (with `f_i` = the given forces alone).
fn project_body_forces(model: &Model, state: &TreeState, forces: &[Vec6]) -> DVector<f64> {
    let mut accumulated = forces.to_vec();
    let mut tau = DVector::zeros(state.layout.nv);
    for j in (0..model.joints.len()).rev() {
        let tau_j = project(&state.subspace[j], &accumulated[j]);
        tau.rows_mut(state.layout.v_offset[j], tau_j.len())
            .copy_from(&tau_j);
        if let Some(p) = state.layout.parent_joint[j] {
            let transmitted = state.parent_transform[j].inverse_force(&accumulated[j]);
            accumulated[p] += transmitted;
        }
    }
    tau
}

/// `Q(q, v, u)`: joint inputs, springs, dampers and loads.
pub fn generalized_forces(model: &Model, q: &[f64], v: &[f64], u: &[f64]) -> DVector<f64> {
    let state = tree_state(model, q, Some(v));
    let loads = load_forces(model, &state, u);
    joint_space_forces(model, q, v, u) + project_body_forces(model, &state, &loads)
}

/// `M(q) vdot + h(q, v)` by RNEA (RBDA table 5.1), without inputs or loads
/// (a central field's forces are in `h`).
pub fn inverse_dynamics(model: &Model, q: &[f64], v: &[f64], vdot: &[f64]) -> DVector<f64> {
    let state = tree_state(model, q, Some(v));
    check_length("vdot", vdot, state.layout.nv);
    newton_euler(model, &state, vdot, &crate::gravity::body_forces(model, &state)).0
}

/// `h(q, v)`: Coriolis, centrifugal, gyroscopic and gravity terms = RNEA with `vdot = 0` (RBDA §5.3).
pub fn bias(model: &Model, q: &[f64], v: &[f64]) -> DVector<f64> {
    let nv = crate::joints::layout(model).nv;
    inverse_dynamics(model, q, v, &vec![0.0; nv])
}

/// Joint-space inertia matrix by the composite-rigid-body algorithm (RBDA table 6.2).
#[allow(clippy::needless_range_loop)] // indices follow RBDA's `i`, `λ(i)` notation
pub fn mass_matrix(model: &Model, q: &[f64]) -> DMatrix<f64> {
    let state = tree_state(model, q, None);
    let n = model.joints.len();
    let mut composite: Vec<Mat6> = state.inertia.clone();
    for i in (0..n).rev() {
        if let Some(p) = state.layout.parent_joint[i] {
            // I^c_λ += λ_X_i^* I^c_i i_X_λ (RBDA table 6.2).
            let transported = state.parent_transform[i].inertia_to_parent(&composite[i]);
            composite[p] += transported;
        }
    }
    let mut mass = DMatrix::zeros(state.layout.nv, state.layout.nv);
    for i in 0..n {
        let si = &state.subspace[i];
        if si.ncols() == 0 {
            continue;
        }
        // F = I^c_i S_i; H_ii = S_i^T F (RBDA table 6.2).
        let mut f: Matrix6xX<f64> = composite[i] * si;
        let (oi, ni) = (state.layout.v_offset[i], si.ncols());
        mass.view_mut((oi, oi), (ni, ni))
            .copy_from(&(si.transpose() * &f));
        let mut j = i;
        while let Some(p) = state.layout.parent_joint[j] {
            // F = λ_X_j^* F; j = λ(j); H_ij = F^T S_j (RBDA table 6.2).
            for k in 0..ni {
                let column = state.parent_transform[j].inverse_force(&f.column(k).into_owned());
                f.column_mut(k).copy_from(&column);
            }
            j = p;
            let sj = &state.subspace[j];
            let (oj, nj) = (state.layout.v_offset[j], sj.ncols());
            if nj > 0 {
                let block = f.transpose() * sj;
                mass.view_mut((oi, oj), (ni, nj)).copy_from(&block);
                mass.view_mut((oj, oi), (nj, ni))
                    .copy_from(&block.transpose());
            }
        }
    }
    mass
}

/// Forward dynamics by CRBA + Cholesky: solves `M vdot = Q - h`. `None` if `M`
/// is not positive definite (never for a physical model).
pub fn forward_dynamics_crba(
    model: &Model,
    q: &[f64],
    v: &[f64],
    u: &[f64],
) -> Option<DVector<f64>> {
    let rhs = generalized_forces(model, q, v, u) - bias(model, q, v);
    let cholesky = mass_matrix(model, q).cholesky()?;
    Some(cholesky.solve(&rhs))
}

/// Forward dynamics by the articulated-body algorithm (RBDA table 7.1), with
/// the loads applied as body forces `f^x` (not through `Q`).
pub fn forward_dynamics_aba(model: &Model, q: &[f64], v: &[f64], u: &[f64]) -> DVector<f64> {
    let state = tree_state(model, q, Some(v));
    let n = model.joints.len();
    let gravity = crate::gravity::body_forces(model, &state);
    let external: Vec<Vec6> = load_forces(model, &state, u).iter().zip(&gravity).map(|(l, g)| l + g).collect();
    let tau = joint_space_forces(model, q, v, u);
    let mut articulated: Vec<Mat6> = state.inertia.clone();
    // p^A_i = v_i ×* I_i v_i - f^x_i (RBDA table 7.1).
    let mut bias_force: Vec<Vec6> = (0..n)
        .map(|i| {
            cross_force(&state.velocity[i], &(state.inertia[i] * state.velocity[i])) - external[i]
        })
        .collect();
    let mut u_matrix: Vec<Matrix6xX<f64>> = vec![Matrix6xX::zeros(0); n];
    let mut d_inverse: Vec<DMatrix<f64>> = vec![DMatrix::zeros(0, 0); n];
    let mut u_force: Vec<DVector<f64>> = vec![DVector::zeros(0); n];
    for i in (0..n).rev() {
        let s = &state.subspace[i];
        let ni = s.ncols();
        let (mut inertia_a, mut bias_a) = (articulated[i], bias_force[i]);
        if ni > 0 {
            // U_i = I^A_i S_i; D_i = S_i^T U_i; u_i = τ_i - S_i^T p^A_i (RBDA table 7.1).
            let ui: Matrix6xX<f64> = articulated[i] * s;
            let di = s.transpose() * &ui;
            let di_inv = di
                .try_inverse()
                .expect("articulated inertia D_i is invertible for physical bodies");
            let tau_i = tau.rows(state.layout.v_offset[i], ni).into_owned();
            let ui_force = tau_i - s.transpose() * bias_force[i];
            // I^a = I^A - U D^-1 U^T; p^a = p^A + I^a c + U D^-1 u (RBDA table 7.1).
            inertia_a -= &ui * &di_inv * ui.transpose();
            bias_a += inertia_a * state.velocity_acceleration[i] + &ui * (&di_inv * &ui_force);
            u_matrix[i] = ui;
            d_inverse[i] = di_inv;
            u_force[i] = ui_force;
        } else {
            bias_a += inertia_a * state.velocity_acceleration[i];
        }
        if let Some(p) = state.layout.parent_joint[i] {
            // I^A_λ += λ_X_i^* I^a i_X_λ; p^A_λ += λ_X_i^* p^a (RBDA table 7.1).
            let x = &state.parent_transform[i];
            articulated[p] += x.inertia_to_parent(&inertia_a);
            bias_force[p] += x.inverse_force(&bias_a);
        }
    }
    let a_base = base_acceleration(model);
    let mut acceleration: Vec<Vec6> = Vec::with_capacity(n);
    let mut vdot = DVector::zeros(state.layout.nv);
    for i in 0..n {
        let x = &state.parent_transform[i];
        // a' = i_X_λ a_λ + c_i (RBDA table 7.1).
        let a_prime = match state.layout.parent_joint[i] {
            None => x.motion(&a_base),
            Some(p) => x.motion(&acceleration[p]),
        } + state.velocity_acceleration[i];
        let s = &state.subspace[i];
        if s.ncols() > 0 {
            // q̈_i = D_i^-1 (u_i - U_i^T a'); a_i = a' + S_i q̈_i (RBDA table 7.1).
            let vdot_i = &d_inverse[i] * (&u_force[i] - u_matrix[i].transpose() * a_prime);
            acceleration.push(a_prime + s * &vdot_i);
            vdot.rows_mut(state.layout.v_offset[i], s.ncols())
                .copy_from(&vdot_i);
        } else {
            acceleration.push(a_prime);
        }
    }
    vdot
}

/// Forward dynamics `vdot(q, v, u)` (ABA; see [`forward_dynamics_crba`] for the second route).
pub fn forward_dynamics(model: &Model, q: &[f64], v: &[f64], u: &[f64]) -> DVector<f64> {
    forward_dynamics_aba(model, q, v, u)
}

/// For every joint (file order): `[force; torque]` that the parent transmits to
/// the child through the joint (constraint, actuator, spring and damper
/// together), about the origin of `F_JO` in `F_JO` axes (= child mechanical
/// axes). RNEA (RBDA table 5.1) at `vdot = FD(q, v, u)`.
pub fn joint_reactions(model: &Model, q: &[f64], v: &[f64], u: &[f64]) -> Vec<[f64; 6]> {
    let vdot = forward_dynamics(model, q, v, u);
    let state = tree_state(model, q, Some(v));
    let gravity = crate::gravity::body_forces(model, &state);
    let external: Vec<Vec6> = load_forces(model, &state, u).iter().zip(&gravity).map(|(l, g)| l + g).collect();
    let (_, force) = newton_euler(model, &state, vdot.as_slice(), &external);
    (0..model.joints.len())
        .map(|j| {
            // JO_X_i^* f = (i_X_JO)^T f.
            let at_joint = crate::joints::outer_transform(model, j).inverse_force(&force[j]);
            let (f, n) = (linear(&at_joint), angular(&at_joint));
            [f.x, f.y, f.z, n.x, n.y, n.z]
        })
        .collect()
}

/// `dx/dt = [qdot(q, v); FD(q, v, u)]` for the state `x = [q, v]` (contract, "Coordinates and state").
pub fn state_derivative(model: &Model, x: &[f64], u: &[f64]) -> DVector<f64> {
    let nq = crate::joints::layout(model).nq;
    check_length("x", x, nq + crate::joints::layout(model).nv);
    let (q, v) = x.split_at(nq);
    let rate = crate::kinematics::qdot(model, q, v);
    let vdot = forward_dynamics(model, q, v, u);
    DVector::from_iterator(x.len(), rate.iter().chain(vdot.iter()).copied())
}
