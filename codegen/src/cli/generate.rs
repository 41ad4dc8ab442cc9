//! `eomgen generate MODEL [-o FILE]`: derive a model and print its Rust module.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::builder::{Error, override_symbolic, write_if_changed};
use crate::emit::EmitOptions;
use crate::model::load_file;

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
    /// (comma separated, e.g. `bus.mass,wheel_x.spring`; an empty value makes all constant).
    #[arg(long, value_delimiter = ',', num_args = 0..)]
    pub symbolic: Option<Vec<String>>,
}

/// Runs `eomgen generate`; the exit status is failure on any error.
pub fn run(args: &GenerateArgs) -> ExitCode {
    match generate(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Error::Model(errors)) => {
            eprint!("{}", super::render_diagnostic(&errors.report()));
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn generate(args: &GenerateArgs) -> Result<(), Error> {
    let path = &args.model;
    let file = path.display().to_string();
    let bytes = std::fs::read(path).ok();
    let mut model = load_file(path)?;
    if let Some(paths) = &args.symbolic {
        let paths: Vec<String> = paths.iter().filter(|p| !p.trim().is_empty()).map(|p| p.trim().to_string()).collect();
        override_symbolic(&mut model, &paths, &file)?;
    }
    let opts = EmitOptions {
        source_name: Some(path.file_name().map_or_else(|| file.clone(), |n| n.to_string_lossy().into_owned())),
        source_bytes: bytes,
        ..EmitOptions::default()
    };
    let text = crate::builder::generate_rust_with(&model, &opts)?;
    match &args.output {
        Some(out) => {
            write_if_changed(out, text.as_bytes())?;
        }
        None => {
            let mut stdout = std::io::stdout().lock();
            // A closed pipe (`eomgen generate m.toml | head`) is not an error worth a panic.
            let _ = stdout.write_all(text.as_bytes());
        }
    }
    Ok(())
}
