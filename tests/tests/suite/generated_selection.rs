//! Modules generated with a selection of functions (`Builder::functions`,
//! see `models/build.rs`) compile and give exactly the values of the full
//! modules: `satellite_three_wheels` with only forward dynamics and the mass
//! matrix (inherent methods, no `Dynamics` impl), and `two_body_spherical`
//! with only the trait's methods (the impl kept).

use eomgen_runtime::Dynamics;
use eomgen_tests::random::{random_inputs, random_state, rng};

fn model_file(name: &str) -> eomgen::model::Model {
    let path = format!("{}/../models/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    eomgen::model::load_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn flight_selection_matches_the_full_module() {
    use eomgen_models::{satellite_three_wheels as full, satellite_three_wheels_flight as flight};
    let model = model_file("satellite_three_wheels");
    let (a, b) = (full::SatelliteThreeWheels::new(), flight::SatelliteThreeWheels::new());
    let mut r = rng(7);
    for _ in 0..100 {
        let (q, v) = random_state(&model, &mut r);
        let u = random_inputs(&model, &mut r);
        let q: [f64; _] = q.as_slice().try_into().unwrap();
        let v: [f64; _] = v.as_slice().try_into().unwrap();
        let u: [f64; _] = u.as_slice().try_into().unwrap();
        // Same code, so the same bits (`==` also fails on NaN).
        assert_eq!(b.forward_dynamics(&q, &v, &u), Dynamics::forward_dynamics(&a, &q, &v, &u));
        assert_eq!(b.mass_matrix(&q), Dynamics::mass_matrix(&a, &q));
        assert!(b.forward_dynamics(&q, &v, &u).iter().all(|x| x.is_finite()));
    }
}

#[test]
fn trait_only_selection_matches_the_full_module() {
    use eomgen_models::{two_body_spherical as full, two_body_spherical_trait_only as only};
    let model = model_file("two_body_spherical");
    let (a, b) = (full::TwoBodySpherical::new(), only::TwoBodySpherical::new());
    let mut r = rng(11);
    for _ in 0..100 {
        let (q, v) = random_state(&model, &mut r);
        let u = random_inputs(&model, &mut r);
        let q: [f64; _] = q.as_slice().try_into().unwrap();
        let v: [f64; _] = v.as_slice().try_into().unwrap();
        let u: [f64; _] = u.as_slice().try_into().unwrap();
        assert_eq!(b.forward_dynamics(&q, &v, &u), a.forward_dynamics(&q, &v, &u));
        assert_eq!(b.mass_matrix(&q), a.mass_matrix(&q));
        assert_eq!(b.bias(&q, &v), a.bias(&q, &v));
        assert_eq!(b.generalized_forces(&q, &v, &u), a.generalized_forces(&q, &v, &u));
        assert_eq!(b.qdot(&q, &v), a.qdot(&q, &v));
        assert_eq!(b.kinetic_energy(&q, &v), a.kinetic_energy(&q, &v));
        assert_eq!(b.potential_energy(&q), a.potential_energy(&q));
        assert_eq!(b.linear_momentum(&q, &v), a.linear_momentum(&q, &v));
        assert_eq!(b.angular_momentum(&q, &v), a.angular_momentum(&q, &v));
    }
    assert_eq!(only::TwoBodySpherical::NAME, full::TwoBodySpherical::NAME);
    assert_eq!(only::TwoBodySpherical::QUATERNIONS, full::TwoBodySpherical::QUATERNIONS);
}
