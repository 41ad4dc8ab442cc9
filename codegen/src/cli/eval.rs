//! `eomgen eval MODEL [--q ..] [--v ..] [--u ..] [--param NAME=VALUE ..]`:
//! evaluate the derived equations at one state, interpreted (no compile
//! step), and print them as JSON.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::interp::Interpreted;
use crate::model::{Model, ModelErrors, ParamRef, load_file};

/// Arguments of `eomgen eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Model file (TOML).
    #[arg(value_name = "MODEL")]
    pub model: PathBuf,
    /// Position coordinates, comma separated (nq values; default: the model's `[initial]` state).
    #[arg(long, value_name = "Q,..", allow_hyphen_values = true)]
    pub q: Option<String>,
    /// Velocity coordinates, comma separated (nv values; default: `[initial]`).
    #[arg(long, value_name = "V,..", allow_hyphen_values = true)]
    pub v: Option<String>,
    /// Inputs, comma separated (nu values; default: zero).
    #[arg(long, value_name = "U,..", allow_hyphen_values = true)]
    pub u: Option<String>,
    /// Override a parameter, e.g. `--param bus.mass=600` (repeatable; any scalar
    /// parameter path, not only the model's symbolic ones).
    #[arg(long = "param", value_name = "PATH=VALUE", allow_hyphen_values = true)]
    pub params: Vec<String>,
    /// Also print `A` and `B` of `xdot = f(x, u)` at this state, on the tangent
    /// state `[dq~, v]` (quaternions as 3-parameter attitude errors; see
    /// docs/model-format.md, "Linearization").
    #[arg(long)]
    pub linearize: bool,
    /// One-line JSON instead of pretty-printed.
    #[arg(long)]
    pub compact: bool,
}

/// Runs `eomgen eval`; the exit status is failure on any error.
pub fn run(args: &EvalArgs) -> ExitCode {
    let model = match load_file(&args.model) {
        Ok(m) => m,
        Err(errors) => return super::output::model_errors(&errors),
    };
    match evaluate(&model, args) {
        Ok(json) => super::output::stdout(&format!("{json}\n")),
        Err(EvalError::Model(errors)) => super::output::model_errors(&errors),
        Err(EvalError::Usage(message)) => super::output::error(message),
    }
}

/// Parse `a,b,c` into exactly `expected` finite numbers.
pub fn parse_values(what: &str, text: &str, expected: usize, names: &[String]) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = if text.trim().is_empty() { Vec::new() } else { text.split(',').collect() };
    let mut values = Vec::with_capacity(parts.len());
    for (i, p) in parts.iter().enumerate() {
        let x: f64 = p.trim().parse().map_err(|_| format!("--{what}: `{}` (entry {i}) is not a number", p.trim()))?;
        if !x.is_finite() {
            return Err(format!("--{what}: entry {i} is {x}; values must be finite"));
        }
        values.push(x);
    }
    if values.len() != expected {
        let list = if names.is_empty() { String::new() } else { format!(" ({})", names.join(", ")) };
        return Err(format!("--{what} has {} values, the model needs {expected}{list}", values.len()));
    }
    Ok(values)
}

/// Why `eomgen eval` failed.
#[derive(Debug)]
pub enum EvalError {
    /// The model with the `--param` values breaks a rule of the model format.
    Model(Box<ModelErrors>),
    /// Bad arguments, or a result that is not finite (with its cause).
    Usage(String),
}

impl From<String> for EvalError {
    fn from(message: String) -> Self {
        EvalError::Usage(message)
    }
}

/// The JSON report of `eomgen eval`.
pub fn evaluate(model: &Model, args: &EvalArgs) -> Result<String, EvalError> {
    let overrides: Vec<(ParamRef, f64)> = super::params::parse_all(model, &args.params)?;
    super::params::validate(model, &args.model.display().to_string(), &overrides)
        .map_err(|e| EvalError::Model(Box::new(e)))?;
    // Overridden parameters become symbols, so one derivation serves any value.
    let mut model = model.clone();
    for (p, _) in &overrides {
        model.symbolic.push(model.param_path(*p));
    }
    let derived = crate::derive::derive(&model);
    let mut interp = Interpreted::from_derived(&derived);
    for (p, value) in &overrides {
        let path = model.param_path(*p);
        interp.set_param(&path, *value).map_err(|e| e.to_string())?;
    }

    let (q0, v0) = model.initial_state();
    let q = match &args.q {
        Some(t) => parse_values("q", t, model.nq(), &model.q_names())?,
        None => q0,
    };
    let v = match &args.v {
        Some(t) => parse_values("v", t, model.nv(), &model.v_names())?,
        None => v0,
    };
    let u = match &args.u {
        Some(t) => parse_values("u", t, model.nu(), &model.u_names())?,
        None => vec![0.0; model.nu()],
    };
    for &k in interp.quaternions() {
        let n = crate::model::scaled_norm(&q[k..k + 4]);
        if (n - 1.0).abs() > 1e-9 {
            super::output::stderr(&format!(
                "warning: the quaternion at q[{k}..{}] has norm {}; the equations assume unit quaternions\n",
                k + 4,
                crate::number_format::human(n)
            ));
        }
    }
    let evaluation = interp.evaluate(&q, &v, &u).map_err(|e| e.to_string())?;
    let valued = model.with_param_values(&overrides).unwrap_or_else(|_| model.clone());
    if let Some(problem) = super::nonfinite::problem(&valued, &evaluation, &q, &v, &u) {
        return Err(EvalError::Usage(problem));
    }
    let mut value = serde_json::to_value(&evaluation).map_err(|e| format!("cannot serialise the result: {e}"))?;
    if args.linearize {
        let lin = linearize(derived, &interp, &q, &v, &u);
        let flat = lin.a.iter().chain(&lin.b).flatten();
        if flat.clone().any(|x| !x.is_finite()) {
            return Err(EvalError::Usage("the linearization A, B is not finite at this state (a derivative overflows)".into()));
        }
        value["A"] = serde_json::json!(lin.a);
        value["B"] = serde_json::json!(lin.b);
    }
    let json = if args.compact { serde_json::to_string(&value) } else { serde_json::to_string_pretty(&value) };
    Ok(json.map_err(|e| format!("cannot serialise the result: {e}"))?)
}

/// `A`, `B` in the tangent form from symbolic derivatives of the forward
/// dynamics route the generated code uses.
fn linearize(
    mut derived: crate::derive::Derived,
    interp: &Interpreted,
    q: &[f64],
    v: &[f64],
    u: &[f64],
) -> crate::derive::linearize::TangentLinearization {
    use crate::derive::linearize::{Jacobians, tangent_form};
    let (nq, nv, nu) = (derived.model.nq(), derived.model.nv(), derived.model.nu());
    let vdot = crate::outputs::Outputs::new(&derived).exprs(crate::outputs::Function::ForwardDynamics);
    let jac = Jacobians::new(&mut derived.ctx, &vdot, nq, nv, nu);
    let values = crate::symbolic::Tape::new(&derived.ctx, &jac.flat()).eval(&crate::symbolic::Env {
        q,
        v,
        u,
        p: interp.param_values(),
        ..Default::default()
    });
    tangent_form(&derived.model, q, v, &values)
}
