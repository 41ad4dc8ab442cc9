//! Parameters that may stay symbolic (`[parameters] symbolic = [...]`).
//!
//! A path names a scalar (`bus.mass`, `bus.inertia.xx`, `hinge.spring.stiffness`)
//! or a group of scalars (`bus.inertia`, `bus.com`, `arm1.parent_point`,
//! `hinge.spring`, `gravity`; `gravity.mu`, `gravity.j2` of a central field). Groups expand to their scalars; the inertia of a
//! body given by principal moments expands to `xx`, `yy`, `zz` only (its
//! products stay structurally zero).

use super::types::*;

const XYZ: [&str; 3] = ["x", "y", "z"];

/// One scalar of the model that derivations may keep as a symbol.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ParamRef {
    /// Mass of a body.
    Mass(BodyId),
    /// Component (0 = x, 1 = y, 2 = z) of a body's centre of mass.
    Com(BodyId, usize),
    /// Inertia entry (row, column) with row <= column.
    Inertia(BodyId, usize, usize),
    /// Component of a joint's `parent_point` (joint index, component).
    ParentPoint(usize, usize),
    /// Component of a joint's `child_point` (joint index, component).
    ChildPoint(usize, usize),
    /// Spring stiffness of a joint.
    Stiffness(usize),
    /// Damping of a joint.
    Damping(usize),
    /// Spring rest position of a joint.
    Rest(usize),
    /// Component of the gravity vector.
    Gravity(usize),
    /// `mu` of the central field (`gravity.mu`).
    GravityMu,
    /// The J2 coefficient (`gravity.j2.coefficient`).
    J2Coefficient,
    /// The J2 reference radius (`gravity.j2.radius`).
    J2Radius,
}

/// A symbolic parameter: a field of the generated `Params`.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// The model value it stands for.
    pub target: ParamRef,
    /// Dotted path, e.g. `bus.inertia.xx`.
    pub path: String,
    /// Rust field name, e.g. `bus_inertia_xx`.
    pub ident: String,
    /// Value from the model file (the `Default` of the generated field).
    pub value: f64,
}

const INERTIA_KEYS: [(&str, usize, usize); 6] =
    [("xx", 0, 0), ("yy", 1, 1), ("zz", 2, 2), ("xy", 0, 1), ("xz", 0, 2), ("yz", 1, 2)];

impl Model {
    /// Numeric value of a parameter in this model.
    pub fn param_value(&self, p: ParamRef) -> f64 {
        match p {
            ParamRef::Mass(b) => self.bodies[b].mass,
            ParamRef::Com(b, k) => self.bodies[b].com[k],
            ParamRef::Inertia(b, r, c) => self.bodies[b].inertia.matrix()[r][c],
            ParamRef::ParentPoint(j, k) => self.joints[j].parent_point[k],
            ParamRef::ChildPoint(j, k) => self.joints[j].child_point[k],
            ParamRef::Stiffness(j) => self.joints[j].spring.map_or(0.0, |s| s.stiffness),
            ParamRef::Damping(j) => self.joints[j].spring.map_or(0.0, |s| s.damping),
            ParamRef::Rest(j) => self.joints[j].spring.map_or(0.0, |s| s.rest),
            ParamRef::Gravity(k) => self.gravity[k],
            ParamRef::GravityMu => self.central_gravity.map_or(0.0, |c| c.mu),
            ParamRef::J2Coefficient => self.central_gravity.and_then(|c| c.j2).map_or(0.0, |j| j.coefficient),
            ParamRef::J2Radius => self.central_gravity.and_then(|c| c.j2).map_or(0.0, |j| j.radius),
        }
    }

    /// Dotted path of a parameter (`bus.inertia.xx`).
    pub fn param_path(&self, p: ParamRef) -> String {
        let body = |b: BodyId| &self.bodies[b].name;
        let joint = |j: usize| &self.joints[j].name;
        match p {
            ParamRef::Mass(b) => format!("{}.mass", body(b)),
            ParamRef::Com(b, k) => format!("{}.com.{}", body(b), XYZ[k]),
            ParamRef::Inertia(b, r, c) => {
                let key = INERTIA_KEYS.iter().find(|e| e.1 == r && e.2 == c).map_or("xx", |e| e.0);
                format!("{}.inertia.{key}", body(b))
            }
            ParamRef::ParentPoint(j, k) => format!("{}.parent_point.{}", joint(j), XYZ[k]),
            ParamRef::ChildPoint(j, k) => format!("{}.child_point.{}", joint(j), XYZ[k]),
            ParamRef::Stiffness(j) => format!("{}.spring.stiffness", joint(j)),
            ParamRef::Damping(j) => format!("{}.spring.damping", joint(j)),
            ParamRef::Rest(j) => format!("{}.spring.rest", joint(j)),
            ParamRef::Gravity(k) => format!("gravity.{}", XYZ[k]),
            ParamRef::GravityMu => "gravity.mu".into(),
            ParamRef::J2Coefficient => "gravity.j2.coefficient".into(),
            ParamRef::J2Radius => "gravity.j2.radius".into(),
        }
    }

    /// The scalars a `[parameters] symbolic` path names, or `None` if it names nothing.
    pub fn expand_param_path(&self, path: &str) -> Option<Vec<ParamRef>> {
        let parts: Vec<&str> = path.split('.').collect();
        if parts[0] == "gravity" {
            return self.gravity_params(&parts);
        }
        // Body and joint names are separate namespaces (a wheel's joint is
        // often named like the wheel), and their fields are disjoint.
        if let Some(b) = self.body_index(parts[0])
            && let Some(found) = self.body_params(b, &parts[1..])
        {
            return Some(found);
        }
        self.joint_index(parts[0]).and_then(|j| self.joint_params(j, &parts[1..]))
    }

    /// `gravity`, `gravity.x`, or the central field's `gravity.mu` and `gravity.j2...`.
    fn gravity_params(&self, parts: &[&str]) -> Option<Vec<ParamRef>> {
        if let Some(c) = self.central_gravity {
            let j2 = if c.j2.is_some() { vec![ParamRef::J2Coefficient, ParamRef::J2Radius] } else { Vec::new() };
            return match parts {
                [_] => Some([vec![ParamRef::GravityMu], j2].concat()),
                [_, "mu"] => Some(vec![ParamRef::GravityMu]),
                [_, "j2"] if !j2.is_empty() => Some(j2),
                [_, "j2", "coefficient"] if !j2.is_empty() => Some(vec![ParamRef::J2Coefficient]),
                [_, "j2", "radius"] if !j2.is_empty() => Some(vec![ParamRef::J2Radius]),
                _ => None,
            };
        }
        match parts {
            [_] => Some((0..3).map(ParamRef::Gravity).collect()),
            [_, c] => XYZ.iter().position(|x| x == c).map(|k| vec![ParamRef::Gravity(k)]),
            _ => None,
        }
    }

    /// The fields of body `b` (`mass`, `com[.x]`, `inertia[.ixx]`).
    fn body_params(&self, b: BodyId, fields: &[&str]) -> Option<Vec<ParamRef>> {
        let principal = self.bodies[b].inertia.principal;
        match *fields {
            ["mass"] => Some(vec![ParamRef::Mass(b)]),
            ["com"] => Some((0..3).map(|k| ParamRef::Com(b, k)).collect()),
            ["com", c] => XYZ.iter().position(|x| *x == c).map(|k| vec![ParamRef::Com(b, k)]),
            ["inertia"] => Some(
                INERTIA_KEYS
                    .iter()
                    .filter(|e| !principal || e.1 == e.2)
                    .map(|e| ParamRef::Inertia(b, e.1, e.2))
                    .collect(),
            ),
            ["inertia", key] => INERTIA_KEYS
                .iter()
                .find(|e| e.0 == key && (!principal || e.1 == e.2))
                .map(|e| vec![ParamRef::Inertia(b, e.1, e.2)]),
            _ => None,
        }
    }

    /// The fields of joint `j` (`parent_point[.x]`, `child_point[.x]`, `spring[.stiffness]`).
    fn joint_params(&self, j: usize, fields: &[&str]) -> Option<Vec<ParamRef>> {
        let has_spring = self.joints[j].spring.is_some();
        match *fields {
            ["parent_point"] => Some((0..3).map(|k| ParamRef::ParentPoint(j, k)).collect()),
            ["child_point"] => Some((0..3).map(|k| ParamRef::ChildPoint(j, k)).collect()),
            ["parent_point", c] => {
                XYZ.iter().position(|x| *x == c).map(|k| vec![ParamRef::ParentPoint(j, k)])
            }
            ["child_point", c] => {
                XYZ.iter().position(|x| *x == c).map(|k| vec![ParamRef::ChildPoint(j, k)])
            }
            ["spring"] if has_spring => {
                Some(vec![ParamRef::Stiffness(j), ParamRef::Damping(j), ParamRef::Rest(j)])
            }
            ["spring", "stiffness"] if has_spring => Some(vec![ParamRef::Stiffness(j)]),
            ["spring", "damping"] if has_spring => Some(vec![ParamRef::Damping(j)]),
            ["spring", "rest"] if has_spring => Some(vec![ParamRef::Rest(j)]),
            _ => None,
        }
    }

    /// The symbolic parameters, deduplicated, in a stable order (the order of
    /// first mention in `[parameters] symbolic`).
    pub fn parameters(&self) -> Vec<Parameter> {
        let mut seen = Vec::new();
        for path in &self.symbolic {
            for p in self.expand_param_path(path).unwrap_or_default() {
                if !seen.contains(&p) {
                    seen.push(p);
                }
            }
        }
        seen.into_iter()
            .map(|p| {
                let path = self.param_path(p);
                Parameter { target: p, ident: path.replace('.', "_"), path, value: self.param_value(p) }
            })
            .collect()
    }
}
