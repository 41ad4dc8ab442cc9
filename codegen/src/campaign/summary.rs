//! `summary.json`: per column the count, mean, standard deviation (n − 1),
//! min, max and percentiles 1/5/50/95/99 (linear between closest ranks, as
//! numpy's default), over the runs that have a finite value.

use serde::Serialize;

use super::table::Table;

pub const PERCENTILES: [f64; 5] = [1.0, 5.0, 50.0, 95.0, 99.0];

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ColumnStats {
    pub count: usize,
    pub mean: f64,
    pub std: f64,
    pub min: f64,
    pub max: f64,
    pub p1: f64,
    pub p5: f64,
    pub p50: f64,
    pub p95: f64,
    pub p99: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub runs: usize,
    pub succeeded: usize,
    pub failed: usize,
    /// Drawn values, per dispersion path.
    pub dispersions: Vec<(String, Option<ColumnStats>)>,
    /// Outcomes, per `final.<column>`.
    pub outcomes: Vec<(String, Option<ColumnStats>)>,
}

/// Percentile `p` (0..=100) of sorted values, linear between closest ranks.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let at = p / 100.0 * (sorted.len() - 1) as f64;
    let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
    sorted[lo] + (at - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Statistics of the finite values, `None` when there are none.
pub fn stats(values: impl Iterator<Item = f64>) -> Option<ColumnStats> {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 { v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    let [p1, p5, p50, p95, p99] = PERCENTILES.map(|p| percentile(&v, p));
    Some(ColumnStats { count: v.len(), mean, std: var.sqrt(), min: v[0], max: v[v.len() - 1], p1, p5, p50, p95, p99 })
}

pub fn summarize(table: &Table) -> Summary {
    let of = |names: &[String]| {
        names.iter().map(|n| (n.clone(), stats(table.column(n).unwrap_or_default().into_iter().flatten()))).collect()
    };
    let failed = table.rows.iter().filter(|r| r.finals.is_none()).count();
    Summary {
        runs: table.rows.len(),
        succeeded: table.rows.len() - failed,
        failed,
        dispersions: of(&table.dispersions),
        outcomes: of(&table.finals),
    }
}

/// The JSON text: objects keyed by column name (keys sorted).
pub fn summary_json(summary: &Summary) -> String {
    let map = |cols: &[(String, Option<ColumnStats>)]| {
        let mut m = serde_json::Map::new();
        for (name, s) in cols {
            m.insert(name.clone(), serde_json::to_value(s).unwrap_or(serde_json::Value::Null));
        }
        serde_json::Value::Object(m)
    };
    let value = serde_json::json!({
        "runs": summary.runs,
        "succeeded": summary.succeeded,
        "failed": summary.failed,
        "dispersions": map(&summary.dispersions),
        "outcomes": map(&summary.outcomes),
    });
    serde_json::to_string_pretty(&value).unwrap_or_default() + "\n"
}
