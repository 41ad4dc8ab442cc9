//! Every bundled model: the symbolic direct and recursive models against the
//! independent numeric implementation on 1000 random states each, to 1e-10
//! relative (M, h, Q, vdot by both routes, ID, qdot, reactions, energies,
//! momenta, CoM).

use crate::common;

use eomgen::derive::derive;
use std::path::PathBuf;

fn bundled_models() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("models/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml") && p.file_name().is_some_and(|n| n != "Cargo.toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn bundled_models_match_the_reference() {
    let files = bundled_models();
    assert!(files.len() >= 7, "expected the thesis models in models/, found {files:?}");
    for (i, path) in files.iter().enumerate() {
        let model = eomgen::model::load_file(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        common::check_model(&derive(&model), 7000 + i as u64, 1000);
    }
}
