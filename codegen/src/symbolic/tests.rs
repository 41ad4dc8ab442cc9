//! Unit tests of the construction rules and calculus.

// Index loops mirror the matrix notation of the equations under test.
#![allow(clippy::needless_range_loop)]

use super::*;

fn x(ctx: &mut Ctx) -> Expr {
    ctx.sym(Sym::Q(0))
}

#[test]
fn hash_consing_shares_equal_nodes() {
    let mut c = Ctx::new();
    let a = x(&mut c);
    let s1 = c.sin(a);
    let s2 = c.sin(a);
    assert_eq!(s1, s2);
    let n = c.len();
    let _ = c.sin(a);
    assert_eq!(c.len(), n);
}

#[test]
fn identities_at_construction() {
    let mut c = Ctx::new();
    let a = x(&mut c);
    let zero = c.zero();
    let one = c.one();
    assert_eq!(c.add(a, zero), a);
    assert_eq!(c.mul(a, one), a);
    assert_eq!(c.mul(a, zero), zero);
    assert_eq!(c.sub(a, a), zero);
    let na = c.neg(a);
    assert_eq!(c.neg(na), a);
    let d = c.div(a, a);
    assert_eq!(d, one);
    // 2x + 3x = 5x
    let two_a = c.scale(2.0, a);
    let three_a = c.scale(3.0, a);
    let five_a = c.scale(5.0, a);
    assert_eq!(c.add(two_a, three_a), five_a);
    // x * x = x^2
    let sq = c.powi(a, 2);
    assert_eq!(c.mul(a, a), sq);
    // constant folding
    let p = c.num(2.0);
    let q = c.num(3.0);
    let s = c.add(p, q);
    assert_eq!(c.as_num(s), Some(5.0));
    // sin(-x) = -sin(x), cos(-x) = cos(x)
    let sa = c.sin(a);
    assert_eq!(c.sin(na), c.neg(sa));
    assert_eq!(c.cos(na), c.cos(a));
}

#[test]
fn derivatives() {
    let mut c = Ctx::new();
    let a = x(&mut c);
    let b = c.sym(Sym::V(0));
    // d/dq (sin q * v) = cos q * v
    let s = c.sin(a);
    let e = c.mul(s, b);
    let d = c.diff(e, Sym::Q(0));
    let cq = c.cos(a);
    assert_eq!(d, c.mul(cq, b));
    // d/dq q^-1 = -q^-2
    let inv = c.powi(a, -1);
    let d = c.diff(inv, Sym::Q(0));
    let m2 = c.powi(a, -2);
    assert_eq!(d, c.neg(m2));
}

#[test]
fn tape_evaluates_shared_nodes() {
    let mut c = Ctx::new();
    let a = x(&mut c);
    let b = c.sym(Sym::V(0));
    let s = c.sin(a);
    let e1 = c.mul(s, b);
    let sq = c.sqrt(b);
    let e2 = c.div(s, sq);
    let tape = Tape::new(&c, &[e1, e2]);
    let out = tape.eval(&Env { q: &[0.3], v: &[2.0], ..Default::default() });
    assert!((out[0] - 0.3f64.sin() * 2.0).abs() < 1e-15);
    assert!((out[1] - 0.3f64.sin() / 2.0f64.sqrt()).abs() < 1e-15);
}

#[test]
fn rotation_matrices_are_orthonormal() {
    let mut c = Ctx::new();
    let a = x(&mut c);
    let k = [0.6, 0.0, 0.8];
    let r = c.axis_angle_matrix(k, a);
    let rt = c.transpose(&r);
    let rrt = c.mat_mul(&r, &rt);
    let env = Env { q: &[0.7], ..Default::default() };
    for i in 0..3 {
        for j in 0..3 {
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((c.eval(rrt[i][j], &env) - want).abs() < 1e-14);
        }
    }
    // The axis is invariant.
    let kv = c.v3(k);
    let rk = c.mat_vec(&r, kv);
    for i in 0..3 {
        assert!((c.eval(rk[i], &env) - k[i]).abs() < 1e-14);
    }
}

#[test]
fn whole_unsigned_keeps_the_product_and_moves_the_sign_out() {
    let mut c = Ctx::new();
    let (a, b, y) = (c.sym(Sym::Q(0)), c.sym(Sym::V(0)), c.sym(Sym::V(1)));
    let ab = c.mul(a, b);
    let x = c.scale(-2.0, ab);
    let w = c.whole_unsigned(x);
    let two_ab = c.scale(2.0, ab);
    // -(2 a b), 2 a b one factor: y w is -1 * (2 a b) * y, not -2 a b y
    let p = c.mul(w, y);
    let mut factors = c.children(p).to_vec();
    factors.sort();
    let mut want = vec![c.num(-1.0), two_ab, y];
    want.sort();
    assert_eq!(factors, want);
    let env = Env { q: &[0.3], v: &[2.0, -1.5], ..Default::default() };
    let out = Tape::new(&c, &[w, p]).eval(&env);
    assert!((out[0] - -1.2).abs() < 1e-15 && (out[1] - 1.8).abs() < 1e-15, "{out:?}");
    // a positive product is only marked whole
    assert_eq!(c.whole_unsigned(two_ab), two_ab);
}

#[test]
fn nearly_cancelling_coefficients_snap_to_zero() {
    let mut c = Ctx::new();
    let a = x(&mut c);
    // coefficients one rounding apart
    let p = c.scale(2.16, a);
    let m = c.scale(-2.1599999999999997, a);
    let s = c.sum(&[p, m]);
    assert!(c.is_zero(s), "rounding residue of 2.16 x - 2.16 x kept");
    let (p1, p2, p3) = (c.num(0.1), c.num(0.2), c.num(-0.3));
    let s = c.sum(&[p1, p2, p3]);
    assert!(c.is_zero(s), "rounding residue of 0.1 + 0.2 - 0.3 kept");
    // a real difference stays
    let m = c.scale(-2.15, a);
    let d = c.sum(&[p, m]);
    assert!((c.as_num(c.children(d)[0]).unwrap() - 0.01).abs() < 1e-12);
}

#[test]
fn nested_sums_flatten_only_where_terms_merge() {
    let mut c = Ctx::new();
    let [a, b, d] = [0, 1, 2].map(|i| c.sym(Sym::Q(i)));
    let s = c.add(a, b);
    // X - X of a built sum is 0; 2 (a + b) - 2 a = 2 b
    assert_eq!(c.sub(s, s), c.zero());
    let two_s = c.scale(2.0, s);
    let two_a = c.scale(2.0, a);
    let two_b = c.scale(2.0, b);
    assert_eq!(c.sub(two_s, two_a), two_b);
    // no merge: the shared sum stays one term, added up once
    let t = c.add(s, d);
    assert!(c.children(t).contains(&s));
    // a coefficient that nearly cancels is an exact 0
    let third = c.scale(0.1 + 0.2, s);
    let back = c.scale(-0.3, a);
    let r = c.add(third, back);
    let rb = c.scale(0.1 + 0.2, b);
    assert_eq!(r, rb);
}

#[test]
fn whole_products_stay_one_factor() {
    let mut c = Ctx::new();
    let [a, b, d] = [0, 1, 2].map(|i| c.sym(Sym::Q(i)));
    let w = c.mul_whole(a, b);
    let p = c.mul(w, d);
    assert_eq!(c.children(p).len(), 2);
    assert!(c.children(p).contains(&w));
    let flat = c.mul(a, b);
    let q = c.mul(flat, d);
    assert_eq!(flat, w);
    assert_eq!(c.children(q).len(), 2, "the mark is on the node: later products keep it whole too");
}
