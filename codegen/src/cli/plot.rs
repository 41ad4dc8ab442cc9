//! `eomgen plot TRAJECTORY --model MODEL [-o DIR]`: PNG and SVG time histories
//! of a recorded trajectory (see [`crate::viz::plot_trajectory`]).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;

use crate::model::{Model, load_file};
use crate::viz::{self, Samples};

/// Arguments of `eomgen plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Trajectory CSV written by `eomgen simulate` or the runtime (`trajectory.csv`).
    #[arg(value_name = "TRAJECTORY")]
    pub trajectory: PathBuf,
    /// The model file the trajectory belongs to (names the columns and the bodies).
    #[arg(long, short = 'm', value_name = "MODEL")]
    pub model: PathBuf,
    /// Output directory (created if needed); default: the trajectory's directory.
    #[arg(long, short = 'o', value_name = "DIR")]
    pub output: Option<PathBuf>,
}

/// Runs `eomgen plot`; the exit status is failure on any error.
pub fn run(args: &PlotArgs) -> ExitCode {
    let Some((model, samples)) = load_inputs(&args.model, &args.trajectory) else {
        return ExitCode::FAILURE;
    };
    let dir = output_dir(args.output.as_deref(), &args.trajectory);
    match viz::plot_trajectory(&model, &samples, &dir) {
        Ok(files) => {
            for f in files {
                println!("{}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Loads the model and the trajectory; reports problems on stderr.
pub(crate) fn load_inputs(model_path: &Path, trajectory: &Path) -> Option<(Model, Samples)> {
    let model = match load_file(model_path) {
        Ok(m) => m,
        Err(errors) => {
            eprint!("{}", super::render_diagnostic(&errors.report()));
            return None;
        }
    };
    match Samples::from_csv_file(&model, trajectory) {
        Ok(samples) => Some((model, samples)),
        Err(e) => {
            eprintln!("error: {e}");
            None
        }
    }
}

/// `--output`, or the directory holding the trajectory file.
pub(crate) fn output_dir(output: Option<&Path>, trajectory: &Path) -> PathBuf {
    match output {
        Some(dir) => dir.to_owned(),
        None => match trajectory.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        },
    }
}
