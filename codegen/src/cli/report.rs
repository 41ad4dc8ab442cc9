//! `eomgen report MODEL -o DIR [--symbolic PATHS|all]`: write `DIR/index.html`,
//! a self-contained page with the topology, parameters, state layout,
//! operation counts and the equations in MathML.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::builder::override_symbolic;
use crate::model::load_file;

/// Arguments of `eomgen report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Model file (TOML).
    #[arg(value_name = "MODEL")]
    pub model: PathBuf,
    /// Output directory (created if missing); the page is DIR/index.html.
    #[arg(short, long, value_name = "DIR")]
    pub output: PathBuf,
    /// Parameters that stay symbols, replacing the model's `[parameters] symbolic`
    /// (comma separated paths, or `all`; as `eomgen show --symbolic`).
    #[arg(long, value_delimiter = ',', num_args = 0..)]
    pub symbolic: Option<Vec<String>>,
}

/// Runs `eomgen report`; the exit status is failure on any error.
pub fn run(args: &ReportArgs) -> ExitCode {
    let mut model = match load_file(&args.model) {
        Ok(m) => m,
        Err(errors) => return super::output::model_errors(&errors),
    };
    if let Some(paths) = &args.symbolic {
        let paths = super::show::symbolic_paths(&model, paths);
        if let Err(errors) = override_symbolic(&mut model, &paths, &args.model.display().to_string()) {
            return super::output::model_errors(&errors);
        }
    }
    if let Err(e) = super::output_dir(&args.output) {
        return super::output::error(e);
    }
    let mut derived = crate::derive::derive(&model);
    let page = crate::report::html::report(&mut derived);
    let file = args.output.join("index.html");
    match std::fs::write(&file, page) {
        Ok(()) => super::output::stdout(&format!("wrote {}\n", file.display())),
        Err(e) => super::output::error(format!("cannot write {}: {e}", file.display())),
    }
}
