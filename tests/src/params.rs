//! Symbolic parameters on the reference side: their values for an `Env`, and
//! changing one in the plain data of a [`Model`] so that the reference
//! computes with the same value as generated code given `with_params`.

use eomgen::model::{Model, ParamRef};

/// The file values of `model`'s symbolic parameters, in `Sym::P` order: what
/// an `Env` must carry (a missing symbol evaluates to NaN).
pub fn values(model: &Model) -> Vec<f64> {
    model.parameters().iter().map(|p| p.value).collect()
}

/// Set the scalar named by `path` (`link1.mass`, `gravity.y`) in the model
/// data. Panics if `path` names no single scalar (a test's mistake).
pub fn set(model: &mut Model, path: &str, value: f64) {
    let targets = model.expand_param_path(path).unwrap_or_else(|| panic!("no parameter {path}"));
    let [target] = targets.as_slice() else { panic!("{path} names {} scalars, not one", targets.len()) };
    set_ref(model, *target, value);
}

fn set_ref(model: &mut Model, target: ParamRef, value: f64) {
    match target {
        ParamRef::Mass(b) => model.bodies[b].mass = value,
        ParamRef::Com(b, k) => model.bodies[b].com[k] = value,
        ParamRef::Inertia(b, r, c) => {
            let i = &mut model.bodies[b].inertia;
            let slot = match (r, c) {
                (0, 0) => &mut i.xx,
                (1, 1) => &mut i.yy,
                (2, 2) => &mut i.zz,
                (0, 1) => &mut i.xy,
                (0, 2) => &mut i.xz,
                (1, 2) => &mut i.yz,
                _ => panic!("inertia entry ({r}, {c})"),
            };
            *slot = value;
        }
        ParamRef::ParentPoint(j, k) => model.joints[j].parent_point[k] = value,
        ParamRef::ChildPoint(j, k) => model.joints[j].child_point[k] = value,
        ParamRef::Stiffness(j) => spring(model, j).stiffness = value,
        ParamRef::Damping(j) => spring(model, j).damping = value,
        ParamRef::Rest(j) => spring(model, j).rest = value,
        ParamRef::Gravity(k) => model.gravity[k] = value,
        ParamRef::GravityMu => central(model).mu = value,
        ParamRef::J2Coefficient => j2(model).coefficient = value,
        ParamRef::J2Radius => j2(model).radius = value,
    }
}

fn central(model: &mut Model) -> &mut eomgen::model::CentralGravity {
    model.central_gravity.as_mut().expect("a central-field parameter has a central field")
}

fn j2(model: &mut Model) -> &mut eomgen::model::J2 {
    central(model).j2.as_mut().expect("a J2 parameter has J2")
}

fn spring(model: &mut Model, joint: usize) -> &mut eomgen::model::Spring {
    model.joints[joint].spring.as_mut().expect("a spring parameter has a spring")
}

#[cfg(test)]
mod tests {
    #[test]
    fn set_changes_the_value_the_model_reports() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/planar_2dof_manipulator.toml");
        let mut model = eomgen::model::load_file(path).unwrap();
        for (k, p) in model.parameters().iter().enumerate() {
            let value = 1.5 + k as f64;
            let target = p.target;
            super::set(&mut model, &p.path, value);
            assert_eq!(model.param_value(target), value, "{}", p.path);
        }
    }
}
