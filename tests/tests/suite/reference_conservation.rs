//! Physics invariants of the reference forward dynamics, by central finite
//! differences along the true motion `(qdot(q, v), FD(q, v, u))`: the energy
//! balance and conservation of momentum. These do not reuse the dynamics
//! algorithms' own algebra (only poses, velocities and energies), so they
//! check the joint models, `c_J` of the free joint and the quaternion rates.

use eomgen_tests::compare::max_abs;
use eomgen_tests::compare::time_derivative;
use eomgen_tests::*;
use nalgebra::DVector;

const DT: f64 = 1e-5;

/// `d(T + V)/dt = v · Q_nc`, where `Q_nc` is `Q` without the spring
/// (conservative) part: inputs, loads and dampers.
#[test]
fn energy_rate_equals_power_of_inputs_loads_and_dampers() {
    for seed in 0..80 {
        let model = random_model(seed);
        let mut generator = rng(2000 + seed);
        for _ in 0..3 {
            let (q, v) = random_state(&model, &mut generator);
            let u = random_inputs(&model, &mut generator);
            let vdot = forward_dynamics(&model, q.as_slice(), v.as_slice(), u.as_slice());
            let energy_rate = time_derivative(&model, &q, &v, &vdot, DT, |q, v| {
                DVector::from_element(
                    1,
                    kinetic_energy(&model, q, v) + potential_energy(&model, q),
                )
            })[0];
            let forces = generalized_forces(&model, q.as_slice(), v.as_slice(), u.as_slice());
            let layout = layout(&model);
            let mut nonconservative = forces.clone();
            for (j, joint) in model.joints.iter().enumerate() {
                if let (Some(spring), 1) = (joint.spring, joint.kind.nv()) {
                    nonconservative[layout.v_offset[j]] +=
                        spring.stiffness * (q[layout.q_offset[j]] - spring.rest);
                }
            }
            let power = nonconservative.dot(&v);
            let scale = 1.0
                + kinetic_energy(&model, q.as_slice(), v.as_slice())
                + forces.abs().dot(&v.abs());
            assert!(
                (energy_rate - power).abs() < 1e-7 * scale,
                "{}: dE/dt {energy_rate} vs power {power} (scale {scale})",
                model.name
            );
        }
    }
}

/// A passive system without dampers in free space keeps its energy: the
/// strict special case of the balance above.
#[test]
fn passive_undamped_system_conserves_energy() {
    for seed in 0..40 {
        let mut model = random_model(seed);
        model.loads.clear();
        for joint in &mut model.joints {
            if let Some(spring) = &mut joint.spring {
                spring.damping = 0.0;
            }
        }
        let mut generator = rng(3000 + seed);
        let (q, v) = random_state(&model, &mut generator);
        let u = DVector::zeros(layout(&model).nu);
        let vdot = forward_dynamics(&model, q.as_slice(), v.as_slice(), u.as_slice());
        let energy_rate = time_derivative(&model, &q, &v, &vdot, DT, |q, v| {
            DVector::from_element(
                1,
                kinetic_energy(&model, q, v) + potential_energy(&model, q),
            )
        })[0];
        let scale = 1.0 + kinetic_energy(&model, q.as_slice(), v.as_slice());
        assert!(
            energy_rate.abs() < 1e-7 * scale,
            "{}: dE/dt = {energy_rate}",
            model.name
        );
    }
}

/// A free-floating tree without gravity or external loads, driven only by
/// internal actuators, springs and dampers (each acting equally and oppositely
/// on parent and child), keeps its linear momentum and its angular momentum
/// about the inertial origin.
#[test]
fn free_floating_tree_conserves_linear_and_angular_momentum() {
    for seed in 0..80 {
        let model = random_floating_model(seed);
        let mut generator = rng(4000 + seed);
        for _ in 0..3 {
            let (q, v) = random_state(&model, &mut generator);
            let u = random_inputs(&model, &mut generator);
            let vdot = forward_dynamics(&model, q.as_slice(), v.as_slice(), u.as_slice());
            let momentum_rate = time_derivative(&model, &q, &v, &vdot, DT, |q, v| {
                DVector::from_column_slice(spatial_momentum(&model, q, v).as_slice())
            });
            let scale =
                1.0 + spatial_momentum(&model, q.as_slice(), v.as_slice()).amax() + vdot.amax();
            assert!(
                max_abs(momentum_rate.as_slice()) < 1e-7 * scale,
                "{}: d[L; p]/dt = {momentum_rate}",
                model.name
            );
        }
    }
}

/// Under uniform gravity alone the system CoM of a free-floating tree falls
/// with `g`: `d p/dt = m_total g`, angular momentum about the CoM aside.
#[test]
fn free_floating_tree_under_gravity_falls_with_g() {
    for seed in 0..30 {
        let mut model = random_floating_model(seed);
        model.gravity = [0.3, -1.0, -9.81];
        let mut generator = rng(5000 + seed);
        let (q, v) = random_state(&model, &mut generator);
        let u = random_inputs(&model, &mut generator);
        let vdot = forward_dynamics(&model, q.as_slice(), v.as_slice(), u.as_slice());
        let rate = time_derivative(&model, &q, &v, &vdot, DT, |q, v| {
            DVector::from_column_slice(linear_momentum(&model, q, v).as_slice())
        });
        let expected = nalgebra::Vector3::from(model.gravity) * total_mass(&model);
        assert!(
            max_abs((rate - DVector::from_column_slice(expected.as_slice())).as_slice())
                < 1e-7 * (1.0 + vdot.amax()),
            "{}",
            model.name
        );
    }
}
