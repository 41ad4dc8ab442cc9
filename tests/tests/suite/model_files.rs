//! The bundled models in models/: each validates, `eomgen check` accepts them
//! all, their mass properties match hand computation, the Rust builder gives
//! the same `Model` as the file, and no mutation of a model file can make the
//! parser panic (property test).

use std::path::{Path, PathBuf};

use eomgen::model::{
    Axis, BodySpec, InitialSpec, JointKind, JointSpec, LoadSpec, Model, Shape, load_file, parse_str,
};
use proptest::prelude::*;

const MODELS: &[&str] = &[
    "two_body_spherical",
    "four_body",
    "planar_2dof_manipulator",
    "satellite_three_wheels",
    "satellite_three_link_arm",
    "satellite_arm_wheel",
    "solar_array_deployment",
    "gantry_telescope",
    "axisymmetric_top",
    "bus_wheel",
    "gravity_gradient_boom",
    "satellite_three_link_arm_leo",
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn model_path(name: &str) -> PathBuf {
    root().join("models").join(format!("{name}.toml"))
}

fn load(name: &str) -> Model {
    load_file(model_path(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn every_bundled_model_validates_and_is_listed() {
    let mut on_disk: Vec<String> = std::fs::read_dir(root().join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml") && !p.ends_with("Cargo.toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = MODELS.iter().map(|s| s.to_string()).collect();
    listed.sort();
    assert_eq!(on_disk, listed);
    for name in MODELS {
        let m = load(name);
        assert_eq!(&m.name, name, "the model name is the file name");
        assert!(!m.description.is_empty());
        assert!(m.initial.iter().any(|s| s.v.iter().any(|v| *v != 0.0)), "{name} starts moving");
    }
}

#[test]
fn check_accepts_all_bundled_models_like_the_cli() {
    // `eomgen check models/*.toml`: the glob also matches the crate manifest.
    let mut paths: Vec<PathBuf> = MODELS.iter().map(|n| model_path(n)).collect();
    paths.push(root().join("models/Cargo.toml"));
    let mut out = Vec::new();
    let mut failures = Vec::new();
    let ok = eomgen::cli::check::check_files(&paths, &mut out, &mut |e| failures.push(e.to_string()));
    assert!(ok, "{failures:?}");
    let out = String::from_utf8(out).unwrap();
    for name in MODELS {
        assert!(out.contains(&format!("model {name}\n")), "{out}");
    }
    assert!(out.contains("Cargo.toml: skipped"));
    let three_wheels = eomgen::cli::check::summary(&load("satellite_three_wheels"));
    assert!(three_wheels.contains("nq = 10, nv = 9, nu = 7"), "{three_wheels}");
    assert!(three_wheels.contains(
        "u: wheel_x.torque, wheel_y.torque, wheel_z.torque, thruster_y, magnetorquer.x, magnetorquer.y, magnetorquer.z"
    ));
    assert!(three_wheels.contains("wheel_x          revolute  bus -> wheel_x actuated"));
    assert!(three_wheels.contains("total mass 515 kg"));
}

#[test]
fn check_fails_if_any_file_is_bad() {
    let paths = vec![model_path("four_body"), root().join("tests/bad-models/zero_mass.toml")];
    let mut failures = Vec::new();
    let ok = eomgen::cli::check::check_files(&paths, &mut Vec::new(), &mut |e| failures.push(e.to_string()));
    assert!(!ok);
    assert_eq!(failures.len(), 1);
    assert!(failures[0].contains("body `panel` has mass 0"), "{failures:?}");
}

/// Parallel-axis theorem about the system CoM for a body whose principal axes
/// are parallel to the inertial axes: (Ixx, Iyy, Izz, Ixy, Ixz, Iyz).
fn shifted(moments: [f64; 3], m: f64, d: [f64; 3]) -> [f64; 6] {
    let [x, y, z] = d;
    [
        moments[0] + m * (y * y + z * z),
        moments[1] + m * (x * x + z * z),
        moments[2] + m * (x * x + y * y),
        -m * x * y,
        -m * x * z,
        -m * y * z,
    ]
}

fn assert_mass_properties(model: &Model, mass: f64, com: [f64; 3], parts: &[[f64; 6]]) {
    let q0 = eomgen::cli::check::zero_configuration(model);
    let (m, c, i) = model.mass_properties(&q0);
    assert!(close(m, mass), "mass {m} != {mass}");
    for k in 0..3 {
        assert!(close(c[k], com[k]), "com {c:?} != {com:?}");
    }
    let sum = |k: usize| parts.iter().map(|p| p[k]).sum::<f64>();
    let want = [
        [sum(0), sum(3), sum(4)],
        [sum(3), sum(1), sum(5)],
        [sum(4), sum(5), sum(2)],
    ];
    for r in 0..3 {
        for s in 0..3 {
            assert!(close(i[r][s], want[r][s]), "inertia {i:?}\n!= {want:?}");
        }
    }
}

#[test]
fn four_body_mass_properties_match_hand_computation() {
    // Bus 500 kg cube 1 m at the origin; panel 15 kg (1.2 x 0.8 x 0.04) with its
    // CoM at x = 0.5 + 0.6; link1 8 kg (L 1.0, r 0.05 along x) at x = -0.5 - 0.5;
    // link2 6 kg (L 0.8, r 0.04) at x = -0.5 - 1.0 - 0.4.
    let model = load("four_body");
    let mass = 500.0 + 15.0 + 8.0 + 6.0;
    let xs = [0.0, 1.1, -1.0, -1.9];
    // By hand: (500 * 0 + 15 * 1.1 - 8 * 1.0 - 6 * 1.9) / 529 = (16.5 - 8 - 11.4) / 529.
    let cx = -2.9 / 529.0;
    let cube = 500.0 * (1.0 + 1.0) / 12.0;
    let panel = [15.0 * (0.64 + 0.0016) / 12.0, 15.0 * (1.44 + 0.0016) / 12.0, 15.0 * (1.44 + 0.64) / 12.0];
    let rod = |m: f64, r: f64, l: f64| [m * r * r / 2.0, m * (3.0 * r * r + l * l) / 12.0, m * (3.0 * r * r + l * l) / 12.0];
    let parts = [
        shifted([cube; 3], 500.0, [xs[0] - cx, 0.0, 0.0]),
        shifted(panel, 15.0, [xs[1] - cx, 0.0, 0.0]),
        shifted(rod(8.0, 0.05, 1.0), 8.0, [xs[2] - cx, 0.0, 0.0]),
        shifted(rod(6.0, 0.04, 0.8), 6.0, [xs[3] - cx, 0.0, 0.0]),
    ];
    assert_mass_properties(&model, mass, [cx, 0.0, 0.0], &parts);
}

#[test]
fn three_wheel_satellite_mass_properties_match_hand_computation() {
    // Bus 500 kg at the origin, three 5 kg discs (r 0.15, t 0.05) at 0.3 m on x, y, z.
    let model = load("satellite_three_wheels");
    let mass = 515.0;
    let c = 5.0 * 0.3 / mass;
    let cube = 500.0 * 2.0 / 12.0;
    let (axial, across) = (5.0 * 0.15 * 0.15 / 2.0, 5.0 * (3.0 * 0.0225 + 0.0025) / 12.0);
    let parts = [
        shifted([cube; 3], 500.0, [-c, -c, -c]),
        shifted([axial, across, across], 5.0, [0.3 - c, -c, -c]),
        shifted([across, axial, across], 5.0, [-c, 0.3 - c, -c]),
        shifted([across, across, axial], 5.0, [-c, -c, 0.3 - c]),
    ];
    assert_mass_properties(&model, mass, [c, c, c], &parts);
    // The loads add inputs after the joints: a force (1) and a torque (3).
    assert_eq!(model.nu(), 3 + 1 + 3);
    assert_eq!(model.load_input_offsets(), vec![3, 4]);
}

#[test]
fn shape_inertia_is_used_when_inertia_is_omitted() {
    let m = load("satellite_three_wheels");
    let wheel_y = &m.bodies[m.body_index("wheel_y").unwrap()];
    assert!(wheel_y.inertia.principal);
    assert!(close(wheel_y.inertia.yy, 5.0 * 0.15 * 0.15 / 2.0));
    assert!(close(wheel_y.inertia.xx, 5.0 * (3.0 * 0.0225 + 0.0025) / 12.0));
    assert_eq!(wheel_y.shape, Some(Shape::Cylinder { radius: 0.15, length: 0.05, axis: Axis::Y }));
}

#[test]
fn builder_gives_the_same_model_as_the_file_four_body() {
    let z = [0.0, 0.0, 1.0];
    let built = Model::builder()
        .name("four_body")
        .description("Bus with a hinged panel and a two-link arm, all hinges about z (thesis §4.3.1)")
        .body(BodySpec::new("bus", 500.0).shape(Shape::Box { size: [1.0, 1.0, 1.0] }))
        .body(BodySpec::new("panel", 15.0).shape(Shape::Box { size: [1.2, 0.8, 0.04] }))
        .body(
            BodySpec::new("link1", 8.0)
                .com([-0.5, 0.0, 0.0])
                .shape(Shape::Cylinder { radius: 0.05, length: 1.0, axis: Axis::X }),
        )
        .body(
            BodySpec::new("link2", 6.0)
                .com([-0.4, 0.0, 0.0])
                .shape(Shape::Cylinder { radius: 0.04, length: 0.8, axis: Axis::X }),
        )
        .joint(JointSpec::free("base", "world", "bus"))
        .joint(JointSpec::revolute("ja", "bus", "panel", z).parent_point([0.5, 0.0, 0.0]).child_point([-0.6, 0.0, 0.0]))
        .joint(JointSpec::revolute("jb", "bus", "link1", z).parent_point([-0.5, 0.0, 0.0]))
        .joint(JointSpec::revolute("jc", "link1", "link2", z).parent_point([-1.0, 0.0, 0.0]))
        .initial(InitialSpec::new("base").angular_velocity([0.0, 0.0, 0.02]))
        .initial(InitialSpec::new("ja").angle(0.1).rate(0.05))
        .initial(InitialSpec::new("jb").angle(-0.2).rate(0.0))
        .initial(InitialSpec::new("jc").angle(0.5).rate(-0.1))
        .build()
        .unwrap();
    assert_eq!(built, load("four_body"));
}

#[test]
fn builder_gives_the_same_model_as_the_file_solar_array() {
    let segment = || Shape::Box { size: [1.0, 1.2, 0.03] };
    let x = [1.0, 0.0, 0.0];
    let hinge = |name: &str, parent: &str, child: &str, at: [f64; 3]| {
        JointSpec::revolute(name, parent, child, x)
            .parent_point(at)
            .child_point([0.0, -0.6, 0.0])
            .actuated(false)
            .spring(0.5, 0.3, 0.0)
    };
    let (half_pi, pi) = (std::f64::consts::FRAC_PI_2, std::f64::consts::PI);
    let mut b = Model::builder()
        .name("solar_array_deployment")
        .description("Bus with two spring-deployed two-segment solar arrays")
        .body(BodySpec::new("bus", 500.0).shape(Shape::Box { size: [1.0, 1.0, 1.0] }));
    for p in ["panel_p1", "panel_p2", "panel_m1", "panel_m2"] {
        b = b.body(BodySpec::new(p, 8.0).shape(segment()));
    }
    let built = b
        .joint(JointSpec::free("base", "world", "bus"))
        .joint(hinge("hinge_p1", "bus", "panel_p1", [0.0, 0.5, 0.0]))
        .joint(hinge("hinge_p2", "panel_p1", "panel_p2", [0.0, 0.6, 0.0]))
        .joint(hinge("hinge_m1", "bus", "panel_m1", [0.0, -0.5, 0.0]).orientation([0.0, 0.0, 1.0, 0.0]))
        .joint(hinge("hinge_m2", "panel_m1", "panel_m2", [0.0, 0.6, 0.0]))
        .symbolic("hinge_p1.spring")
        .symbolic("hinge_p2.spring")
        .symbolic("hinge_m1.spring")
        .symbolic("hinge_m2.spring")
        .symbolic("panel_p1.mass")
        // Out of file order on purpose: initial states are kept in joint order.
        .initial(InitialSpec::new("hinge_m2").angle(-pi).rate(-0.01))
        .initial(InitialSpec::new("base").angular_velocity([0.0, 0.0, 0.01]))
        .initial(InitialSpec::new("hinge_p1").angle(half_pi).rate(0.0))
        .initial(InitialSpec::new("hinge_p2").angle(-pi).rate(0.01))
        .initial(InitialSpec::new("hinge_m1").angle(half_pi).rate(0.0))
        .build()
        .unwrap();
    let file = load("solar_array_deployment");
    assert_eq!(built, file);
    assert_eq!(file.nu(), 0, "passive hinges");
    assert_eq!(file.parameters().len(), 4 * 3 + 1);
}

#[test]
fn builder_gives_the_same_model_as_the_file_three_wheels() {
    let disc = |axis| Shape::Cylinder { radius: 0.15, length: 0.05, axis };
    let built = Model::builder()
        .name("satellite_three_wheels")
        .description("Cubic bus with three momentum wheels on orthogonal axes (thesis §6.2)")
        .body(BodySpec::new("bus", 500.0).shape(Shape::Box { size: [1.0, 1.0, 1.0] }))
        .body(BodySpec::new("wheel_x", 5.0).shape(disc(Axis::X)))
        .body(BodySpec::new("wheel_y", 5.0).shape(disc(Axis::Y)))
        .body(BodySpec::new("wheel_z", 5.0).shape(disc(Axis::Z)))
        .joint(JointSpec::free("base", "world", "bus"))
        .joint(JointSpec::revolute("wheel_x", "bus", "wheel_x", [1.0, 0.0, 0.0]).parent_point([0.3, 0.0, 0.0]))
        .joint(JointSpec::revolute("wheel_y", "bus", "wheel_y", [0.0, 1.0, 0.0]).parent_point([0.0, 0.3, 0.0]))
        .joint(JointSpec::revolute("wheel_z", "bus", "wheel_z", [0.0, 0.0, 1.0]).parent_point([0.0, 0.0, 0.3]))
        .load(LoadSpec::force("thruster_y", "bus", [0.5, 0.0, 0.0], [0.0, 1.0, 0.0]))
        .load(LoadSpec::torque("magnetorquer", "bus"))
        .build()
        .unwrap();
    // This file's initial state is tuned for the `simulate` demo and may change;
    // the other builder tests cover `[initial]`.
    let file = load("satellite_three_wheels");
    assert!(!file.initial.is_empty());
    assert_eq!(Model { initial: file.initial.clone(), ..built }, file);
}

#[test]
fn builder_reports_all_problems_without_a_file() {
    let errors = Model::builder()
        .name("Bad Name")
        .body(BodySpec::new("bus", -1.0).inertia_principal([1.0, 1.0, 3.0]))
        .joint(JointSpec::revolute("spin", "world", "bus", [0.0, 0.0, 0.0]))
        .joint(JointSpec::free("base", "world", "nothing"))
        .build()
        .unwrap_err();
    let text = errors.to_string();
    assert_eq!(errors.len(), 5, "{text}");
    assert!(text.lines().all(|l| l.starts_with("<builder>: error: ")), "{text}");
    for needle in ["not snake_case", "mass -1", "triangle inequality", "axis is zero", "child `nothing` is not a body"] {
        assert!(text.contains(needle), "missing `{needle}` in\n{text}");
    }
}

#[test]
fn frames_of_the_skewed_wheel_and_the_flipped_wing_follow_the_contract() {
    // satellite_arm_wheel: the shoulder's F_JI is the bus frame turned -90° about z,
    // so at q = 0 the upper arm (CoM 0.5 m along its x) points along the bus's -y.
    let m = load("satellite_arm_wheel");
    let q0 = eomgen::cli::check::zero_configuration(&m);
    let poses = m.body_poses(&q0);
    let arm = m.body_index("upper_arm").unwrap();
    let com = poses[arm].transform_point(m.bodies[arm].com);
    for (got, want) in com.iter().zip([0.0, -1.0, 0.0]) {
        assert!((got - want).abs() < 1e-12, "{com:?}");
    }
    // The wheel's spin axis (its z) is the bus z turned 30° about x.
    let wheel = m.body_index("wheel").unwrap();
    let r = poses[wheel].rotation;
    let (s, c) = 30f64.to_radians().sin_cos();
    for (got, want) in [r[0][2], r[1][2], r[2][2]].iter().zip([0.0, -s, c]) {
        assert!((got - want).abs() < 1e-12, "{r:?}");
    }
    // solar_array_deployment: the -y wing is flipped by its hinge orientation,
    // so its outer segment's CoM sits at y = -(0.5 + 1.2 + 0.6).
    let m = load("solar_array_deployment");
    let q0 = eomgen::cli::check::zero_configuration(&m);
    let poses = m.body_poses(&q0);
    let outer = m.body_index("panel_m2").unwrap();
    let p = poses[outer].position;
    assert!((p[1] + 2.3).abs() < 1e-12 && p[0].abs() < 1e-12, "{p:?}");
    assert_eq!(m.joints[m.joint_index("hinge_m1").unwrap()].kind, JointKind::Revolute);
}

// ---- property test: no mutation of a model file makes parsing panic ----

fn sources() -> Vec<String> {
    MODELS.iter().map(|n| std::fs::read_to_string(model_path(n)).unwrap()).collect()
}

#[derive(Debug, Clone)]
enum Mutation {
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapValues(usize, usize),
    InsertBytes(usize, Vec<u8>),
    ReplaceNumber(usize, &'static str),
    Truncate(usize),
}

const ODD_NUMBERS: &[&str] = &[
    "nan", "+inf", "-inf", "1e999", "-1e999", "0", "-0.0", "1e-320", "1e308", "-1",
    "99999999999999999999999", "0x7fffffffffffffff", "1_000", "\"text\"", "[]", "{}", "true",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapValues(a, b)),
        (any::<usize>(), proptest::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(at, bytes)| Mutation::InsertBytes(at, bytes)),
        (any::<usize>(), proptest::sample::select(ODD_NUMBERS))
            .prop_map(|(at, n)| Mutation::ReplaceNumber(at, n)),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn apply(src: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let n = lines.len();
    match m {
        Mutation::DeleteLine(i) => {
            lines.remove(i % n);
        }
        Mutation::DuplicateLine(i) => {
            let l = lines[i % n].clone();
            lines.insert(i % n, l);
        }
        Mutation::SwapValues(a, b) => {
            let (a, b) = (a % n, b % n);
            if let (Some((ka, va)), Some((kb, vb))) = (lines[a].split_once('='), lines[b].split_once('=')) {
                let (la, lb) = (format!("{ka}={vb}"), format!("{kb}={va}"));
                lines[a] = la;
                lines[b] = lb;
            }
        }
        Mutation::InsertBytes(at, bytes) => {
            let mut raw = src.as_bytes().to_vec();
            let at = at % (raw.len() + 1);
            raw.splice(at..at, bytes.iter().copied());
            return String::from_utf8_lossy(&raw).into_owned();
        }
        Mutation::ReplaceNumber(at, with) => {
            // Replace the k-th number-looking token.
            let starts: Vec<usize> = src
                .char_indices()
                .filter(|(i, c)| {
                    c.is_ascii_digit() && !src[..*i].ends_with(|p: char| p.is_ascii_alphanumeric() || p == '.' || p == '_')
                })
                .map(|(i, _)| i)
                .collect();
            if starts.is_empty() {
                return src.to_string();
            }
            let s = starts[at % starts.len()];
            let e = src[s..]
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+' || c == '_'))
                .map_or(src.len(), |k| s + k);
            return format!("{}{with}{}", &src[..s], &src[e..]);
        }
        Mutation::Truncate(at) => {
            let mut at = at % (src.len() + 1);
            while !src.is_char_boundary(at) {
                at -= 1;
            }
            return src[..at].to_string();
        }
    }
    lines.join("\n")
}

fn parse_cleanly(src: &str) -> Result<(), TestCaseError> {
    match parse_str(src, "mutated.toml") {
        Ok(model) => {
            // A valid model is fully usable.
            let (q, v) = model.initial_state();
            prop_assert_eq!(q.len(), model.nq());
            prop_assert_eq!(v.len(), model.nv());
            let _ = eomgen::cli::check::summary(&model);
        }
        Err(errors) => {
            prop_assert!(!errors.is_empty());
            let text = errors.to_string();
            prop_assert_eq!(text.lines().count(), errors.len());
            for e in errors.iter() {
                if let Some(s) = &e.span {
                    prop_assert!(s.start <= s.end && s.end <= src.len(), "span {:?} outside the source", s);
                }
            }
            let handler = miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor());
            let mut out = String::new();
            prop_assert!(handler.render_report(&mut out, &errors.report()).is_ok());
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed), ..ProptestConfig::default() })]

    #[test]
    fn mutated_model_files_never_panic(model in 0..MODELS.len(), mutations in proptest::collection::vec(mutation(), 1..4)) {
        let mut src = sources()[model].clone();
        for m in &mutations {
            src = apply(&src, m);
        }
        parse_cleanly(&src)?;
    }

    #[test]
    fn random_text_never_panics(text in "[ -~\n\u{e9}\u{1F680}]{0,300}") {
        parse_cleanly(&text)?;
    }
}
