//! Plots and 3-D animations of recorded trajectories (feature `cli`).
//!
//! - [`plot_trajectory`]: PNG and SVG time histories (attitude as quaternion
//!   and 3-2-1 Euler angles, body rates, joint angles and rates, energy and
//!   momentum drift), drawn with plotters and an embedded DejaVu Sans font.
//! - [`write_glb`]: an animated glTF 2.0 binary, one node per body drawn by its
//!   `shape`, with translation and rotation keyframes.
//! - [`write_viewer`]: a self-contained HTML page with a small WebGL viewer
//!   (the trajectory embedded as JSON; no network).
//!
//! Input is a [`Samples`], read from the runtime's `trajectory.csv`
//! ([`Samples::from_csv_file`]) or taken from an in-memory trajectory
//! ([`Samples::from_trajectory`]).
#![warn(missing_docs)]

use std::path::{Path, PathBuf};

mod data;
mod drawing;
mod glb;
mod mesh;
mod mesh_file;
mod plot;
mod scene;
mod viewer;
mod visual;

pub use data::Samples;
pub use glb::{GLB_FILE_NAME, glb_bytes, write_glb};
pub use drawing::{Drawing, Part, TRIANGLE_BUDGET, inertia_box};
pub use mesh::{Mesh, body_mesh};
pub use mesh_file::{RawMesh, decimate, read_mesh};
pub use plot::plot_trajectory;
pub use scene::{AnimationOptions, BodyTrack, SceneTracks, body_color};
pub use viewer::{VIEWER_FILE_NAME, viewer_html, write_viewer};
pub use visual::{Geometry, Visual, Visuals, visuals_path};

/// Why a plot or an animation could not be made.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A trajectory CSV line is malformed.
    #[error("{}line {line}: {message}", file.as_ref().map(|f| format!("{}: ", f.display())).unwrap_or_default())]
    Csv {
        /// The CSV file, when read from one.
        file: Option<PathBuf>,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The trajectory lacks columns the model needs.
    #[error(
        "{}the trajectory lacks the column(s) {} of the model (found: {})",
        file.as_ref().map(|f| format!("{}: ", f.display())).unwrap_or_default(),
        missing.join(", "),
        found.join(", ")
    )]
    MissingColumns {
        /// The CSV file, when read from one.
        file: Option<PathBuf>,
        /// Columns the model needs that the file lacks.
        missing: Vec<String>,
        /// The file's columns.
        found: Vec<String>,
    },
    /// Samples that do not fit the model (sizes, non-finite values, no samples).
    #[error("the trajectory does not fit the model: {0}")]
    Mismatch(String),
    /// plotters failed to draw a file.
    #[error("drawing {path}: {message}")]
    Plot {
        /// The image file.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
    /// The glTF document could not be built.
    #[error("building the glTF document: {0}")]
    Gltf(String),
}

impl VizError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        VizError::Io { path: path.to_owned(), source }
    }
    pub(crate) fn csv(line: usize, message: impl Into<String>) -> Self {
        VizError::Csv { file: None, line, message: message.into() }
    }
    /// Names the file a parse error came from.
    pub(crate) fn in_file(self, path: &Path) -> Self {
        match self {
            VizError::Csv { line, message, .. } => VizError::Csv { file: Some(path.to_owned()), line, message },
            VizError::MissingColumns { missing, found, .. } => {
                VizError::MissingColumns { file: Some(path.to_owned()), missing, found }
            }
            other => other,
        }
    }
}

/// Creates `dir` (and parents) if needed.
pub(crate) fn ensure_dir(dir: &Path) -> Result<(), VizError> {
    std::fs::create_dir_all(dir).map_err(|e| VizError::io(dir, e))
}
