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
//! - Links without mass (e.g. a `world` or `base_link` frame): the root link
//!   becomes the attachment frame itself (world, or the mount point); a
//!   massless link on a `fixed` joint is merged into its parent's frame by
//!   composing the transforms; a massless link on a moving joint is an error.

use std::collections::{HashMap, HashSet};
use std::fmt;
use std::path::Path;

use crate::import::toml_out::{self, Comments, num, vec_text};
use crate::model::{
    Axis, Body, Inertia, Joint, JointKind, Model, ModelErrors, Parent, Shape, Spring, is_identifier,
    is_snake_case, parse_str, quat_to_matrix,
};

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
            ImportError::Convert { file, message, hint } => write!(f, "{file}: {message}\n  hint: {hint}"),
            ImportError::Invalid { file, errors, .. } => {
                write!(f, "{file}: the imported model does not validate:\n{errors}")
            }
        }
    }
}

impl std::error::Error for ImportError {}

/// Reads a URDF file and converts it (see [`import_urdf_str`]).
pub fn import_urdf_file(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<Imported, ImportError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ImportError::Read { file: file.clone(), message: e.to_string() })?;
    import_urdf_str(&text, &file, options)
}

/// Converts URDF text to a model file; `file` names the source in comments and errors.
pub fn import_urdf_str(text: &str, file: &str, options: &UrdfOptions) -> Result<Imported, ImportError> {
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| ImportError::Urdf { file: file.to_string(), message: e.to_string() })?;
    Converter::new(&robot, file, options)?.run()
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
struct Frame {
    rotation: Quat,
    origin: [f64; 3],
}

impl Frame {
    const IDENTITY: Frame = Frame { rotation: IDENTITY_QUAT, origin: [0.0; 3] };

    fn from_pose(pose: &urdf_rs::Pose) -> Frame {
        Frame { rotation: rpy_quat(*pose.rpy), origin: *pose.xyz }
    }

    /// `self` is F in A, `inner` is G in F: G in A.
    fn then(&self, inner: &Frame) -> Frame {
        let d = rotate(self.rotation, inner.origin);
        Frame {
            rotation: quat_mul(self.rotation, inner.rotation),
            origin: [self.origin[0] + d[0], self.origin[1] + d[1], self.origin[2] + d[2]],
        }
    }
}

/// `R I R^T`, symmetrised (tensor transformation rule): `(R I R^T)_ab = Σ_kl R_ak I_kl R_bl`.
fn rotate_tensor(q: Quat, i: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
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

/// A URDF name as an identifier `[a-z_][a-z0-9_]*` (CamelCase split at
/// lower-to-upper changes; other characters become `_`); `fallback` when
/// nothing is left, `<fallback>_` before a leading digit, `_<fallback>` after a
/// Rust keyword.
pub fn identifier(raw: &str, fallback: &str) -> String {
    let mut s = String::with_capacity(raw.len());
    let mut prev_lower = false;
    for c in raw.chars() {
        if c.is_ascii_uppercase() {
            if prev_lower {
                s.push('_');
            }
            s.push(c.to_ascii_lowercase());
            prev_lower = false;
        } else if c.is_ascii_lowercase() || c.is_ascii_digit() {
            s.push(c);
            prev_lower = c.is_ascii_lowercase() || c.is_ascii_digit();
        } else {
            s.push('_');
            prev_lower = false;
        }
    }
    if s.chars().all(|c| c == '_') {
        return fallback.to_string();
    }
    if s.starts_with(|c: char| c.is_ascii_digit()) {
        s = format!("{fallback}_{s}");
    }
    if !is_identifier(&s) {
        s = format!("{s}_{fallback}");
    }
    s
}

/// A name as snake_case (`is_snake_case`): lowercase words joined by single underscores.
pub fn snake_case(raw: &str, fallback: &str) -> String {
    let id = identifier(raw, fallback);
    let words: Vec<&str> = id.split('_').filter(|w| !w.is_empty()).collect();
    let mut s = words.join("_");
    if s.is_empty() {
        s = fallback.to_string();
    }
    if s.starts_with(|c: char| c.is_ascii_digit()) {
        s = format!("{fallback}_{s}");
    }
    if !is_snake_case(&s) {
        s = format!("{s}_{fallback}");
    }
    s
}

/// Hands out unique names: `name`, else `name_2`, `name_3`, ...
#[derive(Default)]
struct Names(HashSet<String>);

impl Names {
    fn take(&mut self, name: String) -> String {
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
// The conversion.

/// Where a URDF link's frame is in the output: fixed in `anchor` (world or a
/// body's mechanical frame) at `frame`.
#[derive(Debug, Clone, Copy)]
struct Placement {
    anchor: Parent,
    frame: Frame,
}

struct Converter<'a> {
    robot: &'a urdf_rs::Robot,
    file: &'a str,
    options: &'a UrdfOptions,
    link_index: HashMap<&'a str, usize>,
    /// Joints (URDF indices) by parent link, in URDF order.
    child_joints: Vec<Vec<usize>>,
    root: usize,
    /// Bodies and joints of the output: those of the base model (or the
    /// placeholder mount body) first, then the robot's from `first_body` / `first_joint`.
    bodies: Vec<Body>,
    joints: Vec<Joint>,
    first_body: usize,
    first_joint: usize,
    body_comments: Vec<Comments>,
    joint_comments: Vec<Comments>,
    body_names: Names,
    joint_names: Names,
    /// Where the robot's root attaches: world or the mount body.
    attach: Parent,
    notes: Vec<String>,
}

/// The mount body of a fragment import: stands in for the user's body while validating.
const PLACEHOLDER_MASS: f64 = 1.0;

impl<'a> Converter<'a> {
    fn new(robot: &'a urdf_rs::Robot, file: &'a str, options: &'a UrdfOptions) -> Result<Self, ImportError> {
        let err = |message: String, hint: &str| ImportError::Convert { file: file.to_string(), message, hint: hint.to_string() };
        if options.floating && options.mount.is_some() {
            return Err(err("a floating base cannot also be mounted".into(), "use either --floating or --mount"));
        }
        if options.floating && (options.at != [0.0; 3] || options.rpy != [0.0; 3]) {
            return Err(err(
                "--at / --rpy place a fixed root; a floating root starts where [initial] puts it".into(),
                "drop --at / --rpy with --floating",
            ));
        }
        if !options.at.iter().chain(&options.rpy).all(|x| x.is_finite()) {
            return Err(err("--at / --rpy must be finite numbers".into(), "e.g. --at 0.5,0,0"));
        }
        if robot.links.is_empty() {
            return Err(err("the URDF has no links".into(), "a URDF robot needs at least one <link>"));
        }

        // Links by name, joints by parent, the single root.
        let mut link_index = HashMap::new();
        for (i, link) in robot.links.iter().enumerate() {
            if link_index.insert(link.name.as_str(), i).is_some() {
                return Err(err(format!("link `{}` is defined twice", link.name), "link names must be unique"));
            }
        }
        let mut child_joints = vec![Vec::new(); robot.links.len()];
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        for (j, joint) in robot.joints.iter().enumerate() {
            let find = |name: &str, role: &str| {
                link_index.get(name).copied().ok_or_else(|| {
                    err(
                        format!("joint `{}`: {role} link `{name}` is not defined", joint.name),
                        "every joint's <parent link> and <child link> must name a <link>",
                    )
                })
            };
            let parent = find(&joint.parent.link, "parent")?;
            let child = find(&joint.child.link, "child")?;
            if let Some(other) = parent_joint[child] {
                return Err(err(
                    format!(
                        "link `{}` is the child of two joints (`{}` and `{}`)",
                        joint.child.link, robot.joints[other].name, joint.name
                    ),
                    "a URDF robot is a tree: closed kinematic loops are not supported",
                ));
            }
            parent_joint[child] = Some(j);
            child_joints[parent].push(j);
        }
        let roots: Vec<usize> = (0..robot.links.len()).filter(|&l| parent_joint[l].is_none()).collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => return Err(err("every link is a child of a joint: the joints form a loop".into(), "a URDF robot is a tree with one root link")),
            many => {
                let names: Vec<String> = many.iter().map(|&l| format!("`{}`", robot.links[l].name)).collect();
                return Err(err(
                    format!("the URDF has {} root links ({}); it must be one tree", many.len(), names.join(", ")),
                    "connect the extra root links with joints (e.g. `fixed`) or remove them",
                ));
            }
        };

        let mut conv = Converter {
            robot,
            file,
            options,
            link_index,
            child_joints,
            root,
            bodies: Vec::new(),
            joints: Vec::new(),
            first_body: 0,
            first_joint: 0,
            body_comments: Vec::new(),
            joint_comments: Vec::new(),
            body_names: Names::default(),
            joint_names: Names::default(),
            attach: Parent::World,
            notes: Vec::new(),
        };
        conv.body_names.0.insert("world".into());

        // The mount body: from the base model, or a placeholder for a fragment.
        if let Some(mount) = &options.mount {
            match &mount.base {
                Some((base, base_file)) => {
                    let Some(id) = base.bodies.iter().position(|b| b.name == mount.body) else {
                        let names: Vec<&str> = base.bodies.iter().map(|b| b.name.as_str()).collect();
                        return Err(err(
                            format!("{base_file} has no body `{}` to mount on", mount.body),
                            &format!("its bodies are: {}", names.join(", ")),
                        ));
                    };
                    conv.bodies = base.bodies.clone();
                    conv.joints = base.joints.clone();
                    conv.attach = Parent::Body(id);
                }
                None => {
                    if !is_identifier(&mount.body) {
                        return Err(err(format!("`{}` is not a body name", mount.body), "body names are identifiers [a-z_][a-z0-9_]*"));
                    }
                    conv.bodies.push(Body {
                        name: mount.body.clone(),
                        mass: PLACEHOLDER_MASS,
                        com: [0.0; 3],
                        inertia: Inertia::principal(1.0, 1.0, 1.0),
                        shape: None,
                    });
                    conv.joints.push(Joint {
                        name: "placeholder_base".into(),
                        kind: JointKind::Free,
                        parent: Parent::World,
                        child: 0,
                        parent_point: [0.0; 3],
                        child_point: [0.0; 3],
                        axis: [0.0, 0.0, 1.0],
                        orientation: IDENTITY_QUAT,
                        actuated: false,
                        spring: None,
                    });
                    conv.attach = Parent::Body(0);
                }
            }
            for b in &conv.bodies {
                conv.body_names.0.insert(b.name.clone());
            }
            for j in &conv.joints {
                conv.joint_names.0.insert(j.name.clone());
            }
        }
        conv.first_body = conv.bodies.len();
        conv.first_joint = conv.joints.len();
        conv.body_comments = vec![Vec::new(); conv.first_body];
        conv.joint_comments = vec![Vec::new(); conv.first_joint];
        Ok(conv)
    }

    fn error(&self, message: String, hint: impl Into<String>) -> ImportError {
        ImportError::Convert { file: self.file.to_string(), message, hint: hint.into() }
    }

    fn note(&mut self, comments: &mut Comments, text: String) {
        self.notes.push(text.clone());
        comments.push(text);
    }

    fn attach_name(&self) -> String {
        match self.attach {
            Parent::World => "world".into(),
            Parent::Body(b) => format!("body `{}`", self.bodies[b].name),
        }
    }

    fn run(mut self) -> Result<Imported, ImportError> {
        self.check_finite()?;
        let robot = self.robot;
        let root_link = &robot.links[self.root];
        let root_frame = Frame { rotation: rpy_quat(self.options.rpy), origin: self.options.at };
        let mut placement: Vec<Option<Placement>> = vec![None; robot.links.len()];

        // The root link.
        let root_mass = root_link.inertial.mass.value;
        if root_mass < 0.0 {
            return Err(self.error(format!("link `{}` has negative mass {root_mass}", root_link.name), "masses are >= 0 kg"));
        }
        if root_mass == 0.0 {
            if self.options.floating {
                return Err(self.error(
                    format!("the root link `{}` has no mass, so it cannot be the free-floating base", root_link.name),
                    "give the root link an <inertial>, or make the massive base link the URDF root",
                ));
            }
            placement[self.root] = Some(Placement { anchor: self.attach, frame: root_frame });
            let text = format!(
                "URDF root link `{}` has no mass: its frame is fixed to {} (at {}, rpy {}), and its child joints attach there",
                root_link.name,
                self.attach_name(),
                vec_text(&root_frame.origin),
                vec_text(&self.options.rpy)
            );
            self.notes.push(text);
        } else {
            let (body, comments) = self.body(self.root)?;
            let kind = if self.options.floating { JointKind::Free } else { JointKind::Fixed };
            let name = self.joint_names.take(format!("{}_{}", body.name, if self.options.floating { "free" } else { "mount" }));
            let id = self.bodies.len();
            let mut jc = Comments::new();
            match (self.options.floating, &self.options.mount) {
                (true, _) => jc.push(format!("URDF root link `{}` floats freely (--floating)", root_link.name)),
                (false, Some(m)) => jc.push(format!(
                    "URDF root link `{}` mounted on `{}` at {} (rpy {}) in its mechanical frame",
                    root_link.name,
                    m.body,
                    vec_text(&root_frame.origin),
                    vec_text(&self.options.rpy)
                )),
                (false, None) => jc.push(format!("URDF root link `{}` fixed to world (use --floating for a free base)", root_link.name)),
            }
            self.push_body(body, comments);
            self.push_joint(
                Joint {
                    name,
                    kind,
                    parent: self.attach,
                    child: id,
                    parent_point: root_frame.origin,
                    child_point: [0.0; 3],
                    axis: [0.0, 0.0, 1.0],
                    orientation: root_frame.rotation,
                    actuated: false,
                    spring: None,
                },
                jc,
            );
            placement[self.root] = Some(Placement { anchor: Parent::Body(id), frame: Frame::IDENTITY });
        }

        // Depth-first over the tree, children in URDF order, so parents come first.
        let mut stack: Vec<usize> = self.child_joints[self.root].iter().rev().copied().collect();
        while let Some(j) = stack.pop() {
            let urdf_joint = &robot.joints[j];
            let parent = self.link_index[urdf_joint.parent.link.as_str()];
            let child = self.link_index[urdf_joint.child.link.as_str()];
            let Some(parent_place) = placement[parent] else {
                return Err(self.error(format!("joint `{}` is reached before its parent link", urdf_joint.name), "report this: the URDF tree walk is broken"));
            };
            placement[child] = Some(self.joint(j, parent_place)?);
            stack.extend(self.child_joints[child].iter().rev().copied());
        }
        let unreached: Vec<String> =
            (0..robot.links.len()).filter(|&l| placement[l].is_none()).map(|l| format!("`{}`", robot.links[l].name)).collect();
        if !unreached.is_empty() {
            return Err(self.error(
                format!("links not connected to the root `{}`: {}", root_link.name, unreached.join(", ")),
                "a URDF robot is one tree; these links form a loop among themselves",
            ));
        }
        if self.bodies.len() == self.first_body {
            return Err(self.error("the URDF has no link with mass".into(), "give the links <inertial> elements"));
        }
        self.finish()
    }

    fn push_body(&mut self, body: Body, comments: Comments) {
        self.bodies.push(body);
        self.body_comments.push(comments);
    }

    fn push_joint(&mut self, joint: Joint, comments: Comments) {
        self.joints.push(joint);
        self.joint_comments.push(comments);
    }

    /// Converts URDF joint `j` whose parent link sits at `parent`: adds the child
    /// body and the joint, or merges a massless child on a fixed joint.
    fn joint(&mut self, j: usize, parent: Placement) -> Result<Placement, ImportError> {
        let robot = self.robot;
        let uj = &robot.joints[j];
        let child = self.link_index[uj.child.link.as_str()];
        let child_link = &robot.links[child];
        // F_JI (= the child link frame at zero coordinate) in the anchor's frame.
        let joint_frame = parent.frame.then(&Frame::from_pose(&uj.origin));
        use urdf_rs::JointType as T;
        let (kind, type_name) = match uj.joint_type {
            T::Revolute => (JointKind::Revolute, "revolute"),
            T::Continuous => (JointKind::Revolute, "continuous"),
            T::Prismatic => (JointKind::Prismatic, "prismatic"),
            T::Fixed => (JointKind::Fixed, "fixed"),
            T::Spherical => (JointKind::Spherical, "spherical"),
            T::Floating => {
                return Err(self.error(
                    format!("joint `{}` is `floating`: six-degree-of-freedom joints inside the robot are not imported", uj.name),
                    "for a free-flying base make its link the URDF root and use --floating",
                ));
            }
            T::Planar => {
                return Err(self.error(
                    format!("joint `{}` is `planar`: there is no planar joint kind in model files", uj.name),
                    "replace it by prismatic and revolute joints through intermediate links with mass",
                ));
            }
        };

        let mass = child_link.inertial.mass.value;
        if mass < 0.0 {
            return Err(self.error(format!("link `{}` has negative mass {mass}", child_link.name), "masses are >= 0 kg"));
        }
        if mass == 0.0 {
            if kind != JointKind::Fixed {
                return Err(self.error(
                    format!("link `{}` has no mass but moves on {type_name} joint `{}`", child_link.name, uj.name),
                    "give the link an <inertial> with mass and inertia, or make its joint fixed (massless links on fixed joints are merged)",
                ));
            }
            let anchor = match parent.anchor {
                Parent::World => "world".to_string(),
                Parent::Body(b) => format!("`{}`", self.bodies[b].name),
            };
            self.notes.push(format!(
                "massless link `{}` (fixed joint `{}`) merged into {anchor}: its frame is at {} with orientation {}",
                child_link.name,
                uj.name,
                vec_text(&joint_frame.origin),
                vec_text(&joint_frame.rotation)
            ));
            return Ok(Placement { anchor: parent.anchor, frame: joint_frame });
        }

        let (body, body_comments) = self.body(child)?;
        let mut comments = Comments::new();
        let name = self.joint_names.take(identifier(&uj.name, "joint"));
        if name != uj.name || type_name == "continuous" {
            comments.push(format!("URDF joint `{}` ({type_name})", uj.name));
        }
        if parent.frame != Frame::IDENTITY {
            let via = match parent.anchor {
                Parent::World => "world".to_string(),
                Parent::Body(b) => format!("`{}`", self.bodies[b].name),
            };
            self.note(
                &mut comments,
                format!("parent link `{}` is merged into {via}: origin composed with its frame", uj.parent.link),
            );
        }
        let mut axis = [0.0, 0.0, 1.0];
        if matches!(kind, JointKind::Revolute | JointKind::Prismatic) {
            let a = *uj.axis.xyz;
            let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            if n < 1e-12 {
                return Err(self.error(format!("joint `{}` has a zero axis", uj.name), "give a nonzero <axis xyz>, e.g. \"0 0 1\""));
            }
            axis = a.map(|x| x / n);
            if uj.joint_type != T::Continuous {
                let l = &uj.limit;
                if l.lower.is_finite() && l.upper.is_finite() && (l.lower != 0.0 || l.upper != 0.0) {
                    comments.push(format!("URDF limits [{}, {}] are not modelled", num(l.lower), num(l.upper)));
                }
            }
        }
        let mut spring = None;
        if let Some(d) = &uj.dynamics {
            if matches!(kind, JointKind::Revolute | JointKind::Prismatic) && d.damping > 0.0 {
                spring = Some(Spring { stiffness: 0.0, damping: d.damping, rest: 0.0 });
                comments.push(format!("URDF <dynamics damping = {}> as a damper", num(d.damping)));
            }
            if d.friction != 0.0 {
                self.note(&mut comments, format!("joint `{}`: URDF friction {} is not modelled", uj.name, num(d.friction)));
            }
        }
        if let Some(m) = &uj.mimic {
            self.note(&mut comments, format!("joint `{}` mimics `{}` in the URDF: imported as an independent coordinate", uj.name, m.joint));
        }
        let id = self.bodies.len();
        self.push_body(body, body_comments);
        self.push_joint(
            Joint {
                name,
                kind,
                parent: parent.anchor,
                child: id,
                parent_point: joint_frame.origin,
                child_point: [0.0; 3],
                axis,
                orientation: joint_frame.rotation,
                actuated: matches!(kind, JointKind::Revolute | JointKind::Prismatic),
                spring,
            },
            comments,
        );
        Ok(Placement { anchor: Parent::Body(id), frame: Frame::IDENTITY })
    }

    /// The body of a link with mass: CoM, inertia in link axes, shape.
    fn body(&mut self, link: usize) -> Result<(Body, Comments), ImportError> {
        let robot = self.robot;
        let l = &robot.links[link];
        let mut comments = Comments::new();
        let name = self.body_names.take(identifier(&l.name, "link"));
        if name != l.name {
            comments.push(format!("URDF link `{}`", l.name));
        }
        let inertial = &l.inertial;
        let com = *inertial.origin.xyz;
        let u = &inertial.inertia;
        // URDF gives the six upper entries of the inertia MATRIX about the CoM
        // (ixy = I[0][1] = -∫ x y dm, "the 3x3 rotational inertia matrix ... only
        // 6 above-diagonal elements ... ixx, ixy, ixz, iyy, iyz, izz"), the same
        // tensor elements as our `inertia = { xx, .., xy, .. }`: no sign change.
        let i_inertial = [[u.ixx, u.ixy, u.ixz], [u.ixy, u.iyy, u.iyz], [u.ixz, u.iyz, u.izz]];
        let r_link_inertial = rpy_quat(*inertial.origin.rpy);
        let i_link = rotate_tensor(r_link_inertial, &i_inertial); // I = R I' R^T
        if *inertial.origin.rpy != [0.0; 3] {
            comments.push(format!(
                "inertia rotated from the URDF inertial frame (rpy {}) into the link axes: I = R I' R^T",
                vec_text(&*inertial.origin.rpy)
            ));
        }
        let inertia = Inertia::full(i_link[0][0], i_link[1][1], i_link[2][2], i_link[0][1], i_link[0][2], i_link[1][2]);
        let shape = self.shape(l, com, &mut comments);
        Ok((Body { name, mass: inertial.mass.value, com, inertia, shape }, comments))
    }

    /// The drawing shape: the first primitive collision geometry, else the first
    /// primitive visual one. Ours is centred on the CoM with link axes.
    fn shape(&mut self, l: &urdf_rs::Link, com: [f64; 3], comments: &mut Comments) -> Option<Shape> {
        use urdf_rs::Geometry as G;
        let collisions = l.collision.iter().map(|c| ("collision", &c.origin, &c.geometry));
        let visuals = l.visual.iter().map(|v| ("visual", &v.origin, &v.geometry));
        let all: Vec<_> = collisions.chain(visuals).collect();
        let Some(&(source, origin, geometry)) = all.iter().find(|(_, _, g)| !matches!(g, G::Mesh { .. })) else {
            if let Some((_, _, G::Mesh { filename, .. })) = all.first() {
                self.note(comments, format!("link `{}`: mesh `{filename}` has no primitive shape: not drawn", l.name));
            }
            return None;
        };
        if source == "visual" {
            comments.push("shape from the URDF visual geometry (no primitive collision geometry)".into());
        }
        // R_{link, shape}: which link axis each shape axis lies along (signed permutation), if any.
        let r = quat_to_matrix(rpy_quat(*origin.rpy));
        let along: Option<[usize; 3]> = {
            let mut shape_axis_of = [usize::MAX; 3];
            for (i, row) in r.iter().enumerate() {
                if let Some(k) = (0..3).find(|&k| (row[k].abs() - 1.0).abs() < 1e-9) {
                    shape_axis_of[i] = k;
                }
            }
            let mut seen = shape_axis_of;
            seen.sort();
            (seen == [0, 1, 2]).then_some(shape_axis_of)
        };
        let perm = along.unwrap_or([0, 1, 2]);
        if along.is_none() {
            self.note(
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
        let axis_of = |shape_axis: usize| match perm.iter().position(|&k| k == shape_axis) {
            Some(0) => Axis::X,
            Some(1) => Axis::Y,
            _ => Axis::Z,
        };
        let shape = match geometry {
            G::Box { size } => Shape::Box { size: perm.map(|k| size[k]) },
            G::Cylinder { radius, length } => Shape::Cylinder { radius: *radius, length: *length, axis: axis_of(2) },
            G::Capsule { radius, length } => {
                comments.push("URDF capsule drawn as its enclosing cylinder".into());
                Shape::Cylinder { radius: *radius, length: *length + 2.0 * *radius, axis: axis_of(2) }
            }
            G::Sphere { radius } => Shape::Sphere { radius: *radius },
            G::Mesh { .. } => return None,
        };
        let sizes_ok = match shape {
            Shape::Box { size } => size.iter().all(|&s| s > 0.0),
            Shape::Cylinder { radius, length, .. } => radius > 0.0 && length > 0.0,
            Shape::Sphere { radius } => radius > 0.0,
        };
        if !sizes_ok {
            self.note(comments, format!("link `{}`: {source} geometry has a size <= 0: not drawn", l.name));
            return None;
        }
        let more = all.iter().filter(|(s, _, _)| *s == source).count() - 1;
        if more > 0 {
            comments.push(format!("{more} further {source} element(s) of the URDF link not drawn"));
        }
        Some(shape)
    }

    /// Every number the conversion uses must be finite.
    fn check_finite(&self) -> Result<(), ImportError> {
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        for l in &self.robot.links {
            let i = &l.inertial;
            let u = &i.inertia;
            if !finite(&[i.mass.value, u.ixx, u.ixy, u.ixz, u.iyy, u.iyz, u.izz]) || !finite(&*i.origin.xyz) || !finite(&*i.origin.rpy) {
                return Err(self.error(format!("link `{}`: <inertial> has a non-finite number", l.name), "use finite numbers"));
            }
            let geometries = l.collision.iter().map(|c| (&c.origin, &c.geometry)).chain(l.visual.iter().map(|v| (&v.origin, &v.geometry)));
            for (origin, g) in geometries {
                let sizes: Vec<f64> = match g {
                    urdf_rs::Geometry::Box { size } => size.to_vec(),
                    urdf_rs::Geometry::Cylinder { radius, length } | urdf_rs::Geometry::Capsule { radius, length } => vec![*radius, *length],
                    urdf_rs::Geometry::Sphere { radius } => vec![*radius],
                    urdf_rs::Geometry::Mesh { .. } => vec![],
                };
                if !finite(&sizes) || !finite(&*origin.xyz) || !finite(&*origin.rpy) {
                    return Err(self.error(format!("link `{}`: a geometry has a non-finite number", l.name), "use finite numbers"));
                }
            }
        }
        for j in &self.robot.joints {
            let damping = j.dynamics.as_ref().map_or([0.0; 2], |d| [d.damping, d.friction]);
            if !finite(&*j.origin.xyz) || !finite(&*j.origin.rpy) || !finite(&*j.axis.xyz) || !finite(&damping) {
                return Err(self.error(format!("joint `{}` has a non-finite number", j.name), "use finite numbers"));
            }
        }
        Ok(())
    }

    /// Writes the text, parses it back (validation), returns both.
    fn finish(self) -> Result<Imported, ImportError> {
        let mount_body = self.mount_body().to_string();
        let robot_name = if self.robot.name.is_empty() { "robot" } else { self.robot.name.as_str() };
        let base = self.options.mount.as_ref().and_then(|m| m.base.as_ref());
        let name = match (&self.options.name, base) {
            (Some(n), _) => n.clone(),
            (None, Some((b, _))) => format!("{}_with_{}", b.name, snake_case(robot_name, "robot")),
            (None, None) => snake_case(robot_name, "robot"),
        };
        let description = match base {
            Some((b, _)) if !b.description.is_empty() => {
                format!("{}; with the URDF robot `{robot_name}` mounted on `{mount_body}`", b.description)
            }
            Some(_) => format!("With the URDF robot `{robot_name}` mounted on `{mount_body}`"),
            None => format!("Imported from the URDF robot `{robot_name}`"),
        };
        let gravity = self.options.gravity.unwrap_or(base.map_or([0.0; 3], |(b, _)| b.gravity));
        let file_name = Path::new(self.file).file_name().map_or(self.file.to_string(), |f| f.to_string_lossy().into_owned());
        let mut header = vec![
            format!("Generated by `eomgen import` from {file_name} (URDF robot `{robot_name}`)."),
            "Frames: a body's mechanical frame is its URDF link frame; com = the URDF inertial origin;".to_string(),
            "inertia = the URDF inertia about the CoM, rotated by the inertial rpy into link axes (R I R^T);".to_string(),
            "joints: parent_point / orientation = the URDF joint origin xyz / rpy (R = Rz(yaw) Ry(pitch) Rx(roll)),".to_string(),
            "child_point = 0, axis = the URDF axis (in the joint frame F_JI).".to_string(),
        ];
        if let Some((_, base_file)) = base {
            header.push(format!("Bodies and joints before the robot's are copied from {base_file}."));
        }
        let root_notes: Vec<String> = self.notes.iter().filter(|n| n.starts_with("URDF root link") || n.starts_with("massless link")).cloned().collect();
        header.extend(root_notes);

        let mut body_comments = self.body_comments;
        if self.first_body > 0 && self.first_body < self.bodies.len() {
            body_comments[self.first_body].insert(0, format!("--- the URDF robot `{robot_name}` from {file_name} ---"));
        }
        let model = Model {
            name,
            description,
            gravity,
            bodies: self.bodies,
            joints: self.joints,
            loads: base.map_or(Vec::new(), |(b, _)| b.loads.clone()),
            symbolic: base.map_or(Vec::new(), |(b, _)| b.symbolic.clone()),
            initial: base.map_or(Vec::new(), |(b, _)| b.initial.clone()),
        };
        let full = toml_out::model_to_toml(&model, &header, &body_comments, &self.joint_comments);
        let fragment = self.options.mount.as_ref().is_some_and(|m| m.base.is_none());
        let toml = if fragment {
            // Only the robot's entries, to append to the user's model.
            let mut out = String::new();
            header.push(format!("Fragment: append to a model file that has the body `{mount_body}`."));
            toml_out::comment_lines(&mut out, &header);
            for (body, comments) in model.bodies.iter().zip(&body_comments).skip(self.first_body) {
                toml_out::write_body(&mut out, body, comments);
            }
            for i in self.first_joint..model.joints.len() {
                let j = &model.joints[i];
                toml_out::write_joint(
                    &mut out,
                    j,
                    toml_out::parent_name(&model, j.parent),
                    &model.bodies[j.child].name,
                    &self.joint_comments[i],
                );
            }
            out
        } else {
            full.clone()
        };
        let generated = format!("<{} imported>", self.file);
        let parsed = parse_str(&full, &generated)
            .map_err(|errors| ImportError::Invalid { file: self.file.to_string(), toml: full.clone(), errors: Box::new(errors) })?;
        Ok(Imported { toml, model: parsed, notes: self.notes })
    }

    fn mount_body(&self) -> &str {
        self.options.mount.as_ref().map_or("world", |m| m.body.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
            assert!(is_identifier(&identifier(s, "link")), "{s}");
            assert!(is_snake_case(&snake_case(s, "robot")), "{s}");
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
        assert!(e.contains("no mass") && e.contains("`b`"), "{e}");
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
}
