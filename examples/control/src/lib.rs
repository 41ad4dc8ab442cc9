//! Control examples on the bundled generated models (`eomgen-models`).
//!
//! - [`slew`]: quaternion-feedback PD attitude slew with three reaction wheels.
//! - [`arm`]: computed-torque tracking of a three-link arm on a free-floating bus.
//! - [`lqr`]: LQR of the planar two-link arm about its upright equilibrium.
//! - [`ilqr`]: iLQR swing-up of the same arm, from hanging down to upright.
//!
//! Each example returns its figures as a struct; `examples/*.rs` print them
//! and `tests/figures.rs` asserts on them. [`care`] is the Riccati solver.

pub mod arm;
pub mod care;
pub mod ilqr;
pub mod lqr;
pub mod slew;

use eomgen_runtime::rotation::Quat;

/// Rotation angle (rad, in [0, π]) of a unit quaternion `[qx, qy, qz, qs]`.
pub fn quat_angle(q: &Quat) -> f64 {
    2.0 * (q[0] * q[0] + q[1] * q[1] + q[2] * q[2])
        .sqrt()
        .atan2(q[3].abs())
}

/// Euclidean norm.
pub fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}
