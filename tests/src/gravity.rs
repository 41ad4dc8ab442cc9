//! The central field on the reference side (docs/model-format.md, "Orbit
//! environment"), written from the physics in inertial coordinates and
//! independently of `eomgen::derive::gravity`: per body, the point-mass and
//! J2 force at its centre of mass and the gravity-gradient torque
//! `3 mu/|r|^5 r x (R I_c R^T) r`, as an external spatial force at the body's
//! mechanical origin in body coordinates (like the loads); and the potential.

use eomgen::model::{CentralGravity, Model};

use crate::kinematics::{BodyPose, TreeState, poses_from_state};
use crate::spatial::{Mat3, Vec3, Vec6, spatial};

fn inertia_about_com(model: &Model, body: usize) -> Mat3 {
    Mat3::from(model.bodies[body].inertia.matrix())
}

/// Gravitational acceleration of the field at `r` (inertial): `-mu r/|r|^3`
/// and the J2 term as the gradient of `U_2 = -mu J2 R^2 P2(z/|r|)/|r|^3`,
/// `a_J2 = 3/2 mu J2 R^2/|r|^4 ((5 (z/|r|)^2 - 1) r/|r| - 2 (z/|r|) e_z)`.
pub fn acceleration(c: &CentralGravity, r: &Vec3) -> Vec3 {
    let rn = r.norm();
    let rhat = r / rn;
    let mut a = -c.mu / (rn * rn) * rhat;
    if let Some(j2) = c.j2 {
        let s = r.z / rn;
        let k = 1.5 * c.mu * j2.coefficient * j2.radius * j2.radius / rn.powi(4);
        a += k * ((5.0 * s * s - 1.0) * rhat - 2.0 * s * Vec3::z());
    }
    a
}

/// The gravity-gradient torque about the CoM at `r` of a body with inertia
/// `i_inertial` about its CoM in inertial axes: `3 mu/|r|^3 r^ x (I r^)`.
pub fn gradient_torque(mu: f64, r: &Vec3, i_inertial: &Mat3) -> Vec3 {
    let rn = r.norm();
    let rhat = r / rn;
    3.0 * mu / rn.powi(3) * rhat.cross(&(i_inertial * rhat))
}

/// Per joint: the field's spatial force on the joint's child at its mechanical
/// origin, body coordinates; zeros without a central field.
pub fn body_forces(model: &Model, state: &TreeState) -> Vec<Vec6> {
    let mut out = vec![Vec6::zeros(); model.joints.len()];
    let Some(c) = model.central_gravity else { return out };
    let poses = poses_from_state(model, state);
    for (b, (body, pose)) in model.bodies.iter().zip(&poses).enumerate() {
        let com = Vec3::from(body.com);
        let r = pose.point(&com);
        let force = body.mass * acceleration(&c, &r);
        let mut torque = com.cross(&(pose.rotation.transpose() * force));
        if c.gradient {
            let i_inertial = pose.rotation * inertia_about_com(model, b) * pose.rotation.transpose();
            torque += pose.rotation.transpose() * gradient_torque(c.mu, &r, &i_inertial);
        }
        out[state.layout.joint_of_body[b]] = spatial(&torque, &(pose.rotation.transpose() * force));
    }
    out
}

/// The field's potential: per body `-mu m/|r|`, J2 `mu m J2 R^2 P2(z/|r|)/|r|^3`
/// with `P2(x) = (3x^2 - 1)/2`, and the gradient term
/// `mu/(2|r|^3) (3 r^T I r/|r|^2 - tr I)` (inertial axes).
pub fn potential(model: &Model, poses: &[BodyPose]) -> f64 {
    let Some(c) = model.central_gravity else { return 0.0 };
    let mut total = 0.0;
    for (b, (body, pose)) in model.bodies.iter().zip(poses).enumerate() {
        let r = pose.point(&Vec3::from(body.com));
        let rn = r.norm();
        total -= c.mu * body.mass / rn;
        if let Some(j2) = c.j2 {
            let s = r.z / rn;
            total += c.mu * body.mass * j2.coefficient * j2.radius.powi(2) * 0.5 * (3.0 * s * s - 1.0) / rn.powi(3);
        }
        if c.gradient {
            let i = pose.rotation * inertia_about_com(model, b) * pose.rotation.transpose();
            let rhat = r / rn;
            total += c.mu / (2.0 * rn.powi(3)) * (3.0 * rhat.dot(&(i * rhat)) - i.trace());
        }
    }
    total
}
