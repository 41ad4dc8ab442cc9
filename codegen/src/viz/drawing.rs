//! What each body is drawn as: coloured triangle meshes in its mechanical
//! frame. Without a [`Visuals`] side file, a body is its `shape` (or a marker
//! sphere); with one, its visual elements: meshes read from their files,
//! scaled, placed and decimated to a total budget, primitives built here.
//! A mesh that cannot be read is a note, and the body is drawn as its
//! inertia-equivalent box instead.

use std::sync::Arc;

use super::mesh::{Mesh, body_mesh};
use super::mesh_file::{RawMesh, decimate, read_mesh};
use super::scene::body_color;
use super::visual::{Geometry, Visual, Visuals};
use crate::model::{Axis, Body, Model, principal_axes, quat_to_matrix};

/// At most this many triangles in one drawing (all meshes together): keeps
/// `animation.glb` and `viewer.html` of a 30-link humanoid well under 20 MB.
pub const TRIANGLE_BUDGET: usize = 200_000;
/// At most this many triangles in one mesh (the viewer indexes with 16 bits).
const MESH_LIMIT: usize = 40_000;

/// One coloured mesh of a body, in the body's mechanical frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Triangles in the body's mechanical frame.
    pub mesh: Mesh,
    /// Linear RGB.
    pub color: [f32; 3],
}

/// The parts of every body of a model (same order as `model.bodies`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Drawing {
    /// Per body (model order), its drawn parts.
    pub bodies: Vec<Vec<Part>>,
}

/// A loaded visual before decimation and placement.
enum Loaded {
    Meshes(Vec<RawMesh>),
    Primitive(Mesh),
}

impl Drawing {
    /// The drawing of `model` from its visuals; notes name the meshes that could not be read.
    pub fn load(model: &Model, visuals: &Visuals) -> (Arc<Drawing>, Vec<String>) {
        let mut notes = Vec::new();
        let mut loaded: Vec<(usize, &Visual, Loaded)> = Vec::new();
        let mut broken = vec![false; model.bodies.len()];
        for v in &visuals.items {
            let Some(b) = model.bodies.iter().position(|b| b.name == v.body) else {
                notes.push(format!("visual of `{}`: the model has no such body; not drawn", v.body));
                continue;
            };
            match load_visual(v) {
                Ok(l) => loaded.push((b, v, l)),
                Err(e) => {
                    notes.push(format!("body `{}`: {e}; drawn as its inertia-equivalent box", v.body));
                    broken[b] = true;
                }
            }
        }
        let total: usize = loaded
            .iter()
            .map(|(_, _, l)| match l {
                Loaded::Meshes(ms) => ms.iter().map(|m| m.triangles.len()).sum(),
                Loaded::Primitive(_) => 0,
            })
            .sum();
        let share = |n: usize| if total <= TRIANGLE_BUDGET { n } else { (n as f64 * TRIANGLE_BUDGET as f64 / total as f64) as usize };
        let mut drawing = Drawing { bodies: vec![Vec::new(); model.bodies.len()] };
        for (b, v, l) in loaded {
            let fallback = v.color.map(|c| [c[0], c[1], c[2]]).unwrap_or(body_color(b));
            match l {
                Loaded::Primitive(mesh) => drawing.bodies[b].push(Part { mesh: place(mesh, v), color: fallback }),
                Loaded::Meshes(ms) => {
                    for m in ms {
                        let target = share(m.triangles.len()).clamp(100, MESH_LIMIT);
                        let small = decimate(&m, target);
                        // The URDF material wins over the file's own colour.
                        let color = v.color.or(small.color).map_or(fallback, |c| [c[0], c[1], c[2]]);
                        let scale = match v.geometry {
                            Geometry::Mesh { scale, .. } => scale,
                            _ => [1.0; 3],
                        };
                        drawing.bodies[b].push(Part { mesh: place(with_normals(&small, scale), v), color });
                    }
                }
            }
        }
        for (b, body) in model.bodies.iter().enumerate() {
            if broken[b]
                && let Some(part) = inertia_box(body, body_color(b))
            {
                drawing.bodies[b].push(part);
            }
            if drawing.bodies[b].is_empty() && !visuals.items.iter().any(|v| v.body == body.name) && body.shape.is_some() {
                drawing.bodies[b].push(Part { mesh: body_mesh(body, 0.0), color: body_color(b) });
            }
        }
        (Arc::new(drawing), notes)
    }
}

fn load_visual(v: &Visual) -> Result<Loaded, String> {
    Ok(match &v.geometry {
        Geometry::Mesh { file, .. } => Loaded::Meshes(read_mesh(file).map_err(|e| format!("mesh {}: {e}", file.display()))?),
        Geometry::Box { size } => Loaded::Primitive(Mesh::cuboid(*size)),
        Geometry::Cylinder { radius, length } => Loaded::Primitive(Mesh::cylinder(*radius, *length, Axis::Z)),
        Geometry::Sphere { radius } => Loaded::Primitive(Mesh::sphere(*radius)),
    })
}

/// The mesh scaled per axis, with area-weighted vertex normals (a negative
/// scale mirrors the mesh, so the winding is turned to stay outward).
fn with_normals(raw: &RawMesh, scale: [f64; 3]) -> Mesh {
    let s = scale.map(|x| x as f32);
    let positions: Vec<[f32; 3]> = raw.positions.iter().map(|p| [p[0] * s[0], p[1] * s[1], p[2] * s[2]]).collect();
    let mirrored = s[0] * s[1] * s[2] < 0.0;
    let mut normals = vec![[0.0f32; 3]; positions.len()];
    let mut indices = Vec::with_capacity(raw.triangles.len() * 3);
    for t in &raw.triangles {
        let [a, b, c] = if mirrored { [t[0], t[2], t[1]] } else { *t };
        let [pa, pb, pc] = [a, b, c].map(|i| positions[i as usize]);
        let u = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
        let w = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
        let n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
        for i in [a, b, c] {
            for k in 0..3 {
                normals[i as usize][k] += n[k];
            }
        }
        indices.extend([a, b, c]);
    }
    for n in &mut normals {
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        *n = if len > 0.0 { n.map(|x| x / len) } else { [0.0, 0.0, 1.0] };
    }
    Mesh { positions, normals, indices }
}

/// The mesh moved from the visual's frame into the body's mechanical frame.
fn place(mut mesh: Mesh, v: &Visual) -> Mesh {
    let r = quat_to_matrix(v.orientation);
    let apply = |p: [f32; 3], with_origin: bool| {
        let q = [0, 1, 2].map(|i| r[i][0] * p[0] as f64 + r[i][1] * p[1] as f64 + r[i][2] * p[2] as f64);
        [0, 1, 2].map(|i| (q[i] + if with_origin { v.origin[i] } else { 0.0 }) as f32)
    };
    for p in &mut mesh.positions {
        *p = apply(*p, true);
    }
    for n in &mut mesh.normals {
        *n = apply(*n, false);
    }
    mesh
}

/// The homogeneous box with the body's mass and inertia, at its CoM along its
/// principal axes (sides `sqrt(6 (I_i + I_j - I_k) / m)`); none for a massless body.
pub fn inertia_box(body: &Body, color: [f32; 3]) -> Option<Part> {
    if body.mass <= 0.0 {
        return None;
    }
    let (moments, orientation) = principal_axes(body.inertia.matrix());
    let sum: f64 = moments.iter().sum();
    let size = moments.map(|i| (6.0 * (sum - 2.0 * i) / body.mass).max(0.0).sqrt());
    let floor = 0.05 * size.iter().fold(0.01_f64, |a, &s| a.max(s));
    let visual = Visual { body: body.name.clone(), geometry: Geometry::Box { size: size.map(|s| s.max(floor)) }, origin: body.com, orientation, color: None };
    Some(Part { mesh: place(Mesh::cuboid(size.map(|s| s.max(floor))), &visual), color })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Inertia;

    #[test]
    fn the_inertia_box_has_the_body_inertia() {
        // box 0.2 x 0.4 x 0.6 of 3 kg: I = m (b^2 + c^2) / 12 ...
        let (a, b, c, m) = (0.2, 0.4, 0.6, 3.0);
        let inertia = Inertia::principal(m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0, m * (a * a + b * b) / 12.0);
        let body = Body { name: "b".into(), mass: m, com: [1.0, 0.0, 0.0], inertia, shape: None };
        let part = inertia_box(&body, [1.0; 3]).unwrap();
        let (lo, hi) = part.mesh.bounds();
        let ext = [0, 1, 2].map(|k| hi[k] - lo[k]);
        assert!((ext[0] - 0.2).abs() < 1e-5 && (ext[1] - 0.4).abs() < 1e-5 && (ext[2] - 0.6).abs() < 1e-5, "{ext:?}");
        assert!((lo[0] + hi[0] - 2.0).abs() < 1e-5);
        let massless = Body { mass: 0.0, inertia: Inertia::principal(0.0, 0.0, 0.0), ..body };
        assert!(inertia_box(&massless, [1.0; 3]).is_none());
    }
}
