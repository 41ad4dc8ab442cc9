//! The URDF tree to bodies and joints (frame mapping: see [`super::urdf`]).
//!
//! Every URDF link becomes a body of the same name, so every link frame stays
//! a named frame for poses and drawings; the one exception is a massless root
//! link named `world`, which is the inertial frame itself. A link attached by
//! a `fixed` joint is *lumped* into the body its chain of fixed joints starts
//! from (the "host", moved by a joint or fixed to world): the host carries the
//! combined mass, CoM and inertia (parallel-axis theorem, exact), and the
//! lumped link stays as a massless body on its fixed joint
//! (docs/model-format.md, "Mass properties of lumped bodies").

use std::collections::{HashMap, HashSet};

use super::toml_out::{Comments, num, vec_text};
use super::urdf::{Frame, ImportError, MimicMode, Names, UrdfOptions, identifier, rotate_tensor, rpy_quat};
use super::visuals::link_visuals;
use super::xml_scan::line_of;
use crate::model::{Body, Inertia, Joint, JointKind, MassProperties, Parent, Spring, is_identifier, quat_to_matrix};
use crate::viz::Visual;

/// Where a URDF link's frame is in the output: fixed in `anchor` (world or a
/// body's mechanical frame) at `frame`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Placement {
    pub anchor: Parent,
    pub frame: Frame,
}

/// Fraction of the robot's largest inertia entry below which a body's inertia is noise.
const NEGLIGIBLE_INERTIA: f64 = 1e-12;

/// The mount body of a fragment import: stands in for the user's body while validating.
const PLACEHOLDER_MASS: f64 = 1.0;

pub(super) struct Converter<'a> {
    pub robot: &'a urdf_rs::Robot,
    pub text: &'a str,
    pub file: &'a str,
    pub options: &'a UrdfOptions,
    link_index: HashMap<&'a str, usize>,
    /// Joints (URDF indices) by parent link, in URDF order.
    child_joints: Vec<Vec<usize>>,
    root: usize,
    /// Bodies and joints of the output: those of the base model (or the
    /// placeholder mount body) first, then the robot's from `first_body` / `first_joint`.
    pub bodies: Vec<Body>,
    pub joints: Vec<Joint>,
    pub first_body: usize,
    pub first_joint: usize,
    pub body_comments: Vec<Comments>,
    pub joint_comments: Vec<Comments>,
    body_names: Names,
    /// Where the robot's root attaches: world or the mount body.
    attach: Parent,
    /// Per output body (robot bodies only, from `first_body`): the mass it carries
    /// (its own, plus everything lumped into it) and the URDF links lumped into it.
    carried: HashMap<usize, (MassProperties, Vec<String>)>,
    /// Per URDF link: its host body and its frame in the host's mechanical frame.
    host: Vec<Option<(usize, Frame)>>,
    pub notes: Vec<String>,
    pub visuals: Vec<Visual>,
    /// Joints with URDF `<limit>`s (for one summary note).
    limited: usize,
}

/// `--floating`, `--mount`, `--at` and `--rpy` fit together.
fn check_options(options: &UrdfOptions, file: &str) -> Result<(), ImportError> {
    let err = |message: String, hint: &str| ImportError::convert(file, None, message, hint);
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
    Ok(())
}

impl<'a> Converter<'a> {
    pub fn new(robot: &'a urdf_rs::Robot, text: &'a str, file: &'a str, options: &'a UrdfOptions) -> Result<Self, ImportError> {
        check_options(options, file)?;
        let err = |message: String, hint: &str| ImportError::convert(file, None, message, hint);
        if robot.links.is_empty() {
            return Err(err("the URDF has no links".into(), "a URDF robot needs at least one <link>"));
        }
        let located = |tag: &str, name: &str, message: String, hint: &str| {
            ImportError::convert(file, line_of(text, tag, name), message, hint)
        };
        let mut link_index = HashMap::new();
        for (i, link) in robot.links.iter().enumerate() {
            if link_index.insert(link.name.as_str(), i).is_some() {
                return Err(located("link", &link.name, format!("link `{}` is defined twice", link.name), "link names must be unique"));
            }
        }
        let mut joint_names = HashSet::new();
        for joint in &robot.joints {
            if !joint_names.insert(joint.name.as_str()) {
                return Err(located("joint", &joint.name, format!("joint `{}` is defined twice", joint.name), "joint names must be unique"));
            }
        }
        let (child_joints, root) = tree(robot, &link_index, &located)?;
        let mut conv = Converter {
            robot,
            text,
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
            attach: Parent::World,
            carried: HashMap::new(),
            host: vec![None; robot.links.len()],
            notes: Vec::new(),
            visuals: Vec::new(),
            limited: 0,
        };
        conv.body_names.0.insert("world".into());
        conv.mount()?;
        conv.first_body = conv.bodies.len();
        conv.first_joint = conv.joints.len();
        conv.body_comments = vec![Vec::new(); conv.first_body];
        conv.joint_comments = vec![Vec::new(); conv.first_joint];
        Ok(conv)
    }

    /// The mount body: from the base model, or a placeholder for a fragment.
    fn mount(&mut self) -> Result<(), ImportError> {
        let Some(mount) = &self.options.mount else { return Ok(()) };
        match &mount.base {
            Some((base, base_file)) => {
                let Some(id) = base.bodies.iter().position(|b| b.name == mount.body) else {
                    let names: Vec<&str> = base.bodies.iter().map(|b| b.name.as_str()).collect();
                    return Err(self.error(
                        format!("{base_file} has no body `{}` to mount on", mount.body),
                        format!("its bodies are: {}", names.join(", ")),
                    ));
                };
                self.bodies = base.bodies.clone();
                self.joints = base.joints.clone();
                self.attach = Parent::Body(id);
            }
            None => {
                if !is_identifier(&mount.body) {
                    return Err(self.error(format!("`{}` is not a body name", mount.body), "body names are identifiers [a-z_][a-z0-9_]*"));
                }
                self.bodies.push(Body {
                    name: mount.body.clone(),
                    mass: PLACEHOLDER_MASS,
                    com: [0.0; 3],
                    inertia: Inertia::principal(1.0, 1.0, 1.0),
                    shape: None,
                });
                self.joints.push(Joint {
                    name: "placeholder_base".into(),
                    kind: JointKind::Free,
                    parent: Parent::World,
                    child: 0,
                    parent_point: [0.0; 3],
                    child_point: [0.0; 3],
                    axis: [0.0, 0.0, 1.0],
                    orientation: [0.0, 0.0, 0.0, 1.0],
                    actuated: false,
                    spring: None,
                });
                self.attach = Parent::Body(0);
            }
        }
        for b in &self.bodies {
            self.body_names.0.insert(b.name.clone());
        }
        Ok(())
    }

    pub fn error(&self, message: String, hint: impl Into<String>) -> ImportError {
        ImportError::convert(self.file, None, message, &hint.into())
    }

    /// An error at the line of the element `<tag name="name">`.
    fn error_at(&self, tag: &str, name: &str, message: String, hint: impl Into<String>) -> ImportError {
        ImportError::convert(self.file, line_of(self.text, tag, name), message, &hint.into())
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

    pub fn run(mut self) -> Result<super::urdf::Imported, ImportError> {
        self.check_values()?;
        let robot = self.robot;
        let mut placement: Vec<Option<Placement>> = vec![None; robot.links.len()];
        placement[self.root] = Some(self.root_link()?);
        // Depth-first over the tree, children in URDF order, so parents come first.
        let mut stack: Vec<usize> = self.child_joints[self.root].iter().rev().copied().collect();
        while let Some(j) = stack.pop() {
            let uj = &robot.joints[j];
            let parent = self.link_index[uj.parent.link.as_str()];
            let child = self.link_index[uj.child.link.as_str()];
            let Some(parent_place) = placement[parent] else {
                return Err(self.error(format!("joint `{}` is reached before its parent link", uj.name), "report this: the URDF tree walk is broken"));
            };
            placement[child] = Some(self.joint(j, parent_place)?);
            stack.extend(self.child_joints[child].iter().rev().copied());
        }
        let unreached: Vec<String> =
            (0..robot.links.len()).filter(|&l| placement[l].is_none()).map(|l| format!("`{}`", robot.links[l].name)).collect();
        if !unreached.is_empty() {
            return Err(self.error(
                format!("links not connected to the root `{}`: {}", robot.links[self.root].name, unreached.join(", ")),
                "a URDF robot is one tree; these links form a loop among themselves",
            ));
        }
        self.apply_carried();
        if self.bodies[self.first_body..].iter().all(|b| b.mass == 0.0) {
            return Err(self.error("the URDF has no link with mass".into(), "give the links <inertial> elements"));
        }
        if self.limited > 0 {
            self.notes.push(format!(
                "{} joint(s) have URDF <limit>s (position, velocity, effort): recorded as comments on their [[joints]]; \
                 model files and `simulate` do not enforce them",
                self.limited
            ));
        }
        super::urdf::finish(self)
    }

    /// The root link: the attachment frame itself (a massless `world` link), or
    /// a body fixed to the attachment (or free with `--floating`).
    fn root_link(&mut self) -> Result<Placement, ImportError> {
        let root_link = &self.robot.links[self.root];
        let root_frame = Frame { rotation: rpy_quat(self.options.rpy), origin: self.options.at };
        let mass = root_link.inertial.mass.value;
        if self.options.floating {
            let composite = self.fixed_subtree_mass(self.root);
            if composite <= 0.0 {
                return Err(self.error_at(
                    "link",
                    &root_link.name,
                    format!(
                        "the root link `{}` and the links fixed to it have no mass, so they cannot be the free-floating base",
                        root_link.name
                    ),
                    "give the root link (or a link fixed to it) an <inertial>, or make the massive base link the URDF root",
                ));
            }
        } else if mass == 0.0 && root_link.name == "world" {
            self.notes.push(format!(
                "URDF root link `world` has no mass: it is {} (at {}, rpy {}), and its child joints attach there",
                self.attach_name(),
                vec_text(&root_frame.origin),
                vec_text(&self.options.rpy)
            ));
            return Ok(Placement { anchor: self.attach, frame: root_frame });
        }
        let (kind, suffix) = if self.options.floating { (JointKind::Free, "free") } else { (JointKind::Fixed, "mount") };
        let id = self.link_body(self.root, None)?;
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
        let name = self.joint_name(&format!("{}_{suffix}", self.bodies[id].name));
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
        Ok(Placement { anchor: Parent::Body(id), frame: Frame::IDENTITY })
    }

    /// Total mass of `link` and the links reached from it over fixed joints.
    fn fixed_subtree_mass(&self, link: usize) -> f64 {
        let mut total = self.robot.links[link].inertial.mass.value;
        for &j in &self.child_joints[link] {
            let uj = &self.robot.joints[j];
            if uj.joint_type == urdf_rs::JointType::Fixed {
                total += self.fixed_subtree_mass(self.link_index[uj.child.link.as_str()]);
            }
        }
        total
    }

    /// A joint name not yet taken (URDF joint names are unique; generated ones may clash).
    fn joint_name(&self, wanted: &str) -> String {
        let taken: HashSet<&str> = self.joints.iter().map(|j| j.name.as_str()).collect();
        let mut name = wanted.to_string();
        let mut n = 2;
        while taken.contains(name.as_str()) {
            name = format!("{wanted}_{n}");
            n += 1;
        }
        name
    }

    fn push_joint(&mut self, joint: Joint, comments: Comments) {
        self.joints.push(joint);
        self.joint_comments.push(comments);
    }

    /// Converts URDF joint `j` whose parent link sits at `parent`: the child
    /// link's body and its joint.
    fn joint(&mut self, j: usize, parent: Placement) -> Result<Placement, ImportError> {
        let robot = self.robot;
        let uj = &robot.joints[j];
        let child = self.link_index[uj.child.link.as_str()];
        let parent_link = self.link_index[uj.parent.link.as_str()];
        // F_JI (= the child link frame at zero coordinate) in the anchor's frame.
        let joint_frame = parent.frame.then(&Frame::from_pose(&uj.origin));
        let (mut kind, type_name) = self.kind(uj)?;
        let mut comments = Comments::new();
        if let Some(m) = uj.mimic.as_ref().filter(|_| kind != JointKind::Fixed) {
            kind = self.mimic(uj, m, kind, &mut comments)?;
        }
        // A link on a fixed joint is lumped into its parent's host (unless that is world).
        let lump_into = match (kind, self.host[parent_link]) {
            (JointKind::Fixed, Some((host, in_host))) if !self.options.keep_fixed_links => {
                Some((host, in_host.then(&Frame::from_pose(&uj.origin))))
            }
            _ => None,
        };
        let id = self.link_body(child, lump_into)?;
        let name = identifier(&uj.name, "joint");
        if name != uj.name || type_name == "continuous" {
            comments.push(format!("URDF joint `{}` ({type_name})", uj.name));
        }
        let mut axis = [0.0, 0.0, 1.0];
        if matches!(kind, JointKind::Revolute | JointKind::Prismatic) {
            axis = self.axis(uj)?;
            self.limits(uj, &mut comments);
        }
        let spring = self.dynamics(uj, kind, &mut comments);
        let name = self.joint_name(&name);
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

    /// The kind of a joint that mimics another in the URDF, per `--mimic`.
    fn mimic(
        &mut self,
        uj: &urdf_rs::Joint,
        m: &urdf_rs::Mimic,
        kind: JointKind,
        comments: &mut Comments,
    ) -> Result<JointKind, ImportError> {
        match self.options.mimic {
            MimicMode::Independent => {
                self.note(
                    comments,
                    format!("joint `{}` mimics `{}` in the URDF: imported as an independent coordinate (--mimic independent)", uj.name, m.joint),
                );
                Ok(kind)
            }
            MimicMode::Fixed => {
                self.note(comments, format!("joint `{}` mimics `{}` in the URDF: locked at zero (--mimic fixed)", uj.name, m.joint));
                Ok(JointKind::Fixed)
            }
            MimicMode::Refuse => Err(self.error_at(
                "joint",
                &uj.name,
                format!("joint `{}` mimics joint `{}`: model files have no coupled coordinates", uj.name, m.joint),
                "use --mimic independent (a coordinate of its own) or --mimic fixed (locked at zero)",
            )),
        }
    }

    fn kind(&self, uj: &urdf_rs::Joint) -> Result<(JointKind, &'static str), ImportError> {
        use urdf_rs::JointType as T;
        Ok(match uj.joint_type {
            T::Revolute => (JointKind::Revolute, "revolute"),
            T::Continuous => (JointKind::Revolute, "continuous"),
            T::Prismatic => (JointKind::Prismatic, "prismatic"),
            T::Fixed => (JointKind::Fixed, "fixed"),
            T::Spherical => (JointKind::Spherical, "spherical"),
            T::Floating => {
                return Err(self.error_at(
                    "joint",
                    &uj.name,
                    format!("joint `{}` is `floating`: six-degree-of-freedom joints inside the robot are not imported", uj.name),
                    "for a free-flying base make its link the URDF root and use --floating",
                ));
            }
            T::Planar => {
                return Err(self.error_at(
                    "joint",
                    &uj.name,
                    format!("joint `{}` is `planar`: there is no planar joint kind in model files", uj.name),
                    "replace it by prismatic and revolute joints through intermediate links",
                ));
            }
        })
    }

    fn axis(&self, uj: &urdf_rs::Joint) -> Result<[f64; 3], ImportError> {
        let a = *uj.axis.xyz;
        // Scale first, so that huge or tiny components neither overflow nor underflow.
        let big = a.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let s = a.map(|x| if big > 0.0 { x / big } else { 0.0 });
        let n = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
        if big == 0.0 || n == 0.0 {
            return Err(self.error_at("joint", &uj.name, format!("joint `{}` has a zero axis", uj.name), "give a nonzero <axis xyz>, e.g. \"0 0 1\""));
        }
        Ok(s.map(|x| x / n))
    }

    /// URDF `<limit>`: kept as a comment (model files have no limits).
    fn limits(&mut self, uj: &urdf_rs::Joint, comments: &mut Comments) {
        let l = &uj.limit;
        let mut parts = Vec::new();
        if uj.joint_type != urdf_rs::JointType::Continuous && (l.lower != 0.0 || l.upper != 0.0) {
            parts.push(format!("position [{}, {}]", num(l.lower), num(l.upper)));
        }
        if l.velocity > 0.0 {
            parts.push(format!("velocity {}", num(l.velocity)));
        }
        if l.effort > 0.0 {
            parts.push(format!("effort {}", num(l.effort)));
        }
        if !parts.is_empty() {
            self.limited += 1;
            comments.push(format!("URDF limit: {} (not enforced)", parts.join(", ")));
        }
    }

    /// URDF `<dynamics>`: damping becomes a damper; friction is noted (checked by `check_values`).
    fn dynamics(&mut self, uj: &urdf_rs::Joint, kind: JointKind, comments: &mut Comments) -> Option<Spring> {
        let d = uj.dynamics.as_ref()?;
        let moving = matches!(kind, JointKind::Revolute | JointKind::Prismatic);
        let mut spring = None;
        if moving && d.damping > 0.0 {
            spring = Some(Spring { stiffness: 0.0, damping: d.damping, rest: 0.0 });
            comments.push(format!("URDF <dynamics damping = {}> as a damper", num(d.damping)));
        } else if d.damping > 0.0 {
            self.note(comments, format!("joint `{}`: URDF damping {} on a joint that does not move: ignored", uj.name, num(d.damping)));
        }
        if d.friction > 0.0 {
            self.note(comments, format!("joint `{}`: URDF friction {} is not modelled (no Coulomb friction in model files)", uj.name, num(d.friction)));
        }
        spring
    }

    /// The body of URDF link `link`: its own mass properties, or (lumped into
    /// `host` at `in_host`) none, its mass going to the host. Registers the link's
    /// host, its visuals and its comments; returns the body index.
    fn link_body(&mut self, link: usize, lump_into: Option<(usize, Frame)>) -> Result<usize, ImportError> {
        let l = &self.robot.links[link];
        let mut comments = Comments::new();
        // `world` is the inertial frame's name; a floating `world` root link is a body.
        let wanted = identifier(&l.name, "link");
        let name = self.body_names.take(if wanted == "world" { "world_link".into() } else { wanted });
        if name != l.name {
            comments.push(format!("URDF link `{}`", l.name));
        }
        let own = self.mass_properties(link, &mut comments)?;
        let shape = super::urdf::primitive_shape(self, l, own.com, &mut comments);
        let id = self.bodies.len();
        match lump_into {
            Some((host, in_host)) => {
                let r = quat_to_matrix(in_host.rotation);
                let moved = own.transformed(&r, in_host.origin);
                let entry = self.carried.get_mut(&host).expect("hosts are registered first");
                entry.0 = entry.0.combined(&moved);
                if own.mass > 0.0 {
                    entry.1.push(format!("`{}` ({} kg)", l.name, num(own.mass)));
                    comments.push(format!("its mass ({} kg) is lumped into `{}` (fixed joint)", num(own.mass), self.bodies[host].name));
                }
                self.host[link] = Some((host, in_host));
            }
            None => {
                self.carried.insert(id, (own, Vec::new()));
                self.host[link] = Some((id, Frame::IDENTITY));
            }
        }
        let visuals = link_visuals(self, l, &name);
        self.visuals.extend(visuals);
        self.bodies.push(Body { name, mass: 0.0, com: [0.0; 3], inertia: Inertia::principal(0.0, 0.0, 0.0), shape });
        self.body_comments.push(comments);
        Ok(id)
    }

    /// Writes each body's carried mass properties into it.
    fn apply_carried(&mut self) {
        let mut ids: Vec<usize> = self.carried.keys().copied().collect();
        ids.sort_unstable();
        // Inertias this far below the robot's largest entry are rounding noise
        // (URDFs write 1e-20 for "none"): zero, so no noise-level eigenvalue is negative.
        let largest = ids.iter().flat_map(|id| self.carried[id].0.inertia.into_iter().flatten()).fold(0.0_f64, |m, x| m.max(x.abs()));
        for id in ids {
            let (mp, lumped) = &self.carried[&id];
            let body = &mut self.bodies[id];
            body.mass = mp.mass;
            body.com = if mp.mass > 0.0 { mp.com } else { [0.0; 3] };
            let negligible = mp.inertia.iter().flatten().all(|&x| x.abs() <= NEGLIGIBLE_INERTIA * largest);
            body.inertia = if negligible {
                if mp.inertia.iter().flatten().any(|&x| x != 0.0) {
                    self.body_comments[id].push(format!(
                        "URDF inertia below {NEGLIGIBLE_INERTIA:e} of the robot's largest entry ({}): taken as zero",
                        num(largest)
                    ));
                }
                Inertia::principal(0.0, 0.0, 0.0)
            } else {
                mp.as_inertia()
            };
            if !lumped.is_empty() {
                let text = format!(
                    "mass, CoM and inertia include the links lumped into it (parallel-axis theorem): {}",
                    lumped.join(", ")
                );
                self.body_comments[id].push(text);
            }
        }
    }

    /// A link's own mass, CoM and inertia in link axes.
    fn mass_properties(&self, link: usize, comments: &mut Comments) -> Result<MassProperties, ImportError> {
        let l = &self.robot.links[link];
        let inertial = &l.inertial;
        let mass = inertial.mass.value;
        if mass < 0.0 {
            return Err(self.error_at("link", &l.name, format!("link `{}` has negative mass {mass}", l.name), "masses are >= 0 kg"));
        }
        let u = &inertial.inertia;
        // URDF gives the six upper entries of the inertia MATRIX about the CoM
        // (ixy = I[0][1] = -∫ x y dm, "the 3x3 rotational inertia matrix ... only
        // 6 above-diagonal elements ... ixx, ixy, ixz, iyy, iyz, izz"), the same
        // tensor elements as our `inertia = { xx, .., xy, .. }`: no sign change.
        let i_inertial = [[u.ixx, u.ixy, u.ixz], [u.ixy, u.iyy, u.iyz], [u.ixz, u.iyz, u.izz]];
        let i_link = rotate_tensor(rpy_quat(*inertial.origin.rpy), &i_inertial); // I = R I' R^T
        if *inertial.origin.rpy != [0.0; 3] {
            comments.push(format!(
                "inertia rotated from the URDF inertial frame (rpy {}) into the link axes: I = R I' R^T",
                vec_text(&*inertial.origin.rpy)
            ));
        }
        Ok(MassProperties { mass, com: *inertial.origin.xyz, inertia: i_link })
    }

    /// Every number the conversion uses is finite; damping and friction are >= 0.
    fn check_values(&self) -> Result<(), ImportError> {
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        for l in &self.robot.links {
            let i = &l.inertial;
            let u = &i.inertia;
            if !finite(&[i.mass.value, u.ixx, u.ixy, u.ixz, u.iyy, u.iyz, u.izz]) || !finite(&*i.origin.xyz) || !finite(&*i.origin.rpy) {
                return Err(self.error_at("link", &l.name, format!("link `{}`: <inertial> has a non-finite number", l.name), "use finite numbers"));
            }
            let geometries = l.collision.iter().map(|c| (&c.origin, &c.geometry)).chain(l.visual.iter().map(|v| (&v.origin, &v.geometry)));
            for (origin, g) in geometries {
                let sizes: Vec<f64> = match g {
                    urdf_rs::Geometry::Box { size } => size.to_vec(),
                    urdf_rs::Geometry::Cylinder { radius, length } | urdf_rs::Geometry::Capsule { radius, length } => vec![*radius, *length],
                    urdf_rs::Geometry::Sphere { radius } => vec![*radius],
                    urdf_rs::Geometry::Mesh { scale, .. } => scale.map_or(vec![], |s| s.to_vec()),
                };
                if !finite(&sizes) || !finite(&*origin.xyz) || !finite(&*origin.rpy) {
                    return Err(self.error_at("link", &l.name, format!("link `{}`: a geometry has a non-finite number", l.name), "use finite numbers"));
                }
            }
        }
        for j in &self.robot.joints {
            let dynamics = j.dynamics.as_ref().map_or([0.0; 2], |d| [d.damping, d.friction]);
            if !finite(&*j.origin.xyz) || !finite(&*j.origin.rpy) || !finite(&*j.axis.xyz) || !finite(&dynamics) {
                return Err(self.error_at("joint", &j.name, format!("joint `{}` has a non-finite number", j.name), "use finite numbers"));
            }
            for (value, what) in dynamics.iter().zip(["damping", "friction"]) {
                if *value < 0.0 {
                    return Err(self.error_at(
                        "joint",
                        &j.name,
                        format!("joint `{}`: <dynamics {what}=\"{value}\"> is negative", j.name),
                        format!("{what} is >= 0 (a negative {what} would feed energy into the robot)"),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Joints by parent link, and the single root link.
type Located<'f> = dyn Fn(&str, &str, String, &str) -> ImportError + 'f;

fn tree(robot: &urdf_rs::Robot, link_index: &HashMap<&str, usize>, located: &Located) -> Result<(Vec<Vec<usize>>, usize), ImportError> {
    let mut child_joints = vec![Vec::new(); robot.links.len()];
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        let find = |name: &str, role: &str| {
            link_index.get(name).copied().ok_or_else(|| {
                located(
                    "joint",
                    &joint.name,
                    format!("joint `{}`: {role} link `{name}` is not defined", joint.name),
                    "every joint's <parent link> and <child link> must name a <link>",
                )
            })
        };
        let parent = find(&joint.parent.link, "parent")?;
        let child = find(&joint.child.link, "child")?;
        if let Some(other) = parent_joint[child] {
            return Err(located(
                "joint",
                &joint.name,
                format!("link `{}` is the child of two joints (`{}` and `{}`)", joint.child.link, robot.joints[other].name, joint.name),
                "a URDF robot is a tree: closed kinematic loops are not supported",
            ));
        }
        parent_joint[child] = Some(j);
        child_joints[parent].push(j);
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&l| parent_joint[l].is_none()).collect();
    match roots.as_slice() {
        [r] => Ok((child_joints, *r)),
        [] => Err(located("robot", &robot.name, "every link is a child of a joint: the joints form a loop".into(), "a URDF robot is a tree with one root link")),
        many => {
            let names: Vec<String> = many.iter().map(|&l| format!("`{}`", robot.links[l].name)).collect();
            Err(located(
                "link",
                &robot.links[many[1]].name,
                format!("the URDF has {} root links ({}); it must be one tree", many.len(), names.join(", ")),
                "connect the extra root links with joints (e.g. `fixed`) or remove them",
            ))
        }
    }
}

/// The robot's name, `robot` when the URDF gives none.
pub(super) fn robot_name(robot: &urdf_rs::Robot) -> &str {
    if robot.name.is_empty() { "robot" } else { robot.name.as_str() }
}
