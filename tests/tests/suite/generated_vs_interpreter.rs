//! The compiled generated code (crate `eomgen-models`) against the tape
//! interpreter over the same derived expressions, for every bundled model
//! at random states (orbit models: the base 6600 to 8000 km from the
//! Earth's centre): `M`, `h`, `Q`, `vdot`, `qdot`, energies, momenta and
//! the centre of mass agree to 1e-13 relative to each output's magnitude.
//! Also: changing a symbolic parameter changes both the same way.

use eomgen::interp::Interpreted;
use eomgen_runtime::Dynamics;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const TOL: f64 = 1e-13;
const STATES: usize = 25;

fn model_file(name: &str) -> eomgen::model::Model {
    let path = format!("{}/../models/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    eomgen::model::load_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The shared comparison (fails on a non-finite entry on either side).
fn assert_close(model: &str, what: &str, compiled: &[f64], interpreted: &[f64]) {
    eomgen_tests::compare::assert_close(&format!("{model} {what} (compiled vs interpreted)"), compiled, interpreted, TOL);
}

/// A random state: angles and positions in [-2, 2], unit quaternions, rates in [-3, 3].
fn random_state(rng: &mut StdRng, nq: usize, nv: usize, nu: usize, quats: &[usize]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut q: Vec<f64> = (0..nq).map(|_| rng.random_range(-2.0..2.0)).collect();
    for &k in quats {
        let n = q[k..k + 4].iter().map(|x| x * x).sum::<f64>().sqrt();
        q[k..k + 4].iter_mut().for_each(|x| *x /= n);
    }
    let v = (0..nv).map(|_| rng.random_range(-3.0..3.0)).collect();
    let u = (0..nu).map(|_| rng.random_range(-5.0..5.0)).collect();
    (q, v, u)
}

fn compare<M, const NQ: usize, const NV: usize, const NU: usize>(
    name: &str,
    model: &eomgen::model::Model,
    compiled: &M,
    interp: &mut Interpreted,
    seed: u64,
) where
    M: Dynamics<NQ, NV, NU>,
{
    assert_eq!((interp.nq(), interp.nv(), interp.nu()), (NQ, NV, NU), "{name}: sizes");
    assert_eq!(M::QUATERNIONS, interp.quaternions(), "{name}: quaternion layout");
    let mut rng = StdRng::seed_from_u64(seed);
    for _ in 0..STATES {
        let (mut q, mut v, u) = random_state(&mut rng, NQ, NV, NU, M::QUATERNIONS);
        if model.central_gravity.is_some() {
            // In orbit, by the reference's layout-aware state.
            let (qo, vo) = eomgen_tests::random::random_state(model, &mut rng);
            (q, v) = (qo.as_slice().to_vec(), vo.as_slice().to_vec());
        }
        let (qa, va, ua): ([f64; NQ], [f64; NV], [f64; NU]) =
            (q.clone().try_into().unwrap(), v.clone().try_into().unwrap(), u.clone().try_into().unwrap());

        let mut m = vec![0.0; NV * NV];
        interp.mass_matrix(&q, &mut m).unwrap();
        let cm: Vec<f64> = compiled.mass_matrix(&qa).iter().flatten().copied().collect();
        assert_close(name, "mass_matrix", &cm, &m);

        let mut h = vec![0.0; NV];
        interp.bias(&q, &v, &mut h).unwrap();
        assert_close(name, "bias", &compiled.bias(&qa, &va), &h);

        let mut f = vec![0.0; NV];
        interp.generalized_forces(&q, &v, &u, &mut f).unwrap();
        assert_close(name, "generalized_forces", &compiled.generalized_forces(&qa, &va, &ua), &f);

        let mut a = vec![0.0; NV];
        interp.vdot(&q, &v, &u, &mut a).unwrap();
        assert_close(name, "forward_dynamics", &compiled.forward_dynamics(&qa, &va, &ua), &a);

        let mut qd = vec![0.0; NQ];
        interp.qdot(&q, &v, &mut qd).unwrap();
        assert_close(name, "qdot", &compiled.qdot(&qa, &va), &qd);

        let ke = interp.kinetic_energy(&q, &v).unwrap();
        assert_close(name, "kinetic_energy", &[compiled.kinetic_energy(&qa, &va)], &[ke]);
        let pe = interp.potential_energy(&q).unwrap();
        assert_close(name, "potential_energy", &[compiled.potential_energy(&qa)], &[pe]);
        let p = interp.linear_momentum(&q, &v).unwrap();
        assert_close(name, "linear_momentum", &compiled.linear_momentum(&qa, &va), &p);
        let l = interp.angular_momentum(&q, &v).unwrap();
        assert_close(name, "angular_momentum", &compiled.angular_momentum(&qa, &va), &l);
    }
}

macro_rules! generated_matches_interpreter {
    ($($module:ident :: $ty:ident),* $(,)?) => {
        $(
            #[test]
            fn $module() {
                use eomgen_models::$module::$ty;
                let model = model_file(stringify!($module));
                let mut interp = Interpreted::new(&model);
                let compiled = $ty::new();
                assert_eq!(<$ty as Dynamics<{ $ty::NQ }, { $ty::NV }, { $ty::NU }>>::NAME, stringify!($module));
                compare(stringify!($module), &model, &compiled, &mut interp, 0x5eed ^ stringify!($module).len() as u64);
                // Centre of mass is inherent (not in the trait).
                let (q, _) = model.initial_state();
                let qa: [f64; $ty::NQ] = q.clone().try_into().unwrap();
                assert_close(stringify!($module), "center_of_mass", &compiled.center_of_mass(&qa), &interp.com(&q).unwrap());
            }
        )*

        #[test]
        fn every_bundled_model_is_compared() {
            crate::common::assert_covers_bundled_models(&[$(stringify!($module)),*]);
        }
    };
}

generated_matches_interpreter! {
    axisymmetric_top::AxisymmetricTop,
    bus_wheel::BusWheel,
    four_body::FourBody,
    gantry_telescope::GantryTelescope,
    gravity_gradient_boom::GravityGradientBoom,
    planar_2dof_manipulator::Planar2dofManipulator,
    satellite_arm_wheel::SatelliteArmWheel,
    satellite_three_link_arm::SatelliteThreeLinkArm,
    satellite_three_link_arm_leo::SatelliteThreeLinkArmLeo,
    satellite_three_wheels::SatelliteThreeWheels,
    solar_array_deployment::SolarArrayDeployment,
    two_body_spherical::TwoBodySpherical,
}

/// The same model with every long function split into helper parts.
#[test]
fn split_functions_match_the_interpreter() {
    use eomgen_models::satellite_three_wheels_split::SatelliteThreeWheels;
    let model = model_file("satellite_three_wheels");
    let mut interp = Interpreted::new(&model);
    compare("satellite_three_wheels (split)", &model, &SatelliteThreeWheels::new(), &mut interp, 7);
}

/// Symbolic parameters: the generated `Params` default to the file values and
/// a changed value acts in compiled and interpreted code alike.
#[test]
fn symbolic_parameters_agree_after_a_change() {
    use eomgen_models::solar_array_deployment::{SolarArrayDeployment, SolarArrayDeploymentParams};
    let model = model_file("solar_array_deployment");
    let mut interp = Interpreted::new(&model);
    let defaults = SolarArrayDeploymentParams::default();
    assert_eq!(defaults.panel_p1_mass, model.bodies[model.body_index("panel_p1").unwrap()].mass);
    let mut compiled = SolarArrayDeployment::new();
    let before = compiled.params().panel_p1_mass;
    compiled.params_mut().panel_p1_mass = 2.5 * before;
    compiled.params_mut().hinge_p1_spring_stiffness *= 3.0;
    interp.set_param("panel_p1.mass", 2.5 * before).unwrap();
    let k = interp.parameters().iter().position(|p| p.ident == "hinge_p1_spring_stiffness").unwrap();
    let k_value = interp.param_values()[k] * 3.0;
    interp.set_param("hinge_p1_spring_stiffness", k_value).unwrap();
    compare("solar_array_deployment (changed)", &model, &compiled, &mut interp, 99);
    // And the change matters: the default model disagrees.
    let (q, v) = model.initial_state();
    let qa: [f64; SolarArrayDeployment::NQ] = q.clone().try_into().unwrap();
    let va: [f64; SolarArrayDeployment::NV] = v.clone().try_into().unwrap();
    let ke_default = SolarArrayDeployment::new().kinetic_energy(&qa, &va);
    let ke_changed = compiled.kinetic_energy(&qa, &va);
    assert!(v.iter().all(|x| *x == 0.0) || ke_default != ke_changed);
    assert!(interp.set_param("no.such", 1.0).is_err());
}
