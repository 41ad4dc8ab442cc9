//! The model: types, state layout, parameters; parsing and validation of
//! model files and the Rust builder produce the same validated [`Model`].
#![warn(missing_docs)]

mod builder;
mod composite;
mod diagnostics;
mod layout;
mod params;
pub(crate) mod parse;
mod pose;
mod revalidate;
pub(crate) mod spec;
mod types;
mod validate;

pub use builder::{BUILDER_FILE, ModelBuilder};
pub use composite::{MassProperties, composites, fixed_child_frame, principal_axes};
pub use diagnostics::{ErrorKind, ModelError, ModelErrors, ModelReport, Span};
pub use layout::JointSlots;
pub use params::{ParamRef, Parameter};
pub use pose::{IDENTITY3, Pose, axis_angle_matrix, quat_to_matrix};
pub use spec::{BodySpec, InitialSpec, JointSpec, LoadSpec};
#[cfg(feature = "campaign")]
pub(crate) use spec::InitialKey;
pub use types::*;
pub use validate::{LARGEST, SMALLEST, UNIT_TOLERANCE, is_identifier, is_snake_case, scaled_norm, shape_inertia, symmetric_eigenvalues};

use std::path::Path;

/// Reads and validates a model file. Errors name the file as `path` is written.
/// Only a regular file of at most [`crate::files::MODEL_FILE_LIMIT`] bytes is read.
pub fn load_file(path: impl AsRef<Path>) -> Result<Model, ModelErrors> {
    use crate::files::{MODEL_FILE_LIMIT, ReadError, read_regular_text};
    let path = path.as_ref();
    let file = path.display().to_string();
    match read_regular_text(path, MODEL_FILE_LIMIT) {
        Ok(src) => parse_str(&src, &file),
        Err(e) => {
            let (message, hint) = match &e {
                ReadError::Directory(_) => {
                    (e.to_string(), "give a model file; `eomgen check DIR/*.toml` checks every model of a directory")
                }
                ReadError::Io { source, .. } => (format!("cannot read the model file: {source}"), "model files are UTF-8 TOML"),
                _ => (e.to_string(), "model files are UTF-8 TOML"),
            };
            Err(ModelErrors::new(&file, None, vec![ModelError::new(ErrorKind::File, message).hint(hint)]))
        }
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
