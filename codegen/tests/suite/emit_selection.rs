//! Selecting the functions of a generated module (`Builder::functions`,
//! `eomgen generate --functions`): only what was asked (and what it calls) is
//! emitted, each function exactly as in the full module, and the `Dynamics`
//! impl only when all of its methods are selected. The compiled selections are
//! checked against the full modules in `tests/tests/suite/generated_selection.rs`.

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::Command;

use eomgen::derive::{Derived, Route};
use eomgen::emit::EmitOptions;
use eomgen::emit::rust::emit;
use eomgen::outputs::{Function, Outputs, Selection, SelectionError};

fn model_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../models/{name}.toml"))
}

fn derived(name: &str) -> Derived {
    eomgen::derive::derive(&eomgen::model::load_file(model_path(name)).unwrap_or_else(|e| panic!("{e}")))
}

fn emit_selected(d: &Derived, names: &[&str]) -> String {
    let opts = EmitOptions { functions: Selection::from_names(names).unwrap(), ..EmitOptions::default() };
    emit(d, &opts).unwrap()
}

/// Every `fn` of the module's impls: name, in the `Dynamics` impl, the item's tokens without `pub`.
fn functions(text: &str) -> Vec<(String, bool, String)> {
    let file = syn::parse_file(text).unwrap();
    let mut out = Vec::new();
    for item in file.items {
        if let syn::Item::Impl(imp) = item {
            let in_trait = imp
                .trait_
                .as_ref()
                .is_some_and(|(path, _)| path.segments.last().is_some_and(|s| s.ident == "Dynamics"));
            for it in imp.items {
                if let syn::ImplItem::Fn(mut f) = it {
                    f.vis = syn::Visibility::Inherited;
                    // Trailing commas follow prettyplease's line breaks, not the code.
                    let tokens = quote::ToTokens::to_token_stream(&f).to_string().replace(" ,)", ")");
                    out.push((f.sig.ident.to_string(), in_trait, tokens));
                }
            }
        }
    }
    out
}

fn names(fns: &[(String, bool, String)]) -> BTreeSet<String> {
    fns.iter()
        .map(|(n, _, _)| n.clone())
        .filter(|n| !["new", "with_params", "params", "params_mut", "default"].contains(&n.as_str()))
        .collect()
}

fn route_name(d: &Derived) -> &'static str {
    match d.cheaper_forward_route() {
        Route::Direct => "forward_dynamics_direct",
        Route::Recursive => "forward_dynamics_recursive",
    }
}

#[test]
fn flight_selection_emits_only_forward_dynamics_and_the_mass_matrix() {
    for model in ["satellite_three_wheels", "planar_2dof_manipulator", "four_body"] {
        let d = derived(model);
        let full = emit(&d, &EmitOptions::default()).unwrap();
        let text = emit_selected(&d, &["forward_dynamics", "mass_matrix"]);
        let fns = functions(&text);
        let expected: BTreeSet<String> = ["forward_dynamics", "mass_matrix", route_name(&d)].map(String::from).into();
        assert_eq!(names(&fns), expected, "{model}");
        assert!(!text.contains("impl eomgen_runtime::Dynamics"), "{model}: the trait needs all of its methods");
        assert!(fns.iter().all(|(_, in_trait, _)| !in_trait));
        assert!(
            text.contains("pub fn mass_matrix(") && text.contains("pub fn forward_dynamics("),
            "{model}: inherent pub fns"
        );
        assert!(
            text.contains("// Selected functions: mass_matrix, forward_dynamics; no `eomgen_runtime::Dynamics` impl")
        );
        // Each function is the full module's, token for token (visibility aside).
        let full_fns = functions(&full);
        for (name, _, tokens) in &fns {
            let same = full_fns.iter().find(|(n, _, _)| n == name).map(|(_, _, t)| t);
            assert_eq!(same, Some(tokens), "{model}: {name} differs from the full module's");
        }
        syn::parse_file(&text).unwrap();
    }
}

#[test]
fn a_selection_with_every_trait_method_implements_the_trait() {
    let d = derived("two_body_spherical");
    let trait_methods: Vec<&str> = Function::ALL.iter().filter(|f| f.in_trait()).map(|f| f.name()).collect();
    let text = emit_selected(&d, &trait_methods);
    assert!(text.contains("impl eomgen_runtime::Dynamics<"));
    let fns = functions(&text);
    let in_trait: BTreeSet<String> = fns.iter().filter(|f| f.1).map(|f| f.0.clone()).collect();
    let mut expected: BTreeSet<String> = trait_methods.iter().map(|s| s.to_string()).collect();
    expected.extend(["params", "params_mut"].map(String::from));
    assert_eq!(in_trait, expected);
    // Inherent: only the route the trait's forward dynamics calls.
    let inherent: BTreeSet<String> = fns.iter().filter(|f| !f.1).map(|f| f.0.clone()).collect();
    assert_eq!(inherent, ["new", "with_params", route_name(&d)].map(String::from).into());
    assert!(text.contains("with the `eomgen_runtime::Dynamics` impl"));
}

#[test]
fn joint_reactions_bring_what_they_call() {
    let d = derived("satellite_arm_wheel");
    let text = emit_selected(&d, &["joint_reactions"]);
    let expected: BTreeSet<String> =
        ["joint_reactions", "joint_reactions_at", "forward_dynamics", route_name(&d)].map(String::from).into();
    assert_eq!(names(&functions(&text)), expected);
    assert!(text.contains("let vdot = self.forward_dynamics(q, v, u);"), "no trait: the inherent forward dynamics");
}

#[test]
fn the_default_and_an_explicit_full_selection_are_todays_module() {
    let d = derived("solar_array_deployment");
    // Every function but the opt-in derivatives (which need `DeriveOptions::derivatives`).
    let all: Vec<&str> = Function::ALL.iter().filter(|f| !f.is_opt_in()).map(|f| f.name()).collect();
    let full = emit(&d, &EmitOptions::default()).unwrap();
    assert_eq!(emit_selected(&d, &all), full);
    assert!(!full.contains("Selected functions"));
    let expected: BTreeSet<String> = all.iter().map(|s| s.to_string()).collect();
    assert_eq!(names(&functions(&full)), expected);
    assert_eq!(emit_selected(&d, &["default"]), full, "`default` names the default set");
}

#[test]
fn the_table_route_is_the_cheaper_one() {
    for model in ["satellite_three_wheels", "satellite_three_link_arm", "two_body_spherical", "four_body"] {
        let d = derived(model);
        assert_eq!(Outputs::new(&d).route(), d.cheaper_forward_route(), "{model}");
        let fd = Outputs::new(&d).exprs(Function::ForwardDynamics);
        let want = match d.cheaper_forward_route() {
            Route::Direct => &d.forward_dynamics,
            Route::Recursive => &d.forward_dynamics_recursive,
        };
        assert_eq!(&fd, want, "{model}");
    }
}

#[test]
fn unknown_names_are_an_error_listing_the_valid_ones() {
    let err = Selection::from_names(["mass_matrix", "fwd", " bogus "]).unwrap_err();
    assert_eq!(err, SelectionError { unknown: vec!["fwd".into(), "bogus".into()] });
    let msg = err.to_string();
    assert!(msg.starts_with("unknown functions `fwd`, `bogus`; the functions are mass_matrix, bias,"), "{msg}");
    assert!(msg.ends_with("linearize (`default`: all but the opt-in derivatives)"), "{msg}");
    assert_eq!(
        Selection::from_names(["", " "]).unwrap_err().to_string().split(';').next(),
        Some("no function selected")
    );

    let out = std::env::temp_dir().join(format!("eomgen-selection-{}", std::process::id()));
    let err = eomgen::Builder::new()
        .model(model_path("four_body"))
        .functions(["mass_matrix", "mas_matrix"])
        .out_dir(&out)
        .quiet(true)
        .generate()
        .unwrap_err();
    assert!(matches!(err, eomgen::Error::Functions(_)), "{err:?}");
    assert!(err.to_string().contains("unknown function `mas_matrix`; the functions are mass_matrix,"), "{err}");
    assert!(!out.join("four_body.rs").exists(), "nothing written");
}

#[test]
fn builder_and_cli_write_the_same_selection() {
    let dir = std::env::temp_dir().join(format!("eomgen-selection-cli-{}", std::process::id()));
    let files = eomgen::Builder::new()
        .model(model_path("planar_2dof_manipulator"))
        .functions(["mass_matrix", "forward_dynamics"])
        .out_dir(&dir)
        .quiet(true)
        .generate()
        .unwrap();
    let from_builder = std::fs::read_to_string(&files[0]).unwrap();
    let cli_file = dir.join("cli.rs");
    let run = |extra: &str| {
        Command::new(env!("CARGO_BIN_EXE_eomgen"))
            .arg("generate")
            .arg(model_path("planar_2dof_manipulator"))
            .args(["-o", cli_file.to_str().unwrap(), "--functions", extra])
            .output()
            .unwrap()
    };
    let ok = run("mass_matrix,forward_dynamics");
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    assert_eq!(std::fs::read_to_string(&cli_file).unwrap(), from_builder);
    let bad = run("mass_matrix,inverse");
    assert_eq!(bad.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(stderr.contains("unknown function `inverse`; the functions are mass_matrix,"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn derivatives_are_opt_in_and_need_their_derivation() {
    let d = derived("two_body_spherical");
    let full = emit(&d, &EmitOptions::default()).unwrap();
    assert!(!full.contains("fn linearize") && !full.contains("DynamicsDerivatives"), "derivatives are not in the default set");
    let sel = ["default", "forward_dynamics_derivatives", "inverse_dynamics_derivatives", "linearize"];
    let opts = EmitOptions { functions: Selection::from_names(sel).unwrap(), ..EmitOptions::default() };
    let err = emit(&d, &opts).unwrap_err().to_string();
    assert!(err.contains("`forward_dynamics_derivatives` needs the derivatives"), "{err}");
    let model = d.model.clone();
    let with = eomgen::derive::derive_with(&model, &eomgen::derive::DeriveOptions { derivatives: true, ..Default::default() });
    let text = emit(&with, &opts).unwrap();
    assert!(text.contains("impl eomgen_runtime::DynamicsDerivatives<"), "both derivative functions: the trait impl");
    assert!(text.contains("pub fn linearize("), "linearize is inherent");
    for f in sel.iter().skip(1) {
        assert!(text.lines().any(|l| l.starts_with("//   ") && l.contains(f)), "{f}: op counts in the header");
    }
}
