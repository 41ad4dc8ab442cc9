//! A URDF link's `<visual>` elements (else its `<collision>` ones) as
//! [`Visual`]s of its body: geometry, pose in the link frame, scale, colour.
//!
//! Mesh file names: `package://NAME/REST` is looked up as `DIR/NAME/REST` for
//! each `--package-dir DIR`, then in the folders above the URDF file (a folder
//! named NAME holding REST: how ROS packages and example-robot-data are laid
//! out); `file://PATH` and plain paths are taken relative to the URDF's folder.
//! A mesh that is not found is a note naming the file, and the link is drawn as
//! the box with its own mass and inertia (the inertia-equivalent box).

use std::path::{Path, PathBuf};

use super::convert::Converter;
use super::urdf::rpy_quat;
use crate::model::principal_axes;
use crate::viz::{Geometry, Visual};

/// Candidate files for a URDF mesh `filename`, in the order they are tried.
pub fn mesh_candidates(filename: &str, urdf_file: &str, package_dirs: &[PathBuf]) -> Vec<PathBuf> {
    let urdf_dir = Path::new(urdf_file).parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    if let Some(rest) = filename.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
        let mut out: Vec<PathBuf> = package_dirs.iter().map(|d| d.join(package).join(inner)).collect();
        out.extend(package_dirs.iter().map(|d| d.join(inner)));
        for ancestor in urdf_dir.ancestors() {
            if ancestor.file_name().is_some_and(|n| n == package) {
                out.push(ancestor.join(inner));
            }
            out.push(ancestor.join(package).join(inner));
        }
        return out;
    }
    let plain = filename.strip_prefix("file://").unwrap_or(filename);
    vec![urdf_dir.join(plain)]
}

/// The colour of a URDF visual: its material's `rgba`, or the robot-level
/// material of that name.
fn material_color(robot: &urdf_rs::Robot, material: Option<&urdf_rs::Material>) -> Option<[f32; 4]> {
    let m = material?;
    let color = m.color.as_ref().or_else(|| robot.materials.iter().find(|r| r.name == m.name)?.color.as_ref())?;
    let c = *color.rgba;
    Some([c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32])
}

/// The visuals of link `l`, carried by the body `body`.
pub(super) fn link_visuals(conv: &mut Converter, l: &urdf_rs::Link, body: &str) -> Vec<Visual> {
    let elements: Vec<(&urdf_rs::Pose, &urdf_rs::Geometry, Option<[f32; 4]>)> = if l.visual.is_empty() {
        l.collision.iter().map(|c| (&c.origin, &c.geometry, None)).collect()
    } else {
        l.visual.iter().map(|v| (&v.origin, &v.geometry, material_color(conv.robot, v.material.as_ref()))).collect()
    };
    let mut out = Vec::new();
    for (origin, geometry, color) in elements {
        let place = |geometry: Geometry| Visual {
            body: body.to_string(),
            geometry,
            origin: *origin.xyz,
            orientation: rpy_quat(*origin.rpy),
            color,
        };
        use urdf_rs::Geometry as G;
        let visual = match geometry {
            G::Box { size } => place(Geometry::Box { size: **size }),
            G::Cylinder { radius, length } => place(Geometry::Cylinder { radius: *radius, length: *length }),
            G::Capsule { radius, length } => place(Geometry::Cylinder { radius: *radius, length: *length + 2.0 * *radius }),
            G::Sphere { radius } => place(Geometry::Sphere { radius: *radius }),
            G::Mesh { filename, scale } => {
                let scale = scale.map_or([1.0; 3], |s| *s);
                let candidates = mesh_candidates(filename, conv.file, &conv.options.package_dirs);
                match candidates.iter().find(|p| p.is_file()) {
                    Some(found) => {
                        let file = std::fs::canonicalize(found).unwrap_or_else(|_| found.clone());
                        place(Geometry::Mesh { file, scale })
                    }
                    None => match inertia_box(body, l, color) {
                        Some(b) => {
                            conv.notes.push(format!(
                                "link `{}`: mesh `{filename}` not found (give its package folder with --package-dir): drawn as its inertia-equivalent box",
                                l.name
                            ));
                            b
                        }
                        None => {
                            conv.notes.push(format!("link `{}`: mesh `{filename}` not found, and the link has no mass: not drawn", l.name));
                            continue;
                        }
                    },
                }
            }
        };
        out.push(visual);
    }
    out
}

/// The homogeneous box with the link's own mass and inertia, at its CoM along
/// its principal axes: sides `a_k = sqrt(6 (I_i + I_j - I_k) / m)`.
fn inertia_box(body: &str, l: &urdf_rs::Link, color: Option<[f32; 4]>) -> Option<Visual> {
    let m = l.inertial.mass.value;
    if m <= 0.0 {
        return None;
    }
    let u = &l.inertial.inertia;
    let i = super::urdf::rotate_tensor(rpy_quat(*l.inertial.origin.rpy), &[[u.ixx, u.ixy, u.ixz], [u.ixy, u.iyy, u.iyz], [u.ixz, u.iyz, u.izz]]);
    let (moments, orientation) = principal_axes(i);
    let sum: f64 = moments.iter().sum();
    let size = moments.map(|ik| (6.0 * (sum - 2.0 * ik) / m).max(0.0).sqrt());
    // A flat or degenerate inertia still gets a visible box.
    let floor = 0.05 * size.iter().fold(0.0_f64, |a, &s| a.max(s)).max(0.01);
    Some(Visual {
        body: body.to_string(),
        geometry: Geometry::Box { size: size.map(|s| s.max(floor)) },
        origin: *l.inertial.origin.xyz,
        orientation,
        color,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn package_paths_are_tried_in_the_package_dirs_then_above_the_urdf() {
        let c = mesh_candidates("package://robot_description/meshes/a.stl", "/x/share/robot_description/urdf/r.urdf", &[PathBuf::from("/pkgs")]);
        assert_eq!(c[0], PathBuf::from("/pkgs/robot_description/meshes/a.stl"));
        assert!(c.contains(&PathBuf::from("/x/share/robot_description/meshes/a.stl")), "{c:?}");
        let c = mesh_candidates("meshes/b.obj", "/x/urdf/r.urdf", &[]);
        assert_eq!(c, vec![PathBuf::from("/x/urdf/meshes/b.obj")]);
        assert_eq!(mesh_candidates("file:///abs/c.dae", "r.urdf", &[]), vec![PathBuf::from("/abs/c.dae")]);
    }
}
