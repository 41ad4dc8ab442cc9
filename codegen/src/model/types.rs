//! The validated multibody model: what every derivation starts from.
//!
//! A `Model` is only ever produced by validation (from a model file or from
//! [`crate::model::ModelBuilder`]), so every value in it is finite and
//! physically meaningful: positive masses, positive-definite inertias that
//! satisfy the triangle inequality, unit axes and orientations, and joints
//! listed so that each parent comes before its children (a tree rooted at
//! `world`). Conventions: `docs/model-format.md`.

/// Index of a body in [`Model::bodies`].
pub type BodyId = usize;

/// A multibody system: bodies connected by joints in a tree rooted at `world`.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// snake_case identifier; the generated type is its CamelCase.
    pub name: String,
    /// One-line description (`description`), possibly empty.
    pub description: String,
    /// Uniform gravity in the inertial frame (m/s^2); zero when absent or
    /// when the field is [`Model::central_gravity`].
    pub gravity: [f64; 3],
    /// A central gravity field (`[gravity] central`), instead of `gravity`.
    pub central_gravity: Option<CentralGravity>,
    /// The bodies, in file order ([`BodyId`] indexes them).
    pub bodies: Vec<Body>,
    /// In file order; this is the order of coordinates. `joints[i].parent` is
    /// `world` or the child of some `joints[k]` with `k < i`.
    pub joints: Vec<Joint>,
    /// External loads, in file order: their inputs follow the joints'.
    pub loads: Vec<Load>,
    /// Parameter paths that stay symbolic, as written (e.g. `bus.mass`,
    /// `bus.inertia`, `wheel_x.spring.stiffness`), validated to name something.
    pub symbolic: Vec<String>,
    /// Initial state per joint; absent entries are zero / identity.
    pub initial: Vec<InitialState>,
}

/// A central body at the inertial origin (`[gravity] central`,
/// docs/model-format.md "Orbit environment"): every body feels the point-mass
/// field at its centre of mass, plus J2 and the gravity-gradient torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentralGravity {
    /// Gravitational parameter `mu = G M` (m^3/s^2), > 0.
    pub mu: f64,
    /// The zonal J2 term about the inertial z axis, if given.
    pub j2: Option<J2>,
    /// Whether each body also feels the gravity-gradient torque about its CoM.
    pub gradient: bool,
}

/// The J2 zonal harmonic of a central body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct J2 {
    /// Dimensionless `J2` (1.08262668e-3 for the Earth).
    pub coefficient: f64,
    /// Reference (equatorial) radius `R` (m), > 0.
    pub radius: f64,
}

/// A rigid body (`[[bodies]]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Unique name (an identifier, not `world`).
    pub name: String,
    /// kg, > 0.
    pub mass: f64,
    /// Centre of mass in the mechanical frame (m).
    pub com: [f64; 3],
    /// Inertia tensor about the CoM, axes parallel to the mechanical frame.
    pub inertia: Inertia,
    /// Drawing shape (also the source of `inertia` when the file omitted it).
    pub shape: Option<Shape>,
}

/// Inertia tensor about the CoM (kg m^2). The entries are those of the
/// tensor matrix: `xy` is the matrix element `I[0][1] = -∫ x y dm`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// `Ixx`.
    pub xx: f64,
    /// `Iyy`.
    pub yy: f64,
    /// `Izz`.
    pub zz: f64,
    /// `Ixy`, the matrix element `I[0][1]`.
    pub xy: f64,
    /// `Ixz`, the matrix element `I[0][2]`.
    pub xz: f64,
    /// `Iyz`, the matrix element `I[1][2]`.
    pub yz: f64,
    /// True when the file gave principal moments only (`inertia = [a, b, c]`)
    /// or derived them from a shape: the products are structurally zero.
    pub principal: bool,
}

impl Inertia {
    /// Principal moments about the mechanical axes (products zero).
    pub fn principal(xx: f64, yy: f64, zz: f64) -> Self {
        Inertia { xx, yy, zz, xy: 0.0, xz: 0.0, yz: 0.0, principal: true }
    }
    /// The full tensor from its matrix entries.
    pub fn full(xx: f64, yy: f64, zz: f64, xy: f64, xz: f64, yz: f64) -> Self {
        Inertia { xx, yy, zz, xy, xz, yz, principal: false }
    }
    /// The symmetric 3x3 tensor matrix.
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        [
            [self.xx, self.xy, self.xz],
            [self.xy, self.yy, self.yz],
            [self.xz, self.yz, self.zz],
        ]
    }
}

/// A coordinate axis of a body's mechanical frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

impl Axis {
    /// 0, 1 or 2 for x, y, z.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// A homogeneous solid centred on the CoM, axes parallel to the mechanical frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A box.
    Box {
        /// Full side lengths `[x, y, z]` (m).
        size: [f64; 3],
    },
    /// A cylinder (a disc is a short one).
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along `axis` (m).
        length: f64,
        /// The mechanical axis it is aligned with.
        axis: Axis,
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
}

/// The kinds of joint (docs/model-format.md, "Coordinates and state").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// 6 DoF: position (3) and quaternion (4); velocity (3) and angular velocity (3).
    Free,
    /// Rotation about `axis`: angle and rate.
    Revolute,
    /// Translation along `axis`: displacement and rate.
    Prismatic,
    /// Rotation: quaternion (4) and angular velocity (3).
    Spherical,
    /// No motion: the child is rigidly attached to the parent.
    Fixed,
}

impl JointKind {
    /// The `kind` value of the model file.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Free => "free",
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
            JointKind::Spherical => "spherical",
            JointKind::Fixed => "fixed",
        }
    }
}

/// The parent side of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Parent {
    /// The inertial frame `world`.
    World,
    /// A body of the model.
    Body(BodyId),
}

/// A linear spring and damper on a revolute or prismatic coordinate:
/// generalized force `-stiffness (q - rest) - damping qdot`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spring {
    /// N m / rad or N / m.
    pub stiffness: f64,
    /// N m s / rad or N s / m.
    pub damping: f64,
    /// Coordinate value at which the spring is relaxed.
    pub rest: f64,
}

/// A joint (`[[joints]]`): the motion of its outer frame F_JO, fixed in
/// the child, relative to its inner frame F_JI, fixed in the parent.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Unique name (an identifier); coordinates are `<name>.<coordinate>`.
    pub name: String,
    /// Joint kind.
    pub kind: JointKind,
    /// `world` or a body that an earlier joint moves.
    pub parent: Parent,
    /// The body this joint moves.
    pub child: BodyId,
    /// Origin of the inner frame F_JI in the parent's mechanical frame (m).
    pub parent_point: [f64; 3],
    /// Origin of the outer frame F_JO in the child's mechanical frame (m).
    pub child_point: [f64; 3],
    /// Unit axis in F_JI (revolute, prismatic); `[0, 0, 1]` for other kinds.
    pub axis: [f64; 3],
    /// Unit quaternion `[qx, qy, qz, qs]` of F_JI w.r.t. the parent's mechanical frame.
    pub orientation: [f64; 4],
    /// One input per actuated revolute/prismatic joint.
    pub actuated: bool,
    /// Revolute/prismatic only.
    pub spring: Option<Spring>,
}

/// What a load applies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadKind {
    /// One input: force `u * direction` at `point`, both in the body's mechanical frame.
    Force {
        /// Point of application (m).
        point: [f64; 3],
        /// Unit direction.
        direction: [f64; 3],
    },
    /// Three inputs: torque `[ux, uy, uz]` in the body's mechanical axes.
    Torque,
}

/// An external load (`[[loads]]`), driven by inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Load {
    /// Unique name: the input is `<name>` (force) or `<name>.x|y|z` (torque).
    pub name: String,
    /// The body it acts on.
    pub body: BodyId,
    /// Force or torque.
    pub kind: LoadKind,
}

impl LoadKind {
    /// Number of inputs: 1 for a force, 3 for a torque.
    pub fn nu(&self) -> usize {
        match self {
            LoadKind::Force { .. } => 1,
            LoadKind::Torque => 3,
        }
    }
}

/// Initial values of one joint's coordinates (`[initial]` in the model file).
#[derive(Debug, Clone, PartialEq)]
pub struct InitialState {
    /// Index into [`Model::joints`].
    pub joint: usize,
    /// Position coordinates of this joint (length `kind.nq()`), quaternions unit.
    pub q: Vec<f64>,
    /// Velocity coordinates of this joint (length `kind.nv()`).
    pub v: Vec<f64>,
}
