//! Campaign figures (feature `cli`, plotters, PNG):
//! - `histograms.png`: one histogram per dispersion and per outcome that varies;
//! - `scatter_<dispersion>.png`: that dispersion against every varying outcome.
//!
//! Outcomes that are the same in every run (`final.t`, a conserved quantity
//! that nothing dispersed) carry no information and are left out.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::CampaignError;
use super::table::Table;

const FONT: &str = "sans-serif";
const CELL: (u32, u32) = (420, 300);
const BINS: usize = 30;

fn register_font() -> Result<(), CampaignError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok());
    if ok { Ok(()) } else { Err(CampaignError::Output("the embedded DejaVu Sans font did not load".into())) }
}

/// The finite values of a column, and whether they vary.
fn finite(table: &Table, name: &str) -> Vec<Option<f64>> {
    table.column(name).unwrap_or_default().into_iter().map(|v| v.filter(|x| x.is_finite())).collect()
}

fn varies(values: &[Option<f64>]) -> bool {
    let v: Vec<f64> = values.iter().flatten().copied().collect();
    let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(*x), hi.max(*x)));
    v.len() > 1 && hi - lo > 1e-12 * lo.abs().max(hi.abs())
}

fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)));
    let pad = 0.05 * (hi - lo);
    (lo - pad)..(hi + pad)
}

/// Tick labels with enough decimals to tell ticks of a narrow range apart
/// (final quaternions of a campaign differ in the sixth digit).
fn tick_format(range: &std::ops::Range<f64>) -> impl Fn(&f64) -> String + use<> {
    let span = (range.end - range.start).abs();
    let decimals = if span > 0.0 && span.is_finite() { (2.0 - span.log10().floor()).clamp(0.0, 12.0) as usize } else { 3 };
    move |v: &f64| format!("{v:.decimals$}")
}

fn grid(n: usize) -> (usize, usize) {
    let cols = (n as f64).sqrt().ceil().max(1.0) as usize;
    (n.div_ceil(cols), cols)
}

type DrawResult = Result<(), String>;

fn histogram(area: &DrawingArea<BitMapBackend, Shift>, name: &str, values: &[f64]) -> DrawResult {
    let x = range(values.iter().copied());
    let width = (x.end - x.start) / BINS as f64;
    let mut counts = [0usize; BINS];
    for v in values {
        counts[(((v - x.start) / width) as usize).min(BINS - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1) as f64 * 1.1;
    let mut chart = ChartBuilder::on(area)
        .caption(name, (FONT, 16))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(40)
        .build_cartesian_2d(x.clone(), 0.0..top)
        .map_err(|e| e.to_string())?;
    let x_tick = tick_format(&x);
    chart
        .configure_mesh()
        .label_style((FONT, 11))
        .x_labels(4)
        .y_labels(4)
        .x_label_formatter(&x_tick)
        .draw()
        .map_err(|e| e.to_string())?;
    let bars = counts.iter().enumerate().map(|(i, &c)| {
        let x0 = x.start + i as f64 * width;
        Rectangle::new([(x0, 0.0), (x0 + width, c as f64)], BLUE.mix(0.6).filled())
    });
    chart.draw_series(bars).map_err(|e| e.to_string())?;
    Ok(())
}

fn scatter(area: &DrawingArea<BitMapBackend, Shift>, x_name: &str, y_name: &str, points: &[(f64, f64)]) -> DrawResult {
    let (x, y) = (range(points.iter().map(|p| p.0)), range(points.iter().map(|p| p.1)));
    let (x_tick, y_tick) = (tick_format(&x), tick_format(&y));
    let mut chart = ChartBuilder::on(area)
        .caption(y_name, (FONT, 16))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(60)
        .build_cartesian_2d(x, y)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(x_name)
        .label_style((FONT, 11))
        .axis_desc_style((FONT, 12))
        .x_labels(4)
        .y_labels(4)
        .x_label_formatter(&x_tick)
        .y_label_formatter(&y_tick)
        .draw()
        .map_err(|e| e.to_string())?;
    chart.draw_series(points.iter().map(|&p| Circle::new(p, 2, RED.mix(0.5).filled()))).map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws `cells` into a grid in `path`.
fn figure(
    path: &Path,
    title: &str,
    cells: usize,
    draw: impl Fn(usize, &DrawingArea<BitMapBackend, Shift>) -> DrawResult,
) -> Result<(), CampaignError> {
    let (rows, cols) = grid(cells);
    let size = (CELL.0 * cols as u32, CELL.1 * rows as u32 + 40);
    let fail = |e: String| CampaignError::Output(format!("drawing {}: {e}", path.display()));
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let body = root.titled(title, (FONT, 22)).map_err(|e| fail(e.to_string()))?;
    for (i, area) in body.split_evenly((rows, cols)).iter().enumerate().take(cells) {
        draw(i, area).map_err(fail)?;
    }
    root.present().map_err(|e| fail(e.to_string()))
}

/// Writes the figures of the module note; returns the files.
pub fn plot_table(dir: &Path, table: &Table) -> Result<Vec<PathBuf>, CampaignError> {
    register_font()?;
    let columns: Vec<(&String, Vec<Option<f64>>)> = table
        .dispersions
        .iter()
        .chain(&table.finals)
        .map(|n| (n, finite(table, n)))
        .filter(|(_, v)| varies(v))
        .collect();
    let mut written = Vec::new();
    if columns.is_empty() {
        return Ok(written);
    }
    let path = dir.join("histograms.png");
    figure(&path, &format!("{} runs: dispersions and outcomes", table.rows.len()), columns.len(), |i, area| {
        let values: Vec<f64> = columns[i].1.iter().flatten().copied().collect();
        histogram(area, columns[i].0, &values)
    })?;
    written.push(path);
    let outcomes: Vec<&(&String, Vec<Option<f64>>)> =
        columns.iter().filter(|(n, _)| table.finals.contains(n)).collect();
    for (name, xs) in columns.iter().filter(|(n, _)| table.dispersions.contains(n)) {
        if outcomes.is_empty() {
            break;
        }
        let stem: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
        let path = dir.join(format!("scatter_{stem}.png"));
        figure(&path, &format!("outcomes against {name}"), outcomes.len(), |i, area| {
            let points: Vec<(f64, f64)> =
                xs.iter().zip(&outcomes[i].1).filter_map(|(x, y)| Some(((*x)?, (*y)?))).collect();
            scatter(area, name, outcomes[i].0, &points)
        })?;
        written.push(path);
    }
    Ok(written)
}
