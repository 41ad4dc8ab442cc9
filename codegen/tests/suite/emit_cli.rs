//! `eomgen generate` and `eomgen eval` end to end (the built binary).

use std::path::PathBuf;
use std::process::{Command, Output};

fn model(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models").join(format!("{name}.toml"))
}

fn eomgen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eomgen")).args(args).output().expect("run eomgen")
}

fn json(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(|x| x.as_f64().expect("number")).collect()
}

#[test]
fn generate_prints_the_module_and_writes_files() {
    let path = model("satellite_three_wheels");
    let out = eomgen(&["generate", path.to_str().unwrap()]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    syn::parse_file(&text).unwrap();
    assert!(text.contains("impl eomgen_runtime::Dynamics<10, 9, 7> for SatelliteThreeWheels"));

    let dir = std::env::temp_dir().join(format!("eomgen-cli-gen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("sat.rs");
    let out = eomgen(&["generate", path.to_str().unwrap(), "-o", file.to_str().unwrap()]);
    assert!(out.status.success());
    assert!(out.stdout.is_empty());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), text, "file and stdout agree (deterministic)");

    let out = eomgen(&["generate", path.to_str().unwrap(), "--symbolic", "bus.mass"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("pub bus_mass: f64"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn generate_reports_bad_models_with_exit_status_1() {
    let dir = std::env::temp_dir().join(format!("eomgen-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"bad\"\n[[bodies]]\nname = \"b\"\nmass = 0.0\ninertia = [1.0, 1.0, 1.0]\n").unwrap();
    let out = eomgen(&["generate", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    assert!(String::from_utf8_lossy(&out.stderr).contains("mass"), "{}", String::from_utf8_lossy(&out.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn eval_prints_every_quantity_with_the_model_sizes() {
    let path = model("satellite_three_wheels");
    let j = json(&eomgen(&["eval", path.to_str().unwrap()]));
    let m = j["mass_matrix"].as_array().unwrap();
    assert_eq!(m.len(), 9);
    assert!(m.iter().all(|row| row.as_array().unwrap().len() == 9));
    for (key, n) in [("bias", 9), ("generalized_forces", 9), ("vdot", 9), ("qdot", 10), ("linear_momentum", 3), ("angular_momentum", 3), ("com", 3)] {
        assert_eq!(floats(&j[key]).len(), n, "{key}");
    }
    // Default state is [initial]: the bus spins, the wheels turn, so T > 0; free space: V = 0.
    assert!(j["kinetic_energy"].as_f64().unwrap() > 0.0);
    assert_eq!(j["potential_energy"].as_f64().unwrap(), 0.0);

    // The same numbers as the library interpreter at an explicit state.
    let q = "0.1,0.2,0.3,0.1,0.2,0.3,0.9273618495495704,0.5,-0.5,1";
    let v = "0.1,-0.2,0.3,0.01,0.02,-0.03,10,-20,5";
    let u = "0.1,0.2,-0.3,1,0,0,0.5";
    let j = json(&eomgen(&["eval", path.to_str().unwrap(), "--q", q, "--v", v, "--u", u]));
    let parse = |s: &str| s.split(',').map(|x| x.parse::<f64>().unwrap()).collect::<Vec<_>>();
    let model = eomgen::model::load_file(&path).unwrap();
    let mut interp = eomgen::interp::Interpreted::new(&model);
    let mut vdot = vec![0.0; 9];
    interp.vdot(&parse(q), &parse(v), &parse(u), &mut vdot).unwrap();
    // serde_json's default float parser may be off by an ulp; the printing is exact.
    for (a, b) in floats(&j["vdot"]).iter().zip(&vdot) {
        assert!((a - b).abs() <= 1e-15 * b.abs(), "vdot {a} vs {b}");
    }
}

#[test]
fn eval_param_overrides_any_scalar_parameter() {
    let path = model("planar_2dof_manipulator");
    let p = path.to_str().unwrap();
    let base = json(&eomgen(&["eval", p, "--q", "0.3,-0.2", "--v", "0,0"]));
    // A leading minus is a value, not a flag.
    let neg = json(&eomgen(&["eval", p, "--q", "-0.3,0.2", "--v", "-1,0"]));
    assert_eq!(floats(&neg["qdot"]), vec![-1.0, 0.0]);
    // Not symbolic in the file: becomes a symbol for this evaluation.
    let heavy = json(&eomgen(&["eval", p, "--q", "0.3,-0.2", "--v", "0,0", "--param", "link2.mass=10"]));
    let m0 = base["mass_matrix"][1][1].as_f64().unwrap();
    let m1 = heavy["mass_matrix"][1][1].as_f64().unwrap();
    assert!(m1 > m0, "heavier link2 increases M[1][1]: {m0} -> {m1}");
    let g0 = json(&eomgen(&["eval", p, "--q", "0.3,-0.2", "--param", "gravity.y=0", "--param", "gravity.x=0", "--param", "gravity.z=0"]));
    assert_eq!(g0["potential_energy"].as_f64().unwrap(), 0.0);
}

#[test]
fn eval_rejects_bad_input_with_clear_errors() {
    let path = model("planar_2dof_manipulator");
    let p = path.to_str().unwrap();
    for (args, needle) in [
        (vec!["--q", "1,2,3"], "--q has 3 values, the model needs 2"),
        (vec!["--v", "1,nan"], "finite"),
        (vec!["--u", "1,abc"], "not a number"),
        (vec!["--param", "link9.mass=1"], "unknown parameter `link9.mass`"),
        (vec!["--param", "link1.inertia=1"], "scalars"),
        (vec!["--param", "link1.mass"], "PATH=VALUE"),
        (vec!["--param", "link1.mass=inf"], "not finite"),
    ] {
        let mut all = vec!["eval", p];
        all.extend(args.iter().copied());
        let out = eomgen(&all);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
}
