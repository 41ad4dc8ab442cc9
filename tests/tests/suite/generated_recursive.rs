//! The compiled recursive outputs of every bundled model (crate
//! `eomgen-models`) against the independent numeric implementation:
//! forward dynamics by both routes and through the trait, inverse dynamics,
//! joint reactions, body poses and Jacobians, on random states.

use eomgen_runtime::Dynamics;
use eomgen_tests::compare::relative_error;
use eomgen_tests::random::{random_inputs, random_state, rng};
use eomgen_tests::{dynamics, kinematics};

const TOL: f64 = 1e-10;

fn model_file(name: &str) -> eomgen::model::Model {
    let path = format!("{}/../models/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    eomgen::model::load_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

macro_rules! check {
    ($($module:ident :: $ty:ident),* $(,)?) => {$({
        let name = stringify!($module);
        let model = model_file(name);
        let sys = eomgen_models::$module::$ty::default();
        let mut r = rng(42);
        for _ in 0..200 {
            let (q, v) = random_state(&model, &mut r);
            let u = random_inputs(&model, &mut r);
            let q: [f64; _] = q.as_slice().try_into().unwrap();
            let v: [f64; _] = v.as_slice().try_into().unwrap();
            let u: [f64; _] = u.as_slice().try_into().unwrap();
            let vdot_ref = dynamics::forward_dynamics(&model, &q, &v, &u);
            for (what, got) in [
                ("direct", sys.forward_dynamics_direct(&q, &v, &u)),
                ("recursive", sys.forward_dynamics_recursive(&q, &v, &u)),
                ("trait", sys.forward_dynamics(&q, &v, &u)),
            ] {
                assert!(relative_error(&got, vdot_ref.as_slice()) < TOL, "{name}: forward dynamics ({what})");
            }
            let vdot: [f64; _] = vdot_ref.as_slice().try_into().unwrap();
            let id = sys.inverse_dynamics(&q, &v, &vdot);
            assert!(relative_error(&id, dynamics::inverse_dynamics(&model, &q, &v, &vdot).as_slice()) < TOL, "{name}: ID");
            let rx: Vec<f64> = sys.joint_reactions(&q, &v, &u).into_iter().flatten().collect();
            let rx_ref: Vec<f64> = dynamics::joint_reactions(&model, &q, &v, &u).into_iter().flatten().collect();
            assert!(relative_error(&rx, &rx_ref) < TOL, "{name}: joint reactions");
            let poses = kinematics::body_poses(&model, &q);
            let pos: Vec<f64> = sys.body_positions(&q).into_iter().flatten().collect();
            let pos_ref: Vec<f64> = poses.iter().flat_map(|p| p.position.iter().copied().collect::<Vec<_>>()).collect();
            assert!(relative_error(&pos, &pos_ref) < TOL, "{name}: body positions");
            let rot: Vec<f64> = sys.body_rotations(&q).into_iter().flatten().collect();
            let rot_ref: Vec<f64> = poses.iter().flat_map(|p| p.rotation.transpose().as_slice().to_vec()).collect();
            assert!(relative_error(&rot, &rot_ref) < TOL, "{name}: body rotations");
            let jac = sys.body_jacobians(&q);
            for b in 0..model.bodies.len() {
                let j_ref = kinematics::point_jacobian(&model, b, &[0.0; 3], &q);
                let j: Vec<f64> = jac[6 * b..6 * b + 6].iter().flatten().copied().collect();
                assert!(relative_error(&j, j_ref.transpose().as_slice()) < TOL, "{name}: Jacobian of body {b}");
            }
        }
    })*};
}

#[test]
fn compiled_recursive_outputs_match_the_reference() {
    check!(
        four_body::FourBody,
        planar_2dof_manipulator::Planar2dofManipulator,
        satellite_arm_wheel::SatelliteArmWheel,
        satellite_three_link_arm::SatelliteThreeLinkArm,
        satellite_three_wheels::SatelliteThreeWheels,
        solar_array_deployment::SolarArrayDeployment,
        two_body_spherical::TwoBodySpherical,
    );
}
