//! Rotation conversions against each other, against the thesis equations they
//! implement (thesis ch. 3; printed misprints shown to be misprints), and
//! against nalgebra as an independent implementation.

mod common;

use common::Rng;
use eomgen_runtime::linalg::max_abs;
use eomgen_runtime::rotation::*;
use std::f64::consts::{FRAC_PI_2, PI};

fn mat_err(a: &Mat3, b: &Mat3) -> f64 {
    max_abs((0..3).flat_map(|i| (0..3).map(move |j| a[i][j] - b[i][j])))
}

/// Distance between rotations, insensitive to the quaternion sign.
fn quat_err(a: &Quat, b: &Quat) -> f64 {
    let d = |s: f64| max_abs((0..4).map(|i| a[i] - s * b[i]));
    d(1.0).min(d(-1.0))
}

fn random_rotations(n: usize) -> Vec<Quat> {
    let mut rng = Rng(42);
    let mut qs: Vec<Quat> = (0..n).map(|_| rng.unit_quaternion()).collect();
    // Near 180° (qs ≈ 0), exactly 180°, identity, and tiny angles.
    for delta in [0.0, 1e-12, 1e-8, 1e-4] {
        let e = rng.unit_vector();
        qs.push(axis_angle_to_quat(&AxisAngle {
            axis: e,
            angle: PI - delta,
        }));
        qs.push(axis_angle_to_quat(&AxisAngle {
            axis: e,
            angle: delta,
        }));
    }
    qs.push([1.0, 0.0, 0.0, 0.0]);
    qs.push([0.0, 1.0, 0.0, 0.0]);
    qs.push([0.0, 0.0, 1.0, 0.0]);
    qs
}

#[test]
fn quaternion_dcm_round_trip_including_180_degrees() {
    for q in random_rotations(2000) {
        let r = quat_to_dcm(&q);
        // Orthonormal, det +1.
        let rrt = mat3_mul(&r, &mat3_transpose(&r));
        assert!(mat_err(&rrt, &IDENTITY3) < 1e-15 * 4.0, "{q:?}");
        let det = dot(&r[0], &cross(&r[1], &r[2]));
        assert!((det - 1.0).abs() < 1e-14);
        let back = dcm_to_quat(&r);
        assert!(back[3] >= 0.0);
        assert!(quat_err(&back, &q) < 1e-15 * 4.0, "{q:?} -> {back:?}");
    }
}

/// Thesis eq. 3.48: qs from the trace only; near 180° it divides by ~0.
fn trace_only_dcm_to_quat(r: &Mat3) -> Quat {
    let qs = 0.5 * (1.0 + r[0][0] + r[1][1] + r[2][2]).max(0.0).sqrt();
    [
        (r[2][1] - r[1][2]) / (4.0 * qs),
        (r[0][2] - r[2][0]) / (4.0 * qs),
        (r[1][0] - r[0][1]) / (4.0 * qs),
        qs,
    ]
}

#[test]
fn shepperd_is_accurate_near_180_degrees_where_the_trace_method_is_not() {
    let mut rng = Rng(7);
    let mut worst_trace: f64 = 0.0;
    for _ in 0..200 {
        let q = axis_angle_to_quat(&AxisAngle {
            axis: rng.unit_vector(),
            angle: PI - 1e-7,
        });
        let r = quat_to_dcm(&q);
        assert!(quat_err(&dcm_to_quat(&r), &q) < 1e-15 * 4.0);
        worst_trace = worst_trace.max(quat_err(&trace_only_dcm_to_quat(&r), &q));
    }
    assert!(
        worst_trace > 1e-11,
        "trace-only method error {worst_trace:e}"
    );
}

#[test]
fn thesis_table_3_2_qs_entries_need_differences() {
    // A rotation where qx is the largest element.
    let q = quat_normalize(&[0.8, 0.3, -0.2, 0.4]);
    let r = quat_to_dcm(&q);
    let qx = 0.5 * (1.0 + r[0][0] - r[1][1] - r[2][2]).sqrt();
    let printed = (r[1][2] + r[2][1]) / (4.0 * qx); // table 3.2 as printed
    let corrected = (r[2][1] - r[1][2]) / (4.0 * qx);
    assert!((corrected - q[3] * q[0].signum()).abs() < 1e-15 * 4.0);
    assert!(
        (printed - q[3]).abs() > 0.1,
        "printed {printed} vs qs {}",
        q[3]
    );
    // The table's other entries are right as printed.
    assert!(((r[0][1] + r[1][0]) / (4.0 * qx) - q[1]).abs() < 1e-15 * 4.0);
    assert!(((r[0][2] + r[2][0]) / (4.0 * qx) - q[2]).abs() < 1e-15 * 4.0);
}

#[test]
fn dcm_matches_thesis_eq_3_49_and_attitude_matrix_eqs_3_36_to_3_38() {
    let mut rng = Rng(3);
    for _ in 0..100 {
        let q = rng.unit_quaternion();
        let [x, y, z, s] = q;
        // eq. 3.49 as printed
        let r349 = [
            [
                1.0 - 2.0 * y * y - 2.0 * z * z,
                2.0 * (x * y - z * s),
                2.0 * (x * z + y * s),
            ],
            [
                2.0 * (x * y + z * s),
                1.0 - 2.0 * x * x - 2.0 * z * z,
                2.0 * (y * z - x * s),
            ],
            [
                2.0 * (x * z - y * s),
                2.0 * (x * s + y * z),
                1.0 - 2.0 * x * x - 2.0 * y * y,
            ],
        ];
        assert!(mat_err(&quat_to_dcm(&q), &r349) < 1e-15 * 4.0);
        // eq. 3.36 as printed (first row qx² − qy² − qz² + qs², 2(qxqy + qzqs), 2(qxqz − qyqs) ...)
        let a336 = [
            [
                x * x - y * y - z * z + s * s,
                2.0 * (x * y + z * s),
                2.0 * (x * z - y * s),
            ],
            [
                2.0 * (x * y - z * s),
                -x * x + y * y - z * z + s * s,
                2.0 * (y * z + x * s),
            ],
            [
                2.0 * (x * z + y * s),
                2.0 * (y * z - x * s),
                -x * x - y * y + z * z + s * s,
            ],
        ];
        assert!(mat_err(&attitude_matrix(&q), &a336) < 1e-15 * 4.0);
        // eq. 3.37: (qs² − |q|²) I + 2 q qᵀ − 2 qs q̃
        let v = [x, y, z];
        let qt = skew(&v);
        let k = s * s - dot(&v, &v);
        let a337: Mat3 = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                (if i == j { k } else { 0.0 }) + 2.0 * v[i] * v[j] - 2.0 * s * qt[i][j]
            })
        });
        assert!(mat_err(&attitude_matrix(&q), &a337) < 1e-15 * 4.0);
        // R = Aᵀ: A maps parent coordinates to child coordinates (eq. 3.10).
        assert!(mat_err(&mat3_transpose(&attitude_matrix(&q)), &quat_to_dcm(&q)) == 0.0);
    }
}

#[test]
fn axis_angle_matches_eqs_3_32_to_3_34_and_round_trips() {
    let mut rng = Rng(11);
    for i in 0..500 {
        let e = rng.unit_vector();
        let phi = match i % 5 {
            0 => PI,
            1 => PI - 1e-9,
            2 => 1e-9,
            _ => rng.uniform(0.0, PI),
        };
        let aa = AxisAngle {
            axis: e,
            angle: phi,
        };
        // eq. 3.33: A = cos Φ I + (1 − cos Φ) ê êᵀ − sin Φ ẽ (attitude matrix)
        let et = skew(&e);
        let a333: Mat3 = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                (if i == j { phi.cos() } else { 0.0 }) + (1.0 - phi.cos()) * e[i] * e[j]
                    - phi.sin() * et[i][j]
            })
        });
        assert!(mat_err(&axis_angle_to_dcm(&aa), &mat3_transpose(&a333)) < 1e-15 * 4.0);
        // eq. 3.34
        let q = axis_angle_to_quat(&aa);
        assert!(mat_err(&quat_to_dcm(&q), &axis_angle_to_dcm(&aa)) < 1e-15 * 8.0);
        let back = dcm_to_axis_angle(&axis_angle_to_dcm(&aa));
        let same = AxisAngle {
            axis: back.axis,
            angle: back.angle,
        };
        assert!(
            mat_err(&axis_angle_to_dcm(&same), &axis_angle_to_dcm(&aa)) < 1e-14,
            "{aa:?} -> {back:?}"
        );
        if phi > 1e-6 && phi < PI - 1e-6 {
            assert!((back.angle - phi).abs() < 1e-12);
            assert!(
                norm3(&[
                    back.axis[0] - e[0],
                    back.axis[1] - e[1],
                    back.axis[2] - e[2]
                ]) < 1e-9
            );
        }
        // Rotation vector (exponential / logarithm maps).
        let rv = [e[0] * phi, e[1] * phi, e[2] * phi];
        assert!(quat_err(&rotation_vector_to_quat(&rv), &q) < 1e-15 * 4.0);
        if phi < PI - 1e-6 {
            let rv_back = quat_to_rotation_vector(&q);
            assert!(
                (0..3).all(|k| (rv_back[k] - rv[k]).abs() < 1e-12 * phi.max(1e-3)),
                "{rv:?} {rv_back:?}"
            );
        }
    }
    assert_eq!(quat_to_axis_angle(&QUAT_IDENTITY).angle, 0.0);
    assert_eq!(
        axis_angle_to_quat(&AxisAngle {
            axis: [0.0; 3],
            angle: 1.0
        }),
        QUAT_IDENTITY
    );
    assert_eq!(quat_to_rotation_vector(&QUAT_IDENTITY), [0.0; 3]);
}

/// Thesis eqs. 3.11-3.13 as printed: frame transformations (parent → child coordinates).
fn thesis_rz(a: f64) -> Mat3 {
    [
        [a.cos(), a.sin(), 0.0],
        [-a.sin(), a.cos(), 0.0],
        [0.0, 0.0, 1.0],
    ]
}
fn thesis_ry(b: f64) -> Mat3 {
    [
        [b.cos(), 0.0, -b.sin()],
        [0.0, 1.0, 0.0],
        [b.sin(), 0.0, b.cos()],
    ]
}
fn thesis_rx(g: f64) -> Mat3 {
    [
        [1.0, 0.0, 0.0],
        [0.0, g.cos(), g.sin()],
        [0.0, -g.sin(), g.cos()],
    ]
}

#[test]
fn euler_dcm_is_the_transpose_of_eq_3_31_whose_element_2_2_is_misprinted() {
    let mut rng = Rng(5);
    for _ in 0..200 {
        let e = Euler321::new(
            rng.uniform(-PI, PI),
            rng.uniform(-FRAC_PI_2, FRAC_PI_2),
            rng.uniform(-PI, PI),
        );
        let (a, b, g) = (e.yaw, e.pitch, e.roll);
        // eq. 3.31 left side: Rx(γ) Ry(β) Rz(α) from 3.11-3.13.
        let a_matrix = mat3_mul(&thesis_rx(g), &mat3_mul(&thesis_ry(b), &thesis_rz(a)));
        let r = euler321_to_dcm(&e);
        assert!(mat_err(&r, &mat3_transpose(&a_matrix)) < 1e-15 * 8.0);
        assert!(mat_err(&r, &mat3_mul(&rot_z(a), &mat3_mul(&rot_y(b), &rot_x(g)))) < 1e-15 * 8.0);
        // eq. 3.31 right side as printed.
        let (ca, sa, cb, sb, cg, sg) = (a.cos(), a.sin(), b.cos(), b.sin(), g.cos(), g.sin());
        let printed = [
            [cb * ca, cb * sa, -sb],
            [sg * sb * ca - cg * sa, sg * sb * sa - cg * ca, sg * cb],
            [cg * sb * ca + sg * sa, cg * sb * sa - sg * ca, cg * cb],
        ];
        for i in 0..3 {
            for j in 0..3 {
                let d = (printed[i][j] - a_matrix[i][j]).abs();
                if (i, j) == (1, 1) {
                    assert!(
                        (d - 2.0 * (cg * ca).abs()).abs() < 1e-14,
                        "element (2,2) differs by 2 cγ cα"
                    );
                } else {
                    assert!(d < 1e-15 * 8.0, "element ({}, {})", i + 1, j + 1);
                }
            }
        }
        // eq. 3.44-3.46 with the thesis's arctan2[x, y] (x first), on A.
        let alpha = a_matrix[0][1].atan2(a_matrix[0][0]); // arctan2[R11, R12]
        let beta = (-a_matrix[0][2]).asin(); // arcsin(−R13)
        let gamma = a_matrix[1][2].atan2(a_matrix[2][2]); // arctan2[R33, R23]
        assert!((alpha - a).abs() < 1e-12 && (beta - b).abs() < 1e-9 && (gamma - g).abs() < 1e-12);
    }
}

#[test]
fn dcm_euler_round_trips_including_gimbal_lock() {
    let mut rng = Rng(9);
    for i in 0..3000 {
        let pitch = match i % 6 {
            0 => FRAC_PI_2,
            1 => -FRAC_PI_2,
            2 => FRAC_PI_2 - 10f64.powi(-(rng.uniform(1.0, 12.0) as i32)),
            3 => -FRAC_PI_2 + 10f64.powi(-(rng.uniform(1.0, 12.0) as i32)),
            _ => rng.uniform(-FRAC_PI_2, FRAC_PI_2),
        };
        let e = Euler321::new(rng.uniform(-PI, PI), pitch, rng.uniform(-PI, PI));
        let r = euler321_to_dcm(&e);
        let back = dcm_to_euler321(&r);
        // The DCM is always recovered, also where yaw and roll are not separable.
        assert!(
            mat_err(&euler321_to_dcm(&back), &r) < 1e-14,
            "{e:?} -> {back:?}"
        );
        assert!(back.pitch.abs() <= FRAC_PI_2 && back.yaw.abs() <= PI && back.roll.abs() <= PI);
        // Away from the lock the angles themselves come back.
        if (FRAC_PI_2 - pitch.abs()) > 1e-2 {
            assert!(
                (back.yaw - e.yaw).abs() < 1e-12
                    && (back.pitch - e.pitch).abs() < 1e-12
                    && (back.roll - e.roll).abs() < 1e-12
            );
        }
        // Quaternion path agrees.
        let q = euler321_to_quat(&e);
        assert!(quat_err(&q, &dcm_to_quat(&r)) < 1e-15 * 8.0, "{e:?}");
        assert!(mat_err(&euler321_to_dcm(&quat_to_euler321(&q)), &r) < 1e-14);
    }
    // Exactly at the lock (cos β = 0 exactly, which FRAC_PI_2 does not give):
    // roll is set to 0 and yaw carries α − γ. Pitch +90°, α = 0.7, γ = 0.2:
    let d = 0.7f64 - 0.2;
    let locked = [
        [0.0, -d.sin(), d.cos()],
        [0.0, d.cos(), d.sin()],
        [-1.0, 0.0, 0.0],
    ];
    let back = dcm_to_euler321(&locked);
    assert!(
        back.roll == 0.0 && (back.yaw - d).abs() < 1e-15 && back.pitch == FRAC_PI_2,
        "{back:?}"
    );
    assert!(mat_err(&euler321_to_dcm(&back), &locked) < 1e-15 * 4.0);
    // Pitch −90°: R = [[0, −sin(α+γ), −cos(α+γ)], [0, cos(α+γ), −sin(α+γ)], [1, 0, 0]].
    let s = 0.7f64 + 0.2;
    let locked = [
        [0.0, -s.sin(), -s.cos()],
        [0.0, s.cos(), -s.sin()],
        [1.0, 0.0, 0.0],
    ];
    let back = dcm_to_euler321(&locked);
    assert!(
        back.roll == 0.0 && (back.yaw - s).abs() < 1e-15 && back.pitch == -FRAC_PI_2,
        "{back:?}"
    );
}

#[test]
fn thesis_eq_3_50_is_a_3_1_3_quaternion_and_eq_3_51_mixes_a_and_r() {
    let mut rng = Rng(13);
    for _ in 0..100 {
        let e = Euler321::new(
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-3.0, 3.0),
        );
        let (a, b, g) = (e.yaw, e.pitch, e.roll);
        // eq. 3.50 as printed
        let printed = [
            ((a - g) / 2.0).cos() * (b / 2.0).sin(),
            ((a - g) / 2.0).sin() * (b / 2.0).sin(),
            ((a + g) / 2.0).sin() * (b / 2.0).cos(),
            ((a + g) / 2.0).cos() * (b / 2.0).cos(),
        ];
        let z = |t: f64| [0.0, 0.0, (t / 2.0).sin(), (t / 2.0).cos()];
        let x = |t: f64| [(t / 2.0).sin(), 0.0, 0.0, (t / 2.0).cos()];
        let z_x_z = quat_mul(&z(a), &quat_mul(&x(b), &z(g)));
        assert!(
            quat_err(&printed, &z_x_z) < 1e-15 * 8.0,
            "3.50 is the 3-1-3 quaternion"
        );
        let q = euler321_to_quat(&e);
        assert!(quat_err(&q, &dcm_to_quat(&euler321_to_dcm(&e))) < 1e-15 * 8.0);
        // eq. 3.51 as printed (arctan2 with x first): γ is right, α and β are not.
        let [qx, qy, qz, qs] = q;
        let gamma = (2.0 * (qx * qs + qy * qz)).atan2(1.0 - 2.0 * qx * qx - 2.0 * qy * qy);
        assert!((gamma - g).abs() < 1e-12);
        let alpha_printed = (2.0 * (qx * qy - qz * qs)).atan2(1.0 - 2.0 * qy * qy - 2.0 * qz * qz);
        let beta_printed = (-2.0 * (qx * qz + qy * qs)).clamp(-1.0, 1.0).asin();
        let alpha = (2.0 * (qx * qy + qz * qs)).atan2(1.0 - 2.0 * qy * qy - 2.0 * qz * qz);
        let beta = (2.0 * (qy * qs - qx * qz)).clamp(-1.0, 1.0).asin();
        assert!((alpha - a).abs() < 1e-12 && (beta - b).abs() < 1e-7);
        let back = quat_to_euler321(&q);
        assert!(
            (back.yaw - a).abs() < 1e-12
                && (back.pitch - b).abs() < 1e-12
                && (back.roll - g).abs() < 1e-12
        );
        if b.abs() > 0.1 && g.abs() > 0.1 {
            assert!((alpha_printed - a).abs() > 1e-6 || (beta_printed - b).abs() > 1e-6);
        }
    }
    // A pure roll: eq. 3.50 as printed puts it about z.
    let roll_only = Euler321::new(0.0, 0.0, 0.5);
    let q = euler321_to_quat(&roll_only);
    assert!((q[0] - 0.25f64.sin()).abs() < 1e-15 && q[2] == 0.0);
}

#[test]
fn product_eq_3_40_is_hamilton_q_times_q_prime_and_composes_dcms() {
    let mut rng = Rng(17);
    for _ in 0..200 {
        let (p, q) = (rng.unit_quaternion(), rng.unit_quaternion());
        // R(p ⊗ q) = R(p) R(q)
        let lhs = quat_to_dcm(&quat_mul(&p, &q));
        assert!(mat_err(&lhs, &mat3_mul(&quat_to_dcm(&p), &quat_to_dcm(&q))) < 1e-15 * 8.0);
        // eq. 3.40: q'' = M(q') q = q ⊗ q', and A(q'') = A(q') A(q) (eq. 3.39 with R read as A).
        let m = quat_product_matrix(&p);
        let qpp: Quat = std::array::from_fn(|i| (0..4).map(|j| m[i][j] * q[j]).sum());
        assert!(quat_err(&qpp, &quat_mul(&q, &p)) < 1e-15 * 4.0);
        let a = mat3_mul(&attitude_matrix(&p), &attitude_matrix(&q));
        assert!(mat_err(&attitude_matrix(&qpp), &a) < 1e-15 * 8.0);
        // Conjugate is the inverse.
        assert!(quat_err(&quat_mul(&p, &quat_conjugate(&p)), &QUAT_IDENTITY) < 1e-15 * 4.0);
        // Rotating a vector.
        let v = rng.unit_vector();
        let rv = quat_rotate(&p, &v);
        let via_product = quat_mul(&quat_mul(&p, &[v[0], v[1], v[2], 0.0]), &quat_conjugate(&p));
        assert!((0..3).all(|i| (rv[i] - via_product[i]).abs() < 1e-15 * 8.0));
        assert!(
            (quat_angle_between(
                &p,
                &quat_mul(
                    &p,
                    &axis_angle_to_quat(&AxisAngle {
                        axis: v,
                        angle: 0.3
                    })
                )
            ) - 0.3)
                .abs()
                < 1e-12
        );
    }
}

#[test]
fn kinematics_eq_3_42_uses_body_rates_and_eq_3_41_integrates_exactly() {
    let mut rng = Rng(19);
    for _ in 0..100 {
        let q = rng.unit_quaternion();
        let w = [
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, 2.0),
        ];
        let qd = quat_derivative(&q, &w);
        // ½ Ω(ω) q (eq. 3.43 matrix) = ½ q ⊗ [ω, 0]
        let om = omega_matrix(&w);
        let by_matrix: Quat =
            std::array::from_fn(|i| 0.5 * (0..4).map(|j| om[i][j] * q[j]).sum::<f64>());
        let by_product = quat_mul(&q, &[w[0], w[1], w[2], 0.0]).map(|c| 0.5 * c);
        assert!(
            quat_err(&qd, &by_matrix) < 1e-15 * 8.0 && quat_err(&qd, &by_product) < 1e-15 * 8.0
        );
        // Ṙ = R ω̃: ω is the child's rate in child (body) coordinates.
        let h = 1e-6;
        let plus = quat_to_dcm(&std::array::from_fn(|i| q[i] + h * qd[i]));
        let minus = quat_to_dcm(&std::array::from_fn(|i| q[i] - h * qd[i]));
        let rdot: Mat3 = std::array::from_fn(|i| {
            std::array::from_fn(|j| (plus[i][j] - minus[i][j]) / (2.0 * h))
        });
        assert!(mat_err(&rdot, &mat3_mul(&quat_to_dcm(&q), &skew(&w))) < 1e-8);
        // dq/dt ⟂ q: the norm is preserved by the exact flow.
        assert!((0..4).map(|i| q[i] * qd[i]).sum::<f64>().abs() < 1e-15 * 8.0);
        // eq. 3.41 (corrected last row) = exact constant-rate propagation.
        let dt = 0.37;
        let n = norm3(&w);
        let e = [w[0] / n, w[1] / n, w[2] / n];
        let (c, s) = ((n * dt / 2.0).cos(), (n * dt / 2.0).sin());
        let oe = omega_matrix(&e);
        let q341: Quat =
            std::array::from_fn(|i| c * q[i] + s * (0..4).map(|j| oe[i][j] * q[j]).sum::<f64>());
        let exact = quat_integrate_constant_rate(&q, &w, dt);
        assert!(quat_err(&q341, &exact) < 1e-15 * 8.0);
        // Fine RK4 on eq. 3.42 converges to it.
        let mut qn = q;
        let steps = 200;
        let hh = dt / steps as f64;
        for _ in 0..steps {
            let k1 = quat_derivative(&qn, &w);
            let k2 = quat_derivative(&std::array::from_fn(|i| qn[i] + 0.5 * hh * k1[i]), &w);
            let k3 = quat_derivative(&std::array::from_fn(|i| qn[i] + 0.5 * hh * k2[i]), &w);
            let k4 = quat_derivative(&std::array::from_fn(|i| qn[i] + hh * k3[i]), &w);
            qn = std::array::from_fn(|i| {
                qn[i] + hh / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        assert!(quat_err(&qn, &exact) < 1e-12);
    }
    // eq. 3.41's last row as printed, [−ex, ez, −ez, 0], does not preserve the norm.
    let e = [0.6, 0.0, 0.8];
    let printed: Mat4 = [
        [0.0, e[2], -e[1], e[0]],
        [-e[2], 0.0, e[0], e[1]],
        [e[1], -e[0], 0.0, e[2]],
        [-e[0], e[2], -e[2], 0.0],
    ];
    let q = [0.0, 1.0, 0.0, 0.0];
    let (c, s) = (0.5f64.cos(), 0.5f64.sin());
    let out: Quat =
        std::array::from_fn(|i| c * q[i] + s * (0..4).map(|j| printed[i][j] * q[j]).sum::<f64>());
    assert!((quat_norm(&out) - 1.0).abs() > 1e-3);
}

#[test]
fn agrees_with_nalgebra() {
    use nalgebra::{Quaternion, Rotation3, Unit, UnitQuaternion, Vector3};
    let mut rng = Rng(23);
    for _ in 0..200 {
        let q = rng.unit_quaternion();
        let nq = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]));
        let m = nq.to_rotation_matrix();
        let ours = quat_to_dcm(&q);
        for i in 0..3 {
            for j in 0..3 {
                assert!((m[(i, j)] - ours[i][j]).abs() < 1e-15 * 8.0);
            }
        }
        let p = rng.unit_quaternion();
        let np = UnitQuaternion::from_quaternion(Quaternion::new(p[3], p[0], p[1], p[2]));
        let prod = np * nq;
        let c = prod.quaternion().coords; // [i, j, k, w]
        assert!(quat_err(&quat_mul(&p, &q), &[c[0], c[1], c[2], c[3]]) < 1e-15 * 8.0);
        let e = Euler321::new(
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-3.0, 3.0),
        );
        let nr = Rotation3::from_euler_angles(e.roll, e.pitch, e.yaw);
        let r = euler321_to_dcm(&e);
        for i in 0..3 {
            for j in 0..3 {
                assert!((nr[(i, j)] - r[i][j]).abs() < 1e-15 * 8.0);
            }
        }
        let (roll, pitch, yaw) = nr.euler_angles();
        let ours = dcm_to_euler321(&r);
        assert!(
            (roll - ours.roll).abs() < 1e-12
                && (pitch - ours.pitch).abs() < 1e-12
                && (yaw - ours.yaw).abs() < 1e-12
        );
        let axis = rng.unit_vector();
        let na = UnitQuaternion::from_axis_angle(
            &Unit::new_normalize(Vector3::new(axis[0], axis[1], axis[2])),
            1.1,
        );
        let c = na.quaternion().coords;
        assert!(
            quat_err(
                &axis_angle_to_quat(&AxisAngle { axis, angle: 1.1 }),
                &[c[0], c[1], c[2], c[3]]
            ) < 1e-15 * 8.0
        );
    }
}

#[cfg(feature = "nalgebra")]
#[test]
fn nalgebra_feature_conversions_round_trip() {
    let q = quat_normalize(&[0.1, 0.2, -0.3, 0.9]);
    assert!(quat_err(&quat_from_nalgebra(&quat_to_nalgebra(&q)), &q) < 1e-15 * 4.0);
    let r = quat_to_dcm(&q);
    assert!(mat_err(&dcm_from_nalgebra(&dcm_to_nalgebra(&r)), &r) == 0.0);
    assert_eq!(
        vec3_from_nalgebra(&vec3_to_nalgebra(&[1.0, 2.0, 3.0])),
        [1.0, 2.0, 3.0]
    );
}

#[test]
fn degenerate_inputs_do_not_panic() {
    assert_eq!(quat_normalize(&[0.0; 4]), QUAT_IDENTITY);
    assert!(
        quat_normalize(&[f64::NAN, 0.0, 0.0, 1.0])
            .iter()
            .all(|v| v.is_nan())
    );
    assert!(quat_to_dcm(&[0.0; 4])[0][0].is_nan());
    let bad = dcm_to_quat(&[[f64::NAN; 3]; 3]);
    assert!(bad.iter().any(|v| v.is_nan()));
    let _ = dcm_to_euler321(&[[0.0; 3]; 3]);
    let _ = quat_to_axis_angle(&[0.0; 4]);
    // A slightly non-unit quaternion still gives an orthogonal DCM.
    let r = quat_to_dcm(&[0.1, 0.2, 0.3, 0.9 * 1.001]);
    assert!(mat_err(&mat3_mul(&r, &mat3_transpose(&r)), &IDENTITY3) < 1e-15 * 8.0);
}
