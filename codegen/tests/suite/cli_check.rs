//! `eomgen check` as a user runs it: the built binary on the bundled models
//! and on a bad model.

use std::path::Path;
use std::process::Command;

fn eomgen() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_eomgen"));
    c.current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("..")).env("NO_COLOR", "1");
    c
}

#[test]
fn check_accepts_the_bundled_models() {
    let mut models: Vec<String> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("../models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| format!("models/{}", p.file_name().unwrap().to_string_lossy()))
        .collect();
    models.sort();
    assert!(models.len() >= 7);
    let out = eomgen().arg("check").args(&models).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("models/four_body.toml: ok"), "{stdout}");
    assert!(stdout.contains("nq = 10, nv = 9, nu = 3"), "{stdout}");
    assert!(stdout.contains("ja               revolute  bus -> panel actuated"), "{stdout}");
    assert!(stdout.contains("total mass 529 kg"), "{stdout}");
}

#[test]
fn check_prints_every_problem_with_a_snippet_and_fails() {
    let out = eomgen()
        .args(["check", "models/four_body.toml", "tests/bad-models/many_problems.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("tests/bad-models/many_problems.toml has 8 problems"), "{stderr}");
    assert!(stderr.contains("body `bus` has mass -500; it must be >= 0"), "{stderr}");
    assert!(stderr.contains("mass = -500.0"), "snippet missing:\n{stderr}");
    assert!(stderr.contains("orientation is not a unit quaternion"), "{stderr}");
    // The valid file is still summarised.
    assert!(String::from_utf8_lossy(&out.stdout).contains("models/four_body.toml: ok"));
}

#[test]
fn check_needs_a_model_and_reports_missing_files() {
    let out = eomgen().arg("check").output().unwrap();
    assert!(!out.status.success());
    let out = eomgen().args(["check", "models/no_such_model.toml"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read the model file"));
}
