//! Generating model code from a `build.rs`, in the style of `prost-build`.
//!
//! ```no_run
//! // build.rs
//! fn main() -> Result<(), eomgen::Error> {
//!     eomgen::Builder::new()
//!         .model("models/satellite.toml")
//!         .generate()?;
//!     Ok(())
//! }
//! ```
//! and in the crate:
//! ```ignore
//! pub mod satellite {
//!     include!(concat!(env!("OUT_DIR"), "/satellite.rs"));
//! }
//! ```
//! Works with `eomgen = { ..., default-features = false }` (no CLI dependencies).
#![warn(missing_docs)]

use std::path::{Path, PathBuf};

use crate::emit::{EmitError, EmitOptions};
use crate::model::{ErrorKind, Model, ModelError, ModelErrors};
use crate::outputs::{Selection, SelectionError};

/// Everything that can go wrong generating code.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The model file is invalid; displays exactly as `eomgen check` reports it.
    #[error("{0}")]
    Model(#[from] ModelErrors),
    /// The emitter rejected a derived expression (a generator bug or a non-finite constant).
    #[error("{model}: {source}")]
    Emit {
        /// The model's name.
        model: String,
        /// What the emitter rejected.
        #[source]
        source: EmitError,
    },
    /// A model file could not be read or an output file not written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// Neither `out_dir` nor the `OUT_DIR` environment variable (set by cargo for build scripts).
    #[error("no output directory: call `out_dir(..)` or run from a build script (OUT_DIR)")]
    NoOutDir,
    /// [`Builder::functions`] named a function that does not exist (or none).
    #[error("{0}")]
    Functions(#[from] SelectionError),
    /// Two models of one build have the same `name` (they would write one file).
    #[error("models {first} and {second} are both named `{name}`")]
    DuplicateModel {
        /// The shared model name.
        name: String,
        /// The first file with that name.
        first: String,
        /// The second file with that name.
        second: String,
    },
}

/// Derive and emit a model as a Rust module (see [`crate::emit::rust`]).
pub fn generate_rust(model: &Model) -> Result<String, Error> {
    generate_rust_with(model, &EmitOptions::default())
}

pub(crate) fn generate_rust_with(model: &Model, opts: &EmitOptions) -> Result<String, Error> {
    let derive_opts = crate::derive::DeriveOptions { derivatives: opts.functions.needs_derivatives(), ..Default::default() };
    let derived = crate::derive::derive_with(model, &derive_opts);
    crate::emit::rust::emit(&derived, opts)
        .map_err(|source| Error::Emit { model: model.name.clone(), source })
}

/// Replace the `[parameters] symbolic` list of `model`; every path must name
/// something in it. `file` names the model in errors.
pub fn override_symbolic(model: &mut Model, paths: &[String], file: &str) -> Result<(), ModelErrors> {
    let unknown: Vec<ModelError> = paths
        .iter()
        .filter(|p| model.expand_param_path(p).is_none())
        .map(|p| {
            ModelError::new(ErrorKind::Parameter, format!("symbolic parameter `{p}` names nothing in this model"))
                .hint("paths look like `bus.mass`, `bus.inertia`, `hinge.spring.stiffness`, `gravity`")
        })
        .collect();
    if !unknown.is_empty() {
        return Err(ModelErrors::new(file, None, unknown));
    }
    model.symbolic = paths.to_vec();
    Ok(())
}

/// Configures and runs code generation for a set of model files.
#[derive(Debug, Clone, Default)]
pub struct Builder {
    models: Vec<PathBuf>,
    symbolic: Option<Vec<String>>,
    out_dir: Option<PathBuf>,
    quiet: bool,
    no_std: bool,
    max_statements_per_fn: Option<usize>,
    functions: Option<Vec<String>>,
}

impl Builder {
    /// A builder without models, writing to `OUT_DIR`.
    pub fn new() -> Self {
        Builder::default()
    }

    /// Add one model file.
    pub fn model(mut self, path: impl AsRef<Path>) -> Self {
        self.models.push(path.as_ref().to_path_buf());
        self
    }

    /// Add several model files.
    pub fn models<P: AsRef<Path>>(mut self, paths: impl IntoIterator<Item = P>) -> Self {
        self.models.extend(paths.into_iter().map(|p| p.as_ref().to_path_buf()));
        self
    }

    /// Parameters that stay symbolic, replacing each model's `[parameters]
    /// symbolic` list (`[]` makes every parameter a constant). Every path must
    /// name something in every model of this builder.
    pub fn symbolic<S: Into<String>>(mut self, paths: impl IntoIterator<Item = S>) -> Self {
        self.symbolic = Some(paths.into_iter().map(Into::into).collect());
        self
    }

    /// Where the `<model name>.rs` files go (default: the `OUT_DIR` environment variable).
    pub fn out_dir(mut self, dir: impl AsRef<Path>) -> Self {
        self.out_dir = Some(dir.as_ref().to_path_buf());
        self
    }

    /// Generate code for a `#![no_std]` crate: `sqrt` and `powi` through
    /// `eomgen_runtime::libm` instead of the std-only `f64` methods (see
    /// [`EmitOptions::no_std`]).
    pub fn no_std(mut self, no_std: bool) -> Self {
        self.no_std = no_std;
        self
    }

    /// Split generated functions into helpers of at most `n` statements
    /// (default [`EmitOptions::default`]'s; smaller keeps rustc's work per function down).
    pub fn max_statements_per_fn(mut self, n: usize) -> Self {
        self.max_statements_per_fn = Some(n);
        self
    }

    /// Emit only these functions (by name, e.g. `["forward_dynamics",
    /// "mass_matrix"]` for flight code) and those they call; default: all of
    /// them ([`crate::outputs::Function`] lists the names). The module
    /// implements `eomgen_runtime::Dynamics` only when every method of the
    /// trait is selected; otherwise the selected trait methods are inherent
    /// `pub fn`s with the same signatures. An unknown name is an error of
    /// [`Builder::generate`] that lists the valid ones.
    pub fn functions<S: Into<String>>(mut self, names: impl IntoIterator<Item = S>) -> Self {
        self.functions = Some(names.into_iter().map(Into::into).collect());
        self
    }

    /// Do not print `cargo:rerun-if-changed` lines (for use outside build scripts).
    pub fn quiet(mut self, quiet: bool) -> Self {
        self.quiet = quiet;
        self
    }

    /// Load, derive and emit every model; returns the files of the modules,
    /// in model order. A file whose content is unchanged is not rewritten,
    /// so cargo does not rebuild its dependents.
    pub fn generate(&self) -> Result<Vec<PathBuf>, Error> {
        let functions = match &self.functions {
            Some(names) => Selection::from_names(names)?,
            None => Selection::all(),
        };
        let out_dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR").map(PathBuf::from).ok_or(Error::NoOutDir)?,
        };
        if !self.quiet {
            for path in &self.models {
                println!("cargo:rerun-if-changed={}", path.display());
            }
        }
        std::fs::create_dir_all(&out_dir).map_err(|source| Error::Io { path: out_dir.clone(), source })?;
        let mut written: Vec<(String, PathBuf)> = Vec::new();
        for path in &self.models {
            let file = path.display().to_string();
            let mut model = crate::model::load_file(path)?;
            let bytes = read_model_bytes(path)?;
            if let Some(paths) = &self.symbolic {
                override_symbolic(&mut model, paths, &file)?;
            }
            if let Some((_, first)) = written.iter().find(|(n, _)| *n == model.name) {
                return Err(Error::DuplicateModel {
                    name: model.name.clone(),
                    first: first.display().to_string(),
                    second: file,
                });
            }
            let opts = EmitOptions {
                source_name: Some(
                    path.file_name().map_or_else(|| file.clone(), |n| n.to_string_lossy().into_owned()),
                ),
                source_bytes: Some(bytes),
                no_std: self.no_std,
                max_statements_per_fn: self
                    .max_statements_per_fn
                    .unwrap_or(EmitOptions::default().max_statements_per_fn),
                functions: functions.clone(),
            };
            let text = generate_rust_with(&model, &opts)?;
            let target = out_dir.join(format!("{}.rs", model.name));
            write_if_changed(&target, text.as_bytes())?;
            written.push((model.name.clone(), path.clone()));
        }
        Ok(written.into_iter().map(|(name, _)| out_dir.join(format!("{name}.rs"))).collect())
    }
}

/// The bytes of a model file that [`crate::model::load_file`] accepted (for the header's hash).
pub(crate) fn read_model_bytes(path: &Path) -> Result<Vec<u8>, Error> {
    crate::files::read_regular(path, crate::files::MODEL_FILE_LIMIT)
        .map_err(|e| Error::Io { path: path.to_path_buf(), source: std::io::Error::other(e.to_string()) })
}

/// Write `bytes` to `path` unless it already holds exactly them. Only a
/// regular file of the same length is read for the comparison (never a pipe
/// or device such as `/dev/stdout`, which may be this process's own output).
pub fn write_if_changed(path: &Path, bytes: &[u8]) -> Result<bool, Error> {
    let same_length = std::fs::metadata(path).is_ok_and(|m| m.is_file() && m.len() == bytes.len() as u64);
    if same_length && crate::files::read_regular(path, bytes.len() as u64).is_ok_and(|old| old == bytes) {
        return Ok(false);
    }
    let io = |source| Error::Io { path: path.to_path_buf(), source };
    if std::fs::metadata(path).is_ok_and(|m| m.is_dir()) {
        let source = std::io::Error::new(std::io::ErrorKind::IsADirectory, "it is a directory, not a file");
        return Err(io(source));
    }
    std::fs::write(path, bytes).map_err(io)?;
    Ok(true)
}
