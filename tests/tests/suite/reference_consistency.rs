//! Internal consistency of the reference implementation on random trees with
//! every joint kind: two forward-dynamics routes (CRBA + Cholesky, ABA), RNEA
//! inverse dynamics, energy and momentum computed body by body, and the point
//! Jacobian against finite differences of the poses.

use eomgen_tests::compare::max_abs;
use eomgen::model::JointKind;
use eomgen_tests::compare::{relative_error, relative_error_matrix};
use eomgen_tests::spatial::{Mat3, Vec3, skew};
use eomgen_tests::*;
use nalgebra::DVector;

const SEEDS: u64 = 60;
const STATES_PER_MODEL: usize = 4;

/// A model with a state `(q, v)` and inputs `u`.
type Case = (
    eomgen::model::Model,
    DVector<f64>,
    DVector<f64>,
    DVector<f64>,
);

/// Every case the tests below run on.
fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for seed in 0..SEEDS {
        let model = if seed % 3 == 2 {
            random_floating_model(seed)
        } else {
            random_model(seed)
        };
        let mut generator = rng(1000 + seed);
        for _ in 0..STATES_PER_MODEL {
            let (q, v) = random_state(&model, &mut generator);
            let u = random_inputs(&model, &mut generator);
            out.push((model.clone(), q, v, u));
        }
    }
    out
}

#[test]
fn random_models_cover_every_joint_kind_and_input() {
    let models: Vec<_> = (0..SEEDS).map(random_model).collect();
    for kind in [
        JointKind::Fixed,
        JointKind::Revolute,
        JointKind::Prismatic,
        JointKind::Spherical,
        JointKind::Free,
    ] {
        let count = models
            .iter()
            .flat_map(|m| &m.joints)
            .filter(|j| j.kind == kind)
            .count();
        assert!(
            count >= 5,
            "only {count} {kind:?} joints in the random models"
        );
    }
    assert!(models.iter().any(|m| !m.loads.is_empty()));
    assert!(
        models
            .iter()
            .any(|m| m.joints.iter().any(|j| j.spring.is_some()))
    );
    assert!(models.iter().any(|m| {
        m.joints
            .iter()
            .filter(|j| j.parent == eomgen::model::Parent::World)
            .count()
            > 1
    }));
    assert!(models.iter().any(|m| {
        m.joints
            .iter()
            .any(|j| j.kind == JointKind::Free && j.parent != eomgen::model::Parent::World)
    }));
}

#[test]
fn layout_matches_joint_kinds() {
    for seed in 0..SEEDS {
        let model = random_model(seed);
        let layout = layout(&model);
        assert_eq!(
            layout.nq,
            model.joints.iter().map(|j| j.kind.nq()).sum::<usize>()
        );
        assert_eq!(
            layout.nv,
            model.joints.iter().map(|j| j.kind.nv()).sum::<usize>()
        );
        let actuated = model.joints.iter().filter(|j| j.actuated).count();
        assert_eq!(
            layout.nu,
            actuated + model.loads.iter().map(|l| l.kind.nu()).sum::<usize>()
        );
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for (model, q, _, _) in cases() {
        let mass = mass_matrix(&model, q.as_slice());
        assert!(
            relative_error_matrix(&mass, &mass.transpose()) < 1e-15,
            "{}",
            model.name
        );
        let eigen = mass.clone().symmetric_eigen();
        assert!(
            eigen.eigenvalues.min() > 0.0,
            "{}: eigenvalues {}",
            model.name,
            eigen.eigenvalues
        );
    }
}

#[test]
fn crba_cholesky_and_aba_forward_dynamics_agree() {
    for (model, q, v, u) in cases() {
        let aba = forward_dynamics_aba(&model, q.as_slice(), v.as_slice(), u.as_slice());
        let crba = forward_dynamics_crba(&model, q.as_slice(), v.as_slice(), u.as_slice())
            .expect("M is positive definite");
        let error = relative_error(aba.as_slice(), crba.as_slice());
        assert!(
            error < 1e-12,
            "{}: error {error:e}\nABA  {aba}\nCRBA {crba}",
            model.name
        );
    }
}

#[test]
fn inverse_dynamics_of_forward_dynamics_returns_the_generalized_forces() {
    for (model, q, v, u) in cases() {
        let vdot = forward_dynamics(&model, q.as_slice(), v.as_slice(), u.as_slice());
        let id = inverse_dynamics(&model, q.as_slice(), v.as_slice(), vdot.as_slice());
        let forces = generalized_forces(&model, q.as_slice(), v.as_slice(), u.as_slice());
        assert!(
            relative_error(id.as_slice(), forces.as_slice()) < 1e-12,
            "{}: ID {id} Q {forces}",
            model.name
        );
    }
}

#[test]
fn inverse_dynamics_is_mass_matrix_times_acceleration_plus_bias() {
    for (model, q, v, _) in cases() {
        let mut generator = rng(q.len() as u64);
        let (_, vdot) = random_state(&model, &mut generator);
        let id = inverse_dynamics(&model, q.as_slice(), v.as_slice(), vdot.as_slice());
        let expected =
            mass_matrix(&model, q.as_slice()) * &vdot + bias(&model, q.as_slice(), v.as_slice());
        assert!(
            relative_error(id.as_slice(), expected.as_slice()) < 1e-12,
            "{}",
            model.name
        );
    }
}

/// Body-by-body quantities from the point Jacobian at each CoM and the poses,
/// computed without spatial vectors: `(T, p, L_O)`.
fn energy_and_momentum_by_bodies(
    model: &eomgen::model::Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> (f64, Vec3, Vec3) {
    let poses = body_poses(model, q.as_slice());
    let (mut kinetic, mut linear, mut angular) = (0.0, Vec3::zeros(), Vec3::zeros());
    for (index, body) in model.bodies.iter().enumerate() {
        let twist = point_jacobian(model, index, &body.com, q.as_slice()) * v;
        let (omega, v_com) = (
            Vec3::new(twist[0], twist[1], twist[2]),
            Vec3::new(twist[3], twist[4], twist[5]),
        );
        let rotation = poses[index].rotation;
        let inertia_world: Mat3 =
            rotation * Mat3::from(body.inertia.matrix()) * rotation.transpose();
        let r_com = poses[index].point(&Vec3::from(body.com));
        kinetic +=
            0.5 * body.mass * v_com.norm_squared() + 0.5 * omega.dot(&(inertia_world * omega));
        linear += body.mass * v_com;
        angular += r_com.cross(&(body.mass * v_com)) + inertia_world * omega;
    }
    (kinetic, linear, angular)
}

#[test]
fn kinetic_energy_and_momentum_agree_with_mass_matrix_and_body_sums() {
    for (model, q, v, _) in cases() {
        let ke = kinetic_energy(&model, q.as_slice(), v.as_slice());
        let quadratic_form = 0.5 * v.dot(&(mass_matrix(&model, q.as_slice()) * &v));
        assert!(
            (ke - quadratic_form).abs() < 1e-12 * (1.0 + ke),
            "{}: T {ke} vs 1/2 v'Mv {quadratic_form}",
            model.name
        );
        let (ke_bodies, linear, angular) = energy_and_momentum_by_bodies(&model, &q, &v);
        assert!(
            (ke - ke_bodies).abs() < 1e-12 * (1.0 + ke),
            "{}",
            model.name
        );
        assert!(
            relative_error(
                linear_momentum(&model, q.as_slice(), v.as_slice()).as_slice(),
                linear.as_slice()
            ) < 1e-12
        );
        assert!(
            relative_error(
                angular_momentum(&model, q.as_slice(), v.as_slice()).as_slice(),
                angular.as_slice()
            ) < 1e-12
        );
        // Linear momentum = total mass times the velocity of the system CoM.
        let com_rate =
            compare::time_derivative(&model, &q, &v, &DVector::zeros(v.len()), 1e-6, |q, _| {
                DVector::from_column_slice(com(&model, q).as_slice())
            });
        assert!(
            relative_error(
                (com_rate * total_mass(&model)).as_slice(),
                linear.as_slice()
            ) < 1e-7,
            "{}",
            model.name
        );
    }
}

#[test]
fn point_jacobian_matches_finite_differences_of_poses() {
    let dt = 1e-6;
    for (model, q, v, _) in cases().into_iter().step_by(3) {
        let mut generator = rng(5 + q.len() as u64);
        for (index, _) in model.bodies.iter().enumerate() {
            let point = random::random_unit_vector(&mut generator);
            let twist = point_jacobian(&model, index, &point, q.as_slice()) * &v;
            let zero = DVector::zeros(v.len());
            let position_rate = compare::time_derivative(&model, &q, &v, &zero, dt, |q, _| {
                DVector::from_column_slice(
                    body_poses(&model, q)[index]
                        .point(&Vec3::from(point))
                        .as_slice(),
                )
            });
            let rotation_rate = compare::time_derivative(&model, &q, &v, &zero, dt, |q, _| {
                DVector::from_column_slice(body_poses(&model, q)[index].rotation.as_slice())
            });
            let rotation = body_poses(&model, q.as_slice())[index].rotation;
            // Ṙ = [ω×] R for the angular velocity ω in inertial coordinates.
            let omega_cross =
                Mat3::from_column_slice(rotation_rate.as_slice()) * rotation.transpose();
            let expected_skew = skew(&Vec3::new(twist[0], twist[1], twist[2]));
            assert!(
                max_abs((omega_cross - expected_skew).as_slice()) < 1e-7 * (1.0 + twist.amax()),
                "{} body {index}",
                model.name
            );
            let linear = [twist[3], twist[4], twist[5]];
            assert!(
                relative_error(position_rate.as_slice(), &linear) < 1e-7,
                "{} body {index}",
                model.name
            );
        }
    }
}

#[test]
fn bias_is_gravity_plus_velocity_terms() {
    // h(q, 0) is the gradient of the gravitational potential: G = dV_g/dq along any tangent.
    for (model, q, v, _) in cases().into_iter().step_by(2) {
        let zero = DVector::zeros(v.len());
        let gravity_force = bias(&model, q.as_slice(), zero.as_slice());
        // dV/dt along qdot(q, v) = G · v (springs removed by comparing against Q_spring).
        let dv = compare::time_derivative(&model, &q, &v, &zero, 1e-6, |q, _| {
            DVector::from_element(1, potential_energy(&model, q))
        });
        let spring = joint_space_forces(
            &model,
            q.as_slice(),
            zero.as_slice(),
            &vec![0.0; layout(&model).nu],
        );
        let expected = gravity_force.dot(&v) - spring.dot(&v);
        assert!(
            (dv[0] - expected).abs() < 1e-6 * (1.0 + expected.abs()),
            "{}: dV/dt {} vs (G - Q_spring)·v {expected}",
            model.name,
            dv[0]
        );
    }
}

/// The same model with its bodies listed in another order (a model file
/// lists bodies independently of joints): body `b` moves to `perm[b]`.
fn permute_bodies(model: &eomgen::model::Model, perm: &[usize]) -> eomgen::model::Model {
    let mut out = model.clone();
    for (b, body) in model.bodies.iter().enumerate() {
        out.bodies[perm[b]] = body.clone();
    }
    for joint in &mut out.joints {
        joint.child = perm[joint.child];
        if let eomgen::model::Parent::Body(p) = joint.parent {
            joint.parent = eomgen::model::Parent::Body(perm[p]);
        }
    }
    for load in &mut out.loads {
        load.body = perm[load.body];
    }
    out
}

#[test]
fn results_do_not_depend_on_the_order_of_the_body_list() {
    for seed in 0..SEEDS {
        let model = random_model(seed);
        let n = model.bodies.len();
        // Reversed and rotated: children are listed before their parents.
        let perm: Vec<usize> = (0..n)
            .map(|b| (2 * n - 1 - b + seed as usize) % n)
            .collect();
        let permuted = permute_bodies(&model, &perm);
        let mut generator = rng(8000 + seed);
        let (q, v) = random_state(&model, &mut generator);
        let u = random_inputs(&model, &mut generator);
        let (q, v, u) = (q.as_slice(), v.as_slice(), u.as_slice());
        assert!(relative_error_matrix(&mass_matrix(&model, q), &mass_matrix(&permuted, q)) < 1e-15);
        assert!(
            relative_error(
                forward_dynamics(&model, q, v, u).as_slice(),
                forward_dynamics(&permuted, q, v, u).as_slice()
            ) < 1e-14
        );
        let (reactions, reactions_permuted) = (
            joint_reactions(&model, q, v, u),
            joint_reactions(&permuted, q, v, u),
        );
        assert!(
            relative_error(reactions.as_flattened(), reactions_permuted.as_flattened()) < 1e-14
        );
        let (poses, poses_permuted) = (body_poses(&model, q), body_poses(&permuted, q));
        for b in 0..n {
            assert!(max_abs((poses[b].position - poses_permuted[perm[b]].position).as_slice()) < 1e-15);
        }
        let jacobian = point_jacobian(&model, 0, &[0.1, 0.2, 0.3], q);
        let jacobian_permuted = point_jacobian(&permuted, perm[0], &[0.1, 0.2, 0.3], q);
        assert!(relative_error_matrix(&jacobian, &jacobian_permuted) < 1e-15);
        assert!((potential_energy(&model, q) - potential_energy(&permuted, q)).abs() < 1e-12);
    }
}

#[test]
fn state_derivative_stacks_qdot_and_forward_dynamics() {
    for (model, q, v, u) in cases().into_iter().step_by(7) {
        let x: Vec<f64> = q.iter().chain(v.iter()).copied().collect();
        let xdot = state_derivative(&model, &x, u.as_slice());
        let expected: Vec<f64> = qdot(&model, q.as_slice(), v.as_slice())
            .iter()
            .chain(forward_dynamics(&model, q.as_slice(), v.as_slice(), u.as_slice()).iter())
            .copied()
            .collect();
        assert_eq!(xdot.as_slice(), expected.as_slice());
    }
}
