//! Scaling study of the generator (issue 8): how generation time, memory,
//! operation counts, emitted size, compile time and speed of the generated
//! forward dynamics grow with the number of bodies.
//!
//! `cargo run --release -p eomgen --example scaling` runs the full study and
//! prints the Markdown table of BENCHMARKS.md; `docs/scaling.png` gets the
//! log-log plot. Options:
//!
//! - `--families arm,wheels,pendulum` (default all three):
//!   `arm` = n-link revolute arm on a free-floating bus,
//!   `wheels` = bus with n momentum wheels on skewed axes,
//!   `pendulum` = fixed-base n-link planar pendulum under gravity;
//! - `--n 1,2,4,8,16,32,64` (default);
//! - `--compile-max 16`: compile and time the emitted module for n up to this (0: never);
//! - `--cap 60`: seconds per generation case, and `--compile-cap 180` per compile;
//! - `--mem-cap-mb 4000`: resident memory limit of a generation case;
//! - `--plot docs/scaling.png` (`--plot none` to skip).
//!
//! Every generation case runs in a child process (this binary with `--case
//! <family> <n> <dir>`): its peak memory is its own `VmHWM`, and a case over
//! the time or memory cap is killed and reported as `skipped (cap)`.
//! Compile time: the emitted module plus a small timing `main` go into a
//! temporary crate depending on `eomgen-runtime` by path; all cases share
//! one target directory whose runtime dependency is built once beforehand
//! (untimed), so `cargo build --release` times the module's own crate (plus
//! cargo's start-up, ~0.1-0.3 s). The timing binary calls
//! Generation time is the case process's CPU time (wall time is reported
//! too, as `derive_wall_s`/`emit_wall_s` in its output). The timing binary calls
//! `forward_dynamics` 10^5 times on a fixed random state and prints ns/call
//! of thread CPU time (`CLOCK_THREAD_CPUTIME_ID`: the machine is shared,
//! and wall time would count the time the process waits for a core).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use eomgen::model::{BodySpec, JointSpec, Model};

// The allocator of the `eomgen` binary, so that the generation times are
// the command's (see `src/main.rs`).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

// ---------------------------------------------------------------- families --

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Family {
    Arm,
    Wheels,
    Pendulum,
}

impl Family {
    fn name(self) -> &'static str {
        match self {
            Family::Arm => "arm",
            Family::Wheels => "wheels",
            Family::Pendulum => "pendulum",
        }
    }

    fn parse(s: &str) -> Option<Family> {
        [Family::Arm, Family::Wheels, Family::Pendulum].into_iter().find(|f| f.name() == s)
    }

    fn describe(self) -> &'static str {
        match self {
            Family::Arm => "n-link revolute arm on a free-floating bus",
            Family::Wheels => "bus with n momentum wheels on skewed axes",
            Family::Pendulum => "fixed-base n-link planar pendulum",
        }
    }

    fn model(self, n: usize) -> Result<Model, eomgen::model::ModelErrors> {
        match self {
            Family::Arm => arm_on_free_bus(n),
            Family::Wheels => bus_with_wheels(n),
            Family::Pendulum => planar_pendulum(n),
        }
    }
}

/// Bus (free joint) with an n-link arm; joint axes cycle z, y, y, x so the
/// arm is spatial, every joint actuated.
fn arm_on_free_bus(n: usize) -> Result<Model, eomgen::model::ModelErrors> {
    let mut b = Model::builder()
        .name(format!("arm_{n}"))
        .body(BodySpec::new("bus", 200.0).inertia_principal([40.0, 45.0, 50.0]))
        .joint(JointSpec::free("base", "world", "bus"));
    const AXES: [[f64; 3]; 4] = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]];
    for i in 1..=n {
        let parent = if i == 1 { "bus".to_string() } else { format!("link{}", i - 1) };
        let at = if i == 1 { [1.0, 0.2, 0.0] } else { [0.6, 0.0, 0.0] };
        b = b
            .body(BodySpec::new(format!("link{i}"), 3.0).com([0.3, 0.0, 0.0]).inertia_principal([0.01, 0.1, 0.1]))
            .joint(JointSpec::revolute(format!("joint{i}"), parent, format!("link{i}"), AXES[(i - 1) % 4]).parent_point(at).actuated(true));
    }
    b.build()
}

/// Bus (free joint) with n wheels; wheel k spins about a skewed axis (cone
/// of half-angle 54.7° about the bus z axis, azimuth 2πk/n plus a twist): the
/// joint's F_JI is rotated so that its z axis is the wheel axis.
fn bus_with_wheels(n: usize) -> Result<Model, eomgen::model::ModelErrors> {
    let mut b = Model::builder()
        .name(format!("wheels_{n}"))
        .body(BodySpec::new("bus", 200.0).inertia_principal([40.0, 45.0, 50.0]))
        .joint(JointSpec::free("base", "world", "bus"));
    let cone = 54.7_f64.to_radians();
    for k in 0..n {
        let azimuth = std::f64::consts::TAU * k as f64 / n as f64 + 0.3;
        let axis = [cone.sin() * azimuth.cos(), cone.sin() * azimuth.sin(), cone.cos()];
        // Shortest rotation taking z to `axis`: [z × a, 1 + z·a], normalised.
        let raw = [-axis[1], axis[0], 0.0, 1.0 + axis[2]];
        let norm = raw.iter().map(|x| x * x).sum::<f64>().sqrt();
        let orientation = raw.map(|x| x / norm);
        let at = axis.map(|x| 0.5 * x);
        b = b
            .body(BodySpec::new(format!("wheel{k}"), 1.5).inertia_principal([0.004, 0.004, 0.007]))
            .joint(
                JointSpec::revolute(format!("spin{k}"), "bus", format!("wheel{k}"), [0.0, 0.0, 1.0])
                    .parent_point(at)
                    .orientation(orientation)
                    .actuated(true),
            );
    }
    b.build()
}

/// Fixed-base planar chain, all hinges about z, gravity -y.
fn planar_pendulum(n: usize) -> Result<Model, eomgen::model::ModelErrors> {
    let mut b = Model::builder().name(format!("pendulum_{n}")).gravity([0.0, -9.81, 0.0]);
    for i in 1..=n {
        let parent = if i == 1 { "world".to_string() } else { format!("link{}", i - 1) };
        let at = if i == 1 { [0.0, 0.0, 0.0] } else { [1.0, 0.0, 0.0] };
        b = b
            .body(BodySpec::new(format!("link{i}"), 1.0).com([0.5, 0.0, 0.0]).inertia_principal([0.001, 0.08, 0.08]))
            .joint(JointSpec::revolute(format!("hinge{i}"), parent, format!("link{i}"), [0.0, 0.0, 1.0]).parent_point(at).actuated(true));
    }
    b.build()
}

// ------------------------------------------------------------- child case --

/// Runs in the child: derive + emit, op counts, size, peak memory. Prints
/// `key=value` lines as it goes (a killed child still reports its stages).
fn run_case(family: Family, n: usize, dir: &Path) -> Result<(), Box<dyn std::error::Error>> {
    use std::io::Write;
    let out = std::io::stdout();
    let say = |line: String| {
        let mut o = out.lock();
        let _ = writeln!(o, "{line}");
        let _ = o.flush();
    };
    let model = family.model(n)?;
    say(format!("nq={} nv={} nu={}", model.nq(), model.nv(), model.nu()));
    let (start, cpu_start) = (Instant::now(), process_cpu_s());
    let derived = eomgen::derive::derive(&model);
    let (derive_s, derive_cpu_s) = (start.elapsed().as_secs_f64(), process_cpu_s() - cpu_start);
    say(format!("derive_wall_s={derive_s} derive_s={derive_cpu_s}"));
    let (start, cpu_start) = (Instant::now(), process_cpu_s());
    let text = eomgen::emit::rust::emit(&derived, &eomgen::emit::EmitOptions::default())?;
    let (emit_s, emit_cpu_s) = (start.elapsed().as_secs_f64(), process_cpu_s() - cpu_start);
    say(format!("emit_wall_s={emit_s} emit_s={emit_cpu_s}"));
    say(format!("lines={} bytes={} nodes={}", text.lines().count(), text.len(), derived.ctx.len()));
    say(format!("vmhwm_kb={}", peak_memory_kb().unwrap_or(0)));
    std::fs::create_dir_all(dir)?;
    std::fs::write(dir.join("model.rs"), &text)?;
    let s = derived.stats();
    say(format!(
        "ops={},{},{},{},{}",
        s.mass_matrix.total(),
        s.bias.total(),
        s.forward_direct.total(),
        s.forward_recursive.total(),
        s.inverse_dynamics.total()
    ));
    say(format!("recursive_mul={} recursive_add={}", s.forward_recursive.mul, s.forward_recursive.add));
    let route = match derived.cheaper_forward_route() {
        eomgen::derive::Route::Direct => "direct",
        eomgen::derive::Route::Recursive => "recursive",
    };
    say(format!("route={route} type={} quaternions={:?}", eomgen::emit::camel_ident(&model.name), eomgen::emit::rust::quaternion_offsets(&model)));
    say(format!("vmhwm_kb={}", peak_memory_kb().unwrap_or(0)));
    Ok(())
}

#[repr(C)]
struct Timespec {
    tv_sec: i64,
    tv_nsec: i64,
}

unsafe extern "C" {
    fn clock_gettime(clock: i32, time: *mut Timespec) -> i32;
}

/// CPU seconds of this process (`CLOCK_PROCESS_CPUTIME_ID` = 2): on a shared
/// machine wall time also counts waiting for a core.
fn process_cpu_s() -> f64 {
    let mut t = Timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `t` is a valid, writable timespec; 2 is Linux's process CPU clock.
    let rc = unsafe { clock_gettime(2, &mut t) };
    if rc != 0 {
        return f64::NAN;
    }
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// `VmHWM` (peak resident set) of this process, kB.
fn peak_memory_kb() -> Option<u64> {
    proc_status_kb("self", "VmHWM:")
}

fn proc_status_kb(pid: &str, key: &str) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with(key))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

// ------------------------------------------------------------- the parent --

struct Options {
    families: Vec<Family>,
    ns: Vec<usize>,
    compile_max: usize,
    cap: Duration,
    compile_cap: Duration,
    mem_cap_kb: u64,
    plot: Option<PathBuf>,
}

fn parse_options(args: &[String]) -> Result<Options, String> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut o = Options {
        families: vec![Family::Arm, Family::Wheels, Family::Pendulum],
        ns: vec![1, 2, 4, 8, 16, 32, 64],
        compile_max: 16,
        cap: Duration::from_secs(60),
        compile_cap: Duration::from_secs(180),
        mem_cap_kb: 4_000_000,
        plot: Some(root.join("docs/scaling.png")),
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().cloned().ok_or_else(|| format!("{a} needs a value"));
        let number = |s: String| s.parse::<u64>().map_err(|e| format!("{a} {s}: {e}"));
        match a.as_str() {
            "--families" => {
                o.families = value()?
                    .split(',')
                    .map(|f| Family::parse(f.trim()).ok_or_else(|| format!("unknown family `{f}` (arm, wheels, pendulum)")))
                    .collect::<Result<_, _>>()?
            }
            "--n" => {
                o.ns = value()?
                    .split(',')
                    .map(|s| s.trim().parse::<usize>().map_err(|e| format!("--n {s}: {e}")))
                    .collect::<Result<_, _>>()?;
                if o.ns.contains(&0) {
                    return Err("--n: every n must be at least 1".into());
                }
            }
            "--compile-max" => o.compile_max = number(value()?)? as usize,
            "--cap" => o.cap = Duration::from_secs(number(value()?)?),
            "--compile-cap" => o.compile_cap = Duration::from_secs(number(value()?)?),
            "--mem-cap-mb" => o.mem_cap_kb = number(value()?)? * 1000,
            "--plot" => {
                let p = value()?;
                o.plot = if p == "none" { None } else { Some(PathBuf::from(p)) };
            }
            other => return Err(format!("unknown option `{other}` (see the example's doc comment)")),
        }
    }
    Ok(o)
}

/// A child process run under a wall-time and a resident-memory cap.
struct Finished {
    stdout: String,
    seconds: f64,
    /// `Some(reason)` if it was killed or failed.
    failure: Option<String>,
}

fn run_capped(cmd: &mut Command, cap: Duration, mem_cap_kb: u64) -> std::io::Result<Finished> {
    let start = Instant::now();
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn()?;
    let pid = child.id().to_string();
    let mut failure = None;
    loop {
        if let Some(status) = child.try_wait()? {
            if !status.success() {
                failure = Some(format!("failed ({status})"));
            }
            break;
        }
        let rss = proc_status_kb(&pid, "VmRSS:").unwrap_or(0);
        if start.elapsed() > cap || rss > mem_cap_kb {
            let _ = child.kill();
            let _ = child.wait();
            failure = Some(if rss > mem_cap_kb {
                format!("skipped (cap: > {} MB)", mem_cap_kb / 1000)
            } else {
                format!("skipped (cap: > {} s)", cap.as_secs())
            });
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let seconds = start.elapsed().as_secs_f64();
    let mut stdout = String::new();
    if let Some(mut s) = child.stdout.take() {
        let _ = s.read_to_string(&mut stdout);
    }
    if let (Some(f), Some(mut e)) = (&mut failure, child.stderr.take()) {
        let mut err = String::new();
        let _ = e.read_to_string(&mut err);
        if let Some(last) = err.lines().rev().find(|l| !l.trim().is_empty())
            && !f.starts_with("skipped")
        {
            f.push_str(": ");
            f.push_str(last.trim());
        }
    }
    Ok(Finished { stdout, seconds, failure })
}

/// `key=value` pairs of a child's output (later values win).
fn field<'a>(stdout: &'a str, key: &str) -> Option<&'a str> {
    stdout.split_whitespace().rev().find_map(|kv| kv.strip_prefix(key)?.strip_prefix('='))
}

fn field_f64(stdout: &str, key: &str) -> Option<f64> {
    field(stdout, key)?.parse().ok()
}

#[derive(Default, Clone)]
struct Row {
    family: &'static str,
    n: usize,
    nv: Option<usize>,
    derive_s: Option<f64>,
    emit_s: Option<f64>,
    peak_mb: Option<f64>,
    /// mass matrix, bias, FD direct, FD recursive, ID.
    ops: Option<[usize; 5]>,
    recursive_mul_add: Option<(usize, usize)>,
    route: Option<String>,
    lines: Option<usize>,
    compile_s: Option<f64>,
    fd_ns: Option<f64>,
    note: String,
}

impl Row {
    fn generation_s(&self) -> Option<f64> {
        Some(self.derive_s? + self.emit_s?)
    }
}

fn scratch_dir() -> PathBuf {
    std::env::temp_dir().join("eomgen-scaling")
}

fn runtime_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../runtime").canonicalize().unwrap_or_else(|_| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../runtime"))
}

fn write_crate(dir: &Path, package: &str, main_rs: &str) -> std::io::Result<()> {
    std::fs::create_dir_all(dir.join("src"))?;
    let runtime = runtime_path();
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            "[package]\nname = \"{package}\"\nversion = \"0.0.0\"\nedition = \"2024\"\npublish = false\n\n\
             [dependencies]\neomgen-runtime = {{ path = {:?} }}\n\n[workspace]\n",
            runtime.display().to_string()
        ),
    )?;
    std::fs::write(dir.join("src/main.rs"), main_rs)
}

/// Deterministic state literals for the timing binary (xorshift; quaternions normalised).
fn state_literals(nq: usize, nv: usize, nu: usize, quaternions: &[usize]) -> (String, String, String) {
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut q: Vec<f64> = (0..nq).map(|_| next()).collect();
    for &k in quaternions {
        let norm = q[k..k + 4].iter().map(|x| x * x).sum::<f64>().sqrt();
        q[k..k + 4].iter_mut().for_each(|x| *x /= norm);
    }
    let v: Vec<f64> = (0..nv).map(|_| next()).collect();
    let u: Vec<f64> = (0..nu).map(|_| next()).collect();
    let lit = |x: &[f64]| format!("[{}]", x.iter().map(|e| format!("{e:?}")).collect::<Vec<_>>().join(", "));
    (lit(&q), lit(&v), lit(&u))
}

const TIMED_CALLS: u32 = 100_000;

fn timing_main(ty: &str, q: &str, v: &str, u: &str) -> String {
    format!(
        r#"//! Generated by the scaling example: ns per call of forward_dynamics.
#[allow(clippy::all, unused)]
mod model {{
    include!("../model.rs");
}}
use eomgen_runtime::Dynamics;
use std::hint::black_box;

#[repr(C)]
struct Timespec {{
    tv_sec: i64,
    tv_nsec: i64,
}}

unsafe extern "C" {{
    fn clock_gettime(clock: i32, time: *mut Timespec) -> i32;
}}

/// CPU time of this thread (CLOCK_THREAD_CPUTIME_ID = 3): the machine is shared.
fn thread_cpu_ns() -> u64 {{
    let mut t = Timespec {{ tv_sec: 0, tv_nsec: 0 }};
    let rc = unsafe {{ clock_gettime(3, &mut t) }};
    assert_eq!(rc, 0);
    t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
}}

fn main() {{
    let sys = model::{ty}::new();
    let (q, v, u) = ({q}, {v}, {u});
    let mut check = 0.0;
    for _ in 0..1000 {{
        check += black_box(&sys).forward_dynamics(black_box(&q), black_box(&v), black_box(&u))[0];
    }}
    let start = thread_cpu_ns();
    for _ in 0..{TIMED_CALLS} {{
        black_box(black_box(&sys).forward_dynamics(black_box(&q), black_box(&v), black_box(&u)));
    }}
    let ns = (thread_cpu_ns() - start) as f64 / {TIMED_CALLS}.0;
    assert!(check.is_finite(), "non-finite forward dynamics");
    println!("ns_per_call={{ns}}");
}}
"#
    )
}

/// Builds the runtime once in the shared target directory (untimed).
fn warm_up_target(target: &Path) -> Result<(), String> {
    let dir = scratch_dir().join("warmup");
    write_crate(&dir, "scaling_warmup", "fn main() {\n    let _ = eomgen_runtime::rotation::quat_to_euler321;\n}\n").map_err(|e| e.to_string())?;
    let status = Command::new(env!("CARGO"))
        .args(["build", "--release", "--quiet", "--offline"])
        .current_dir(&dir)
        .env("CARGO_TARGET_DIR", target)
        .status()
        .map_err(|e| e.to_string())?;
    if status.success() { Ok(()) } else { Err(format!("warm-up build failed ({status})")) }
}

fn compile_and_time(row: &mut Row, case_dir: &Path, target: &Path, stdout: &str, cap: Duration, mem_cap_kb: u64) {
    let (Some(ty), Some(q_list)) = (field(stdout, "type"), stdout.split("quaternions=").nth(1)) else {
        row.note.push_str("no type for compile; ");
        return;
    };
    let quaternions: Vec<usize> = q_list
        .lines()
        .next()
        .unwrap_or("")
        .trim_matches(|c: char| c == '[' || c == ']' || c.is_whitespace())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let (nq, nv, nu) = (
        field(stdout, "nq").and_then(|s| s.parse().ok()).unwrap_or(0),
        field(stdout, "nv").and_then(|s| s.parse().ok()).unwrap_or(0),
        field(stdout, "nu").and_then(|s| s.parse().ok()).unwrap_or(0),
    );
    let (q, v, u) = state_literals(nq, nv, nu, &quaternions);
    let package = format!("scaling_{}_{}", row.family, row.n);
    if let Err(e) = write_crate(case_dir, &package, &timing_main(ty, &q, &v, &u)) {
        row.note.push_str(&format!("crate: {e}; "));
        return;
    }
    let mut build = Command::new(env!("CARGO"));
    build.args(["build", "--release", "--quiet", "--offline"]).current_dir(case_dir).env("CARGO_TARGET_DIR", target);
    match run_capped(&mut build, cap, mem_cap_kb) {
        Ok(f) if f.failure.is_none() => row.compile_s = Some(f.seconds),
        Ok(f) => {
            row.note.push_str(&format!("compile {}; ", f.failure.unwrap_or_default()));
            return;
        }
        Err(e) => {
            row.note.push_str(&format!("compile: {e}; "));
            return;
        }
    }
    let mut run = Command::new(target.join("release").join(&package));
    match run_capped(&mut run, cap, mem_cap_kb) {
        Ok(f) if f.failure.is_none() => row.fd_ns = field_f64(&f.stdout, "ns_per_call"),
        Ok(f) => row.note.push_str(&format!("timing {}; ", f.failure.unwrap_or_default())),
        Err(e) => row.note.push_str(&format!("timing: {e}; ")),
    }
}

fn measure(family: Family, n: usize, o: &Options, target: Option<&Path>) -> Row {
    let mut row = Row { family: family.name(), n, ..Row::default() };
    let case_dir = scratch_dir().join(format!("{}_{n}", family.name()));
    let _ = std::fs::remove_file(case_dir.join("model.rs"));
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => {
            row.note = format!("no executable: {e}");
            return row;
        }
    };
    let mut cmd = Command::new(exe);
    cmd.arg("--case").arg(family.name()).arg(n.to_string()).arg(&case_dir);
    let finished = match run_capped(&mut cmd, o.cap, o.mem_cap_kb) {
        Ok(f) => f,
        Err(e) => {
            row.note = format!("spawn: {e}");
            return row;
        }
    };
    let s = &finished.stdout;
    row.nv = field(s, "nv").and_then(|x| x.parse().ok());
    row.derive_s = field_f64(s, "derive_s");
    row.emit_s = field_f64(s, "emit_s");
    row.lines = field(s, "lines").and_then(|x| x.parse().ok());
    row.peak_mb = field_f64(s, "vmhwm_kb").map(|kb| kb / 1000.0);
    row.ops = field(s, "ops").and_then(|x| {
        let v: Vec<usize> = x.split(',').filter_map(|e| e.parse().ok()).collect();
        v.try_into().ok()
    });
    row.recursive_mul_add = field(s, "recursive_mul").and_then(|m| Some((m.parse().ok()?, field(s, "recursive_add")?.parse().ok()?)));
    row.route = field(s, "route").map(str::to_string);
    if let Some(f) = finished.failure {
        let stage = if row.derive_s.is_none() {
            "derive"
        } else if row.emit_s.is_none() {
            "emit"
        } else {
            "op counts"
        };
        row.note = format!("{f} in {stage}; ");
        return row;
    }
    if let Some(target) = target.filter(|_| n <= o.compile_max) {
        compile_and_time(&mut row, &case_dir, target, s, o.compile_cap, o.mem_cap_kb);
    }
    row
}

/// Featherstone's ABA cost for an unbranched chain of `n` revolute joints with
/// spatial arithmetic, as quoted in issue 8 from RBDA §7.3 (table 7.2):
/// `224n - 37` multiplications and `205n - 59` additions.
fn featherstone_aba_ops(n: usize) -> (f64, f64) {
    let n = n as f64;
    (224.0 * n - 37.0, 205.0 * n - 59.0)
}

fn opt<T: std::fmt::Display>(x: Option<T>) -> String {
    x.map_or("—".to_string(), |x| x.to_string())
}

fn print_table(rows: &[Row]) {
    println!(
        "| family | n | nv | generation CPU s (derive + emit) | peak MB | M ops | h ops | FD direct ops | FD recursive ops | ID ops | route | lines | compile s | FD ns/call | note |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let gen_s = match (r.derive_s, r.emit_s) {
            (Some(d), Some(e)) => format!("{:.3} ({d:.3} + {e:.3})", d + e),
            (Some(d), None) => format!("— ({d:.3} + —)"),
            _ => "—".into(),
        };
        let ops = |k: usize| opt(r.ops.map(|o| o[k]));
        println!(
            "| {} | {} | {} | {gen_s} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.family,
            r.n,
            opt(r.nv),
            opt(r.peak_mb.map(|m| format!("{m:.0}"))),
            ops(0),
            ops(1),
            ops(2),
            ops(3),
            ops(4),
            opt(r.route.clone()),
            opt(r.lines),
            opt(r.compile_s.map(|s| format!("{s:.1}"))),
            opt(r.fd_ns.map(|ns| format!("{ns:.0}"))),
            r.note.trim_end_matches("; "),
        );
    }
    println!();
    println!("Recursive forward dynamics against Featherstone's ABA (RBDA §7.3, 224n − 37 mul, 205n − 59 add for n revolute joints):");
    println!();
    println!("| family | n | FD recursive mul | FD recursive add | ABA mul (224n − 37) | ABA add (205n − 59) | recursive ops / n |");
    println!("|---|---|---|---|---|---|---|");
    for r in rows {
        let Some((mul, add)) = r.recursive_mul_add else { continue };
        let joints = r.n + usize::from(r.family != "pendulum");
        let (fm, fa) = featherstone_aba_ops(joints);
        let per_n = r.ops.map(|o| format!("{:.0}", o[3] as f64 / r.n as f64));
        println!("| {} | {} | {mul} | {add} | {fm:.0} | {fa:.0} | {} |", r.family, r.n, opt(per_n));
    }
    println!();
    println!("(For the free-floating families the ABA figure counts n + 1 joints, the free base as one; it is an n-revolute-joint formula, a rough scale there.)");
    for f in ["arm", "wheels", "pendulum"] {
        let fam: Vec<&Row> = rows.iter().filter(|r| r.family == f && r.ops.is_some() && r.generation_s().is_some()).collect();
        if fam.len() < 2 {
            continue;
        }
        let slope = |x: &dyn Fn(&Row) -> Option<f64>| {
            let pts: Vec<(f64, f64)> =
                fam.iter().filter(|r| r.n >= 4).filter_map(|r| Some(((r.n as f64).ln(), x(r)?.max(1e-9).ln()))).collect();
            log_log_slope(&pts)
        };
        println!(
            "{f}: log-log slope (n >= 4) of generation time {}, FD recursive ops {}, FD direct ops {}, emitted lines {}",
            opt(slope(&|r| r.generation_s()).map(|s| format!("{s:.2}"))),
            opt(slope(&|r| r.ops.map(|o| o[3] as f64)).map(|s| format!("{s:.2}"))),
            opt(slope(&|r| r.ops.map(|o| o[2] as f64)).map(|s| format!("{s:.2}"))),
            opt(slope(&|r| r.lines.map(|l| l as f64)).map(|s| format!("{s:.2}"))),
        );
    }
}

/// Least-squares slope of `(ln n, ln y)`: the exponent of `y ~ n^k`.
fn log_log_slope(pts: &[(f64, f64)]) -> Option<f64> {
    if pts.len() < 2 {
        return None;
    }
    let m = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / m, sy / m);
    let (num, den) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + (x - mx) * (y - my), b + (x - mx) * (x - mx)));
    (den > 0.0).then(|| num / den)
}

// ------------------------------------------------------------------- plot --

const FONT: &str = "sans-serif";

/// DejaVu Sans compiled in (crate `dejavu`) registered with plotters'
/// `ab_glyph` backend, as `eomgen::viz` does: no fontconfig, no system fonts.
fn register_font() -> Result<(), String> {
    use plotters::style::FontStyle;
    plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
        .and_then(|_| plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold()))
        .map_err(|_| "the embedded DejaVu Sans font did not load".to_string())
}

fn plot(rows: &[Row], path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    register_font()?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let root = BitMapBackend::new(path, (1400, 1000)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled("eomgen scaling (log-log)", (FONT, 28).into_font())?;
    let panels = root.split_evenly((2, 2));
    let colors = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44)];
    let families = ["arm", "wheels", "pendulum"];
    let n_max = rows.iter().map(|r| r.n).max().unwrap_or(64).max(2) as f64;

    type Metric<'a> = (&'a str, &'a str, &'a dyn Fn(&Row) -> Option<f64>);
    let panels_spec: [(&str, &str, Vec<Metric>); 4] = [
        (
            "operations after CSE",
            "operations",
            vec![
                ("FD recursive", "solid", &|r: &Row| r.ops.map(|o| o[3] as f64)),
                ("FD direct", "dashed", &|r: &Row| r.ops.map(|o| o[2] as f64)),
            ],
        ),
        ("generation CPU time (derive + emit)", "seconds", vec![("generation", "solid", &|r: &Row| r.generation_s())]),
        (
            "compile time (release) and emitted lines / 10^4",
            "seconds / lines/10^4",
            vec![
                ("compile s", "solid", &|r: &Row| r.compile_s),
                ("lines/10^4", "dashed", &|r: &Row| r.lines.map(|l| l as f64 / 1e4)),
            ],
        ),
        ("generated forward dynamics", "ns per call", vec![("FD ns/call", "solid", &|r: &Row| r.fd_ns)]),
    ];
    for (area, (caption, y_label, metrics)) in panels.iter().zip(panels_spec.iter()) {
        let values: Vec<f64> =
            rows.iter().flat_map(|r| metrics.iter().filter_map(move |(_, _, f)| f(r))).filter(|v| *v > 0.0).collect();
        let (lo, hi) = values.iter().fold((f64::INFINITY, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
        let (lo, hi) = if values.is_empty() { (0.1, 1.0) } else { (lo / 2.0, hi * 2.0) };
        let mut chart = ChartBuilder::on(area)
            .caption(*caption, (FONT, 20).into_font())
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((0.8..n_max * 1.25).log_scale(), (lo..hi).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("n")
            .y_desc(*y_label)
            .label_style((FONT, 14).into_font())
            .axis_desc_style((FONT, 15).into_font())
            .draw()?;
        for (fi, fam) in families.iter().enumerate() {
            let color = colors[fi];
            for (label, style, f) in metrics {
                let pts: Vec<(f64, f64)> =
                    rows.iter().filter(|r| r.family == *fam).filter_map(|r| Some((r.n as f64, f(r)?))).filter(|p| p.1 > 0.0).collect();
                if pts.is_empty() {
                    continue;
                }
                let stroke = color.stroke_width(2);
                let series_label = format!("{fam}: {label}");
                if *style == "dashed" {
                    chart
                        .draw_series(DashedLineSeries::new(pts.clone(), 8, 5, stroke))?
                        .label(series_label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 10, y), (x + 20, y)], color.stroke_width(2)));
                } else {
                    chart
                        .draw_series(LineSeries::new(pts.clone(), stroke))?
                        .label(series_label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
                }
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
            }
        }
        if *caption == "operations after CSE" {
            // Featherstone's ABA (mul + add) for n revolute joints (RBDA §7.3).
            let pts: Vec<(f64, f64)> = [1usize, 2, 4, 8, 16, 32, 64]
                .iter()
                .filter(|&&n| n as f64 <= n_max)
                .map(|&n| {
                    let (m, a) = featherstone_aba_ops(n);
                    (n as f64, m + a)
                })
                .filter(|p| p.1 > lo)
                .collect();
            chart
                .draw_series(LineSeries::new(pts, BLACK.stroke_width(1)))?
                .label("Featherstone ABA 429n - 96")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 13).into_font())
            .draw()?;
    }
    root.present()?;
    Ok(())
}

// ------------------------------------------------------------------- main --

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--case") {
        let (Some(family), Some(n), Some(dir)) =
            (args.get(1).and_then(|f| Family::parse(f)), args.get(2).and_then(|n| n.parse().ok()), args.get(3))
        else {
            return Err("usage: --case <arm|wheels|pendulum> <n> <dir>".into());
        };
        return run_case(family, n, Path::new(dir));
    }
    let o = parse_options(&args)?;
    let target = scratch_dir().join("target");
    let compile = o.compile_max > 0 && o.ns.iter().any(|&n| n <= o.compile_max);
    let target = if compile {
        eprintln!("building eomgen-runtime once in {} (untimed) ...", target.display());
        match warm_up_target(&target) {
            Ok(()) => Some(target),
            Err(e) => {
                eprintln!("no compile timings: {e}");
                None
            }
        }
    } else {
        None
    };
    let mut rows = Vec::new();
    for &family in &o.families {
        for &n in &o.ns {
            eprintln!("{} ({}), n = {n} ...", family.name(), family.describe());
            let row = measure(family, n, &o, target.as_deref());
            eprintln!(
                "  generation {} s, FD recursive ops {}, compile {} s, FD {} ns {}",
                opt(row.generation_s().map(|s| format!("{s:.3}"))),
                opt(row.ops.map(|o| o[3])),
                opt(row.compile_s.map(|s| format!("{s:.1}"))),
                opt(row.fd_ns.map(|s| format!("{s:.0}"))),
                row.note
            );
            rows.push(row);
        }
    }
    print_table(&rows);
    if let Some(path) = &o.plot {
        plot(&rows, path)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}
