//! The table of a campaign: one row per run, as `runs.csv` lays it out
//! (`run`, `seed`, each dispersion path, then `final.<column>`), shard parts
//! and their merge.
//!
//! A shard writes `parts/runs-K-of-N.csv` (the rows of its runs, `runs.csv`
//! layout) and `parts/part-K-of-N.json` (which campaign, which runs, and the
//! failures with their reasons). Numbers are written in Rust's shortest
//! round-trip form, so parsing a part gives back the very same `f64`s and the
//! merged table writes out byte for byte as a local run's.

use std::fmt::Write as _;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::CampaignError;
use super::file::Campaign;
use super::run::{RunResult, final_columns};

/// One run's row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The run index.
    pub run: u64,
    /// Its seed.
    pub seed: u64,
    /// Dispersion values, in [`Table::dispersions`] order.
    pub values: Vec<f64>,
    /// `final.<column>` values; `None` for a failed run (empty fields in the CSV).
    pub finals: Option<Vec<f64>>,
}

/// A failed run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// The run index.
    pub run: u64,
    /// Its seed.
    pub seed: u64,
    /// Why it failed.
    pub error: String,
}

/// The whole (or a shard's) result.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Dispersion paths, in file order.
    pub dispersions: Vec<String>,
    /// `final.<column>` names.
    pub finals: Vec<String>,
    /// One row per run.
    pub rows: Vec<Row>,
    /// The failed runs.
    pub failures: Vec<Failure>,
}

/// `part-K-of-N.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PartInfo {
    pub campaign: String,
    pub fingerprint: String,
    pub runs: u64,
    pub shard: u64,
    pub shards: u64,
    pub first_run: u64,
    pub end_run: u64,
    pub failures: Vec<Failure>,
}

impl Table {
    /// The table of `results`, in their order; failed runs also go to [`Table::failures`].
    pub fn new(campaign: &Campaign, results: &[RunResult]) -> Table {
        let rows = results
            .iter()
            .map(|r| Row { run: r.run, seed: r.seed, values: r.values.clone(), finals: r.outcome.clone().ok() })
            .collect();
        let failures = results
            .iter()
            .filter_map(|r| r.outcome.as_ref().err().map(|e| Failure { run: r.run, seed: r.seed, error: e.clone() }))
            .collect();
        Table {
            dispersions: campaign.dispersions.iter().map(|d| d.path.clone()).collect(),
            finals: final_columns(&campaign.model),
            rows,
            failures,
        }
    }

    /// The `runs.csv` header: `run`, `seed`, the dispersion paths, the `final.<column>` names.
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["run".to_string(), "seed".to_string()];
        h.extend(self.dispersions.iter().cloned());
        h.extend(self.finals.iter().cloned());
        h
    }

    /// The `runs.csv` text.
    pub fn csv(&self) -> String {
        let mut out = self.header().join(",");
        out.push('\n');
        for row in &self.rows {
            let _ = write!(out, "{},{}", row.run, row.seed);
            for v in &row.values {
                let _ = write!(out, ",{v}");
            }
            match &row.finals {
                Some(f) => f.iter().for_each(|v| {
                    let _ = write!(out, ",{v}");
                }),
                None => out.push_str(&",".repeat(self.finals.len())),
            }
            out.push('\n');
        }
        out
    }

    /// Column `name` over the runs (`None` where a run has no value).
    pub fn column(&self, name: &str) -> Option<Vec<Option<f64>>> {
        if let Some(i) = self.dispersions.iter().position(|d| d == name) {
            return Some(self.rows.iter().map(|r| Some(r.values[i])).collect());
        }
        let i = self.finals.iter().position(|f| f == name)?;
        Some(self.rows.iter().map(|r| r.finals.as_ref().map(|f| f[i])).collect())
    }
}

/// The runs of shard `k` of `n` (1-based): a contiguous, deterministic slice.
pub fn shard_range(runs: u64, k: u64, n: u64) -> Range<u64> {
    let at = |i: u64| ((u128::from(runs) * u128::from(i)) / u128::from(n)) as u64;
    at(k - 1)..at(k)
}

/// Parses `K/N` with `1 <= K <= N`.
pub fn parse_shard(text: &str) -> Result<(u64, u64), String> {
    let bad = || format!("--shard expects K/N with 1 <= K <= N (e.g. 2/8), got `{text}`");
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n): (u64, u64) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if k == 0 || k > n { Err(bad()) } else { Ok((k, n)) }
}

pub fn parts_dir(dir: &Path) -> PathBuf {
    dir.join("parts")
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CampaignError + '_ {
    move |error| CampaignError::Io { path: path.to_owned(), error }
}

/// Writes shard `k` of `n` of `table` into `dir/parts`; returns the CSV path.
pub fn write_part(dir: &Path, campaign: &Campaign, k: u64, n: u64, table: &Table) -> Result<PathBuf, CampaignError> {
    let parts = parts_dir(dir);
    std::fs::create_dir_all(&parts).map_err(io(&parts))?;
    let range = shard_range(campaign.runs, k, n);
    let info = PartInfo {
        campaign: campaign.file.display().to_string(),
        fingerprint: format!("{:016x}", campaign.fingerprint),
        runs: campaign.runs,
        shard: k,
        shards: n,
        first_run: range.start,
        end_run: range.end,
        failures: table.failures.clone(),
    };
    let csv = parts.join(format!("runs-{k}-of-{n}.csv"));
    std::fs::write(&csv, table.csv()).map_err(io(&csv))?;
    let json = parts.join(format!("part-{k}-of-{n}.json"));
    let text = serde_json::to_string_pretty(&info).map_err(|e| CampaignError::Merge(e.to_string()))?;
    std::fs::write(&json, text + "\n").map_err(io(&json))?;
    Ok(csv)
}

/// Combines the parts in `dir/parts` into one table. Refuses parts of
/// different campaigns or shard counts, duplicate and missing shards, and
/// parts whose rows are not exactly their runs.
pub fn merge(dir: &Path) -> Result<Table, CampaignError> {
    let parts = parts_dir(dir);
    let mut infos: Vec<PartInfo> = Vec::new();
    for entry in std::fs::read_dir(&parts).map_err(io(&parts))? {
        let path = entry.map_err(io(&parts))?.path();
        let is_part = path.file_name().is_some_and(|n| n.to_string_lossy().starts_with("part-"));
        if is_part && path.extension().is_some_and(|e| e == "json") {
            let text = std::fs::read_to_string(&path).map_err(io(&path))?;
            let info: PartInfo = serde_json::from_str(&text)
                .map_err(|e| CampaignError::Merge(format!("{}: not a campaign part: {e}", path.display())))?;
            infos.push(info);
        }
    }
    check_parts(&parts, &mut infos)?;
    let mut table: Option<Table> = None;
    for info in &infos {
        let csv = parts.join(format!("runs-{}-of-{}.csv", info.shard, info.shards));
        let text = std::fs::read_to_string(&csv).map_err(io(&csv))?;
        let part = parse_csv(&text, &csv, info)?;
        match &mut table {
            None => table = Some(part),
            Some(t) if t.dispersions == part.dispersions && t.finals == part.finals => {
                t.rows.extend(part.rows);
                t.failures.extend(part.failures);
            }
            Some(_) => {
                return Err(CampaignError::Merge(format!(
                    "{}: its columns differ from the other parts'",
                    csv.display()
                )));
            }
        }
    }
    table.ok_or_else(|| CampaignError::Merge(format!("no parts in {}", parts.display())))
}

/// Every shard 1..=N exactly once, all of one campaign; sorts by shard.
fn check_parts(parts: &Path, infos: &mut [PartInfo]) -> Result<(), CampaignError> {
    let Some(first) = infos.first().cloned() else {
        return Err(CampaignError::Merge(format!("no part-K-of-N.json in {}", parts.display())));
    };
    if let Some(other) = infos.iter().find(|i| i.fingerprint != first.fingerprint || i.runs != first.runs) {
        return Err(CampaignError::Merge(format!(
            "parts of different campaigns in {}: {} (fingerprint {}) and {} (fingerprint {})",
            parts.display(),
            first.campaign,
            first.fingerprint,
            other.campaign,
            other.fingerprint
        )));
    }
    if let Some(other) = infos.iter().find(|i| i.shards != first.shards) {
        return Err(CampaignError::Merge(format!(
            "duplicate shards: parts of a {}-way and of a {}-way split in {}",
            first.shards,
            other.shards,
            parts.display()
        )));
    }
    infos.sort_by_key(|i| i.shard);
    let n = first.shards;
    let missing: Vec<String> =
        (1..=n).filter(|k| !infos.iter().any(|i| i.shard == *k)).map(|k| k.to_string()).collect();
    if !missing.is_empty() {
        return Err(CampaignError::Merge(format!(
            "missing shard(s) {} of {n} in {}",
            missing.join(", "),
            parts.display()
        )));
    }
    if let Some(w) = infos.windows(2).find(|w| w[0].shard == w[1].shard) {
        return Err(CampaignError::Merge(format!("duplicate shard {} of {n} in {}", w[0].shard, parts.display())));
    }
    Ok(())
}

/// A part's CSV back into rows; its rows must be exactly the part's runs.
fn parse_csv(text: &str, path: &Path, info: &PartInfo) -> Result<Table, CampaignError> {
    let bad = |line: usize, why: String| CampaignError::Merge(format!("{}:{line}: {why}", path.display()));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    if header.len() < 2 || header[0] != "run" || header[1] != "seed" {
        return Err(bad(1, "the header does not start with run,seed".into()));
    }
    let split = header.iter().position(|h| h.starts_with("final.")).unwrap_or(header.len());
    let dispersions: Vec<String> = header[2..split].iter().map(|s| s.to_string()).collect();
    let finals: Vec<String> = header[split..].iter().map(|s| s.to_string()).collect();
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != header.len() {
            return Err(bad(i + 2, format!("{} fields, the header has {}", fields.len(), header.len())));
        }
        let int = |s: &str| s.parse::<u64>().map_err(|_| bad(i + 2, format!("`{s}` is not a run or seed")));
        let num = |s: &str| s.parse::<f64>().map_err(|_| bad(i + 2, format!("`{s}` is not a number")));
        let values = fields[2..split].iter().map(|s| num(s)).collect::<Result<_, _>>()?;
        let finals = if fields[split..].iter().all(|s| s.is_empty()) && !fields[split..].is_empty() {
            None
        } else {
            Some(fields[split..].iter().map(|s| num(s)).collect::<Result<_, _>>()?)
        };
        rows.push(Row { run: int(fields[0])?, seed: int(fields[1])?, values, finals });
    }
    let runs: Vec<u64> = rows.iter().map(|r| r.run).collect();
    if runs != (info.first_run..info.end_run).collect::<Vec<_>>() {
        return Err(bad(
            2,
            format!("the rows are not runs {}..{} of shard {}", info.first_run, info.end_run, info.shard),
        ));
    }
    Ok(Table { dispersions, finals, rows, failures: info.failures.clone() })
}

/// `failures.csv`: run, seed, error.
pub fn failures_csv(failures: &[Failure]) -> String {
    let mut out = String::from("run,seed,error\n");
    for f in failures {
        let _ = writeln!(out, "{},{},\"{}\"", f.run, f.seed, f.error.replace('"', "\"\"").replace('\n', " "));
    }
    out
}
