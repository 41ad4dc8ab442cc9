//! What a body looks like beyond its `shape`: the visual elements of an
//! imported robot (meshes and primitives at their own poses, scale and
//! colour), kept in a side file next to the model, `NAME.visuals.toml`
//! (docs/model-format.md, "Visuals"). The model file itself stays as the
//! contract defines it; drawings read this file when it is there.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::VizError;

/// The side file's name for a model file: `robot.toml` -> `robot.visuals.toml`.
pub fn visuals_path(model_file: &Path) -> PathBuf {
    let stem = model_file.file_stem().map_or_else(|| "model".into(), |s| s.to_string_lossy().into_owned());
    model_file.with_file_name(format!("{stem}.visuals.toml"))
}

/// Every visual element of a model.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Visuals {
    #[serde(default, rename = "visual")]
    /// Every visual of the model.
    pub items: Vec<Visual>,
}

/// One visual element, fixed in a body's mechanical frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Visual {
    /// The body (of the model file) carrying it.
    pub body: String,
    /// What is drawn.
    pub geometry: Geometry,
    /// Origin of the geometry's frame in the body's mechanical frame (m).
    #[serde(default)]
    pub origin: [f64; 3],
    /// `[qx, qy, qz, qs]` of the geometry's frame w.r.t. the body's mechanical frame.
    #[serde(default = "identity")]
    pub orientation: [f64; 4],
    /// Linear RGBA in [0, 1]; absent: the mesh's own material, else the body's palette colour.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<[f32; 4]>,
}

fn identity() -> [f64; 4] {
    [0.0, 0.0, 0.0, 1.0]
}

/// The geometry in its own frame (URDF conventions: cylinders along z, centred).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Geometry {
    /// A mesh file (STL, OBJ, Collada .dae); relative paths are relative to the side file.
    Mesh {
        /// The mesh file.
        file: PathBuf,
        #[serde(default = "unit_scale")]
        /// Scale per axis.
        scale: [f64; 3],
    },
    /// A box of side lengths `size` (m).
    #[allow(missing_docs)]
    Box { size: [f64; 3] },
    /// A cylinder along z (m).
    #[allow(missing_docs)]
    Cylinder { radius: f64, length: f64 },
    /// A sphere (m).
    #[allow(missing_docs)]
    Sphere { radius: f64 },
}

fn unit_scale() -> [f64; 3] {
    [1.0; 3]
}

impl Visuals {
    /// The side file's text: a comment header, then one `[[visual]]` per element.
    pub fn to_toml(&self, header: &str) -> Result<String, VizError> {
        let body = toml::to_string(self).map_err(|e| VizError::Gltf(format!("writing visuals: {e}")))?;
        let comments: String = header.lines().map(|l| format!("# {l}\n")).collect();
        Ok(format!("{comments}{body}"))
    }

    /// Reads a side file; relative mesh paths become relative to its folder.
    pub fn from_file(path: &Path) -> Result<Visuals, VizError> {
        let text = std::fs::read_to_string(path).map_err(|e| VizError::io(path, e))?;
        let mut visuals: Visuals =
            toml::from_str(&text).map_err(|e| VizError::Mismatch(format!("{}: {e}", path.display())))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        for v in &mut visuals.items {
            if let Geometry::Mesh { file, .. } = &mut v.geometry
                && file.is_relative()
            {
                *file = dir.join(&*file);
            }
        }
        Ok(visuals)
    }
}
