//! Checks of the derivations against closed forms and invariants. The
//! cross-checks against the independent numeric implementation are in the
//! workspace `tests/` package.

// Index loops mirror the matrix notation of the equations under test.
#![allow(clippy::needless_range_loop)]

use super::*;
use crate::model::*;
use crate::symbolic::{Env, Tape};

/// The bundled models (models/*.toml), with their paths.
pub(crate) fn bundled_models() -> Vec<(String, Model)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("models/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml") && p.file_name().is_some_and(|n| n != "Cargo.toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 7, "expected the bundled models in {}", dir.display());
    files.iter().map(|f| (f.display().to_string(), crate::model::load_file(f).expect("bundled model loads"))).collect()
}

fn body(name: &str, mass: f64, com: [f64; 3], inertia: Inertia) -> Body {
    Body { name: name.into(), mass, com, inertia, shape: None }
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
        actuated: matches!(kind, JointKind::Revolute | JointKind::Prismatic),
        spring: None,
    }
}

fn model(bodies: Vec<Body>, joints: Vec<Joint>, gravity: [f64; 3]) -> Model {
    Model {
        name: "test".into(),
        description: String::new(),
        gravity,
        central_gravity: None,
        bodies,
        joints,
        loads: Vec::new(),
        symbolic: Vec::new(),
        initial: Vec::new(),
    }
}

/// A tree exercising every joint kind, offsets, orientations and full inertias.
fn mixed_model() -> Model {
    let full = Inertia::full(2.0, 2.5, 3.0, 0.1, -0.2, 0.05);
    let bodies = vec![
        body("bus", 50.0, [0.1, -0.05, 0.02], full),
        body("arm1", 3.0, [0.2, 0.01, 0.0], Inertia::principal(0.02, 0.1, 0.1)),
        body("arm2", 2.0, [0.0, 0.15, 0.03], Inertia::full(0.05, 0.02, 0.06, 0.001, 0.0, -0.002)),
        body("slider", 1.0, [0.0, 0.0, 0.1], Inertia::principal(0.01, 0.01, 0.005)),
        body("ball", 0.5, [0.05, 0.0, 0.0], Inertia::principal(0.004, 0.003, 0.002)),
        body("panel", 4.0, [0.3, 0.0, 0.0], Inertia::principal(0.1, 0.3, 0.4)),
    ];
    let mut j1 = joint("shoulder", JointKind::Revolute, Parent::Body(0), 1);
    j1.parent_point = [0.5, 0.1, 0.0];
    j1.child_point = [-0.05, 0.0, 0.0];
    j1.axis = [0.0, 0.6, 0.8];
    j1.spring = Some(Spring { stiffness: 3.0, damping: 0.4, rest: 0.2 });
    let mut j2 = joint("elbow", JointKind::Revolute, Parent::Body(1), 2);
    j2.parent_point = [0.4, 0.0, 0.0];
    j2.orientation = [0.0, 0.0, (0.3f64).sin(), (0.3f64).cos()];
    j2.axis = [1.0, 0.0, 0.0];
    let mut j3 = joint("slide", JointKind::Prismatic, Parent::Body(2), 3);
    j3.parent_point = [0.0, 0.3, 0.0];
    j3.axis = [0.0, 0.0, 1.0];
    j3.spring = Some(Spring { stiffness: 10.0, damping: 1.0, rest: 0.0 });
    let mut j4 = joint("wrist", JointKind::Spherical, Parent::Body(3), 4);
    j4.parent_point = [0.0, 0.0, 0.2];
    j4.child_point = [-0.02, 0.0, 0.0];
    let mut j5 = joint("mount", JointKind::Fixed, Parent::Body(0), 5);
    j5.parent_point = [-0.5, 0.0, 0.0];
    j5.orientation = [0.0, (0.2f64).sin(), 0.0, (0.2f64).cos()];
    let j0 = joint("base", JointKind::Free, Parent::World, 0);
    let mut m = model(bodies, vec![j0, j1, j2, j3, j4, j5], [0.0, 0.0, -9.81]);
    m.loads.push(Load {
        name: "thruster".into(),
        body: 0,
        kind: LoadKind::Force { point: [0.5, 0.5, 0.0], direction: [0.0, 0.0, 1.0] },
    });
    m.loads.push(Load { name: "mtq".into(), body: 2, kind: LoadKind::Torque });
    m
}

/// Deterministic pseudo-random numbers (no dev-dependency needed).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn random_state(m: &Model, rng: &mut Lcg) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut q: Vec<f64> = (0..m.nq()).map(|_| rng.next()).collect();
    for (j, s) in m.joints.iter().zip(m.joint_slots()) {
        let start = match j.kind {
            JointKind::Free => s.q + 3,
            JointKind::Spherical => s.q,
            _ => continue,
        };
        let n = q[start..start + 4].iter().map(|x| x * x).sum::<f64>().sqrt();
        q[start..start + 4].iter_mut().for_each(|x| *x /= n);
    }
    let v = (0..m.nv()).map(|_| rng.next()).collect();
    let u = (0..m.nu()).map(|_| rng.next()).collect();
    (q, v, u)
}

struct Evaluated {
    m: Vec<Vec<f64>>,
    h: Vec<f64>,
    q_forces: Vec<f64>,
    vdot: Vec<f64>,
    qdot: Vec<f64>,
    ke: f64,
    pe: f64,
    lin: [f64; 3],
    ang: [f64; 3],
}

fn evaluate(d: &Derived, q: &[f64], v: &[f64], u: &[f64]) -> Evaluated {
    let nv = d.model.nv();
    let mut outs: Vec<_> = d.mass_matrix.iter().flatten().copied().collect();
    outs.extend(&d.bias);
    outs.extend(&d.generalized_forces);
    outs.extend(&d.forward_dynamics);
    outs.extend(&d.qdot);
    outs.push(d.kinetic_energy);
    outs.push(d.potential_energy);
    outs.extend(d.linear_momentum);
    outs.extend(d.angular_momentum);
    let x = Tape::new(&d.ctx, &outs).eval(&Env { q, v, u, ..Default::default() });
    let mut it = x.into_iter();
    let mut take = |n: usize| (&mut it).take(n).collect::<Vec<f64>>();
    let m = (0..nv).map(|_| take(nv)).collect();
    let h = take(nv);
    let q_forces = take(nv);
    let vdot = take(nv);
    let qdot = take(d.model.nq());
    let e = take(8);
    Evaluated { m, h, q_forces, vdot, qdot, ke: e[0], pe: e[1], lin: [e[2], e[3], e[4]], ang: [e[5], e[6], e[7]] }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn planar_two_link_mass_matrix_is_the_textbook_one() {
    let (m1, m2, l1, lc1, lc2, i1, i2) = (2.0, 1.5, 0.8, 0.35, 0.3, 0.12, 0.07);
    let bodies = vec![
        body("link1", m1, [lc1, 0.0, 0.0], Inertia::principal(0.01, i1, i1)),
        body("link2", m2, [lc2, 0.0, 0.0], Inertia::principal(0.01, i2, i2)),
    ];
    let j1 = joint("j1", JointKind::Revolute, Parent::World, 0);
    let mut j2 = joint("j2", JointKind::Revolute, Parent::Body(0), 1);
    j2.parent_point = [l1, 0.0, 0.0];
    let d = derive(&model(bodies, vec![j1, j2], [0.0, -9.81, 0.0]));
    for q2 in [0.0, 0.4, -2.0] {
        let e = evaluate(&d, &[0.3, q2], &[0.7, -0.2], &[0.0, 0.0]);
        let c2 = q2.cos();
        let m11 = i1 + i2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2);
        let m12 = i2 + m2 * (lc2 * lc2 + l1 * lc2 * c2);
        let m22 = i2 + m2 * lc2 * lc2;
        assert!(close(e.m[0][0], m11, 1e-13), "{} vs {m11}", e.m[0][0]);
        assert!(close(e.m[0][1], m12, 1e-13));
        assert!(close(e.m[1][1], m22, 1e-13));
        // Coriolis/centrifugal and gravity terms of the textbook (Spong): h = C v + g
        let (q1, v1, v2) = (0.3f64, 0.7, -0.2);
        let hh = -m2 * l1 * lc2 * q2.sin();
        let g = 9.81;
        let g1 = (m1 * lc1 + m2 * l1) * g * q1.cos() + m2 * lc2 * g * (q1 + q2).cos();
        let g2 = m2 * lc2 * g * (q1 + q2).cos();
        let h1 = hh * v2 * v1 + hh * (v1 + v2) * v2 + g1;
        let h2 = -hh * v1 * v1 + g2;
        assert!(close(e.h[0], h1, 1e-12), "{} vs {h1}", e.h[0]);
        assert!(close(e.h[1], h2, 1e-12), "{} vs {h2}", e.h[1]);
    }
}

#[test]
fn free_rigid_body_obeys_euler_equations() {
    let inertia = Inertia::full(2.0, 3.0, 4.0, 0.1, 0.2, -0.3);
    let bodies = vec![body("b", 7.0, [0.0; 3], inertia)];
    let d = derive(&model(bodies, vec![joint("base", JointKind::Free, Parent::World, 0)], [0.0; 3]));
    let mut rng = Lcg(7);
    let (q, v, u) = random_state(&d.model, &mut rng);
    let e = evaluate(&d, &q, &v, &u);
    let i = inertia.matrix();
    for r in 0..6 {
        for c in 0..6 {
            let want = match (r, c) {
                (r, c) if r < 3 && c < 3 && r == c => 7.0,
                (r, c) if r < 3 && c < 3 => 0.0,
                (r, c) if r >= 3 && c >= 3 => i[r - 3][c - 3],
                _ => 0.0,
            };
            assert!(close(e.m[r][c], want, 1e-14), "M[{r}][{c}] = {}", e.m[r][c]);
        }
    }
    // h = [0, omega x I omega]
    let w = [v[3], v[4], v[5]];
    let iw = [0, 1, 2].map(|k| i[k][0] * w[0] + i[k][1] * w[1] + i[k][2] * w[2]);
    let gyro = [w[1] * iw[2] - w[2] * iw[1], w[2] * iw[0] - w[0] * iw[2], w[0] * iw[1] - w[1] * iw[0]];
    for k in 0..3 {
        assert!(e.h[k].abs() < 1e-14);
        assert!(close(e.h[3 + k], gyro[k], 1e-13));
    }
}

#[test]
fn kinetic_energy_is_half_v_m_v() {
    let d = derive(&mixed_model());
    let mut rng = Lcg(11);
    for _ in 0..20 {
        let (q, v, u) = random_state(&d.model, &mut rng);
        let e = evaluate(&d, &q, &v, &u);
        let vmv: f64 = (0..v.len()).map(|r| (0..v.len()).map(|c| v[r] * e.m[r][c] * v[c]).sum::<f64>()).sum();
        assert!(close(e.ke, 0.5 * vmv, 1e-12), "{} vs {}", e.ke, 0.5 * vmv);
        // M vdot + h = Q
        for r in 0..v.len() {
            let mv: f64 = (0..v.len()).map(|c| e.m[r][c] * e.vdot[c]).sum();
            assert!(close(mv + e.h[r], e.q_forces[r], 1e-9), "row {r}");
        }
    }
}

/// Along the motion, `d/dt (T + V)` equals the power of inputs, dampers and
/// loads, and `dL/dt` the external moment: checked by central differences.
#[test]
fn energy_and_momentum_balances_along_the_motion() {
    let mut free = mixed_model();
    free.gravity = [0.0; 3];
    free.loads.clear();
    for j in &mut free.joints {
        j.actuated = false;
        if let Some(s) = &mut j.spring {
            s.damping = 0.0;
        }
    }
    let d = derive(&free);
    let mut rng = Lcg(3);
    for _ in 0..5 {
        let (q, v, u) = random_state(&d.model, &mut rng);
        let e0 = evaluate(&d, &q, &v, &u);
        let h = 1e-6;
        let step = |s: f64| {
            let q1: Vec<f64> = q.iter().zip(&e0.qdot).map(|(x, dx)| x + s * dx).collect();
            let v1: Vec<f64> = v.iter().zip(&e0.vdot).map(|(x, dx)| x + s * dx).collect();
            evaluate(&d, &q1, &v1, &u)
        };
        let (ep, em) = (step(h), step(-h));
        let de = ((ep.ke + ep.pe) - (em.ke + em.pe)) / (2.0 * h);
        assert!(de.abs() < 1e-6 * (1.0 + e0.ke), "dE/dt = {de}");
        for k in 0..3 {
            let dl = (ep.ang[k] - em.ang[k]) / (2.0 * h);
            let dp = (ep.lin[k] - em.lin[k]) / (2.0 * h);
            assert!(dl.abs() < 1e-6 * (1.0 + e0.ang[k].abs()), "dL/dt = {dl}");
            assert!(dp.abs() < 1e-6 * (1.0 + e0.lin[k].abs()), "dp/dt = {dp}");
        }
    }
}

#[test]
fn input_power_balances_energy_rate() {
    let d = derive(&mixed_model());
    let mut rng = Lcg(5);
    let (q, v, u) = random_state(&d.model, &mut rng);
    let e0 = evaluate(&d, &q, &v, &u);
    let h = 1e-6;
    let step = |s: f64| {
        let q1: Vec<f64> = q.iter().zip(&e0.qdot).map(|(x, dx)| x + s * dx).collect();
        let v1: Vec<f64> = v.iter().zip(&e0.vdot).map(|(x, dx)| x + s * dx).collect();
        evaluate(&d, &q1, &v1, &u)
    };
    let (ep, em) = (step(h), step(-h));
    let de = ((ep.ke + ep.pe) - (em.ke + em.pe)) / (2.0 * h);
    // Power of the non-conservative generalized forces: Q minus the spring part.
    let mut power = 0.0;
    let slots = d.model.joint_slots();
    for (i, vi) in v.iter().enumerate() {
        let mut f = e0.q_forces[i];
        for (j, s) in d.model.joints.iter().zip(&slots) {
            if let (Some(sp), true) = (j.spring, s.v == i) {
                f += sp.stiffness * (q[s.q] - sp.rest);
            }
        }
        power += f * vi;
    }
    assert!(close(de, power, 1e-6), "dE/dt = {de}, power = {power}");
}

#[test]
fn recursive_and_direct_forward_dynamics_agree() {
    for m in [mixed_model(), {
        let mut fixed = mixed_model();
        fixed.joints[0].kind = JointKind::Spherical;
        fixed.joints[0].parent_point = [0.1, 0.2, 0.3];
        fixed.joints[0].child_point = [0.0, 0.1, -0.1];
        fixed.joints[0].orientation = [0.6, 0.0, 0.0, 0.8];
        fixed
    }] {
        let d = derive(&m);
        let mut rng = Lcg(21);
        for _ in 0..20 {
            let (q, v, u) = random_state(&d.model, &mut rng);
            let env = Env { q: &q, v: &v, u: &u, ..Default::default() };
            let direct = Tape::new(&d.ctx, &d.forward_dynamics).eval(&env);
            let aba = Tape::new(&d.ctx, &d.forward_dynamics_recursive).eval(&env);
            for (a, b) in direct.iter().zip(&aba) {
                assert!(close(*a, *b, 1e-10), "direct {a} vs ABA {b}");
            }
            // ID(q, v, FD(q, v, u)) = Q
            let env_a = Env { q: &q, v: &v, u: &u, a: &direct, ..Default::default() };
            let id = Tape::new(&d.ctx, &d.inverse_dynamics).eval(&env_a);
            let qf = Tape::new(&d.ctx, &d.generalized_forces).eval(&env);
            for (a, b) in id.iter().zip(&qf) {
                assert!(close(*a, *b, 1e-9), "ID {a} vs Q {b}");
            }
        }
    }
}

#[test]
fn gyroscopic_force_by_jacobi_equals_v_cross_star_i_v() {
    // v x* (I v) (RBDA eq. 2.67) against `rbi_gyroscopic`, on numbers (the
    // constructors fold them), for a full inertia and first moment.
    let mut c = crate::symbolic::Ctx::new();
    let mut rng = Lcg(7);
    for _ in 0..20 {
        let mut r = |c: &mut crate::symbolic::Ctx| {
            let x = rng.next() - 0.5;
            c.num(x)
        };
        let (ixy, ixz, iyz) = (r(&mut c), r(&mut c), r(&mut c));
        let (ixx, iyy, izz) = (r(&mut c), r(&mut c), r(&mut c));
        let b = spatial::Rbi {
            m: r(&mut c),
            h: [r(&mut c), r(&mut c), r(&mut c)],
            i: [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]],
        };
        let v = [0; 6].map(|_| r(&mut c));
        let iv = c.rbi_mul(&b, v);
        let want = c.cross_force(v, iv);
        let got = c.rbi_gyroscopic(&b, v);
        for (w, g) in want.iter().zip(&got) {
            let (w, g) = (c.as_num(*w).expect("numeric"), c.as_num(*g).expect("numeric"));
            assert!(close(w, g, 1e-12), "v x* I v = {w}, rbi_gyroscopic {g}");
        }
    }
}

#[test]
fn symmetric_shift_by_blocks_equals_the_plucker_congruence() {
    // x_sym_back (rotate the blocks, then B' = B + [r]x C, A' = A + [r]x B^T
    // + B' [r]x^T) against x_inertia_back (X^T I X column by column), on
    // numbers, for random symmetric 6x6 matrices, rotations and offsets.
    let mut c = crate::symbolic::Ctx::new();
    let mut rng = Lcg(11);
    for _ in 0..20 {
        let q = [rng.next(), rng.next(), rng.next(), rng.next()];
        let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        let e = crate::model::quat_to_matrix(q.map(|x| x / n)).map(|row| row.map(|x| c.num(x)));
        let r = [0; 3].map(|_| {
            let x = rng.next();
            c.num(x)
        });
        let mut m = [[c.zero(); 6]; 6];
        for i in 0..6 {
            for j in i..6 {
                let x = rng.next();
                m[i][j] = c.num(x);
                m[j][i] = m[i][j];
            }
        }
        let x = spatial::Xform { e, r };
        let want = c.x_inertia_back(&x, &m);
        let got = c.x_sym_back(&x, &m);
        for i in 0..6 {
            for j in 0..6 {
                let (w, g) = (c.as_num(want[i][j]).expect("numeric"), c.as_num(got[i][j]).expect("numeric"));
                assert!(close(w, g, 1e-12), "X^T I X [{i}][{j}] = {w}, x_sym_back {g}");
            }
        }
    }
}

#[test]
fn plane_rotation_congruence_of_a_constant_inertia_is_exact() {
    // E^T S E for E a rotation about z (the cheap path) and S numeric with
    // every product of inertia nonzero (the constant entries take the 2 of
    // 2 cs and 2 s^2 themselves), against the product evaluated numerically.
    let mut ctx = crate::symbolic::Ctx::new();
    let q0 = ctx.sym(crate::symbolic::Sym::Q(0));
    let (c, s) = (ctx.cos(q0), ctx.sin(q0));
    let (one, zero, ns) = (ctx.one(), ctx.zero(), ctx.neg(s));
    let e = [[c, s, zero], [ns, c, zero], [zero, zero, one]];
    let sv = [[0.7, 0.11, -0.05], [0.11, 0.4, 0.03], [-0.05, 0.03, 0.9]];
    let sym = sv.map(|row| row.map(|x| ctx.num(x)));
    let et = ctx.transpose(&e);
    let out = ctx.congruence(&et, &sym);
    let flat: Vec<_> = out.iter().flatten().copied().collect();
    let angle = 0.7f64;
    let got = Tape::new(&ctx, &flat).eval(&Env { q: &[angle], ..Default::default() });
    let (cv, sn) = (angle.cos(), angle.sin());
    let en = [[cv, sn, 0.0], [-sn, cv, 0.0], [0.0, 0.0, 1.0]];
    for r in 0..3 {
        for col in 0..3 {
            let want: f64 = (0..3).flat_map(|a| (0..3).map(move |b| (a, b))).map(|(a, b)| en[a][r] * sv[a][b] * en[b][col]).sum();
            assert!((got[3 * r + col] - want).abs() < 1e-14, "({r}, {col}): {} vs {want}", got[3 * r + col]);
        }
    }
}

#[test]
fn six_by_six_solve_by_blocks_inverts_the_matrix() {
    // Blocks6 (Schur complement, adjugate inverses) on numbers, for random
    // symmetric positive-definite 6x6 matrices A^T A + 1 with a full coupling
    // block: D x = b must hold for the x it returns.
    let mut c = crate::symbolic::Ctx::new();
    let mut rng = Lcg(23);
    for _ in 0..20 {
        let a: Vec<[f64; 6]> = (0..6).map(|_| [0; 6].map(|_| rng.next() - 0.5)).collect();
        let d: Vec<Vec<f64>> = (0..6)
            .map(|i| (0..6).map(|j| (0..6).map(|k| a[k][i] * a[k][j]).sum::<f64>() + if i == j { 1.0 } else { 0.0 }).collect())
            .collect();
        let b: Vec<f64> = (0..6).map(|_| rng.next() - 0.5).collect();
        let ds: Vec<Vec<_>> = d.iter().map(|row| row.iter().map(|&x| c.num(x)).collect()).collect();
        let bs: Vec<_> = b.iter().map(|&x| c.num(x)).collect();
        let f = blocks::Blocks6::factor(&mut c, &ds, "t_");
        let x: Vec<f64> = f.solve(&mut c, &bs).iter().map(|&e| c.as_num(e).expect("numeric")).collect();
        for i in 0..6 {
            let dx: f64 = (0..6).map(|j| d[i][j] * x[j]).sum();
            assert!(close(dx, b[i], 1e-12), "row {i}: (D x) = {dx}, b = {}", b[i]);
        }
    }
}

#[test]
fn inverse_columns_of_ltdl_invert_the_matrix() {
    // Ltdl::inverse_columns (M^-1 = G D^-1 G^T) on numbers, for random
    // symmetric positive-definite 7x7 matrices with a tree's zeros (entries
    // between coordinates 4 and 5, 6 and 5, 6 and 4 structurally zero):
    // M times the returned columns must be the unit columns asked for.
    let mut c = crate::symbolic::Ctx::new();
    let mut rng = Lcg(41);
    let n = 7;
    let tree_zero = |i: usize, j: usize| matches!((i.min(j), i.max(j)), (4, 5) | (5, 6) | (4, 6));
    for _ in 0..20 {
        let a: Vec<Vec<f64>> = (0..n).map(|_| (0..n).map(|_| rng.next() - 0.5).collect()).collect();
        let m: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| if tree_zero(i, j) { 0.0 } else { (0..n).map(|k| a[k][i] * a[k][j]).sum::<f64>() + if i == j { n as f64 } else { 0.0 } })
                    .collect()
            })
            .collect();
        let ms: Vec<Vec<_>> = m.iter().map(|row| row.iter().map(|&x| c.num(x)).collect()).collect();
        let f = ltdl::Ltdl::factor(&mut c, &ms, "t_");
        let cols = [0, 2, 3, 5, 6];
        let inv = f.inverse_columns(&mut c, &cols);
        for (x, &j) in inv.iter().zip(&cols) {
            let x: Vec<f64> = x.iter().map(|&e| c.as_num(e).expect("numeric")).collect();
            for i in 0..n {
                let mx: f64 = (0..n).map(|k| m[i][k] * x[k]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!(close(mx, want, 1e-12), "column {j}, row {i}: (M x) = {mx}, want {want}");
            }
        }
    }
}

#[test]
fn crba_folds_an_orientation_about_the_joint_axis_exactly() {
    // The elbow turns about x; its constant orientation now turns about x too.
    let mut m = mixed_model();
    m.joints[2].orientation = [(0.35f64).sin(), 0.0, 0.0, (0.35f64).cos()];
    let d = derive_with(&m, &DeriveOptions { direct: true, derivatives: false });
    let mut ctx = crate::symbolic::Ctx::with_capacity(1024);
    let params = params::ParamTable::new(&mut ctx, &m);
    let motion = motion::Motion::new(&mut ctx, &m, &params, motion::Frame::Dynamics);
    let folded: Vec<usize> = motion.links.iter().map(|l| crba::back_stages(&mut ctx, &l.x).len()).collect();
    assert_eq!(folded[2], 1, "the elbow's X^T is one plane rotation: {folded:?}");
    assert_eq!(folded[1], 2, "the shoulder (skew axis) keeps two stages: {folded:?}");
    let direct = d.direct.as_ref().expect("asked for the direct model");
    let flat = |mm: &[Vec<crate::symbolic::Expr>]| mm.iter().flatten().copied().collect::<Vec<_>>();
    let mut rng = Lcg(7);
    for _ in 0..10 {
        let (q, v, u) = random_state(&d.model, &mut rng);
        let env = Env { q: &q, v: &v, u: &u, ..Default::default() };
        let crba = Tape::new(&d.ctx, &flat(&d.mass_matrix)).eval(&env);
        let thesis = Tape::new(&d.ctx, &flat(&direct.mass_matrix)).eval(&env);
        for (a, b) in crba.iter().zip(&thesis) {
            assert!(close(*a, *b, 1e-12), "CRBA {a} vs direct {b}");
        }
    }
}
