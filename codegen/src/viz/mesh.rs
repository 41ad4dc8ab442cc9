//! Triangle meshes of the body shapes, with per-vertex normals, in the body's
//! mechanical frame (the shape is centred on the CoM, axes parallel to the
//! mechanical frame: docs/model-format.md). Front faces wind counter-clockwise
//! seen from outside, as glTF and WebGL expect.

use std::f64::consts::PI;

use crate::model::{Axis, Body, Shape};

/// Indexed triangles; `positions` and `normals` have one entry per vertex.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Vertex positions in the body's mechanical frame (m).
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals.
    pub normals: Vec<[f32; 3]>,
    /// Three vertex indices per triangle.
    pub indices: Vec<u32>,
}

/// Segments around a cylinder or a sphere's equator.
const SEGMENTS: usize = 32;
/// Segments from pole to pole of a sphere.
const RINGS: usize = 16;

impl Mesh {
    fn vertex(&mut self, p: [f64; 3], n: [f64; 3]) -> u32 {
        self.positions.push(p.map(|x| x as f32));
        self.normals.push(n.map(|x| x as f32));
        (self.positions.len() - 1) as u32
    }

    /// Axis-aligned box of full side lengths `size`, centred on the origin.
    pub fn cuboid(size: [f64; 3]) -> Mesh {
        let h = size.map(|s| 0.5 * s);
        let mut m = Mesh::default();
        // For each face normal ±e_k, two tangents (u, w) with u × w = normal.
        for k in 0..3 {
            for sign in [1.0, -1.0] {
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                let mut n = [0.0; 3];
                n[k] = sign;
                let corner = |a: f64, b: f64| {
                    let mut p = [0.0; 3];
                    p[k] = sign * h[k];
                    p[i] = a * h[i];
                    p[j] = sign * b * h[j];
                    p
                };
                let base = m.vertex(corner(-1.0, -1.0), n);
                m.vertex(corner(1.0, -1.0), n);
                m.vertex(corner(1.0, 1.0), n);
                m.vertex(corner(-1.0, 1.0), n);
                m.indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            }
        }
        m
    }

    /// Cylinder of `radius` and `length` along `axis`, centred on the origin.
    pub fn cylinder(radius: f64, length: f64, axis: Axis) -> Mesh {
        let half = 0.5 * length;
        let mut m = Mesh::default();
        // Built along z, then the coordinates are permuted cyclically (keeps handedness).
        let place = |p: [f64; 3]| match axis {
            Axis::Z => p,
            Axis::X => [p[2], p[0], p[1]],
            Axis::Y => [p[1], p[2], p[0]],
        };
        let ring = |k: usize| {
            let phi = 2.0 * PI * k as f64 / SEGMENTS as f64;
            (phi.cos(), phi.sin())
        };
        // Side: smooth normals.
        let side = m.positions.len() as u32;
        for k in 0..=SEGMENTS {
            let (c, s) = ring(k);
            m.vertex(place([radius * c, radius * s, -half]), place([c, s, 0.0]));
            m.vertex(place([radius * c, radius * s, half]), place([c, s, 0.0]));
        }
        for k in 0..SEGMENTS as u32 {
            let (b0, t0, b1, t1) = (side + 2 * k, side + 2 * k + 1, side + 2 * k + 2, side + 2 * k + 3);
            m.indices.extend([b0, b1, t1, b0, t1, t0]);
        }
        // Caps: flat normals, fans around a centre vertex.
        for sign in [1.0, -1.0] {
            let n = place([0.0, 0.0, sign]);
            let centre = m.vertex(place([0.0, 0.0, sign * half]), n);
            for k in 0..=SEGMENTS {
                let (c, s) = ring(k);
                m.vertex(place([radius * c, radius * s, sign * half]), n);
            }
            for k in 0..SEGMENTS as u32 {
                let (a, b) = (centre + 1 + k, centre + 2 + k);
                if sign > 0.0 { m.indices.extend([centre, a, b]) } else { m.indices.extend([centre, b, a]) }
            }
        }
        m
    }

    /// UV sphere of `radius` centred on the origin.
    pub fn sphere(radius: f64) -> Mesh {
        let mut m = Mesh::default();
        for r in 0..=RINGS {
            let theta = PI * r as f64 / RINGS as f64; // from +z down to -z
            for k in 0..=SEGMENTS {
                let phi = 2.0 * PI * k as f64 / SEGMENTS as f64;
                let n = [theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()];
                m.vertex(n.map(|x| radius * x), n);
            }
        }
        let row = (SEGMENTS + 1) as u32;
        for r in 0..RINGS as u32 {
            for k in 0..SEGMENTS as u32 {
                let (a, b) = (r * row + k, (r + 1) * row + k);
                m.indices.extend([a, b, b + 1, a, b + 1, a + 1]);
            }
        }
        m
    }

    /// Moves every vertex by `offset`.
    pub fn translated(mut self, offset: [f64; 3]) -> Mesh {
        for p in &mut self.positions {
            for (x, o) in p.iter_mut().zip(offset) {
                *x += o as f32;
            }
        }
        self
    }

    /// Componentwise minimum and maximum of the positions.
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }
}

/// The mesh of `body` in its mechanical frame: its `shape` centred on the
/// CoM, or, without a shape, a sphere of `marker_radius` at the CoM.
pub fn body_mesh(body: &Body, marker_radius: f64) -> Mesh {
    let mesh = match body.shape {
        Some(Shape::Box { size }) => Mesh::cuboid(size),
        Some(Shape::Cylinder { radius, length, axis }) => Mesh::cylinder(radius, length, axis),
        Some(Shape::Sphere { radius }) => Mesh::sphere(radius),
        None => Mesh::sphere(marker_radius),
    };
    mesh.translated(body.com)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }
    fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    }
    fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }

    /// Every triangle is wound counter-clockwise seen from outside: its
    /// geometric normal points along the vertex normals and away from the centre.
    fn assert_outward(m: &Mesh) {
        assert!(!m.indices.is_empty() && m.indices.len().is_multiple_of(3));
        for t in m.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
            let n = cross(sub(b, a), sub(c, a));
            if dot(n, n) < 1e-12 {
                continue; // degenerate triangle at a sphere pole
            }
            let centroid = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
            assert!(dot(n, centroid) > 0.0, "triangle {t:?} faces inwards");
            for &i in t {
                assert!(dot(n, m.normals[i as usize]) > 0.0, "vertex normal disagrees with winding");
            }
        }
        for n in &m.normals {
            assert!((dot(*n, *n) - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn shapes_are_closed_outward_and_sized() {
        let b = Mesh::cuboid([1.0, 2.0, 3.0]);
        assert_outward(&b);
        assert_eq!(b.bounds(), ([-0.5, -1.0, -1.5], [0.5, 1.0, 1.5]));
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            let c = Mesh::cylinder(0.2, 0.1, axis);
            assert_outward(&c);
            let (lo, hi) = c.bounds();
            let k = axis.index();
            assert!((hi[k] - 0.05).abs() < 1e-6 && (lo[k] + 0.05).abs() < 1e-6);
            assert!((hi[(k + 1) % 3] - 0.2).abs() < 1e-6);
        }
        let s = Mesh::sphere(0.5);
        assert_outward(&s);
        let (lo, hi) = s.bounds();
        assert!((hi[2] - 0.5).abs() < 1e-6 && (lo[0] + 0.5).abs() < 1e-6);
    }
}
