//! `--param PATH=VALUE` of `eomgen eval` and `eomgen simulate`: each path must
//! name one scalar of the model (with "did you mean" when it does not), and
//! the model with the new values must pass the rules of a model file, with
//! the same messages.

use crate::model::{ModelErrors, Model, ParamRef};

/// `path=value` with `path` naming exactly one scalar of `model` and a finite value.
pub fn parse(model: &Model, text: &str) -> Result<(ParamRef, f64), String> {
    let (path, value) =
        text.split_once('=').ok_or_else(|| format!("--param `{text}`: expected PATH=VALUE, e.g. bus.mass=600"))?;
    let (path, value) = (path.trim(), value.trim());
    let value: f64 = value.parse().map_err(|_| format!("--param {path}: `{value}` is not a number"))?;
    if !value.is_finite() {
        return Err(format!("--param {path}: {value} is not finite"));
    }
    match model.expand_param_path(path).as_deref() {
        Some([one]) => Ok((*one, value)),
        Some(many) => Err(format!(
            "--param {path} names {} scalars; give one, e.g. {}",
            many.len(),
            many.first().map(|p| model.param_path(*p)).unwrap_or_default()
        )),
        None => {
            let (_, hint) = model.explain_bad_param_path(path);
            Err(format!("--param: unknown parameter `{path}`; {hint}"))
        }
    }
}

/// Every `--param` of `texts`, parsed.
pub fn parse_all(model: &Model, texts: &[String]) -> Result<Vec<(ParamRef, f64)>, String> {
    texts.iter().map(|t| parse(model, t)).collect()
}

/// The problems of `model` with `overrides` applied, as for a model file
/// named `file` with `--param ...` appended; `Ok` when it is still valid.
pub fn validate(model: &Model, file: &str, overrides: &[(ParamRef, f64)]) -> Result<(), ModelErrors> {
    if overrides.is_empty() {
        return Ok(());
    }
    model.with_param_values(overrides).map(|_| ()).map_err(|errors| {
        let set: Vec<String> =
            overrides.iter().map(|&(p, x)| format!("--param {}={}", model.param_path(p), crate::text::number(x))).collect();
        ModelErrors::new(&format!("{file} with {}", set.join(" ")), None, errors)
    })
}
