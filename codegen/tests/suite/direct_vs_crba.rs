//! The thesis's direct model (partial velocities, ch. 4) and the default
//! formulations (M by CRBA, h by RNEA, Q by projected loads) are the same
//! equations: their difference reduces to exactly zero in the canonical form
//! (unit quaternions), on every bundled model. Rows too large to expand are
//! checked numerically on random states instead, and the decided fraction is
//! reported and kept above a floor.

use std::path::PathBuf;

use eomgen::derive::{DeriveOptions, Derived, derive_with};
use eomgen::model::load_file;
use eomgen::symbolic::{CanonOptions, Env, Expr, Poly, Tape};

fn bundled() -> Vec<(String, Derived)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml") && !p.ends_with("Cargo.toml"))
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| {
            let model = load_file(p).unwrap_or_else(|e| panic!("{}: {e:?}", p.display()));
            let name = model.name.clone();
            (name, derive_with(&model, &DeriveOptions { direct: true, ..DeriveOptions::default() }))
        })
        .collect()
}

/// `direct - default` for every entry of M (upper triangle), h and Q.
fn residuals(d: &mut Derived) -> Vec<(String, Expr)> {
    let direct = d.direct.take().expect("derived with direct = true");
    let nv = d.mass_matrix.len();
    let mut out = Vec::new();
    for r in 0..nv {
        for c in r..nv {
            out.push((format!("M[{r}][{c}]"), d.ctx.sub(direct.mass_matrix[r][c], d.mass_matrix[r][c])));
        }
        out.push((format!("h[{r}]"), d.ctx.sub(direct.bias[r], d.bias[r])));
        out.push((format!("Q[{r}]"), d.ctx.sub(direct.generalized_forces[r], d.generalized_forces[r])));
    }
    out
}

fn quaternion_starts(d: &Derived) -> Vec<usize> {
    d.model
        .joints
        .iter()
        .zip(d.model.joint_slots())
        .filter_map(|(j, s)| j.kind.quaternion_at().map(|k| s.q + k))
        .collect()
}

/// Evaluate residuals on random unit-quaternion states; all must be ~0.
fn numeric_zero(d: &Derived, exprs: &[Expr], scale: &[Expr]) -> Result<(), String> {
    let tape = Tape::new(&d.ctx, exprs);
    let scale_tape = Tape::new(&d.ctx, scale);
    let quats = quaternion_starts(d);
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..20 {
        let mut q: Vec<f64> = (0..d.model.nq()).map(|_| next()).collect();
        for &k in &quats {
            let n = (q[k..k + 4].iter().map(|x| x * x).sum::<f64>()).sqrt();
            q[k..k + 4].iter_mut().for_each(|x| *x /= n);
        }
        let v: Vec<f64> = (0..d.model.nv()).map(|_| next()).collect();
        let u: Vec<f64> = (0..d.model.nu()).map(|_| next()).collect();
        let params: Vec<f64> = d.params.iter().map(|p| p.value).collect();
        let env = Env { q: &q, v: &v, u: &u, p: &params, a: &[] };
        let (out, mag) = (tape.eval(&env), scale_tape.eval(&env));
        let bound = 1e-9 * (1.0 + mag.iter().fold(0.0_f64, |m, x| if x.is_nan() { f64::NAN } else { m.max(x.abs()) }));
        for x in &out {
            // NaN fails this comparison too.
            if x.is_nan() || bound.is_nan() || x.abs() > bound {
                return Err(format!("residual {x:e} above {bound:e}"));
            }
        }
    }
    Ok(())
}

#[test]
fn direct_model_equals_crba_and_rnea_on_every_bundled_model() {
    let (mut total, mut decided) = (0, 0);
    for (name, mut d) in bundled() {
        let res = residuals(&mut d);
        let quats = quaternion_starts(&d);
        let opts = CanonOptions { unit_quaternions: &quats, max_terms: 5_000 };
        let exprs: Vec<Expr> = res.iter().map(|(_, e)| *e).collect();
        let polys = Poly::from_exprs(&d.ctx, &exprs, &opts);
        let mut undecided = Vec::new();
        for ((label, e), p) in res.iter().zip(&polys) {
            match p {
                Ok(p) => {
                    assert!(p.is_zero(), "{name} {label}: {} terms left", p.len());
                    decided += 1;
                }
                Err(_) => undecided.push(*e),
            }
        }
        total += res.len();
        let scale: Vec<Expr> = d.mass_matrix.iter().flatten().chain(&d.bias).copied().collect();
        numeric_zero(&d, &undecided, &scale).unwrap_or_else(|e| panic!("{name}: {e}"));
        eprintln!("{name}: {} of {} entries decided symbolically, the rest numerically", res.len() - undecided.len(), res.len());
    }
    eprintln!("{decided} of {total} entries decided symbolically");
    assert!(decided * 10 >= total * 7, "only {decided} of {total} entries decided symbolically");
}

#[test]
fn a_planted_difference_is_caught() {
    let (name, mut d) = bundled().into_iter().find(|(n, _)| n == "planar_2dof_manipulator").expect("bundled");
    // Flip the sign of one entry of the direct model's h: the residual is no longer zero.
    let direct = d.direct.as_mut().expect("direct");
    direct.bias[1] = d.ctx.neg(direct.bias[1]);
    let res = residuals(&mut d);
    let opts = CanonOptions { unit_quaternions: &[], max_terms: 5_000 };
    let nonzero = res.iter().filter(|(_, e)| Poly::from_expr(&d.ctx, *e, &opts).is_ok_and(|p| !p.is_zero())).count();
    assert_eq!(nonzero, 1, "{name}: exactly the planted entry differs");
}
