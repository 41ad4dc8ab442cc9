//! The reference frame chain agrees with `eomgen`'s own numeric poses
//! (`Model::body_poses`, used for drawings and summaries) and mass
//! properties: the two were written independently from the contract, so a
//! disagreement means one of them misreads it.

use eomgen_tests::compare::relative_error;
use eomgen_tests::*;

#[test]
fn body_poses_and_com_agree_with_eomgen_model_poses() {
    for seed in 0..60 {
        let model = random_model(seed);
        let mut generator = rng(9000 + seed);
        for _ in 0..3 {
            let (q, _) = random_state(&model, &mut generator);
            let ours = body_poses(&model, q.as_slice());
            let theirs = model.body_poses(q.as_slice());
            for (b, (a, e)) in ours.iter().zip(&theirs).enumerate() {
                assert!(
                    relative_error(a.position.as_slice(), &e.position) < 1e-13,
                    "{} body {b}: position {} vs {:?}",
                    model.name,
                    a.position,
                    e.position
                );
                let rotation: Vec<f64> = (0..3)
                    .flat_map(|i| (0..3).map(move |j| (i, j)))
                    .map(|(i, j)| a.rotation[(i, j)])
                    .collect();
                assert!(
                    relative_error(&rotation, e.rotation.as_flattened()) < 1e-13,
                    "{} body {b}: rotation",
                    model.name
                );
            }
            let (mass, system_com, _) = model.mass_properties(q.as_slice());
            assert!((mass - total_mass(&model)).abs() < 1e-13);
            assert!(
                relative_error(com(&model, q.as_slice()).as_slice(), &system_com) < 1e-13,
                "{}",
                model.name
            );
        }
    }
}
