//! `eomgen show --direct` prints the thesis's partial-velocity model; its
//! equations are the same polynomials as CRBA's and RNEA's, so the canonical
//! text is identical line for line, while a model whose direct and default
//! forms were not the same equations would print differently.

use std::process::Command;

fn show(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_eomgen")).arg("show").args(args).output().expect("runs eomgen");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("utf-8")
}

/// The printed equation lines (`M[..] = ...`, `h[..] = ...`, `Q[..] = ...`)
/// in canonical form. Entries too large for it are printed over named
/// intermediates `w0, w1, ...` of each derivation's own expression graph, so
/// their text (even the numbering) differs between derivations that agree.
fn equations(text: &str) -> Vec<&str> {
    let intermediate = |tok: &str| tok.len() > 1 && tok.starts_with('w') && tok[1..].bytes().all(|b| b.is_ascii_digit());
    text.lines()
        .filter(|l| ["M", "h", "Q"].iter().any(|p| l.trim_start().starts_with(p)))
        .filter(|l| !l.split(|c: char| !c.is_ascii_alphanumeric() && c != '_').any(intermediate))
        .collect()
}

#[test]
fn direct_model_prints_the_same_equations() {
    for model in ["../models/planar_2dof_manipulator.toml", "../models/satellite_three_wheels.toml"] {
        let path = format!("{}/{model}", env!("CARGO_MANIFEST_DIR"));
        let default = show(&[&path, "--only", "mass-matrix,bias,forces"]);
        let direct = show(&[&path, "--only", "mass-matrix,bias,forces", "--direct"]);
        let (a, b) = (equations(&default), equations(&direct));
        assert!(a.len() >= 3, "{model}: canonical equations printed: {default}");
        assert_eq!(a, b, "{model}: the direct model prints other equations");
    }
}
