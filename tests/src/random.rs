//! Random physical models and states for property tests: trees with every
//! joint kind, offsets, orientations, full inertia tensors, springs, actuators
//! and loads, built directly as `eomgen::model::Model` values.

use eomgen::model::{Body, Inertia, Joint, JointKind, Load, LoadKind, Model, Parent, Spring};
use nalgebra::DVector;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::joints::layout;
use crate::spatial::{Mat3, Vec3, quaternion_matrix};

/// A seeded generator for the helpers below.
pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

fn uniform<R: Rng + ?Sized>(rng: &mut R, low: f64, high: f64) -> f64 {
    low + (high - low) * rng.random::<f64>()
}

fn random_vector<R: Rng + ?Sized>(rng: &mut R, half_width: f64) -> [f64; 3] {
    [
        uniform(rng, -half_width, half_width),
        uniform(rng, -half_width, half_width),
        uniform(rng, -half_width, half_width),
    ]
}

/// A uniformly distributed unit 3-vector.
pub fn random_unit_vector<R: Rng + ?Sized>(rng: &mut R) -> [f64; 3] {
    loop {
        let v = Vec3::from(random_vector(rng, 1.0));
        let norm = v.norm();
        if (0.1..=1.0).contains(&norm) {
            let u = v / norm;
            return [u.x, u.y, u.z];
        }
    }
}

/// A uniformly distributed unit quaternion `[qx, qy, qz, qs]`.
pub fn random_unit_quaternion<R: Rng + ?Sized>(rng: &mut R) -> [f64; 4] {
    loop {
        let q: [f64; 4] = std::array::from_fn(|_| uniform(rng, -1.0, 1.0));
        let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        if (0.1..=1.0).contains(&norm) {
            return q.map(|x| x / norm);
        }
    }
}

/// Inertia of a homogeneous box of random sides, rotated randomly: positive
/// definite and satisfying the triangle inequality by construction.
fn random_inertia<R: Rng + ?Sized>(rng: &mut R, mass: f64) -> Inertia {
    let [a, b, c] = [
        uniform(rng, 0.2, 1.5),
        uniform(rng, 0.2, 1.5),
        uniform(rng, 0.2, 1.5),
    ];
    let principal = Vec3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (mass / 12.0);
    if rng.random_bool(0.25) {
        return Inertia::principal(principal.x, principal.y, principal.z);
    }
    let rotation = quaternion_matrix(&random_unit_quaternion(rng));
    let tensor: Mat3 = rotation * Mat3::from_diagonal(&principal) * rotation.transpose();
    Inertia::full(
        tensor[(0, 0)],
        tensor[(1, 1)],
        tensor[(2, 2)],
        tensor[(0, 1)],
        tensor[(0, 2)],
        tensor[(1, 2)],
    )
}

fn random_kind<R: Rng + ?Sized>(rng: &mut R) -> JointKind {
    match rng.random_range(0..10) {
        0..=2 => JointKind::Revolute,
        3..=4 => JointKind::Prismatic,
        5..=6 => JointKind::Spherical,
        7..=8 => JointKind::Free,
        _ => JointKind::Fixed,
    }
}

/// A random tree of 1 to 6 bodies attached to `world` (possibly several
/// roots), with all joint kinds, gravity, springs, actuators and loads.
pub fn random_model(seed: u64) -> Model {
    build_random_model(seed, false)
}

/// A random single tree whose root is a free joint to `world`, without
/// gravity or loads (internal actuators, springs and dampers only): its total
/// linear and angular momentum are conserved.
pub fn random_floating_model(seed: u64) -> Model {
    build_random_model(seed, true)
}

fn build_random_model(seed: u64, floating: bool) -> Model {
    let mut rng = rng(seed);
    let body_count = rng.random_range(1..=6usize);
    let mut bodies = Vec::with_capacity(body_count);
    let mut joints = Vec::with_capacity(body_count);
    for i in 0..body_count {
        let mass = uniform(&mut rng, 0.5, 5.0);
        bodies.push(Body {
            name: format!("body_{i}"),
            mass,
            com: random_vector(&mut rng, 0.5),
            inertia: random_inertia(&mut rng, mass),
            shape: None,
        });
        joints.push(random_joint(&mut rng, i, floating));
    }
    if joints.iter().all(|j| j.kind == JointKind::Fixed) {
        joints[0].kind = JointKind::Spherical;
    }
    let loads = if floating { Vec::new() } else { random_loads(&mut rng, body_count) };
    let gravity = if !floating && rng.random_bool(0.7) {
        let g = Vec3::from(random_unit_vector(&mut rng)) * 9.81;
        [g.x, g.y, g.z]
    } else {
        [0.0; 3]
    };
    Model {
        name: format!("random_{seed}"),
        description: format!("random test tree, seed {seed}"),
        gravity,
        central_gravity: None,
        bodies,
        joints,
        loads,
        symbolic: Vec::new(),
        initial: Vec::new(),
    }
}

/// Joint `i` of a random tree (to `world` or an earlier body), with its
/// child `body_i`; a free root when `floating`.
fn random_joint<R: Rng + ?Sized>(rng: &mut R, i: usize, floating: bool) -> Joint {
    // Several roots unless floating; the first joint always hangs on the world.
    let parent = if i == 0 || (!floating && rng.random_bool(0.2)) {
        Parent::World
    } else {
        Parent::Body(rng.random_range(0..i))
    };
    let kind = if floating && i == 0 {
        JointKind::Free
    } else {
        random_kind(rng)
    };
    let one_dof = matches!(kind, JointKind::Revolute | JointKind::Prismatic);
    let spring = (one_dof && rng.random_bool(0.5)).then(|| Spring {
        stiffness: uniform(rng, 0.0, 5.0),
        damping: uniform(rng, 0.0, 1.0),
        rest: uniform(rng, -1.0, 1.0),
    });
    Joint {
        name: format!("joint_{i}"),
        kind,
        parent,
        child: i,
        parent_point: random_vector(rng, 1.0),
        child_point: random_vector(rng, 0.5),
        axis: if one_dof {
            random_unit_vector(rng)
        } else {
            [0.0, 0.0, 1.0]
        },
        orientation: if rng.random_bool(0.3) {
            [0.0, 0.0, 0.0, 1.0]
        } else {
            random_unit_quaternion(rng)
        },
        actuated: one_dof && rng.random_bool(0.7),
        spring,
    }
}

/// Up to three random forces and torques on the bodies.
fn random_loads<R: Rng + ?Sized>(rng: &mut R, body_count: usize) -> Vec<Load> {
    let mut loads = Vec::new();
    for k in 0..rng.random_range(0..=3usize) {
        let body = rng.random_range(0..body_count);
        let kind = if rng.random_bool(0.5) {
            LoadKind::Force {
                point: random_vector(rng, 1.0),
                direction: random_unit_vector(rng),
            }
        } else {
            LoadKind::Torque
        };
        loads.push(Load {
            name: format!("load_{k}"),
            body,
            kind,
        });
    }
    loads
}

/// A random state `(q, v)`: angles in [-π, π], displacements and positions
/// in [-1, 1] and [-2, 2], unit quaternions, rates in [-2, 2].
pub fn random_state<R: Rng + ?Sized>(model: &Model, rng: &mut R) -> (DVector<f64>, DVector<f64>) {
    let layout = layout(model);
    let mut q = DVector::zeros(layout.nq);
    for (j, joint) in model.joints.iter().enumerate() {
        let at = layout.q_offset[j];
        match joint.kind {
            JointKind::Fixed => {}
            JointKind::Revolute => {
                q[at] = uniform(rng, -std::f64::consts::PI, std::f64::consts::PI)
            }
            JointKind::Prismatic => q[at] = uniform(rng, -1.0, 1.0),
            JointKind::Spherical => q
                .rows_mut(at, 4)
                .copy_from_slice(&random_unit_quaternion(rng)),
            JointKind::Free if model.central_gravity.is_some() && joint.parent == Parent::World => {
                // In orbit: 6600 to 8000 km from the centre, any direction.
                let dir = random_vector(rng, 1.0);
                let r = uniform(rng, 6.6e6, 8.0e6) / Vec3::from(dir).norm().max(1e-3);
                q.rows_mut(at, 3).copy_from_slice(&dir.map(|x| x * r));
                q.rows_mut(at + 3, 4)
                    .copy_from_slice(&random_unit_quaternion(rng));
            }
            JointKind::Free => {
                q.rows_mut(at, 3).copy_from_slice(&random_vector(rng, 2.0));
                q.rows_mut(at + 3, 4)
                    .copy_from_slice(&random_unit_quaternion(rng));
            }
        }
    }
    let v = DVector::from_fn(layout.nv, |_, _| uniform(rng, -2.0, 2.0));
    (q, v)
}

/// Random inputs `u` in [-3, 3].
pub fn random_inputs<R: Rng + ?Sized>(model: &Model, rng: &mut R) -> DVector<f64> {
    DVector::from_fn(layout(model).nu, |_, _| uniform(rng, -3.0, 3.0))
}
