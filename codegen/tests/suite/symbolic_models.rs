//! The canonical form on real derivations: the direct and the recursive
//! models are *symbolically* equal (not only at sample points), the kinetic
//! energy is `1/2 v^T M v` exactly, and the mass matrix prints like the textbook.

use std::path::PathBuf;

use eomgen::derive::{Derived, derive};
use eomgen::model::{JointKind, load_file};
use eomgen::symbolic::{CanonOptions, Ctx, Env, Expr, Flavor, Poly, RenderOptions, Sym, Tape, render_entries};

fn derived(name: &str) -> Derived {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models").join(format!("{name}.toml"));
    let model = load_file(&path).unwrap_or_else(|e| panic!("{name}: {e:?}"));
    derive(&model)
}

/// First coordinate of every quaternion in `q`.
fn quaternion_starts(d: &Derived) -> Vec<usize> {
    d.model
        .joints
        .iter()
        .zip(d.model.joint_slots())
        .filter_map(|(j, s)| match j.kind {
            JointKind::Free => Some(s.q + 3),
            JointKind::Spherical => Some(s.q),
            _ => None,
        })
        .collect()
}

/// `ID(q, v, a) - (M a + h)` per row.
fn inverse_dynamics_residuals(d: &mut Derived) -> Vec<Expr> {
    let nv = d.mass_matrix.len();
    let ctx: &mut Ctx = &mut d.ctx;
    (0..nv)
        .map(|i| {
            let mut terms: Vec<Expr> = (0..nv)
                .map(|j| {
                    let a = ctx.sym(Sym::A(j as u32));
                    ctx.mul(d.mass_matrix[i][j], a)
                })
                .collect();
            terms.push(d.bias[i]);
            let direct = ctx.sum(&terms);
            ctx.sub(d.inverse_dynamics[i], direct)
        })
        .collect()
}

/// `T - 1/2 v^T M v`.
fn energy_residual(d: &mut Derived) -> Expr {
    let nv = d.mass_matrix.len();
    let ctx = &mut d.ctx;
    let mut terms = Vec::new();
    for i in 0..nv {
        for j in 0..nv {
            let (vi, vj) = (ctx.sym(Sym::V(i as u32)), ctx.sym(Sym::V(j as u32)));
            let half = ctx.num(0.5);
            terms.push(ctx.product(&[half, vi, d.mass_matrix[i][j], vj]));
        }
    }
    let quadratic = ctx.sum(&terms);
    ctx.sub(d.kinetic_energy, quadratic)
}

#[test]
fn planar_arm_direct_and_recursive_models_are_symbolically_equal() {
    let mut d = derived("planar_2dof_manipulator");
    let opts = CanonOptions::default();
    for (i, r) in inverse_dynamics_residuals(&mut d).into_iter().enumerate() {
        assert_eq!(d.ctx.is_exact_zero(r, &opts), Some(true), "row {i}: {}", d.ctx.display(r));
    }
    let e = energy_residual(&mut d);
    assert_eq!(d.ctx.is_exact_zero(e, &opts), Some(true));
    // A perturbation is detected: the test can fail.
    let m00 = d.mass_matrix[0][0];
    let m01 = d.mass_matrix[0][1];
    assert_eq!(d.ctx.trig_equal(m00, m01, &opts), Some(false));
}

#[test]
fn planar_arm_mass_matrix_prints_like_the_textbook() {
    let d = derived("planar_2dof_manipulator");
    let names = |s: Sym| -> (String, String) {
        match s {
            Sym::P(i) => {
                let p = &d.params[i as usize];
                (p.ident.clone(), format!("\\mathrm{{{}}}", p.ident.replace('_', "\\_")))
            }
            Sym::Q(i) => (format!("q{}", i + 1), format!("q_{{{}}}", i + 1)),
            other => eomgen::symbolic::print::default_names(other),
        }
    };
    let m = &d.mass_matrix;
    let entries = [m[0][0], m[0][1], m[1][1]];
    let r = render_entries(&d.ctx, &entries, Flavor::Text, &names, &RenderOptions::default());
    for (k, text) in r.entries.iter().enumerate() {
        eprintln!("M entry {k}: {text}");
    }
    // Each entry is a short trig polynomial (no fallback), and only M11, M12 depend on cos(q2).
    assert!(r.definitions.is_empty(), "{r:?}");
    assert!(r.entries[0].contains("cos(q2)") && r.entries[1].contains("cos(q2)"), "{r:?}");
    assert!(!r.entries[2].contains("cos") && !r.entries[2].contains("sin"), "{r:?}");
    for (e, text) in entries.iter().zip(&r.entries) {
        let p = Poly::from_expr(&d.ctx, *e, &CanonOptions::default()).unwrap();
        assert!(p.len() <= 8, "{text}");
        assert!(!text.contains("q1"), "M does not depend on the shoulder angle: {text}");
    }
}

#[test]
fn spherical_pair_models_agree_under_the_unit_quaternion_norm() {
    let mut d = derived("two_body_spherical");
    let quats = quaternion_starts(&d);
    assert!(!quats.is_empty());
    let opts = CanonOptions { unit_quaternions: &quats, max_terms: 20_000 };
    let residuals = inverse_dynamics_residuals(&mut d);
    let mut decided = 0;
    for (i, r) in residuals.into_iter().enumerate() {
        match d.ctx.is_exact_zero(r, &opts) {
            Some(true) => decided += 1,
            Some(false) => panic!("row {i} differs"),
            None => {}
        }
    }
    eprintln!("{decided} of {} rows decided exactly", d.mass_matrix.len());
    let e = energy_residual(&mut d);
    assert_eq!(d.ctx.is_exact_zero(e, &opts), Some(true));
    assert_eq!(decided, d.mass_matrix.len(), "every row is small enough to decide");
    let wrong = CanonOptions { unit_quaternions: &[], max_terms: 20_000 };
    let residuals = inverse_dynamics_residuals(&mut d);
    let need_norm = residuals.iter().filter(|&&r| d.ctx.is_exact_zero(r, &wrong) == Some(false)).count();
    eprintln!("{need_norm} rows need |q| = 1");
}

/// Deterministic values in [-1, 1) (a 64-bit LCG: no dependency needed).
fn sequence(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// The rows in `rows` of `ID(q, v, a) - (M a + h)`, evaluated at 20 random
/// states with unit quaternions and the model's parameter values; returns the
/// largest residual relative to `1 + |ID|` (a non-finite value fails).
fn numeric_residual(d: &mut Derived, residuals: &[Expr], rows: &[usize]) -> f64 {
    let (nq, nv, nu) = (d.model.nq(), d.model.nv(), d.model.nu());
    let quats = quaternion_starts(d);
    let p: Vec<f64> = d.params.iter().map(|p| p.value).collect();
    let outs: Vec<Expr> = rows.iter().flat_map(|&i| [residuals[i], d.inverse_dynamics[i]]).collect();
    let tape = Tape::new(&d.ctx, &outs);
    let mut next = sequence(rows.len() as u64 + 17);
    let mut worst = 0.0_f64;
    for _ in 0..20 {
        let mut q: Vec<f64> = (0..nq).map(|_| 2.0 * next()).collect();
        for &k in &quats {
            let n = q[k..k + 4].iter().map(|x| x * x).sum::<f64>().sqrt();
            q[k..k + 4].iter_mut().for_each(|x| *x /= n);
        }
        let v: Vec<f64> = (0..nv).map(|_| 2.0 * next()).collect();
        let u: Vec<f64> = (0..nu).map(|_| next()).collect();
        let a: Vec<f64> = (0..nv).map(|_| 2.0 * next()).collect();
        let values = tape.eval(&Env { q: &q, v: &v, u: &u, p: &p, a: &a });
        for pair in values.chunks(2) {
            let relative = pair[0].abs() / (1.0 + pair[1].abs());
            assert!(relative.is_finite(), "{}: residual {} at q = {q:?}", d.model.name, pair[0]);
            worst = worst.max(relative);
        }
    }
    worst
}

/// Rows the canonical form cannot decide within its term limit are checked
/// numerically instead (not skipped), and the split is reported; at least
/// half of all rows over the bundled models must be decided exactly.
#[test]
fn every_model_has_no_row_where_direct_and_recursive_differ() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml") && !p.ends_with("Cargo.toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let (mut decided_total, mut rows_total) = (0, 0);
    for name in names {
        let start = std::time::Instant::now();
        let mut d = derived(&name);
        let quats = quaternion_starts(&d);
        let opts = CanonOptions { unit_quaternions: &quats, max_terms: 5_000 };
        let residuals = inverse_dynamics_residuals(&mut d);
        let results = Poly::from_exprs(&d.ctx, &residuals, &opts);
        let mut undecided = Vec::new();
        for (i, r) in results.iter().enumerate() {
            match r {
                Ok(p) => {
                    let left: Vec<String> = p.terms().map(|(m, c)| format!("{c:e} {m:?}")).collect();
                    assert!(p.is_zero(), "{name} row {i}: {} terms left: {left:#?}", p.len());
                }
                Err(_) => undecided.push(i),
            }
        }
        let numeric = if undecided.is_empty() { 0.0 } else { numeric_residual(&mut d, &residuals, &undecided) };
        assert!(numeric < 1e-9, "{name}: undecided rows {undecided:?} differ numerically by {numeric:e}");
        let decided = residuals.len() - undecided.len();
        eprintln!(
            "{name}: {decided} of {} rows decided exactly, {} checked numerically (worst {numeric:e}), {:?}",
            residuals.len(),
            undecided.len(),
            start.elapsed()
        );
        decided_total += decided;
        rows_total += residuals.len();
    }
    eprintln!("all models: {decided_total} of {rows_total} rows decided exactly");
    assert!(2 * decided_total >= rows_total, "only {decided_total} of {rows_total} rows decided exactly");
}

/// The numeric fallback itself: with a term limit too small to decide rows,
/// they are checked numerically, and a planted error in one row is found.
#[test]
fn undecided_rows_are_checked_numerically() {
    let mut d = derived("satellite_three_link_arm");
    let quats = quaternion_starts(&d);
    let opts = CanonOptions { unit_quaternions: &quats, max_terms: 20 };
    let mut residuals = inverse_dynamics_residuals(&mut d);
    let undecided: Vec<usize> =
        Poly::from_exprs(&d.ctx, &residuals, &opts).iter().enumerate().filter(|(_, r)| r.is_err()).map(|(i, _)| i).collect();
    assert!(undecided.len() >= 3, "the small limit leaves rows undecided: {undecided:?}");
    assert!(numeric_residual(&mut d, &residuals, &undecided) < 1e-9);
    // A wrong term of relative size 1e-6 in one undecided row.
    let row = undecided[0];
    let v0 = d.ctx.sym(Sym::V(0));
    let small = d.ctx.num(1e-6);
    let wrong = d.ctx.mul(small, v0);
    residuals[row] = d.ctx.add(residuals[row], wrong);
    assert!(numeric_residual(&mut d, &residuals, &undecided) > 1e-8);
}
