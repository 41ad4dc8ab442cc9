//! Golden snapshots (insta) of the generated Rust of two small models, so that
//! any change of the generated text shows in review as a diff of
//! `tests/suite/snapshots/*.snap`. After an intended change of the emitter or the
//! derivation: `cargo insta review` (or `INSTA_UPDATE=always cargo test -p
//! eomgen --test suite snapshot_generated::`) and commit the new snapshots.

use std::path::PathBuf;

fn generated(name: &str) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models").join(format!("{name}.toml"));
    let model = eomgen::model::load_file(&path).unwrap_or_else(|e| panic!("{e}"));
    eomgen::generate_rust(&model).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Fixed base, two revolute joints, gravity, eight symbolic parameters.
#[test]
fn planar_2dof_manipulator_generated_code() {
    insta::assert_snapshot!("planar_2dof_manipulator", generated("planar_2dof_manipulator"));
}

/// One free body: quaternion kinematics and the gyroscopic terms.
#[test]
fn axisymmetric_top_generated_code() {
    insta::assert_snapshot!("axisymmetric_top", generated("axisymmetric_top"));
}
