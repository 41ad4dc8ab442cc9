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
        Err(errors) => {
            eprint!("{}", super::render_diagnostic(&errors.report()));
            return ExitCode::FAILURE;
        }
    };
    if let Some(paths) = &args.symbolic {
        let paths: Vec<String> = paths.iter().map(|p| p.trim().to_owned()).filter(|p| !p.is_empty()).collect();
        let paths = if paths.iter().any(|p| p == "all") { super::show::all_parameter_paths(&model) } else { paths.clone() };
        if let Err(errors) = override_symbolic(&mut model, &paths, &args.model.display().to_string()) {
            eprint!("{}", super::render_diagnostic(&errors.report()));
            return ExitCode::FAILURE;
        }
    }
    let mut derived = crate::derive::derive(&model);
    let page = crate::report::html::report(&mut derived);
    let file = args.output.join("index.html");
    let written = std::fs::create_dir_all(&args.output).and_then(|()| std::fs::write(&file, page));
    match written {
        Ok(()) => {
            println!("wrote {}", file.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: cannot write {}: {e}", file.display());
            ExitCode::FAILURE
        }
    }
}
