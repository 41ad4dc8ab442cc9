//! The integration tests of `eomgen`, one module per subject, linked into one
//! test binary (one link instead of twenty): `cargo test -p eomgen --test suite`,
//! and `cargo test --test suite emit_rust::` for one module.

mod viz_support;
mod campaign;
mod cli_check;
mod cli_show;
mod cli_simulate;
mod direct_vs_crba;
mod emit_builder;
mod emit_cli;
mod emit_layout;
mod emit_rust;
mod emit_selection;
mod model_names;
mod reliability;
mod reliability_fuzz;
mod report_html;
mod runtime_version;
mod schema;
mod show_direct;
mod snapshot_generated;
mod symbolic_models;
mod viz_browser;
mod viz_files;
