//! Building a [`Model`] in Rust. The builder fills the same [`ModelSpec`] a
//! model file does and runs the same validation, so a model built here equals
//! the one read from the equivalent file.
//!
//! ```
//! use eomgen::model::{BodySpec, JointSpec, Model};
//! let model = Model::builder()
//!     .name("pendulum")
//!     .gravity([0.0, 0.0, -9.81])
//!     .body(BodySpec::new("bob", 1.0).com([0.0, 0.0, -1.0]).inertia_principal([0.01, 0.01, 0.01]))
//!     .joint(JointSpec::revolute("pivot", "world", "bob", [0.0, 1.0, 0.0]))
//!     .build()
//!     .unwrap();
//! assert_eq!(model.nq(), 1);
//! ```

use super::diagnostics::ModelErrors;
use super::spec::*;
use super::types::{JointKind, Model, Shape, Spring};
use super::validate::validate;

/// File name used in errors of built models.
pub const BUILDER_FILE: &str = "<builder>";

/// Builder of a [`Model`]; see the module documentation.
#[derive(Debug, Clone, Default)]
pub struct ModelBuilder {
    spec: ModelSpec,
}

impl Model {
    /// Starts a model in Rust (see [`ModelBuilder`]).
    pub fn builder() -> ModelBuilder {
        ModelBuilder::default()
    }
}

impl ModelBuilder {
    /// Model name (`name`): a snake_case identifier.
    pub fn name(mut self, name: impl Into<String>) -> Self {
        self.spec.name = Field::given(name.into());
        self
    }
    /// Description (`description`).
    pub fn description(mut self, text: impl Into<String>) -> Self {
        self.spec.description = Field::given(text.into());
        self
    }
    /// Uniform gravity in the inertial frame (m/s^2).
    pub fn gravity(mut self, g: [f64; 3]) -> Self {
        self.spec.gravity = Field::given(g);
        self
    }
    /// A central gravity field instead of uniform gravity (`[gravity] central`, `j2`, `gradient`).
    pub fn central_gravity(mut self, c: crate::model::CentralGravity) -> Self {
        self.spec.central = crate::model::spec::CentralSpec {
            mu: Field::given(c.mu),
            j2: c.j2.map_or(Field::Absent, Field::given),
            gradient: Field::given(c.gradient),
        };
        self
    }
    /// Adds a body (`[[bodies]]`).
    pub fn body(mut self, body: BodySpec) -> Self {
        self.spec.bodies.push(body);
        self
    }
    /// Joints in order: this is the order of the coordinates.
    pub fn joint(mut self, joint: JointSpec) -> Self {
        self.spec.joints.push(joint);
        self
    }
    /// Adds an external load (`[[loads]]`); its inputs follow the joints'.
    pub fn load(mut self, load: LoadSpec) -> Self {
        self.spec.loads.push(load);
        self
    }
    /// A `[parameters] symbolic` path (e.g. `bus.mass`, `hinge.spring.stiffness`).
    pub fn symbolic(mut self, path: impl Into<String>) -> Self {
        self.spec.symbolic.push(Field::given(path.into()));
        self
    }
    /// Initial values of one joint's coordinates (`[initial]`).
    pub fn initial(mut self, initial: InitialSpec) -> Self {
        self.spec.initial.push(initial);
        self
    }
    /// Validates (every rule of a model file) and returns the model or all problems.
    pub fn build(self) -> Result<Model, ModelErrors> {
        validate(&self.spec, &None).map_err(|e| ModelErrors::new(BUILDER_FILE, None, e))
    }
}

impl BodySpec {
    /// A body of `mass` kg; give its inertia or a shape.
    pub fn new(name: impl Into<String>, mass: f64) -> Self {
        BodySpec { name: Field::given(name.into()), mass: Field::given(mass), ..Default::default() }
    }
    /// Centre of mass in the mechanical frame (m).
    pub fn com(mut self, com: [f64; 3]) -> Self {
        self.com = Field::given(com);
        self
    }
    /// Principal moments about the CoM, axes parallel to the mechanical frame (kg m^2).
    pub fn inertia_principal(mut self, moments: [f64; 3]) -> Self {
        self.inertia = Field::given(InertiaSpec::Principal(moments));
        self
    }
    /// Full tensor about the CoM; the products are matrix entries (`xy = I[0][1] = -∫xy dm`).
    pub fn inertia_full(mut self, xx: f64, yy: f64, zz: f64, xy: f64, xz: f64, yz: f64) -> Self {
        self.inertia = Field::given(InertiaSpec::Full { xx, yy, zz, xy, xz, yz });
        self
    }
    /// Drawing shape; also the homogeneous inertia when none is given.
    pub fn shape(mut self, shape: Shape) -> Self {
        self.shape = Field::given(shape);
        self
    }
}

impl JointSpec {
    fn new(name: impl Into<String>, kind: JointKind, parent: impl Into<String>, child: impl Into<String>) -> Self {
        JointSpec {
            name: Field::given(name.into()),
            kind: Field::given(kind),
            parent: Field::given(parent.into()),
            child: Field::given(child.into()),
            ..Default::default()
        }
    }
    /// 6 DoF: position and quaternion of F_JO in F_JI.
    pub fn free(name: impl Into<String>, parent: impl Into<String>, child: impl Into<String>) -> Self {
        Self::new(name, JointKind::Free, parent, child)
    }
    /// Rotation only: a quaternion of F_JO w.r.t. F_JI.
    pub fn spherical(name: impl Into<String>, parent: impl Into<String>, child: impl Into<String>) -> Self {
        Self::new(name, JointKind::Spherical, parent, child)
    }
    /// No motion: the child is rigidly attached.
    pub fn fixed(name: impl Into<String>, parent: impl Into<String>, child: impl Into<String>) -> Self {
        Self::new(name, JointKind::Fixed, parent, child)
    }
    /// Rotation about `axis` (in the inner frame F_JI; normalised).
    pub fn revolute(
        name: impl Into<String>,
        parent: impl Into<String>,
        child: impl Into<String>,
        axis: [f64; 3],
    ) -> Self {
        Self::new(name, JointKind::Revolute, parent, child).axis(axis)
    }
    /// Translation along `axis` (in the inner frame F_JI; normalised).
    pub fn prismatic(
        name: impl Into<String>,
        parent: impl Into<String>,
        child: impl Into<String>,
        axis: [f64; 3],
    ) -> Self {
        Self::new(name, JointKind::Prismatic, parent, child).axis(axis)
    }
    /// Joint axis in F_JI (revolute, prismatic; normalised).
    pub fn axis(mut self, axis: [f64; 3]) -> Self {
        self.axis = Field::given(axis);
        self
    }
    /// Origin of F_JI in the parent's mechanical frame (m).
    pub fn parent_point(mut self, p: [f64; 3]) -> Self {
        self.parent_point = Field::given(p);
        self
    }
    /// Origin of F_JO in the child's mechanical frame (m).
    pub fn child_point(mut self, p: [f64; 3]) -> Self {
        self.child_point = Field::given(p);
        self
    }
    /// Unit quaternion `[qx, qy, qz, qs]` of F_JI w.r.t. the parent's mechanical frame.
    pub fn orientation(mut self, q: [f64; 4]) -> Self {
        self.orientation = Field::given(q);
        self
    }
    /// Whether the coordinate has an input (default true for revolute and prismatic).
    pub fn actuated(mut self, actuated: bool) -> Self {
        self.actuated = Field::given(actuated);
        self
    }
    /// Generalized force `-stiffness (q - rest) - damping qdot`.
    pub fn spring(mut self, stiffness: f64, damping: f64, rest: f64) -> Self {
        self.spring = Field::given(Spring { stiffness, damping, rest });
        self
    }
}

impl LoadSpec {
    /// One input: force `u * direction` at `point` (body's mechanical frame; direction normalised).
    pub fn force(name: impl Into<String>, body: impl Into<String>, point: [f64; 3], direction: [f64; 3]) -> Self {
        LoadSpec {
            name: Field::given(name.into()),
            body: Field::given(body.into()),
            kind: Field::given(LoadKindSpec::Force),
            point: Field::given(point),
            direction: Field::given(direction),
            ..Default::default()
        }
    }
    /// Three inputs: a torque in the body's mechanical axes.
    pub fn torque(name: impl Into<String>, body: impl Into<String>) -> Self {
        LoadSpec {
            name: Field::given(name.into()),
            body: Field::given(body.into()),
            kind: Field::given(LoadKindSpec::Torque),
            ..Default::default()
        }
    }
}

impl InitialSpec {
    /// Initial coordinates of joint `joint`; unset ones are zero / identity.
    pub fn new(joint: impl Into<String>) -> Self {
        InitialSpec { joint: Field::given(joint.into()), ..Default::default() }
    }
    pub(crate) fn set(mut self, key: InitialKey, values: &[f64]) -> Self {
        self.values.push((key, Field::given(values.to_vec())));
        self
    }
    /// Free joint: position of F_JO's origin in F_JI (m).
    pub fn position(self, p: [f64; 3]) -> Self {
        self.set(InitialKey::Position, &p)
    }
    /// Free or spherical joint: quaternion `[qx, qy, qz, qs]` (normalised).
    pub fn orientation(self, q: [f64; 4]) -> Self {
        self.set(InitialKey::Orientation, &q)
    }
    /// Free joint: velocity of F_JO's origin in F_JI (m/s).
    pub fn velocity(self, v: [f64; 3]) -> Self {
        self.set(InitialKey::Velocity, &v)
    }
    /// Free or spherical joint: angular velocity of the child relative to the parent, in F_JO (rad/s).
    pub fn angular_velocity(self, w: [f64; 3]) -> Self {
        self.set(InitialKey::AngularVelocity, &w)
    }
    /// Revolute joint: angle (rad).
    pub fn angle(self, a: f64) -> Self {
        self.set(InitialKey::Angle, &[a])
    }
    /// Prismatic joint: displacement (m).
    pub fn displacement(self, d: f64) -> Self {
        self.set(InitialKey::Displacement, &[d])
    }
    /// Revolute or prismatic joint: rate (rad/s or m/s).
    pub fn rate(self, r: f64) -> Self {
        self.set(InitialKey::Rate, &[r])
    }
}
