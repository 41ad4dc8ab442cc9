//! Rotations (thesis ch. 3) in the project's conventions (docs/model-format.md):
//!
//! - `R_{A,B}` maps coordinates in frame B to coordinates in frame A. Every DCM
//!   returned here is `R_{parent,child}` (child coordinates to parent coordinates)
//!   unless the name says `attitude_matrix`: the thesis's attitude matrix
//!   `A = R_{child,parent} = R^T` (thesis eq. 3.10: `A a` gives body components).
//! - Quaternions are scalar-last `[qx, qy, qz, qs]` (thesis eq. 1.3, 3.34) with the
//!   Hamilton product: `R(p ⊗ q) = R(p) R(q)`.
//! - Euler angles are the 3-2-1 sequence of thesis §3.2.2: yaw `α` about z, then
//!   pitch `β` about the new y, then roll `γ` about the newest x, so
//!   `R_{parent,child} = Rz(α) Ry(β) Rx(γ)` (the transpose of thesis eq. 3.31).
//! - Angular velocity `ω` of the child relative to the parent is expressed in the
//!   child frame; `dq/dt = 1/2 Ω(ω) q = 1/2 q ⊗ [ω, 0]` (thesis eq. 3.42-3.43).
//!
//! Plain arrays, no allocation, `no_std` (trigonometry through `libm`).
//! Matrices are row-major: `m[row][col]`; thesis `R_{i,j}` is `m[i-1][j-1]`.
//!
//! Printed thesis formulas that disagree with the thesis's own DCMs, and what
//! this module does instead (each is checked by a test in `tests/rotation.rs`):
//! - eq. 3.31 (and its repetition after eq. 3.47): element (2,2) is printed
//!   `sγ sβ sα − cγ cα`; the product of eqs. 3.11-3.13 gives `sγ sβ sα + cγ cα`.
//! - eq. 3.44-3.46 use the thesis's `arctan2[x, y]` (x first, see the text after
//!   eq. 3.46) on the attitude matrix `A` of eq. 3.31; they are correct in that
//!   reading, but `atan2(R11, R12)` with the usual (y, x) argument order gives
//!   `π/2 − α`. The text before eq. 3.44 and eq. 3.47 also swap the axis labels
//!   (γ about z, α about x), contradicting eqs. 3.11-3.13; we follow 3.11-3.13.
//!   [`dcm_to_euler321`] uses a consistent extraction that stays exact at and
//!   near gimbal lock (pitch = ±90°) instead of `arcsin` (eq. 3.45).
//! - Table 3.2 (Shepperd's method): the `qs` entries of the `qx`, `qy`, `qz` rows
//!   are printed as sums (`R2,3+R3,2` ...); with the DCM of eq. 3.49 they are
//!   differences: `qs = (R32 − R23)/(4qx) = (R13 − R31)/(4qy) = (R21 − R12)/(4qz)`
//!   (the `qs` row of the table has the right signs).
//! - eq. 3.40 is the Hamilton product `q'' = q ⊗ q'`; it satisfies eq. 3.39 when
//!   `R` there is read as the attitude matrix `A` (`A(q'') = A(q') A(q)`), i.e.
//!   `R_{parent,child}(q'') = R(q) R(q')` in the contract's convention.
//! - eq. 3.41: the last row of the 4×4 matrix is printed `[−ex, ez, −ez, 0]`; it
//!   must be `[−ex, −ey, −ez, 0]` (it is `Ω(ê)` of eq. 3.43). [`quat_integrate_constant_rate`]
//!   implements the corrected formula.
//! - eq. 3.50 as printed (`qx = cos((α−γ)/2) sin(β/2)`, ...) is the quaternion of
//!   a 3-1-3 (z-x-z) sequence, not of the 3-2-1 DCM (for a pure roll it yields a
//!   rotation about z). [`euler321_to_quat`] uses the half-angle product of
//!   eqs. 3.11-3.13 instead.
//! - eq. 3.51 as printed takes α from `2(qxqy − qzqs)` (= R12 of eq. 3.49) and β
//!   from `−2(qxqz + qyqs)` (= −R13): those are the A-matrix entries of eq. 3.44-3.45
//!   applied to R. With eq. 3.49, `α = atan2(2(qxqy + qzqs), 1 − 2qy² − 2qz²)` and
//!   `β = arcsin(2(qyqs − qxqz))`; the printed γ is correct. [`quat_to_euler321`]
//!   follows the DCM.

use libm::{atan2, cos, sin, sqrt};

/// A vector of three components.
pub type Vec3 = [f64; 3];
/// A 3×3 matrix, row-major (`m[row][col]`).
pub type Mat3 = [[f64; 3]; 3];
/// A quaternion, scalar last: `[qx, qy, qz, qs]` (thesis eq. 3.34).
pub type Quat = [f64; 4];
/// A 4×4 matrix acting on quaternions, row-major.
pub type Mat4 = [[f64; 4]; 4];

/// 3-2-1 Euler angles in radians (thesis §3.2.2): `yaw` = α about z, `pitch` = β
/// about y, `roll` = γ about x.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Euler321 {
    /// Rotation about z (rad), applied first.
    pub yaw: f64,
    /// Rotation about the new y (rad).
    pub pitch: f64,
    /// Rotation about the new x (rad), applied last.
    pub roll: f64,
}

impl Euler321 {
    /// The angles, in radians.
    pub const fn new(yaw: f64, pitch: f64, roll: f64) -> Self {
        Self { yaw, pitch, roll }
    }
}

/// A rotation by `angle` (radians, right-handed) about the unit vector `axis`
/// (thesis §3.2.3, Euler's rotation theorem).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisAngle {
    /// Unit rotation axis.
    pub axis: Vec3,
    /// Rotation angle (rad, right-handed about `axis`).
    pub angle: f64,
}

// ---------------------------------------------------------------------------
// Small vector / matrix helpers
// ---------------------------------------------------------------------------

/// The 3×3 identity matrix.
pub const IDENTITY3: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// The identity rotation `[0, 0, 0, 1]`.
pub const QUAT_IDENTITY: Quat = [0.0, 0.0, 0.0, 1.0];

/// Dot product `a · b`.
pub fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product `a × b`.
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Euclidean norm `|a|`.
pub fn norm3(a: &Vec3) -> f64 {
    sqrt(dot(a, a))
}

/// Cross-product matrix `ã` with `ã b = a × b` (thesis eq. 3.38).
pub fn skew(a: &Vec3) -> Mat3 {
    [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]]
}

/// Matrix product `a b`.
pub fn mat3_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, cij) in row.iter_mut().enumerate() {
            *cij = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}

/// Matrix-vector product `a v`.
pub fn mat3_vec(a: &Mat3, v: &Vec3) -> Vec3 {
    [dot(&a[0], v), dot(&a[1], v), dot(&a[2], v)]
}

/// Transpose `aᵀ` (the inverse of a rotation matrix).
pub fn mat3_transpose(a: &Mat3) -> Mat3 {
    [
        [a[0][0], a[1][0], a[2][0]],
        [a[0][1], a[1][1], a[2][1]],
        [a[0][2], a[1][2], a[2][2]],
    ]
}

// ---------------------------------------------------------------------------
// Elementary rotations and Euler angles (thesis §3.2.2, §3.3.1)
// ---------------------------------------------------------------------------

/// `R_{parent,child}` of a child frame rotated by `angle` about the common x
/// axis: the transpose of thesis eq. 3.13.
pub fn rot_x(angle: f64) -> Mat3 {
    let (s, c) = (sin(angle), cos(angle));
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

/// `R_{parent,child}` for a rotation about y: the transpose of thesis eq. 3.12.
pub fn rot_y(angle: f64) -> Mat3 {
    let (s, c) = (sin(angle), cos(angle));
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

/// `R_{parent,child}` for a rotation about z: the transpose of thesis eq. 3.11.
pub fn rot_z(angle: f64) -> Mat3 {
    let (s, c) = (sin(angle), cos(angle));
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

/// `R_{parent,child} = Rz(yaw) Ry(pitch) Rx(roll)`; its transpose is the
/// attitude matrix of thesis eq. 3.31 (see the module note on its element (2,2)).
pub fn euler321_to_dcm(e: &Euler321) -> Mat3 {
    let (sa, ca) = (sin(e.yaw), cos(e.yaw));
    let (sb, cb) = (sin(e.pitch), cos(e.pitch));
    let (sg, cg) = (sin(e.roll), cos(e.roll));
    [
        [ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg],
        [sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg],
        [-sb, cb * sg, cb * cg],
    ]
}

/// 3-2-1 Euler angles of `R_{parent,child}` (thesis eq. 3.44-3.46, restated for
/// `R = A^T` and the usual `atan2(y, x)` argument order):
/// `γ = atan2(R32, R33)`, `β = atan2(−R31, √(R11² + R21²))`, and α from the
/// entries that remain once γ is known (Day's extraction:
/// `α = atan2(sγ R13 − cγ R12, cγ R22 − sγ R23)`), so that α and γ stay
/// consistent at and near gimbal lock (|β| = 90°, where only α ∓ γ is defined;
/// there the result has roll = 0). Ranges: yaw, roll in (−π, π], pitch in [−π/2, π/2].
pub fn dcm_to_euler321(r: &Mat3) -> Euler321 {
    let roll = atan2(r[2][1], r[2][2]);
    let pitch = atan2(-r[2][0], sqrt(r[0][0] * r[0][0] + r[1][0] * r[1][0]));
    let (sg, cg) = (sin(roll), cos(roll));
    let yaw = atan2(sg * r[0][2] - cg * r[0][1], cg * r[1][1] - sg * r[1][2]);
    Euler321 { yaw, pitch, roll }
}

// ---------------------------------------------------------------------------
// Quaternions (thesis §3.2.3, §3.3.2)
// ---------------------------------------------------------------------------

/// Euclidean norm of the four components.
pub fn quat_norm(q: &Quat) -> f64 {
    sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
}

/// `q / |q|`; the zero quaternion (no rotation information) gives the identity.
pub fn quat_normalize(q: &Quat) -> Quat {
    let n = quat_norm(q);
    if n > 0.0 && n.is_finite() {
        [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
    } else if n == 0.0 {
        QUAT_IDENTITY
    } else {
        [f64::NAN; 4]
    }
}

/// Conjugate `[−q, qs]`: the inverse rotation of a unit quaternion.
pub fn quat_conjugate(q: &Quat) -> Quat {
    [-q[0], -q[1], -q[2], q[3]]
}

/// The representative of `±q` with `qs ≥ 0` (both represent the same rotation).
pub fn quat_canonical(q: &Quat) -> Quat {
    if q[3] < 0.0 {
        [-q[0], -q[1], -q[2], -q[3]]
    } else {
        *q
    }
}

/// Hamilton product `p ⊗ q` (scalar last): vector part `ps q + qs p + p × q`,
/// scalar part `ps qs − p·q`. `R(p ⊗ q) = R(p) R(q)`: if `p` is the attitude of
/// frame B in A and `q` that of C in B, `p ⊗ q` is the attitude of C in A.
pub fn quat_mul(p: &Quat, q: &Quat) -> Quat {
    [
        p[3] * q[0] + q[3] * p[0] + p[1] * q[2] - p[2] * q[1],
        p[3] * q[1] + q[3] * p[1] + p[2] * q[0] - p[0] * q[2],
        p[3] * q[2] + q[3] * p[2] + p[0] * q[1] - p[1] * q[0],
        p[3] * q[3] - p[0] * q[0] - p[1] * q[1] - p[2] * q[2],
    ]
}

/// Thesis eq. 3.40: the 4×4 matrix of `q'` with `M(q') q = q ⊗ q'` (Hamilton),
/// i.e. the product that composes attitude matrices as `A(q'') = A(q') A(q)`.
pub fn quat_product_matrix(qp: &Quat) -> Mat4 {
    let [x, y, z, s] = *qp;
    [[s, z, -y, x], [-z, s, x, y], [y, -x, s, z], [-x, -y, -z, s]]
}

/// `R_{parent,child}` of a quaternion (thesis eq. 3.49). Written with
/// `2/|q|²` instead of `2`, which is identical for a unit quaternion and gives
/// the rotation of `q/|q|` otherwise (so slightly non-unit integrator states
/// still map to an orthogonal matrix). The zero quaternion gives NaN.
pub fn quat_to_dcm(q: &Quat) -> Mat3 {
    let [x, y, z, s] = *q;
    let k = 2.0 / (x * x + y * y + z * z + s * s);
    [
        [
            1.0 - k * (y * y + z * z),
            k * (x * y - z * s),
            k * (x * z + y * s),
        ],
        [
            k * (x * y + z * s),
            1.0 - k * (x * x + z * z),
            k * (y * z - x * s),
        ],
        [
            k * (x * z - y * s),
            k * (x * s + y * z),
            1.0 - k * (x * x + y * y),
        ],
    ]
}

/// Attitude matrix `A(q) = R_{child,parent}` (thesis eq. 3.36-3.37:
/// `A = (qs² − |q|²) I + 2 q qᵀ − 2 qs q̃`); the transpose of [`quat_to_dcm`].
pub fn attitude_matrix(q: &Quat) -> Mat3 {
    mat3_transpose(&quat_to_dcm(q))
}

/// Rotates a child-frame vector into the parent frame: `R(q) v`.
pub fn quat_rotate(q: &Quat, v: &Vec3) -> Vec3 {
    mat3_vec(&quat_to_dcm(q), v)
}

/// Quaternion of `R_{parent,child}` by Shepperd's largest-element method
/// (thesis eq. 3.48 and table 3.2, with the table's `qs` entries corrected to
/// differences, see the module note). The candidate with the largest
/// `4q_i² ∈ {1 + R11 + R22 + R33, 1 + R11 − R22 − R33, ...}` is taken from the
/// diagonal and the others from the off-diagonal sums/differences divided by it,
/// so no division by a small number occurs (accurate near 180°). The result is
/// normalised and has `qs ≥ 0`.
pub fn dcm_to_quat(r: &Mat3) -> Quat {
    let trace = r[0][0] + r[1][1] + r[2][2];
    let four_sq = [
        1.0 + r[0][0] - r[1][1] - r[2][2], // 4 qx²
        1.0 - r[0][0] + r[1][1] - r[2][2], // 4 qy²
        1.0 - r[0][0] - r[1][1] + r[2][2], // 4 qz²
        1.0 + trace,                       // 4 qs²
    ];
    let mut largest = 3;
    for i in 0..3 {
        if four_sq[i] > four_sq[largest] {
            largest = i;
        }
    }
    let qi = 0.5 * sqrt(four_sq[largest].max(0.0));
    let d = 4.0 * qi;
    let q = match largest {
        0 => [
            qi,
            (r[0][1] + r[1][0]) / d,
            (r[0][2] + r[2][0]) / d,
            (r[2][1] - r[1][2]) / d,
        ],
        1 => [
            (r[0][1] + r[1][0]) / d,
            qi,
            (r[1][2] + r[2][1]) / d,
            (r[0][2] - r[2][0]) / d,
        ],
        2 => [
            (r[0][2] + r[2][0]) / d,
            (r[1][2] + r[2][1]) / d,
            qi,
            (r[1][0] - r[0][1]) / d,
        ],
        _ => [
            (r[2][1] - r[1][2]) / d,
            (r[0][2] - r[2][0]) / d,
            (r[1][0] - r[0][1]) / d,
            qi,
        ],
    };
    quat_canonical(&quat_normalize(&q))
}

/// Quaternion of 3-2-1 Euler angles: `q = q_z(α) ⊗ q_y(β) ⊗ q_x(γ)` with
/// `q_axis(θ) = [axis sin(θ/2), cos(θ/2)]` (replaces the misprinted eq. 3.50).
pub fn euler321_to_quat(e: &Euler321) -> Quat {
    let (sa, ca) = (sin(0.5 * e.yaw), cos(0.5 * e.yaw));
    let (sb, cb) = (sin(0.5 * e.pitch), cos(0.5 * e.pitch));
    let (sg, cg) = (sin(0.5 * e.roll), cos(0.5 * e.roll));
    [
        ca * cb * sg - sa * sb * cg,
        ca * sb * cg + sa * cb * sg,
        sa * cb * cg - ca * sb * sg,
        ca * cb * cg + sa * sb * sg,
    ]
}

/// 3-2-1 Euler angles of a quaternion (thesis eq. 3.51, corrected to match
/// eq. 3.49; see the module note), through [`dcm_to_euler321`].
pub fn quat_to_euler321(q: &Quat) -> Euler321 {
    dcm_to_euler321(&quat_to_dcm(q))
}

// ---------------------------------------------------------------------------
// Axis-angle and rotation vector (thesis eq. 3.32-3.34)
// ---------------------------------------------------------------------------

/// Quaternion of an axis-angle rotation (thesis eq. 3.34:
/// `q = ê sin(Φ/2)`, `qs = cos(Φ/2)`). The axis is normalised first; a zero
/// axis gives the identity.
pub fn axis_angle_to_quat(aa: &AxisAngle) -> Quat {
    let n = norm3(&aa.axis);
    if n == 0.0 {
        return QUAT_IDENTITY;
    }
    let s = sin(0.5 * aa.angle) / n;
    [
        aa.axis[0] * s,
        aa.axis[1] * s,
        aa.axis[2] * s,
        cos(0.5 * aa.angle),
    ]
}

/// Axis and angle of a quaternion, angle in `[0, π]` (the `qs ≥ 0`
/// representative); `Φ = 2 atan2(|q|, qs)` is accurate at every angle. For the
/// identity the axis is undefined and `[1, 0, 0]` is returned.
pub fn quat_to_axis_angle(q: &Quat) -> AxisAngle {
    let q = quat_canonical(&quat_normalize(q));
    let v = [q[0], q[1], q[2]];
    let sin_half = norm3(&v);
    if sin_half == 0.0 {
        return AxisAngle {
            axis: [1.0, 0.0, 0.0],
            angle: 0.0,
        };
    }
    AxisAngle {
        axis: [v[0] / sin_half, v[1] / sin_half, v[2] / sin_half],
        angle: 2.0 * atan2(sin_half, q[3]),
    }
}

/// `R_{parent,child}` of an axis-angle rotation (Rodrigues):
/// `cos Φ I + (1 − cos Φ) ê êᵀ + sin Φ ẽ`, the transpose of thesis eq. 3.32-3.33.
pub fn axis_angle_to_dcm(aa: &AxisAngle) -> Mat3 {
    let n = norm3(&aa.axis);
    if n == 0.0 {
        return IDENTITY3;
    }
    let e = [aa.axis[0] / n, aa.axis[1] / n, aa.axis[2] / n];
    let (s, c) = (sin(aa.angle), cos(aa.angle));
    let mut r = [[0.0; 3]; 3];
    let e_tilde = skew(&e);
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (1.0 - c) * e[i] * e[j] + s * e_tilde[i][j] + if i == j { c } else { 0.0 };
        }
    }
    r
}

/// Axis and angle of `R_{parent,child}` (through [`dcm_to_quat`], so it is
/// accurate near 0° and 180°).
pub fn dcm_to_axis_angle(r: &Mat3) -> AxisAngle {
    quat_to_axis_angle(&dcm_to_quat(r))
}

/// `sin(Φ/2)/Φ`, accurate for small Φ.
fn half_sinc(phi: f64) -> f64 {
    if phi.abs() < 1e-4 {
        0.5 - phi * phi / 48.0
    } else {
        sin(0.5 * phi) / phi
    }
}

/// Quaternion of a rotation vector `φ = Φ ê` (exponential map); exact for
/// every `|φ|` including 0.
pub fn rotation_vector_to_quat(phi: &Vec3) -> Quat {
    let angle = norm3(phi);
    let k = half_sinc(angle);
    [phi[0] * k, phi[1] * k, phi[2] * k, cos(0.5 * angle)]
}

/// Rotation vector `Φ ê` of a quaternion, with `Φ ∈ [0, π]` (logarithm map).
pub fn quat_to_rotation_vector(q: &Quat) -> Vec3 {
    let q = quat_canonical(&quat_normalize(q));
    let sin_half = norm3(&[q[0], q[1], q[2]]);
    let angle = 2.0 * atan2(sin_half, q[3]);
    let k = 1.0 / half_sinc(angle); // Φ / sin(Φ/2)
    [q[0] * k, q[1] * k, q[2] * k]
}

/// Angle (radians, in `[0, π]`) of the rotation taking `a` to `b`.
pub fn quat_angle_between(a: &Quat, b: &Quat) -> f64 {
    let d = quat_mul(&quat_conjugate(&quat_normalize(a)), &quat_normalize(b));
    2.0 * atan2(norm3(&[d[0], d[1], d[2]]), d[3].abs())
}

// ---------------------------------------------------------------------------
// Kinematics (thesis eq. 3.41-3.43)
// ---------------------------------------------------------------------------

/// `Ω(ω)` of thesis eq. 3.43, `ω` in the child frame: `Ω(ω) q = q ⊗ [ω, 0]`.
pub fn omega_matrix(w: &Vec3) -> Mat4 {
    let [w1, w2, w3] = *w;
    [
        [0.0, w3, -w2, w1],
        [-w3, 0.0, w1, w2],
        [w2, -w1, 0.0, w3],
        [-w1, -w2, -w3, 0.0],
    ]
}

/// Quaternion kinematics, thesis eq. 3.42: `dq/dt = 1/2 Ω(ω) q`, `ω` the
/// angular velocity of the child relative to the parent in child coordinates.
pub fn quat_derivative(q: &Quat, w: &Vec3) -> Quat {
    let [w1, w2, w3] = *w;
    let [x, y, z, s] = *q;
    [
        0.5 * (w3 * y - w2 * z + w1 * s),
        0.5 * (-w3 * x + w1 * z + w2 * s),
        0.5 * (w2 * x - w1 * y + w3 * s),
        0.5 * (-w1 * x - w2 * y - w3 * z),
    ]
}

/// Exact propagation over `dt` at a constant body rate `ω` (thesis eq. 3.41
/// with its last row corrected, see the module note):
/// `q(t+Δt) = (cos(ΔΦ/2) I + sin(ΔΦ/2) Ω(ê)) q(t)`, `ΔΦ = |ω| Δt`, `ê = ω/|ω|`.
pub fn quat_integrate_constant_rate(q: &Quat, w: &Vec3, dt: f64) -> Quat {
    let dq = rotation_vector_to_quat(&[w[0] * dt, w[1] * dt, w[2] * dt]);
    quat_mul(q, &dq)
}

#[cfg(feature = "nalgebra")]
mod nalgebra_conversions {
    //! Conversions to and from `nalgebra` (feature `nalgebra`). nalgebra stores
    //! quaternion coordinates as `[i, j, k, w]`, i.e. scalar last like ours, and
    //! its `UnitQuaternion` is Hamilton with `to_rotation_matrix()` = our
    //! [`quat_to_dcm`](super::quat_to_dcm).
    use super::{Mat3, Quat, Vec3};
    use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

    /// Our quaternion as nalgebra's (normalised).
    pub fn quat_to_nalgebra(q: &Quat) -> UnitQuaternion<f64> {
        UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]))
    }

    /// nalgebra's unit quaternion as ours.
    pub fn quat_from_nalgebra(q: &UnitQuaternion<f64>) -> Quat {
        let c = q.coords;
        [c[0], c[1], c[2], c[3]]
    }

    /// A rotation matrix as nalgebra's `Rotation3` (not re-orthogonalised).
    pub fn dcm_to_nalgebra(r: &Mat3) -> Rotation3<f64> {
        Rotation3::from_matrix_unchecked(Matrix3::from_fn(|i, j| r[i][j]))
    }

    /// nalgebra's `Rotation3` as a row-major matrix.
    pub fn dcm_from_nalgebra(r: &Rotation3<f64>) -> Mat3 {
        let m = r.matrix();
        core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
    }

    /// A vector as nalgebra's `Vector3`.
    pub fn vec3_to_nalgebra(v: &Vec3) -> Vector3<f64> {
        Vector3::new(v[0], v[1], v[2])
    }

    /// nalgebra's `Vector3` as an array.
    pub fn vec3_from_nalgebra(v: &Vector3<f64>) -> Vec3 {
        [v[0], v[1], v[2]]
    }
}

#[cfg(feature = "nalgebra")]
pub use nalgebra_conversions::*;
