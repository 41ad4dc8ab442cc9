//! `eomgen campaign FILE --slurm`: a Slurm array job of the campaign's
//! shards and a merge job that runs once every shard succeeded.
//!
//! Files in the output directory:
//! - `campaign.sbatch`: `#SBATCH --array=1-N`, task K runs
//!   `eomgen campaign FILE -o DIR --shard K/N`;
//! - `merge.sbatch`: `eomgen campaign merge DIR`;
//! - `submit.sh`: submits the array, then the merge with `--dependency=afterok:<array job>`.
//!
//! Paths are absolute, so the scripts run from any directory of a cluster
//! that shares the file system.

use std::path::{Path, PathBuf};

use super::CampaignError;
use super::file::Campaign;

/// The scripts written.
#[derive(Debug, Clone)]
pub struct SlurmFiles {
    /// `campaign.sbatch`: the array job, one shard per task.
    pub array: PathBuf,
    /// `merge.sbatch`: the merge job.
    pub merge: PathBuf,
    /// `submit.sh`: submits the array, then the merge once every shard succeeded.
    pub submit: PathBuf,
}

/// `'text'` for the shell.
fn quoted(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', "'\\''"))
}

fn absolute(path: &Path) -> Result<PathBuf, CampaignError> {
    std::path::absolute(path).map_err(|error| CampaignError::Io { path: path.to_owned(), error })
}

/// Writes the scripts for `shards` array tasks into `dir`. `eomgen` is the
/// executable the tasks run; `jobs` (threads per task) becomes `--cpus-per-task`.
pub fn write_slurm(
    campaign: &Campaign,
    dir: &Path,
    shards: u64,
    eomgen: &Path,
    jobs: Option<usize>,
) -> Result<SlurmFiles, CampaignError> {
    std::fs::create_dir_all(dir.join("slurm")).map_err(|error| CampaignError::Io { path: dir.to_owned(), error })?;
    let (dir, file, exe) = (absolute(dir)?, absolute(&campaign.file)?, absolute(eomgen)?);
    let logs = dir.join("slurm");
    let name = format!("eomgen-{}", campaign.name);
    let cpus = jobs.map(|n| format!("#SBATCH --cpus-per-task={n}\n")).unwrap_or_default();
    let threads = jobs.map(|n| format!(" --jobs {n}")).unwrap_or_default();
    let array = format!(
        "#!/bin/bash\n\
         # {runs} runs of {file} in {shards} shards (eomgen campaign --slurm).\n\
         #SBATCH --job-name={name}\n\
         #SBATCH --array=1-{shards}\n\
         {cpus}\
         #SBATCH --output={log}/shard-%a.out\n\
         exec {exe} campaign {qfile} -o {qdir} --quiet{threads} --shard \"$SLURM_ARRAY_TASK_ID/{shards}\"\n",
        runs = campaign.runs,
        file = file.display(),
        log = logs.display(),
        exe = quoted(&exe),
        qfile = quoted(&file),
        qdir = quoted(&dir),
    );
    let merge = format!(
        "#!/bin/bash\n\
         # Merges the shards of campaign.sbatch into runs.csv (run by submit.sh after the array succeeded).\n\
         #SBATCH --job-name={name}-merge\n\
         #SBATCH --output={log}/merge.out\n\
         exec {exe} campaign merge {qdir}\n",
        log = logs.display(),
        exe = quoted(&exe),
        qdir = quoted(&dir),
    );
    let submit = format!(
        "#!/bin/bash\n\
         # Submits the array job, then the merge once every task has succeeded.\n\
         set -euo pipefail\n\
         array=$(sbatch --parsable {a})\n\
         array=${{array%%;*}}\n\
         merge=$(sbatch --parsable --dependency=afterok:$array {m})\n\
         echo \"submitted array job $array ({shards} tasks) and merge job ${{merge%%;*}}\"\n",
        a = quoted(&dir.join("campaign.sbatch")),
        m = quoted(&dir.join("merge.sbatch")),
    );
    let files = SlurmFiles {
        array: dir.join("campaign.sbatch"),
        merge: dir.join("merge.sbatch"),
        submit: dir.join("submit.sh"),
    };
    for (path, text) in [(&files.array, array), (&files.merge, merge), (&files.submit, submit)] {
        std::fs::write(path, text).map_err(|error| CampaignError::Io { path: path.clone(), error })?;
    }
    Ok(files)
}
