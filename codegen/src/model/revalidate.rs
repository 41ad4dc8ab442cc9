//! A validated model with some parameter values changed (`--param` of
//! `eomgen eval` and `simulate`), validated again by exactly the rules and
//! messages of a model file: the model is written back into a
//! [`ModelSpec`] and goes through validate.rs.

use super::diagnostics::ModelError;
use super::params::ParamRef;
use super::spec::*;
use super::types::*;
use super::validate::validate;

impl Model {
    /// This model with `values` set, if it still passes every rule of a model
    /// file; else the problems, worded as for the file (without places).
    pub fn with_param_values(&self, values: &[(ParamRef, f64)]) -> Result<Model, Vec<ModelError>> {
        let mut changed = self.clone();
        for &(p, x) in values {
            changed.set_param(p, x);
        }
        changed.revalidated()
    }

    /// This model run through every rule of a model file again (after its
    /// fields were changed in place, e.g. by a campaign's dispersions). A
    /// valid model comes back equal to itself.
    pub fn revalidated(&self) -> Result<Model, Vec<ModelError>> {
        validate(&self.to_spec(), &None)
    }

    /// Message and hint ("did you mean ...") for a parameter path that names nothing.
    pub fn explain_bad_param_path(&self, path: &str) -> (String, String) {
        super::validate::explain_bad_path(self, path)
    }

    /// Sets the value a parameter path names, without validation (see
    /// [`Model::revalidated`]).
    pub fn set_param(&mut self, p: ParamRef, x: f64) {
        match p {
            ParamRef::Mass(b) => self.bodies[b].mass = x,
            ParamRef::Com(b, k) => self.bodies[b].com[k] = x,
            ParamRef::Inertia(b, r, c) => {
                let i = &mut self.bodies[b].inertia;
                let entry = match (r, c) {
                    (0, 0) => &mut i.xx,
                    (1, 1) => &mut i.yy,
                    (2, 2) => &mut i.zz,
                    (0, 1) => &mut i.xy,
                    (0, 2) => &mut i.xz,
                    _ => &mut i.yz,
                };
                *entry = x;
            }
            ParamRef::ParentPoint(j, k) => self.joints[j].parent_point[k] = x,
            ParamRef::ChildPoint(j, k) => self.joints[j].child_point[k] = x,
            ParamRef::Stiffness(j) => self.joints[j].spring.iter_mut().for_each(|s| s.stiffness = x),
            ParamRef::Damping(j) => self.joints[j].spring.iter_mut().for_each(|s| s.damping = x),
            ParamRef::Rest(j) => self.joints[j].spring.iter_mut().for_each(|s| s.rest = x),
            ParamRef::Gravity(k) => self.gravity[k] = x,
            ParamRef::GravityMu => self.central_gravity.iter_mut().for_each(|c| c.mu = x),
            ParamRef::J2Coefficient => self.central_gravity.iter_mut().flat_map(|c| &mut c.j2).for_each(|j| j.coefficient = x),
            ParamRef::J2Radius => self.central_gravity.iter_mut().flat_map(|c| &mut c.j2).for_each(|j| j.radius = x),
        }
    }

    /// The spec a model file equivalent to this model would give.
    pub(crate) fn to_spec(&self) -> ModelSpec {
        ModelSpec {
            name: Field::given(self.name.clone()),
            description: Field::given(self.description.clone()),
            gravity: if self.central_gravity.is_some() && self.gravity == [0.0; 3] { Field::Absent } else { Field::given(self.gravity) },
            central: self.central_gravity.map_or_else(CentralSpec::default, |c| CentralSpec {
                mu: Field::given(c.mu),
                j2: c.j2.map_or(Field::Absent, Field::given),
                gradient: Field::given(c.gradient),
            }),
            bodies: self.bodies.iter().map(body_spec).collect(),
            bodies_bad: false,
            joints: self.joints.iter().map(|j| self.joint_spec(j)).collect(),
            loads: self.loads.iter().map(|l| self.load_spec(l)).collect(),
            symbolic: self.symbolic.iter().cloned().map(Field::given).collect(),
            initial: self.initial.iter().map(|s| self.initial_spec(s)).collect(),
        }
    }

    fn joint_spec(&self, j: &Joint) -> JointSpec {
        let has_axis = j.kind.model().takes_axis();
        let parent = match j.parent {
            Parent::World => "world".to_string(),
            Parent::Body(b) => self.bodies[b].name.clone(),
        };
        JointSpec {
            span: None,
            name: Field::given(j.name.clone()),
            kind: Field::given(j.kind),
            parent: Field::given(parent),
            child: Field::given(self.bodies[j.child].name.clone()),
            parent_point: Field::given(j.parent_point),
            child_point: Field::given(j.child_point),
            axis: if has_axis { Field::given(j.axis) } else { Field::Absent },
            orientation: Field::given(j.orientation),
            actuated: if j.kind.model().input_name().is_some() { Field::given(j.actuated) } else { Field::Absent },
            spring: j.spring.map_or(Field::Absent, Field::given),
        }
    }

    fn load_spec(&self, l: &Load) -> LoadSpec {
        let (kind, point, direction) = match l.kind {
            LoadKind::Force { point, direction } => (LoadKindSpec::Force, Field::given(point), Field::given(direction)),
            LoadKind::Torque => (LoadKindSpec::Torque, Field::Absent, Field::Absent),
        };
        LoadSpec {
            span: None,
            name: Field::given(l.name.clone()),
            body: Field::given(self.bodies[l.body].name.clone()),
            kind: Field::given(kind),
            point,
            direction,
        }
    }

    /// The `[initial]` entry of a joint's state: every key its kind takes,
    /// read from the key's slot.
    fn initial_spec(&self, s: &InitialState) -> InitialSpec {
        let kind = self.joints[s.joint].kind;
        let values = InitialKey::for_kind(kind)
            .iter()
            .filter_map(|&key| {
                let (in_q, at) = key.slot(kind)?;
                let from = if in_q { &s.q } else { &s.v };
                Some((key, Field::given(from[at..at + key.len()].to_vec())))
            })
            .collect();
        InitialSpec { span: None, joint: Field::given(self.joints[s.joint].name.clone()), values }
    }
}

fn body_spec(b: &Body) -> BodySpec {
    let i = &b.inertia;
    let inertia = if i.principal {
        InertiaSpec::Principal([i.xx, i.yy, i.zz])
    } else {
        InertiaSpec::Full { xx: i.xx, yy: i.yy, zz: i.zz, xy: i.xy, xz: i.xz, yz: i.yz }
    };
    BodySpec {
        span: None,
        name: Field::given(b.name.clone()),
        mass: Field::given(b.mass),
        com: Field::given(b.com),
        inertia: Field::given(inertia),
        shape: b.shape.map_or(Field::Absent, Field::given),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_model_written_back_validates_to_itself() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
        let mut checked = 0;
        for entry in std::fs::read_dir(dir).expect("models/") {
            let path = entry.expect("entry").path();
            if path.extension().is_none_or(|e| e != "toml") || path.ends_with("Cargo.toml") {
                continue;
            }
            let model = super::super::load_file(&path).expect("bundled models are valid");
            let mut again = validate(&model.to_spec(), &None).expect("written back, still valid");
            // Unit quaternions are normalised again: equal up to rounding.
            for (a, b) in again.initial.iter().zip(&model.initial) {
                for (x, y) in a.q.iter().chain(&a.v).zip(b.q.iter().chain(&b.v)) {
                    assert!((x - y).abs() <= 1e-15, "{}: {x} vs {y}", path.display());
                }
            }
            again.initial.clone_from(&model.initial);
            assert_eq!(again, model, "{}", path.display());
            checked += 1;
        }
        assert!(checked >= 5, "only {checked} models");
    }
}
