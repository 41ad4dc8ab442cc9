//! The reference implementation against closed-form answers: pendulums, the
//! planar two-link manipulator, a free rigid body (Newton + Euler equations)
//! and the quaternion conventions of the contract.

use eomgen_tests::compare::max_abs;
use eomgen::model::{Body, Inertia, Joint, JointKind, Load, LoadKind, Model, Parent};
use eomgen_tests::compare::relative_error;
use eomgen_tests::spatial::{Mat3, Vec3, quaternion_matrix, skew};
use eomgen_tests::*;
use nalgebra::{DMatrix, DVector, Quaternion, UnitQuaternion};

fn body(name: &str, mass: f64, com: [f64; 3], inertia: Inertia) -> Body {
    Body {
        name: name.into(),
        mass,
        com,
        inertia,
        shape: None,
    }
}

fn joint(name: &str, kind: JointKind, parent: Parent, child: usize) -> Joint {
    Joint {
        name: name.into(),
        kind,
        parent,
        child,
        parent_point: [0.0; 3],
        child_point: [0.0; 3],
        axis: [0.0, 0.0, 1.0],
        orientation: [0.0, 0.0, 0.0, 1.0],
        actuated: false,
        spring: None,
    }
}

fn model(
    name: &str,
    gravity: [f64; 3],
    bodies: Vec<Body>,
    joints: Vec<Joint>,
    loads: Vec<Load>,
) -> Model {
    Model {
        name: name.into(),
        description: String::new(),
        gravity,
        central_gravity: None,
        bodies,
        joints,
        loads,
        symbolic: vec![],
        initial: vec![],
    }
}

const G: f64 = 9.81;

struct TwoLink {
    m1: f64,
    m2: f64,
    l1: f64,
    lc1: f64,
    lc2: f64,
    i1: f64,
    i2: f64,
}

const ARM: TwoLink = TwoLink {
    m1: 1.3,
    m2: 0.7,
    l1: 1.1,
    lc1: 0.45,
    lc2: 0.6,
    i1: 0.21,
    i2: 0.08,
};

/// The planar two-link arm in the plainest frames: revolute joints about z,
/// links along the body x axes, gravity -y. Products of inertia xz, yz and
/// the moments xx, yy must not enter the planar dynamics.
fn two_link_plain(a: &TwoLink) -> Model {
    let mut second = joint("elbow", JointKind::Revolute, Parent::Body(0), 1);
    second.parent_point = [a.l1, 0.0, 0.0];
    model(
        "two_link",
        [0.0, -G, 0.0],
        vec![
            body(
                "upper",
                a.m1,
                [a.lc1, 0.0, 0.0],
                Inertia::full(0.3, 0.4, a.i1, 0.0, 0.05, -0.02),
            ),
            body(
                "fore",
                a.m2,
                [a.lc2, 0.0, 0.0],
                Inertia::full(0.2, 0.1, a.i2, 0.0, -0.01, 0.03),
            ),
        ],
        vec![
            joint("shoulder", JointKind::Revolute, Parent::World, 0),
            second,
        ],
        vec![],
    )
}

/// The same arm described through a rotated inner frame and offset child
/// points: the shoulder's F_JI is rotated -90° about y (its x axis is world z,
/// its -z axis world x), the upper link lies along its -z axis, and the
/// forearm's mechanical frame sits at its CoM with the elbow at `child_point`.
fn two_link_rotated(a: &TwoLink) -> Model {
    let half = -std::f64::consts::FRAC_PI_4;
    let mut shoulder = joint("shoulder", JointKind::Revolute, Parent::World, 0);
    shoulder.orientation = [0.0, half.sin(), 0.0, half.cos()];
    shoulder.axis = [1.0, 0.0, 0.0];
    let mut elbow = joint("elbow", JointKind::Revolute, Parent::Body(0), 1);
    elbow.parent_point = [0.0, 0.0, -a.l1];
    elbow.child_point = [0.0, 0.0, a.lc2];
    elbow.axis = [1.0, 0.0, 0.0];
    model(
        "two_link_rotated",
        [0.0, -G, 0.0],
        vec![
            body(
                "upper",
                a.m1,
                [0.0, 0.0, -a.lc1],
                Inertia::full(a.i1, 0.5, 0.3, 0.0, 0.0, 0.04),
            ),
            body(
                "fore",
                a.m2,
                [0.0; 3],
                Inertia::full(a.i2, 0.2, 0.25, 0.0, 0.0, -0.03),
            ),
        ],
        vec![shoulder, elbow],
        vec![],
    )
}

/// Closed-form `M(q)` of the planar two-link manipulator.
fn two_link_mass(a: &TwoLink, q2: f64) -> DMatrix<f64> {
    let m11 = a.i1
        + a.i2
        + a.m1 * a.lc1.powi(2)
        + a.m2 * (a.l1.powi(2) + a.lc2.powi(2) + 2.0 * a.l1 * a.lc2 * q2.cos());
    let m12 = a.i2 + a.m2 * (a.lc2.powi(2) + a.l1 * a.lc2 * q2.cos());
    let m22 = a.i2 + a.m2 * a.lc2.powi(2);
    DMatrix::from_row_slice(2, 2, &[m11, m12, m12, m22])
}

/// Closed-form `h(q, v)`: Coriolis/centrifugal plus gravity (-y) terms.
fn two_link_bias(a: &TwoLink, q: [f64; 2], v: [f64; 2]) -> DVector<f64> {
    let coupling = a.m2 * a.l1 * a.lc2 * q[1].sin();
    let g1 = (a.m1 * a.lc1 + a.m2 * a.l1) * G * q[0].cos() + a.m2 * a.lc2 * G * (q[0] + q[1]).cos();
    let g2 = a.m2 * a.lc2 * G * (q[0] + q[1]).cos();
    DVector::from_vec(vec![
        -coupling * (2.0 * v[0] * v[1] + v[1] * v[1]) + g1,
        coupling * v[0] * v[0] + g2,
    ])
}

#[test]
fn two_link_mass_matrix_and_bias_match_closed_form() {
    let states = [
        ([0.0, 0.0], [0.0, 0.0]),
        ([0.3, -1.2], [0.7, -0.4]),
        ([2.5, 2.9], [-1.5, 2.0]),
        ([-1.0, 1.6], [3.0, 0.1]),
    ];
    for arm in [two_link_plain(&ARM), two_link_rotated(&ARM)] {
        for (q, v) in states {
            let mass = mass_matrix(&arm, &q);
            let expected = two_link_mass(&ARM, q[1]);
            assert!(
                relative_error(mass.as_slice(), expected.as_slice()) < 1e-13,
                "{}: M = {mass} expected {expected}",
                arm.name
            );
            let h = bias(&arm, &q, &v);
            let expected_h = two_link_bias(&ARM, q, v);
            assert!(
                relative_error(h.as_slice(), expected_h.as_slice()) < 1e-13,
                "{}: h = {h} expected {expected_h}",
                arm.name
            );
        }
    }
}

#[test]
fn two_link_potential_energy_matches_closed_form() {
    let q: [f64; 2] = [0.4, -0.9];
    for arm in [two_link_plain(&ARM), two_link_rotated(&ARM)] {
        let expected = ARM.m1 * G * ARM.lc1 * q[0].sin()
            + ARM.m2 * G * (ARM.l1 * q[0].sin() + ARM.lc2 * (q[0] + q[1]).sin());
        assert!(
            (potential_energy(&arm, &q) - expected).abs() < 1e-13,
            "{}",
            arm.name
        );
    }
}

/// Single pendulum whose body frame sits at the CoM, the pivot given by
/// `child_point`, a spring-damper and an actuator: `(I + m l^2) θ̈ = u - k(θ - θ0) - c θ̇ - m g l sin θ`
/// for gravity -z, rotation about x, the link hanging along -z at θ = 0.
#[test]
fn single_pendulum_with_spring_and_actuator_matches_closed_form() {
    let (mass, length, inertia_x, k, c, rest) = (2.0, 0.8, 0.05, 3.0, 0.4, 0.2);
    let mut pivot = joint("pivot", JointKind::Revolute, Parent::World, 0);
    pivot.parent_point = [0.3, -0.2, 1.0];
    pivot.axis = [1.0, 0.0, 0.0];
    pivot.child_point = [0.0, 0.0, length];
    pivot.actuated = true;
    pivot.spring = Some(eomgen::model::Spring {
        stiffness: k,
        damping: c,
        rest,
    });
    let pendulum = model(
        "pendulum",
        [0.0, 0.0, -G],
        vec![body(
            "bob",
            mass,
            [0.0; 3],
            Inertia::principal(inertia_x, 0.1, 0.1),
        )],
        vec![pivot],
        vec![],
    );
    for (theta, rate, u) in [(0.0, 0.0, 0.0), (0.7, -1.1, 0.5), (-2.8, 3.0, -2.0)] {
        let expected = (u - k * (theta - rest) - c * rate - mass * G * length * f64::sin(theta))
            / (inertia_x + mass * length * length);
        for vdot in [
            forward_dynamics_aba(&pendulum, &[theta], &[rate], &[u])[0],
            forward_dynamics_crba(&pendulum, &[theta], &[rate], &[u]).unwrap()[0],
        ] {
            assert!(
                (vdot - expected).abs() < 1e-13 * (1.0 + expected.abs()),
                "θ̈ = {vdot}, expected {expected}"
            );
        }
        let ke = kinetic_energy(&pendulum, &[theta], &[rate]);
        assert!((ke - 0.5 * (inertia_x + mass * length * length) * rate * rate).abs() < 1e-13);
        let pe = potential_energy(&pendulum, &[theta]);
        let expected_pe =
            mass * G * (1.0 - length * theta.cos()) + 0.5 * k * (theta - rest).powi(2);
        assert!(
            (pe - expected_pe).abs() < 1e-12,
            "PE {pe} expected {expected_pe}"
        );
    }
}

/// Prismatic joint along a rotated axis under gravity: `m ẍ = u + m g·a`.
#[test]
fn prismatic_slider_matches_closed_form() {
    let mut slider = joint("slider", JointKind::Prismatic, Parent::World, 0);
    slider.orientation = [0.2, -0.4, 0.1, (1.0f64 - 0.04 - 0.16 - 0.01).sqrt()];
    slider.axis = [0.0, 0.6, 0.8];
    slider.actuated = true;
    let mass = 1.7;
    let m = model(
        "slider",
        [1.0, -2.0, -9.0],
        vec![body(
            "block",
            mass,
            [0.1, 0.2, 0.3],
            Inertia::full(0.3, 0.4, 0.5, 0.01, 0.02, -0.03),
        )],
        vec![slider.clone()],
        vec![],
    );
    let axis_world = quaternion_matrix(&slider.orientation) * Vec3::from(slider.axis);
    let expected = (0.9 + mass * Vec3::from(m.gravity).dot(&axis_world)) / mass;
    let vdot = forward_dynamics(&m, &[0.4], &[1.3], &[0.9])[0];
    assert!((vdot - expected).abs() < 1e-13, "{vdot} vs {expected}");
}

/// A free body under gravity, a body-fixed force at a point and a body torque,
/// with offsets everywhere: the linear coordinates accelerate as the F_JO
/// origin (`a_com + R(α × ρ + ω × (ω × ρ))` in F_JI) and the angular ones by
/// Euler's equations `I α = τ_com - ω × I ω`.
#[test]
fn free_body_follows_newton_and_euler_equations() {
    let inertia = Inertia::full(0.9, 1.4, 1.1, 0.12, -0.07, 0.2);
    let com = [0.2, -0.1, 0.35];
    let mut base = joint("base", JointKind::Free, Parent::World, 0);
    base.parent_point = [1.0, 2.0, -0.5];
    base.child_point = [-0.3, 0.25, 0.1];
    base.orientation = {
        let q = [0.3, 0.5, -0.2, 0.6];
        let n = q.iter().map(|x: &f64| x * x).sum::<f64>().sqrt();
        q.map(|x| x / n)
    };
    let (point, direction) = ([0.5, 0.4, -0.6], [0.0, 0.6, 0.8]);
    let mass = 3.5;
    let m = model(
        "free",
        [0.5, -1.0, -9.81],
        vec![body("rock", mass, com, inertia)],
        vec![base.clone()],
        vec![
            Load {
                name: "thrust".into(),
                body: 0,
                kind: LoadKind::Force { point, direction },
            },
            Load {
                name: "torque".into(),
                body: 0,
                kind: LoadKind::Torque,
            },
        ],
    );
    let mut generator = rng(7);
    for _ in 0..5 {
        let (q, v) = random_state(&m, &mut generator);
        let u = random_inputs(&m, &mut generator);
        let inertia_com = Mat3::from(inertia.matrix());
        let rotation = quaternion_matrix(&q.as_slice()[3..7]); // R_{JI,JO} = R_{JI,body}
        let rotation_inner = quaternion_matrix(&base.orientation); // R_{I,JI}
        let omega = Vec3::new(v[3], v[4], v[5]);
        let thrust = Vec3::from(direction) * u[0];
        let torque_com =
            Vec3::new(u[1], u[2], u[3]) + (Vec3::from(point) - Vec3::from(com)).cross(&thrust);
        let alpha =
            inertia_com.try_inverse().unwrap() * (torque_com - omega.cross(&(inertia_com * omega)));
        let force_world = rotation_inner * rotation * thrust + mass * Vec3::from(m.gravity);
        let a_com_inner = rotation_inner.transpose() * force_world / mass;
        let rho = Vec3::from(base.child_point) - Vec3::from(com);
        let a_origin =
            a_com_inner + rotation * (alpha.cross(&rho) + omega.cross(&omega.cross(&rho)));
        let expected = [
            a_origin.x, a_origin.y, a_origin.z, alpha.x, alpha.y, alpha.z,
        ];
        let aba = forward_dynamics_aba(&m, q.as_slice(), v.as_slice(), u.as_slice());
        let crba = forward_dynamics_crba(&m, q.as_slice(), v.as_slice(), u.as_slice()).unwrap();
        assert!(
            relative_error(aba.as_slice(), &expected) < 1e-12,
            "ABA {aba} expected {expected:?}"
        );
        assert!(
            relative_error(crba.as_slice(), &expected) < 1e-12,
            "CRBA {crba} expected {expected:?}"
        );
    }
}

/// Torque-free body with principal inertia: Euler's equations in the classic
/// component form `I_x ω̇_x = (I_y - I_z) ω_y ω_z` (and cyclic).
#[test]
fn torque_free_principal_body_matches_euler_component_form() {
    let (ix, iy, iz) = (1.0, 2.0, 2.5);
    let m = model(
        "spinner",
        [0.0; 3],
        vec![body("top", 4.0, [0.0; 3], Inertia::principal(ix, iy, iz))],
        vec![joint("base", JointKind::Spherical, Parent::World, 0)],
        vec![],
    );
    let (w1, w2, w3) = (0.3, -1.2, 2.1);
    let q = [0.1, 0.2, -0.3, (1.0f64 - 0.14).sqrt()];
    let vdot = forward_dynamics(&m, &q, &[w1, w2, w3], &[]);
    let expected = [
        (iy - iz) * w2 * w3 / ix,
        (iz - ix) * w3 * w1 / iy,
        (ix - iy) * w1 * w2 / iz,
    ];
    assert!(
        relative_error(vdot.as_slice(), &expected) < 1e-13,
        "{vdot} vs {expected:?}"
    );
}

#[test]
fn quaternion_matrix_is_hamilton_scalar_last() {
    let mut generator = rng(3);
    for _ in 0..20 {
        let q = random::random_unit_quaternion(&mut generator);
        let reference = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]))
            .to_rotation_matrix();
        let ours = quaternion_matrix(&q);
        assert!(max_abs((ours - reference.matrix()).as_slice()) < 1e-14);
    }
    // A rotation by +90° about z maps the child's x axis onto the parent's y axis.
    let h = std::f64::consts::FRAC_PI_4;
    let r = quaternion_matrix(&[0.0, 0.0, h.sin(), h.cos()]);
    assert!((r * Vec3::x() - Vec3::y()).norm() < 1e-15);
}

/// `dq/dt = 1/2 q ⊗ [ω, 0]` with ω in the child frame means `Ṙ = R [ω×]`:
/// checked by finite differences of `R(q(t))` for a spherical joint.
#[test]
fn quaternion_rate_is_child_frame_angular_velocity() {
    let m = model(
        "ball",
        [0.0; 3],
        vec![body("b", 1.0, [0.0; 3], Inertia::principal(1.0, 1.0, 1.0))],
        vec![joint("ball", JointKind::Spherical, Parent::World, 0)],
        vec![],
    );
    let q = DVector::from_row_slice(&[0.3, -0.5, 0.1, (1.0f64 - 0.35).sqrt()]);
    let omega = [0.7, -1.3, 0.4];
    let rate = qdot(&m, q.as_slice(), &omega);
    assert!(
        q.dot(&rate).abs() < 1e-15,
        "the rate is tangent to the unit sphere"
    );
    let dt = 1e-6;
    let r = |x: &DVector<f64>| quaternion_matrix(x.as_slice());
    let r_dot = (r(&(&q + &rate * dt)) - r(&(&q - &rate * dt))) / (2.0 * dt);
    let expected = r(&q) * skew(&Vec3::from(omega));
    assert!(
        max_abs((r_dot - expected).as_slice()) < 1e-9,
        "{r_dot} vs {expected}"
    );
    let poses = body_poses(&m, q.as_slice());
    assert!(max_abs((poses[0].rotation - r(&q)).as_slice()) < 1e-15);
}
