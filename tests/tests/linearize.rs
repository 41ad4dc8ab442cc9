//! The symbolic linearization against central finite differences of the
//! independent numeric forward dynamics, in the documented tangent form.

use eomgen::derive::derive;
use eomgen::derive::linearize::{Jacobians, tangent_form};
use eomgen::model::{JointKind, Model};
use eomgen::symbolic::{Env, Tape};
use eomgen_tests::dynamics::forward_dynamics;
use eomgen_tests::joints::layout;
use eomgen_tests::random::{random_inputs, random_model, random_state, rng};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// The quaternion slots of `model` as (q offset, v offset of omega), from the
/// reference's own coordinate layout (not eomgen's `joint_slots`).
fn quaternion_slots(model: &Model) -> Vec<(usize, usize)> {
    let l = layout(model);
    let mut slots = Vec::new();
    for (j, joint) in model.joints.iter().enumerate() {
        match joint.kind {
            JointKind::Spherical => slots.push((l.q_offset[j], l.v_offset[j])),
            JointKind::Free => slots.push((l.q_offset[j] + 3, l.v_offset[j] + 3)),
            _ => {}
        }
    }
    slots
}

/// The chart of the documented tangent form, written independently of
/// eomgen's `retract`: plain coordinates move by `dq~`, a quaternion (stored
/// `[x, y, z, w]`) becomes `q0 * exp(dtheta / 2)` (body-frame rotation
/// vector `dtheta`), by nalgebra's `UnitQuaternion::from_scaled_axis`.
fn retract(model: &Model, q: &[f64], dq: &[f64]) -> Vec<f64> {
    let l = layout(model);
    let mut out = q.to_vec();
    let quats = quaternion_slots(model);
    for (j, joint) in model.joints.iter().enumerate() {
        let (q0, v0) = (l.q_offset[j], l.v_offset[j]);
        match joint.kind {
            JointKind::Revolute | JointKind::Prismatic => out[q0] += dq[v0],
            JointKind::Free => (0..3).for_each(|k| out[q0 + k] += dq[v0 + k]),
            JointKind::Spherical | JointKind::Fixed => {}
        }
    }
    for (qa, va) in quats {
        let p = UnitQuaternion::from_quaternion(Quaternion::new(q[qa + 3], q[qa], q[qa + 1], q[qa + 2]));
        let d = UnitQuaternion::from_scaled_axis(Vector3::new(dq[va], dq[va + 1], dq[va + 2]));
        let r = (p * d).into_inner();
        out[qa..qa + 4].copy_from_slice(&[r.i, r.j, r.k, r.w]);
    }
    out
}

/// `d dq~/dt` for the tangent chart at `dq~ = 0`, to first order in the
/// perturbation: `v` for plain coordinates, `omega + 1/2 dtheta x omega` for
/// quaternion errors (the second-order term cancels in central differences).
fn tangent_rate(model: &Model, dq: &[f64], v: &[f64]) -> Vec<f64> {
    let mut out = v.to_vec();
    for (_, at) in quaternion_slots(model) {
        let (t, w) = ([dq[at], dq[at + 1], dq[at + 2]], [v[at], v[at + 1], v[at + 2]]);
        let c = [t[1] * w[2] - t[2] * w[1], t[2] * w[0] - t[0] * w[2], t[0] * w[1] - t[1] * w[0]];
        for k in 0..3 {
            out[at + k] += 0.5 * c[k];
        }
    }
    out
}

#[test]
fn linearization_matches_finite_differences() {
    for seed in 0..25 {
        let model = random_model(seed);
        let (nq, nv, nu) = (model.nq(), model.nv(), model.nu());
        let mut d = derive(&model);
        let fd = d.forward_dynamics.clone();
        let jac = Jacobians::new(&mut d.ctx, &fd, nq, nv, nu);
        let tape = Tape::new(&d.ctx, &jac.flat());
        let mut r = rng(seed + 1000);
        for _ in 0..5 {
            let (q, v) = random_state(&model, &mut r);
            let u = random_inputs(&model, &mut r);
            let (q, v, u) = (q.as_slice().to_vec(), v.as_slice().to_vec(), u.as_slice().to_vec());
            let values = tape.eval(&Env { q: &q, v: &v, u: &u, ..Default::default() });
            let lin = tangent_form(&model, &q, &v, &values);
            let f = |x: &[f64], u: &[f64]| -> Vec<f64> {
                let qx = retract(&model, &q, &x[..nv]);
                let vx = &x[nv..];
                let mut out = tangent_rate(&model, &x[..nv], vx);
                out.extend(forward_dynamics(&model, &qx, vx, u).iter());
                out
            };
            let h = 1e-6;
            let x0 = vec![0.0; nv].into_iter().chain(v.iter().copied()).collect::<Vec<f64>>();
            for c in 0..2 * nv {
                let (mut xp, mut xm) = (x0.clone(), x0.clone());
                xp[c] += h;
                xm[c] -= h;
                let (fp, fm) = (f(&xp, &u), f(&xm, &u));
                for r in 0..2 * nv {
                    let numeric = (fp[r] - fm[r]) / (2.0 * h);
                    let sym = lin.a[r][c];
                    assert!(
                        (numeric - sym).abs() <= 1e-6 * (1.0 + numeric.abs().max(sym.abs())),
                        "seed {seed}: A[{r}][{c}] = {sym}, finite difference {numeric}"
                    );
                }
            }
            for c in 0..nu {
                let (mut up, mut um) = (u.clone(), u.clone());
                up[c] += h;
                um[c] -= h;
                let (fp, fm) = (f(&x0, &up), f(&x0, &um));
                for r in 0..2 * nv {
                    let numeric = (fp[r] - fm[r]) / (2.0 * h);
                    assert!(
                        (numeric - lin.b[r][c]).abs() <= 1e-6 * (1.0 + numeric.abs()),
                        "seed {seed}: B[{r}][{c}] = {}, finite difference {numeric}",
                        lin.b[r][c]
                    );
                }
            }
        }
    }
}
