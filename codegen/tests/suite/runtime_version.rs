//! Generated code against the runtime version it was generated for, and
//! against another: the runtime's real `version` module is compiled with rustc
//! as a stand-in `eomgen_runtime` crate under a chosen version, and the check
//! item the emitter writes is compiled against it.

use std::path::{Path, PathBuf};
use std::process::Command;

use eomgen::runtime_version::{mismatch_message, required_runtime, runtime_check};

fn version_module() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../runtime/src/version.rs").canonicalize().unwrap()
}

/// Compiles a stand-in runtime of version `version` and, against it, a crate
/// holding `item`. Returns rustc's stderr of the second step if it failed.
fn compile_against(version: (u64, u64, u64), item: &str, dir: &Path) -> Result<(), String> {
    let (major, minor, patch) = version;
    std::fs::create_dir_all(dir).unwrap();
    let lib = dir.join("runtime.rs");
    std::fs::write(&lib, format!("#[path = {:?}]\npub mod version;\n", version_module())).unwrap();
    let out = Command::new("rustc")
        .args(["--edition", "2024", "--crate-type", "rlib", "--crate-name", "eomgen_runtime", "-o"])
        .arg(dir.join("libeomgen_runtime.rlib"))
        .arg(&lib)
        .env("CARGO_PKG_VERSION", format!("{major}.{minor}.{patch}"))
        .env("CARGO_PKG_VERSION_MAJOR", major.to_string())
        .env("CARGO_PKG_VERSION_MINOR", minor.to_string())
        .env("CARGO_PKG_VERSION_PATCH", patch.to_string())
        .output()
        .expect("rustc runs");
    assert!(out.status.success(), "stand-in runtime: {}", String::from_utf8_lossy(&out.stderr));
    let user = dir.join("generated.rs");
    std::fs::write(&user, item).unwrap();
    let out = Command::new("rustc")
        .args(["--edition", "2024", "--crate-type", "rlib", "--crate-name", "generated", "-o"])
        .arg(dir.join("libgenerated.rlib"))
        .arg("--extern")
        .arg(format!("eomgen_runtime={}", dir.join("libeomgen_runtime.rlib").display()))
        .arg(&user)
        .output()
        .expect("rustc runs");
    if out.status.success() { Ok(()) } else { Err(String::from_utf8_lossy(&out.stderr).into_owned()) }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eomgen-runtime-version-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn generated_code_compiles_against_its_runtime_and_fails_clearly_against_another() {
    let item = runtime_check().to_string();
    let (major, minor, patch) = required_runtime();
    let ok_dir = scratch("same");
    compile_against((major, minor, patch), &item, &ok_dir).unwrap_or_else(|e| panic!("same version: {e}"));
    // A later patch release is compatible too.
    compile_against((major, minor, patch + 1), &item, &ok_dir).unwrap_or_else(|e| panic!("later patch: {e}"));

    let incompatible = if major == 0 { (0, minor + 1, 0) } else { (major + 1, 0, 0) };
    let older = if patch > 0 { (major, minor, patch - 1) } else if major == 0 { (0, minor.wrapping_sub(1), 9) } else { (major - 1, 9, 9) };
    for version in [incompatible, older] {
        let dir = scratch("other");
        let stderr = compile_against(version, &item, &dir).expect_err("an incompatible runtime must not compile");
        assert!(stderr.contains(&mismatch_message()), "{version:?}: rustc said\n{stderr}");
        let _ = std::fs::remove_dir_all(&dir);
    }
    let _ = std::fs::remove_dir_all(&ok_dir);
}

#[test]
fn every_generated_module_carries_the_check() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/planar_2dof_manipulator.toml");
    let model = eomgen::model::load_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let text = eomgen::generate_rust(&model).unwrap();
    let (major, minor, patch) = required_runtime();
    let call = format!("eomgen_runtime::version::compatible({major}, {minor}, {patch})");
    assert!(text.contains(&call), "no `{call}` in the generated module");
}
