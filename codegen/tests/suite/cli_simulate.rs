//! `eomgen simulate` as a user runs it: the built binary on the bundled
//! satellite (short runs), the files it writes, the summary it prints, and
//! the errors for bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const MODEL: &str = "models/satellite_three_wheels.toml";

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn eomgen() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_eomgen"));
    c.current_dir(workspace()).env("NO_COLOR", "1");
    c
}

/// A fresh, empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_simulate_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn succeed(out: &Output) -> String {
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "exit {:?}\n{stdout}\n{}", out.status, text(&out.stderr));
    stdout
}

/// The number after `key` on the summary line starting with `line_start`.
fn figure(summary: &str, line_start: &str, key: &str) -> f64 {
    let line = summary
        .lines()
        .find(|l| l.trim_start().starts_with(line_start))
        .unwrap_or_else(|| panic!("no line `{line_start}` in\n{summary}"));
    let at = line.find(key).unwrap_or_else(|| panic!("no `{key}` in `{line}`")) + key.len();
    let number: String = line[at..]
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_digit() || "+-.e".contains(*c))
        .collect();
    number.parse().unwrap_or_else(|_| panic!("`{number}` after `{key}` in `{line}`"))
}

struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let content = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut lines = content.lines();
        let header = lines.next().unwrap().split(',').map(str::to_owned).collect();
        let rows = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
        Csv { header, rows }
    }
    fn column(&self, name: &str) -> Vec<f64> {
        let i = self.header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
        self.rows.iter().map(|r| r[i]).collect()
    }
}

fn expected_header(model: &eomgen::model::Model) -> Vec<String> {
    let mut h = vec!["t".to_string()];
    h.extend(model.q_names());
    h.extend(model.v_names());
    h.extend(model.u_names());
    h.extend(
        [
            "kinetic_energy",
            "potential_energy",
            "energy",
            "linear_momentum.x",
            "linear_momentum.y",
            "linear_momentum.z",
            "angular_momentum.x",
            "angular_momentum.y",
            "angular_momentum.z",
        ]
        .map(String::from),
    );
    h
}

#[test]
fn short_run_writes_the_trajectory_and_prints_the_drifts() {
    let dir = scratch("short_run");
    let out = eomgen()
        .args(["simulate", MODEL, "--duration", "20", "--output-interval", "0.5", "-o"])
        .arg(&dir)
        .output()
        .unwrap();
    let summary = succeed(&out);
    let model = eomgen::model::load_file(workspace().join(MODEL)).unwrap();

    let csv = Csv::read(&dir.join("trajectory.csv"));
    assert_eq!(csv.header, expected_header(&model));
    assert_eq!(csv.header.len(), 1 + 10 + 9 + 7 + 9);
    assert_eq!(csv.rows.len(), 41, "t = 0, 0.5, ..., 20");
    assert!(csv.rows.iter().all(|r| r.len() == csv.header.len() && r.iter().all(|x| x.is_finite())));
    let t = csv.column("t");
    assert!(t.windows(2).all(|w| (w[1] - w[0] - 0.5).abs() < 1e-12), "{t:?}");
    // Starts from [initial]; zero inputs recorded.
    let (q0, v0) = model.initial_state();
    let first: Vec<f64> = csv.rows[0][1..1 + 19].to_vec();
    assert_eq!(first, q0.iter().chain(&v0).copied().collect::<Vec<_>>());
    assert!(csv.column("wheel_x.torque").iter().all(|&u| u == 0.0));

    // The summary: counts, final state matching the last row, drifts.
    assert!(summary.contains("satellite_three_wheels: nq = 10, nv = 9, nu = 7 (interpreted, not compiled)"), "{summary}");
    assert!(summary.contains("integrator: DOP853, tol 1e-10, output every 0.5 s"), "{summary}");
    assert!(summary.contains("inputs: all 7 zero"), "{summary}");
    let steps = figure(&summary, "simulated 20 s", "):");
    assert!((1.0..40.0).contains(&steps), "natural adaptive steps, not one per sample: {steps}");
    let rate = figure(&summary, "wheel_x.rate", "wheel_x.rate");
    let last_rate = *csv.column("wheel_x.rate").last().unwrap();
    assert!((rate - last_rate).abs() <= 1e-8 * last_rate.abs(), "{rate} vs {last_rate}");
    let energy = figure(&summary, "energy:", "initial");
    let e0 = csv.column("energy")[0];
    assert!((energy - e0).abs() <= 1e-9 * e0, "printed {energy}, file {e0}");
    let energy_drift = figure(&summary, "energy:", "max relative drift");
    let momentum_drift = figure(&summary, "|angular momentum|:", "max relative drift");
    assert!(energy_drift < 1e-8 && momentum_drift < 1e-8, "{summary}");
    // The printed drift is the one in the file.
    let e = csv.column("energy");
    let file_drift = eomgen_runtime::linalg::max_abs(e.iter().map(|x| x - e[0])) / e[0].abs();
    assert!((energy_drift - file_drift).abs() <= 0.01 * file_drift + 1e-300, "{energy_drift} vs {file_drift}");
    let quaternion_error = figure(&summary, "quaternion norm:", "| |q| - 1 |");
    assert!(quaternion_error <= 1e-14, "{summary}");
    assert!(summary.contains("energy and momentum are conserved by this model"), "{summary}");
    assert!(summary.contains(&format!("wrote {} (41 rows, 36 columns)", dir.join("trajectory.csv").display())), "{summary}");
    assert!(text(&out.stderr).is_empty(), "no progress bar when stderr is not a terminal: {}", text(&out.stderr));
}

#[test]
fn default_output_directory_is_out_slash_model_name() {
    let cwd = scratch("default_dir");
    let out = Command::new(env!("CARGO_BIN_EXE_eomgen"))
        .current_dir(&cwd)
        .arg("simulate")
        .arg(workspace().join(MODEL))
        .args(["--duration", "1"])
        .output()
        .unwrap();
    let summary = succeed(&out);
    let csv = Csv::read(&cwd.join("out/satellite_three_wheels/trajectory.csv"));
    assert_eq!(csv.rows.len(), 11, "default output every 0.1 s");
    assert!(summary.contains("wrote out/satellite_three_wheels/trajectory.csv (11 rows"), "{summary}");
}

#[test]
fn constant_inputs_rk4_and_dopri5() {
    let dir = scratch("inputs");
    let out = eomgen()
        .args(["simulate", MODEL, "--duration", "2", "--step", "0.01", "--input", "wheel_x.torque=0.05"])
        .args(["--input", "magnetorquer.z=-0.002", "-o"])
        .arg(&dir)
        .output()
        .unwrap();
    let summary = succeed(&out);
    assert!(summary.contains("integrator: RK4, step 0.01 s"), "{summary}");
    assert!(summary.contains("inputs: constant wheel_x.torque = 0.05, magnetorquer.z = -0.002; the others zero"), "{summary}");
    assert!(summary.contains("energy is not conserved: non-zero inputs"), "{summary}");
    let steps = figure(&summary, "simulated 2 s", "):");
    assert_eq!(steps, 200.0, "{summary}");
    let csv = Csv::read(&dir.join("trajectory.csv"));
    assert!(csv.column("wheel_x.torque").iter().all(|&u| u == 0.05));
    assert!(csv.column("magnetorquer.z").iter().all(|&u| u == -0.002));
    // The motor torque spins the wheel up relative to the bus.
    let rate = csv.column("wheel_x.rate");
    assert!(rate.last().unwrap() - rate[0] > 0.5, "{rate:?}");

    let out = eomgen()
        .args(["simulate", MODEL, "--duration", "5", "--method", "dopri5", "--tol", "1e-8", "-o"])
        .arg(&dir)
        .output()
        .unwrap();
    let summary = succeed(&out);
    assert!(summary.contains("integrator: DOPRI5, tol 1e-8"), "{summary}");
}

fn fails(args: &[&str]) -> String {
    let out = eomgen().args(args).output().unwrap();
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: stdout {}\nstderr {stderr}", text(&out.stdout));
    assert!(out.stdout.is_empty(), "{args:?}: {}", text(&out.stdout));
    stderr
}

#[test]
fn bad_input_gives_a_clear_error_and_exit_1() {
    let dir = scratch("bad_input");
    let o = dir.to_str().unwrap();
    let e = fails(&["simulate", "models/no_such_model.toml", "-o", o]);
    assert!(e.contains("models/no_such_model.toml") && e.contains("cannot read the model file"), "{e}");
    let e = fails(&["simulate", MODEL, "--duration", "-5", "-o", o]);
    assert!(e.contains("--duration must be a positive number of seconds, got -5"), "{e}");
    let e = fails(&["simulate", MODEL, "--duration", "nan", "-o", o]);
    assert!(e.contains("--duration must be a positive number"), "{e}");
    let e = fails(&["simulate", "tests/bad-models/many_problems.toml", "-o", o]);
    assert!(e.contains("tests/bad-models/many_problems.toml has 8 problems"), "{e}");
    let e = fails(&["simulate", MODEL, "--output-interval", "0", "-o", o]);
    assert!(e.contains("--output-interval must be a positive number"), "{e}");
    let e = fails(&["simulate", MODEL, "--duration", "1e9", "--output-interval", "1e-3", "-o", o]);
    assert!(e.contains("would record"), "{e}");
    let e = fails(&["simulate", MODEL, "--method", "dop853", "--step", "0.1", "-o", o]);
    assert!(e.contains("--step is for --method rk4"), "{e}");
    let e = fails(&["simulate", MODEL, "--method", "rk4", "--tol", "1e-9", "-o", o]);
    assert!(e.contains("--tol is for the adaptive methods"), "{e}");
    let e = fails(&["simulate", MODEL, "--tol", "0", "-o", o]);
    assert!(e.contains("--tol must be in (0, 1)"), "{e}");
    let e = fails(&["simulate", MODEL, "--input", "wheel_q.torque=1", "-o", o]);
    assert!(e.contains("no input `wheel_q.torque`") && e.contains("wheel_x.torque, wheel_y.torque"), "{e}");
    let e = fails(&["simulate", MODEL, "--input", "wheel_x.torque", "-o", o]);
    assert!(e.contains("--input expects NAME=VALUE"), "{e}");
    let e = fails(&["simulate", MODEL, "--input", "wheel_x.torque=inf", "-o", o]);
    assert!(e.contains("--input expects NAME=VALUE with a finite number"), "{e}");
    let e = fails(&["simulate", MODEL, "--param", "bus.mas=400", "-o", o]);
    assert!(e.contains("unknown parameter `bus.mas`"), "{e}");
    let e = fails(&["simulate", MODEL, "--param", "bus.inertia=400", "-o", o]);
    assert!(e.contains("names 3 scalars"), "{e}");
    // Nothing was written by the failed runs.
    assert!(!dir.join("trajectory.csv").exists());
    // An output path that cannot be a directory.
    let file = dir.join("a_file");
    std::fs::write(&file, "x").unwrap();
    let e = fails(&["simulate", MODEL, "--duration", "1", "-o", file.to_str().unwrap()]);
    assert!(e.contains("a_file exists and is not a directory; -o names the output directory"), "{e}");
}

#[test]
fn parameters_can_be_overridden() {
    // A symbolic parameter of the file and a plain one: each changes the motion.
    let model = eomgen::model::load_file(workspace().join("models/solar_array_deployment.toml")).unwrap();
    let Some(symbolic) = model.parameters().first().cloned() else { panic!("solar_array_deployment has symbolic parameters") };
    let dir = scratch("params");
    let run = |extra: &[String]| {
        let out = eomgen()
            .args(["simulate", "models/solar_array_deployment.toml", "--duration", "2", "-o"])
            .arg(&dir)
            .args(extra)
            .output()
            .unwrap();
        (succeed(&out), Csv::read(&dir.join("trajectory.csv")).rows.last().unwrap().clone())
    };
    let (_, default) = run(&[]);
    let (summary, changed) = run(&["--param".into(), format!("{}={}", symbolic.path, 2.0 * symbolic.value + 1.0)]);
    assert_ne!(default, changed, "changing {} changes the trajectory", symbolic.path);
    assert!(summary.contains(&format!("parameters changed from the file: {} = ", symbolic.path)), "{summary}");
    let (_, heavier_bus) = run(&["--param".into(), "bus.mass=2000".into()]);
    assert_ne!(default, heavier_bus);
    // The file's hinges are damped; undamped by --param, energy is conserved too.
    let (summary, _) = run(&[]);
    assert!(summary.contains("momentum is conserved, energy is not: joint damping"), "{summary}");
    let undamped: Vec<String> = ["hinge_p1", "hinge_p2", "hinge_m1", "hinge_m2"]
        .iter()
        .flat_map(|h| ["--param".to_string(), format!("{h}.spring.damping=0")])
        .collect();
    let (summary, _) = run(&undamped);
    assert!(summary.contains("energy and momentum are conserved by this model"), "{summary}");
    let drift = figure(&summary, "energy:", "max relative drift");
    assert!(drift < 1e-8, "{summary}");
}

#[test]
fn plot_and_animate_write_their_files_next_to_the_csv() {
    let dir = scratch("plot_animate");
    let out = eomgen()
        .args(["simulate", MODEL, "--duration", "5", "--plot", "--animate", "-o"])
        .arg(&dir)
        .output()
        .unwrap();
    let summary = succeed(&out);
    for name in ["trajectory.csv", "attitude_base.png", "attitude_base.svg", "conservation.png", "animation.glb", "viewer.html"] {
        let path = dir.join(name);
        let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        assert!(size > 100, "{} ({size} bytes)", path.display());
    }
    assert!(summary.contains("plots into") && summary.contains("attitude_base.png"), "{summary}");
    assert!(summary.contains(&format!("wrote {} (open it in a web browser", dir.join("viewer.html").display())), "{summary}");
    assert!(summary.contains(&format!("wrote {} (glTF animation", dir.join("animation.glb").display())), "{summary}");
    // The viewer is the one of this model.
    let html = std::fs::read_to_string(dir.join("viewer.html")).unwrap();
    assert!(html.contains("satellite_three_wheels"));
}
