//! Self-contained HTML viewer: `viewer.html` (page and controls) with
//! `viewer.js` (WebGL 1, no libraries) inlined and the trajectory embedded as
//! JSON. Opens from disk with no network access.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::scene::{AnimationOptions, SceneTracks};
use super::{Samples, VizError, ensure_dir};
use crate::model::Model;

/// File name used by `eomgen animate`.
pub const VIEWER_FILE_NAME: &str = "viewer.html";

const PAGE: &str = include_str!("viewer.html");
const SCRIPT: &str = include_str!("viewer.js");

/// Largest vertex count of one mesh (the viewer uses 16-bit indices).
const MAX_VERTICES: usize = u16::MAX as usize;

#[derive(Serialize)]
struct ViewerData {
    name: String,
    /// Characteristic size of the model (m): sets the camera distance.
    size: f32,
    times: Vec<f64>,
    bodies: Vec<ViewerBody>,
    /// System CoM per keyframe, flattened `[x, y, z, ...]`.
    com: Vec<f32>,
}

#[derive(Serialize)]
struct ViewerPart {
    color: [f32; 3],
    positions: Vec<f32>,
    normals: Vec<f32>,
    indices: Vec<u32>,
}

#[derive(Serialize)]
struct ViewerBody {
    name: String,
    /// Coloured meshes in the body's mechanical frame (none: only its axes are drawn).
    parts: Vec<ViewerPart>,
    /// Length of the body-frame axes triad (m).
    axis_length: f32,
    /// Origin of F_M in F_I per keyframe, flattened.
    translation: Vec<f32>,
    /// `[qx, qy, qz, qs]` of F_M w.r.t. F_I per keyframe, flattened.
    rotation: Vec<f32>,
}

/// Writes `dir/viewer.html` and returns its path.
pub fn write_viewer(
    model: &Model,
    samples: &Samples,
    dir: impl AsRef<Path>,
    options: &AnimationOptions,
) -> Result<PathBuf, VizError> {
    let dir = dir.as_ref();
    ensure_dir(dir)?;
    let html = viewer_html(model, samples, options)?;
    let path = dir.join(VIEWER_FILE_NAME);
    std::fs::write(&path, html).map_err(|e| VizError::io(&path, e))?;
    Ok(path)
}

/// The viewer page as one HTML string.
pub fn viewer_html(model: &Model, samples: &Samples, options: &AnimationOptions) -> Result<String, VizError> {
    let tracks = SceneTracks::new(model, samples, options)?;
    // In orbit (7000 km out) the page follows the satellite: positions relative
    // to the system CoM in f64 first, since f32 keeps only ~0.5 m there.
    let origin = |k: usize| if model.central_gravity.is_some() { tracks.system_com[k] } else { [0.0; 3] };
    let flat3 = |v: &[[f64; 3]]| {
        v.iter().enumerate().flat_map(|(k, p)| [0, 1, 2].map(|c| (p[c] - origin(k)[c]) as f32)).collect::<Vec<f32>>()
    };
    let mut bodies = Vec::with_capacity(model.bodies.len());
    for (i, (body, track)) in model.bodies.iter().zip(&tracks.bodies).enumerate() {
        let mut extent = 0.0_f32;
        let mut parts = Vec::new();
        for part in options.parts(model, i, tracks.marker_radius()) {
            let mesh = &part.mesh;
            if mesh.positions.len() > MAX_VERTICES {
                return Err(VizError::Mismatch(format!("a mesh of `{}` has too many vertices", body.name)));
            }
            let (lo, hi) = mesh.bounds();
            extent = (0..3).map(|k| (hi[k] - lo[k]).abs()).fold(extent, f32::max);
            parts.push(ViewerPart {
                color: part.color,
                positions: mesh.positions.iter().flatten().map(|&x| round_mm(x)).collect(),
                normals: mesh.normals.iter().flatten().map(|&x| (x * 1000.0).round() / 1000.0).collect(),
                indices: mesh.indices.clone(),
            });
        }
        // Frames of a meshed robot stay small; a body drawn by its shape gets a visible triad.
        let axis_floor = if options.drawing.is_some() { 0.08 } else { 0.25 };
        bodies.push(ViewerBody {
            name: body.name.clone(),
            parts,
            axis_length: (0.8 * extent).max(axis_floor * tracks.size as f32),
            translation: flat3(&track.translations),
            rotation: track.rotations.iter().flatten().map(|&x| x as f32).collect(),
        });
    }
    let data = ViewerData {
        name: model.name.clone(),
        size: tracks.size as f32,
        times: tracks.times.clone(),
        bodies,
        com: flat3(&tracks.system_com),
    };
    let json = serde_json::to_string(&data).map_err(|e| VizError::Gltf(e.to_string()))?;
    // Inside <script>, `</` could end the element early; `<\/` is the same JSON string.
    let json = json.replace("</", "<\\/");
    let title = html_escape(&model.name);
    Ok(PAGE.replace("{{TITLE}}", &title).replace("{{SCRIPT}}", SCRIPT).replace("{{DATA}}", &json))
}

/// Positions to 0.01 mm in the page: shorter JSON, invisible on screen.
fn round_mm(x: f32) -> f32 {
    (x * 1e5).round() / 1e5
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
