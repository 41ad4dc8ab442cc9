//! Campaign files (docs/model-format.md, "Campaign files (Monte Carlo)"):
//! TOML text to a checked [`Campaign`], every problem of the file at once,
//! each with its line and key.

use std::ops::Range;
use std::path::{Path, PathBuf};

use eomgen_runtime::integrate::AdaptiveMethod;
use eomgen_runtime::simulate::{Integrator, SimulationOptions};
use serde::Deserialize;
use toml::Spanned;

use super::CampaignError;
use crate::model::{ErrorKind, InitialKey, Model, ModelError, ModelErrors, ParamRef, load_file};

/// Defaults of the optional integrator keys: those of `eomgen simulate`
/// (a test checks that they agree with `cli::simulate`).
pub const DEFAULT_TOL: f64 = 1e-10;
/// Default fixed step of `rk4` (s).
pub const DEFAULT_RK4_STEP: f64 = 0.01;
/// Default interval between output samples (s).
pub const DEFAULT_OUTPUT_INTERVAL: f64 = 0.1;

/// A checked campaign: the model it disperses, how many runs, how to integrate them.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// The campaign file as given.
    pub file: PathBuf,
    /// File stem of the campaign file (default output directory `out/<name>`).
    pub name: String,
    /// The model file, resolved against the campaign file's directory.
    pub model_file: PathBuf,
    /// The validated model, before dispersion.
    pub model: Model,
    /// Number of runs.
    pub runs: u64,
    /// The campaign seed; run `k` is seeded [`run_seed`](super::run_seed)`(seed, k)`.
    pub seed: u64,
    /// Integrator, duration and output interval of every run.
    pub options: SimulationOptions,
    /// The `[[dispersions]]` entries, in file order.
    pub dispersions: Vec<Dispersion>,
    /// FNV-1a of the campaign and model texts: shards of one campaign carry the same.
    pub fingerprint: u64,
}

/// One `[[dispersions]]` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Dispersion {
    /// As written in the file: the column name in `runs.csv`.
    pub path: String,
    /// What it changes.
    pub target: Target,
    /// How its values are drawn.
    pub distribution: Distribution,
}

/// What a dispersion changes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// A model parameter (`bus.mass`, `wheel_x.spring.damping`, `gravity.z`).
    Param(ParamRef),
    /// One initial coordinate: entry `at` of the joint's `q` (or `v`) slice.
    Initial {
        /// Index of the joint in the model.
        joint: usize,
        /// In `q` (else in `v`).
        in_q: bool,
        /// Index within the joint's slice.
        at: usize,
    },
    /// The quaternion at `at` of the joint's `q` slice (`attitude` only).
    Attitude {
        /// Index of the joint in the model.
        joint: usize,
        /// Index of the quaternion's first entry within the joint's `q` slice.
        at: usize,
    },
}

/// How a dispersion's values are drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// Normal distribution.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (>= 0).
        std: f64,
    },
    /// Uniform distribution on `[low, high)`.
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound (> `low`).
        high: f64,
    },
    /// A random rotation whose rotation vector (in the joint's outer frame) has
    /// three independent normal components of standard deviation `std_deg`.
    Attitude {
        /// Standard deviation of each component (degrees).
        std_deg: f64,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCampaign {
    model: Spanned<String>,
    runs: Spanned<i64>,
    seed: Spanned<i64>,
    duration: Spanned<f64>,
    method: Option<Spanned<String>>,
    tol: Option<Spanned<f64>>,
    step: Option<Spanned<f64>>,
    output_interval: Option<Spanned<f64>>,
    #[serde(default)]
    dispersions: Vec<Spanned<RawDispersion>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDispersion {
    path: Spanned<String>,
    normal: Option<Spanned<RawNormal>>,
    uniform: Option<Spanned<RawUniform>>,
    attitude: Option<Spanned<RawAttitude>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNormal {
    mean: f64,
    std: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawUniform {
    low: f64,
    high: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAttitude {
    std_deg: f64,
}

/// Problems of one campaign file, collected.
struct Problems(Vec<ModelError>);

impl Problems {
    fn add(
        &mut self,
        kind: ErrorKind,
        key: impl Into<String>,
        span: Range<usize>,
        message: impl Into<String>,
    ) -> &mut ModelError {
        self.0.push(ModelError::new(kind, message).key(key).span(&Some(span)));
        self.0.last_mut().expect("just pushed")
    }
}

/// Reads and checks a campaign file and the model it names.
pub fn load_campaign(path: impl AsRef<Path>) -> Result<Campaign, CampaignError> {
    let path = path.as_ref();
    let src = std::fs::read_to_string(path).map_err(|error| CampaignError::Io { path: path.to_owned(), error })?;
    let file = path.display().to_string();
    let fail = |errors: Vec<ModelError>| CampaignError::File(Box::new(ModelErrors::new(&file, Some(&src), errors)));
    let raw: RawCampaign = toml::from_str(&src).map_err(|e| {
        let kind = if e.message().contains("unknown field") { ErrorKind::UnknownKey } else { ErrorKind::WrongType };
        fail(vec![ModelError::new(kind, e.message().to_string()).span(&e.span())])
    })?;
    let model_file = path.parent().unwrap_or(Path::new(".")).join(raw.model.get_ref());
    let model = load_file(&model_file).map_err(|e| CampaignError::File(Box::new(e)))?;
    let mut problems = Problems(Vec::new());
    let options = integration(&raw, &mut problems);
    let runs = non_negative(&mut problems, &raw.runs, "runs", 1);
    let seed = non_negative(&mut problems, &raw.seed, "seed", 0);
    let dispersions: Vec<Dispersion> =
        raw.dispersions.iter().enumerate().filter_map(|(i, d)| dispersion(&model, i, d, &mut problems)).collect();
    for (i, d) in dispersions.iter().enumerate() {
        if dispersions[..i].iter().any(|e| e.target == d.target) {
            let at = raw.dispersions[i].get_ref().path.span();
            problems.add(
                ErrorKind::DuplicateName,
                format!("dispersions[{i}].path"),
                at,
                format!("`{}` is dispersed twice", d.path),
            );
        }
    }
    if !problems.0.is_empty() {
        return Err(fail(problems.0));
    }
    let model_text = std::fs::read(&model_file).unwrap_or_default();
    Ok(Campaign {
        file: path.to_owned(),
        name: path.file_stem().map_or_else(|| "campaign".into(), |s| s.to_string_lossy().into_owned()),
        model_file,
        model,
        runs,
        seed,
        options,
        dispersions,
        fingerprint: fnv1a(&[src.as_bytes(), &model_text]),
    })
}

fn non_negative(p: &mut Problems, value: &Spanned<i64>, key: &str, min: i64) -> u64 {
    let v = *value.get_ref();
    if v < min {
        p.add(ErrorKind::WrongType, key, value.span(), format!("`{key}` must be an integer >= {min}, got {v}"));
    }
    v.max(min) as u64
}

fn positive(p: &mut Problems, value: Option<&Spanned<f64>>, key: &str, default: f64) -> f64 {
    let Some(v) = value else { return default };
    let x = *v.get_ref();
    if !(x > 0.0 && x.is_finite()) {
        p.add(ErrorKind::NonFinite, key, v.span(), format!("`{key}` must be a positive number, got {x}"));
        return default;
    }
    x
}

/// `duration`, `method`, `tol`, `step`, `output_interval`, as in `eomgen simulate`.
fn integration(raw: &RawCampaign, p: &mut Problems) -> SimulationOptions {
    let duration = positive(p, Some(&raw.duration), "duration", 1.0);
    let output_interval = positive(p, raw.output_interval.as_ref(), "output_interval", DEFAULT_OUTPUT_INTERVAL);
    let method = match raw.method.as_ref().map(|m| (m.get_ref().as_str(), m.span())) {
        None if raw.step.is_some() => "rk4",
        None => "dop853",
        Some((m @ ("rk4" | "dopri5" | "dop853"), _)) => m,
        Some((other, span)) => {
            p.add(ErrorKind::WrongType, "method", span, format!("unknown method `{other}`")).hint =
                Some("one of rk4, dopri5, dop853".into());
            "dop853"
        }
    };
    let integrator = if method == "rk4" {
        if let Some(t) = &raw.tol {
            p.add(ErrorKind::KindMismatch, "tol", t.span(), "`tol` is for the adaptive methods; rk4 takes `step`");
        }
        Integrator::Rk4 { step: positive(p, raw.step.as_ref(), "step", DEFAULT_RK4_STEP) }
    } else {
        if let Some(s) = &raw.step {
            p.add(
                ErrorKind::KindMismatch,
                "step",
                s.span(),
                format!("`step` is for rk4; {method} adapts its step to `tol`"),
            );
        }
        let tol = positive(p, raw.tol.as_ref(), "tol", DEFAULT_TOL);
        if let Some(t) = raw.tol.as_ref().filter(|_| tol >= 1.0) {
            p.add(ErrorKind::WrongType, "tol", t.span(), format!("`tol` must be in (0, 1), got {tol}"));
        }
        let method = if method == "dopri5" { AdaptiveMethod::Dopri5 } else { AdaptiveMethod::Dop853 };
        Integrator::Adaptive { method, rtol: tol, atol: tol }
    };
    SimulationOptions::new(duration, integrator).with_output_interval(output_interval).with_interpolated_output(true)
}

/// One `[[dispersions]]` entry, or `None` after reporting its problems.
fn dispersion(model: &Model, i: usize, d: &Spanned<RawDispersion>, p: &mut Problems) -> Option<Dispersion> {
    let raw = d.get_ref();
    let key = format!("dispersions[{i}]");
    let given = [raw.normal.is_some(), raw.uniform.is_some(), raw.attitude.is_some()];
    if given.iter().filter(|g| **g).count() != 1 {
        p.add(
            ErrorKind::MissingKey,
            key.clone(),
            d.span(),
            "a dispersion needs exactly one of `normal`, `uniform`, `attitude`",
        )
        .hint = Some("e.g. normal = { mean = 500.0, std = 10.0 } or uniform = { low = 0.0, high = 1.0 }".into());
        return None;
    }
    let distribution = distribution(raw, &key, p)?;
    let path = raw.path.get_ref().trim().to_string();
    let span = raw.path.span();
    let target = match target(model, &path) {
        Ok(t) => t,
        Err(why) => {
            p.add(ErrorKind::Parameter, format!("{key}.path"), span, why);
            return None;
        }
    };
    let is_attitude = matches!(distribution, Distribution::Attitude { .. });
    match (target, is_attitude) {
        (Target::Attitude { .. }, false) => {
            p.add(
                ErrorKind::KindMismatch,
                format!("{key}.path"),
                span,
                format!("`{path}` is a quaternion: disperse it with `attitude = {{ std_deg = .. }}`"),
            )
            .hint = Some(
                "a random small rotation keeps the quaternion unit; its four numbers are never perturbed one by one"
                    .into(),
            );
            None
        }
        (Target::Param(_) | Target::Initial { .. }, true) => {
            p.add(
                ErrorKind::KindMismatch,
                format!("{key}.attitude"),
                span,
                format!("`attitude` disperses an orientation (`initial.<joint>.orientation`), not `{path}`"),
            );
            None
        }
        _ => Some(Dispersion { path, target, distribution }),
    }
}

fn distribution(raw: &RawDispersion, key: &str, p: &mut Problems) -> Option<Distribution> {
    if let Some(n) = &raw.normal {
        let RawNormal { mean, std } = *n.get_ref();
        if !(mean.is_finite() && std.is_finite() && std >= 0.0) {
            p.add(
                ErrorKind::NonFinite,
                format!("{key}.normal"),
                n.span(),
                format!("`normal` needs a finite mean and std >= 0, got mean {mean}, std {std}"),
            );
            return None;
        }
        return Some(Distribution::Normal { mean, std });
    }
    if let Some(u) = &raw.uniform {
        let RawUniform { low, high } = *u.get_ref();
        if !(low.is_finite() && high.is_finite() && low < high) {
            p.add(
                ErrorKind::NonFinite,
                format!("{key}.uniform"),
                u.span(),
                format!("`uniform` needs finite low < high, got low {low}, high {high}"),
            );
            return None;
        }
        return Some(Distribution::Uniform { low, high });
    }
    let a = raw.attitude.as_ref()?;
    let std_deg = a.get_ref().std_deg;
    if !(std_deg.is_finite() && std_deg > 0.0 && std_deg <= 90.0) {
        p.add(
            ErrorKind::NonFinite,
            format!("{key}.attitude"),
            a.span(),
            format!("`attitude.std_deg` must be in (0, 90], got {std_deg}"),
        );
        return None;
    }
    Some(Distribution::Attitude { std_deg })
}

/// The model value a path names: one scalar parameter, one initial coordinate or a quaternion.
pub fn target(model: &Model, path: &str) -> Result<Target, String> {
    if let Some(rest) = path.strip_prefix("initial.") {
        return initial_target(model, rest);
    }
    match model.expand_param_path(path).as_deref() {
        Some([one]) => Ok(Target::Param(*one)),
        Some(many) => Err(format!(
            "`{path}` names {} scalars; a dispersion takes one, e.g. `{}`",
            many.len(),
            many.first().map(|p| model.param_path(*p)).unwrap_or_default()
        )),
        None => Err(format!(
            "`{path}` names nothing in model `{}` (paths look like bus.mass, bus.inertia.xx, hinge.spring.stiffness, gravity.z, initial.base.angular_velocity[2])",
            model.name
        )),
    }
}

/// `<joint>.<key>` or `<joint>.<key>[i]`.
fn initial_target(model: &Model, rest: &str) -> Result<Target, String> {
    let (name, key_text) =
        rest.split_once('.').ok_or_else(|| format!("`initial.{rest}`: expected initial.<joint>.<key>"))?;
    let j = model
        .joint_index(name)
        .ok_or_else(|| format!("`initial.{rest}`: model `{}` has no joint `{name}`", model.name))?;
    let kind = model.joints[j].kind;
    let (key_name, index) = match key_text.split_once('[') {
        Some((k, i)) => {
            let i = i.strip_suffix(']').and_then(|i| i.trim().parse::<usize>().ok());
            (k, Some(i.ok_or_else(|| format!("`initial.{rest}`: the index must be like `[2]`"))?))
        }
        None => (key_text, None),
    };
    let allowed: Vec<&str> = InitialKey::for_kind(kind).iter().map(|k| k.as_str()).collect();
    let key = InitialKey::from_str(key_name).filter(|k| InitialKey::for_kind(kind).contains(k)).ok_or_else(|| {
        format!(
            "`{key_name}` is not an initial coordinate of {} joint `{name}` ({})",
            kind.as_str(),
            allowed.join(", ")
        )
    })?;
    let (in_q, start) = key.slot(kind).ok_or_else(|| {
        format!("`initial.{rest}`: orbit elements and LVLH attitudes are not dispersed (disperse `position` and `velocity`)")
    })?;
    if key == InitialKey::Orientation {
        return match index {
            None => Ok(Target::Attitude { joint: j, at: start }),
            Some(_) => Err(format!(
                "`initial.{rest}`: a quaternion is dispersed whole (`initial.{name}.orientation` with `attitude`)"
            )),
        };
    }
    let at = match (index, key.len()) {
        (None, 1) => 0,
        (Some(i), n) if i < n && n > 1 => i,
        (None, n) => {
            return Err(format!("`initial.{rest}` has {n} entries; name one, e.g. `initial.{name}.{key_name}[0]`"));
        }
        (Some(i), n) => return Err(format!("`initial.{rest}`: index {i} is out of range ({n} entries)")),
    };
    Ok(Target::Initial { joint: j, in_q, at: start + at })
}

/// 64-bit FNV-1a over the concatenated byte strings (a fingerprint, not security).
fn fnv1a(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        for &b in *part {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}
