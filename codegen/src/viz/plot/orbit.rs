//! Orbit figures of a model in a central field (docs/model-format.md,
//! "Orbit environment"), per free joint to `world`:
//! - `orbit_<joint>`: the altitude above `gravity.j2.radius` (the distance from
//!   the centre without J2) and the attitude relative to LVLH as 3-2-1 angles;
//! - `orbit3d_<joint>`: the path of `F_JO`'s origin in 3-D, inertial axes,
//!   with the central body's equator when its radius is known.

use std::path::{Path, PathBuf};

use eomgen_runtime::orbit::attitude_relative_to_lvlh;
use eomgen_runtime::rotation::quat_to_dcm;
use plotters::prelude::*;

use super::{FONT, Figure, Panel, Series, Samples, VizError, plot_error, unwrap_degrees};
use crate::model::{JointKind, Model, Parent};

/// The free joints to `world` (their `q` and `v` offsets) when the model has a central field.
fn orbiting(model: &Model) -> Vec<(usize, usize, usize)> {
    if model.central_gravity.is_none() {
        return Vec::new();
    }
    let slots = model.joint_slots();
    model
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.kind == JointKind::Free && j.parent == Parent::World)
        .map(|(j, _)| (j, slots[j].q, slots[j].v))
        .collect()
}

/// Inertial position and velocity of a free joint's `F_JO` origin at sample `i`.
fn rv(model: &Model, s: &Samples, (j, q, v): (usize, usize, usize), i: usize) -> ([f64; 3], Option<[f64; 3]>) {
    let joint = &model.joints[j];
    let r_o = crate::model::quat_to_matrix(joint.orientation);
    let rot = |x: [f64; 3]| [0, 1, 2].map(|r| (0..3).map(|c| r_o[r][c] * x[c]).sum::<f64>());
    let local = [s.q[i][q], s.q[i][q + 1], s.q[i][q + 2]];
    let r = rot(local);
    let r = [0, 1, 2].map(|k| r[k] + joint.parent_point[k]);
    let vel = s.v.as_ref().map(|vs| rot([vs[i][v], vs[i][v + 1], vs[i][v + 2]]));
    (r, vel)
}

/// `orbit_<joint>` figures: altitude and LVLH angles.
pub(super) fn figures(model: &Model, s: &Samples) -> Vec<Figure> {
    let Some(c) = model.central_gravity else { return Vec::new() };
    let radius = c.j2.map(|j| j.radius);
    let mut out = Vec::new();
    for slot in orbiting(model) {
        let joint = &model.joints[slot.0];
        let mut altitude = Vec::with_capacity(s.len());
        let mut angles: Vec<[f64; 3]> = Vec::new();
        for i in 0..s.len() {
            let (r, v) = rv(model, s, slot, i);
            let rn = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            altitude.push((rn - radius.unwrap_or(0.0)) / 1e3);
            if let Some(v) = v {
                let q = &s.q[i][slot.1 + 3..slot.1 + 7];
                let r_o = crate::model::quat_to_matrix(joint.orientation);
                let r_jb = quat_to_dcm(&[q[0], q[1], q[2], q[3]]);
                let r_ib = [0, 1, 2].map(|a| [0, 1, 2].map(|b| (0..3).map(|k| r_o[a][k] * r_jb[k][b]).sum::<f64>()));
                let e = attitude_relative_to_lvlh(&r, &v, &r_ib);
                angles.push([e.roll, e.pitch, e.yaw].map(f64::to_degrees));
            }
        }
        let what = if radius.is_some() { "Altitude above gravity.j2.radius" } else { "Distance from the centre" };
        let mut panels = vec![Panel {
            caption: format!("{what} (joint {})", joint.name),
            y_label: "altitude [km]".into(),
            series: vec![Series { label: "altitude".into(), values: altitude }],
        }];
        if !angles.is_empty() {
            let series = ["roll (x)", "pitch (y)", "yaw (z)"]
                .iter()
                .enumerate()
                .map(|(k, n)| {
                    let values = if k == 1 { angles.iter().map(|a| a[k]).collect() } else { unwrap_degrees(angles.iter().map(|a| a[k])) };
                    Series { label: (*n).into(), values }
                })
                .collect();
            panels.push(Panel {
                caption: "Attitude relative to LVLH, 3-2-1 angles (zero = Earth-pointing)".into(),
                y_label: "angle [deg]".into(),
                series,
            });
        }
        let body = &model.bodies[joint.child].name;
        out.push(Figure { file_stem: format!("orbit_{}", joint.name), title: format!("Orbit of {body} (joint {})", joint.name), panels });
    }
    out
}

/// Writes `orbit3d_<joint>.png` and `.svg` for every orbiting joint into `dir`.
pub(super) fn write_3d(model: &Model, s: &Samples, dir: &Path) -> Result<Vec<PathBuf>, VizError> {
    let mut written = Vec::new();
    let radius = model.central_gravity.and_then(|c| c.j2).map(|j| j.radius / 1e3);
    for slot in orbiting(model) {
        let path: Vec<(f64, f64, f64)> = (0..s.len()).map(|i| rv(model, s, slot, i).0).map(|r| (r[0] / 1e3, r[1] / 1e3, r[2] / 1e3)).collect();
        let name = &model.joints[slot.0].name;
        let png = dir.join(format!("orbit3d_{name}.png"));
        {
            let root = BitMapBackend::new(&png, (900, 900)).into_drawing_area();
            draw_3d(&root, name, &path, radius).map_err(|e| plot_error(&png, e))?;
            root.present().map_err(|e| plot_error(&png, e))?;
        }
        let svg = dir.join(format!("orbit3d_{name}.svg"));
        {
            let root = SVGBackend::new(&svg, (900, 900)).into_drawing_area();
            draw_3d(&root, name, &path, radius).map_err(|e| plot_error(&svg, e))?;
            root.present().map_err(|e| plot_error(&svg, e))?;
        }
        written.extend([png, svg]);
    }
    Ok(written)
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_3d<DB: DrawingBackend>(root: &DrawingArea<DB, plotters::coord::Shift>, joint: &str, path: &[(f64, f64, f64)], radius: Option<f64>) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let extent = path.iter().fold(radius.unwrap_or(0.0), |m, p| m.max(p.0.abs()).max(p.1.abs()).max(p.2.abs())).max(1e-3) * 1.05;
    let mut chart = ChartBuilder::on(root)
        .caption(format!("Orbit in 3-D, inertial frame [km] (joint {joint})"), (FONT, 26))
        .margin(20)
        .build_cartesian_3d(-extent..extent, -extent..extent, -extent..extent)?;
    chart.with_projection(|mut p| {
        p.pitch = 0.45;
        p.yaw = 0.6;
        p.scale = 0.85;
        p.into_matrix()
    });
    chart.configure_axes().label_style((FONT, 14)).draw()?;
    if let Some(r) = radius {
        let equator = (0..=120).map(|k| {
            let a = k as f64 / 120.0 * std::f64::consts::TAU;
            (r * a.cos(), 0.0, r * a.sin()) // inertial (x, y, 0), z up as below
        });
        chart.draw_series(LineSeries::new(equator, ShapeStyle::from(&RGBColor(44, 160, 44)).stroke_width(2)))?;
    }
    // Plot's 3-D axes are (x, y, z) with y up: draw inertial z upwards.
    let points = path.iter().map(|&(x, y, z)| (x, z, y));
    chart.draw_series(LineSeries::new(points, ShapeStyle::from(&RGBColor(31, 119, 180)).stroke_width(2)))?;
    Ok(())
}
