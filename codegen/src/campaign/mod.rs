//! Monte Carlo campaigns (feature `campaign`): many runs of one model with
//! dispersed parameters and initial states, on all cores, each run
//! reproducible from (campaign seed, run index) alone.
//!
//! - [`load_campaign`] reads a campaign file (docs/model-format.md, "Campaign files");
//! - [`prepare`] draws a run's dispersions and validates its model;
//! - [`run_with`] runs any [`eomgen_runtime::System`] per run (compiled code
//!   through `DynamicsSystem`, or the interpreter: [`InterpretedCampaign`]),
//!   with a controller per run;
//! - [`Table`] is `runs.csv`; [`write_part`] / [`merge`] shard it;
//! - [`write_outputs`] writes `runs.csv`, `failures.csv`, `summary.json`,
//!   `runs.parquet` (feature `parquet`) and the plots (feature `cli`).
//!
//! ```no_run
//! use eomgen::campaign::{InterpretedCampaign, RunOptions, Table, load_campaign};
//! let campaign = load_campaign("campaign.toml")?;
//! let runner = InterpretedCampaign::new(&campaign);
//! let results = runner.run(&campaign, 0..campaign.runs, &RunOptions::default(), &|_done| {})?;
//! print!("{}", Table::new(&campaign, &results).csv());
//! # Ok::<(), eomgen::campaign::CampaignError>(())
//! ```

mod disperse;
mod file;
#[cfg(feature = "parquet")]
mod parquet;
#[cfg(feature = "cli")]
mod plots;
mod run;
mod slurm;
mod summary;
mod table;

use std::path::{Path, PathBuf};

pub use disperse::{Draw, RunInput, dispersed_model, draw, prepare, run_seed};
pub use file::{
    Campaign, DEFAULT_OUTPUT_INTERVAL, DEFAULT_RK4_STEP, DEFAULT_TOL, Dispersion, Distribution, Target, load_campaign,
    target,
};
pub use run::{InterpretedCampaign, RunOptions, RunResult, RunSetup, final_columns, final_row, run_with};
pub use slurm::{SlurmFiles, write_slurm};
pub(crate) use summary::{summarize, summary_json};
pub use table::{Failure, Row, Table, merge, parse_shard, shard_range, write_part};
pub(crate) use table::failures_csv;

use crate::model::ModelErrors;

/// Why a campaign could not run (a failed run is not one: see [`RunResult`]).
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// The campaign file or its model file is invalid.
    #[error("{0}")]
    File(Box<ModelErrors>),
    /// Reading or writing a file failed.
    #[error("{path}: {error}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The error of the operating system.
        error: std::io::Error,
    },
    /// Unusable arguments or setup (no campaign file, `--jobs 0`, a bad
    /// `--shard`, worker threads that cannot start).
    #[error("{0}")]
    Usage(String),
    /// Shards that cannot be merged (missing, duplicate, of another campaign).
    #[error("merge: {0}")]
    Merge(String),
    /// An output (Parquet file, plot) could not be made.
    #[error("{0}")]
    Output(String),
}

/// Writes the campaign's results into `dir`: `runs.csv`, `failures.csv`,
/// `summary.json`, `runs.parquet` (feature `parquet`), and with `plots`
/// (feature `cli`) `histograms.png` and `scatter_<dispersion>.png`. A local
/// run and a merge of shards both come through here. Returns the files written.
pub fn write_outputs(dir: &Path, table: &Table, plots: bool) -> Result<Vec<PathBuf>, CampaignError> {
    std::fs::create_dir_all(dir).map_err(|error| CampaignError::Io { path: dir.to_owned(), error })?;
    let mut written = Vec::new();
    let mut write = |name: &str, text: String| {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|error| CampaignError::Io { path: path.clone(), error })?;
        written.push(path);
        Ok::<(), CampaignError>(())
    };
    write("runs.csv", table.csv())?;
    write("failures.csv", failures_csv(&table.failures))?;
    write("summary.json", summary_json(&summarize(table)))?;
    #[cfg(feature = "parquet")]
    written.push(parquet::write_parquet(&dir.join("runs.parquet"), table)?);
    #[cfg(feature = "cli")]
    if plots {
        written.extend(plots::plot_table(dir, table)?);
    }
    #[cfg(not(feature = "cli"))]
    let _ = plots;
    Ok(written)
}

/// Writes the kept trajectories as `dir/trajectories/run-<k>.csv`.
pub fn write_trajectories(dir: &Path, results: &[RunResult]) -> Result<Vec<PathBuf>, CampaignError> {
    let kept: Vec<&RunResult> = results.iter().filter(|r| r.trajectory.is_some()).collect();
    if kept.is_empty() {
        return Ok(Vec::new());
    }
    let sub = dir.join("trajectories");
    std::fs::create_dir_all(&sub).map_err(|error| CampaignError::Io { path: sub.clone(), error })?;
    let mut written = Vec::new();
    for r in kept {
        let path = sub.join(format!("run-{:06}.csv", r.run));
        if let Some(t) = &r.trajectory {
            t.write_csv(&path).map_err(|error| CampaignError::Io { path: path.clone(), error })?;
        }
        written.push(path);
    }
    Ok(written)
}
