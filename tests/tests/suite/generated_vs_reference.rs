//! The compiled generated code (crate `eomgen-models`) against the independent
//! reference implementation of `tests/src`, which shares no algorithm with
//! codegen (the interpreter in `generated_vs_interpreter.rs` evaluates the same
//! expressions and so cannot catch a wrong derivation). Every bundled model at
//! random states, with the file's parameter values and with changed ones
//! (`with_params`, the reference model changed to match): `M`, `h`, `Q`,
//! `vdot` by both routes, inverse dynamics, joint reactions, `qdot`, energies,
//! momenta and centre of mass agree to 1e-10 relative.
//!
//! Tests of the tests: a sign flip in one entry of the compiled planar `h` and
//! a wrong parameter value in the compiled solar-array model are caught.

use eomgen::model::Model;
use eomgen_runtime::Dynamics;
use eomgen_tests::compare::check_close;
use eomgen_tests::random::{random_inputs, random_state, rng};
use eomgen_tests::{dynamics, energy, kinematics, params};

const TOL: f64 = 1e-10;
const STATES: usize = 40;

fn model_file(name: &str) -> Model {
    let path = format!("{}/../models/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    eomgen::model::load_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// Named outputs of the compiled code's inherent functions (not in the trait)
/// at one state; `vdot` is the reference's forward dynamics.
type Inherent<'a, const NQ: usize, const NV: usize, const NU: usize> =
    &'a dyn Fn(&[f64; NQ], &[f64; NV], &[f64; NU], &[f64; NV]) -> Vec<(&'static str, Vec<f64>)>;

/// The reference values of an output at one state (row-major matrices).
fn reference(model: &Model, q: &[f64], v: &[f64], u: &[f64], vdot: &[f64], name: &str) -> Vec<f64> {
    match name {
        "M" => dynamics::mass_matrix(model, q).transpose().as_slice().to_vec(),
        "h" => dynamics::bias(model, q, v).as_slice().to_vec(),
        "Q" => dynamics::generalized_forces(model, q, v, u).as_slice().to_vec(),
        "vdot" | "direct vdot" | "ABA vdot" => vdot.to_vec(),
        "ID" => dynamics::inverse_dynamics(model, q, v, vdot).as_slice().to_vec(),
        "joint reactions" => dynamics::joint_reactions(model, q, v, u).into_iter().flatten().collect(),
        "qdot" => kinematics::qdot(model, q, v).as_slice().to_vec(),
        "T" => vec![energy::kinetic_energy(model, q, v)],
        "V" => vec![energy::potential_energy(model, q)],
        "p" => energy::linear_momentum(model, q, v).as_slice().to_vec(),
        "L" => energy::angular_momentum(model, q, v).as_slice().to_vec(),
        "CoM" => energy::com(model, q).as_slice().to_vec(),
        other => unreachable!("no reference for {other}"),
    }
}

/// Every output of `compiled` against the reference on `model` at random
/// states. `flip` negates one entry of one named output (a planted bug).
fn try_compare<M, const NQ: usize, const NV: usize, const NU: usize>(
    compiled: &M,
    inherent: Inherent<NQ, NV, NU>,
    model: &Model,
    seed: u64,
    flip: Option<(&str, usize)>,
) -> Result<(), String>
where
    M: Dynamics<NQ, NV, NU>,
{
    assert_eq!((model.nq(), model.nv(), model.nu()), (NQ, NV, NU), "{}: sizes", model.name);
    let mut r = rng(seed);
    for _ in 0..STATES {
        let (q, v) = random_state(model, &mut r);
        let u = random_inputs(model, &mut r);
        let qa: [f64; NQ] = q.as_slice().try_into().unwrap();
        let va: [f64; NV] = v.as_slice().try_into().unwrap();
        let ua: [f64; NU] = u.as_slice().try_into().unwrap();
        let vdot = dynamics::forward_dynamics(model, &qa, &va, &ua);
        let vdot_a: [f64; NV] = vdot.as_slice().try_into().unwrap();
        let mut outputs: Vec<(&str, Vec<f64>)> = vec![
            ("M", compiled.mass_matrix(&qa).as_flattened().to_vec()),
            ("h", compiled.bias(&qa, &va).to_vec()),
            ("Q", compiled.generalized_forces(&qa, &va, &ua).to_vec()),
            ("vdot", compiled.forward_dynamics(&qa, &va, &ua).to_vec()),
            ("qdot", compiled.qdot(&qa, &va).to_vec()),
            ("T", vec![compiled.kinetic_energy(&qa, &va)]),
            ("V", vec![compiled.potential_energy(&qa)]),
            ("p", compiled.linear_momentum(&qa, &va).to_vec()),
            ("L", compiled.angular_momentum(&qa, &va).to_vec()),
        ];
        outputs.extend(inherent(&qa, &va, &ua, &vdot_a));
        for (name, mut ours) in outputs {
            if let Some((output, entry)) = flip
                && output == name
            {
                ours[entry] = -ours[entry];
            }
            check_close(&ours, &reference(model, &qa, &va, &ua, &vdot_a, name), TOL).map_err(|m| {
                format!("{} {name} differs: {m}: q = {qa:?}, v = {va:?}, u = {ua:?}", model.name)
            })?;
        }
    }
    Ok(())
}

/// Per model: its module and type, and the symbolic parameters to change
/// (`field => "path"`). Each test compares the defaults, then every listed
/// parameter changed at once through `with_params`, and checks that the
/// change mattered.
macro_rules! compiled_matches_reference {
    ($($module:ident :: $ty:ident { $($field:ident => $path:literal),* $(,)? }),* $(,)?) => {
        $(
            #[test]
            #[allow(unused_mut)]
            fn $module() {
                use eomgen_models::$module::$ty;
                type Params = <$ty as Dynamics<{ $ty::NQ }, { $ty::NV }, { $ty::NU }>>::Params;
                let inherent = |m: &$ty| {
                    let m = *m;
                    move |q: &[f64; $ty::NQ], v: &[f64; $ty::NV], u: &[f64; $ty::NU], a: &[f64; $ty::NV]| {
                        vec![
                            ("direct vdot", m.forward_dynamics_direct(q, v, u).to_vec()),
                            ("ABA vdot", m.forward_dynamics_recursive(q, v, u).to_vec()),
                            ("ID", m.inverse_dynamics(q, v, a).to_vec()),
                            ("joint reactions", m.joint_reactions_at(q, v, u, a).as_flattened().to_vec()),
                            ("CoM", m.center_of_mass(q).to_vec()),
                        ]
                    }
                };
                let mut model = model_file(stringify!($module));
                let name = stringify!($module);
                let defaults = $ty::new();
                try_compare(&defaults, &inherent(&defaults), &model, name.len() as u64, None).unwrap();

                let mut p = Params::default();
                let mut changed = 0;
                $(
                    p.$field = 1.3 * p.$field + 0.05;
                    params::set(&mut model, $path, p.$field);
                    changed += 1;
                )*
                assert_eq!(changed, model.parameters().len(), "{name}: every symbolic parameter is changed");
                if changed > 0 {
                    let tuned = $ty::with_params(p);
                    try_compare(&tuned, &inherent(&tuned), &model, 1 + name.len() as u64, None).unwrap();
                    // The change reaches the compiled code: the defaults now disagree.
                    assert!(try_compare(&defaults, &inherent(&defaults), &model, 2, None).is_err(), "{name}");
                }
            }
        )*

        #[test]
        fn every_bundled_model_is_compared() {
            crate::common::assert_covers_bundled_models(&[$(stringify!($module)),*]);
        }
    };
}

compiled_matches_reference! {
    axisymmetric_top::AxisymmetricTop {},
    bus_wheel::BusWheel {},
    four_body::FourBody {},
    gravity_gradient_boom::GravityGradientBoom {
        gravity_mu => "gravity.mu",
        gravity_j2_coefficient => "gravity.j2.coefficient",
        gravity_j2_radius => "gravity.j2.radius",
    },
    gantry_telescope::GantryTelescope {
        tool_mass => "tool.mass",
        telescope_spring_stiffness => "telescope.spring.stiffness",
        mount_parent_point_z => "mount.parent_point.z",
        gravity_z => "gravity.z",
    },
    planar_2dof_manipulator::Planar2dofManipulator {
        link1_mass => "link1.mass",
        link2_mass => "link2.mass",
        link1_com_x => "link1.com.x",
        link2_com_x => "link2.com.x",
        link1_inertia_zz => "link1.inertia.zz",
        link2_inertia_zz => "link2.inertia.zz",
        elbow_parent_point_x => "elbow.parent_point.x",
        gravity_y => "gravity.y",
    },
    satellite_arm_wheel::SatelliteArmWheel {},
    satellite_three_link_arm::SatelliteThreeLinkArm {},
    satellite_three_link_arm_leo::SatelliteThreeLinkArmLeo {},
    satellite_three_wheels::SatelliteThreeWheels {},
    solar_array_deployment::SolarArrayDeployment {
        hinge_p1_spring_stiffness => "hinge_p1.spring.stiffness",
        hinge_p1_spring_damping => "hinge_p1.spring.damping",
        hinge_p1_spring_rest => "hinge_p1.spring.rest",
        hinge_p2_spring_stiffness => "hinge_p2.spring.stiffness",
        hinge_p2_spring_damping => "hinge_p2.spring.damping",
        hinge_p2_spring_rest => "hinge_p2.spring.rest",
        hinge_m1_spring_stiffness => "hinge_m1.spring.stiffness",
        hinge_m1_spring_damping => "hinge_m1.spring.damping",
        hinge_m1_spring_rest => "hinge_m1.spring.rest",
        hinge_m2_spring_stiffness => "hinge_m2.spring.stiffness",
        hinge_m2_spring_damping => "hinge_m2.spring.damping",
        hinge_m2_spring_rest => "hinge_m2.spring.rest",
        panel_p1_mass => "panel_p1.mass",
    },
    two_body_spherical::TwoBodySpherical {},
}

/// No inherent outputs: the trait's functions only.
fn trait_only<const NQ: usize, const NV: usize, const NU: usize>(
    _: &[f64; NQ],
    _: &[f64; NV],
    _: &[f64; NU],
    _: &[f64; NV],
) -> Vec<(&'static str, Vec<f64>)> {
    Vec::new()
}

#[test]
fn a_sign_flip_in_one_entry_of_the_compiled_planar_h_is_caught() {
    use eomgen_models::planar_2dof_manipulator::Planar2dofManipulator;
    let model = model_file("planar_2dof_manipulator");
    let compiled = Planar2dofManipulator::new();
    try_compare(&compiled, &trait_only, &model, 5, None).unwrap();
    for entry in 0..2 {
        let err = try_compare(&compiled, &trait_only, &model, 5, Some(("h", entry))).unwrap_err();
        assert!(err.contains(&format!("h differs: entry {entry}:")), "{err}");
    }
}

#[test]
fn a_wrong_parameter_value_in_the_compiled_solar_model_is_caught() {
    use eomgen_models::solar_array_deployment::SolarArrayDeployment;
    let model = model_file("solar_array_deployment");
    let mut wrong = SolarArrayDeployment::new();
    wrong.params_mut().panel_p1_mass *= 1.01;
    let err = try_compare(&wrong, &trait_only, &model, 6, None).unwrap_err();
    assert!(err.contains("M differs"), "{err}");
    let mut wrong = SolarArrayDeployment::new();
    wrong.params_mut().hinge_m2_spring_stiffness *= 1.01;
    let err = try_compare(&wrong, &trait_only, &model, 6, None).unwrap_err();
    assert!(err.contains("Q differs"), "{err}");
}
