//! Shared cross-check of a derivation against the independent reference.

#![allow(dead_code)] // each test binary uses a different part

use eomgen::derive::Derived;
use eomgen::symbolic::{Env, Expr, Tape};
use eomgen_tests::compare::check_close;
use eomgen_tests::random::{random_inputs, random_state, rng};
use eomgen_tests::{dynamics, energy, kinematics};

pub const TOL: f64 = 1e-10;

/// The values of `d`'s symbolic parameters from the model file, in `Sym::P`
/// order (without them a parameter evaluates to NaN).
pub fn param_values(d: &Derived) -> Vec<f64> {
    d.params.iter().map(|p| p.value).collect()
}

/// Evaluate `outs` at a state, with the model file's parameter values.
pub fn eval(d: &Derived, outs: &[Expr], q: &[f64], v: &[f64], u: &[f64], a: &[f64]) -> Vec<f64> {
    let p = param_values(d);
    Tape::new(&d.ctx, outs).eval(&Env { q, v, u, p: &p, a })
}

/// A bug planted on the symbolic side, for the tests of the tests: applied to
/// evaluated numbers and parameter values, not to the derivation itself, so
/// that it stays meaningful however the derivation is written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Plant {
    None,
    /// Negate entry `entry` of the output named `output` (as in the error
    /// messages: "M", "h", "Q", "direct vdot", ...).
    FlipSign { output: &'static str, entry: usize },
    /// Evaluate with parameter `index` (in `Sym::P` order) set to `value`
    /// while the reference keeps the file value.
    Param { index: usize, value: f64 },
}

/// Every output of `d`, one tape each; names as in the mismatch messages.
struct Outputs {
    /// Functions of `q, v, u` only.
    plain: Vec<(&'static str, Tape)>,
    /// Functions of `q, v, u` and `vdot` (`Sym::A`).
    with_vdot: Vec<(&'static str, Tape)>,
}

impl Outputs {
    fn new(d: &Derived) -> Outputs {
        let tape = |outs: &[Expr]| Tape::new(&d.ctx, outs);
        let m_flat: Vec<Expr> = d.mass_matrix.iter().flatten().copied().collect();
        let reactions: Vec<Expr> = d.joint_reactions.iter().flatten().copied().collect();
        let plain = vec![
            ("M", tape(&m_flat)),
            ("h", tape(&d.bias)),
            ("Q", tape(&d.generalized_forces)),
            ("direct vdot", tape(&d.forward_dynamics)),
            ("ABA vdot", tape(&d.forward_dynamics_recursive)),
            ("qdot", tape(&d.qdot)),
            ("T", tape(&[d.kinetic_energy])),
            ("V", tape(&[d.potential_energy])),
            ("p", tape(&d.linear_momentum)),
            ("L", tape(&d.angular_momentum)),
            ("CoM", tape(&d.com)),
        ];
        let with_vdot = vec![("ID", tape(&d.inverse_dynamics)), ("joint reactions", tape(&reactions))];
        Outputs { plain, with_vdot }
    }
}

/// The reference values of the outputs named in [`Outputs`] at one state.
fn reference(model: &eomgen::model::Model, q: &[f64], v: &[f64], u: &[f64], vdot: &[f64], name: &str) -> Vec<f64> {
    match name {
        "M" => dynamics::mass_matrix(model, q).transpose().as_slice().to_vec(), // row-major
        "h" => dynamics::bias(model, q, v).as_slice().to_vec(),
        "Q" => dynamics::generalized_forces(model, q, v, u).as_slice().to_vec(),
        "direct vdot" | "ABA vdot" => vdot.to_vec(),
        "qdot" => kinematics::qdot(model, q, v).as_slice().to_vec(),
        "T" => vec![energy::kinetic_energy(model, q, v)],
        "V" => vec![energy::potential_energy(model, q)],
        "p" => energy::linear_momentum(model, q, v).as_slice().to_vec(),
        "L" => energy::angular_momentum(model, q, v).as_slice().to_vec(),
        "CoM" => energy::com(model, q).as_slice().to_vec(),
        "ID" => dynamics::inverse_dynamics(model, q, v, vdot).as_slice().to_vec(),
        "joint reactions" => dynamics::joint_reactions(model, q, v, u).into_iter().flatten().collect(),
        other => unreachable!("no reference for {other}"),
    }
}

/// [`try_check_model`] without a planted bug; panics on the first mismatch.
pub fn check_model(d: &Derived, seed: u64, states: usize) {
    if let Err(e) = try_check_model(d, seed, states, Plant::None) {
        panic!("{e}");
    }
}

/// Every output of `d` (M, h, Q, vdot by both routes, ID, qdot, reactions,
/// energies, momenta, CoM) against the reference at `states` random states,
/// to [`TOL`] relative. The first mismatch (a non-finite entry counts) is the error.
pub fn try_check_model(d: &Derived, seed: u64, states: usize, plant: Plant) -> Result<(), String> {
    let model = &d.model;
    let mut p = param_values(d);
    if let Plant::Param { index, value } = plant {
        p[index] = value;
    }
    let outputs = Outputs::new(d);
    let mut r = rng(seed ^ 0x5eed);
    for _ in 0..states {
        let (q, v) = random_state(model, &mut r);
        let u = random_inputs(model, &mut r);
        let (q, v, u) = (q.as_slice(), v.as_slice(), u.as_slice());
        let vdot = dynamics::forward_dynamics(model, q, v, u);
        let vdot = vdot.as_slice();
        let plain = Env { q, v, u, p: &p, a: &[] };
        let with_vdot = Env { a: vdot, ..plain };
        let tapes = outputs.plain.iter().map(|(n, t)| (*n, t, &plain));
        for (name, tape, env) in tapes.chain(outputs.with_vdot.iter().map(|(n, t)| (*n, t, &with_vdot))) {
            let mut ours = tape.eval(env);
            if let Plant::FlipSign { output, entry } = plant
                && output == name
            {
                ours[entry] = -ours[entry];
            }
            check_close(&ours, &reference(model, q, v, u, vdot, name), TOL)
                .map_err(|m| format!("{name} differs: {m}: model seed {seed}, q = {q:?}, v = {v:?}, u = {u:?}"))?;
        }
    }
    Ok(())
}

/// The bundled model files `models/*.toml`, sorted.
pub fn bundled_models() -> Vec<std::path::PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(&dir)
        .expect("models/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml") && p.file_name().is_some_and(|n| n != "Cargo.toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 7, "expected the thesis models in models/, found {files:?}");
    files
}

/// `covered` (a test's hand-written list of bundled models) names exactly the
/// bundled models, and those are exactly the files `models/*.toml`: a new
/// model cannot be left out of a cross-check.
pub fn assert_covers_bundled_models(covered: &[&str]) {
    let files: Vec<String> =
        bundled_models().iter().map(|p| p.file_stem().expect("a file name").to_string_lossy().into_owned()).collect();
    let sorted = |names: &[&str]| {
        let mut v: Vec<String> = names.iter().map(|s| s.to_string()).collect();
        v.sort();
        v
    };
    assert_eq!(sorted(eomgen_models::NAMES), files, "eomgen_models::NAMES against models/*.toml");
    assert_eq!(sorted(covered), files, "this test's list of bundled models against models/*.toml");
}
