//! Every file in tests/bad-models breaks one rule of docs/model-format.md (or,
//! for `many_problems`, several); the full plain-text error of each is pinned
//! with an insta snapshot, and the graphical (miette) rendering is checked to
//! show every problem with its source snippet.

use std::path::{Path, PathBuf};

use eomgen::model::{ErrorKind, ModelErrors, parse_str};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Parses `tests/bad-models/<name>.toml` (named relative to the repository
/// root so snapshots do not depend on the machine) and returns its errors.
fn errors_of(name: &str) -> ModelErrors {
    let rel = format!("tests/bad-models/{name}.toml");
    let src = std::fs::read_to_string(root().join(&rel)).expect("bad model file exists");
    match parse_str(&src, &rel) {
        Ok(_) => panic!("{rel} was accepted but must be rejected"),
        Err(e) => e,
    }
}

macro_rules! bad_models {
    ($($name:ident: $kind:ident),* $(,)?) => {
        $(
            #[test]
            fn $name() {
                let errors = errors_of(stringify!($name));
                assert!(
                    errors.iter().any(|e| e.kind == ErrorKind::$kind),
                    "{} should report a {:?} problem:\n{errors}",
                    stringify!($name),
                    ErrorKind::$kind
                );
                insta::assert_snapshot!(stringify!($name), errors.to_string());
            }
        )*
        const ALL: &[&str] = &[$(stringify!($name)),*];
    };
}

bad_models! {
    syntax_error: Syntax,
    unknown_key: UnknownKey,
    wrong_type: WrongType,
    bodies_not_array: WrongType,
    gravity_form: WrongType,
    shape_forms: WrongType,
    joint_kind_typo: WrongType,
    missing_key: MissingKey,
    missing_model_name: MissingKey,
    missing_axis: MissingKey,
    empty_model: MissingKey,
    non_finite: NonFinite,
    bad_identifier: BadName,
    model_name_not_snake_case: BadName,
    world_body_name: BadName,
    duplicate_names: DuplicateName,
    unknown_name: UnknownName,
    zero_mass: Mass,
    inertia_not_positive_definite: Inertia,
    inertia_triangle: Inertia,
    shape_size: Shape,
    no_inertia_or_shape: Shape,
    zero_axis: Axis,
    orientation_not_unit: Orientation,
    axis_on_spherical: KindMismatch,
    actuated_free: KindMismatch,
    spring_kind: KindMismatch,
    load_kind_rules: KindMismatch,
    world_as_child: Topology,
    two_parents: Topology,
    not_connected: Topology,
    joint_order: Topology,
    cycle: Topology,
    self_loop: Topology,
    bad_symbolic: Parameter,
    bad_initial: Initial,
    many_problems: Mass,
    hostile_text: Text,
    out_of_range: Range,
    central_gravity: Gravity,
    bad_orbit: Initial,
}

#[test]
fn every_bad_model_file_has_a_test() {
    let mut files: Vec<String> = std::fs::read_dir(root().join("tests/bad-models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let mut tested: Vec<String> = ALL.iter().map(|s| s.to_string()).collect();
    tested.sort();
    assert_eq!(files, tested);
}

#[test]
fn a_file_with_many_problems_reports_all_of_them() {
    let errors = errors_of("many_problems");
    let kinds: Vec<ErrorKind> = errors.iter().map(|e| e.kind).collect();
    for kind in [
        ErrorKind::BadName,
        ErrorKind::Mass,
        ErrorKind::Inertia,
        ErrorKind::Topology,
        ErrorKind::KindMismatch,
        ErrorKind::Axis,
        ErrorKind::Orientation,
        ErrorKind::Initial,
    ] {
        assert!(kinds.contains(&kind), "missing {kind:?} in\n{errors}");
    }
    assert_eq!(errors.len(), 8, "{errors}");
    // One line per problem, each with file:line:col.
    let text = errors.to_string();
    assert_eq!(text.lines().count(), 8);
    for line in text.lines() {
        let mut parts = line.splitn(4, ':');
        assert_eq!(parts.next(), Some("tests/bad-models/many_problems.toml"));
        let line_no: usize = parts.next().unwrap().parse().expect("line number");
        let col: usize = parts.next().unwrap().parse().expect("column");
        assert!(line_no >= 1 && col >= 1);
        assert!(parts.next().unwrap().starts_with(" error: "));
    }
}

#[test]
fn errors_point_at_the_value_at_fault() {
    let errors = errors_of("zero_mass");
    let e = &errors.errors[0];
    assert_eq!(e.key.as_deref(), Some("bodies[1].mass"));
    let rel = "tests/bad-models/zero_mass.toml";
    let src = std::fs::read_to_string(root().join(rel)).unwrap();
    let span = e.span.clone().expect("file errors have a span");
    assert_eq!(&src[span], "0.0");
}

#[test]
fn graphical_rendering_shows_every_problem_with_its_snippet() {
    let errors = errors_of("many_problems");
    let handler = miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
        .with_width(200);
    let mut out = String::new();
    handler.render_report(&mut out, &errors.report()).unwrap();
    assert!(out.contains("tests/bad-models/many_problems.toml has 8 problems"), "{out}");
    for e in errors.iter() {
        assert!(out.contains(&e.message), "missing `{}` in\n{out}", e.message);
    }
    // Snippets: source lines of the faulty values, with their line numbers.
    assert!(out.contains("5 │ mass = -500.0"), "{out}");
    assert!(out.contains("31 │ orientation = [0.0, 0.0, 0.0, 2.0]"), "{out}");
    assert!(out.contains("[tests/bad-models/many_problems.toml:5:8]"), "{out}");
    // ModelErrors itself is a Diagnostic with one related diagnostic per problem.
    let related = miette::Diagnostic::related(&errors).unwrap().count();
    assert_eq!(related, 8);
}
