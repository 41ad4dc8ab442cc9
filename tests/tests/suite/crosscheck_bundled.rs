//! Every bundled model: the symbolic direct and recursive models against the
//! independent numeric implementation on 1000 random states each, to 1e-10
//! relative (M, h, Q, vdot by both routes, ID, qdot, reactions, energies,
//! momenta, CoM).

use crate::common;

use eomgen::derive::derive;

#[test]
fn bundled_models_match_the_reference() {
    let files = common::bundled_models();
    assert!(files.len() >= 7, "expected the thesis models in models/, found {files:?}");
    for (i, path) in files.iter().enumerate() {
        let model = eomgen::model::load_file(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        common::check_model(&derive(&model), 7000 + i as u64, 1000);
    }
}
