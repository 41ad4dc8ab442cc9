//! Time histories of a trajectory as PNG and SVG figures (plotters).
//!
//! Figures (each as `<name>.png` and `<name>.svg`, only when the model and
//! the data have something to show):
//! - `attitude_<joint>` per free or spherical joint: the quaternion
//!   components and the 3-2-1 Euler angles (yaw about z, pitch about y, roll
//!   about x of `R = R(q)`, thesis §3.2.2) in degrees, yaw and roll unwrapped
//!   so that a tumbling body gives continuous curves;
//! - `body_rates`: the angular velocity of every free or spherical joint
//!   (child relative to parent, in the child frame);
//! - `translation`: position and velocity of every free joint;
//! - `joint_angles`, `joint_rates`: revolute angles and rates (wheel speeds),
//!   prismatic displacements and rates;
//! - `conservation`: relative drift of the energy and of the angular and linear
//!   momentum from their initial values;
//! - in a central field, `orbit_<joint>` and `orbit3d_<joint>` per free joint to
//!   `world`: altitude, attitude relative to LVLH, the orbit in 3-D (plot/orbit.rs).
//!
//! Text is drawn with DejaVu Sans compiled in (crate `dejavu`), registered
//! with plotters' `ab_glyph` backend: no fontconfig and no system fonts.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use eomgen_runtime::rotation::quat_to_euler321;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Samples, VizError, ensure_dir};

mod orbit;
use crate::model::{JointKind, JointSlots, Model, Parent};

const FONT: &str = "sans-serif";
const WIDTH: u32 = 1280;
const PANEL_HEIGHT: u32 = 400;
/// Above this many samples a series is reduced to the minimum and maximum of
/// each of `MAX_POINTS / 2` buckets (keeps spikes, bounds the drawing time).
const MAX_POINTS: usize = 4000;

/// One curve.
struct Series {
    label: String,
    values: Vec<f64>,
}

/// One chart: a caption, a y-axis label with its unit, some curves.
struct Panel {
    caption: String,
    y_label: String,
    series: Vec<Series>,
}

/// One file pair, panels stacked vertically.
struct Figure {
    file_stem: String,
    title: String,
    panels: Vec<Panel>,
}

/// Writes the figures of the module note into `dir` (created if needed) and
/// returns the files written, PNG and SVG of each figure.
pub fn plot_trajectory(model: &Model, samples: &Samples, dir: impl AsRef<Path>) -> Result<Vec<PathBuf>, VizError> {
    let dir = dir.as_ref();
    if samples.is_empty() {
        return Err(VizError::Mismatch("the trajectory has no samples".into()));
    }
    ensure_dir(dir)?;
    register_font()?;
    let mut written = Vec::new();
    for figure in figures(model, samples) {
        let height = PANEL_HEIGHT * figure.panels.len() as u32 + 60;
        let png = dir.join(format!("{}.png", figure.file_stem));
        {
            let root = BitMapBackend::new(&png, (WIDTH, height)).into_drawing_area();
            draw_figure(&root, &figure, &samples.times).map_err(|e| plot_error(&png, e))?;
            root.present().map_err(|e| plot_error(&png, e))?;
        }
        written.push(png);
        let svg = dir.join(format!("{}.svg", figure.file_stem));
        {
            let root = SVGBackend::new(&svg, (WIDTH, height)).into_drawing_area();
            draw_figure(&root, &figure, &samples.times).map_err(|e| plot_error(&svg, e))?;
            root.present().map_err(|e| plot_error(&svg, e))?;
        }
        written.push(svg);
    }
    written.extend(orbit::write_3d(model, samples, dir)?);
    Ok(written)
}

fn plot_error(path: &Path, e: impl std::fmt::Display) -> VizError {
    VizError::Plot { path: path.to_owned(), message: e.to_string() }
}

fn register_font() -> Result<(), VizError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(VizError::Plot { path: PathBuf::new(), message: "the embedded DejaVu Sans font did not load".into() })
    }
}

/// The figures this model and these samples call for.
fn figures(model: &Model, s: &Samples) -> Vec<Figure> {
    let at = Columns { model, s, slots: model.joint_slots() };
    let mut figures = Vec::new();
    let (mut rate_panels, mut translation_panels) = (Vec::new(), Vec::new());
    for (j, joint) in model.joints.iter().enumerate() {
        let model_j = joint.kind.model();
        let (Some(q_at), Some(w_at)) = (model_j.quaternion_at(), model_j.quaternion_rate_at()) else { continue };
        figures.push(at.attitude_figure(j, at.slots[j].q + q_at));
        if s.v.is_some() {
            rate_panels.push(at.rate_panel(j, at.slots[j].v + w_at));
        }
        if joint.kind == JointKind::Free {
            translation_panels.extend(at.translation_panels(j));
        }
    }
    figures.extend(orbit::figures(model, s));
    if !rate_panels.is_empty() {
        figures.push(Figure { file_stem: "body_rates".into(), title: "Body rates".into(), panels: rate_panels });
    }
    if !translation_panels.is_empty() {
        figures.push(Figure { file_stem: "translation".into(), title: "Translation".into(), panels: translation_panels });
    }
    figures.extend(at.joint_figures());
    let conservation = conservation_panels(s);
    if !conservation.is_empty() {
        figures.push(Figure {
            file_stem: "conservation".into(),
            title: "Energy and momentum drift from the initial values".into(),
            panels: conservation,
        });
    }
    figures
}

/// The samples' columns, found by the model's joints.
struct Columns<'a> {
    model: &'a Model,
    s: &'a Samples,
    slots: Vec<JointSlots>,
}

impl Columns<'_> {
    /// Position `k` over time.
    fn q(&self, k: usize) -> Vec<f64> {
        self.s.q.iter().map(|q| q[k]).collect()
    }

    /// Velocity `k` over time, if the samples have velocities.
    fn v(&self, k: usize) -> Option<Vec<f64>> {
        self.s.v.as_ref().map(|v| v.iter().map(|v| v[k]).collect())
    }

    fn child(&self, j: usize) -> &str {
        self.model.bodies[self.model.joints[j].child].name.as_str()
    }

    fn parent(&self, j: usize) -> &str {
        match self.model.joints[j].parent {
            Parent::World => "world",
            Parent::Body(p) => self.model.bodies[p].name.as_str(),
        }
    }

    /// Three series named `names`: series `c` is `column(c)`, left out where that is `None`.
    fn xyz(&self, names: [&str; 3], column: impl Fn(usize) -> Option<Vec<f64>>) -> Vec<Series> {
        names.iter().enumerate().filter_map(|(c, n)| Some(Series { label: (*n).into(), values: column(c)? })).collect()
    }

    /// Quaternion and 3-2-1 Euler angles of joint `j`, whose quaternion starts at `quat_at`.
    fn attitude_figure(&self, j: usize, quat_at: usize) -> Figure {
        let joint = &self.model.joints[j];
        let quats: Vec<[f64; 4]> =
            self.s.q.iter().map(|q| [q[quat_at], q[quat_at + 1], q[quat_at + 2], q[quat_at + 3]]).collect();
        let euler: Vec<[f64; 3]> = quats
            .iter()
            .map(|q| {
                let e = quat_to_euler321(q);
                [e.yaw, e.pitch, e.roll].map(f64::to_degrees)
            })
            .collect();
        let yaw = unwrap_degrees(euler.iter().map(|e| e[0]));
        let pitch = euler.iter().map(|e| e[1]).collect();
        let roll = unwrap_degrees(euler.iter().map(|e| e[2]));
        let rel = format!("{} w.r.t. {}", self.child(j), self.parent(j));
        Figure {
            file_stem: format!("attitude_{}", joint.name),
            title: format!("Attitude of {rel} (joint {})", joint.name),
            panels: vec![
                Panel {
                    caption: "Quaternion [qx, qy, qz, qs] (scalar last)".into(),
                    y_label: "component [-]".into(),
                    series: ["qx", "qy", "qz", "qs"]
                        .iter()
                        .enumerate()
                        .map(|(c, n)| Series { label: (*n).into(), values: quats.iter().map(|q| q[c]).collect() })
                        .collect(),
                },
                Panel {
                    caption: "3-2-1 Euler angles (yaw z, pitch y, roll x; yaw and roll unwrapped)".into(),
                    y_label: "angle [deg]".into(),
                    series: vec![
                        Series { label: "yaw".into(), values: yaw },
                        Series { label: "pitch".into(), values: pitch },
                        Series { label: "roll".into(), values: roll },
                    ],
                },
            ],
        }
    }

    /// Angular velocity of joint `j`'s child, whose rate starts at `w_at`.
    fn rate_panel(&self, j: usize, w_at: usize) -> Panel {
        let rel = format!("{} w.r.t. {}", self.child(j), self.parent(j));
        Panel {
            caption: format!("Angular velocity of {rel}, in {} axes (joint {})", self.child(j), self.model.joints[j].name),
            y_label: "rate [rad/s]".into(),
            series: self.xyz(["wx", "wy", "wz"], |c| self.v(w_at + c)),
        }
    }

    /// Position and (with velocities) velocity of free joint `j`'s child.
    fn translation_panels(&self, j: usize) -> Vec<Panel> {
        let (name, slot) = (&self.model.joints[j].name, &self.slots[j]);
        let mut panels = vec![Panel {
            caption: format!("Position of {} in {} (joint {name})", self.child(j), self.parent(j)),
            y_label: "position [m]".into(),
            series: self.xyz(["x", "y", "z"], |c| Some(self.q(slot.q + c))),
        }];
        if self.s.v.is_some() {
            panels.push(Panel {
                caption: format!("Velocity of {} in {} axes (joint {name})", self.child(j), self.parent(j)),
                y_label: "velocity [m/s]".into(),
                series: self.xyz(["vx", "vy", "vz"], |c| self.v(slot.v + c)),
            });
        }
        panels
    }

    /// Angles and rates of the revolute and prismatic joints.
    fn joint_figures(&self) -> Vec<Figure> {
        let of_kind = |kind: JointKind| -> Vec<usize> {
            self.model.joints.iter().enumerate().filter(|(_, j)| j.kind == kind).map(|(i, _)| i).collect()
        };
        let (revolute, prismatic) = (of_kind(JointKind::Revolute), of_kind(JointKind::Prismatic));
        let angles = [
            self.joint_panel(&revolute, "Revolute joint angles", "angle [rad]", false),
            self.joint_panel(&prismatic, "Prismatic joint displacements", "displacement [m]", false),
        ];
        let rates = [
            self.joint_panel(&revolute, "Revolute joint rates (wheel speeds relative to their parent)", "rate [rad/s]", true),
            self.joint_panel(&prismatic, "Prismatic joint rates", "rate [m/s]", true),
        ];
        [("joint_angles", "Joint angles", angles), ("joint_rates", "Joint rates", rates)]
            .into_iter()
            .filter_map(|(file_stem, title, panels)| {
                let panels: Vec<Panel> = panels.into_iter().flatten().collect();
                (!panels.is_empty()).then(|| Figure { file_stem: file_stem.into(), title: title.into(), panels })
            })
            .collect()
    }

    /// One series per joint of `joints`: its coordinate, or its rate.
    fn joint_panel(&self, joints: &[usize], caption: &str, y_label: &str, rate: bool) -> Option<Panel> {
        let series: Vec<Series> = joints
            .iter()
            .filter_map(|&j| {
                let values = if rate { self.v(self.slots[j].v)? } else { self.q(self.slots[j].q) };
                Some(Series { label: self.model.joints[j].name.clone(), values })
            })
            .collect();
        (!series.is_empty()).then(|| Panel { caption: caption.into(), y_label: y_label.into(), series })
    }
}

/// Relative drift `(y - y0) / scale` of energy and momenta; absolute drift
/// (with the unit) where the initial value is zero.
fn conservation_panels(s: &Samples) -> Vec<Panel> {
    let mut panels = Vec::new();
    let norm = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let drift = |values: Vec<f64>, scale: f64| -> Vec<f64> {
        let y0 = values[0];
        let scale = if scale > 0.0 { scale } else { 1.0 };
        values.iter().map(|y| (y - y0) / scale).collect()
    };
    let y_label = |scale: f64, unit: &str| {
        if scale > 0.0 { "relative drift [-]".to_owned() } else { format!("drift [{unit}]") }
    };
    if let Some(e) = s.energy.as_ref().filter(|e| !e.is_empty()) {
        let e0 = e[0].abs();
        let label = if e0 > 0.0 { "(E - E0) / |E0|" } else { "E - E0" };
        panels.push(Panel {
            caption: "Total energy".into(),
            y_label: y_label(e0, "J"),
            series: vec![Series { label: label.into(), values: drift(e.clone(), e0) }],
        });
    }
    let momentum = |v: &[[f64; 3]], name: &str, symbol: &str, unit: &str| -> Panel {
        let m0 = norm(&v[0]);
        let by = if m0 > 0.0 { format!(" / |{symbol}0|") } else { String::new() };
        let mut series = vec![Series {
            label: format!("(|{symbol}| - |{symbol}0|){by}"),
            values: drift(v.iter().map(norm).collect(), m0),
        }];
        for (c, axis) in ["x", "y", "z"].iter().enumerate() {
            series.push(Series {
                label: format!("({symbol}{axis} - {symbol}{axis}0){by}"),
                values: drift(v.iter().map(|h| h[c]).collect(), m0),
            });
        }
        Panel { caption: format!("{name} (inertial axes)"), y_label: y_label(m0, unit), series }
    };
    if let Some(h) = s.angular_momentum.as_ref().filter(|h| !h.is_empty()) {
        panels.push(momentum(h, "Angular momentum about the inertial origin", "H", "N m s"));
    }
    if let Some(p) = s.linear_momentum.as_ref().filter(|p| !p.is_empty()) {
        panels.push(momentum(p, "Linear momentum", "p", "N s"));
    }
    panels
}

/// Removes the ±360° jumps of an angle that wraps at ±180°.
fn unwrap_degrees(angles: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    let mut offset = 0.0;
    for a in angles {
        if let Some(&prev) = out.last() {
            let jump = a + offset - prev;
            offset -= 360.0 * (jump / 360.0).round();
        }
        out.push(a + offset);
    }
    out
}

/// Distinct line colours, readable on white.
const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_figure<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, figure: &Figure, times: &[f64]) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let body = root.titled(&figure.title, (FONT, 30).into_font().style(FontStyle::Bold))?;
    let areas = body.split_evenly((figure.panels.len(), 1));
    for (area, panel) in areas.iter().zip(&figure.panels) {
        draw_panel(area, panel, times)?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel, times: &[f64]) -> DrawResult<DB> {
    let x_range = padded_range(times.iter().copied(), 0.0);
    let y_range = padded_range(panel.series.iter().flat_map(|s| s.values.iter().copied()), 0.06);
    let span = (y_range.end - y_range.start).abs().max(y_range.end.abs()).max(y_range.start.abs());
    let scientific = !(1e-2..1e5).contains(&span);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.caption, (FONT, 22))
        .margin(12)
        .margin_right(24)
        .x_label_area_size(50)
        .y_label_area_size(if scientific { 110 } else { 90 })
        .build_cartesian_2d(x_range, y_range)?;
    let y_format = |v: &f64| if scientific { format!("{v:.2e}") } else { format_tick(*v) };
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc(panel.y_label.as_str())
        .axis_desc_style((FONT, 20))
        .label_style((FONT, 16))
        .x_label_formatter(&|v| format_tick(*v))
        .y_label_formatter(&y_format)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw()?;
    for (k, series) in panel.series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        let style = ShapeStyle::from(&color).stroke_width(2);
        chart
            .draw_series(LineSeries::new(decimate(times, &series.values), style))?
            .label(series.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, 17))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .draw()?;
    Ok(())
}

/// Tick labels without trailing noise: `0.25`, `120`, `-3.5`.
fn format_tick(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Range of the finite values, widened by `pad` of its span on both sides;
/// a unit range around a constant value.
fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> Range<f64> {
    let (lo, hi) = values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()) || span == 0.0 {
        let half = if lo.abs() > 0.0 { 0.05 * lo.abs() } else { 1.0 };
        return (lo - half)..(hi + half);
    }
    let padded = (lo - pad * span)..(hi + pad * span);
    if padded.start.is_finite() && padded.end.is_finite() { padded } else { lo..hi }
}

/// The points of one series: all of them, or for long series the minimum
/// and maximum of each bucket in time order. Non-finite values are skipped.
fn decimate(times: &[f64], values: &[f64]) -> Vec<(f64, f64)> {
    let points = times.iter().copied().zip(values.iter().copied()).filter(|(_, v)| v.is_finite());
    if times.len() <= MAX_POINTS {
        return points.collect();
    }
    let all: Vec<(f64, f64)> = points.collect();
    let bucket = all.len().div_ceil(MAX_POINTS / 2).max(1);
    let mut out = Vec::with_capacity(MAX_POINTS + 2);
    for chunk in all.chunks(bucket) {
        let min = chunk.iter().copied().fold(chunk[0], |a, b| if b.1 < a.1 { b } else { a });
        let max = chunk.iter().copied().fold(chunk[0], |a, b| if b.1 > a.1 { b } else { a });
        if min.0 <= max.0 {
            out.extend([min, max]);
        } else {
            out.extend([max, min]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrapping_removes_wraps_only() {
        let u = unwrap_degrees([170.0, 179.0, -179.0, -170.0, 175.0].into_iter());
        assert_eq!(u, vec![170.0, 179.0, 181.0, 190.0, 175.0]);
        assert_eq!(unwrap_degrees([10.0, -10.0].into_iter()), vec![10.0, -10.0]);
    }

    #[test]
    fn ranges_and_ticks() {
        assert_eq!(padded_range([1.0, 3.0].into_iter(), 0.0), 1.0..3.0);
        assert_eq!(padded_range([2.0, 2.0].into_iter(), 0.1), 1.9..2.1);
        assert_eq!(padded_range([f64::NAN].into_iter(), 0.1), 0.0..1.0);
        assert_eq!(padded_range([-1e308, 1e308].into_iter(), 0.1), -1e308..1e308);
        assert_eq!(format_tick(0.25), "0.25");
        assert_eq!(format_tick(120.0), "120");
        assert_eq!(format_tick(-0.00001), "0");
    }

    #[test]
    fn decimation_keeps_extremes() {
        let t: Vec<f64> = (0..100_000).map(|i| i as f64).collect();
        let mut v = vec![0.0; t.len()];
        v[54_321] = 7.0;
        let d = decimate(&t, &v);
        assert!(d.len() <= MAX_POINTS + 2);
        assert!(d.contains(&(54_321.0, 7.0)));
        assert!(d.windows(2).all(|w| w[1].0 >= w[0].0));
    }
}
