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
    pub description: String,
    /// Uniform gravity in the inertial frame (m/s^2); zero when absent.
    pub gravity: [f64; 3],
    pub bodies: Vec<Body>,
    /// In file order; this is the order of coordinates. `joints[i].parent` is
    /// `world` or the child of some `joints[k]` with `k < i`.
    pub joints: Vec<Joint>,
    pub loads: Vec<Load>,
    /// Parameter paths that stay symbolic, as written (e.g. `bus.mass`,
    /// `bus.inertia`, `wheel_x.spring.stiffness`), validated to name something.
    pub symbolic: Vec<String>,
    /// Initial state per joint; absent entries are zero / identity.
    pub initial: Vec<InitialState>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Body {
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
    pub xx: f64,
    pub yy: f64,
    pub zz: f64,
    pub xy: f64,
    pub xz: f64,
    pub yz: f64,
    /// True when the file gave principal moments only (`inertia = [a, b, c]`)
    /// or derived them from a shape: the products are structurally zero.
    pub principal: bool,
}

impl Inertia {
    pub fn principal(xx: f64, yy: f64, zz: f64) -> Self {
        Inertia { xx, yy, zz, xy: 0.0, xz: 0.0, yz: 0.0, principal: true }
    }
    pub fn full(xx: f64, yy: f64, zz: f64, xy: f64, xz: f64, yz: f64) -> Self {
        Inertia { xx, yy, zz, xy, xz, yz, principal: false }
    }
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        [
            [self.xx, self.xy, self.xz],
            [self.xy, self.yy, self.yz],
            [self.xz, self.yz, self.zz],
        ]
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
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
    /// Full side lengths (m).
    Box { size: [f64; 3] },
    Cylinder { radius: f64, length: f64, axis: Axis },
    Sphere { radius: f64 },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    Free,
    Revolute,
    Prismatic,
    Spherical,
    Fixed,
}

impl JointKind {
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
    World,
    Body(BodyId),
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spring {
    /// N m / rad or N / m.
    pub stiffness: f64,
    /// N m s / rad or N s / m.
    pub damping: f64,
    /// Coordinate value at which the spring is relaxed.
    pub rest: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub parent: Parent,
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

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadKind {
    /// One input: force `u * direction` at `point`, both in the body's mechanical frame.
    Force { point: [f64; 3], direction: [f64; 3] },
    /// Three inputs: torque `[ux, uy, uz]` in the body's mechanical axes.
    Torque,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Load {
    pub name: String,
    pub body: BodyId,
    pub kind: LoadKind,
}

impl LoadKind {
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
