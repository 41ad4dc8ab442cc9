//! Keyframes of an animation: the pose of every body's mechanical frame in the
//! inertial frame at the chosen sample times, and the system CoM.

use eomgen_runtime::rotation::dcm_to_quat;

use std::path::Path;
use std::sync::Arc;

use super::drawing::{Drawing, Part};
use super::mesh::body_mesh;
use super::visual::{Visuals, visuals_path};
use super::{Samples, VizError};
use crate::model::{Model, Shape};

/// How a trajectory becomes an animation.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimationOptions {
    /// At most this many keyframes (evenly spaced samples, always including
    /// the first and the last); at least 2.
    pub max_frames: usize,
    /// The bodies' meshes (from a visuals side file); `None`: each body's `shape`.
    pub drawing: Option<Arc<Drawing>>,
}

impl Default for AnimationOptions {
    fn default() -> Self {
        AnimationOptions { max_frames: 2000, drawing: None }
    }
}

impl AnimationOptions {
    /// The defaults, drawing the model with the side file `NAME.visuals.toml`
    /// beside `model_file` when there is one; the notes name what could not be drawn.
    pub fn for_model_file(model: &Model, model_file: &Path) -> Result<(AnimationOptions, Vec<String>), VizError> {
        let side = visuals_path(model_file);
        if !side.is_file() {
            return Ok((AnimationOptions::default(), Vec::new()));
        }
        let visuals = Visuals::from_file(&side)?;
        let (drawing, notes) = Drawing::load(model, &visuals);
        Ok((AnimationOptions { drawing: Some(drawing), ..AnimationOptions::default() }, notes))
    }

    /// The coloured parts of body `i`: from the drawing, else its shape (or a marker sphere).
    pub(crate) fn parts(&self, model: &Model, i: usize, marker_radius: f64) -> Vec<Part> {
        match &self.drawing {
            Some(d) => d.bodies.get(i).cloned().unwrap_or_default(),
            None => vec![Part { mesh: body_mesh(&model.bodies[i], marker_radius), color: body_color(i) }],
        }
    }
}

/// Keyframes of one body's mechanical frame.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyTrack {
    /// The body's name.
    pub name: String,
    /// Origin of F_M in F_I (m).
    pub translations: Vec<[f64; 3]>,
    /// Quaternion `[qx, qy, qz, qs]` of F_M w.r.t. F_I, i.e. `R_{I,M} = R(q)`;
    /// signs chosen so that consecutive keyframes are in the same hemisphere.
    pub rotations: Vec<[f64; 4]>,
}

/// All keyframes of a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneTracks {
    /// Strictly increasing (s).
    pub times: Vec<f64>,
    /// One track per body, in model order.
    pub bodies: Vec<BodyTrack>,
    /// System centre of mass in F_I (m).
    pub system_com: Vec<[f64; 3]>,
    /// Characteristic size of the model (m): the radius of the sphere around
    /// the system CoM that holds every shape at the first frame.
    pub size: f64,
}

impl SceneTracks {
    /// Keyframes of `samples` (at most `options.max_frames`, spread over the time span).
    pub fn new(model: &Model, samples: &Samples, options: &AnimationOptions) -> Result<Self, VizError> {
        if samples.is_empty() {
            return Err(VizError::Mismatch("the trajectory has no samples".into()));
        }
        if let Some(bad) = samples.q.iter().position(|q| q.len() != model.nq()) {
            return Err(VizError::Mismatch(format!(
                "sample {bad} has {} coordinates, the model has nq = {}",
                samples.q[bad].len(),
                model.nq()
            )));
        }
        let picks = keyframe_indices(&samples.times, options.max_frames.max(2));
        let mut tracks = SceneTracks {
            times: Vec::with_capacity(picks.len()),
            bodies: model
                .bodies
                .iter()
                .map(|b| BodyTrack { name: b.name.clone(), translations: Vec::new(), rotations: Vec::new() })
                .collect(),
            system_com: Vec::with_capacity(picks.len()),
            size: 0.0,
        };
        for &i in &picks {
            let q = &samples.q[i];
            if let Some(k) = q.iter().position(|x| !x.is_finite()) {
                return Err(VizError::Mismatch(format!(
                    "coordinate `{}` at t = {} is not finite",
                    model.q_names()[k],
                    samples.times[i]
                )));
            }
            tracks.times.push(samples.times[i]);
            let poses = model.body_poses(q);
            for (track, pose) in tracks.bodies.iter_mut().zip(&poses) {
                let mut quat = dcm_to_quat(&pose.rotation);
                if let Some(prev) = track.rotations.last()
                    && (0..4).map(|k| prev[k] * quat[k]).sum::<f64>() < 0.0
                {
                    quat = quat.map(|x| -x);
                }
                track.translations.push(pose.position);
                track.rotations.push(quat);
            }
            let (_, com, _) = model.mass_properties(q);
            tracks.system_com.push(com);
        }
        tracks.size = model_size(model, &samples.q[0]);
        Ok(tracks)
    }

    /// Number of keyframes.
    pub fn len(&self) -> usize {
        self.times.len()
    }
    /// True if there are no keyframes.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Radius of the marker sphere drawn for a body without a shape (m).
    pub fn marker_radius(&self) -> f64 {
        0.04 * self.size
    }
}

/// Sample indices of the keyframes: at most `max_frames`, evenly spaced in
/// index, first and last included, times strictly increasing (of samples at
/// the same time only the first is kept).
fn keyframe_indices(times: &[f64], max_frames: usize) -> Vec<usize> {
    let n = times.len();
    let candidates: Vec<usize> = if n <= max_frames {
        (0..n).collect()
    } else {
        (0..max_frames).map(|k| (k * (n - 1) + (max_frames - 1) / 2) / (max_frames - 1)).collect()
    };
    let mut picks: Vec<usize> = Vec::with_capacity(candidates.len());
    for i in candidates {
        if picks.last().is_none_or(|&p| times[i] > times[p]) {
            picks.push(i);
        }
    }
    picks
}

/// Radius around the system CoM holding every shape (bounding spheres of the
/// shapes, CoM distance of shapeless bodies); 1 m when that is zero.
fn model_size(model: &Model, q: &[f64]) -> f64 {
    let poses = model.body_poses(q);
    let (_, com, _) = model.mass_properties(q);
    let mut size: f64 = 0.0;
    for (body, pose) in model.bodies.iter().zip(&poses) {
        let c = pose.transform_point(body.com);
        let d = ((c[0] - com[0]).powi(2) + (c[1] - com[1]).powi(2) + (c[2] - com[2]).powi(2)).sqrt();
        let r = match body.shape {
            Some(Shape::Box { size }) => 0.5 * (size[0] * size[0] + size[1] * size[1] + size[2] * size[2]).sqrt(),
            Some(Shape::Cylinder { radius, length, .. }) => (radius * radius + 0.25 * length * length).sqrt(),
            Some(Shape::Sphere { radius }) => radius,
            None => 0.0,
        };
        size = size.max(d + r);
    }
    if size > 0.0 && size.is_finite() { size } else { 1.0 }
}

/// A distinct, medium-bright colour for body `i` (linear RGB in [0, 1]).
pub fn body_color(i: usize) -> [f32; 3] {
    const PALETTE: [[f32; 3]; 8] = [
        [0.70, 0.72, 0.78], // grey-blue (usually the bus)
        [0.90, 0.45, 0.10], // orange
        [0.20, 0.60, 0.90], // blue
        [0.30, 0.75, 0.30], // green
        [0.85, 0.25, 0.45], // raspberry
        [0.95, 0.80, 0.20], // yellow
        [0.55, 0.40, 0.85], // violet
        [0.25, 0.80, 0.75], // teal
    ];
    PALETTE[i % PALETTE.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keyframes_are_bounded_and_keep_the_ends() {
        let times: Vec<f64> = (0..10_001).map(|i| i as f64 * 0.01).collect();
        let k = keyframe_indices(&times, 100);
        assert_eq!(k.len(), 100);
        assert_eq!((k[0], *k.last().unwrap()), (0, 10_000));
        assert!(k.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(keyframe_indices(&[0.0, 1.0, 1.0, 2.0], 10), vec![0, 1, 3]);
        assert_eq!(keyframe_indices(&[3.0], 10), vec![0]);
    }
}
