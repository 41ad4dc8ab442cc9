//! `eomgen generate MODEL [-o FILE] [--functions NAMES]`: derive a model and print its Rust module.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::builder::{Error, override_symbolic, write_if_changed};
use crate::emit::EmitOptions;
use crate::model::load_file;
use crate::outputs::Selection;

/// Arguments of `eomgen generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Model file (TOML).
    #[arg(value_name = "MODEL")]
    pub model: PathBuf,
    /// Write the module to FILE (left untouched if its content is the same) instead of stdout.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Parameters that stay symbolic, replacing the model's `[parameters] symbolic`
    /// (comma separated, e.g. `bus.mass,wheel_x.spring`, or `all` as for `eomgen show`;
    /// an empty value makes all constant).
    #[arg(long, value_delimiter = ',', num_args = 0..)]
    pub symbolic: Option<Vec<String>>,
    /// Emit only these functions and those they call (comma separated, e.g.
    /// `forward_dynamics,mass_matrix`; default all). The `Dynamics` impl is
    /// emitted only when all of its methods are selected.
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub functions: Option<Vec<String>>,
}

/// Runs `eomgen generate`; the exit status is failure on any error.
pub fn run(args: &GenerateArgs) -> ExitCode {
    match generate(args) {
        Ok(text) => match &args.output {
            Some(out) => match write_if_changed(out, text.as_bytes()) {
                Ok(_) => ExitCode::SUCCESS,
                Err(e) => super::output::error(e),
            },
            None => super::output::stdout(&text),
        },
        Err(Error::Model(errors)) => super::output::model_errors(&errors),
        Err(e) => super::output::error(e),
    }
}

/// The module text of `args.model`.
fn generate(args: &GenerateArgs) -> Result<String, Error> {
    let functions = match &args.functions {
        Some(names) => Selection::from_names(names)?,
        None => Selection::all(),
    };
    let path = &args.model;
    let file = path.display().to_string();
    let mut model = load_file(path)?;
    let bytes = crate::builder::read_model_bytes(path)?;
    if let Some(paths) = &args.symbolic {
        let paths = super::show::symbolic_paths(&model, paths);
        override_symbolic(&mut model, &paths, &file)?;
    }
    let opts = EmitOptions {
        source_name: Some(path.file_name().map_or_else(|| file.clone(), |n| n.to_string_lossy().into_owned())),
        source_bytes: Some(bytes),
        functions,
        ..EmitOptions::default()
    };
    crate::builder::generate_rust_with(&model, &opts)
}
