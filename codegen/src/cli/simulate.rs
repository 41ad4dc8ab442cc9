//! `eomgen simulate MODEL`: integrate a model file from its `[initial]` state
//! without compiling anything (the derived equations run on the tape
//! interpreter, [`crate::interp::Interpreted`]), write `trajectory.csv` and
//! print the conservation figures.
//!
//! Inputs are zero unless set with `--input NAME=VALUE` (held constant for the
//! whole run): a free-floating model then conserves energy and momentum, and
//! the printed drifts measure the integration error.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::{Args, ValueEnum};
use eomgen_runtime::integrate::AdaptiveMethod;
use eomgen_runtime::linalg::max_abs;
use eomgen_runtime::rotation::quat_to_euler321;
use eomgen_runtime::simulate::{
    Integrator, Progress, SimulationError, SimulationOptions, Summary, Trajectory, simulate_with_progress,
};

use crate::interp::Interpreted;
use crate::model::{JointKind, Model, ModelErrors, load_file};

/// Default simulated time span (s).
pub const DEFAULT_DURATION: f64 = 100.0;
/// Default tolerance (`rtol = atol`) of the adaptive methods.
pub const DEFAULT_TOL: f64 = 1e-10;
/// Default RK4 step (s) when `--method rk4` is given without `--step`.
pub const DEFAULT_RK4_STEP: f64 = 0.01;
/// Default interval between recorded samples (s).
pub const DEFAULT_OUTPUT_INTERVAL: f64 = 0.1;
/// Refuse runs that would record more samples than this (a typo in `--duration`
/// or `--output-interval` should not fill the disk).
pub const MAX_SAMPLES: f64 = 10_000_000.0;
/// Default `--max-steps`: a bound on the work of one run (interpreted steps
/// cost ~0.1 ms each for the bundled models, so this is minutes at most).
pub const DEFAULT_MAX_STEPS: u64 = 1_000_000;
/// Default `--min-step` of the adaptive methods, as a fraction of `--duration`.
pub const DEFAULT_MIN_STEP_FRACTION: f64 = 1e-12;
/// Wall time between progress lines when stderr is not a terminal.
const PROGRESS_LINE_INTERVAL: Duration = Duration::from_secs(10);

/// Integration method (`--method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Classical Runge-Kutta, fixed step (`--step`).
    Rk4,
    /// Dormand-Prince 5(4), adaptive (`--tol`).
    Dopri5,
    /// Dormand-Prince 8(5,3), adaptive (`--tol`); the default.
    Dop853,
}

impl Method {
    fn label(self) -> &'static str {
        match self {
            Method::Rk4 => "RK4",
            Method::Dopri5 => "DOPRI5",
            Method::Dop853 => "DOP853",
        }
    }
}

/// Arguments of `eomgen simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Model file (TOML). The run starts from its `[initial]` state.
    #[arg(value_name = "MODEL")]
    pub model: PathBuf,
    /// Simulated time span in seconds.
    #[arg(long, value_name = "T", default_value_t = DEFAULT_DURATION, allow_negative_numbers = true)]
    pub duration: f64,
    /// Fixed step in seconds (RK4; implies `--method rk4`).
    #[arg(long, value_name = "H", conflicts_with = "tol", allow_negative_numbers = true)]
    pub step: Option<f64>,
    /// Relative and absolute tolerance of the adaptive methods [default: 1e-10].
    #[arg(long, value_name = "TOL", allow_negative_numbers = true)]
    pub tol: Option<f64>,
    /// Integration method [default: dop853, or rk4 with --step].
    #[arg(long, value_enum)]
    pub method: Option<Method>,
    /// Interval between recorded samples in seconds. Adaptive methods take their
    /// natural steps and sample their dense output; RK4 steps onto each sample time.
    #[arg(long, value_name = "DT", default_value_t = DEFAULT_OUTPUT_INTERVAL, allow_negative_numbers = true)]
    pub output_interval: f64,
    /// Output directory [default: out/<model name>].
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    pub output: Option<PathBuf>,
    /// Constant input, held for the whole run (repeatable; inputs not named are zero).
    /// Names as in the CSV header, e.g. `wheel_x.torque=0.01`, `magnetorquer.z=-1e-3`.
    #[arg(long = "input", value_name = "NAME=VALUE")]
    pub inputs: Vec<String>,
    /// Override a parameter (repeatable; any scalar parameter path, not only the
    /// model's symbolic ones), e.g. `bus.mass=450`, `wheel_x.spring.damping=0.1`.
    #[arg(long = "param", value_name = "PATH=VALUE", allow_hyphen_values = true)]
    pub params: Vec<String>,
    /// Also write plots of the trajectory into DIR.
    #[arg(long)]
    pub plot: bool,
    /// Also write a 3-D animation (glTF) and an HTML viewer into DIR.
    #[arg(long)]
    pub animate: bool,
    /// Stop with an error after this many integrator steps.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_STEPS)]
    pub max_steps: u64,
    /// Stop with an error when an adaptive step falls below H seconds [default: 1e-12 × --duration].
    #[arg(long, value_name = "H", allow_negative_numbers = true)]
    pub min_step: Option<f64>,
    /// No progress report (a bar when stderr is a terminal, else a line every 10 s).
    #[arg(long)]
    pub quiet: bool,
}

/// Why `eomgen simulate` failed.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    /// The model file is invalid.
    #[error(transparent)]
    Model(Box<ModelErrors>),
    /// Bad arguments.
    #[error("{0}")]
    Usage(String),
    /// The integration failed (`cause`: what made the state or its derivative non-finite).
    #[error("simulation of `{model}` stopped: {error}{}", cause.as_ref().map(|c| format!("; {c}")).unwrap_or_default())]
    Simulation {
        /// The model's name.
        model: String,
        /// What the runtime's driver reported.
        error: Box<SimulationError>,
        /// The cause named from the last evaluated state, when known.
        cause: Option<String>,
    },
    /// An output file could not be written.
    #[error("cannot write {path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// A plot or the animation failed.
    #[error("{0}")]
    Viz(String),
}

/// The validated run settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Integration method.
    pub method: Method,
    /// What the runtime's driver is given.
    pub options: SimulationOptions,
    /// The constant inputs, in `u` order.
    pub inputs: Vec<f64>,
    /// Parameter overrides `(path, value)`, paths in the model's canonical spelling.
    pub params: Vec<(String, f64)>,
    /// Where the files go.
    pub output_dir: PathBuf,
}

/// What a finished run produced.
#[derive(Debug)]
pub struct Outcome {
    /// The simulated model (parameter overrides applied).
    pub model: Model,
    /// The settings it ran with.
    pub plan: Plan,
    /// The recorded samples.
    pub trajectory: Trajectory,
    /// Steps taken and conservation drifts.
    pub summary: Summary,
    /// Deriving the equations and building the interpreter's tapes.
    pub derive_time: Duration,
    /// Integrating.
    pub wall_time: Duration,
    /// The written `trajectory.csv`.
    pub csv: PathBuf,
    /// Plot files (PNG and SVG) written with `--plot`.
    pub plots: Vec<PathBuf>,
    /// `animation.glb` and `viewer.html`, written with `--animate`.
    pub animation: Option<(PathBuf, PathBuf)>,
}

/// Runs `eomgen simulate`; the exit status is failure on any error.
pub fn run(args: &SimulateArgs) -> ExitCode {
    match simulate_file(args) {
        Ok(outcome) => super::output::stdout(&report(&outcome)),
        Err(SimulateError::Model(errors)) => super::output::model_errors(&errors),
        Err(e) => super::output::error(e),
    }
}

fn positive(what: &str, value: f64) -> Result<f64, SimulateError> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(SimulateError::Usage(format!("{what} must be a positive number of seconds, got {value}")))
    }
}

/// Splits `NAME=VALUE` with a finite value.
fn name_value<'a>(flag: &str, text: &'a str) -> Result<(&'a str, f64), SimulateError> {
    let bad = || SimulateError::Usage(format!("{flag} expects NAME=VALUE with a finite number, got `{text}`"));
    let (name, value) = text.split_once('=').ok_or_else(bad)?;
    let value: f64 = value.trim().parse().map_err(|_| bad())?;
    if !value.is_finite() {
        return Err(bad());
    }
    Ok((name.trim(), value))
}

/// `--method`, `--step` and `--tol` as the integrator (RK4 when only `--step` is given).
fn integrator(args: &SimulateArgs) -> Result<(Method, Integrator), SimulateError> {
    let method = args.method.unwrap_or(if args.step.is_some() { Method::Rk4 } else { Method::Dop853 });
    let integrator = match method {
        Method::Rk4 => {
            if args.tol.is_some() {
                return Err(SimulateError::Usage("--tol is for the adaptive methods; RK4 takes --step".into()));
            }
            Integrator::Rk4 { step: positive("--step", args.step.unwrap_or(DEFAULT_RK4_STEP))? }
        }
        Method::Dopri5 | Method::Dop853 => {
            if args.step.is_some() {
                return Err(SimulateError::Usage(format!(
                    "--step is for --method rk4; {} adapts its step to --tol",
                    method.label()
                )));
            }
            let tol = args.tol.unwrap_or(DEFAULT_TOL);
            if !(tol > 0.0 && tol < 1.0) {
                return Err(SimulateError::Usage(format!("--tol must be in (0, 1), got {tol}")));
            }
            let method = if method == Method::Dopri5 { AdaptiveMethod::Dopri5 } else { AdaptiveMethod::Dop853 };
            Integrator::Adaptive { method, rtol: tol, atol: tol }
        }
    };
    Ok((method, integrator))
}

/// The constant inputs `--input name=value`, zero where not given.
fn constant_inputs(args: &SimulateArgs, model: &Model) -> Result<Vec<f64>, SimulateError> {
    let u_names = model.u_names();
    let mut inputs = vec![0.0; u_names.len()];
    for text in &args.inputs {
        let (name, value) = name_value("--input", text)?;
        let i = u_names.iter().position(|n| n == name).ok_or_else(|| {
            let known = if u_names.is_empty() { "it has none".to_string() } else { u_names.join(", ") };
            SimulateError::Usage(format!("--input: model `{}` has no input `{name}` ({known})", model.name))
        })?;
        inputs[i] = value;
    }
    Ok(inputs)
}

/// Checks the command line against the model and turns it into simulation options.
pub fn plan(args: &SimulateArgs, model: &Model) -> Result<Plan, SimulateError> {
    let duration = positive("--duration", args.duration)?;
    let output_interval = positive("--output-interval", args.output_interval)?;
    if duration / output_interval > MAX_SAMPLES {
        return Err(SimulateError::Usage(format!(
            "--duration {duration} with --output-interval {output_interval} would record {:.0} samples (limit {MAX_SAMPLES:.0})",
            duration / output_interval
        )));
    }
    let (method, integrator) = integrator(args)?;
    let min_step = match args.min_step {
        Some(h) if !(h >= 0.0 && h.is_finite()) => {
            return Err(SimulateError::Usage(format!("--min-step must be a number of seconds >= 0, got {h}")));
        }
        Some(h) => h,
        None => DEFAULT_MIN_STEP_FRACTION * duration,
    };
    if args.max_steps == 0 {
        return Err(SimulateError::Usage("--max-steps must be at least 1".into()));
    }
    let options = SimulationOptions::new(duration, integrator)
        .with_max_steps(args.max_steps)
        .with_min_step(min_step)
        .with_output_interval(output_interval)
        // Natural adaptive steps, samples from the continuous extension.
        .with_interpolated_output(true);

    let inputs = constant_inputs(args, model)?;
    let overrides = super::params::parse_all(model, &args.params).map_err(SimulateError::Usage)?;
    super::params::validate(model, &args.model.display().to_string(), &overrides)
        .map_err(|e| SimulateError::Model(Box::new(e)))?;
    let params = overrides.iter().map(|&(p, x)| (model.param_path(p), x)).collect();
    let output_dir = args.output.clone().unwrap_or_else(|| Path::new("out").join(&model.name));
    Ok(Plan { method, options, inputs, params, output_dir })
}

/// Loads, checks, simulates and writes the files; prints nothing on stdout
/// (see [`report`]). The progress bar goes to stderr when it is a terminal.
pub fn simulate_file(args: &SimulateArgs) -> Result<Outcome, SimulateError> {
    let model = load_file(&args.model).map_err(|e| SimulateError::Model(Box::new(e)))?;
    let plan = plan(args, &model)?;
    let derive_started = Instant::now();
    // Overridden parameters become symbols of the derivation, then take their values.
    let mut derived_model = model.clone();
    let already: Vec<String> = model.parameters().into_iter().map(|p| p.path).collect();
    for (path, _) in &plan.params {
        if !already.contains(path) {
            derived_model.symbolic.push(path.clone());
        }
    }
    let mut system = Interpreted::from_derived(&crate::derive::derive(&derived_model));
    for (path, value) in &plan.params {
        system.set_param(path, *value).map_err(|e| SimulateError::Usage(format!("--param: {e}")))?;
    }
    let derive_time = derive_started.elapsed();
    let (q0, v0) = model.initial_state();
    let x0: Vec<f64> = q0.into_iter().chain(v0).collect();

    let reporter = Reporter::new(&args.quiet, &model.name);
    let started = Instant::now();
    let inputs = plan.inputs.clone();
    // The state of the latest derivative evaluation, to explain a non-finite one.
    let mut last_state = x0.clone();
    let mut last_finite = x0.clone();
    let result = simulate_with_progress(
        &mut system,
        &x0,
        |_t, x, u: &mut [f64]| {
            last_state.copy_from_slice(x);
            if x.iter().all(|x| x.is_finite()) {
                last_finite.copy_from_slice(x);
            }
            u.copy_from_slice(&inputs);
        },
        &plan.options,
        &mut |p: &Progress| reporter.report(p),
    );
    let wall_time = started.elapsed();
    reporter.finish();
    let trajectory = result.map_err(|error| {
        let cause = non_finite_cause(&model, &plan, &mut system, &error, &last_state, &last_finite);
        SimulateError::Simulation { model: model.name.clone(), error: Box::new(error), cause }
    })?;

    let dir = &plan.output_dir;
    super::output_dir(dir).map_err(SimulateError::Usage)?;
    let csv = dir.join("trajectory.csv");
    trajectory.write_csv(&csv).map_err(|error| SimulateError::Io { path: csv.clone(), error })?;
    let (plots, animation) = visualize(args, &model, &trajectory, dir)?;
    let summary = trajectory.summary();
    Ok(Outcome { model, plan, trajectory, summary, derive_time, wall_time, csv, plots, animation })
}

/// Plots and animation of the trajectory (`--plot`, `--animate`), next to the CSV.
type VizFiles = (Vec<PathBuf>, Option<(PathBuf, PathBuf)>);

fn visualize(args: &SimulateArgs, model: &Model, trajectory: &Trajectory, dir: &Path) -> Result<VizFiles, SimulateError> {
    let (mut plots, mut animation) = (Vec::new(), None);
    if !(args.plot || args.animate) {
        return Ok((plots, animation));
    }
    let viz_error = |e: crate::viz::VizError| SimulateError::Viz(e.to_string());
    let samples = crate::viz::Samples::from_trajectory(model, trajectory).map_err(viz_error)?;
    if args.plot {
        plots = crate::viz::plot_trajectory(model, &samples, dir).map_err(viz_error)?;
    }
    if args.animate {
        // Meshes from `NAME.visuals.toml` beside the model file, when `eomgen import` wrote one.
        let (options, notes) = crate::viz::AnimationOptions::for_model_file(model, &args.model).map_err(viz_error)?;
        notes.iter().for_each(|n| eprintln!("note: {n}"));
        let glb = crate::viz::write_glb(model, &samples, dir, &options).map_err(viz_error)?;
        let viewer = crate::viz::write_viewer(model, &samples, dir, &options).map_err(viz_error)?;
        animation = Some((glb, viewer));
    }
    Ok((plots, animation))
}

const PROGRESS_TICKS: u64 = 1000;

/// Progress of a run on stderr: a bar on a terminal, else a line every
/// [`PROGRESS_LINE_INTERVAL`] (so a long run in a log or CI says what it does).
struct Reporter {
    bar: Option<indicatif::ProgressBar>,
    /// When the last line was written; `None`: no lines.
    lines: Option<std::cell::Cell<Instant>>,
    interval: Duration,
    model: String,
}

impl Reporter {
    fn new(quiet: &bool, model: &str) -> Self {
        let terminal = std::io::stderr().is_terminal();
        Reporter {
            bar: progress_bar(!quiet && terminal),
            lines: (!quiet && !terminal).then(|| std::cell::Cell::new(Instant::now())),
            interval: PROGRESS_LINE_INTERVAL,
            model: model.to_string(),
        }
    }

    fn report(&self, p: &Progress) -> bool {
        if let Some(bar) = &self.bar {
            bar.set_position((p.fraction() * PROGRESS_TICKS as f64) as u64);
            bar.set_message(format!("t = {:.1} s, {} steps", p.t, p.steps));
        }
        if let Some(line) = self.line(p) {
            super::output::stderr(&line);
        }
        true
    }

    /// The progress line due now, if one is.
    fn line(&self, p: &Progress) -> Option<String> {
        let last = self.lines.as_ref()?;
        if last.get().elapsed() < self.interval {
            return None;
        }
        last.set(Instant::now());
        Some(format!(
            "simulate {}: t = {} s of {} s ({:.1}%), {} steps ({} rejected), last step {:.2e} s\n",
            self.model,
            crate::text::number(p.t),
            crate::text::number(p.t_end),
            100.0 * p.fraction(),
            p.steps,
            p.rejected_steps,
            p.h
        ))
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

fn progress_bar(enabled: bool) -> Option<indicatif::ProgressBar> {
    if !enabled {
        return None;
    }
    let bar = indicatif::ProgressBar::with_draw_target(Some(PROGRESS_TICKS), indicatif::ProgressDrawTarget::stderr());
    let style = indicatif::ProgressStyle::with_template("{elapsed_precise} [{wide_bar}] {percent:>3}% {msg} (eta {eta})")
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style);
    Some(bar)
}

/// For a run that stopped on a non-finite state or derivative: what was not
/// finite at the last evaluated state, and why (see [`super::nonfinite`]).
fn non_finite_cause(
    model: &Model,
    plan: &Plan,
    system: &mut Interpreted,
    error: &SimulationError,
    last_state: &[f64],
    last_finite: &[f64],
) -> Option<String> {
    use eomgen_runtime::integrate::IntegrationError;
    use eomgen_runtime::simulate::SimulationErrorKind;
    let non_finite = match error.kind {
        SimulationErrorKind::Integration(IntegrationError::NonFinite { .. }) => true,
        SimulationErrorKind::Integration(IntegrationError::StepSizeTooSmall { .. }) => false,
        _ => return None,
    };
    let diverged = last_state.iter().any(|x| !x.is_finite());
    let (q, v) = last_finite.split_at(model.nq());
    let evaluation = system.evaluate(q, v, &plan.inputs).ok()?;
    // Name bodies with the values the run used.
    let overrides: Vec<_> = plan
        .params
        .iter()
        .filter_map(|(path, x)| match model.expand_param_path(path).as_deref() {
            Some([one]) => Some((*one, *x)),
            _ => None,
        })
        .collect();
    let valued = model.with_param_values(&overrides).unwrap_or_else(|_| model.clone());
    let problem = super::nonfinite::problem(&valued, &evaluation, q, v, &plan.inputs);
    let at = if diverged { "the step diverged; at the last finite state" } else { "at the state of the failing evaluation" };
    match problem {
        Some(p) => Some(format!("{at}, {p}")),
        None if non_finite => Some(format!(
            "{at} every quantity is finite: the step size is too large for the dynamics (try a smaller --step or --tol)"
        )),
        None => None,
    }
}

/// Drift as a relative figure when the initial value is non-zero, absolute otherwise.
fn drift_text(initial: f64, max_abs: f64, max_rel: f64, unit: &str) -> String {
    if initial != 0.0 {
        format!("initial {initial:.9e} {unit}, max relative drift {max_rel:.2e}")
    } else {
        format!("initial 0 {unit}, max absolute drift {max_abs:.2e} {unit}")
    }
}

/// Which of the reported quantities the model conserves, and why not where it does not.
fn conservation_note(m: &Model, inputs_set: bool, overrides: &[(String, f64)]) -> String {
    // The file's values, unless `--param` changed them.
    let overridden = |suffix: &dyn Fn(&str) -> bool| overrides.iter().rev().find(|(p, _)| suffix(p)).map(|&(_, v)| v);
    let damped = m.joints.iter().any(|j| {
        let file = j.spring.map_or(0.0, |s| s.damping);
        overridden(&|p| p == format!("{}.spring.damping", j.name)).unwrap_or(file) != 0.0
    });
    let fixed_to_world = m
        .joints
        .iter()
        .any(|j| j.parent == crate::model::Parent::World && j.kind != JointKind::Free);
    let gravity = ["x", "y", "z"]
        .iter()
        .zip(m.gravity)
        .any(|(c, file)| overridden(&|p| p == format!("gravity.{c}")).unwrap_or(file) != 0.0);
    let mut energy_not = Vec::new();
    let mut momentum_not = Vec::new();
    if inputs_set {
        energy_not.push("non-zero inputs");
        momentum_not.push("non-zero inputs");
    }
    if damped {
        energy_not.push("joint damping");
    }
    if fixed_to_world {
        momentum_not.push("a body attached to the world");
    }
    if gravity {
        momentum_not.push("uniform gravity");
    }
    let central = m.central_gravity.map(|c| if c.j2.is_some() {
        "a central field with J2 (only the z component of the angular momentum about the origin is conserved)"
    } else {
        "a central field (the angular momentum about the origin is conserved, the linear momentum is not)"
    });
    momentum_not.extend(central);
    let mut note = String::new();
    match (energy_not.is_empty(), momentum_not.is_empty()) {
        (true, true) => note.push_str("(energy and momentum are conserved by this model: the drifts are integration error)"),
        (true, false) => {
            let _ = write!(note, "(energy is conserved, momentum is not: {})", momentum_not.join(", "));
        }
        (false, true) => {
            let _ = write!(note, "(momentum is conserved, energy is not: {})", energy_not.join(", "));
        }
        (false, false) => {
            let _ = write!(
                note,
                "(energy is not conserved: {}; momentum is not conserved: {})",
                energy_not.join(", "),
                momentum_not.join(", ")
            );
        }
    }
    note
}

/// In a central field, per free joint to `world`: the altitude over the run,
/// the final osculating elements and the final attitude relative to LVLH.
fn orbit_report(m: &Model, traj: &Trajectory) -> String {
    let mut r = String::new();
    let (Some(c), Some(last)) = (m.central_gravity, traj.len().checked_sub(1)) else { return r };
    let radius = c.j2.map_or(0.0, |j| j.radius);
    for (j, slots) in m.joints.iter().zip(m.joint_slots()) {
        if j.kind != JointKind::Free || j.parent != crate::model::Parent::World {
            continue;
        }
        let r_o = crate::model::quat_to_matrix(j.orientation);
        let inertial = |x: &[f64]| [0, 1, 2].map(|a| (0..3).map(|k| r_o[a][k] * x[k]).sum::<f64>());
        let rv = |i: usize| {
            let p = inertial(&traj.q(i)[slots.q..slots.q + 3]);
            ([0, 1, 2].map(|k| p[k] + j.parent_point[k]), inertial(&traj.v(i)[slots.v..slots.v + 3]))
        };
        let alt = |i: usize| (rv(i).0.iter().map(|x| x * x).sum::<f64>().sqrt() - radius) / 1e3;
        let (lo, hi) = (0..traj.len()).map(alt).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        let what = if c.j2.is_some() { "altitude" } else { "distance from the centre" };
        let _ = writeln!(r, "  {} orbit: {what} {:.3} km at the end, {lo:.3} .. {hi:.3} km over the run", j.name, alt(last));
        let (p, v) = rv(last);
        let el = eomgen_runtime::orbit::rv_to_elements(c.mu, &p, &v);
        let _ = writeln!(
            r,
            "  {} final elements: a {:.3} km, e {:.6}, i {:.4}°, RAAN {:.4}°, argument of perigee {:.4}°, true anomaly {:.4}°",
            j.name,
            el.a / 1e3,
            el.e,
            el.i.to_degrees(),
            el.raan.to_degrees(),
            el.argp.to_degrees(),
            el.nu.to_degrees()
        );
        let q = &traj.q(last)[slots.q + 3..slots.q + 7];
        let r_jb = eomgen_runtime::rotation::quat_to_dcm(&[q[0], q[1], q[2], q[3]]);
        let r_ib = [0, 1, 2].map(|a| [0, 1, 2].map(|b| (0..3).map(|k| r_o[a][k] * r_jb[k][b]).sum::<f64>()));
        let e = eomgen_runtime::orbit::attitude_relative_to_lvlh(&p, &v, &r_ib);
        let _ = writeln!(
            r,
            "  {} attitude relative to LVLH (3-2-1): yaw {:.4}°, pitch {:.4}°, roll {:.4}°",
            j.name,
            e.yaw.to_degrees(),
            e.pitch.to_degrees(),
            e.roll.to_degrees()
        );
    }
    r
}

/// The text `eomgen simulate` prints after a run.
pub fn report(o: &Outcome) -> String {
    let (m, s) = (&o.model, &o.summary);
    let mut r = run_text(o);
    r.push_str(&final_state_text(m, &s.final_state, s.t_final));
    r.push_str(&orbit_report(m, &o.trajectory));
    r.push_str(&drift_text_lines(m, s));
    let inputs_set = o.plan.inputs.iter().any(|&u| u != 0.0);
    let _ = writeln!(r, "{}", conservation_note(m, inputs_set, &o.plan.params));
    r.push_str(&written_text(o));
    r
}

/// The model, the integrator, the inputs and parameters, and the run's cost.
fn run_text(o: &Outcome) -> String {
    let (m, s, plan) = (&o.model, &o.summary, &o.plan);
    let mut r = String::new();
    let _ = writeln!(r, "{}: nq = {}, nv = {}, nu = {} (interpreted, not compiled)", m.name, m.nq(), m.nv(), m.nu());
    let integrator = match plan.options.integrator {
        Integrator::Rk4 { step } => format!("RK4, step {step} s"),
        Integrator::Adaptive { rtol, .. } => format!("{}, tol {rtol:e}", plan.method.label()),
    };
    let dt = plan.options.output_interval.unwrap_or(f64::NAN);
    let _ = writeln!(r, "integrator: {integrator}, output every {dt} s");
    let u_names = m.u_names();
    let set: Vec<String> = u_names
        .iter()
        .zip(&plan.inputs)
        .filter(|&(_, &u)| u != 0.0)
        .map(|(n, u)| format!("{n} = {u}"))
        .collect();
    let inputs = match (u_names.is_empty(), set.is_empty()) {
        (true, _) => "none".to_string(),
        (false, true) => format!("all {} zero", u_names.len()),
        (false, false) => format!("constant {}; the others zero", set.join(", ")),
    };
    let _ = writeln!(r, "inputs: {inputs}");
    if !plan.params.is_empty() {
        let set: Vec<String> = plan.params.iter().map(|(p, v)| format!("{p} = {v}")).collect();
        let _ = writeln!(r, "parameters changed from the file: {}", set.join(", "));
    }
    let _ = writeln!(
        r,
        "simulated {} s in {:.3} s wall time (equations derived in {:.3} s): {} steps accepted, {} rejected, {} derivative evaluations",
        s.t_final,
        o.wall_time.as_secs_f64(),
        o.derive_time.as_secs_f64(),
        s.stats.steps,
        s.stats.rejected_steps,
        s.stats.evaluations
    );
    r
}

/// The final `q` and `v` by name, and each quaternion as 3-2-1 Euler angles.
fn final_state_text(m: &Model, state: &[f64], t: f64) -> String {
    let mut r = String::new();
    let _ = writeln!(r, "final state (t = {t} s):");
    let names = m.q_names().into_iter().chain(m.v_names());
    let width = m.q_names().iter().chain(&m.v_names()).map(String::len).max().unwrap_or(0);
    for (name, value) in names.zip(state) {
        let _ = writeln!(r, "  {name:<width$} {value:>+.9e}");
    }
    for (j, slots) in m.joints.iter().zip(m.joint_slots()) {
        let Some(quat_at) = j.kind.quaternion_at().map(|at| slots.q + at) else { continue };
        if let Some(q) = state.get(quat_at..quat_at + 4) {
            let e = quat_to_euler321(&[q[0], q[1], q[2], q[3]]);
            let _ = writeln!(
                r,
                "  {} orientation as 3-2-1 Euler angles: yaw {:.4}°, pitch {:.4}°, roll {:.4}°",
                j.name,
                e.yaw.to_degrees(),
                e.pitch.to_degrees(),
                e.roll.to_degrees()
            );
        }
    }
    r
}

/// Drift of energy, momenta and the quaternion norms over the run.
fn drift_text_lines(m: &Model, s: &Summary) -> String {
    let mut r = String::new();
    let _ = writeln!(r, "energy: {}", drift_text(s.energy.initial, s.energy.max_abs, s.energy.max_rel, "J"));
    let h = &s.angular_momentum_norm;
    let _ = writeln!(r, "|angular momentum|: {}", drift_text(h.initial, h.max_abs, h.max_rel, "N m s"));
    if h.initial != 0.0 {
        // NaN-keeping: a component that went NaN must not read as no drift.
        let worst = max_abs(s.angular_momentum.iter().map(|c| c.max_rel));
        let _ = writeln!(r, "angular momentum vector: max component drift / |H0| {worst:.2e}");
    }
    let p = &s.linear_momentum_norm;
    let _ = writeln!(r, "|linear momentum|: {}", drift_text(p.initial, p.max_abs, p.max_rel, "N s"));
    if m.nq() != m.nv() {
        let _ = writeln!(r, "quaternion norm: max | |q| - 1 | {:.2e}", s.max_quaternion_norm_error);
    }
    r
}

/// The files the run wrote.
fn written_text(o: &Outcome) -> String {
    let mut r = String::new();
    let columns = Trajectory::csv_header(&o.trajectory.names).len();
    let _ = writeln!(r, "wrote {} ({} rows, {columns} columns)", o.csv.display(), o.trajectory.len());
    if !o.plots.is_empty() {
        let names: Vec<String> = o
            .plots
            .iter()
            .filter(|p| p.extension().is_some_and(|e| e == "png"))
            .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect();
        let _ = writeln!(
            r,
            "wrote {} plots into {} (PNG and SVG): {}",
            names.len(),
            o.plan.output_dir.display(),
            names.join(", ")
        );
    }
    if let Some((glb, viewer)) = &o.animation {
        let _ = writeln!(r, "wrote {} (glTF animation for any glTF viewer)", glb.display());
        let _ = writeln!(r, "wrote {} (open it in a web browser to watch the motion)", viewer.display());
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_lines_without_a_terminal_say_where_the_run_is() {
        let r = Reporter {
            bar: None,
            lines: Some(std::cell::Cell::new(Instant::now())),
            interval: Duration::ZERO,
            model: "m".into(),
        };
        let p = Progress { t: 5.0, t_start: 0.0, t_end: 10.0, steps: 1200, rejected_steps: 3, h: 1e-3 };
        let line = r.line(&p).expect("a line is due");
        assert_eq!(line, "simulate m: t = 5 s of 10 s (50.0%), 1200 steps (3 rejected), last step 1.00e-3 s\n");
        let quiet = Reporter { lines: None, ..r };
        assert_eq!(quiet.line(&p), None);
    }

    #[test]
    fn a_nan_component_of_the_angular_momentum_drift_is_reported_as_nan() {
        let drift = |max_rel: f64| eomgen_runtime::simulate::Drift { initial: 1.0, max_abs: max_rel, max_rel, final_rel: max_rel };
        let model = crate::model::parse_str(include_str!("../../../models/axisymmetric_top.toml"), "top.toml").expect("bundled model");
        let summary = Summary {
            samples: 2,
            t_final: 1.0,
            stats: Default::default(),
            energy: drift(1e-12),
            linear_momentum_norm: drift(0.0),
            angular_momentum_norm: drift(1e-12),
            angular_momentum: [drift(1e-12), drift(f64::NAN), drift(1e-13)],
            max_quaternion_norm_error: 0.0,
            final_state: vec![],
        };
        let text = drift_text_lines(&model, &summary);
        assert!(text.contains("max component drift / |H0| NaN"), "{text}");
        let finite = Summary { angular_momentum: [drift(1e-12), drift(3e-12), drift(1e-13)], ..summary };
        assert!(drift_text_lines(&model, &finite).contains("max component drift / |H0| 3.00e-12"));
    }
}
