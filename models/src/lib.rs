//! The bundled thesis models, generated at build time from `models/*.toml`
//! by `eomgen::Builder` (see `build.rs`). Each module holds `<CamelName>`
//! (implementing [`eomgen_runtime::Dynamics`]) and `<CamelName>Params`.
#![deny(warnings)]

macro_rules! generated {
    ($($(#[$doc:meta])* $name:ident),* $(,)?) => {
        $(
            $(#[$doc])*
            pub mod $name {
                include!(concat!(env!("OUT_DIR"), "/", stringify!($name), ".rs"));
            }
        )*

        /// The names of the bundled models (the modules above), one per
        /// `models/*.toml`: the tests that list models check theirs against it.
        pub const NAMES: &[&str] = &[$(stringify!($name)),*];
    };
}

generated! {
    /// Test model: torque-free axisymmetric body (closed-form precession).
    axisymmetric_top,
    /// Test model: momentum wheel on a free bus (counter-rotation).
    bus_wheel,
    /// Bus with a hinged panel and a two-link arm, all hinges about z (thesis §4.3.1).
    four_body,
    /// Gravity-gradient-stabilised satellite with a 10 m boom, librating about LVLH in a 500 km orbit.
    gravity_gradient_boom,
    /// Test model: trolley on a rail, swinging telescopic boom, welded tool
    /// (prismatic and fixed joints, loads on child bodies).
    gantry_telescope,
    /// Fixed-base planar two-link arm under gravity (thesis §5.2).
    planar_2dof_manipulator,
    /// Free-floating bus with a two-link arm and a skewed momentum wheel (thesis §6.4).
    satellite_arm_wheel,
    /// Free-floating bus with an actuated three-link arm (thesis §6.3).
    satellite_three_link_arm,
    /// Free-floating bus with an actuated three-link arm in a 400 km orbit (thesis §6.3 in LEO).
    satellite_three_link_arm_leo,
    /// Cubic bus with three momentum wheels on orthogonal axes (thesis §6.2).
    satellite_three_wheels,
    /// Bus with two spring-deployed two-segment solar arrays.
    solar_array_deployment,
    /// Two free-floating bodies connected by a spherical joint (thesis §4.2).
    two_body_spherical,
}

/// `satellite_three_wheels` generated with functions split into helpers of at
/// most 25 statements (tests of the emitter's splitting of long functions).
#[doc(hidden)]
pub mod satellite_three_wheels_split {
    include!(concat!(env!("OUT_DIR"), "/split/satellite_three_wheels.rs"));
}

/// `satellite_three_wheels` with only `forward_dynamics` and `mass_matrix`
/// (and the route forward dynamics calls): inherent methods, no `Dynamics` impl.
#[doc(hidden)]
pub mod satellite_three_wheels_flight {
    include!(concat!(env!("OUT_DIR"), "/flight/satellite_three_wheels.rs"));
}

/// `two_body_spherical` with only the methods of `Dynamics` (and the route
/// forward dynamics calls).
#[doc(hidden)]
pub mod two_body_spherical_trait_only {
    include!(concat!(env!("OUT_DIR"), "/trait_only/two_body_spherical.rs"));
}
