//! The workspace-level tests, one module per subject, linked into one test
//! binary (one link instead of twenty): `cargo test -p eomgen-tests --test suite`,
//! and `cargo test --test suite bad_models::` for one module.

mod common;
mod analytic_anchors;
mod bad_models;
mod crosscheck_bundled;
mod crosscheck_random;
mod generated_determinism;
mod generated_recursive;
mod generated_selection;
mod generated_vs_interpreter;
mod generated_vs_reference;
mod linearize;
mod model_files;
mod orbit_environment;
mod passivity;
mod planted_bugs;
mod reference_closed_form;
mod reference_conservation;
mod reference_consistency;
mod reference_reactions;
mod reference_vs_model_pose;
mod scaling_guard;
mod simulate_conservation;
mod urdf_import;
