// Generates bundled models in no_std mode: `sqrt` and `powi` become
// `eomgen_runtime::libm` calls (the `f64` methods need std); `sin` and `cos`
// are `eomgen_runtime::math` calls in both modes.
fn main() -> Result<(), eomgen::Error> {
    eomgen::Builder::new()
        .models([
            "../../models/satellite_three_wheels.toml",
            "../../models/satellite_three_link_arm.toml",
            "../../models/planar_2dof_manipulator.toml",
            "../../models/two_body_spherical.toml",
        ])
        .no_std(true)
        .generate()?;
    Ok(())
}
