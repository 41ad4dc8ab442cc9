//! Why an evaluation is not finite: `eomgen eval` and `eomgen simulate` name
//! the cause (a singular mass matrix and its body, velocities or inputs too
//! large to square) instead of printing NaN as a result.

use crate::interp::Evaluation;
use crate::model::{Model, symmetric_eigenvalues};
use crate::text::number;

/// The problem with `e` (evaluated at `q`, `v`, `u` of `model`), or `None`
/// when every quantity is finite.
pub fn problem(model: &Model, e: &Evaluation, q: &[f64], v: &[f64], u: &[f64]) -> Option<String> {
    let bad = non_finite_quantities(e);
    if bad.is_empty() {
        return None;
    }
    let what = format!("{} not finite", bad.join(", ") + if bad.len() == 1 { " is" } else { " are" });
    let flat_m: Vec<f64> = e.mass_matrix.iter().flatten().copied().collect();
    let cause = if !all_finite(&flat_m) {
        format!("the mass matrix overflows at these positions ({})", largest(&model.q_names(), q))
    } else if let Some(k) = singular_pivot(&e.mass_matrix) {
        format!("the mass matrix is singular: {}", singular_coordinate(model, k))
    } else if !all_finite(&e.bias) || !(e.kinetic_energy.is_finite()) {
        format!("the velocity terms overflow ({})", largest(&model.v_names(), v))
    } else if !all_finite(&e.generalized_forces) {
        format!("the generalized forces overflow (inputs: {}; positions: {})", largest(&model.u_names(), u), largest(&model.q_names(), q))
    } else {
        format!("the values overflow f64 (positions: {}; velocities: {})", largest(&model.q_names(), q), largest(&model.v_names(), v))
    };
    Some(format!("{what}: {cause}"))
}

fn all_finite(x: &[f64]) -> bool {
    x.iter().all(|x| x.is_finite())
}

/// Names of the quantities of `e` with a NaN or infinite entry.
fn non_finite_quantities(e: &Evaluation) -> Vec<&'static str> {
    let flat_m: Vec<f64> = e.mass_matrix.iter().flatten().copied().collect();
    let flat_r: Vec<f64> = e.joint_reactions.iter().flatten().copied().collect();
    let parts: [(&'static str, &[f64]); 11] = [
        ("the mass matrix M", &flat_m),
        ("the bias h", &e.bias),
        ("the generalized forces Q", &e.generalized_forces),
        ("vdot", &e.vdot),
        ("qdot", &e.qdot),
        ("the kinetic energy", std::slice::from_ref(&e.kinetic_energy)),
        ("the potential energy", std::slice::from_ref(&e.potential_energy)),
        ("the linear momentum", &e.linear_momentum),
        ("the angular momentum", &e.angular_momentum),
        ("the centre of mass", &e.com),
        ("the joint reactions", &flat_r),
    ];
    parts.iter().filter(|(_, x)| !all_finite(x)).map(|(n, _)| *n).collect()
}

/// `name = value` of the entry of largest magnitude.
fn largest(names: &[String], x: &[f64]) -> String {
    let at = (0..x.len()).max_by(|&a, &b| x[a].abs().total_cmp(&x[b].abs()));
    match at {
        Some(i) => format!("largest {} = {}", names.get(i).map_or("?", |s| s.as_str()), number(x[i])),
        None => "none".to_string(),
    }
}

/// The first coordinate at which the `L D Lᵀ` factorisation of `m` finds no
/// pivot: `d_k` not above `1e-14` of its own diagonal entry `m_kk` (so a
/// well-conditioned matrix of widely different scales is regular).
fn singular_pivot(m: &[Vec<f64>]) -> Option<usize> {
    let n = m.len();
    let mut l = vec![vec![0.0; n]; n];
    let mut d = vec![0.0; n];
    for k in 0..n {
        d[k] = m[k][k] - (0..k).map(|j| l[k][j] * l[k][j] * d[j]).sum::<f64>();
        let pivot_lost = d[k].partial_cmp(&(1e-14 * m[k][k].abs())) != Some(std::cmp::Ordering::Greater);
        if pivot_lost {
            return Some(k);
        }
        for i in k + 1..n {
            l[i][k] = (m[i][k] - (0..k).map(|j| l[i][j] * l[k][j] * d[j]).sum::<f64>()) / d[k];
        }
    }
    None
}

/// "coordinate `link2.rate` of joint `link2` moves body `link2` (mass .., principal moments ..)".
fn singular_coordinate(model: &Model, k: usize) -> String {
    let v_names = model.v_names();
    let name = v_names.get(k).map_or("?", |s| s.as_str());
    let joint = model.joints.iter().zip(model.joint_slots()).find(|(j, s)| (s.v..s.v + j.kind.nv()).contains(&k));
    match joint {
        Some((j, _)) => {
            let b = &model.bodies[j.child];
            let e = symmetric_eigenvalues(b.inertia.matrix());
            format!(
                "no inertia along `{name}`: joint `{}` moves body `{}`, which has mass {} kg and principal moments [{}, {}, {}] kg m²",
                j.name,
                b.name,
                number(b.mass),
                number(e[0]),
                number(e[1]),
                number(e[2])
            )
        }
        None => format!("no inertia along `{name}`"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pivots_of_regular_and_singular_matrices() {
        assert_eq!(singular_pivot(&[vec![2.0, 1.0], vec![1.0, 2.0]]), None);
        assert_eq!(singular_pivot(&[vec![1.0, 1.0], vec![1.0, 1.0]]), Some(1));
        assert_eq!(singular_pivot(&[vec![0.0, 0.0], vec![0.0, 1.0]]), Some(0));
        assert_eq!(singular_pivot(&[vec![f64::NAN]]), Some(0));
        assert_eq!(singular_pivot(&[vec![1e100, 0.0], vec![0.0, 1e-100]]), None);
    }

    #[test]
    fn a_singular_mass_matrix_names_its_body() {
        use crate::model::{BodySpec, JointSpec, Model};
        let model = Model::builder()
            .name("two_links")
            .body(BodySpec::new("link1", 2.0).inertia_principal([1.0, 1.0, 1.0]))
            .body(BodySpec::new("link2", 1.0).inertia_principal([0.5, 0.5, 0.5]))
            .joint(JointSpec::revolute("shoulder", "world", "link1", [0.0, 0.0, 1.0]))
            .joint(JointSpec::revolute("elbow", "link1", "link2", [0.0, 0.0, 1.0]))
            .build()
            .unwrap();
        let e = Evaluation {
            mass_matrix: vec![vec![1.0, 1.0], vec![1.0, 1.0]],
            bias: vec![0.0; 2],
            generalized_forces: vec![0.0; 2],
            vdot: vec![f64::NAN; 2],
            qdot: vec![0.0; 2],
            kinetic_energy: 0.0,
            potential_energy: 0.0,
            linear_momentum: [0.0; 3],
            angular_momentum: [0.0; 3],
            com: [0.0; 3],
            joint_reactions: vec![[0.0; 6]; 2],
        };
        let p = problem(&model, &e, &[0.0; 2], &[0.0; 2], &[0.0; 2]).expect("vdot is NaN");
        assert_eq!(
            p,
            "vdot is not finite: the mass matrix is singular: no inertia along `elbow.rate`: joint `elbow` moves body `link2`, which has mass 1 kg and principal moments [0.5, 0.5, 0.5] kg m²"
        );
        let fine = Evaluation { vdot: vec![0.0; 2], ..e };
        assert_eq!(problem(&model, &fine, &[0.0; 2], &[0.0; 2], &[0.0; 2]), None);
    }
}
