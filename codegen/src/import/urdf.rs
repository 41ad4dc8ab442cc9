//! URDF to model file (`eomgen import robot.urdf`).
//!
//! Frame mapping (docs/model-format.md, "Frames"; URDF: <http://wiki.ros.org/urdf/XML>):
//!
//! - A body's mechanical frame F_M **is** its URDF link frame.
//! - `com` = the `<inertial><origin xyz>`; the URDF inertia is given about the
//!   CoM in the inertial frame, whose axes are the link axes rotated by the
//!   inertial `rpy`: in link axes it is `I = R I' R^T` (tensor transformation
//!   rule; R = R_{link, inertial}).
//! - A URDF joint's `<origin xyz rpy>` places the joint frame (= the child
//!   link frame at zero coordinate) in the parent link frame: so `parent_point`
//!   = xyz, `orientation` = the quaternion of rpy, `child_point` = 0, and
//!   F_JO = the child link frame. The URDF `<axis>` is given in the joint frame,
//!   which is our F_JI (an axis is unchanged by rotation about itself, so it is
//!   also the axis in F_JO = the child frame, as URDF states).
//! - URDF `rpy` is roll-pitch-yaw about the fixed axes x, y, z:
//!   `R = Rz(yaw) Ry(pitch) Rx(roll)`, i.e. the quaternion `qz ⊗ qy ⊗ qx`.
//!   (Numerically this is the thesis's 3-2-1 sequence, thesis §3.2.2.)
//! - Every link becomes a body of its name (a massless root link named `world`
//!   is the inertial frame itself). Links on `fixed` joints are lumped into the
//!   body their fixed chain hangs from (`import::convert`).
//! - Visual elements (meshes, primitives; the `<visual>`s, else the
//!   `<collision>`s) go to the side file of [`crate::viz::Visuals`] ([`super::visuals`]).

use std::collections::HashSet;
use std::fmt;
use std::path::{Path, PathBuf};

use super::convert::{Converter, robot_name};
use super::xml_scan::{MAX_DEPTH, check_depth};
use crate::import::toml_out::{self, Comments, vec_text};
use crate::model::{Axis, Model, ModelErrors, Shape, parse_str, quat_to_matrix};
use crate::viz::Visuals;

/// Where the URDF root link goes.
#[derive(Debug, Clone, Default)]
pub struct UrdfOptions {
    /// Attach the root to `world` with a `free` joint instead of `fixed`.
    pub floating: bool,
    /// Mount the root on a body of another model instead of on `world`.
    pub mount: Option<Mount>,
    /// Position of the URDF root frame in the parent frame (world or the mount body), m.
    pub at: [f64; 3],
    /// Roll, pitch, yaw of the URDF root frame w.r.t. the parent frame (URDF convention), rad.
    pub rpy: [f64; 3],
    /// Model name; default: the robot name in snake_case (`<base>_with_<robot>` when mounted on a model).
    pub name: Option<String>,
    /// Uniform gravity (m/s^2, inertial frame); default: none, or the base model's.
    pub gravity: Option<[f64; 3]>,
    /// What a URDF `<mimic>` joint becomes.
    pub mimic: MimicMode,
    /// Keep each link's own mass on its fixed joint instead of lumping it into
    /// the body the fixed chain hangs from (the model is the same; lumping gives less code).
    pub keep_fixed_links: bool,
    /// Folders where `package://NAME/...` mesh paths are looked up (as `DIR/NAME/...`),
    /// before the folders above the URDF file.
    pub package_dirs: Vec<PathBuf>,
}

/// A URDF `<mimic>` joint (`q = multiplier q_other + offset`): model files have
/// no coupled coordinates, so it becomes one of these.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum MimicMode {
    /// A coordinate and an input of its own (as Pinocchio's URDF parser does by default).
    #[default]
    Independent,
    /// A fixed joint at zero coordinate (e.g. gripper fingers of an arm study).
    Fixed,
    /// An error naming the joint.
    Refuse,
}

/// Mounting the robot on a body of an existing model.
#[derive(Debug, Clone)]
pub struct Mount {
    /// Name of the body carrying the robot.
    pub body: String,
    /// The model holding `body`, and its file name for comments. Without it the
    /// output is a fragment (`[[bodies]]` and `[[joints]]` to append to a model
    /// that has `body`).
    pub base: Option<(Model, String)>,
}

/// The result of an import.
#[derive(Debug, Clone)]
pub struct Imported {
    /// The model file text (a fragment when mounting without a base model).
    pub toml: String,
    /// The model parsed back from the text. For a fragment: the fragment
    /// appended to a placeholder model holding the mount body (as body 0).
    pub model: Model,
    /// What was approximated, merged or ignored (also in the text as comments).
    pub notes: Vec<String>,
    /// The robot's visual elements, for `NAME.visuals.toml` beside the model file.
    pub visuals: Visuals,
}

/// Why a URDF could not be imported.
#[derive(Debug)]
pub enum ImportError {
    /// The file could not be read.
    Read {
        /// The URDF file.
        file: String,
        /// The I/O error.
        message: String,
    },
    /// Not parseable as URDF.
    Urdf {
        /// The URDF file.
        file: String,
        /// The parser's message.
        message: String,
    },
    /// Valid URDF that has no counterpart in a model file.
    Convert {
        /// The URDF file.
        file: String,
        /// Line of the element, when known.
        line: Option<usize>,
        /// What has no counterpart.
        message: String,
        /// What to do about it.
        hint: String,
    },
    /// The generated model file does not validate (e.g. an inertia that is not
    /// positive definite): the text and its problems.
    Invalid {
        /// The URDF file.
        file: String,
        /// The generated model file.
        toml: String,
        /// Its problems.
        errors: Box<ModelErrors>,
    },
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImportError::Read { file, message } => write!(f, "cannot read {file}: {message}"),
            ImportError::Urdf { file, message } => write!(f, "{file}: not a valid URDF: {message}"),
            ImportError::Convert { file, line: Some(line), message, hint } => {
                write!(f, "{file}:{line}: {message}\n  hint: {hint}")
            }
            ImportError::Convert { file, line: None, message, hint } => write!(f, "{file}: {message}\n  hint: {hint}"),
            ImportError::Invalid { file, errors, .. } => {
                write!(f, "{file}: the imported model does not validate:\n{errors}")
            }
        }
    }
}

impl std::error::Error for ImportError {}

impl ImportError {
    pub(super) fn convert(file: &str, line: Option<usize>, message: String, hint: &str) -> ImportError {
        ImportError::Convert { file: file.to_string(), line, message, hint: hint.to_string() }
    }
}

/// Reads a URDF file and converts it (see [`import_urdf_str`]).
pub fn import_urdf_file(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<Imported, ImportError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ImportError::Read { file: file.clone(), message: e.to_string() })?;
    import_urdf_str(&text, &file, options)
}

/// Converts URDF text to a model file; `file` names the source in comments and errors.
pub fn import_urdf_str(text: &str, file: &str, options: &UrdfOptions) -> Result<Imported, ImportError> {
    if let Err((line, depth)) = check_depth(text, MAX_DEPTH) {
        return Err(ImportError::Urdf {
            file: format!("{file}:{line}"),
            message: format!("elements nested {depth} deep (more than {MAX_DEPTH}); a URDF nests a few levels"),
        });
    }
    // `<texture/>` without a filename (icub) is refused by the parser; textures are not drawn.
    let cleaned = text.replace("<texture />", "").replace("<texture/>", "");
    let robot = urdf_rs::read_from_string(&cleaned)
        .map_err(|e| ImportError::Urdf { file: file.to_string(), message: e.to_string() })?;
    Converter::new(&robot, text, file, options)?.run()
}

// ---------------------------------------------------------------------------
// Rotations: scalar-last Hamilton quaternions (docs/model-format.md).

type Quat = [f64; 4];
const IDENTITY_QUAT: Quat = [0.0, 0.0, 0.0, 1.0];

/// Hamilton product `a ⊗ b`, so that `R(a ⊗ b) = R(a) R(b)` (thesis eq. 3.3x, scalar last).
fn quat_mul(a: Quat, b: Quat) -> Quat {
    let [ax, ay, az, aw] = a;
    let [bx, by, bz, bw] = b;
    [
        aw * bx + bw * ax + (ay * bz - az * by),
        aw * by + bw * ay + (az * bx - ax * bz),
        aw * bz + bw * az + (ax * by - ay * bx),
        aw * bw - (ax * bx + ay * by + az * bz),
    ]
}

/// Rotation by `angle` about coordinate axis `i`.
fn axis_quat(i: usize, angle: f64) -> Quat {
    let (s, c) = (angle * 0.5).sin_cos();
    let mut q = [0.0, 0.0, 0.0, c];
    q[i] = s;
    q
}

/// URDF rpy: fixed-axis roll (x), pitch (y), yaw (z): `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy_quat(rpy: [f64; 3]) -> Quat {
    quat_mul(axis_quat(2, rpy[2]), quat_mul(axis_quat(1, rpy[1]), axis_quat(0, rpy[0])))
}

fn rotate(q: Quat, v: [f64; 3]) -> [f64; 3] {
    let r = quat_to_matrix(q);
    [0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

/// A frame F in a reference frame A: `R_{A,F}` as a quaternion and F's origin in A.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Frame {
    pub rotation: Quat,
    pub origin: [f64; 3],
}

impl Frame {
    pub const IDENTITY: Frame = Frame { rotation: IDENTITY_QUAT, origin: [0.0; 3] };

    pub fn from_pose(pose: &urdf_rs::Pose) -> Frame {
        Frame { rotation: rpy_quat(*pose.rpy), origin: *pose.xyz }
    }

    /// `self` is F in A, `inner` is G in F: G in A.
    pub fn then(&self, inner: &Frame) -> Frame {
        let d = rotate(self.rotation, inner.origin);
        Frame {
            rotation: quat_mul(self.rotation, inner.rotation),
            origin: [self.origin[0] + d[0], self.origin[1] + d[1], self.origin[2] + d[2]],
        }
    }
}

/// `R I R^T`, symmetrised (tensor transformation rule): `(R I R^T)_ab = Σ_kl R_ak I_kl R_bl`.
pub(super) fn rotate_tensor(q: Quat, i: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let r = quat_to_matrix(q);
    let entry = |a: usize, b: usize| -> f64 {
        let mut sum = 0.0;
        for (k, row) in i.iter().enumerate() {
            for (l, &i_kl) in row.iter().enumerate() {
                sum += r[a][k] * i_kl * r[b][l];
            }
        }
        sum
    };
    [0, 1, 2].map(|a| [0, 1, 2].map(|b| 0.5 * (entry(a, b) + entry(b, a))))
}

// ---------------------------------------------------------------------------
// Names.

/// URDF names as identifiers: the one identifier module's rules.
pub use crate::ident::{to_identifier as identifier, to_snake_case as snake_case};

/// Hands out unique names: `name`, else `name_2`, `name_3`, ...
#[derive(Default)]
pub(super) struct Names(pub HashSet<String>);

impl Names {
    pub fn take(&mut self, name: String) -> String {
        let mut candidate = name.clone();
        let mut n = 2;
        while self.0.contains(&candidate) {
            candidate = format!("{name}_{n}");
            n += 1;
        }
        self.0.insert(candidate.clone());
        candidate
    }
}

// ---------------------------------------------------------------------------
// Shapes and the output text.

/// The drawing shape: the first primitive collision geometry, else the first
/// primitive visual one. Ours is centred on the CoM with link axes.
pub(super) fn primitive_shape(conv: &mut Converter, l: &urdf_rs::Link, com: [f64; 3], comments: &mut Comments) -> Option<Shape> {
    use urdf_rs::Geometry as G;
    let collisions = l.collision.iter().map(|c| ("collision", &c.origin, &c.geometry));
    let visuals = l.visual.iter().map(|v| ("visual", &v.origin, &v.geometry));
    let all: Vec<_> = collisions.chain(visuals).collect();
    // Meshes are drawn from the visuals side file; `shape` is the primitive one.
    let &(source, origin, geometry) = all.iter().find(|(_, _, g)| !matches!(g, G::Mesh { .. }))?;
    if source == "visual" {
        comments.push("shape from the URDF visual geometry (no primitive collision geometry)".into());
    }
    // R_{link, shape}: which link axis each shape axis lies along (signed permutation), if any.
    let r = quat_to_matrix(rpy_quat(*origin.rpy));
    let along = link_axes_of_shape(&r);
    let perm = along.unwrap_or([0, 1, 2]);
    if along.is_none() {
        note(
        conv,
            comments,
            format!("link `{}`: the {source} shape is rotated (rpy {}) off the link axes; drawn axis-aligned", l.name, vec_text(&*origin.rpy)),
        );
    }
    let d = [0, 1, 2].map(|i| origin.xyz[i] - com[i]);
    if d.iter().any(|x| x.abs() > 1e-12) {
        comments.push(format!(
            "the URDF {source} shape is centred at {} in the link frame; drawn centred on the CoM",
            vec_text(&*origin.xyz)
        ));
    }
    let shape = drawn_shape(geometry, perm, comments)?;
    let sizes_ok = match shape {
        Shape::Box { size } => size.iter().all(|&s| s > 0.0),
        Shape::Cylinder { radius, length, .. } => radius > 0.0 && length > 0.0,
        Shape::Sphere { radius } => radius > 0.0,
    };
    if !sizes_ok {
        note(conv, comments, format!("link `{}`: {source} geometry has a size <= 0: not drawn", l.name));
        return None;
    }
    let more = all.iter().filter(|(s, _, _)| *s == source).count() - 1;
    if more > 0 {
        comments.push(format!("{more} further {source} element(s) of the URDF link not drawn"));
    }
    Some(shape)
}


/// For a rotation `R_{link, shape}` that is a signed permutation, the shape
/// axis that each link axis lies along; `None` for any other rotation.
fn link_axes_of_shape(r: &[[f64; 3]; 3]) -> Option<[usize; 3]> {
    let mut shape_axis_of = [usize::MAX; 3];
    for (i, row) in r.iter().enumerate() {
        if let Some(k) = (0..3).find(|&k| (row[k].abs() - 1.0).abs() < 1e-9) {
            shape_axis_of[i] = k;
        }
    }
    let mut seen = shape_axis_of;
    seen.sort();
    (seen == [0, 1, 2]).then_some(shape_axis_of)
}

/// The primitive `geometry` with its axes permuted by `perm` (link axis `i`
/// along shape axis `perm[i]`); `None` for a mesh.
fn drawn_shape(geometry: &urdf_rs::Geometry, perm: [usize; 3], comments: &mut Comments) -> Option<Shape> {
    use urdf_rs::Geometry as G;
    let axis_of = |shape_axis: usize| match perm.iter().position(|&k| k == shape_axis) {
        Some(0) => Axis::X,
        Some(1) => Axis::Y,
        _ => Axis::Z,
    };
    Some(match geometry {
        G::Box { size } => Shape::Box { size: perm.map(|k| size[k]) },
        G::Cylinder { radius, length } => Shape::Cylinder { radius: *radius, length: *length, axis: axis_of(2) },
        G::Capsule { radius, length } => {
            comments.push("URDF capsule drawn as its enclosing cylinder".into());
            Shape::Cylinder { radius: *radius, length: *length + 2.0 * *radius, axis: axis_of(2) }
        }
        G::Sphere { radius } => Shape::Sphere { radius: *radius },
        G::Mesh { .. } => return None,
    })
}

fn note(conv: &mut Converter, comments: &mut Comments, text: String) {
    conv.notes.push(text.clone());
    comments.push(text);
}

/// Writes the text, parses it back (validation), returns both.
pub(super) fn finish(conv: Converter) -> Result<Imported, ImportError> {
    let visuals = Visuals { items: conv.visuals.clone() };
    let mount_body = conv.options.mount.as_ref().map_or("world", |m| m.body.as_str()).to_string();
    let robot_name = robot_name(conv.robot);
    let base = conv.options.mount.as_ref().and_then(|m| m.base.as_ref());
    let (name, description) = name_and_description(conv.options.name.as_deref(), base.map(|(b, _)| b), robot_name, &mount_body);
    let gravity = conv.options.gravity.unwrap_or(base.map_or([0.0; 3], |(b, _)| b.gravity));
    let file_name = Path::new(conv.file).file_name().map_or(conv.file.to_string(), |f| f.to_string_lossy().into_owned());
    let mut header = header_lines(&file_name, robot_name, base.map(|(_, f)| f.as_str()), &conv.notes);
    let mut body_comments = conv.body_comments;
    if conv.first_body > 0 && conv.first_body < conv.bodies.len() {
        body_comments[conv.first_body].insert(0, format!("--- the URDF robot `{robot_name}` from {file_name} ---"));
    }
    let model = Model {
        name,
        description,
        gravity,
        // A mount model's central field stays, unless `--gravity` replaces it.
        central_gravity: if conv.options.gravity.is_none() { base.and_then(|(b, _)| b.central_gravity) } else { None },
        bodies: conv.bodies,
        joints: conv.joints,
        loads: base.map_or(Vec::new(), |(b, _)| b.loads.clone()),
        symbolic: base.map_or(Vec::new(), |(b, _)| b.symbolic.clone()),
        initial: base.map_or(Vec::new(), |(b, _)| b.initial.clone()),
    };
    let full = toml_out::model_to_toml(&model, &header, &body_comments, &conv.joint_comments);
    let fragment = conv.options.mount.as_ref().is_some_and(|m| m.base.is_none());
    let toml = if fragment {
        header.push(format!("Fragment: append to a model file that has the body `{mount_body}`."));
        let comments = WrittenComments { header: &header, bodies: &body_comments, joints: &conv.joint_comments };
        fragment_toml(&model, &comments, conv.first_body, conv.first_joint)
    } else {
        full.clone()
    };
    let generated = format!("<{} imported>", conv.file);
    let parsed = parse_str(&full, &generated)
        .map_err(|errors| ImportError::Invalid { file: conv.file.to_string(), toml: full.clone(), errors: Box::new(errors) })?;
    Ok(Imported { toml, model: parsed, notes: conv.notes, visuals })
}

/// The model's name (`--name`, else from the mount model and the robot) and description.
fn name_and_description(name: Option<&str>, base: Option<&Model>, robot_name: &str, mount_body: &str) -> (String, String) {
    let name = match (name, base) {
        (Some(n), _) => n.to_string(),
        (None, Some(b)) => format!("{}_with_{}", b.name, snake_case(robot_name, "robot")),
        (None, None) => snake_case(robot_name, "robot"),
    };
    let description = match base {
        Some(b) if !b.description.is_empty() => {
            format!("{}; with the URDF robot `{robot_name}` mounted on `{mount_body}`", b.description)
        }
        Some(_) => format!("With the URDF robot `{robot_name}` mounted on `{mount_body}`"),
        None => format!("Imported from the URDF robot `{robot_name}`"),
    };
    (name, description)
}

/// The comment at the top of the written file: where it comes from, how the
/// URDF's frames map to the model's, and the notes on the root and massless links.
fn header_lines(file_name: &str, robot_name: &str, base_file: Option<&str>, notes: &[String]) -> Vec<String> {
    let mut header = vec![
        format!("Generated by `eomgen import` from {file_name} (URDF robot `{robot_name}`)."),
        "Frames: a body's mechanical frame is its URDF link frame; com = the URDF inertial origin;".to_string(),
        "inertia = the URDF inertia about the CoM, rotated by the inertial rpy into link axes (R I R^T);".to_string(),
        "joints: parent_point / orientation = the URDF joint origin xyz / rpy (R = Rz(yaw) Ry(pitch) Rx(roll)),".to_string(),
        "child_point = 0, axis = the URDF axis (in the joint frame F_JI).".to_string(),
        "Every URDF link is a body; a link on a fixed joint is massless here, its mass lumped (parallel-axis".to_string(),
        "theorem) into the body its chain of fixed joints hangs from, whose comment lists it.".to_string(),
    ];
    if let Some(base_file) = base_file {
        header.push(format!("Bodies and joints before the robot's are copied from {base_file}."));
    }
    header.extend(notes.iter().filter(|n| n.starts_with("URDF root link") || n.starts_with("massless link")).cloned());
    header
}

/// The comments written with a model: the file's header and one list per body and per joint.
struct WrittenComments<'a> {
    header: &'a [String],
    bodies: &'a [Vec<String>],
    joints: &'a [Vec<String>],
}

/// Only the robot's entries (bodies from `first_body`, joints from
/// `first_joint`), to append to the user's model.
fn fragment_toml(model: &Model, comments: &WrittenComments<'_>, first_body: usize, first_joint: usize) -> String {
    let mut out = String::new();
    toml_out::comment_lines(&mut out, comments.header);
    for (body, c) in model.bodies.iter().zip(comments.bodies).skip(first_body) {
        toml_out::write_body(&mut out, body, c);
    }
    for i in first_joint..model.joints.len() {
        let j = &model.joints[i];
        toml_out::write_joint(&mut out, j, toml_out::parent_name(model, j.parent), &model.bodies[j.child].name, &comments.joints[i]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{JointKind, Parent};

    #[test]
    fn rpy_is_fixed_axis_roll_pitch_yaw() {
        let (r, p, y) = (0.3, -0.7, 1.9);
        let m = quat_to_matrix(rpy_quat([r, p, y]));
        // R = Rz(y) Ry(p) Rx(r), element by element (ROS / URDF convention)
        let (sr, cr, sp, cp, sy, cy) = (r.sin(), r.cos(), p.sin(), p.cos(), y.sin(), y.cos());
        let expect = [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ];
        for i in 0..3 {
            for j in 0..3 {
                assert!((m[i][j] - expect[i][j]).abs() < 1e-15, "{i}{j}");
            }
        }
    }

    #[test]
    fn names_become_identifiers() {
        assert_eq!(identifier("Link1", "link"), "link1");
        assert_eq!(identifier("shoulderPan-joint", "joint"), "shoulder_pan_joint");
        assert_eq!(identifier("2nd", "link"), "link_2nd");
        assert_eq!(identifier("type", "joint"), "type_joint");
        assert_eq!(identifier("---", "link"), "link");
        assert_eq!(identifier("Ωmega", "link"), "_mega");
        assert_eq!(snake_case("My Robot__v2_", "robot"), "my_robot_v2");
        assert_eq!(snake_case("_", "robot"), "robot");
        assert_eq!(snake_case("UR5e", "robot"), "ur5e");
        for s in ["Link1", "2nd", "type", "a.b/c", "Ωmega", "_"] {
            assert!(crate::model::is_identifier(&identifier(s, "link")), "{s}");
            assert!(crate::model::is_snake_case(&snake_case(s, "robot")), "{s}");
        }
    }

    #[test]
    fn unique_names() {
        let mut n = Names::default();
        assert_eq!(n.take("a".into()), "a");
        assert_eq!(n.take("a".into()), "a_2");
        assert_eq!(n.take("a".into()), "a_3");
    }

    fn import(src: &str) -> Result<Imported, ImportError> {
        import_urdf_str(src, "t.urdf", &UrdfOptions::default())
    }

    const LINK: &str = r#"<inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>"#;

    #[test]
    fn unsupported_structures_are_clear_errors() {
        let two = format!(r#"<robot name="r"><link name="a">{LINK}</link><link name="b">{LINK}</link>
            <joint name="j" type="planar"><parent link="a"/><child link="b"/></joint></robot>"#);
        let e = import(&two).unwrap_err().to_string();
        assert!(e.contains("planar"), "{e}");
        let e = import(&two.replace("planar", "floating")).unwrap_err().to_string();
        assert!(e.contains("floating") && e.contains("--floating"), "{e}");
        let roots = format!(r#"<robot name="r"><link name="a">{LINK}</link><link name="b">{LINK}</link></robot>"#);
        assert!(import(&roots).unwrap_err().to_string().contains("2 root links"));
        let massless = format!(r#"<robot name="r"><link name="a">{LINK}</link><link name="b"/>
            <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#);
        let e = import(&massless).unwrap_err().to_string();
        assert!(e.contains("body `b` has mass 0, but revolute joint `j` moves it"), "{e}");
        assert!(matches!(import("<robot name=\"r\"><link"), Err(ImportError::Urdf { .. })));
        let bad_inertia = r#"<robot name="r"><link name="a"><inertial><mass value="1"/>
            <inertia ixx="1" iyy="1" izz="3" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>"#;
        let e = import(bad_inertia).unwrap_err();
        assert!(matches!(e, ImportError::Invalid { .. }) && e.to_string().contains("triangle"), "{e}");
    }

    #[test]
    fn single_massive_link_is_fixed_to_world() {
        let out = import(&format!(r#"<robot name="Solo Bot"><link name="Base">{LINK}</link></robot>"#)).unwrap();
        assert_eq!(out.model.name, "solo_bot");
        assert_eq!(out.model.bodies[0].name, "base");
        assert_eq!(out.model.joints[0].kind, JointKind::Fixed);
        assert_eq!(out.model.joints[0].parent, Parent::World);
        assert!(out.toml.contains("# URDF link `Base`"), "{}", out.toml);
    }

    #[test]
    fn bad_values_and_names_are_located_errors() {
        let two = format!(
            "<robot name=\"r\">\n<link name=\"a\">{LINK}</link>\n<link name=\"b\">{LINK}</link>\n<link name=\"c\">{LINK}</link>\n\
             <joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/><dynamics damping=\"-0.5\"/></joint>\n\
             <joint name=\"k\" type=\"continuous\"><parent link=\"b\"/><child link=\"c\"/></joint>\n</robot>"
        );
        let e = import(&two).unwrap_err().to_string();
        assert!(e.starts_with("t.urdf:5: joint `j`: <dynamics damping=\"-0.5\"> is negative"), "{e}");
        let e = import(&two.replace("damping=\"-0.5\"", "friction=\"-1\"")).unwrap_err().to_string();
        assert!(e.contains("t.urdf:5:") && e.contains("friction"), "{e}");
        let dup = two.replace("damping=\"-0.5\"", "damping=\"0.5\"").replace("name=\"k\"", "name=\"j\"");
        let e = import(&dup).unwrap_err().to_string();
        assert!(e.starts_with("t.urdf:5: joint `j` is defined twice"), "{e}");
        let deep = format!("<robot name=\"r\">{}{}</robot>", "<a>".repeat(30_000), "</a>".repeat(30_000));
        assert!(import(&deep).unwrap_err().to_string().contains("nested"));
    }

    #[test]
    fn mimic_joints_are_independent_fixed_or_refused() {
        let src = format!(
            "<robot name=\"r\"><link name=\"a\">{LINK}</link><link name=\"b\">{LINK}</link><link name=\"c\">{LINK}</link>\
             <joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/></joint>\
             <joint name=\"k\" type=\"continuous\"><parent link=\"a\"/><child link=\"c\"/><mimic joint=\"j\" multiplier=\"-1\"/></joint></robot>"
        );
        let with = |mimic| import_urdf_str(&src, "t.urdf", &UrdfOptions { mimic, ..UrdfOptions::default() });
        assert_eq!(with(MimicMode::Independent).unwrap().model.nv(), 2);
        let fixed = with(MimicMode::Fixed).unwrap();
        assert_eq!(fixed.model.nv(), 1);
        assert!(fixed.notes.iter().any(|n| n.contains("mimics `j`")));
        let e = with(MimicMode::Refuse).unwrap_err().to_string();
        assert!(e.contains("joint `k` mimics joint `j`"), "{e}");
    }

    #[test]
    fn fixed_links_are_lumped_and_kept_as_frames() {
        // b (1 kg point mass at x = 2 of its frame, itself at z = 1 in a) is fixed to a.
        let src = format!(
            "<robot name=\"r\"><link name=\"a\">{LINK}</link><link name=\"b\"><inertial><origin xyz=\"2 0 0\"/><mass value=\"1\"/>\
             <inertia ixx=\"0\" iyy=\"0\" izz=\"0\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\
             <link name=\"sensor\"/>\
             <joint name=\"f\" type=\"fixed\"><origin xyz=\"0 0 1\"/><parent link=\"a\"/><child link=\"b\"/></joint>\
             <joint name=\"s\" type=\"fixed\"><parent link=\"b\"/><child link=\"sensor\"/></joint></robot>"
        );
        let m = import(&src).unwrap().model;
        let names: Vec<&str> = m.bodies.iter().map(|b| b.name.as_str()).collect();
        assert_eq!(names, ["a", "b", "sensor"]);
        let a = &m.bodies[0];
        assert_eq!(a.mass, 2.0);
        assert_eq!(a.com, [1.0, 0.0, 0.5]);
        // 1 + (1 * 1 / 2) (|r|^2 - r r^T), r = (2, 0, 1)
        let i = a.inertia.matrix();
        let expect = [[1.5, 0.0, -1.0], [0.0, 3.5, 0.0], [-1.0, 0.0, 3.0]];
        for r in 0..3 {
            for c in 0..3 {
                assert!((i[r][c] - expect[r][c]).abs() < 1e-15, "{i:?}");
            }
        }
        assert_eq!((m.bodies[1].mass, m.bodies[2].mass), (0.0, 0.0));
        let kept = import_urdf_str(&src, "t.urdf", &UrdfOptions { keep_fixed_links: true, ..UrdfOptions::default() }).unwrap().model;
        assert_eq!((kept.bodies[0].mass, kept.bodies[1].mass), (1.0, 1.0));
    }

    #[test]
    fn massless_root_floats_with_what_is_fixed_to_it() {
        let src = format!(
            "<robot name=\"r\"><link name=\"base\"/><link name=\"trunk\">{LINK}</link>\
             <joint name=\"f\" type=\"fixed\"><parent link=\"base\"/><child link=\"trunk\"/></joint></robot>"
        );
        let floating = UrdfOptions { floating: true, ..UrdfOptions::default() };
        let m = import_urdf_str(&src, "t.urdf", &floating).unwrap().model;
        assert_eq!((m.joints[0].kind, m.bodies[m.joints[0].child].name.as_str()), (JointKind::Free, "base"));
        assert_eq!(m.bodies[0].mass, 1.0);
        let empty = src.replace(LINK, "");
        let e = import_urdf_str(&empty, "t.urdf", &floating).unwrap_err().to_string();
        assert!(e.contains("t.urdf:1:") && e.contains("have no mass"), "{e}");
    }
}
