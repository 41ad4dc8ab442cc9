//! `eomgen campaign FILE [-o DIR] [--jobs N] [--shard K/N | --slurm]` and
//! `eomgen campaign merge DIR`: Monte Carlo campaigns on the interpreter
//! (see [`crate::campaign`]).
// The clap types below document themselves through their `#[arg]`/`#[command]`
// help text; doc comments would change `--help`.
#![allow(missing_docs)]

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use clap::{Args, Subcommand};

use crate::campaign::{
    Campaign, CampaignError, InterpretedCampaign, RunOptions, Table, load_campaign, merge, parse_shard, shard_range,
    write_outputs, write_part, write_slurm, write_trajectories,
};

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct CampaignArgs {
    #[command(subcommand)]
    pub action: Option<CampaignAction>,
    #[command(flatten)]
    pub run: RunArgs,
}

#[derive(Debug, Subcommand)]
pub enum CampaignAction {
    /// Combine the shards in DIR/parts into DIR/runs.csv (and summary, Parquet, plots).
    Merge(MergeArgs),
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The campaign's output directory (the `-o DIR` of its shards).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// No plots.
    #[arg(long)]
    pub no_plots: bool,
}

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Campaign file (TOML, docs/model-format.md "Campaign files").
    #[arg(value_name = "FILE")]
    pub file: Option<PathBuf>,
    /// Output directory [default: out/<campaign file stem>].
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    pub output: Option<PathBuf>,
    /// Worker threads [default: all cores].
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Run only shard K of N (1-based) and write DIR/parts/runs-K-of-N.csv.
    #[arg(long, value_name = "K/N", conflicts_with = "slurm")]
    pub shard: Option<String>,
    /// Write campaign.sbatch (a Slurm array of --shards tasks), merge.sbatch and submit.sh into DIR; run nothing.
    #[arg(long)]
    pub slurm: bool,
    /// Number of array tasks with --slurm [default: 8, at most the number of runs].
    #[arg(long, value_name = "N", requires = "slurm")]
    pub shards: Option<u64>,
    /// Also write the whole trajectories of the first K runs (DIR/trajectories/run-<k>.csv).
    #[arg(long, value_name = "K", default_value_t = 0)]
    pub keep_trajectories: u64,
    /// No plots.
    #[arg(long)]
    pub no_plots: bool,
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: &CampaignArgs) -> ExitCode {
    let result = match &args.action {
        Some(CampaignAction::Merge(m)) => merge_dir(m),
        None => run_file(&args.run),
    };
    match result {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(CampaignError::File(errors)) => {
            eprint!("{}", super::render_diagnostic(&errors.report()));
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn merge_dir(args: &MergeArgs) -> Result<String, CampaignError> {
    let table = merge(&args.dir)?;
    let written = write_outputs(&args.dir, &table, !args.no_plots)?;
    let mut r = String::new();
    let _ = writeln!(
        r,
        "merged {} runs ({} failed) from {}",
        table.rows.len(),
        table.failures.len(),
        args.dir.join("parts").display()
    );
    list_files(&mut r, &written);
    Ok(r)
}

fn run_file(args: &RunArgs) -> Result<String, CampaignError> {
    let file = args.file.as_ref().ok_or_else(|| CampaignError::Usage("give a campaign file, or `merge DIR`".into()))?;
    let campaign = load_campaign(file)?;
    let dir = args.output.clone().unwrap_or_else(|| Path::new("out").join(&campaign.name));
    if args.jobs == Some(0) {
        return Err(CampaignError::Usage("--jobs must be at least 1".into()));
    }
    if args.slurm {
        return slurm(args, &campaign, &dir);
    }
    let shard = args.shard.as_deref().map(parse_shard).transpose().map_err(CampaignError::Usage)?;
    let runs = match shard {
        Some((k, n)) => shard_range(campaign.runs, k, n),
        None => 0..campaign.runs,
    };
    let derive_started = Instant::now();
    let runner = InterpretedCampaign::new(&campaign);
    let derive_time = derive_started.elapsed();
    let options = RunOptions { jobs: args.jobs, keep_trajectories: args.keep_trajectories };
    let progress = Progress::new(runs.end - runs.start, !args.quiet);
    let started = Instant::now();
    let results = runner.run(&campaign, runs.clone(), &options, &|done| progress.update(done))?;
    let wall = started.elapsed();
    progress.finish();
    let table = Table::new(&campaign, &results);
    let mut written = write_trajectories(&dir, &results)?;
    match shard {
        Some((k, n)) => written.push(write_part(&dir, &campaign, k, n, &table)?),
        None => written.extend(write_outputs(&dir, &table, !args.no_plots)?),
    }
    let mut r = String::new();
    let n = results.len();
    let what = shard.map_or_else(String::new, |(k, n)| format!(" (shard {k}/{n}: runs {}..{})", runs.start, runs.end));
    let _ = writeln!(
        r,
        "campaign {}: {n} runs of model `{}`{what}, interpreted",
        campaign.file.display(),
        campaign.model.name
    );
    let _ = writeln!(
        r,
        "{n} runs in {:.3} s wall time ({:.1} runs/s, {} threads; equations derived in {:.3} s), {} failed",
        wall.as_secs_f64(),
        n as f64 / wall.as_secs_f64().max(1e-9),
        options.jobs.unwrap_or_else(rayon::current_num_threads),
        derive_time.as_secs_f64(),
        table.failures.len()
    );
    for f in table.failures.iter().take(5) {
        let _ = writeln!(r, "  run {} failed: {}", f.run, f.error);
    }
    if table.failures.len() > 5 {
        let _ = writeln!(r, "  ... {} more in failures.csv", table.failures.len() - 5);
    }
    list_files(&mut r, &written);
    Ok(r)
}

fn slurm(args: &RunArgs, campaign: &Campaign, dir: &Path) -> Result<String, CampaignError> {
    let shards = args.shards.unwrap_or(8).clamp(1, campaign.runs.max(1));
    let exe = std::env::current_exe().map_err(|error| CampaignError::Io { path: "eomgen".into(), error })?;
    let files = write_slurm(campaign, dir, shards, &exe, args.jobs)?;
    let mut r = String::new();
    let _ = writeln!(
        r,
        "wrote {} (array of {shards} tasks), {} and {}",
        files.array.display(),
        files.merge.display(),
        files.submit.display()
    );
    let _ = writeln!(r, "submit with: bash {}", files.submit.display());
    Ok(r)
}

fn list_files(r: &mut String, files: &[PathBuf]) {
    let shown = files.iter().filter(|p| !p.starts_with(p.parent().map(|d| d.join("trajectories")).unwrap_or_default()));
    for f in shown.take(12) {
        let _ = writeln!(r, "wrote {}", f.display());
    }
    let kept = files.iter().filter(|p| p.parent().is_some_and(|d| d.ends_with("trajectories"))).count();
    if kept > 0 {
        let _ = writeln!(r, "wrote {kept} trajectories into trajectories/");
    }
}

/// Runs done and ETA: a bar on a terminal, a line every 10 % (or 10 s) otherwise.
struct Progress {
    total: u64,
    bar: Option<indicatif::ProgressBar>,
    text: Option<Mutex<(Instant, u64)>>,
    started: Instant,
}

impl Progress {
    fn new(total: u64, enabled: bool) -> Self {
        let terminal = enabled && std::io::stderr().is_terminal();
        let bar = terminal.then(|| {
            let bar = indicatif::ProgressBar::with_draw_target(Some(total), indicatif::ProgressDrawTarget::stderr());
            let style = indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{wide_bar}] {pos}/{len} runs, {per_sec} (eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
            bar.set_style(style);
            bar
        });
        let text = (enabled && !terminal).then(|| Mutex::new((Instant::now(), 0)));
        Progress { total, bar, text, started: Instant::now() }
    }

    fn update(&self, done: u64) {
        if let Some(bar) = &self.bar {
            bar.set_position(done);
        }
        let Some(text) = &self.text else { return };
        let Ok(mut last) = text.lock() else { return };
        let step = (self.total / 10).max(1);
        if done == self.total || done >= last.1 + step || last.0.elapsed() > Duration::from_secs(10) {
            let elapsed = self.started.elapsed().as_secs_f64();
            let eta = elapsed / done.max(1) as f64 * (self.total - done.min(self.total)) as f64;
            eprintln!(
                "campaign: {done}/{} runs done, {:.1} runs/s, eta {eta:.0} s",
                self.total,
                done as f64 / elapsed.max(1e-9)
            );
            *last = (Instant::now(), done);
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
