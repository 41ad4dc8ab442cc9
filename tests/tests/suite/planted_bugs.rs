//! Tests of the tests: the cross-check of `common::try_check_model` must fail
//! when a bug is planted in what it checks. The bugs are planted in evaluated
//! numbers and parameter values (see `common::Plant`), so they mean the same
//! whatever the derivation looks like inside.
//!
//! - a sign flip in one entry of the direct model's `h` of the planar arm
//!   (8 symbolic parameters);
//! - a wrong value of each symbolic parameter of the solar-array model (13).
//!
//! The compiled-code counterparts are in `generated_vs_reference.rs`.

use crate::common;

use common::{Plant, try_check_model};
use eomgen::derive::{Derived, derive};
use eomgen::symbolic::{Env, Tape};
use eomgen_tests::compare::check_close;

const STATES: usize = 20;

fn derived(name: &str) -> Derived {
    let path = format!("{}/../models/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    derive(&eomgen::model::load_file(&path).unwrap_or_else(|e| panic!("{e}")))
}

#[test]
fn a_sign_flip_in_any_entry_of_the_planar_h_is_caught() {
    let d = derived("planar_2dof_manipulator");
    assert_eq!(d.params.len(), 8);
    try_check_model(&d, 1, STATES, Plant::None).unwrap();
    for entry in 0..d.bias.len() {
        let err = try_check_model(&d, 1, STATES, Plant::FlipSign { output: "h", entry }).unwrap_err();
        assert!(err.starts_with(&format!("h differs: entry {entry}:")), "{err}");
    }
    // Every other output too, first entry.
    for output in ["M", "Q", "direct vdot", "ABA vdot", "ID", "T", "V", "CoM", "joint reactions"] {
        let err = try_check_model(&d, 2, STATES, Plant::FlipSign { output, entry: 0 }).unwrap_err();
        assert!(err.starts_with(&format!("{output} differs")), "{output}: {err}");
    }
}

#[test]
fn a_wrong_value_of_any_solar_array_parameter_is_caught() {
    let d = derived("solar_array_deployment");
    assert_eq!(d.params.len(), 13, "four hinge springs (k, c, rest) and a panel mass");
    try_check_model(&d, 3, STATES, Plant::None).unwrap();
    for (index, p) in d.params.iter().enumerate() {
        // 1 % off, and off at all where the file value is 0 (the rest angles).
        let value = 1.01 * p.value + 0.01;
        let err = try_check_model(&d, 3, STATES, Plant::Param { index, value }).expect_err(&p.path);
        assert!(err.contains("differs"), "{}: {err}", p.path);
    }
}

/// Before parameters reached the `Env`, a symbolic parameter evaluated to NaN
/// and the old NaN-blind fold counted that as agreement. Both halves of that
/// failure: the values are NaN without parameters, and the shared comparison
/// rejects them.
#[test]
fn evaluating_without_parameter_values_is_caught() {
    let d = derived("planar_2dof_manipulator");
    let (q, v) = d.model.initial_state();
    let h = Tape::new(&d.ctx, &d.bias).eval(&Env { q: &q, v: &v, ..Default::default() });
    assert!(h.iter().all(|x| x.is_nan()), "{h:?}");
    let reference = eomgen_tests::dynamics::bias(&d.model, &q, &v);
    assert!(check_close(&h, reference.as_slice(), 1.0).is_err());
    let old_fold = h.iter().zip(reference.iter()).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    assert_eq!(old_fold, 0.0, "the old comparison saw no difference at all");
}
