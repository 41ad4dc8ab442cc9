//! Simulation driver (feature `std`): integrates a [`System`] under a
//! controller, records a [`Trajectory`] with energy and momenta, writes CSV.
//!
//! Inputs: the controller `FnMut(t, x, u)` writes `u` (`nu` entries). With
//! [`InputMode::Continuous`] it is a feedback law evaluated at every integrator
//! stage (the closed loop `ẋ = f(x, u(t, x))` is integrated as one ODE); with
//! [`InputMode::SampleAndHold`] it is called at `t0 + k·period` only and its
//! output held in between (a digital controller); the integrator then steps
//! exactly to every sample time.
//!
//! Quaternions: after every step each quaternion of `x` is rescaled to unit
//! norm (`renormalize_quaternions`, on by default). The largest norm error
//! removed this way is reported as
//! [`SimulationStats::max_quaternion_correction`] (it measures the integrator's
//! drift per step; typically ≈ the tolerance for the adaptive methods).
//!
//! Work buffers are allocated once before the loop; the loop allocates only to
//! append output samples.

// `!(a > b)` is used on purpose so that NaN fails the checks.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::fmt;
use std::io::{self, Write};
use std::path::Path;

use crate::integrate::{Adaptive, AdaptiveMethod, AdaptiveOptions, IntegrationError, Ode, Rk4};
use crate::system::{System, normalize_quaternions, quaternion_norm_error};

/// Integration method of a simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Classical RK4 with a fixed step (shortened where needed to land on
    /// output and sample times and on `t_end`).
    Rk4 {
        /// Step (s).
        step: f64,
    },
    /// Embedded Runge-Kutta with error control on `x = [q, v]`.
    Adaptive {
        /// DOPRI5 or DOP853.
        method: AdaptiveMethod,
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

impl Integrator {
    /// DOP853 with `rtol = atol = tol`.
    pub fn adaptive(tol: f64) -> Self {
        Self::Adaptive {
            method: AdaptiveMethod::Dop853,
            rtol: tol,
            atol: tol,
        }
    }
}

/// When the controller is evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InputMode {
    /// At every derivative evaluation (continuous-time feedback).
    Continuous,
    /// At `t0 + k·period`, held constant in between (zero-order hold).
    SampleAndHold {
        /// Sample period (s).
        period: f64,
    },
}

/// What [`simulate`] integrates and records.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// Start time (s), default 0.
    pub t_start: f64,
    /// End time (s).
    pub t_end: f64,
    /// Integration method.
    pub integrator: Integrator,
    /// Record every `output_interval` seconds (exactly, the integrator steps to
    /// these times); `None` records every integrator step.
    pub output_interval: Option<f64>,
    /// When the controller is evaluated (default continuous).
    pub input_mode: InputMode,
    /// Rescale quaternions to unit norm after every step (default true).
    pub renormalize_quaternions: bool,
    /// Stop with [`SimulationErrorKind::MaxSteps`] after this many steps (an
    /// RK4 run that would need more is refused before it starts).
    pub max_steps: u64,
    /// Stop with [`SimulationErrorKind::StepTooSmall`] when an adaptive step
    /// (not one shortened to land on an output or sample time) is below this
    /// (default 0: only the integrator's own resolution limit applies).
    pub min_step: f64,
    /// Largest step of the adaptive integrator (default unlimited; set it when
    /// the inputs have features shorter than the natural step).
    pub max_step: Option<f64>,
    /// With an adaptive integrator and an output interval: take the integrator's
    /// natural steps and evaluate output samples from its continuous extension
    /// (Hairer's dense output, 4th order for DOPRI5, 7th for DOP853; quaternions
    /// renormalised) instead of stepping onto every output time. Much faster for
    /// fine output grids; samples then carry an interpolation error of the
    /// order of the tolerance. Ignored for RK4. Default false.
    pub interpolate_output: bool,
}

impl SimulationOptions {
    fn adaptive_options(&self, rtol: f64, atol: f64) -> AdaptiveOptions {
        let mut o = AdaptiveOptions::new(rtol, atol);
        if let Some(h) = self.max_step {
            o.max_step = h;
        }
        o
    }

    /// From 0 to `t_end` with `integrator`: every step recorded, continuous
    /// inputs, quaternions renormalised, at most 10⁸ steps.
    pub fn new(t_end: f64, integrator: Integrator) -> Self {
        Self {
            t_start: 0.0,
            t_end,
            integrator,
            output_interval: None,
            input_mode: InputMode::Continuous,
            renormalize_quaternions: true,
            max_steps: 100_000_000,
            min_step: 0.0,
            max_step: None,
            interpolate_output: false,
        }
    }

    /// See [`SimulationOptions::output_interval`].
    pub fn with_output_interval(mut self, dt: f64) -> Self {
        self.output_interval = Some(dt);
        self
    }

    /// See [`SimulationOptions::input_mode`].
    pub fn with_input_mode(mut self, mode: InputMode) -> Self {
        self.input_mode = mode;
        self
    }

    /// See [`SimulationOptions::interpolate_output`].
    pub fn with_interpolated_output(mut self, on: bool) -> Self {
        self.interpolate_output = on;
        self
    }

    /// See [`SimulationOptions::max_steps`].
    pub fn with_max_steps(mut self, n: u64) -> Self {
        self.max_steps = n;
        self
    }

    /// See [`SimulationOptions::min_step`].
    pub fn with_min_step(mut self, h: f64) -> Self {
        self.min_step = h;
        self
    }

    /// See [`SimulationOptions::renormalize_quaternions`].
    pub fn with_renormalization(mut self, on: bool) -> Self {
        self.renormalize_quaternions = on;
        self
    }

    fn validate<S: System + ?Sized>(&self, sys: &S, x0: &[f64]) -> Result<(), String> {
        let (nq, nx) = (sys.nq(), sys.nx());
        if x0.len() != nx {
            return Err(format!(
                "initial state has {} entries, the system has nq + nv = {nx}",
                x0.len()
            ));
        }
        if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
            return Err(format!("initial state entry {i} is not finite"));
        }
        crate::dynamics::check_layout_of(nq, sys.nv(), sys.quaternions())
            .map_err(|e| format!("bad state layout: {e}"))?;
        if !(self.t_start.is_finite() && self.t_end.is_finite() && self.t_end > self.t_start) {
            return Err(format!(
                "need finite t_start < t_end, got {} and {}",
                self.t_start, self.t_end
            ));
        }
        if let Some(dt) = self.output_interval
            && !(dt > 0.0 && dt.is_finite())
        {
            return Err(format!("output interval must be > 0, got {dt}"));
        }
        if let InputMode::SampleAndHold { period } = self.input_mode
            && !(period > 0.0 && period.is_finite())
        {
            return Err(format!("sample period must be > 0, got {period}"));
        }
        if !(self.min_step >= 0.0 && self.min_step.is_finite()) {
            return Err(format!("min_step must be >= 0, got {}", self.min_step));
        }
        match self.integrator {
            Integrator::Rk4 { step } if !(step > 0.0 && step.is_finite()) => {
                Err(format!("RK4 step must be > 0, got {step}"))
            }
            Integrator::Rk4 { step } if (self.t_end - self.t_start) / step > self.max_steps as f64 => {
                Err(format!(
                    "RK4 with step {step:e} s over {} s needs {:.3e} steps, more than the limit of {}",
                    self.t_end - self.t_start,
                    (self.t_end - self.t_start) / step,
                    self.max_steps
                ))
            }
            Integrator::Rk4 { step } if self.t_end + step == self.t_end => Err(format!(
                "RK4 step {step:e} s is below the resolution of t near t_end = {}",
                self.t_end
            )),
            Integrator::Adaptive { rtol, atol, .. } => self
                .adaptive_options(rtol, atol)
                .validate()
                .map_err(|e| e.to_string()),
            _ => Ok(()),
        }
    }
}

/// Reported to the progress callback after every step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Time reached (s).
    pub t: f64,
    /// Start of the time span (s).
    pub t_start: f64,
    /// End of the time span (s).
    pub t_end: f64,
    /// Accepted steps so far.
    pub steps: u64,
    /// Rejected steps so far.
    pub rejected_steps: u64,
    /// Length of the last step (s).
    pub h: f64,
}

impl Progress {
    /// Fraction of the time span done, in `[0, 1]`.
    pub fn fraction(&self) -> f64 {
        ((self.t - self.t_start) / (self.t_end - self.t_start)).clamp(0.0, 1.0)
    }
}

/// Column names of a trajectory: `<joint>.<coordinate>` for `q` and `v`, input names for `u`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ColumnNames {
    /// Names of the position coordinates.
    pub q: Vec<String>,
    /// Names of the velocity coordinates.
    pub v: Vec<String>,
    /// Names of the inputs.
    pub u: Vec<String>,
}

impl ColumnNames {
    /// Names the system reports, `q3` / `v0` / `u1` where it has none.
    pub fn from_system<S: System + ?Sized>(sys: &S) -> Self {
        let pick = |name: Option<&str>, prefix: &str, i: usize| {
            name.map_or_else(|| format!("{prefix}{i}"), str::to_owned)
        };
        Self {
            q: (0..sys.nq()).map(|i| pick(sys.q_name(i), "q", i)).collect(),
            v: (0..sys.nv()).map(|i| pick(sys.v_name(i), "v", i)).collect(),
            u: (0..sys.nu()).map(|i| pick(sys.u_name(i), "u", i)).collect(),
        }
    }
}

/// Counters of a simulation run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SimulationStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected_steps: u64,
    /// Derivative evaluations.
    pub evaluations: u64,
    /// Largest `| |q| − 1 |` removed by renormalisation after a step (0 when
    /// renormalisation is off: see [`Summary::max_quaternion_norm_error`]).
    pub max_quaternion_correction: f64,
}

/// Recorded samples. States and inputs are stored flat: sample `i` is
/// `states[i*nx .. (i+1)*nx]`, `inputs[i*nu .. (i+1)*nu]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// The system's name.
    pub name: String,
    /// Number of position coordinates.
    pub nq: usize,
    /// Number of velocity coordinates.
    pub nv: usize,
    /// Number of inputs.
    pub nu: usize,
    /// Start index in `q` of every quaternion.
    pub quaternions: Vec<usize>,
    /// Names of the columns.
    pub names: ColumnNames,
    /// Sample times (s).
    pub times: Vec<f64>,
    /// States `x = [q, v]`, sample after sample.
    pub states: Vec<f64>,
    /// Inputs `u`, sample after sample.
    pub inputs: Vec<f64>,
    /// Kinetic energy per sample (J).
    pub kinetic_energy: Vec<f64>,
    /// Potential energy per sample (J).
    pub potential_energy: Vec<f64>,
    /// Kinetic + potential.
    pub energy: Vec<f64>,
    /// Linear momentum per sample, inertial frame (N s).
    pub linear_momentum: Vec<[f64; 3]>,
    /// Angular momentum about the inertial origin per sample (N m s).
    pub angular_momentum: Vec<[f64; 3]>,
    /// Counters of the run.
    pub stats: SimulationStats,
}

/// Deviation of a recorded quantity from its initial value.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Drift {
    /// `y_0`.
    pub initial: f64,
    /// `max_i |y_i − y_0|`.
    pub max_abs: f64,
    /// `max_abs / scale`, scale = `|y_0|` (for momentum components: the initial
    /// norm of the vector); equal to `max_abs` when the scale is 0.
    pub max_rel: f64,
    /// `|y_end − y_0| / scale`.
    pub final_rel: f64,
}

impl Drift {
    fn of(values: impl Iterator<Item = f64> + Clone, scale: f64) -> Self {
        let mut it = values.clone();
        let Some(y0) = it.next() else {
            return Self::default();
        };
        let scale = if scale > 0.0 { scale } else { 1.0 };
        let max_abs = crate::linalg::max_abs(values.clone().map(|y| y - y0));
        let last = values.last().unwrap_or(y0);
        Self {
            initial: y0,
            max_abs,
            max_rel: max_abs / scale,
            final_rel: (last - y0).abs() / scale,
        }
    }
}

/// Summary statistics of a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Number of samples.
    pub samples: usize,
    /// Time of the last sample (s).
    pub t_final: f64,
    /// Counters of the run.
    pub stats: SimulationStats,
    /// Total energy.
    pub energy: Drift,
    /// `|p|`.
    pub linear_momentum_norm: Drift,
    /// `|H|`.
    pub angular_momentum_norm: Drift,
    /// Per component, relative to the initial norm `|H_0|`.
    pub angular_momentum: [Drift; 3],
    /// Largest `| |q| − 1 |` over the recorded states.
    pub max_quaternion_norm_error: f64,
    /// The last recorded state.
    pub final_state: Vec<f64>,
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "samples: {}, t_final: {}", self.samples, self.t_final)?;
        writeln!(
            f,
            "steps: {} accepted, {} rejected, {} derivative evaluations",
            self.stats.steps, self.stats.rejected_steps, self.stats.evaluations
        )?;
        writeln!(
            f,
            "energy: initial {:.9e}, max relative drift {:.3e}",
            self.energy.initial, self.energy.max_rel
        )?;
        writeln!(
            f,
            "|angular momentum|: initial {:.9e}, max relative drift {:.3e}",
            self.angular_momentum_norm.initial, self.angular_momentum_norm.max_rel
        )?;
        let [hx, hy, hz] = self.angular_momentum;
        writeln!(
            f,
            "angular momentum components, max drift / |H0|: {:.3e} {:.3e} {:.3e}",
            hx.max_rel, hy.max_rel, hz.max_rel
        )?;
        writeln!(
            f,
            "|linear momentum|: initial {:.9e}, max relative drift {:.3e}",
            self.linear_momentum_norm.initial, self.linear_momentum_norm.max_rel
        )?;
        writeln!(
            f,
            "quaternion norm: max error {:.3e} (max per-step correction {:.3e})",
            self.max_quaternion_norm_error, self.stats.max_quaternion_correction
        )?;
        write!(f, "final state: {:?}", self.final_state)
    }
}

fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

impl Trajectory {
    /// Length of a state, `nq + nv`.
    pub fn nx(&self) -> usize {
        self.nq + self.nv
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }
    /// True if nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
    /// State `x = [q, v]` of sample `i`.
    pub fn state(&self, i: usize) -> &[f64] {
        &self.states[i * self.nx()..(i + 1) * self.nx()]
    }
    /// Position coordinates of sample `i`.
    pub fn q(&self, i: usize) -> &[f64] {
        &self.state(i)[..self.nq]
    }
    /// Velocity coordinates of sample `i`.
    pub fn v(&self, i: usize) -> &[f64] {
        &self.state(i)[self.nq..]
    }
    /// Inputs of sample `i`.
    pub fn input(&self, i: usize) -> &[f64] {
        &self.inputs[i * self.nu..(i + 1) * self.nu]
    }
    /// Last recorded state (empty if there is none).
    pub fn final_state(&self) -> &[f64] {
        let nx = self.nx();
        self.len()
            .checked_sub(1)
            .and_then(|i| self.states.get(i * nx..(i + 1) * nx))
            .unwrap_or(&[])
    }

    /// Checks that the per-sample vectors all have `len()` samples (the fields
    /// are public, so a trajectory can be assembled by hand).
    pub fn check_consistent(&self) -> Result<(), String> {
        let n = self.len();
        let checks = [
            ("states", self.states.len(), n * self.nx()),
            ("inputs", self.inputs.len(), n * self.nu),
            ("kinetic_energy", self.kinetic_energy.len(), n),
            ("potential_energy", self.potential_energy.len(), n),
            ("energy", self.energy.len(), n),
            ("linear_momentum", self.linear_momentum.len(), n),
            ("angular_momentum", self.angular_momentum.len(), n),
        ];
        for (what, got, expected) in checks {
            if got != expected {
                return Err(format!(
                    "trajectory field {what} has {got} entries, expected {expected} for {n} samples"
                ));
            }
        }
        Ok(())
    }

    /// Drifts of energy and momenta, quaternion norm error and counters.
    pub fn summary(&self) -> Summary {
        let h0 = self.angular_momentum.first().map_or(0.0, norm);
        let p0 = self.linear_momentum.first().map_or(0.0, norm);
        let e0 = self.energy.first().copied().unwrap_or(0.0).abs();
        let component = |c: usize| Drift::of(self.angular_momentum.iter().map(move |h| h[c]), h0);
        let nx = self.nx();
        let max_quaternion_norm_error = crate::linalg::max_abs(
            (0..self.len())
                .filter_map(|i| self.states.get(i * nx..(i + 1) * nx))
                .map(|x| quaternion_norm_error(x, &self.quaternions)),
        );
        Summary {
            samples: self.len(),
            t_final: self.times.last().copied().unwrap_or(f64::NAN),
            stats: self.stats,
            energy: Drift::of(self.energy.iter().copied(), e0),
            linear_momentum_norm: Drift::of(self.linear_momentum.iter().map(norm), p0),
            angular_momentum_norm: Drift::of(self.angular_momentum.iter().map(norm), h0),
            angular_momentum: [component(0), component(1), component(2)],
            max_quaternion_norm_error,
            final_state: self.final_state().to_vec(),
        }
    }

    /// CSV header: `t`, the `q` names, the `v` names, the inputs, then
    /// `kinetic_energy, potential_energy, energy, linear_momentum.x|y|z,
    /// angular_momentum.x|y|z`.
    pub fn csv_header(names: &ColumnNames) -> Vec<String> {
        let mut h = vec!["t".to_owned()];
        h.extend(names.q.iter().chain(&names.v).chain(&names.u).cloned());
        h.extend(["kinetic_energy", "potential_energy", "energy"].map(str::to_owned));
        h.extend(["x", "y", "z"].map(|c| format!("linear_momentum.{c}")));
        h.extend(["x", "y", "z"].map(|c| format!("angular_momentum.{c}")));
        h
    }

    /// Writes the CSV with the names recorded from the system.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> io::Result<()> {
        self.write_csv_with_names(path, &self.names)
    }

    /// Writes the CSV with the given column names (they must match nq, nv, nu).
    pub fn write_csv_with_names(
        &self,
        path: impl AsRef<Path>,
        names: &ColumnNames,
    ) -> io::Result<()> {
        let mut w = io::BufWriter::new(std::fs::File::create(path)?);
        self.write_csv_to(&mut w, names)?;
        w.flush()
    }

    /// Writes the CSV to any writer; numbers in Rust's shortest round-trip form.
    pub fn write_csv_to<W: Write>(&self, w: &mut W, names: &ColumnNames) -> io::Result<()> {
        self.check_consistent()
            .map_err(|why| io::Error::new(io::ErrorKind::InvalidData, why))?;
        if names.q.len() != self.nq || names.v.len() != self.nv || names.u.len() != self.nu {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "column names ({} q, {} v, {} u) do not match the trajectory ({}, {}, {})",
                    names.q.len(),
                    names.v.len(),
                    names.u.len(),
                    self.nq,
                    self.nv,
                    self.nu
                ),
            ));
        }
        let header: Vec<String> = Self::csv_header(names)
            .iter()
            .map(|s| csv_field(s))
            .collect();
        writeln!(w, "{}", header.join(","))?;
        for i in 0..self.len() {
            write!(w, "{}", self.times[i])?;
            for v in self.state(i).iter().chain(self.input(i)) {
                write!(w, ",{v}")?;
            }
            write!(
                w,
                ",{},{},{}",
                self.kinetic_energy[i], self.potential_energy[i], self.energy[i]
            )?;
            let (p, h) = (self.linear_momentum[i], self.angular_momentum[i]);
            writeln!(w, ",{},{},{},{},{},{}", p[0], p[1], p[2], h[0], h[1], h[2])?;
        }
        Ok(())
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// Why a simulation stopped early.
#[derive(Debug, Clone, PartialEq)]
pub enum SimulationErrorKind {
    /// Options or an initial state that cannot work (sizes, non-finite values, time span).
    InvalidInput(String),
    /// The integrator failed.
    Integration(IntegrationError),
    /// [`SimulationOptions::max_steps`] steps were taken before `t_end`.
    MaxSteps {
        /// Time reached.
        t: f64,
        /// The end time asked for.
        t_end: f64,
        /// The step limit.
        limit: u64,
        /// The last step (s).
        h: f64,
    },
    /// An adaptive step fell below [`SimulationOptions::min_step`].
    StepTooSmall {
        /// Time reached.
        t: f64,
        /// The step that was too small (s).
        h: f64,
        /// The limit (s).
        min_step: f64,
    },
    /// The progress callback returned `false`.
    Cancelled {
        /// Time reached.
        t: f64,
    },
}

/// A failed simulation, with the samples recorded up to the failure.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationError {
    /// Why it stopped.
    pub kind: SimulationErrorKind,
    /// What was recorded until then.
    pub partial: Box<Trajectory>,
}

impl fmt::Display for SimulationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.kind {
            SimulationErrorKind::InvalidInput(why) => write!(f, "invalid simulation input: {why}"),
            SimulationErrorKind::Integration(e) => write!(f, "integration failed: {e}"),
            SimulationErrorKind::MaxSteps { t, t_end, limit, h } => {
                write!(f, "step limit of {limit} steps reached at t = {t} of {t_end} (last step {h:e} s")?;
                if *h > 0.0 {
                    write!(f, "; at that step the rest takes {:.1e} more steps", (t_end - t) / h)?;
                }
                write!(f, "): the model is stiff or the tolerance too strict")
            }
            SimulationErrorKind::StepTooSmall { t, h, min_step } => write!(
                f,
                "the step fell to {h:e} s at t = {t}, below the minimum of {min_step:e} s: the model is stiff or singular, or the tolerance too strict"
            ),
            SimulationErrorKind::Cancelled { t } => write!(f, "cancelled at t = {t}"),
        }
    }
}

impl std::error::Error for SimulationError {}

/// The closed loop `ẋ = f(x, u)` seen by the integrator.
struct ClosedLoop<'a, S: ?Sized, C> {
    sys: &'a mut S,
    controller: &'a mut C,
    u: &'a mut [f64],
    continuous: bool,
}

impl<S: System + ?Sized, C: FnMut(f64, &[f64], &mut [f64])> Ode for ClosedLoop<'_, S, C> {
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        if self.continuous {
            (self.controller)(t, x, self.u);
        }
        self.sys.derivative(x, self.u, dx);
    }
}

enum Stepper {
    Rk4(Rk4, f64),
    Adaptive(Adaptive),
}

impl Stepper {
    /// The integrator `options` ask for, for a state of `nx` values.
    fn new(options: &SimulationOptions, nx: usize) -> Result<Self, IntegrationError> {
        Ok(match options.integrator {
            Integrator::Rk4 { step } => Stepper::Rk4(Rk4::new(nx), step),
            Integrator::Adaptive { method, rtol, atol } => {
                let mut o = options.adaptive_options(rtol, atol);
                o.dense_output = options.interpolate_output && options.output_interval.is_some();
                Stepper::Adaptive(Adaptive::new(method, nx, o)?)
            }
        })
    }
}

/// [`simulate_with_progress`] without a progress callback.
pub fn simulate<S, C>(
    sys: &mut S,
    x0: &[f64],
    controller: C,
    options: &SimulationOptions,
) -> Result<Trajectory, SimulationError>
where
    S: System + ?Sized,
    C: FnMut(f64, &[f64], &mut [f64]),
{
    simulate_with_progress(sys, x0, controller, options, &mut |_| true)
}

/// Integrates `sys` from `x0` at `options.t_start` to `options.t_end`.
/// `progress` is called after every step; returning `false` cancels the run
/// (the error then carries the samples so far).
pub fn simulate_with_progress<S, C>(
    sys: &mut S,
    x0: &[f64],
    controller: C,
    options: &SimulationOptions,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Trajectory, SimulationError>
where
    S: System + ?Sized,
    C: FnMut(f64, &[f64], &mut [f64]),
{
    let mut run = Run::start(sys, x0, controller, options)?;
    while run.t < run.t_end {
        if let Err(kind) = run.step(progress) {
            return Err(run.fail(kind));
        }
    }
    run.traj.stats = run.stats;
    Ok(run.traj)
}

/// The state of one simulation between steps.
struct Run<'a, S: ?Sized, C> {
    sys: &'a mut S,
    controller: C,
    options: &'a SimulationOptions,
    stepper: Stepper,
    traj: Trajectory,
    stats: SimulationStats,
    quaternions: Vec<usize>,
    /// State, interpolated output state, held input, input of a recorded sample.
    x: Vec<f64>,
    x_out: Vec<f64>,
    u: Vec<f64>,
    u_record: Vec<f64>,
    t: f64,
    t0: f64,
    t_end: f64,
    /// Index of the next output and of the next input sample on their grids.
    output_index: u64,
    sample_index: u64,
    /// Grid points closer than this to each other or to `t_end` are one instant.
    merge: f64,
    continuous: bool,
    interpolating: bool,
    sample_period: Option<f64>,
}

impl<'a, S, C> Run<'a, S, C>
where
    S: System + ?Sized,
    C: FnMut(f64, &[f64], &mut [f64]),
{
    /// Checks the input, records the initial sample and checks that the
    /// derivative is finite there.
    fn start(
        sys: &'a mut S,
        x0: &[f64],
        controller: C,
        options: &'a SimulationOptions,
    ) -> Result<Self, SimulationError> {
        let traj = Trajectory {
            name: sys.name().to_owned(),
            nq: sys.nq(),
            nv: sys.nv(),
            nu: sys.nu(),
            quaternions: sys.quaternions().to_vec(),
            names: ColumnNames::from_system(&*sys),
            ..Trajectory::default()
        };
        let fail = |kind, traj| SimulationError { kind, partial: Box::new(traj) };
        if let Err(why) = options.validate(&*sys, x0) {
            return Err(fail(SimulationErrorKind::InvalidInput(why), traj));
        }
        let stepper = match Stepper::new(options, sys.nx()) {
            Ok(stepper) => stepper,
            Err(e) => return Err(fail(SimulationErrorKind::Integration(e), traj)),
        };
        let (t0, t_end) = (options.t_start, options.t_end);
        let mut run = Run {
            quaternions: traj.quaternions.clone(),
            x: x0.to_vec(),
            x_out: vec![0.0; sys.nx()],
            u: vec![0.0; sys.nu()],
            u_record: vec![0.0; sys.nu()],
            interpolating: options.interpolate_output
                && options.output_interval.is_some()
                && matches!(stepper, Stepper::Adaptive(_)),
            sample_period: match options.input_mode {
                InputMode::SampleAndHold { period } => Some(period),
                InputMode::Continuous => None,
            },
            continuous: options.input_mode == InputMode::Continuous,
            // Rounding (3·0.1 ≠ 0.3) must not make sliver steps.
            merge: 1e-12 * (t_end - t0).max(t_end.abs()).max(t0.abs()),
            sys,
            controller,
            options,
            stepper,
            traj,
            stats: SimulationStats::default(),
            t: t0,
            t0,
            t_end,
            output_index: 1,
            sample_index: 1,
        };
        if options.renormalize_quaternions {
            normalize_quaternions(&mut run.x, &run.quaternions);
        }
        if !run.continuous {
            (run.controller)(t0, &run.x, &mut run.u);
        }
        run.record(t0, false);
        run.check_initial_derivative()
    }

    /// A derivative that is not finite at the start would only show as a
    /// collapsed first step; say what it is.
    fn check_initial_derivative(mut self) -> Result<Self, SimulationError> {
        let t0 = self.t0;
        let mut dx = vec![0.0; self.x.len()];
        let (sys, controller, u) = (&mut *self.sys, &mut self.controller, &mut self.u);
        ClosedLoop { sys, controller, u, continuous: self.continuous }.rhs(t0, &self.x, &mut dx);
        if dx.iter().any(|d| !d.is_finite()) {
            return Err(self.fail(SimulationErrorKind::Integration(IntegrationError::NonFinite { t: t0 })));
        }
        Ok(self)
    }

    /// The `k`-th point of a grid of period `dt` from `t0` (infinity without one).
    fn grid(&self, dt: Option<f64>, k: u64) -> f64 {
        let g = dt.map_or(f64::INFINITY, |dt| self.t0 + k as f64 * dt);
        if (self.t_end - g).abs() <= self.merge { self.t_end } else { g }
    }

    /// One integration step to at most the next boundary (output, sample,
    /// `t_end`), then the outputs, input samples and progress it passes.
    fn step(&mut self, progress: &mut dyn FnMut(&Progress) -> bool) -> Result<(), SimulationErrorKind> {
        let next_sample = self.grid(self.sample_period, self.sample_index);
        let mut boundary = self.t_end.min(next_sample);
        if !self.interpolating {
            boundary = boundary.min(self.grid(self.options.output_interval, self.output_index));
        }
        let h = self.integrate_to(boundary)?;
        self.stats.steps += 1;
        if self.options.renormalize_quaternions {
            let correction = normalize_quaternions(&mut self.x, &self.quaternions);
            self.stats.max_quaternion_correction = self.stats.max_quaternion_correction.max(correction);
        }
        if self.interpolating {
            self.record_inside_step()?;
        }
        let next_output = self.grid(self.options.output_interval, self.output_index);
        if self.t >= next_sample - self.merge {
            self.sample_index += 1;
            (self.controller)(self.t, &self.x, &mut self.u);
            if let Stepper::Adaptive(ark) = &mut self.stepper {
                ark.invalidate_derivative();
            }
        }
        let on_output = self.t >= next_output - self.merge;
        if on_output {
            self.output_index += 1;
        }
        if self.options.output_interval.is_none() || on_output || self.t >= self.t_end {
            self.record(self.t, false);
        }
        self.check_progress(h, progress)
    }

    /// Advances `t` and `x` by one step that ends at `boundary` or before it;
    /// returns the step taken.
    fn integrate_to(&mut self, boundary: f64) -> Result<f64, SimulationErrorKind> {
        let t = self.t;
        let (sys, controller, u) = (&mut *self.sys, &mut self.controller, &mut self.u);
        let mut rhs = ClosedLoop { sys, controller, u, continuous: self.continuous };
        let (t_new, h, natural) = match &mut self.stepper {
            Stepper::Rk4(rk4, step) => {
                // Shorten the step to land on the boundary; avoid a sliver step after it.
                let h = if t + *step * (1.0 + 1e-9) >= boundary { boundary - t } else { *step };
                let r = rk4.step(&mut rhs, t, h, &mut self.x);
                self.stats.evaluations = rk4.evaluations;
                r.map_err(SimulationErrorKind::Integration)?;
                (if t + h >= boundary { boundary } else { t + h }, h, false)
            }
            Stepper::Adaptive(ark) => {
                let r = ark.step(&mut rhs, t, &mut self.x, boundary);
                self.stats.evaluations = ark.stats.evaluations;
                self.stats.rejected_steps = ark.stats.rejected;
                let s = r.map_err(SimulationErrorKind::Integration)?;
                if s.h >= boundary - t { (boundary, s.h, false) } else { (t + s.h, s.h, true) }
            }
        };
        if natural && h < self.options.min_step {
            return Err(SimulationErrorKind::StepTooSmall { t, h, min_step: self.options.min_step });
        }
        self.t = t_new;
        Ok(h)
    }

    /// Output times strictly inside the last step, from its continuous extension.
    fn record_inside_step(&mut self) -> Result<(), SimulationErrorKind> {
        loop {
            let t_out = self.grid(self.options.output_interval, self.output_index);
            if t_out >= self.t - self.merge {
                return Ok(());
            }
            if let Stepper::Adaptive(ark) = &self.stepper {
                ark.interpolate(t_out, &mut self.x_out).map_err(SimulationErrorKind::Integration)?;
            }
            if self.options.renormalize_quaternions {
                normalize_quaternions(&mut self.x_out, &self.quaternions);
            }
            self.record(t_out, true);
            self.output_index += 1;
        }
    }

    /// Reports progress after a step of `h`; stops on cancellation or at the step limit.
    fn check_progress(&mut self, h: f64, progress: &mut dyn FnMut(&Progress) -> bool) -> Result<(), SimulationErrorKind> {
        let (t, t_end) = (self.t, self.t_end);
        let report = Progress {
            t,
            t_start: self.t0,
            t_end,
            steps: self.stats.steps,
            rejected_steps: self.stats.rejected_steps,
            h,
        };
        if !progress(&report) {
            return Err(SimulationErrorKind::Cancelled { t });
        }
        if self.stats.steps >= self.options.max_steps && t < t_end {
            return Err(SimulationErrorKind::MaxSteps { t, t_end, limit: self.options.max_steps, h });
        }
        Ok(())
    }

    /// Appends a sample at `t`: the state (`x_out` if `interpolated`, else
    /// `x`), the input, the energies and the momenta.
    fn record(&mut self, t: f64, interpolated: bool) {
        let x = if interpolated { &self.x_out } else { &self.x };
        if self.continuous {
            (self.controller)(t, x, &mut self.u_record);
        } else {
            self.u_record.copy_from_slice(&self.u);
        }
        let traj = &mut self.traj;
        traj.times.push(t);
        traj.states.extend_from_slice(x);
        traj.inputs.extend_from_slice(&self.u_record);
        let (ke, pe) = (self.sys.kinetic_energy(x), self.sys.potential_energy(x));
        traj.kinetic_energy.push(ke);
        traj.potential_energy.push(pe);
        traj.energy.push(ke + pe);
        traj.linear_momentum.push(self.sys.linear_momentum(x));
        traj.angular_momentum.push(self.sys.angular_momentum(x));
    }

    /// The error, with the samples and statistics so far.
    fn fail(mut self, kind: SimulationErrorKind) -> SimulationError {
        self.traj.stats = self.stats;
        SimulationError { kind, partial: Box::new(self.traj) }
    }
}
