//! Energy, momentum and centre of mass of the whole system.

use eomgen::model::Model;

use crate::joints::velocity_count;
use crate::kinematics::{poses_from_state, tree_state};
use crate::spatial::{Vec3, Vec6, angular, linear};

/// `T = Σ_i 1/2 v_i · I_i v_i` from the body spatial velocities (RBDA eq. 2.67).
pub fn kinetic_energy(model: &Model, q: &[f64], v: &[f64]) -> f64 {
    let state = tree_state(model, q, Some(v));
    (0..model.joints.len())
        .map(|j| 0.5 * state.velocity[j].dot(&(state.inertia[j] * state.velocity[j])))
        .sum()
}

/// `V = -Σ_i m_i g · r_com,i + Σ_springs 1/2 k (q - rest)^2`, plus a central
/// field's potential ([`crate::gravity::potential`]).
pub fn potential_energy(model: &Model, q: &[f64]) -> f64 {
    let state = tree_state(model, q, None);
    let poses = poses_from_state(model, &state);
    let gravity = Vec3::from(model.gravity);
    let gravitational: f64 = model
        .bodies
        .iter()
        .zip(&poses)
        .map(|(body, pose)| -body.mass * gravity.dot(&pose.point(&Vec3::from(body.com))))
        .sum();
    let elastic: f64 = model
        .joints
        .iter()
        .enumerate()
        .filter(|(_, joint)| velocity_count(joint.kind) == 1)
        .filter_map(|(j, joint)| joint.spring.map(|s| (state.layout.q_offset[j], s)))
        .map(|(iq, spring)| 0.5 * spring.stiffness * (q[iq] - spring.rest).powi(2))
        .sum();
    gravitational + crate::gravity::potential(model, &poses) + elastic
}

/// Total spatial momentum `Σ_i 0_X_i^* I_i v_i` in inertial Plücker coordinates:
/// `[angular momentum about the inertial origin; linear momentum]` (RBDA eq. 2.70).
pub fn spatial_momentum(model: &Model, q: &[f64], v: &[f64]) -> Vec6 {
    let state = tree_state(model, q, Some(v));
    (0..model.joints.len())
        .map(|j| state.world_transform[j].inverse_force(&(state.inertia[j] * state.velocity[j])))
        .sum()
}

/// Linear momentum `Σ m_i v_com,i`, inertial frame.
pub fn linear_momentum(model: &Model, q: &[f64], v: &[f64]) -> Vec3 {
    linear(&spatial_momentum(model, q, v))
}

/// Angular momentum about the inertial origin, inertial frame.
pub fn angular_momentum(model: &Model, q: &[f64], v: &[f64]) -> Vec3 {
    angular(&spatial_momentum(model, q, v))
}

/// Total mass of the bodies.
pub fn total_mass(model: &Model) -> f64 {
    model.bodies.iter().map(|b| b.mass).sum()
}

/// System centre of mass in the inertial frame.
pub fn com(model: &Model, q: &[f64]) -> Vec3 {
    let state = tree_state(model, q, None);
    let poses = poses_from_state(model, &state);
    let weighted: Vec3 = model
        .bodies
        .iter()
        .zip(&poses)
        .map(|(b, pose)| b.mass * pose.point(&Vec3::from(b.com)))
        .sum();
    weighted / total_mass(model)
}
