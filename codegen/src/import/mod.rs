//! Importers from other robot descriptions into model files (feature `cli`).
//!
//! - [`urdf`]: a URDF robot (links, joints, inertials, primitive geometry) to a
//!   model file, optionally mounted on a body of an existing model.
//! - [`toml_out`]: writes a [`crate::model::Model`] as model-file TOML.
#![warn(missing_docs)]

mod convert;
pub mod toml_out;
pub mod urdf;
pub mod visuals;
mod xml_scan;

pub use urdf::{ImportError, Imported, MimicMode, Mount, UrdfOptions, import_urdf_file, import_urdf_str};
