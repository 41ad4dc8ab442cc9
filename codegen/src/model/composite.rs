//! Composite mass properties: a body plus everything fixed to it, combined
//! exactly (parallel-axis theorem), and the rule that each moving joint
//! carries a composite with positive inertia along its motion
//! (docs/model-format.md, "Mass properties of lumped bodies").
//!
//! Used by validation (the rule), by `eomgen import` (lumping the links on
//! fixed joints into their moving parent) and by drawings (the
//! inertia-equivalent box of a body).

use super::diagnostics::{ErrorKind, ModelError};
use super::pose::{mat_mul, mat_vec, quat_to_matrix, sub};
use super::spec::ModelSpec;
use super::types::*;
use super::validate::symmetric_eigenvalues;

/// Mass, centre of mass and inertia about the CoM, all in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// kg.
    pub mass: f64,
    /// Centre of mass (m).
    pub com: [f64; 3],
    /// About `com`, in the frame's axes.
    pub inertia: [[f64; 3]; 3],
}

/// Relative tolerance of "positive": an eigenvalue or a moment below this
/// fraction of the composite's largest moment counts as zero.
const POSITIVE: f64 = 1e-12;

/// `m (|d|^2 1 - d d^T)`: the inertia about a point of a mass `m` at offset `d` from it.
fn point_inertia(m: f64, d: [f64; 3]) -> [[f64; 3]; 3] {
    let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| m * (if i == j { dd } else { 0.0 } - d[i] * d[j])))
}

fn mat_add(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[i][j] + b[i][j]))
}

fn transpose(a: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[j][i]))
}

impl MassProperties {
    /// No mass at all.
    pub const ZERO: MassProperties = MassProperties { mass: 0.0, com: [0.0; 3], inertia: [[0.0; 3]; 3] };

    /// A body's own mass properties in its mechanical frame.
    pub fn of_body(body: &Body) -> MassProperties {
        MassProperties { mass: body.mass, com: body.com, inertia: body.inertia.matrix() }
    }

    /// The same mass seen from frame A, given `R_{A,F}` and F's origin in A.
    pub fn transformed(&self, rotation: &[[f64; 3]; 3], origin: [f64; 3]) -> MassProperties {
        let com = mat_vec(rotation, self.com);
        let inertia = mat_mul(&mat_mul(rotation, &self.inertia), &transpose(rotation));
        let sym = [0, 1, 2].map(|i| [0, 1, 2].map(|j| 0.5 * (inertia[i][j] + inertia[j][i])));
        MassProperties { mass: self.mass, com: [0, 1, 2].map(|k| com[k] + origin[k]), inertia: sym }
    }

    /// Both masses together (same frame): the CoM is the mass-weighted mean and
    /// the inertia about it `I1 + I2 + (m1 m2 / m) (|r|^2 1 - r r^T)`, `r = c2 - c1`
    /// (the parallel-axis theorem applied to both parts).
    pub fn combined(&self, other: &MassProperties) -> MassProperties {
        let m = self.mass + other.mass;
        if m <= 0.0 {
            return MassProperties { mass: 0.0, com: self.com, inertia: mat_add(&self.inertia, &other.inertia) };
        }
        let r = sub(other.com, self.com);
        let com = [0, 1, 2].map(|k| self.com[k] + other.mass / m * r[k]);
        let cross = point_inertia(self.mass * other.mass / m, r);
        MassProperties { mass: m, com, inertia: mat_add(&mat_add(&self.inertia, &other.inertia), &cross) }
    }

    /// The inertia about `point` (same frame).
    pub fn inertia_about(&self, point: [f64; 3]) -> [[f64; 3]; 3] {
        mat_add(&self.inertia, &point_inertia(self.mass, sub(self.com, point)))
    }

    /// The inertia tensor as a model [`Inertia`].
    pub fn as_inertia(&self) -> Inertia {
        let i = &self.inertia;
        Inertia::full(i[0][0], i[1][1], i[2][2], i[0][1], i[0][2], i[1][2])
    }
}

/// Principal moments (ascending) and the quaternion `[qx, qy, qz, qs]` of the
/// principal axes (the columns of a proper rotation R with `I = R diag R^T`):
/// cyclic Jacobi rotations accumulated into R (Golub & Van Loan §8.5).
pub fn principal_axes(inertia: [[f64; 3]; 3]) -> ([f64; 3], [f64; 4]) {
    let mut a = inertia;
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..64 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        let diag = a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2);
        if off == 0.0 || off <= 1e-30 * diag {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = if theta == 0.0 { 1.0 } else { theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt()) };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // J = rotation in the (p, q) plane; A <- J^T A J, V <- V J.
            let mut j = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
            j[p][p] = c;
            j[q][q] = c;
            j[p][q] = s;
            j[q][p] = -s;
            a = mat_mul(&mat_mul(&transpose(&j), &a), &j);
            v = mat_mul(&v, &j);
        }
    }
    let mut order = [0, 1, 2];
    order.sort_by(|&x, &y| a[x][x].total_cmp(&a[y][y]));
    let moments = order.map(|k| a[k][k]);
    let mut r = [0, 1, 2].map(|i| order.map(|k| v[i][k]));
    let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    if det < 0.0 {
        for row in &mut r {
            row[2] = -row[2];
        }
    }
    (moments, eomgen_runtime::rotation::dcm_to_quat(&r))
}

/// Mechanical frame of the child of fixed joint `j` in its parent's frame:
/// `R_{P,C} = R(orientation)`, origin `parent_point - R child_point` (F_JO = F_JI).
pub fn fixed_child_frame(joint: &Joint) -> ([[f64; 3]; 3], [f64; 3]) {
    let r = quat_to_matrix(joint.orientation);
    (r, sub(joint.parent_point, mat_vec(&r, joint.child_point)))
}

/// For every body: its composite (itself plus every body reached from it over
/// fixed joints only) in its own mechanical frame, and the names of the bodies
/// lumped into it. Assumes a valid tree (joints list parents first).
pub fn composites(model: &Model) -> Vec<(MassProperties, Vec<usize>)> {
    let mut out: Vec<(MassProperties, Vec<usize>)> =
        model.bodies.iter().enumerate().map(|(b, body)| (MassProperties::of_body(body), vec![b])).collect();
    // Children after parents: fold each fixed child into its parent, last joint first.
    for joint in model.joints.iter().rev() {
        let (JointKind::Fixed, Parent::Body(p)) = (joint.kind, joint.parent) else { continue };
        let (r, origin) = fixed_child_frame(joint);
        let (child, members) = out[joint.child].clone();
        let moved = child.transformed(&r, origin);
        out[p].0 = out[p].0.combined(&moved);
        out[p].1.extend(members);
    }
    out
}

/// The rule for each moving joint: the composite it carries has positive
/// inertia along every direction the joint moves it (mass for translation,
/// the inertia about the joint point for rotation). `None` when it does.
fn singular_composite(joint: &Joint, c: &MassProperties) -> Option<String> {
    let positive_definite = |m: [[f64; 3]; 3]| {
        let e = symmetric_eigenvalues(m);
        e[2] > 0.0 && e[0] > POSITIVE * e[2]
    };
    let eigen_text = |m: [[f64; 3]; 3]| {
        let e = symmetric_eigenvalues(m);
        format!("[{:e}, {:e}, {:e}]", e[0], e[1], e[2])
    };
    let about_joint = c.inertia_about(joint.child_point);
    match joint.kind {
        JointKind::Fixed => None,
        JointKind::Free if c.mass <= 0.0 => Some("has no mass".into()),
        JointKind::Prismatic if c.mass <= 0.0 => Some("has no mass along the axis".into()),
        JointKind::Prismatic => None,
        JointKind::Free if !positive_definite(c.inertia) => {
            Some(format!("has an inertia about its CoM that is not positive definite (eigenvalues {})", eigen_text(c.inertia)))
        }
        // The mass matrix of a free joint is taken about the joint point; its
        // factorisation recovers the CoM inertia as `I_joint - m r r^T`, which
        // rounding loses when the CoM inertia is below f64 precision of it.
        JointKind::Free => {
            let (own, joint_scale) = (symmetric_eigenvalues(c.inertia)[0], symmetric_eigenvalues(about_joint)[2]);
            (own <= POSITIVE * joint_scale).then(|| {
                format!(
                    "has an inertia about its CoM (smallest moment {own:e} kg m^2) that rounding loses next to its inertia \
                     about the joint point ({joint_scale:e} kg m^2): the mass matrix is singular in f64; put `child_point` nearer the CoM"
                )
            })
        }
        JointKind::Spherical => (!positive_definite(about_joint)).then(|| {
            format!("has an inertia about the joint point that is not positive definite (eigenvalues {})", eigen_text(about_joint))
        }),
        JointKind::Revolute => {
            let a = joint.axis;
            let i_a = mat_vec(&about_joint, a);
            let moment = a[0] * i_a[0] + a[1] * i_a[1] + a[2] * i_a[2];
            let scale = symmetric_eigenvalues(about_joint)[2];
            (!(moment > 0.0 && moment > POSITIVE * scale)).then(|| format!("has no inertia about the joint axis (a^T I a = {moment:e} kg m^2)"))
        }
    }
}

/// A single body's inertia may be positive semi-definite (a point mass, a thin
/// rod) or zero; a negative principal moment (beyond rounding) is impossible.
/// `eigenvalues` ascending; `shown` is how the message prints them.
pub(crate) fn negative_moment(eigenvalues: &[f64; 3], shown: &str, label: &str) -> Option<ModelError> {
    let scale = eigenvalues.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    (eigenvalues[0] < -POSITIVE * scale).then(|| {
        ModelError::new(ErrorKind::Inertia, format!("{label}: inertia has a negative principal moment ({shown})"))
        .hint(
            "principal moments about the CoM are >= 0 (kg m^2); a single body may have a zero moment \
             (a point mass, a thin rod) as long as the composite a moving joint carries has none",
        )
    })
}

/// A moving joint whose child, and everything fixed to it, has no mass at all:
/// reported at the child's `mass`.
fn massless_moving(model: &Model, spec: &ModelSpec, joint: &Joint, with_fixed: bool) -> ModelError {
    let b = joint.child;
    let name = &model.bodies[b].name;
    let fixed = if with_fixed { " and the bodies fixed to it have" } else { " has" };
    let mut e = ModelError::new(
        ErrorKind::Mass,
        format!("body `{name}`{fixed} mass 0, but {} joint `{}` moves it", joint.kind.as_str(), joint.name),
    )
    .key(format!("bodies[{b}].mass"))
    .hint("only a body on a fixed joint may be massless (a frame): give it a positive mass (kg), or make its joint fixed");
    if let Some(s) = spec.bodies.get(b) {
        e = e.span(&s.mass.span());
    }
    e
}

/// The composite rule of every moving joint, and a model with some mass.
/// Messages name the joint and the bodies of its composite.
pub(crate) fn check_composites(model: &Model, spec: &ModelSpec) -> Vec<ModelError> {
    let mut errors = Vec::new();
    let all = composites(model);
    for (i, joint) in model.joints.iter().enumerate() {
        let (c, members) = &all[joint.child];
        if joint.kind != JointKind::Fixed && c.mass <= 0.0 && c.inertia.iter().flatten().all(|&x| x == 0.0) {
            errors.push(massless_moving(model, spec, joint, members.len() > 1));
            continue;
        }
        let Some(why) = singular_composite(joint, c) else { continue };
        let names: Vec<&str> = members.iter().map(|&b| model.bodies[b].name.as_str()).collect();
        let what = if names.len() == 1 {
            format!("body `{}`", names[0])
        } else {
            format!("body `{}` with the bodies fixed to it ({})", names[0], names[1..].join(", "))
        };
        let mut e = ModelError::new(
            ErrorKind::Inertia,
            format!("{} joint `{}` moves {what}, which {why}", joint.kind.as_str(), joint.name),
        )
        .key(format!("joints[{i}]"))
        .hint(
            "the body a moving joint carries (plus everything fixed to it) needs mass and inertia along the joint's motion; \
             only bodies on fixed joints may be massless or have a zero inertia",
        );
        if let Some(s) = spec.joints.get(i) {
            e = e.span(&s.span);
        }
        errors.push(e);
    }
    if !model.bodies.is_empty() && model.bodies.iter().map(|b| b.mass).sum::<f64>() <= 0.0 {
        errors.push(
            ModelError::new(ErrorKind::Mass, "the model has no mass: every body has mass 0")
                .key("bodies")
                .hint("give at least the bodies that joints move a positive mass (kg)"),
        );
    }
    errors
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combining_two_point_masses_is_the_parallel_axis_theorem() {
        let a = MassProperties { mass: 1.0, com: [0.0, 0.0, 0.0], inertia: [[0.0; 3]; 3] };
        let b = MassProperties { mass: 3.0, com: [2.0, 0.0, 0.0], inertia: [[0.0; 3]; 3] };
        let c = a.combined(&b);
        assert_eq!(c.mass, 4.0);
        assert_eq!(c.com, [1.5, 0.0, 0.0]);
        // about x = 1.5: 1 * 1.5^2 + 3 * 0.5^2 = 3 about y and z, 0 about x
        assert!((c.inertia[1][1] - 3.0).abs() < 1e-15 && (c.inertia[2][2] - 3.0).abs() < 1e-15);
        assert_eq!(c.inertia[0][0], 0.0);
        // massless parts add nothing
        assert_eq!(c.combined(&MassProperties::ZERO), c);
    }

    #[test]
    fn transformed_moves_the_com_and_rotates_the_tensor() {
        let m = MassProperties { mass: 2.0, com: [1.0, 0.0, 0.0], inertia: [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]] };
        // 90 degrees about z
        let r = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        let t = m.transformed(&r, [0.0, 0.0, 5.0]);
        assert_eq!(t.com, [0.0, 1.0, 5.0]);
        assert_eq!(t.inertia, [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]]);
    }

    #[test]
    fn principal_axes_diagonalise() {
        let i = [[2.0, 0.3, -0.1], [0.3, 1.5, 0.2], [-0.1, 0.2, 1.0]];
        let (moments, q) = principal_axes(i);
        let r = quat_to_matrix(q);
        let d = mat_mul(&mat_mul(&transpose(&r), &i), &r);
        for a in 0..3 {
            for b in 0..3 {
                let expect = if a == b { moments[a] } else { 0.0 };
                assert!((d[a][b] - expect).abs() < 1e-12, "{d:?} {moments:?}");
            }
        }
        assert!(moments[0] <= moments[1] && moments[1] <= moments[2]);
    }

    /// A model file: `base` (free or fixed to world) carrying `arm` on a
    /// revolute joint about z at the origin, and `tip` fixed to `arm`.
    fn model(base_joint: &str, arm: &str, tip: &str) -> Result<Model, String> {
        let src = format!(
            "name = \"t\"\n[[bodies]]\nname = \"base\"\nmass = 1.0\ninertia = [1.0, 1.0, 1.0]\n\
             [[bodies]]\nname = \"arm\"\n{arm}\n[[bodies]]\nname = \"tip\"\n{tip}\n\
             [[joints]]\nname = \"root\"\nkind = \"{base_joint}\"\nparent = \"world\"\nchild = \"base\"\n\
             [[joints]]\nname = \"hinge\"\nkind = \"revolute\"\nparent = \"base\"\nchild = \"arm\"\naxis = [0.0, 0.0, 1.0]\n\
             [[joints]]\nname = \"weld\"\nkind = \"fixed\"\nparent = \"arm\"\nchild = \"tip\"\nparent_point = [0.5, 0.0, 0.0]\n"
        );
        crate::model::parse_str(&src, "t.toml").map_err(|e| e.to_string())
    }

    const MASSLESS: &str = "mass = 0.0\ninertia = [0.0, 0.0, 0.0]";
    const POINT: &str = "mass = 2.0\ninertia = [0.0, 0.0, 0.0]";

    #[test]
    fn the_composite_a_moving_joint_carries_must_move_mass() {
        // a massless arm carrying a point mass off the axis: fine
        assert!(model("fixed", MASSLESS, POINT).is_ok());
        // a point mass on the axis itself has no moment about it
        let e = model("fixed", POINT, MASSLESS).unwrap_err();
        assert!(e.contains("revolute joint `hinge` moves body `arm` with the bodies fixed to it (tip), which has no inertia about the joint axis"), "{e}");
        // a thin rod along the axis: none either; across it: fine
        assert!(model("fixed", "mass = 1.0\ninertia = [1.0, 1.0, 0.0]", MASSLESS).unwrap_err().contains("`hinge`"));
        assert!(model("fixed", "mass = 1.0\ninertia = [0.0, 1.0, 1.0]", MASSLESS).is_ok());
        // a free body needs mass and a positive-definite inertia about its CoM
        assert!(model("free", MASSLESS, POINT).is_ok());
        let e = model("free", MASSLESS, POINT).map(|_| ()).and_then(|_| {
            let src = "name = \"t\"\n[[bodies]]\nname = \"p\"\nmass = 1.0\ninertia = [0.0, 0.0, 0.0]\n\
                       [[joints]]\nname = \"f\"\nkind = \"free\"\nparent = \"world\"\nchild = \"p\"\n";
            crate::model::parse_str(src, "t.toml").map(|_| ()).map_err(|e| e.to_string())
        });
        assert!(e.unwrap_err().contains("free joint `f` moves body `p`, which has an inertia about its CoM that is not positive definite"));
        // ... and one that f64 keeps next to its inertia about the joint point
        let far = |x: &str| {
            let src = format!(
                "name = \"t\"\n[[bodies]]\nname = \"p\"\nmass = 1.0\ninertia = [1e-3, 1e-3, 1e-3]\n\
                 [[joints]]\nname = \"f\"\nkind = \"free\"\nparent = \"world\"\nchild = \"p\"\nchild_point = [{x}, 0.0, 0.0]\n"
            );
            crate::model::parse_str(&src, "t.toml").map(|_| ()).map_err(|e| e.to_string())
        };
        assert!(far("1e3").is_ok());
        let e = far("1e8").unwrap_err();
        assert!(e.contains("free joint `f` moves body `p`, which has an inertia about its CoM (smallest moment 1e-3 kg m^2) that rounding loses"), "{e}");
        // a negative moment is never a body
        let e = model("fixed", "mass = 1.0\ninertia = [1.0, 1.0, -0.5]", POINT).unwrap_err();
        assert!(e.contains("negative principal moment"), "{e}");
        // negative mass stays an error; mass 0 everywhere is no model
        assert!(model("fixed", "mass = -1.0\ninertia = [1.0, 1.0, 1.0]", POINT).unwrap_err().contains(">= 0"));
    }
}

