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
    let derived = crate::derive::derive(model);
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

    /// Generate code for a `#![no_std]` crate: math through `eomgen_runtime::libm`
    /// instead of the std-only `f64` methods (see [`EmitOptions::no_std`]).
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

    /// Do not print `cargo:rerun-if-changed` lines (for use outside build scripts).
    pub fn quiet(mut self, quiet: bool) -> Self {
        self.quiet = quiet;
        self
    }

    /// Load, derive and emit every model; returns the files of the modules,
    /// in model order. A file whose content is unchanged is not rewritten,
    /// so cargo does not rebuild its dependents.
    pub fn generate(&self) -> Result<Vec<PathBuf>, Error> {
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
            let bytes = std::fs::read(path).map_err(|source| Error::Io { path: path.clone(), source })?;
            let mut model = crate::model::load_file(path)?;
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
            };
            let text = generate_rust_with(&model, &opts)?;
            let target = out_dir.join(format!("{}.rs", model.name));
            write_if_changed(&target, text.as_bytes())?;
            written.push((model.name.clone(), path.clone()));
        }
        Ok(written.into_iter().map(|(name, _)| out_dir.join(format!("{name}.rs"))).collect())
    }
}

/// Write `bytes` to `path` unless it already holds exactly them.
pub fn write_if_changed(path: &Path, bytes: &[u8]) -> Result<bool, Error> {
    if std::fs::read(path).is_ok_and(|old| old == bytes) {
        return Ok(false);
    }
    std::fs::write(path, bytes).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    Ok(true)
}
