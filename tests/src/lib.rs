//! Independent numeric implementation of multibody dynamics (Featherstone,
//! *Rigid Body Dynamics Algorithms*, "RBDA"), sharing no algorithmic code
//! with `eomgen`: it reads the plain data of `eomgen::model::Model` and
//! computes the coordinate layout, frames and dynamics itself, in the
//! coordinates of the contract (docs/model-format.md):
//! `M(q) vdot + h(q, v) = Q(q, v, u)`.
//!
//! Functions take `q`, `v`, `u`, `vdot` as slices (`DVector::as_slice()`) and
//! panic if a length does not match the model's layout (a test oracle).

pub mod compare;
pub mod dynamics;
pub mod energy;
pub mod gravity;
pub mod joints;
pub mod kinematics;
pub mod params;
pub mod random;
pub mod spatial;

pub use dynamics::{
    bias, forward_dynamics, forward_dynamics_aba, forward_dynamics_crba, generalized_forces,
    inverse_dynamics, joint_reactions, joint_space_forces, mass_matrix, state_derivative,
};
pub use energy::{
    angular_momentum, com, kinetic_energy, linear_momentum, potential_energy, spatial_momentum,
    total_mass,
};
pub use joints::{Layout, layout};
pub use kinematics::{BodyPose, body_poses, point_jacobian, qdot};
pub use random::{random_floating_model, random_inputs, random_model, random_state, rng};
