//! The model: types, state layout, parameters; parsing and validation of
//! model files and the Rust builder produce the same validated [`Model`].

mod builder;
mod diagnostics;
mod layout;
mod params;
mod parse;
mod pose;
mod spec;
mod types;
mod validate;

pub use builder::{BUILDER_FILE, ModelBuilder};
pub use diagnostics::{ErrorKind, ModelError, ModelErrors, ModelReport, Span};
pub use layout::JointSlots;
pub use params::{ParamRef, Parameter};
pub use pose::{Pose, axis_angle_matrix, quat_to_matrix};
pub use spec::{BodySpec, InitialSpec, JointSpec, LoadSpec};
#[cfg(feature = "campaign")]
pub(crate) use spec::InitialKey;
pub use types::*;
pub use validate::{UNIT_TOLERANCE, is_identifier, is_snake_case, shape_inertia, symmetric_eigenvalues};

use std::path::Path;

/// Reads and validates a model file. Errors name the file as `path` is written.
pub fn load_file(path: impl AsRef<Path>) -> Result<Model, ModelErrors> {
    let path = path.as_ref();
    let file = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(src) => parse_str(&src, &file),
        Err(e) => Err(ModelErrors::new(
            &file,
            None,
            vec![
                ModelError::new(ErrorKind::Syntax, format!("cannot read the model file: {e}"))
                    .hint("model files are UTF-8 TOML"),
            ],
        )),
    }
}

/// Parses and validates a model from its TOML text; `file_name` is used in errors.
pub fn parse_str(src: &str, file_name: &str) -> Result<Model, ModelErrors> {
    let (spec, mut errors) = parse::parse_spec(src);
    if errors.iter().any(|e| e.kind == ErrorKind::Syntax) {
        return Err(ModelErrors::new(file_name, Some(src), errors));
    }
    match validate::validate(&spec, &Some(0..0)) {
        Ok(model) if errors.is_empty() => Ok(model),
        Ok(_) => Err(ModelErrors::new(file_name, Some(src), errors)),
        Err(more) => {
            errors.extend(more);
            Err(ModelErrors::new(file_name, Some(src), errors))
        }
    }
}
