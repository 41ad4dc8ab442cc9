//! `eomgen animate TRAJECTORY --model MODEL [-o DIR]`: an animated glTF binary
//! (`animation.glb`) and a self-contained WebGL viewer (`viewer.html`) of a
//! recorded trajectory (see [`crate::viz::write_glb`], [`crate::viz::write_viewer`]).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::plot::{load_inputs, output_dir};
use crate::viz::{self, AnimationOptions};

/// Arguments of `eomgen animate`.
#[derive(Debug, Args)]
pub struct AnimateArgs {
    /// Trajectory CSV written by `eomgen simulate` or the runtime (`trajectory.csv`).
    #[arg(value_name = "TRAJECTORY")]
    pub trajectory: PathBuf,
    /// The model file the trajectory belongs to (names the columns and the bodies).
    #[arg(long, short = 'm', value_name = "MODEL")]
    pub model: PathBuf,
    /// Output directory (created if needed); default: the trajectory's directory.
    #[arg(long, short = 'o', value_name = "DIR")]
    pub output: Option<PathBuf>,
    /// Keep at most this many keyframes (evenly spaced samples, first and last included;
    /// the library default, `AnimationOptions::default()`).
    #[arg(long, value_name = "N", default_value_t = 2000,
          value_parser = clap::value_parser!(u32).range(2..))]
    pub max_frames: u32,
}

/// Runs `eomgen animate`; the exit status is failure on any error.
pub fn run(args: &AnimateArgs) -> ExitCode {
    let Some((model, samples)) = load_inputs(&args.model, &args.trajectory) else {
        return ExitCode::FAILURE;
    };
    let dir = output_dir(args.output.as_deref(), &args.trajectory);
    if let Err(e) = super::output_dir(&dir) {
        return super::output::error(e);
    }
    let options = match AnimationOptions::for_model_file(&model, &args.model) {
        Ok((options, notes)) => {
            for note in notes {
                eprintln!("note: {note}");
            }
            AnimationOptions { max_frames: args.max_frames as usize, ..options }
        }
        Err(e) => return super::output::error(e),
    };
    let written = viz::write_glb(&model, &samples, &dir, &options)
        .and_then(|glb| Ok([glb, viz::write_viewer(&model, &samples, &dir, &options)?]));
    match written {
        Ok(files) => super::output::stdout(&files.iter().map(|f| format!("{}\n", f.display())).collect::<String>()),
        Err(e) => super::output::error(e),
    }
}
