//! `eomgen import` of tests/urdf/arm6.urdf: the imported model file against the
//! URDF's own numbers (repeated below by hand), and its forward kinematics
//! against a URDF forward-kinematics chain composed directly from the
//! xyz/rpy origins and axis rotations (nalgebra, independent of eomgen).

use eomgen_tests::compare::max_abs;
use std::path::PathBuf;

use eomgen::import::{Imported, Mount, UrdfOptions, import_urdf_file};
use eomgen::model::{Axis, JointKind, Model, Parent, Shape, load_file, parse_str};
use nalgebra::{Matrix3, Quaternion, Rotation3, Unit, UnitQuaternion, Vector3};

const HALF_PI: f64 = std::f64::consts::FRAC_PI_2;
const PI: f64 = std::f64::consts::PI;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

fn arm6() -> PathBuf {
    repo("tests/urdf/arm6.urdf")
}

// --- the URDF, by hand -----------------------------------------------------

/// `<inertial>` of a link with mass: (link, body name, mass, origin xyz, origin rpy, [ixx, ixy, ixz, iyy, iyz, izz]).
type Inertial = (&'static str, &'static str, f64, [f64; 3], [f64; 3], [f64; 6]);
const INERTIALS: &[Inertial] = &[
    ("base_link", "base_link", 4.0, [0.0, 0.0, 0.05], [0.0, 0.0, 0.0], [0.02, 0.001, 0.0, 0.021, 0.0, 0.03]),
    ("link1", "link1", 3.0, [0.01, -0.02, 0.08], [0.1, 0.2, 0.3], [0.03, 0.002, -0.001, 0.025, 0.0015, 0.015]),
    ("link2", "link2", 2.5, [0.15, 0.0, 0.0], [0.0, HALF_PI, 0.0], [0.02, -0.0005, 0.0008, 0.02, -0.0003, 0.004]),
    ("link3", "link3", 1.8, [0.12, 0.005, -0.01], [-0.4, 0.25, 1.1], [0.003, 0.0002, 0.0001, 0.012, -0.0004, 0.013]),
    ("Link4", "link4", 1.2, [0.0, 0.01, 0.06], [0.5, 0.0, -0.2], [0.002, 0.0001, -0.0002, 0.0022, 0.00015, 0.0012]),
    ("link5", "link5", 0.9, [0.002, -0.03, 0.01], [0.0, -0.3, 0.8], [0.0011, -0.0001, 0.00005, 0.0008, 0.0001, 0.001]),
    ("link6", "link6", 0.4, [0.0, 0.0, 0.02], [0.2, 0.1, 0.0], [0.0003, 0.00001, 0.0, 0.00032, -0.00002, 0.0004]),
    ("tool_flange", "tool_flange", 0.2, [0.0, 0.0, -0.005], [0.0, 0.0, 0.0], [0.00006, 0.0, 0.0, 0.00006, 0.0, 0.0001]),
];

/// A URDF joint: name, parent link, child link, origin xyz, origin rpy, axis (None: fixed).
struct UrdfJoint {
    name: &'static str,
    parent: &'static str,
    child: &'static str,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: Option<[f64; 3]>,
}

const JOINTS: &[UrdfJoint] = &[
    UrdfJoint { name: "world_to_base", parent: "world", child: "base_link", xyz: [0.1, -0.2, 0.02], rpy: [0.0, 0.0, 0.5], axis: None },
    UrdfJoint { name: "joint1", parent: "base_link", child: "link1", xyz: [0.0, 0.0, 0.1], rpy: [0.0, 0.0, 0.0], axis: Some([0.0, 0.0, 1.0]) },
    UrdfJoint { name: "joint2", parent: "link1", child: "link2", xyz: [0.0, 0.05, 0.16], rpy: [-HALF_PI, 0.0, 0.0], axis: Some([0.0, 0.0, 1.0]) },
    UrdfJoint { name: "joint3", parent: "link2", child: "link3", xyz: [0.3, 0.0, 0.0], rpy: [0.0, 0.0, 0.2], axis: Some([0.0, 0.0, 1.0]) },
    UrdfJoint { name: "adapter_joint", parent: "link3", child: "wrist_adapter", xyz: [0.25, 0.01, 0.0], rpy: [0.3, -0.2, 0.1], axis: None },
    UrdfJoint { name: "joint4", parent: "wrist_adapter", child: "Link4", xyz: [0.02, 0.0, 0.03], rpy: [HALF_PI, 0.0, 0.1], axis: Some([0.0, 0.6, 0.8]) },
    UrdfJoint { name: "joint5", parent: "Link4", child: "link5", xyz: [0.0, 0.0, 0.12], rpy: [-HALF_PI, 0.05, 0.0], axis: Some([1.0, 0.0, 1.0]) },
    UrdfJoint { name: "joint6", parent: "link5", child: "link6", xyz: [0.0, -0.08, 0.02], rpy: [0.7, 0.0, -0.3], axis: Some([0.0, 0.0, -1.0]) },
    UrdfJoint { name: "flange_joint", parent: "link6", child: "tool_flange", xyz: [0.0, 0.0, 0.05], rpy: [PI, 0.0, 0.0], axis: None },
];

const REVOLUTE: [&str; 6] = ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6"];

// --- independent rotation and transform algebra ------------------------------

/// URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll), from the elementary matrices.
fn rpy_matrix(rpy: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr);
    let ry = Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp);
    let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

/// Our scalar-last quaternion `[qx, qy, qz, qs]` as a rotation matrix (nalgebra).
fn quat_matrix(q: [f64; 4]) -> Matrix3<f64> {
    let uq = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]));
    uq.to_rotation_matrix().into_inner()
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn m3(a: [[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| a[i][j])
}

#[derive(Clone, Copy)]
struct Transform {
    r: Matrix3<f64>,
    p: Vector3<f64>,
}

impl Transform {
    fn identity() -> Self {
        Transform { r: Matrix3::identity(), p: Vector3::zeros() }
    }
    fn new(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Transform { r: rpy_matrix(rpy), p: v3(xyz) }
    }
    fn rot(r: Matrix3<f64>) -> Self {
        Transform { r, p: Vector3::zeros() }
    }
    fn then(&self, inner: &Transform) -> Transform {
        Transform { r: self.r * inner.r, p: self.p + self.r * inner.p }
    }
}

/// URDF forward kinematics: every link's frame in the frame of the root link
/// `world`, placed at `root` (T_child = T_parent * T(xyz, rpy) * Rot(axis, q)).
fn urdf_fk(root: Transform, angles: &[(&str, f64)]) -> Vec<(&'static str, Transform)> {
    let mut frames: Vec<(&'static str, Transform)> = vec![("world", root)];
    for j in JOINTS {
        let parent = frames.iter().find(|(n, _)| *n == j.parent).expect("parents listed first").1;
        let mut t = parent.then(&Transform::new(j.xyz, j.rpy));
        if let Some(axis) = j.axis {
            let q = angles.iter().find(|(n, _)| *n == j.name).map_or(0.0, |(_, a)| *a);
            let r = Rotation3::from_axis_angle(&Unit::new_normalize(v3(axis)), q).into_inner();
            t = t.then(&Transform::rot(r));
        }
        frames.push((j.child, t));
    }
    frames
}

fn body_name(link: &str) -> Option<&'static str> {
    INERTIALS.iter().find(|i| i.0 == link).map(|i| i.1)
}

fn q_vector(model: &Model, angles: &[(&str, f64)], prefix: &[f64]) -> Vec<f64> {
    let mut q = vec![0.0; model.nq()];
    q[..prefix.len()].copy_from_slice(prefix);
    for (name, angle) in angles {
        let at = model.q_names().iter().position(|n| *n == format!("{name}.angle")).expect("revolute coordinate");
        q[at] = *angle;
    }
    q
}

fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (diff {:e})", (a - b).abs());
}

fn assert_vec(a: Vector3<f64>, b: Vector3<f64>, tol: f64, what: &str) {
    assert!(max_abs((a - b).as_slice()) <= tol, "{what}: {a} vs {b}");
}

fn assert_mat(a: Matrix3<f64>, b: Matrix3<f64>, tol: f64, what: &str) {
    assert!(max_abs((a - b).as_slice()) <= tol, "{what}: {a} vs {b}");
}

fn import(options: &UrdfOptions) -> Imported {
    import_urdf_file(arm6(), options).unwrap_or_else(|e| panic!("{e}"))
}

/// Each link with its own mass (no lumping): the URDF's numbers body by body.
fn kept() -> UrdfOptions {
    UrdfOptions { keep_fixed_links: true, ..UrdfOptions::default() }
}

/// Every link with mass: its body's pose from `Model::body_poses` equals the URDF chain, to 1e-12.
fn check_poses(model: &Model, q: &[f64], frames: &[(&str, Transform)]) {
    let poses = model.body_poses(q);
    let mut checked = 0;
    for (link, t) in frames {
        let Some(name) = body_name(link) else { continue };
        let b = model.bodies.iter().position(|b| b.name == name).expect("body per massive link");
        assert_vec(v3(poses[b].position), t.p, 1e-12, &format!("{link} position"));
        assert_mat(m3(poses[b].rotation), t.r, 1e-12, &format!("{link} rotation"));
        checked += 1;
    }
    assert_eq!(checked, INERTIALS.len());
}

// --- tests -------------------------------------------------------------------

#[test]
fn structure_names_and_kinds() {
    let out = import(&UrdfOptions::default());
    let m = &out.model;
    assert_eq!(m.name, "arm6_test");
    let bodies: Vec<&str> = m.bodies.iter().map(|b| b.name.as_str()).collect();
    let mut expect_bodies: Vec<&str> = INERTIALS.iter().map(|i| i.1).collect();
    expect_bodies.insert(4, "wrist_adapter");
    assert_eq!(bodies, expect_bodies);
    // the massless `world` root is the inertial frame; the massless `wrist_adapter` is a frame body
    let joints: Vec<(&str, JointKind)> = m.joints.iter().map(|j| (j.name.as_str(), j.kind)).collect();
    let mut expect = vec![("world_to_base", JointKind::Fixed)];
    expect.extend(REVOLUTE[..3].iter().map(|n| (*n, JointKind::Revolute)));
    expect.push(("adapter_joint", JointKind::Fixed));
    expect.extend(REVOLUTE[3..].iter().map(|n| (*n, JointKind::Revolute)));
    expect.push(("flange_joint", JointKind::Fixed));
    assert_eq!(joints, expect);
    assert_eq!(m.joints[0].parent, Parent::World);
    assert_eq!((m.nq(), m.nv(), m.nu()), (6, 6, 6));
    // every joint's parent/child are the URDF's
    let name_of = |link: &str| body_name(link).unwrap_or(if link == "wrist_adapter" { "wrist_adapter" } else { "world" });
    for j in &m.joints {
        let u = JOINTS.iter().find(|u| u.name == j.name).unwrap();
        assert_eq!(m.bodies[j.child].name, name_of(u.child));
        let parent = match j.parent {
            Parent::World => "world",
            Parent::Body(p) => m.bodies[p].name.as_str(),
        };
        assert_eq!(parent, name_of(u.parent), "{}", j.name);
    }
    // the text says where things came from
    for needle in ["arm6.urdf", "URDF link `Link4`", "URDF joint `joint3` (continuous)", "wrist_adapter"] {
        assert!(out.toml.contains(needle), "missing `{needle}` in\n{}", out.toml);
    }
    // the text is the model
    assert_eq!(parse_str(&out.toml, "again.toml").unwrap(), out.model);
}

#[test]
fn masses_com_and_rotated_inertia_tensors() {
    let m = import(&kept()).model;
    for &(link, name, mass, xyz, rpy, [ixx, ixy, ixz, iyy, iyz, izz]) in INERTIALS {
        let b = m.bodies.iter().find(|b| b.name == name).unwrap();
        assert_eq!(b.mass, mass, "{link}");
        assert_eq!(b.com, xyz, "{link}");
        // URDF ixy.. are entries of the inertia matrix in the inertial frame; in link axes I = R I' R^T
        let i_inertial = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        let r = rpy_matrix(rpy);
        let expect = r * i_inertial * r.transpose();
        assert_mat(m3(b.inertia.matrix()), expect, 1e-16, &format!("{link} inertia"));
        assert!(!b.inertia.principal);
        // invariants of the rotation: trace and determinant
        let det = i_inertial.determinant();
        assert_close(b.inertia.xx + b.inertia.yy + b.inertia.zz, ixx + iyy + izz, 1e-16, "trace");
        assert_close(m3(b.inertia.matrix()).determinant(), det, 1e-12 * det, "determinant");
    }
    // link2's inertial frame is pitched by 90 deg: its z moment becomes the link's x moment
    let link2 = m.bodies.iter().find(|b| b.name == "link2").unwrap();
    assert_close(link2.inertia.xx, 0.004, 1e-15, "link2 xx");
    assert_close(link2.inertia.zz, 0.02, 1e-15, "link2 zz");
}

#[test]
fn joint_frames_axes_and_springs() {
    let m = import(&UrdfOptions::default()).model;
    for j in &m.joints {
        let u = JOINTS.iter().find(|u| u.name == j.name).unwrap();
        // F_JI in the parent's mechanical frame: the URDF origin
        let t = Transform::new(u.xyz, u.rpy);
        assert_vec(v3(j.parent_point), t.p, 1e-15, &format!("{} parent_point", j.name));
        assert_mat(quat_matrix(j.orientation), t.r, 1e-15, &format!("{} orientation", j.name));
        assert_eq!(j.child_point, [0.0; 3]);
        if let Some(axis) = u.axis {
            assert_vec(v3(j.axis), v3(axis).normalize(), 1e-15, &format!("{} axis", j.name));
            assert!(j.is_actuated());
        }
    }
    let j5 = m.joints.iter().find(|j| j.name == "joint5").unwrap();
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert_vec(v3(j5.axis), Vector3::new(s, 0.0, s), 1e-15, "joint5 axis normalised");
    // URDF <dynamics damping="0.5"> on joint1 only
    let springs: Vec<(&str, f64, f64)> =
        m.joints.iter().filter_map(|j| j.spring.map(|s| (j.name.as_str(), s.stiffness, s.damping))).collect();
    assert_eq!(springs, vec![("joint1", 0.0, 0.5)]);
}

#[test]
fn shapes_from_collision_or_visual_geometry() {
    let m = import(&UrdfOptions::default()).model;
    let shape = |n: &str| m.bodies.iter().find(|b| b.name == n).unwrap().shape;
    assert_eq!(shape("base_link"), Some(Shape::Cylinder { radius: 0.08, length: 0.1, axis: Axis::Z }));
    // URDF cylinders lie along their own z; pitched by 90 deg that is the link's x
    assert_eq!(shape("link2"), Some(Shape::Cylinder { radius: 0.04, length: 0.3, axis: Axis::X }));
    // rotated off the axes by 0.4 rad about z: sizes kept, drawn axis-aligned
    assert_eq!(shape("link3"), Some(Shape::Box { size: [0.25, 0.05, 0.06] }));
    // rotated by +90 deg about x: the box's y and z extents swap
    assert_eq!(shape("link4"), Some(Shape::Box { size: [0.05, 0.04, 0.12] }));
    assert_eq!(shape("link5"), Some(Shape::Sphere { radius: 0.045 }));
    // no collision element: the visual cylinder
    assert_eq!(shape("link6"), Some(Shape::Cylinder { radius: 0.035, length: 0.04, axis: Axis::Z }));
    assert_eq!(shape("tool_flange"), Some(Shape::Cylinder { radius: 0.04, length: 0.01, axis: Axis::Z }));
}

#[test]
fn forward_kinematics_matches_the_urdf_chain() {
    let m = import(&UrdfOptions::default()).model;
    let configurations: [&[(&str, f64)]; 4] = [
        &[],
        &[("joint1", 0.7), ("joint2", -1.1), ("joint3", 2.5), ("joint4", 0.3), ("joint5", -0.8), ("joint6", 1.9)],
        &[("joint2", HALF_PI), ("joint5", HALF_PI)],
        &[("joint1", -3.0), ("joint3", -0.01), ("joint4", 2.2), ("joint6", -5.5)],
    ];
    let flange = m.bodies.iter().position(|b| b.name == "tool_flange").unwrap();
    let mut flange_positions = Vec::new();
    for angles in configurations {
        let q = q_vector(&m, angles, &[]);
        let frames = urdf_fk(Transform::identity(), angles);
        check_poses(&m, &q, &frames);
        let expect = frames.iter().find(|(n, _)| *n == "tool_flange").unwrap().1;
        let got = m.body_poses(&q)[flange];
        assert_vec(v3(got.position), expect.p, 1e-12, "tool flange position");
        flange_positions.push(expect.p);
    }
    // the configurations really move the flange
    for w in flange_positions.windows(2) {
        assert!((w[0] - w[1]).norm() > 1e-2);
    }
}

#[test]
fn mounted_on_the_satellite_bus() {
    let base_file = repo("models/satellite_three_wheels.toml");
    let base = load_file(&base_file).unwrap();
    let (at, rpy) = ([0.5, 0.1, -0.2], [0.0, HALF_PI, 0.3]);
    let options = UrdfOptions {
        mount: Some(Mount { body: "bus".into(), base: Some((base.clone(), base_file.display().to_string())) }),
        at,
        rpy,
        ..UrdfOptions::default()
    };
    let out = import(&options);
    let m = &out.model;
    assert_eq!(m.name, "satellite_three_wheels_with_arm6_test");
    assert!(out.toml.contains("# --- the URDF robot `Arm6 Test` from arm6.urdf ---\nname = \"base_link\""), "{}", out.toml);
    let n = base.bodies.len();
    assert_eq!(m.bodies.len(), n + INERTIALS.len() + 1);
    assert_eq!(&m.bodies[..n], &base.bodies[..]);
    assert_eq!(&m.joints[..base.joints.len()], &base.joints[..]);
    assert_eq!((&m.loads, &m.symbolic, &m.initial), (&base.loads, &base.symbolic, &base.initial));
    // the arm's root joint hangs on the named body
    let root = m.joints.iter().find(|j| j.name == "world_to_base").unwrap();
    let Parent::Body(p) = root.parent else { panic!("root joint on world") };
    assert_eq!(m.bodies[p].name, "bus");
    assert_eq!(m.nu(), base.nu() + 6);
    // forward kinematics with the bus displaced and rotated by its free joint
    let bus_q = {
        let uq = UnitQuaternion::from_euler_angles(0.2, -0.4, 1.0);
        [1.0, -2.0, 3.0, uq.i, uq.j, uq.k, uq.w]
    };
    let bus = Transform { r: quat_matrix([bus_q[3], bus_q[4], bus_q[5], bus_q[6]]), p: Vector3::new(1.0, -2.0, 3.0) };
    let angles = [("joint1", 0.4), ("joint2", 0.9), ("joint4", -1.3), ("joint6", 0.6)];
    let q = q_vector(m, &angles, &bus_q);
    check_poses(m, &q, &urdf_fk(bus.then(&Transform::new(at, rpy)), &angles));
}

#[test]
fn fragment_appends_to_a_model_file() {
    let options = UrdfOptions { mount: Some(Mount { body: "bus".into(), base: None }), at: [0.5, 0.0, 0.0], ..UrdfOptions::default() };
    let out = import(&options);
    assert!(!out.toml.contains("\nname = \"arm6"), "a fragment has no model name:\n{}", out.toml);
    let base_text = std::fs::read_to_string(repo("models/satellite_three_wheels.toml")).unwrap();
    let combined = format!("{base_text}\n{}", out.toml);
    let m = parse_str(&combined, "combined.toml").unwrap_or_else(|e| panic!("{e}\n{combined}"));
    assert_eq!(m.bodies.len(), 4 + INERTIALS.len() + 1);
    let root = m.joints.iter().find(|j| j.name == "world_to_base").unwrap();
    assert_eq!(root.parent, Parent::Body(0));
    assert_eq!(m.bodies[0].name, "bus");
    assert_vec(v3(root.parent_point), Vector3::new(0.6, -0.2, 0.02), 1e-15, "mount point + URDF origin");
}

/// arm6 without its massless `world` link: `base_link` is the URDF root.
fn arm6_without_world_link() -> String {
    let text = std::fs::read_to_string(arm6()).unwrap();
    let start = text.find("<link name=\"world\"/>").unwrap();
    let end = text.find("<link name=\"base_link\">").unwrap();
    format!("{}{}", &text[..start], &text[end..])
}

#[test]
fn floating_base() {
    let text = arm6_without_world_link();
    let options = UrdfOptions { floating: true, ..UrdfOptions::default() };
    let out = eomgen::import::import_urdf_str(&text, "arm6_free.urdf", &options).unwrap_or_else(|e| panic!("{e}"));
    let m = &out.model;
    assert_eq!(m.joints[0].kind, JointKind::Free);
    assert_eq!(m.bodies[m.joints[0].child].name, "base_link");
    assert_eq!((m.nq(), m.nv()), (7 + 6, 6 + 6));
    // a massless `world` root link floats too, carrying everything fixed to it (as in Pinocchio)
    let m = import_urdf_file(arm6(), &options).unwrap_or_else(|e| panic!("{e}")).model;
    assert_eq!((m.joints[0].kind, m.bodies[0].name.as_str()), (JointKind::Free, "world_link"));
    assert_eq!(m.bodies[0].mass, INERTIALS[0].2, "base_link's mass is lumped into the floating root");
    assert_eq!((m.nq(), m.nv()), (7 + 6, 6 + 6));
}

#[test]
fn cli_writes_the_same_model() {
    let dir = std::env::temp_dir().join(format!("eomgen-urdf-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let output = dir.join("arm6.toml");
    let args = eomgen::cli::import::ImportArgs {
        urdf: arm6(),
        output: Some(output.clone()),
        floating: false,
        mount: Some("bus".into()),
        mount_file: Some(repo("models/satellite_three_wheels.toml")),
        at: Some([0.5, 0.0, 0.0]),
        rpy: None,
        name: Some("bus_with_arm".into()),
        gravity: None,
        mimic: eomgen::cli::import::Mimic::Independent,
        keep_fixed_links: false,
        package_dirs: Vec::new(),
    };
    assert_eq!(eomgen::cli::import::run(&args), std::process::ExitCode::SUCCESS);
    let written = load_file(&output).unwrap();
    assert_eq!(written.name, "bus_with_arm");
    assert_eq!(written.bodies.len(), 4 + INERTIALS.len() + 1);
    let missing = eomgen::cli::import::ImportArgs { urdf: dir.join("missing.urdf"), ..args };
    assert_eq!(eomgen::cli::import::run(&missing), std::process::ExitCode::FAILURE);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(eomgen::cli::import::parse_vec3("-0.5, 0,1e-3"), Ok([-0.5, 0.0, 1e-3]));
    assert!(eomgen::cli::import::parse_vec3("1,2").is_err() && eomgen::cli::import::parse_vec3("1,inf,2").is_err());
}

// --- real robots from example-robot-data (tests/urdf/example-robot-data) ------

fn robot(path: &str) -> PathBuf {
    repo(&format!("tests/urdf/example-robot-data/robots/{path}"))
}

/// `max |a - b| / max |b|`, infinite on NaN or a length mismatch.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let scale = max_abs(b);
    let diff = max_abs(&a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<_>>());
    if a.len() != b.len() || scale == 0.0 { f64::INFINITY } else { diff / scale }
}

/// The robot imported twice: lumped (the default) and with each link's own
/// mass on its fixed joint (the URDF's numbers, link by link). eomgen's
/// derivation of the lumped model must agree with the independent reference
/// implementation (tests/src) over the unlumped one: M, h, vdot and the kinetic energy.
fn check_against_reference(path: &str, floating: bool, seed: u64) -> Imported {
    let gravity = Some([0.0, 0.0, -9.81]);
    let lumped = import_urdf_file(robot(path), &UrdfOptions { floating, gravity, ..UrdfOptions::default() }).unwrap_or_else(|e| panic!("{e}"));
    let own = UrdfOptions { floating, gravity, keep_fixed_links: true, ..UrdfOptions::default() };
    let kept = import_urdf_file(robot(path), &own).unwrap_or_else(|e| panic!("{e}")).model;
    let m = &lumped.model;
    assert_eq!((m.nq(), m.nv(), m.nu()), (kept.nq(), kept.nv(), kept.nu()), "{path}");
    assert_eq!(m.bodies.len(), kept.bodies.len(), "every link stays a body");
    let total = |model: &Model| model.bodies.iter().map(|b| b.mass).sum::<f64>();
    assert!((total(m) - total(&kept)).abs() < 1e-12 * total(&kept), "{path}: total mass");
    let mut eom = eomgen::interp::Interpreted::new(m);
    let mut r = eomgen_tests::rng(seed);
    let nv = m.nv();
    for _ in 0..3 {
        let (q, v) = eomgen_tests::random_state(&kept, &mut r);
        let u = eomgen_tests::random_inputs(&kept, &mut r);
        let (q, v, u) = (q.as_slice(), v.as_slice(), u.as_slice());
        let m_ref = eomgen_tests::mass_matrix(&kept, q);
        let m_ref: Vec<f64> = m_ref.transpose().as_slice().to_vec(); // row-major
        let mut m_eom = vec![0.0; nv * nv];
        eom.mass_matrix(q, &mut m_eom).unwrap();
        assert!(relative(&m_eom, &m_ref) < 1e-9, "{path}: M differs by {:e}", relative(&m_eom, &m_ref));
        let mut h = vec![0.0; nv];
        eom.bias(q, v, &mut h).unwrap();
        let h_ref = eomgen_tests::bias(&kept, q, v);
        assert!(relative(&h, h_ref.as_slice()) < 1e-9, "{path}: h differs by {:e}", relative(&h, h_ref.as_slice()));
        let mut vdot = vec![0.0; nv];
        eom.vdot(q, v, u, &mut vdot).unwrap();
        let vdot_ref = eomgen_tests::forward_dynamics(&kept, q, v, u);
        assert!(relative(&vdot, vdot_ref.as_slice()) < 1e-9, "{path}: vdot differs by {:e}", relative(&vdot, vdot_ref.as_slice()));
        let t = eom.kinetic_energy(q, v).unwrap();
        let t_ref = eomgen_tests::kinetic_energy(&kept, q, v);
        assert!(relative(&[t], &[t_ref]) < 1e-9, "{path}: T {t} vs {t_ref}");
    }
    lumped
}

#[test]
fn talos_arm_with_zero_inertia_sensor_links() {
    let out = check_against_reference("talos_data/robots/talos_left_arm.urdf", false, 1);
    let m = &out.model;
    // the force/torque sensor links have zero inertia and are lumped into the last arm link
    let ft = m.bodies.iter().find(|b| b.name == "wrist_left_ft_link").unwrap();
    assert_eq!((ft.mass, ft.inertia.matrix()), (0.0, [[0.0; 3]; 3]));
    let arm7 = m.bodies.iter().find(|b| b.name == "arm_left_7_link").unwrap();
    assert!(out.toml.contains("`wrist_left_ft_link` (0.1 kg)"), "{}", out.toml);
    assert!(arm7.mass > 0.2);
}

#[test]
fn a1_floats_on_its_massless_root() {
    let out = check_against_reference("a1_description/urdf/a1.urdf", true, 2);
    let m = &out.model;
    assert_eq!(m.joints[0].kind, JointKind::Free);
    assert_eq!(m.bodies[m.joints[0].child].name, "base");
    // the massless root carries the trunk and the IMU fixed to it
    let own = import_urdf_file(robot("a1_description/urdf/a1.urdf"), &kept()).unwrap().model;
    let mass = |n: &str| own.bodies.iter().find(|b| b.name == n).unwrap().mass;
    assert_eq!((mass("base"), mass("trunk"), mass("imu_link")), (0.0, 6.0, 0.001));
    assert_eq!(m.bodies[0].mass, 6.001);
    // its Collada meshes are not in tests/urdf: notes name them, and boxes stand in
    assert!(out.notes.iter().any(|n| n.contains("mesh `package://example-robot-data/robots/a1_description/meshes/trunk.dae` not found")), "{:?}", out.notes);
    assert!(out.visuals.items.iter().all(|v| !matches!(v.geometry, eomgen::viz::Geometry::Mesh { .. })));
    assert!(out.visuals.items.iter().any(|v| v.body == "trunk" && matches!(v.geometry, eomgen::viz::Geometry::Box { .. })));
}

#[test]
fn finger_with_a_slender_link_and_meshes() {
    let out = check_against_reference("finger_edu_description/robots/finger_edu.urdf", false, 3);
    let meshes: Vec<&std::path::Path> = out
        .visuals
        .items
        .iter()
        .filter_map(|v| match &v.geometry {
            eomgen::viz::Geometry::Mesh { file, .. } => Some(file.as_path()),
            _ => None,
        })
        .collect();
    assert_eq!(meshes.len(), 3, "{:?}", out.visuals);
    assert!(meshes.iter().all(|f| f.is_file() && f.to_string_lossy().contains("finger_edu_description/meshes")));
}

#[test]
fn panda_mimic_finger_is_independent_by_default_or_refused() {
    let out = check_against_reference("panda_description/urdf/panda.urdf", false, 4);
    assert!(out.notes.iter().any(|n| n.contains("`panda_finger_joint2` mimics `panda_finger_joint1`")), "{:?}", out.notes);
    assert_eq!(out.model.nv(), 9);
    let refuse = UrdfOptions { mimic: eomgen::import::MimicMode::Refuse, ..UrdfOptions::default() };
    let e = import_urdf_file(robot("panda_description/urdf/panda.urdf"), &refuse).unwrap_err().to_string();
    assert!(e.contains("panda.urdf:") && e.contains("mimics joint `panda_finger_joint1`"), "{e}");
    let fixed = UrdfOptions { mimic: eomgen::import::MimicMode::Fixed, ..UrdfOptions::default() };
    assert_eq!(import_urdf_file(robot("panda_description/urdf/panda.urdf"), &fixed).unwrap().model.nv(), 8);
}
