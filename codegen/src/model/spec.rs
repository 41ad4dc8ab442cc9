//! The unvalidated model: what a model file says (with the place of every
//! value) or what the Rust builder was given. Both go through the same
//! validation (validate.rs) into a [`crate::model::Model`].

use super::diagnostics::Span;
use super::types::{JointKind, Shape, Spring};

/// One value of the spec.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Field<T> {
    /// Not given.
    #[default]
    Absent,
    /// Given but unusable; the problem has already been reported.
    Bad,
    /// Given, with its place in the source.
    Given(T, Span),
}

impl<T> Field<T> {
    pub fn given(value: T) -> Self {
        Field::Given(value, None)
    }
    pub fn value(&self) -> Option<&T> {
        match self {
            Field::Given(v, _) => Some(v),
            _ => None,
        }
    }
    pub fn span(&self) -> Span {
        match self {
            Field::Given(_, s) => s.clone(),
            _ => None,
        }
    }
    pub fn is_absent(&self) -> bool {
        matches!(self, Field::Absent)
    }
}

/// Inertia as written: principal moments or the full tensor (matrix entries).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InertiaSpec {
    Principal([f64; 3]),
    Full { xx: f64, yy: f64, zz: f64, xy: f64, xz: f64, yz: f64 },
}

/// A `[[bodies]]` entry (builder: [`BodySpec::new`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BodySpec {
    /// The whole entry.
    pub(crate) span: Span,
    pub(crate) name: Field<String>,
    pub(crate) mass: Field<f64>,
    pub(crate) com: Field<[f64; 3]>,
    pub(crate) inertia: Field<InertiaSpec>,
    pub(crate) shape: Field<Shape>,
}

/// A `[[joints]]` entry (builder: [`JointSpec::free`], [`JointSpec::revolute`], ...).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointSpec {
    pub(crate) span: Span,
    pub(crate) name: Field<String>,
    pub(crate) kind: Field<JointKind>,
    pub(crate) parent: Field<String>,
    pub(crate) child: Field<String>,
    pub(crate) parent_point: Field<[f64; 3]>,
    pub(crate) child_point: Field<[f64; 3]>,
    pub(crate) axis: Field<[f64; 3]>,
    pub(crate) orientation: Field<[f64; 4]>,
    pub(crate) actuated: Field<bool>,
    pub(crate) spring: Field<Spring>,
}

/// Kind of a `[[loads]]` entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadKindSpec {
    Force,
    Torque,
}

/// A `[[loads]]` entry (builder: [`LoadSpec::force`], [`LoadSpec::torque`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LoadSpec {
    pub(crate) span: Span,
    pub(crate) name: Field<String>,
    pub(crate) body: Field<String>,
    pub(crate) kind: Field<LoadKindSpec>,
    pub(crate) point: Field<[f64; 3]>,
    pub(crate) direction: Field<[f64; 3]>,
}

/// The keys of an `[initial]` entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialKey {
    /// `position` (free joint, 3 values).
    Position,
    /// `orientation` (free or spherical joint, quaternion, 4 values).
    Orientation,
    /// `velocity` (free joint, 3 values).
    Velocity,
    /// `angular_velocity` (free or spherical joint, 3 values).
    AngularVelocity,
    /// `angle` (revolute joint).
    Angle,
    /// `rate` (revolute or prismatic joint).
    Rate,
    /// `displacement` (prismatic joint).
    Displacement,
    /// `semi_major_axis` (free joint in a central field, m).
    SemiMajorAxis,
    /// `altitude` (free joint in a central field: of a circular orbit above `j2.radius`, m).
    Altitude,
    /// `eccentricity` (free joint in a central field).
    Eccentricity,
    /// `inclination` (free joint in a central field, rad).
    Inclination,
    /// `raan` (free joint in a central field, rad).
    Raan,
    /// `argument_of_perigee` (free joint in a central field, rad).
    ArgumentOfPerigee,
    /// `true_anomaly` (free joint in a central field, rad).
    TrueAnomaly,
    /// `orientation_lvlh` (free joint: quaternion of `F_JO` w.r.t. the LVLH frame).
    OrientationLvlh,
    /// `angular_velocity_lvlh` (free joint: relative to the LVLH frame, in `F_JO`, rad/s).
    AngularVelocityLvlh,
}

impl InitialKey {
    /// Every key, in the order of this enum.
    pub const ALL: [InitialKey; 16] = [
        InitialKey::Position,
        InitialKey::Orientation,
        InitialKey::Velocity,
        InitialKey::AngularVelocity,
        InitialKey::Angle,
        InitialKey::Rate,
        InitialKey::Displacement,
        InitialKey::SemiMajorAxis,
        InitialKey::Altitude,
        InitialKey::Eccentricity,
        InitialKey::Inclination,
        InitialKey::Raan,
        InitialKey::ArgumentOfPerigee,
        InitialKey::TrueAnomaly,
        InitialKey::OrientationLvlh,
        InitialKey::AngularVelocityLvlh,
    ];

    /// The orbit keys a free joint accepts besides its coordinates
    /// (docs/model-format.md, "Orbit environment"): resolved into them.
    pub const ORBIT: [InitialKey; 9] = [
        InitialKey::SemiMajorAxis,
        InitialKey::Altitude,
        InitialKey::Eccentricity,
        InitialKey::Inclination,
        InitialKey::Raan,
        InitialKey::ArgumentOfPerigee,
        InitialKey::TrueAnomaly,
        InitialKey::OrientationLvlh,
        InitialKey::AngularVelocityLvlh,
    ];

    /// The key as written in the model file.
    pub fn as_str(self) -> &'static str {
        match self {
            InitialKey::Position => "position",
            InitialKey::Orientation => "orientation",
            InitialKey::Velocity => "velocity",
            InitialKey::AngularVelocity => "angular_velocity",
            InitialKey::Angle => "angle",
            InitialKey::Rate => "rate",
            InitialKey::Displacement => "displacement",
            InitialKey::SemiMajorAxis => "semi_major_axis",
            InitialKey::Altitude => "altitude",
            InitialKey::Eccentricity => "eccentricity",
            InitialKey::Inclination => "inclination",
            InitialKey::Raan => "raan",
            InitialKey::ArgumentOfPerigee => "argument_of_perigee",
            InitialKey::TrueAnomaly => "true_anomaly",
            InitialKey::OrientationLvlh => "orientation_lvlh",
            InitialKey::AngularVelocityLvlh => "angular_velocity_lvlh",
        }
    }

    /// The key written `s`, if it is one.
    pub fn from_str(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.as_str() == s)
    }

    /// Number of values (a scalar is 1).
    pub fn len(self) -> usize {
        match self {
            InitialKey::Orientation | InitialKey::OrientationLvlh => 4,
            InitialKey::Position | InitialKey::Velocity | InitialKey::AngularVelocity | InitialKey::AngularVelocityLvlh => 3,
            _ => 1,
        }
    }

    /// The keys a joint kind accepts (docs/model-format.md, `[initial]`).
    pub fn for_kind(kind: JointKind) -> &'static [InitialKey] {
        use InitialKey::*;
        match kind {
            JointKind::Free => &[Position, Orientation, Velocity, AngularVelocity],
            JointKind::Spherical => &[Orientation, AngularVelocity],
            JointKind::Revolute => &[Angle, Rate],
            JointKind::Prismatic => &[Displacement, Rate],
            JointKind::Fixed => &[],
        }
    }

    /// Where this key's values sit in the `q` (true) or `v` slice of a joint
    /// of `kind` (docs/model-format.md, "Coordinates and state"): quaternions
    /// and their angular velocities where the joint model puts them, the
    /// other coordinates first. `None` for the orbit keys, which are
    /// converted to a state, not stored.
    pub fn slot(self, kind: JointKind) -> Option<(bool, usize)> {
        use InitialKey::*;
        let joint = kind.model();
        match self {
            Orientation => joint.quaternion_at().map(|at| (true, at)),
            AngularVelocity => joint.quaternion_rate_at().map(|at| (false, at)),
            Position | Angle | Displacement => Some((true, 0)),
            Velocity | Rate => Some((false, 0)),
            _ => None,
        }
    }
}

/// One `[initial]` entry: the initial coordinates of the joint `joint`
/// (builder: [`InitialSpec::new`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InitialSpec {
    pub(crate) span: Span,
    pub(crate) joint: Field<String>,
    pub(crate) values: Vec<(InitialKey, Field<Vec<f64>>)>,
}

/// `[gravity] central`, `j2` and `gradient` as written.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CentralSpec {
    /// `central = { mu }`, the span of the whole `central` value.
    pub(crate) mu: Field<f64>,
    /// `j2 = { coefficient, radius }`.
    pub(crate) j2: Field<super::types::J2>,
    /// `gradient = true|false`.
    pub(crate) gradient: Field<bool>,
}

/// A whole model before validation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelSpec {
    pub(crate) name: Field<String>,
    pub(crate) description: Field<String>,
    pub(crate) gravity: Field<[f64; 3]>,
    /// `[gravity] central = { mu }`, `j2`, `gradient`.
    pub(crate) central: CentralSpec,
    pub(crate) bodies: Vec<BodySpec>,
    /// `bodies` was given but is not an array of tables (already reported).
    pub(crate) bodies_bad: bool,
    pub(crate) joints: Vec<JointSpec>,
    pub(crate) loads: Vec<LoadSpec>,
    pub(crate) symbolic: Vec<Field<String>>,
    pub(crate) initial: Vec<InitialSpec>,
}
