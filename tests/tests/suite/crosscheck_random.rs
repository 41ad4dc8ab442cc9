//! The symbolic derivations (direct and recursive) against the independent
//! numeric implementation, on random trees with every joint kind, offsets,
//! orientations, full inertias, springs, actuators and loads.

use crate::common;

use common::{TOL, check_model, eval};
use eomgen::derive::derive;
use eomgen::symbolic::Expr;
use eomgen_tests::compare::relative_error;
use eomgen_tests::kinematics;
use eomgen_tests::random::{random_floating_model, random_model, random_state, rng};

#[test]
fn random_trees_match_the_reference() {
    for seed in 0..60 {
        check_model(&derive(&random_model(seed)), seed, 20);
    }
}

#[test]
fn random_floating_trees_match_the_reference() {
    for seed in 100..140 {
        check_model(&derive(&random_floating_model(seed)), seed, 20);
    }
}

#[test]
fn body_poses_and_jacobians_match_the_reference() {
    for seed in 200..230 {
        let model = random_model(seed);
        let d = derive(&model);
        let mut r = rng(seed);
        for _ in 0..5 {
            let (q, v) = random_state(&model, &mut r);
            let (q, v) = (q.as_slice(), v.as_slice());
            let poses = kinematics::body_poses(&model, q);
            for (b, out) in d.bodies.iter().enumerate() {
                let pos = eval(&d, &out.position, q, v, &[], &[]);
                assert!(relative_error(&pos, poses[b].position.as_slice()) < TOL, "position of body {b}");
                let rot: Vec<Expr> = out.rotation.iter().flatten().copied().collect();
                let rot = eval(&d, &rot, q, v, &[], &[]);
                let rot_ref: Vec<f64> = poses[b].rotation.transpose().as_slice().to_vec();
                assert!(relative_error(&rot, &rot_ref) < TOL, "rotation of body {b}");
                let jac: Vec<Expr> = out.jacobian.iter().flatten().copied().collect();
                let jac = eval(&d, &jac, q, v, &[], &[]);
                let jac_ref = kinematics::point_jacobian(&model, b, &[0.0; 3], q);
                let jac_ref: Vec<f64> = jac_ref.transpose().as_slice().to_vec();
                assert!(relative_error(&jac, &jac_ref) < TOL, "Jacobian of body {b}: {jac:?} vs {jac_ref:?}");
            }
        }
    }
}
