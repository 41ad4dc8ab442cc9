//! Numeric forward kinematics of the mechanical frames (docs/model-format.md,
//! "Frames"): used for summaries, drawings and animations, not for the
//! generated dynamics (those come from `derive`).

use super::types::*;

/// Position and attitude of a body's mechanical frame in the inertial frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Origin of F_M in F_I (m).
    pub position: [f64; 3],
    /// `R_{I,M}`: maps mechanical-frame coordinates to inertial coordinates.
    pub rotation: [[f64; 3]; 3],
}

impl Pose {
    /// The mechanical frame coinciding with the inertial frame.
    pub const IDENTITY: Pose = Pose { position: [0.0; 3], rotation: IDENTITY3 };

    /// Maps a point given in the mechanical frame to the inertial frame.
    pub fn transform_point(&self, p: [f64; 3]) -> [f64; 3] {
        add(self.position, mat_vec(&self.rotation, p))
    }
}

/// The identity rotation.
pub const IDENTITY3: [[f64; 3]; 3] = eomgen_runtime::rotation::IDENTITY3;

/// `R(q)` of a scalar-last quaternion `[qx, qy, qz, qs]` (Hamilton): the
/// runtime's formula, so that codegen and generated code share one rotation rule.
pub fn quat_to_matrix(q: [f64; 4]) -> [[f64; 3]; 3] {
    eomgen_runtime::rotation::quat_to_dcm(&q)
}

/// Rotation by `angle` about the unit vector `axis` (Rodrigues, the runtime's formula).
pub fn axis_angle_matrix(axis: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
    eomgen_runtime::rotation::axis_angle_to_dcm(&eomgen_runtime::rotation::AxisAngle { axis, angle })
}

pub(crate) fn mat_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

pub(crate) fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j]))
}

pub(crate) fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

impl Joint {
    /// Motion of F_JO relative to F_JI for this joint's coordinates `q`
    /// (a slice of length `kind.nq()`): rotation `R_{JI,JO}` and origin of F_JO in F_JI.
    pub fn motion(&self, q: &[f64]) -> ([[f64; 3]; 3], [f64; 3]) {
        self.kind.model().pose(self.axis, q)
    }
}

impl Model {
    /// Pose of every body's mechanical frame for the coordinates `q` (length `nq`).
    pub fn body_poses(&self, q: &[f64]) -> Vec<Pose> {
        let mut poses = vec![Pose::IDENTITY; self.bodies.len()];
        let mut at = 0;
        for joint in &self.joints {
            let parent = match joint.parent {
                Parent::World => Pose::IDENTITY,
                Parent::Body(p) => poses[p],
            };
            let (r_joint, d_joint) = joint.motion(&q[at..at + joint.kind.nq()]);
            at += joint.kind.nq();
            let r_inner = mat_mul(&parent.rotation, &quat_to_matrix(joint.orientation));
            let rotation = mat_mul(&r_inner, &r_joint);
            // O_child = O_JO - R_{I,child} child_point, with O_JO = O_JI + R_{I,JI} d
            let origin_jo = add(parent.transform_point(joint.parent_point), mat_vec(&r_inner, d_joint));
            let position = sub(origin_jo, mat_vec(&rotation, joint.child_point));
            poses[joint.child] = Pose { position, rotation };
        }
        poses
    }

    /// Total mass, system CoM in F_I, and inertia about the system CoM in F_I
    /// axes (parallel-axis theorem), for the coordinates `q`.
    pub fn mass_properties(&self, q: &[f64]) -> (f64, [f64; 3], [[f64; 3]; 3]) {
        let poses = self.body_poses(q);
        let total: f64 = self.bodies.iter().map(|b| b.mass).sum();
        let mut com = [0.0; 3];
        let coms: Vec<[f64; 3]> =
            self.bodies.iter().zip(&poses).map(|(b, p)| p.transform_point(b.com)).collect();
        for (b, c) in self.bodies.iter().zip(&coms) {
            com = add(com, c.map(|x| x * b.mass / total));
        }
        let mut inertia = [[0.0; 3]; 3];
        for ((b, p), c) in self.bodies.iter().zip(&poses).zip(&coms) {
            let rt = [0, 1, 2].map(|i| [0, 1, 2].map(|j| p.rotation[j][i]));
            let rotated = mat_mul(&mat_mul(&p.rotation, &b.inertia.matrix()), &rt);
            let d = sub(*c, com);
            let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            for i in 0..3 {
                for j in 0..3 {
                    let delta = if i == j { 1.0 } else { 0.0 };
                    inertia[i][j] += rotated[i][j] + b.mass * (d2 * delta - d[i] * d[j]);
                }
            }
        }
        (total, com, inertia)
    }
}
