//! `eomgen::Builder` (build.rs use): files per model name, no rewrite of
//! unchanged output, located errors identical to `eomgen check`'s text,
//! symbolic overrides.

use std::path::{Path, PathBuf};

fn models_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eomgen-builder-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn mtime(p: &Path) -> std::time::SystemTime {
    std::fs::metadata(p).and_then(|m| m.modified()).unwrap()
}

#[test]
fn writes_one_file_per_model_and_leaves_unchanged_files_alone() {
    let out = temp_dir("write");
    let models = [models_dir().join("planar_2dof_manipulator.toml"), models_dir().join("satellite_three_wheels.toml")];
    let files = eomgen::Builder::new().models(&models).out_dir(&out).quiet(true).generate().unwrap();
    assert_eq!(files, vec![out.join("planar_2dof_manipulator.rs"), out.join("satellite_three_wheels.rs")]);
    let text = std::fs::read_to_string(&files[1]).unwrap();
    syn::parse_file(&text).unwrap();
    assert!(text.contains("pub struct SatelliteThreeWheels"));
    assert!(text.contains("from satellite_three_wheels.toml"), "header names the source file");

    // Same input: same bytes, file not rewritten (mtime kept), so cargo does not rebuild.
    let before = mtime(&files[1]);
    std::thread::sleep(std::time::Duration::from_millis(20));
    eomgen::Builder::new().models(&models).out_dir(&out).quiet(true).generate().unwrap();
    assert_eq!(mtime(&files[1]), before);
    assert_eq!(std::fs::read_to_string(&files[1]).unwrap(), text);

    // A changed file is rewritten.
    std::fs::write(&files[1], "stale").unwrap();
    eomgen::Builder::new().model(&models[1]).out_dir(&out).quiet(true).generate().unwrap();
    assert_eq!(std::fs::read_to_string(&files[1]).unwrap(), text);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_model_error_displays_as_check_does() {
    let dir = temp_dir("bad");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "name = \"bad\"\n[[bodies]]\nname = \"b\"\nmass = -1.0\ninertia = [1.0, 1.0, 1.0]\n\
         [[joints]]\nname = \"j\"\nkind = \"free\"\nparent = \"world\"\nchild = \"b\"\n",
    )
    .unwrap();
    let err = eomgen::Builder::new().model(&bad).out_dir(&dir).quiet(true).generate().unwrap_err();
    let expected = eomgen::model::load_file(&bad).unwrap_err().to_string();
    assert_eq!(err.to_string(), expected);
    assert!(expected.contains("bad.toml:4:"), "located at the mass line: {expected}");
    assert!(matches!(err, eomgen::Error::Model(_)));
    assert!(!dir.join("bad.rs").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn symbolic_override_changes_the_params_struct() {
    let out = temp_dir("symbolic");
    let model = models_dir().join("satellite_three_wheels.toml");
    let files = eomgen::Builder::new()
        .model(&model)
        .symbolic(["bus.mass", "wheel_x.inertia"])
        .out_dir(&out)
        .quiet(true)
        .generate()
        .unwrap();
    let text = std::fs::read_to_string(&files[0]).unwrap();
    for field in ["pub bus_mass: f64", "pub wheel_x_inertia_xx: f64", "pub wheel_x_inertia_zz: f64"] {
        assert!(text.contains(field), "missing {field}");
    }
    assert!(text.contains("bus_mass: 500.0"), "default is the file value");
    assert!(text.contains("p.bus_mass"), "the mass is read from the parameters");

    let err = eomgen::Builder::new().model(&model).symbolic(["bus.colour"]).out_dir(&out).quiet(true).generate();
    let msg = err.unwrap_err().to_string();
    assert!(msg.contains("bus.colour"), "{msg}");
    let _ = std::fs::remove_dir_all(&out);
}

/// Set in the child process of [`no_out_dir_is_an_error_not_a_panic`].
const CHILD: &str = "EOMGEN_BUILDER_TEST_CHILD";

#[test]
fn no_out_dir_is_an_error_not_a_panic() {
    if std::env::var_os(CHILD).is_some() {
        assert!(std::env::var_os("OUT_DIR").is_none(), "the parent removed OUT_DIR");
        let err = eomgen::Builder::new().model(models_dir().join("four_body.toml")).quiet(true).generate();
        assert!(matches!(err, Err(eomgen::Error::NoOutDir)), "{err:?}");
        return;
    }
    // Whether or not this process has OUT_DIR (cargo may set it for tests),
    // run this test again in a child process without it.
    // The test's name in the harness: its module path without the crate's.
    let module = module_path!().split_once("::").map_or("", |(_, m)| m);
    let name = format!("{module}::no_out_dir_is_an_error_not_a_panic");
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", &name, "--test-threads=1"])
        .env_remove("OUT_DIR")
        .env(CHILD, "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("1 passed"), "the child ran the check: {stdout}");
}
