//! The closed-form `d FD` of [`super::derivatives`] against forward mode over
//! the unrolled direct forward dynamics, on the tangent state of
//! [`crate::derive::linearize::tangent_form`].

use crate::derive::linearize::{Jacobians, tangent_form};
use crate::derive::{DeriveOptions, derive_with};
use crate::model::{JointKind, Model};
use crate::symbolic::{Env, Expr, Tape};


fn lcg(state: &mut u64) -> f64 {
    *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// A random state with unit quaternions; positions far from the origin, so
/// that a central field stays finite.
fn random_state(model: &Model, seed: &mut u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut q: Vec<f64> = (0..model.nq()).map(|_| lcg(seed)).collect();
    for (j, s) in model.joints.iter().zip(model.joint_slots()) {
        if let Some(at) = j.kind.quaternion_at() {
            let quat = &mut q[s.q + at..s.q + at + 4];
            let n = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
            quat.iter_mut().for_each(|x| *x /= n);
        }
    }
    if model.central_gravity.is_some() {
        // the field's models fly a free root: its position in low orbit (metres)
        assert!(model.joints[0].kind == JointKind::Free, "a central field about a free root");
        q.iter_mut().take(3).zip([6.9e6, 1.0e5, -2.0e5]).for_each(|(x, r)| *x += r);
    }
    let v = (0..model.nv()).map(|_| lcg(seed)).collect();
    let u = (0..model.nu()).map(|_| lcg(seed)).collect();
    (q, v, u)
}

/// `[d vdot / d q~, d vdot / d v, d vdot / d u]` of `derivatives` agree with
/// forward mode over the direct forward dynamics (tangent form) on random
/// states of every bundled model ([`agree`]).
#[test]
fn forward_dynamics_derivatives_match_forward_mode_on_bundled_models() {
    for (name, model) in crate::derive::tests::bundled_models() {
        let mut d = derive_with(&model, &DeriveOptions { derivatives: true, ..Default::default() });
        let (nq, nv, nu) = (model.nq(), model.nv(), model.nu());
        let fd = d.forward_dynamics.clone();
        let reference = Jacobians::new(&mut d.ctx, &fd, nq, nv, nu).flat();
        let dd = d.derivatives.as_ref().expect("derivatives were asked for");
        let closed: Vec<Expr> = dd.dvdot_dq.iter().chain(&dd.dvdot_dv).chain(&dd.dvdot_du).flatten().copied().collect();
        let p: Vec<f64> = d.params.iter().map(|p| p.value).collect();
        let (tape_c, tape_r) = (Tape::new(&d.ctx, &closed), Tape::new(&d.ctx, &reference));
        let mut seed = 0xd1ff_u64 ^ name.len() as u64;
        for _ in 0..3 {
            let (q, v, u) = random_state(&model, &mut seed);
            let env = Env { q: &q, v: &v, u: &u, p: &p, ..Default::default() };
            let lin = tangent_form(&model, &q, &v, &tape_r.eval(&env));
            // the lower rows of A (d vdot / d [q~, v]) and of B, row-major like `closed`
            let want: Vec<f64> = (0..nv)
                .flat_map(|r| lin.a[nv + r][..nv].to_vec())
                .chain((0..nv).flat_map(|r| lin.a[nv + r][nv..].to_vec()))
                .chain((0..nv).flat_map(|r| lin.b[nv + r].clone()))
                .collect();
            let got = tape_c.eval(&env);
            assert_eq!(got.len(), want.len(), "{name}: entries");
            let (dq, rest) = got.split_at(nv * nv);
            let (dv, du) = rest.split_at(nv * nv);
            let (wq, rest) = want.split_at(nv * nv);
            let (wv, wu) = rest.split_at(nv * nv);
            for (what, g, w, cols) in [("dvdot/dq~", dq, wq, nv), ("dvdot/dv", dv, wv, nv), ("dvdot/du", du, wu, nu)] {
                agree(&name, what, g, w, cols);
            }
        }
    }
}

/// Row-major matrices with `cols` columns agree entry by entry to 1e-9 of
/// the largest entry of their column plus 1e-14 (the columns of a central
/// field's position are 1e-6 of the others); NaN fails.
fn agree(name: &str, what: &str, got: &[f64], want: &[f64], cols: usize) {
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        let scale = want.iter().skip(k % cols).step_by(cols).map(|x| x.abs()).fold(0.0, f64::max);
        let ok = g.is_finite() && w.is_finite() && (g - w).abs() <= 1e-9 * scale + 1e-14;
        assert!(ok, "{name}: {what} row {} column {}: closed form {g}, forward mode {w}", k / cols, k % cols);
    }
}
