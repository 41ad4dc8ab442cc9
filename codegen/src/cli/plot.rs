//! `eomgen plot TRAJECTORY --model MODEL [-o DIR]`: PNG and SVG time histories
//! of a recorded trajectory (see [`crate::viz::plot_trajectory`]).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;

use crate::files::{CSV_FILE_LIMIT, read_regular_text};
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
    if let Err(e) = super::output_dir(&dir) {
        return super::output::error(e);
    }
    match viz::plot_trajectory(&model, &samples, &dir) {
        Ok(files) => super::output::stdout(&files.iter().map(|f| format!("{}\n", f.display())).collect::<String>()),
        Err(e) => super::output::error(e),
    }
}

/// Loads the model and the trajectory (a regular file of at most
/// [`CSV_FILE_LIMIT`] bytes, every state finite); reports problems on stderr.
pub(crate) fn load_inputs(model_path: &Path, trajectory: &Path) -> Option<(Model, Samples)> {
    let model = match load_file(model_path) {
        Ok(m) => m,
        Err(errors) => {
            super::output::model_errors(&errors);
            return None;
        }
    };
    let samples = read_regular_text(trajectory, CSV_FILE_LIMIT)
        .map_err(|e| e.to_string())
        .and_then(|text| Samples::from_csv_str(&model, &text).map_err(|e| e.in_file(trajectory).to_string()))
        .and_then(|samples| finite_states(&model, samples).map_err(|e| format!("{}: {e}", trajectory.display())));
    match samples {
        Ok(samples) => Some((model, samples)),
        Err(e) => {
            super::output::error(e);
            None
        }
    }
}

/// Refuses a trajectory with a NaN or infinite coordinate or rate: plots and
/// animations of it would silently drop the samples.
fn finite_states(model: &Model, samples: Samples) -> Result<Samples, String> {
    let names = [model.q_names(), model.v_names()];
    let rows = [Some(&samples.q), samples.v.as_ref()];
    for (rows, names) in rows.iter().zip(&names) {
        let Some(rows) = rows else { continue };
        for (i, row) in rows.iter().enumerate() {
            if let Some(k) = row.iter().position(|x| !x.is_finite()) {
                return Err(format!(
                    "`{}` at t = {} (sample {}) is {}, not finite; plots and animations need finite states",
                    names[k],
                    samples.times[i],
                    i + 1,
                    row[k]
                ));
            }
        }
    }
    Ok(samples)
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
