//! Joint reactions of the reference implementation: for every body, Newton's
//! and Euler's laws hold with the forces of its own joint, minus those of its
//! children's joints, gravity and the loads; the reaction's component along
//! the joint's free directions is exactly the joint's applied force.

use eomgen_tests::compare::max_abs;
use eomgen::model::{JointKind, LoadKind, Model, Parent};
use eomgen_tests::compare::time_derivative;
use eomgen_tests::spatial::{Mat3, Vec3};
use eomgen_tests::*;
use nalgebra::DVector;

const DT: f64 = 1e-5;

/// Reaction of joint `j` in inertial axes and the inertial position of its application point (F_JO origin).
fn reaction_in_world(
    model: &Model,
    poses: &[BodyPose],
    reactions: &[[f64; 6]],
    j: usize,
) -> (Vec3, Vec3, Vec3) {
    let joint = &model.joints[j];
    let pose = &poses[joint.child];
    let r = &reactions[j];
    let force = pose.rotation * Vec3::new(r[0], r[1], r[2]);
    let torque = pose.rotation * Vec3::new(r[3], r[4], r[5]);
    (force, torque, pose.point(&Vec3::from(joint.child_point)))
}

#[test]
fn every_body_obeys_newton_and_euler_with_the_joint_reactions() {
    for seed in 0..50 {
        let model = random_model(seed);
        let mut generator = rng(6000 + seed);
        for _ in 0..2 {
            let (q, v) = random_state(&model, &mut generator);
            let u = random_inputs(&model, &mut generator);
            let vdot = forward_dynamics(&model, q.as_slice(), v.as_slice(), u.as_slice());
            let reactions = joint_reactions(&model, q.as_slice(), v.as_slice(), u.as_slice());
            let poses = body_poses(&model, q.as_slice());
            let layout = layout(&model);
            for (b, body) in model.bodies.iter().enumerate() {
                // CoM acceleration and angular acceleration by differentiating the CoM twist along the motion.
                let twist_at = |q: &[f64], v: &[f64]| {
                    point_jacobian(&model, b, &body.com, q) * DVector::from_column_slice(v)
                };
                let twist = twist_at(q.as_slice(), v.as_slice());
                let twist_rate = time_derivative(&model, &q, &v, &vdot, DT, twist_at);
                let omega = Vec3::new(twist[0], twist[1], twist[2]);
                let alpha = Vec3::new(twist_rate[0], twist_rate[1], twist_rate[2]);
                let a_com = Vec3::new(twist_rate[3], twist_rate[4], twist_rate[5]);
                let r_com = poses[b].point(&Vec3::from(body.com));
                let rotation = poses[b].rotation;
                let inertia: Mat3 =
                    rotation * Mat3::from(body.inertia.matrix()) * rotation.transpose();

                let mut force = body.mass * Vec3::from(model.gravity);
                let mut moment = Vec3::zeros();
                let own = layout.joint_of_body[b];
                let (f, n, at) = reaction_in_world(&model, &poses, &reactions, own);
                force += f;
                moment += n + (at - r_com).cross(&f);
                for (k, joint) in model.joints.iter().enumerate() {
                    if joint.parent == Parent::Body(b) {
                        let (f, n, at) = reaction_in_world(&model, &poses, &reactions, k);
                        force -= f;
                        moment -= n + (at - r_com).cross(&f);
                    }
                }
                for (index, load) in model.loads.iter().enumerate().filter(|(_, l)| l.body == b) {
                    let at = layout.load_offset[index];
                    match load.kind {
                        LoadKind::Force { point, direction } => {
                            let f = rotation * Vec3::from(direction) * u[at];
                            force += f;
                            moment += (poses[b].point(&Vec3::from(point)) - r_com).cross(&f);
                        }
                        LoadKind::Torque => {
                            moment += rotation * Vec3::new(u[at], u[at + 1], u[at + 2])
                        }
                    }
                }
                let scale =
                    1.0 + force.abs().max() + moment.abs().max() + body.mass * a_com.abs().max();
                // Newton: m a_com = Σ F.
                assert!(
                    max_abs((body.mass * a_com - force).as_slice()) < 1e-6 * scale,
                    "{} body {b}: m a {} vs F {}",
                    model.name,
                    body.mass * a_com,
                    force
                );
                // Euler about the CoM: I α + ω × I ω = Σ M_com.
                let euler = inertia * alpha + omega.cross(&(inertia * omega));
                assert!(
                    max_abs((euler - moment).as_slice()) < 1e-6 * scale,
                    "{} body {b}: dH/dt {euler} vs M {moment}",
                    model.name
                );
            }
        }
    }
}

/// Projected on the joint's motion directions (in F_JO), the reaction is the
/// generalized force applied in the joint: revolute torque along the axis and
/// prismatic force along the axis = input + spring + damper; a spherical
/// joint transmits no torque and a free joint nothing at all.
#[test]
fn reaction_along_the_joint_freedom_is_the_applied_joint_force() {
    for seed in 0..60 {
        let model = random_model(seed);
        let mut generator = rng(7000 + seed);
        let (q, v) = random_state(&model, &mut generator);
        let u = random_inputs(&model, &mut generator);
        let reactions = joint_reactions(&model, q.as_slice(), v.as_slice(), u.as_slice());
        let applied = joint_space_forces(&model, q.as_slice(), v.as_slice(), u.as_slice());
        let layout = layout(&model);
        let scale = 1.0 + max_abs(reactions.as_flattened());
        for (j, joint) in model.joints.iter().enumerate() {
            let r = reactions[j];
            let (force, torque) = (Vec3::new(r[0], r[1], r[2]), Vec3::new(r[3], r[4], r[5]));
            let axis = Vec3::from(joint.axis);
            let tolerance = 1e-11 * scale;
            match joint.kind {
                JointKind::Revolute => assert!(
                    (torque.dot(&axis) - applied[layout.v_offset[j]]).abs() < tolerance,
                    "{} joint {j}",
                    model.name
                ),
                JointKind::Prismatic => assert!(
                    (force.dot(&axis) - applied[layout.v_offset[j]]).abs() < tolerance,
                    "{} joint {j}",
                    model.name
                ),
                JointKind::Spherical => assert!(
                    max_abs(torque.as_slice()) < tolerance,
                    "{} joint {j}: {torque}",
                    model.name
                ),
                JointKind::Free => assert!(
                    max_abs(force.as_slice()).max(max_abs(torque.as_slice())) < tolerance,
                    "{} joint {j}: {r:?}",
                    model.name
                ),
                JointKind::Fixed => {}
            }
        }
    }
}
