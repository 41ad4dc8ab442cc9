//! Issue 13, one test per class: no hang or unbounded read, every write
//! error an error, text that cannot break generated code or reports,
//! scale-safe validation, `--param` validated like the file, non-finite
//! results explained, clearer messages.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use eomgen::model::{ErrorKind, parse_str};

const PLANAR: &str = "models/planar_2dof_manipulator.toml";
const SATELLITE: &str = "models/satellite_three_wheels.toml";

fn eomgen() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_eomgen"));
    c.current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("..")).env("NO_COLOR", "1");
    c
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("reliability_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `cmd`, killing it if it is still running after a minute (a hang
/// guard, not a timing assertion: every command here takes well under a second).
fn run_bounded(mut cmd: Command) -> Output {
    let mut child = cmd.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let started = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if started.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("{cmd:?} hangs");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Exit status 1 (not a panic's 101, not success) and the stderr.
fn fails(cmd: Command) -> String {
    let out = run_bounded(cmd);
    assert_eq!(out.status.code(), Some(1), "stdout {}\nstderr {}", text(&out.stdout), text(&out.stderr));
    text(&out.stderr)
}

fn model_file(dir: &Path, name: &str, body: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, body).unwrap();
    path
}

/// A TOML basic string.
fn toml_str(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out + "\""
}

/// A one-body pendulum: `body` and `joint` lines appended to its entries.
fn pendulum(description: &str, body: &str, joint: &str) -> String {
    let description = toml_str(description);
    format!(
        "name = \"pendulum\"\ndescription = {description}\n[[bodies]]\nname = \"bob\"\nmass = 1.0\n{body}\n\
         [[joints]]\nname = \"pivot\"\nkind = \"revolute\"\nparent = \"world\"\nchild = \"bob\"\n{joint}\n"
    )
}

// ---- 1. hangs and unbounded reads ---------------------------------------

#[test]
fn generate_to_its_own_output_pipe_or_a_full_device_ends() {
    let mut cmd = eomgen();
    cmd.args(["generate", PLANAR, "-o", "/dev/stdout"]);
    let out = run_bounded(cmd);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("impl eomgen_runtime::Dynamics"));
    let mut cmd = eomgen();
    cmd.args(["generate", PLANAR, "-o", "/dev/full"]);
    assert!(fails(cmd).contains("No space left"));
}

#[test]
fn only_regular_files_are_read_as_models() {
    for (arg, expected) in [("/dev/zero", "is not a regular file"), ("models", "is a directory, not a file")] {
        for sub in ["check", "generate", "eval", "show", "simulate"] {
            let mut cmd = eomgen();
            cmd.args([sub, arg]);
            let e = fails(cmd);
            assert!(e.contains(expected) && !e.contains("syntax"), "{sub} {arg}: {e}");
        }
    }
}

#[test]
fn simulate_work_is_bounded_with_clear_errors() {
    let dir = scratch("work");
    let o = dir.to_str().unwrap();
    let mut cmd = eomgen();
    cmd.args(["simulate", PLANAR, "--step", "1e-17", "--duration", "2", "-o", o]);
    assert!(fails(cmd).contains("needs 2.000e17 steps, more than the limit of 1000000"));
    // A very stiff spring: the adaptive step collapses.
    let stiff = pendulum("stiff", "inertia = [1.0, 1.0, 1.0]", "axis = [0.0, 0.0, 1.0]\nspring = { stiffness = 1e12, damping = 0.0, rest = 0.0 }");
    let stiff = model_file(&dir, "stiff.toml", &format!("{stiff}[initial]\npivot = {{ angle = 0.1 }}\n"));
    let mut cmd = eomgen();
    cmd.arg("simulate").arg(&stiff).args(["-o", o]);
    assert!(fails(cmd).contains("below the minimum of 1e-10 s: the model is stiff"));
    let mut cmd = eomgen();
    cmd.arg("simulate").arg(&stiff).args(["--min-step", "0", "--max-steps", "200", "-o", o]);
    let e = fails(cmd);
    assert!(e.contains("step limit of 200 steps reached at t = ") && e.contains("more steps"), "{e}");
}

// ---- 2. write errors ----------------------------------------------------

#[test]
fn a_failed_write_to_stdout_is_exit_status_1() {
    let dir = scratch("writes");
    let csv_dir = dir.join("sim");
    let mut sim = eomgen();
    sim.args(["simulate", PLANAR, "--duration", "0.2", "--quiet", "-o"]).arg(&csv_dir);
    assert!(run_bounded(sim).status.success());
    let commands: Vec<Vec<String>> = vec![
        vec!["check".into(), PLANAR.into()],
        vec!["generate".into(), PLANAR.into()],
        vec!["eval".into(), PLANAR.into()],
        vec!["show".into(), PLANAR.into()],
        vec!["import".into(), "tests/urdf/arm6.urdf".into()],
        vec!["simulate".into(), PLANAR.into(), "--duration".into(), "0.1".into(), "-o".into(), dir.join("s2").display().to_string()],
        vec!["plot".into(), csv_dir.join("trajectory.csv").display().to_string(), "-m".into(), PLANAR.into()],
    ];
    for args in commands {
        let full = std::fs::File::create("/dev/full").unwrap();
        let out = eomgen().args(&args).stdout(full).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?} > /dev/full: {}", text(&out.stderr));
        assert!(text(&out.stderr).contains("cannot write to standard output"), "{args:?}: {}", text(&out.stderr));
    }
    // A reader that goes away: an error, not a panic.
    let mut child = eomgen().args(["show", SATELLITE]).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    drop(child.stdout.take());
    let mut stderr = String::new();
    child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
    assert_eq!(child.wait().unwrap().code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

// ---- 3. text copied into generated code ---------------------------------

#[test]
fn control_and_bidi_characters_are_refused_where_they_are_written() {
    for (description, shown) in [("a\rb", "U+000D"), ("bidi \u{202E}x", "U+202E"), ("iso \u{2066}", "U+2066"), ("nul \u{0}", "U+0000")] {
        let src = pendulum(description, "inertia = [1.0, 1.0, 1.0]", "axis = [0.0, 0.0, 1.0]");
        let errors = parse_str(&src, "p.toml").expect_err(description);
        let e = errors.iter().find(|e| e.kind == ErrorKind::Text).unwrap_or_else(|| panic!("{errors}"));
        assert!(e.message.contains(shown) && e.key.as_deref() == Some("description"), "{errors}");
        assert!(errors.to_string().starts_with("p.toml:2:15: error:"), "{errors}");
    }
    // The builder refuses the same text.
    use eomgen::model::{BodySpec, JointSpec, Model};
    let built = Model::builder()
        .name("p")
        .description("x\u{202E}")
        .body(BodySpec::new("bob", 1.0).inertia_principal([1.0, 1.0, 1.0]))
        .joint(JointSpec::revolute("pivot", "world", "bob", [0.0, 0.0, 1.0]))
        .build();
    assert!(built.is_err_and(|e| e.iter().any(|e| e.kind == ErrorKind::Text)));
    // CRLF line ends are not hostile: accepted as LF.
    let src = pendulum("one\r\ntwo", "inertia = [1.0, 1.0, 1.0]", "axis = [0.0, 0.0, 1.0]");
    assert_eq!(parse_str(&src, "p.toml").unwrap().description, "one\ntwo");
}

#[test]
fn generated_code_documents_every_public_item_and_keeps_file_names_inert() {
    let dir = scratch("names");
    let src = pendulum("*/ fn x() {} /*\nsecond line", "inertia = [1.0, 1.0, 1.0]", "axis = [0.0, 0.0, 1.0]");
    let path = model_file(&dir, "we\nird\u{202E}.toml", &src);
    let out = dir.join("out");
    eomgen::Builder::new().model(&path).out_dir(&out).quiet(true).generate().unwrap();
    let code = std::fs::read_to_string(out.join("pendulum.rs")).unwrap();
    assert!(eomgen::text::first_refused(&code).is_none(), "{code}");
    assert!(code.starts_with("// Generated by eomgen") && code.contains("from we ird\\u{202e}.toml. Do not edit.\n"), "{code}");
    assert!(code.contains("//   second line\n"), "{code}");
    let lines: Vec<&str> = code.lines().collect();
    let at = lines.iter().position(|l| l.trim() == "pub params: PendulumParams,").expect("params field");
    assert!(lines[at - 1].trim().starts_with("///"), "undocumented field: {}", lines[at - 1]);
}

// ---- 4. scale-safe validation -------------------------------------------

#[test]
fn huge_and_tiny_axes_are_directions_and_extreme_values_are_refused() {
    use eomgen::interp::Interpreted;
    // An axis of any length is normalised: M is the inertia about it.
    for axis in ["[1e200, 0.0, 0.0]", "[1e-160, 0.0, 0.0]"] {
        let src = pendulum("", "inertia = [2.0, 3.0, 4.0]", &format!("axis = {axis}"));
        let model = parse_str(&src, "p.toml").unwrap_or_else(|e| panic!("{axis}: {e}"));
        let e = Interpreted::new(&model).evaluate(&[0.0], &[0.0], &[0.0]).unwrap();
        assert_eq!(e.mass_matrix, vec![vec![2.0]], "{axis}");
    }
    // A load direction of any length keeps its input.
    let src = pendulum("", "inertia = [2.0, 3.0, 4.0]", "axis = [0.0, 0.0, 1.0]\nactuated = false")
        + "[[loads]]\nname = \"push\"\nbody = \"bob\"\nkind = \"force\"\npoint = [1.0, 0.0, 0.0]\ndirection = [0.0, 1e200, 0.0]\n";
    let model = parse_str(&src, "p.toml").unwrap();
    let e = Interpreted::new(&model).evaluate(&[0.0], &[0.0], &[1.5]).unwrap();
    assert_eq!(e.generalized_forces, vec![1.5]);
    // Shape inertia that underflows or overflows, and products that overflow.
    for (body, joint, key) in [
        ("shape = { sphere = { radius = 1e-200 } }", "axis = [0.0, 0.0, 1.0]", "bodies[0].shape"),
        ("shape = { box = [1e200, 1.0, 1.0] }", "axis = [0.0, 0.0, 1.0]", "bodies[0].shape"),
        ("inertia = [1.0, 1.0, 1.0]", "axis = [0.0, 0.0, 1.0]\nchild_point = [1e155, 0.0, 0.0]", "joints[0].child_point"),
        ("inertia = [1.0, 1.0, 1.0]", "axis = [0.0, 0.0, 1.0]\nchild_point = [1e80, 0.0, 0.0]", "bodies[0].mass"),
        ("inertia = [1e-200, 1e-200, 1e-200]", "axis = [0.0, 0.0, 1.0]", "bodies[0].inertia"),
    ] {
        let errors = parse_str(&pendulum("", body, joint), "p.toml").expect_err(body);
        assert!(errors.iter().any(|e| e.kind == ErrorKind::Range && e.key.as_deref() == Some(key)), "{body} {joint}: {errors}");
    }
    // The eigenvalues of an inertia tensor are found at any scale.
    let e = eomgen::model::symmetric_eigenvalues([[2e-200, 1e-200, 0.0], [1e-200, 2e-200, 0.0], [0.0, 0.0, 3e-200]]);
    assert!((e[0] / 1e-200 - 1.0).abs() < 1e-12 && (e[2] / 3e-200 - 1.0).abs() < 1e-12, "{e:?}");
}

// ---- 5. --param goes through validation ---------------------------------

#[test]
fn param_overrides_are_validated_with_the_messages_of_the_file() {
    let dir = scratch("params");
    let o = dir.to_str().unwrap();
    for (param, message) in [
        ("link1.mass=-1", "body `link1` has mass -1; it must be >= 0"),
        // (mass 0 alone is allowed: the composite rule asks for inertia about the axis, which link1 keeps)
        ("link1.mass=-0.5", "body `link1` has mass -0.5; it must be >= 0"),
        ("link1.inertia.zz=-5", "body `link1`: inertia has a negative principal moment"),
        ("link1.com.x=1e200", "above 1e150"),
    ] {
        for sub in [vec!["eval", PLANAR], vec!["simulate", PLANAR, "--duration", "0.1", "-o", o]] {
            let mut cmd = eomgen();
            cmd.args(&sub).args(["--param", param]);
            let e = fails(cmd);
            assert!(e.contains(&format!("{PLANAR} with --param")) && e.contains(message), "{sub:?} {param}: {e}");
        }
    }
    // The file with the same value says the same.
    let src = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(PLANAR)).unwrap();
    let bad = src.replacen("mass = 2.0", "mass = -1.0", 1);
    assert_ne!(bad, src, "link1's mass line");
    let errors = parse_str(&bad, "f.toml").unwrap_err();
    assert!(errors.to_string().contains("body `link1` has mass -1; it must be >= 0 (bodies[0].mass)"), "{errors}");
    let mut cmd = eomgen();
    cmd.args(["eval", PLANAR, "--param", "link1.mas=2"]);
    assert!(fails(cmd).contains("unknown parameter `link1.mas`; did you mean `link1.mass`?"));
}

// ---- 6. non-finite results ----------------------------------------------

#[test]
fn non_finite_results_are_errors_that_name_the_cause() {
    let mut cmd = eomgen();
    cmd.args(["eval", PLANAR, "--v", "1e200,0"]);
    let e = fails(cmd);
    assert!(e.contains("not finite: the velocity terms overflow (largest shoulder.rate = 1e200)"), "{e}");
    let dir = scratch("nonfinite");
    let src = pendulum("", "inertia = [1.0, 1.0, 1.0]", "axis = [0.0, 0.0, 1.0]\nchild_point = [1.0, 0.0, 0.0]")
        + "[initial]\npivot = { rate = 1e160 }\n";
    let path = model_file(&dir, "fast.toml", &src);
    let mut cmd = eomgen();
    cmd.arg("simulate").arg(&path).args(["-o", dir.to_str().unwrap()]);
    let e = fails(cmd);
    assert!(e.contains("not finite: the velocity terms overflow (largest pivot.rate = 1e160)"), "{e}");
}

// ---- 8. every text field escaped in every output format -----------------

#[test]
fn latex_markdown_and_html_keep_the_description_inert() {
    let dir = scratch("formats");
    let src = pendulum("first\n\\end{document}\n# heading <script>x</script> 50%", "inertia = [1.0, 1.0, 1.0]", "axis = [0.0, 0.0, 1.0]");
    let path = model_file(&dir, "p.toml", &src);
    let show = |format: &str| {
        let out = run_bounded({
            let mut c = eomgen();
            c.arg("show").arg(&path).args(["--format", format]);
            c
        });
        assert!(out.status.success(), "{}", text(&out.stderr));
        text(&out.stdout)
    };
    let latex = show("latex");
    assert!(latex.starts_with("% pendulum: first \\end{document} # heading <script>x</script> 50%\n"), "{latex}");
    assert!(!latex.lines().any(|l| l.starts_with("\\end{document}")), "{latex}");
    let markdown = show("markdown");
    assert!(markdown.contains("\nfirst \\\\end\\{document\\} \\# heading &lt;script&gt;x&lt;/script&gt; 50%\n"), "{markdown}");
    let out = dir.join("report");
    let mut cmd = eomgen();
    cmd.arg("report").arg(&path).arg("-o").arg(&out);
    assert!(run_bounded(cmd).status.success());
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("&lt;script&gt;x&lt;/script&gt;") && !html.contains("<script>x"), "{html}");
}

// ---- 9. clearer messages ------------------------------------------------

#[test]
fn messages_say_what_is_wrong() {
    for keyword in ["box", "self"] {
        let src = pendulum("", "inertia = [1.0, 1.0, 1.0]", "axis = [0.0, 0.0, 1.0]").replace("\"pendulum\"", &format!("{keyword:?}"));
        let errors = parse_str(&src, "p.toml").unwrap_err();
        assert!(errors.to_string().contains(&format!("model name `{keyword}` is reserved (a Rust keyword)")), "{errors}");
    }
    let dir = scratch("messages");
    let file = model_file(&dir, "a_file", "x");
    let mut cmd = eomgen();
    cmd.args(["report", PLANAR, "-o"]).arg(&file);
    assert!(fails(cmd).contains("a_file exists and is not a directory"));
    let mut cmd = eomgen();
    cmd.args(["generate", PLANAR, "--symbolic", "all"]);
    let out = run_bounded(cmd);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("pub link1_mass: f64"));
    // Large values print short.
    let src = pendulum("", "shape = { sphere = { radius = 1.0 } }", "axis = [0.0, 0.0, 1.0]").replace("mass = 1.0", "mass = 1e100");
    let path = model_file(&dir, "heavy.toml", &src);
    let out = run_bounded({
        let mut c = eomgen();
        c.arg("check").arg(&path);
        c
    });
    assert!(text(&out.stdout).contains("total mass 1e100 kg"), "{}{}", text(&out.stdout), text(&out.stderr));
    // plot refuses NaN states as animate does.
    let csv = model_file(&dir, "nan.csv", "t,shoulder.angle,elbow.angle\n0,0,0\n0.1,NaN,0\n");
    for sub in ["plot", "animate"] {
        let mut cmd = eomgen();
        cmd.arg(sub).arg(&csv).args(["-m", PLANAR, "-o"]).arg(dir.join(sub));
        let e = fails(cmd);
        assert!(e.contains("not finite"), "{sub}: {e}");
    }
}

/// The parse fuzz target's corpus (codegen/fuzz/corpus/parse, seeded with
/// the bundled models and grown by `scripts/fuzz.sh`) replayed on stable:
/// every input gives a model with a consistent state or a non-empty list of
/// errors, never a panic.
#[test]
fn the_parse_fuzz_corpus_gives_models_or_errors() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/parse");
    let mut replayed = 0;
    for entry in std::fs::read_dir(&dir).expect("corpus directory") {
        let path = entry.expect("corpus entry").path();
        let Ok(src) = String::from_utf8(std::fs::read(&path).expect("corpus file")) else { continue };
        match parse_str(&src, "fuzz.toml") {
            Ok(model) => {
                let (q, v) = model.initial_state();
                assert_eq!((q.len(), v.len()), (model.nq(), model.nv()), "{}", path.display());
            }
            Err(errors) => assert!(!errors.is_empty() && !errors.to_string().is_empty(), "{}", path.display()),
        }
        replayed += 1;
    }
    assert!(replayed >= 10, "only {replayed} corpus inputs under {}", dir.display());
}
