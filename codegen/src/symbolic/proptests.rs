//! Property tests: construction-time simplification, CSE, printing and the
//! canonical form never change the value of an expression.
//!
//! Random expression trees are evaluated naively (plain f64 recursion on the
//! tree, no simplification) and compared with the DAG's [`Tape`], the CSE
//! [`Program`] interpreted through its printed form, and the [`Poly`] (where
//! representable). The tolerance scales with a condition estimate computed
//! alongside the naive value (the sum of magnitudes that went into it), so
//! genuine cancellation does not fail the test but a sign or exponent bug does.

use proptest::prelude::*;

use super::*;

#[derive(Clone, Debug)]
enum Tree {
    Num(f64),
    Sym(Sym),
    Add(Vec<Tree>),
    Mul(Vec<Tree>),
    Sub(Box<Tree>, Box<Tree>),
    Neg(Box<Tree>),
    Div(Box<Tree>, Box<Tree>),
    Powi(Box<Tree>, i32),
    Sin(Box<Tree>),
    Cos(Box<Tree>),
    Sqrt(Box<Tree>),
}

const SYMS: [Sym; 7] = [Sym::Q(0), Sym::Q(1), Sym::Q(2), Sym::P(0), Sym::P(1), Sym::V(0), Sym::U(0)];

fn leaf() -> impl Strategy<Value = Tree> {
    prop_oneof![
        prop::sample::select(vec![0.0, 1.0, -1.0, 2.0, -2.0, 0.5, 3.0, 0.25]).prop_map(Tree::Num),
        (-3.0f64..3.0).prop_map(Tree::Num),
        prop::sample::select(SYMS.to_vec()).prop_map(Tree::Sym),
        prop::sample::select(SYMS.to_vec()).prop_map(Tree::Sym),
    ]
}

/// Any expression the engine can build, up to `depth` levels, mostly compound.
fn tree_of_depth(depth: u32) -> BoxedStrategy<Tree> {
    if depth == 0 {
        return leaf().boxed();
    }
    let inner = tree_of_depth(depth - 1);
    prop_oneof![
        1 => leaf(),
        2 => prop::collection::vec(inner.clone(), 2..5).prop_map(Tree::Add),
        2 => prop::collection::vec(inner.clone(), 2..4).prop_map(Tree::Mul),
        1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Tree::Sub(Box::new(a), Box::new(b))),
        1 => inner.clone().prop_map(|a| Tree::Neg(Box::new(a))),
        1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Tree::Div(Box::new(a), Box::new(b))),
        1 => (inner.clone(), -3i32..5).prop_map(|(a, k)| Tree::Powi(Box::new(a), k)),
        1 => inner.clone().prop_map(|a| Tree::Sin(Box::new(a))),
        1 => inner.clone().prop_map(|a| Tree::Cos(Box::new(a))),
        1 => inner.prop_map(|a| Tree::Sqrt(Box::new(a))),
    ]
    .boxed()
}

fn tree() -> BoxedStrategy<Tree> {
    tree_of_depth(5)
}

/// Integer-linear angles `n0 q0 + n1 q1 + c`.
fn angle() -> impl Strategy<Value = Tree> {
    (-2i32..3, -2i32..3, prop::sample::select(vec![0.0, 0.5, -1.0])).prop_map(|(a, b, c)| {
        Tree::Add(vec![
            Tree::Mul(vec![Tree::Num(a as f64), Tree::Sym(Sym::Q(0))]),
            Tree::Mul(vec![Tree::Num(b as f64), Tree::Sym(Sym::Q(1))]),
            Tree::Num(c),
        ])
    })
}

/// Trig polynomials: always representable as a [`Poly`] (up to size).
fn trig_tree() -> impl Strategy<Value = Tree> {
    let leaf = prop_oneof![
        prop::sample::select(vec![1.0, -1.0, 2.0, 0.5, -3.0]).prop_map(Tree::Num),
        prop::sample::select(SYMS.to_vec()).prop_map(Tree::Sym),
        angle().prop_map(|a| Tree::Sin(Box::new(a))),
        angle().prop_map(|a| Tree::Cos(Box::new(a))),
    ];
    trig_of_depth(leaf.boxed(), 3)
}

fn trig_of_depth(leaf: BoxedStrategy<Tree>, depth: u32) -> BoxedStrategy<Tree> {
    if depth == 0 {
        return leaf;
    }
    let inner = trig_of_depth(leaf.clone(), depth - 1);
    prop_oneof![
        1 => leaf,
        2 => prop::collection::vec(inner.clone(), 2..4).prop_map(Tree::Add),
        2 => prop::collection::vec(inner.clone(), 2..3).prop_map(Tree::Mul),
        1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Tree::Sub(Box::new(a), Box::new(b))),
        1 => inner.clone().prop_map(|a| Tree::Neg(Box::new(a))),
        // division by a parameter monomial only
        1 => (inner.clone(), prop::sample::select(vec![Sym::P(0), Sym::P(1)]))
            .prop_map(|(a, p)| Tree::Div(Box::new(a), Box::new(Tree::Sym(p)))),
        1 => (inner, 2i32..4).prop_map(|(a, k)| Tree::Powi(Box::new(a), k)),
    ]
    .boxed()
}

fn build(c: &mut Ctx, t: &Tree) -> Expr {
    match t {
        Tree::Num(x) => c.num(*x),
        Tree::Sym(s) => c.sym(*s),
        Tree::Add(ts) => {
            let es: Vec<Expr> = ts.iter().map(|t| build(c, t)).collect();
            c.sum(&es)
        }
        Tree::Mul(ts) => {
            let es: Vec<Expr> = ts.iter().map(|t| build(c, t)).collect();
            c.product(&es)
        }
        Tree::Sub(a, b) => {
            let (a, b) = (build(c, a), build(c, b));
            c.sub(a, b)
        }
        Tree::Neg(a) => {
            let a = build(c, a);
            c.neg(a)
        }
        Tree::Div(a, b) => {
            let (a, b) = (build(c, a), build(c, b));
            c.div(a, b)
        }
        Tree::Powi(a, k) => {
            let a = build(c, a);
            c.powi(a, *k)
        }
        Tree::Sin(a) => {
            let a = build(c, a);
            c.sin(a)
        }
        Tree::Cos(a) => {
            let a = build(c, a);
            c.cos(a)
        }
        Tree::Sqrt(a) => {
            let a = build(c, a);
            c.sqrt(a)
        }
    }
}

/// Naive value and magnitude (sum of absolute contributions), or `None` when
/// the point is too close to a singularity to compare meaningfully.
fn naive(t: &Tree, env: &Env) -> Option<(f64, f64)> {
    let get = |s: Sym| match s {
        Sym::Q(i) => env.q[i as usize],
        Sym::V(i) => env.v[i as usize],
        Sym::U(i) => env.u[i as usize],
        Sym::P(i) => env.p[i as usize],
        Sym::A(i) => env.a[i as usize],
    };
    let r = match t {
        Tree::Num(x) => (*x, x.abs()),
        Tree::Sym(s) => (get(*s), get(*s).abs()),
        Tree::Add(ts) => {
            let mut acc = (0.0, 0.0);
            for t in ts {
                let (v, m) = naive(t, env)?;
                acc = (acc.0 + v, acc.1 + m);
            }
            acc
        }
        Tree::Mul(ts) => {
            let mut acc = (1.0, 1.0);
            for t in ts {
                let (v, m) = naive(t, env)?;
                acc = (acc.0 * v, acc.1 * m);
            }
            acc
        }
        Tree::Sub(a, b) => {
            let ((va, ma), (vb, mb)) = (naive(a, env)?, naive(b, env)?);
            (va - vb, ma + mb)
        }
        Tree::Neg(a) => {
            let (v, m) = naive(a, env)?;
            (-v, m)
        }
        Tree::Div(a, b) => {
            let ((va, ma), (vb, mb)) = (naive(a, env)?, naive(b, env)?);
            // keep away from poles: the denominator is well conditioned
            if vb.abs() < 0.05 || vb.abs() < 1e-6 * mb {
                return None;
            }
            (va / vb, ma / vb.abs() * (1.0 + mb / vb.abs()))
        }
        Tree::Powi(a, k) => {
            let (v, m) = naive(a, env)?;
            if *k < 0 && (v.abs() < 0.05 || v.abs() < 1e-6 * m) {
                return None;
            }
            let value = v.powi(*k);
            let n = k.unsigned_abs() as f64;
            // first order: d(v^k) = k v^(k-1) dv, with |dv| ~ eps * m
            let magnitude = if *k >= 0 {
                v.abs().powi(*k) + n * v.abs().powi(k - 1).min(1e12) * m
            } else {
                value.abs() * (1.0 + n * m / v.abs())
            };
            (value, magnitude)
        }
        Tree::Sin(a) | Tree::Cos(a) => {
            let (v, m) = naive(a, env)?;
            if m > 1e6 {
                return None;
            }
            let value = if matches!(t, Tree::Sin(_)) { v.sin() } else { v.cos() };
            // the argument's rounding (~ eps * m) moves the value by up to that much
            (value, value.abs() + m)
        }
        Tree::Sqrt(a) => {
            let (v, m) = naive(a, env)?;
            if v < 1e-3 || v < 1e-6 * m {
                return None;
            }
            (v.sqrt(), v.sqrt() * (1.0 + m / v))
        }
    };
    (r.0.is_finite() && r.1.is_finite() && r.1 < 1e12).then_some(r)
}

fn close(a: f64, b: f64, magnitude: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + magnitude)
}

fn point() -> impl Strategy<Value = ([f64; 3], [f64; 2], f64, f64)> {
    (
        prop::array::uniform3(-3.0f64..3.0),
        prop::array::uniform2(0.2f64..4.0),
        -2.0f64..2.0,
        -2.0f64..2.0,
    )
}

proptest! {
    // A fixed seed keeps CI repeatable; `PROPTEST_CASES` does not apply here.
    #![proptest_config(ProptestConfig { cases: 400, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed), ..ProptestConfig::default() })]

    #[test]
    fn simplification_cse_and_printing_keep_values(t in tree(), (q, p, v, u) in point()) {
        let env = Env { q: &q, p: &p, v: &[v], u: &[u], a: &[] };
        let naive_value = naive(&t, &env);
        prop_assume!(naive_value.is_some(), "pole of the naive evaluation");
        let Some((want, mag)) = naive_value else { unreachable!() };
        let mut c = Ctx::new();
        let e = build(&mut c, &t);
        let tape = Tape::new(&c, &[e]).eval(&env)[0];
        prop_assert!(close(tape, want, mag), "tape {tape} vs naive {want} (mag {mag}) for {}", c.display(e));
        // A second output sharing e, so CSE has shared nodes to name.
        let s = c.sin(e);
        let f = c.mul(e, s);
        let prog = Program::new(&c, &[e, f, e]);
        let got = prog.eval(&c, &env);
        let tape2 = Tape::new(&c, &[f]).eval(&env)[0];
        prop_assert!(close(got[0], want, mag), "program {} vs naive {want}\n{}", got[0], prog.to_text(&c, &print::default_text_name));
        prop_assert!(close(got[1], tape2, mag * (1.0 + mag)));
        prop_assert_eq!(got[0], got[2]);
        // The depth-first schedule computes the same values (each temporary after the ones it reads).
        let opts = CseOptions { depth_first: true, ..CseOptions::default() };
        let dfs = Program::with_options(&c, &[e, f, e], &opts);
        prop_assert_eq!(dfs.temps.len(), prog.temps.len());
        prop_assert_eq!(dfs.eval(&c, &env), got);
        if let Ok(poly) = Poly::from_expr(&c, e, &CanonOptions::default()) {
            let poly_mag = mag + poly.eval_magnitude(&env);
            prop_assert!(close(poly.eval(&env), want, poly_mag), "poly {} vs naive {want}", poly.eval(&env));
        }
    }

    #[test]
    fn canonical_form_is_exact_for_trig_polynomials(t in trig_tree(), (q, p, v, u) in point()) {
        let env = Env { q: &q, p: &p, v: &[v], u: &[u], a: &[] };
        let naive_value = naive(&t, &env);
        prop_assume!(naive_value.is_some(), "pole of the naive evaluation");
        let Some((want, mag)) = naive_value else { unreachable!() };
        let mut c = Ctx::new();
        let e = build(&mut c, &t);
        let opts = CanonOptions { max_terms: 3_000, ..Default::default() };
        let poly = match Poly::from_expr(&c, e, &opts) {
            Ok(p) => p,
            Err(CanonError::TooLarge(_)) => {
                prop_assume!(false, "canonical form too large");
                unreachable!()
            }
            Err(err) => return Err(TestCaseError::fail(format!("not representable: {err}: {}", c.display(e)))),
        };
        let poly_mag = mag + poly.eval_magnitude(&env);
        prop_assert!(close(poly.eval(&env), want, poly_mag), "poly {} vs naive {want}", poly.eval(&env));
        // Round trip through the DAG, and zero detection of e - to_expr(poly).
        let back = poly.to_expr(&mut c);
        prop_assert!(close(c.eval(back, &env), want, poly_mag));
        prop_assert_eq!(c.trig_equal(e, back, &opts), Some(true));
        // Multiplying by sin^2 q0 + cos^2 q0 changes nothing.
        let q0 = c.sym(Sym::Q(0));
        let (s, co) = (c.sin(q0), c.cos(q0));
        let (s2, c2) = (c.powi(s, 2), c.powi(co, 2));
        let one = c.add(s2, c2);
        let e1 = c.mul(e, one);
        prop_assert_eq!(c.trig_equal(e, e1, &opts), Some(true));
        // Adding a nonzero trig term is detected.
        let extra = c.mul(s, co);
        let e2 = c.add(e, extra);
        prop_assert_eq!(c.trig_equal(e, e2, &opts), Some(false));
    }

    /// The op counts read off the DAG are those of the printed [`Infix`]
    /// walk, for shared, powered, negated and divided nodes, with the
    /// default inlining limits and with tight ones (more temporaries).
    #[test]
    fn direct_op_counts_match_the_infix_walk(t in tree(), tight in any::<bool>(), (q, p, v, u) in point()) {
        // Constant division by zero is a derivation bug the constructors assert on: skip poles.
        let env = Env { q: &q, p: &p, v: &[v], u: &[u], a: &[] };
        prop_assume!(naive(&t, &env).is_some(), "pole of the naive evaluation");
        let mut c = Ctx::new();
        let e = build(&mut c, &t);
        let s = c.sin(e);
        prop_assume!(c.as_num(e).is_none() && c.as_num(s).is_none(), "a constant tree");
        let sq = c.powi(e, 2);
        let inv = c.powi(s, -3);
        let shared = c.mul(sq, inv);
        let neg = c.neg(shared);
        let f = c.sum(&[e, neg, s]);
        let g = c.div(f, shared);
        let opts = if tight {
            CseOptions { max_inline_ops: 3, max_inline_depth: 2, ..CseOptions::default() }
        } else {
            CseOptions::default()
        };
        let prog = Program::with_options(&c, &[e, f, g, neg, sq], &opts);
        prop_assert_eq!(prog.op_counts(&c), prog.op_counts_by_infix(&c));
    }

    #[test]
    fn same_construction_gives_identical_program_text(t in tree(), (q, p, v, u) in point()) {
        // Constant division by zero is a derivation bug the constructors assert on: skip poles.
        let env = Env { q: &q, p: &p, v: &[v], u: &[u], a: &[] };
        prop_assume!(naive(&t, &env).is_some(), "pole of the naive evaluation");
        let text = |t: &Tree| {
            let mut c = Ctx::new();
            let e = build(&mut c, t);
            let s = c.cos(e);
            let f = c.sum(&[e, s]);
            let prog = Program::new(&c, &[e, f]);
            (prog.to_text(&c, &print::default_text_name), prog.op_counts(&c))
        };
        prop_assert_eq!(text(&t), text(&t));
    }
}
