//! Generates every bundled model (`models/*.toml`) into `OUT_DIR` with
//! `eomgen::Builder`; `src/lib.rs` includes each as a module.

use std::path::PathBuf;

fn main() {
    let dir = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let mut models: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(entries) => entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml") && !p.ends_with("Cargo.toml"))
            .collect(),
        Err(e) => {
            eprintln!("cannot list {}: {e}", dir.display());
            std::process::exit(1);
        }
    };
    models.sort();
    // A new model file must make cargo rerun this script.
    println!("cargo:rerun-if-changed={}", dir.display());
    let relative: Vec<PathBuf> =
        models.iter().map(|p| p.strip_prefix(&dir).map(PathBuf::from).unwrap_or_else(|_| p.clone())).collect();
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    // The default functions and the opt-in derivatives (their tests, the LQR example).
    let functions = ["default", "forward_dynamics_derivatives", "inverse_dynamics_derivatives", "linearize"];
    let generated = eomgen::Builder::new().models(&relative).functions(functions).generate().and_then(|_| {
        // One model again, split into helper functions of at most 25
        // statements, so the tests exercise the splitting of long functions.
        eomgen::Builder::new()
            .model("satellite_three_wheels.toml")
            .max_statements_per_fn(25)
            .out_dir(out_dir.join("split"))
            .quiet(true)
            .generate()?;
        // Selections (tests of `Builder::functions`): what flight code needs,
        // and the `Dynamics` methods alone (the trait impl is kept).
        eomgen::Builder::new()
            .model("satellite_three_wheels.toml")
            .functions(["forward_dynamics", "mass_matrix"])
            .out_dir(out_dir.join("flight"))
            .quiet(true)
            .generate()?;
        eomgen::Builder::new()
            .model("two_body_spherical.toml")
            .functions(eomgen::outputs::Function::ALL.iter().filter(|f| f.in_trait()).map(|f| f.name()))
            .out_dir(out_dir.join("trait_only"))
            .quiet(true)
            .generate()
    });
    if let Err(e) = generated {
        // Located messages, as `eomgen check` prints them.
        eprintln!("{e}");
        std::process::exit(1);
    }
}
