//! Animated glTF 2.0 binary (`.glb`) of a trajectory.
//!
//! Scene: a root node `world` that turns the inertial frame (z up, as the
//! models are usually written) into glTF's y-up convention, with one child
//! node per body. A body node's transform is its mechanical frame F_M in F_I;
//! its mesh is the body's shape in F_M (centred on the CoM). One animation,
//! `trajectory`, has a translation and a rotation channel per body (LINEAR;
//! rotations are our scalar-last quaternions, which is glTF's `[x, y, z, w]`
//! order). Keyframe times are seconds from the first sample.
//!
//! Layout of the binary (glTF 2.0 spec §4.4): 12-byte header, a JSON chunk
//! padded with spaces, a BIN chunk padded with zeros, all 4-byte aligned.

use std::path::{Path, PathBuf};

use gltf_json as json;
use json::validation::{Checked::Valid, USize64};

use super::drawing::Part;
use super::mesh::Mesh;
use super::scene::{AnimationOptions, SceneTracks};
use super::{Samples, VizError, ensure_dir};
use crate::model::Model;

/// File name used by `eomgen animate`.
pub const GLB_FILE_NAME: &str = "animation.glb";

/// `R_x(-90°)` as `[x, y, z, w]`: maps the inertial z axis onto glTF's y (up).
const Z_UP_TO_Y_UP: [f32; 4] = [-std::f32::consts::FRAC_1_SQRT_2, 0.0, 0.0, std::f32::consts::FRAC_1_SQRT_2];

/// Writes `dir/animation.glb` and returns its path.
pub fn write_glb(
    model: &Model,
    samples: &Samples,
    dir: impl AsRef<Path>,
    options: &AnimationOptions,
) -> Result<PathBuf, VizError> {
    let dir = dir.as_ref();
    ensure_dir(dir)?;
    let bytes = glb_bytes(model, samples, options)?;
    let path = dir.join(GLB_FILE_NAME);
    std::fs::write(&path, bytes).map_err(|e| VizError::io(&path, e))?;
    Ok(path)
}

/// The `.glb` file contents.
pub fn glb_bytes(model: &Model, samples: &Samples, options: &AnimationOptions) -> Result<Vec<u8>, VizError> {
    let tracks = SceneTracks::new(model, samples, options)?;
    let mut doc = Document::default();
    let body_nodes = scene_nodes(&mut doc, model, &tracks, options);
    animation(&mut doc, &tracks, &body_nodes);
    doc.finish()
}

/// One node per body (with its mesh, at its first pose) under a `world`
/// node that turns z-up into glTF's y-up; the scene of the document.
fn scene_nodes(doc: &mut Document, model: &Model, tracks: &SceneTracks, options: &AnimationOptions) -> Vec<json::Index<json::Node>> {
    let mut body_nodes = Vec::with_capacity(model.bodies.len());
    for (i, body) in model.bodies.iter().enumerate() {
        let parts = options.parts(model, i, tracks.marker_radius());
        let mesh_index = (!parts.is_empty()).then(|| doc.mesh(&body.name, &parts));
        let track = &tracks.bodies[i];
        let node = doc.root.push(json::Node {
            name: Some(body.name.clone()),
            mesh: mesh_index,
            translation: Some(track.translations[0].map(|x| x as f32)),
            rotation: Some(json::scene::UnitQuaternion(unit_f32(track.rotations[0]))),
            ..Default::default()
        });
        body_nodes.push(node);
    }
    let world = doc.root.push(json::Node {
        name: Some("world".into()),
        rotation: Some(json::scene::UnitQuaternion(Z_UP_TO_Y_UP)),
        children: Some(body_nodes.clone()),
        ..Default::default()
    });
    let scene = doc.root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: Some(model.name.clone()),
        nodes: vec![world],
    });
    doc.root.scene = Some(scene);
    body_nodes
}

/// The animation: one shared time accessor, a translation and a rotation
/// sampler and channel per body.
fn animation(doc: &mut Document, tracks: &SceneTracks, body_nodes: &[json::Index<json::Node>]) {
    let frames = frames_with_increasing_f32_time(&tracks.times);
    let t0 = tracks.times[0];
    let times: Vec<f32> = frames.iter().map(|&k| (tracks.times[k] - t0) as f32).collect();
    let input = doc.accessor_f32(&times, json::accessor::Type::Scalar, true, None);
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for (track, &node) in tracks.bodies.iter().zip(body_nodes) {
        let translations: Vec<f32> =
            frames.iter().flat_map(|&k| track.translations[k].map(|x| x as f32)).collect();
        let rotations: Vec<f32> = frames.iter().flat_map(|&k| unit_f32(track.rotations[k])).collect();
        for (values, ty, property) in [
            (translations, json::accessor::Type::Vec3, json::animation::Property::Translation),
            (rotations, json::accessor::Type::Vec4, json::animation::Property::Rotation),
        ] {
            let output = doc.accessor_f32(&values, ty, false, None);
            let sampler = json::Index::new(samplers.len() as u32);
            samplers.push(json::animation::Sampler {
                extensions: None,
                extras: Default::default(),
                input,
                interpolation: Valid(json::animation::Interpolation::Linear),
                output,
            });
            channels.push(json::animation::Channel {
                sampler,
                target: json::animation::Target { extensions: None, extras: Default::default(), node, path: Valid(property) },
                extensions: None,
                extras: Default::default(),
            });
        }
    }
    doc.root.push(json::Animation {
        extensions: None,
        extras: Default::default(),
        channels,
        name: Some("trajectory".into()),
        samplers,
    });
}

/// Keyframes whose times stay strictly increasing once rounded to f32 (glTF
/// requires strictly increasing inputs; very close samples would collapse).
fn frames_with_increasing_f32_time(times: &[f64]) -> Vec<usize> {
    let t0 = times[0];
    let mut frames: Vec<usize> = Vec::with_capacity(times.len());
    let mut last = f32::NEG_INFINITY;
    for (k, &t) in times.iter().enumerate() {
        let t = (t - t0) as f32;
        if t > last {
            frames.push(k);
            last = t;
        }
    }
    frames
}

/// Quaternion in f32, renormalised after rounding (glTF requires unit rotations).
fn unit_f32(q: [f64; 4]) -> [f32; 4] {
    let n = (q.iter().map(|x| x * x).sum::<f64>()).sqrt();
    if n > 0.0 { q.map(|x| (x / n) as f32) } else { [0.0, 0.0, 0.0, 1.0] }
}

/// A glTF document being built, with its single binary buffer.
#[derive(Default)]
struct Document {
    root: json::Root,
    bin: Vec<u8>,
}

impl Document {
    /// Appends `bytes` as a new buffer view (4-byte aligned).
    fn view(&mut self, bytes: &[u8], target: Option<json::buffer::Target>) -> json::Index<json::buffer::View> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: target.map(Valid),
            extensions: None,
            extras: Default::default(),
        })
    }

    /// A float accessor over `values` (flattened), with min/max when asked
    /// (required for positions and animation inputs).
    fn accessor_f32(
        &mut self,
        values: &[f32],
        ty: json::accessor::Type,
        with_bounds: bool,
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::Accessor> {
        let width = ty.multiplicity();
        let bytes: Vec<u8> = values.iter().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, target);
        let (min, max) = if with_bounds {
            let mut lo = vec![f32::INFINITY; width];
            let mut hi = vec![f32::NEG_INFINITY; width];
            for chunk in values.chunks(width) {
                for (k, &x) in chunk.iter().enumerate() {
                    lo[k] = lo[k].min(x);
                    hi[k] = hi[k].max(x);
                }
            }
            (Some(json::Value::from(lo)), Some(json::Value::from(hi)))
        } else {
            (None, None)
        };
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: Some(USize64(0)),
            count: USize64::from(values.len() / width),
            component_type: Valid(json::accessor::GenericComponentType(json::accessor::ComponentType::F32)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(ty),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// A mesh with one triangle primitive per part, each with a material of its colour.
    fn mesh(&mut self, name: &str, parts: &[Part]) -> json::Index<json::Mesh> {
        let primitives = parts.iter().map(|p| self.primitive(name, &p.mesh, p.color)).collect();
        self.root.push(json::Mesh { extensions: None, extras: Default::default(), name: Some(name.to_owned()), primitives, weights: None })
    }

    /// One triangle primitive with its own material of colour `rgb`.
    fn primitive(&mut self, name: &str, mesh: &Mesh, rgb: [f32; 3]) -> json::mesh::Primitive {
        use json::buffer::Target::{ArrayBuffer, ElementArrayBuffer};
        let flat = |v: &[[f32; 3]]| v.iter().flatten().copied().collect::<Vec<f32>>();
        let positions = self.accessor_f32(&flat(&mesh.positions), json::accessor::Type::Vec3, true, Some(ArrayBuffer));
        let normals = self.accessor_f32(&flat(&mesh.normals), json::accessor::Type::Vec3, false, Some(ArrayBuffer));
        let index_bytes: Vec<u8> = mesh.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let index_view = self.view(&index_bytes, Some(ElementArrayBuffer));
        let indices = self.root.push(json::Accessor {
            buffer_view: Some(index_view),
            byte_offset: Some(USize64(0)),
            count: USize64::from(mesh.indices.len()),
            component_type: Valid(json::accessor::GenericComponentType(json::accessor::ComponentType::U32)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(json::accessor::Type::Scalar),
            min: None,
            max: None,
            name: None,
            normalized: false,
            sparse: None,
        });
        let material = self.root.push(json::Material {
            name: Some(name.to_owned()),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor([rgb[0], rgb[1], rgb[2], 1.0]),
                metallic_factor: json::material::StrengthFactor(0.1),
                roughness_factor: json::material::StrengthFactor(0.6),
                ..Default::default()
            },
            ..Default::default()
        });
        let attributes = [
            (Valid(json::mesh::Semantic::Positions), positions),
            (Valid(json::mesh::Semantic::Normals), normals),
        ]
        .into_iter()
        .collect();
        json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: Default::default(),
            indices: Some(indices),
            material: Some(material),
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        }
    }

    /// The GLB container: header, JSON chunk, BIN chunk.
    fn finish(mut self) -> Result<Vec<u8>, VizError> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.root.push(json::Buffer {
            byte_length: USize64::from(self.bin.len()),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
        self.root.asset = json::Asset {
            generator: Some(format!("eomgen {}", env!("CARGO_PKG_VERSION"))),
            version: "2.0".into(),
            ..Default::default()
        };
        let mut text = json::serialize::to_vec(&self.root).map_err(|e| VizError::Gltf(e.to_string()))?;
        while !text.len().is_multiple_of(4) {
            text.push(b' ');
        }
        let total = 12 + 8 + text.len() + 8 + self.bin.len();
        let total = u32::try_from(total).map_err(|_| VizError::Gltf(format!("{total} bytes exceed the 4 GiB GLB limit")))?;
        let mut out = Vec::with_capacity(total as usize);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&total.to_le_bytes());
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&text);
        out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&self.bin);
        Ok(out)
    }
}
