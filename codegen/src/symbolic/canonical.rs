//! Canonical trig-polynomial form: deciding whether an expression is zero.
//!
//! A [`Poly`] is a sparse polynomial over *atoms*: symbolic parameters,
//! `sin q_i` and `cos q_i` of single coordinates, and the other symbols
//! (coordinates used polynomially, e.g. prismatic or quaternion components,
//! velocities, inputs, accelerations). Parameters and non-trig,
//! non-quaternion symbols may have negative exponents (Laurent monomials:
//! division by a parameter).
//!
//! Reductions, which make the form unique (each side relation has a leading
//! monomial coprime to the others', so together they are a Gröbner basis and
//! normal forms are unique):
//! - angle addition: `sin(n q_i + m q_j + c)` is expanded into products of
//!   `sin q_i`, `cos q_i` (integer `n`, `m`, numeric `c`);
//! - `cos^2 q = 1 - sin^2 q`: no monomial has `cos q` to a power above 1;
//! - for a declared unit quaternion `[qx, qy, qz, qs]`:
//!   `qs^2 = 1 - qx^2 - qy^2 - qz^2`: no monomial has `qs` above power 1.
//!
//! Not representable (an `Err`): square roots, division by anything but a
//! monomial, trig of non-integer-linear arguments. Expansion can grow
//! exponentially, so it is capped by [`CanonOptions::max_terms`].
//!
//! Coefficients are floats: each carries the sum of the magnitudes that went
//! into it, and a coefficient that cancels to below `1e-12` of its magnitude,
//! or is below `1e-12` of the largest coefficient magnitude that went into the
//! whole polynomial (products of `1e-16` residues of numeric rotations), is
//! dropped as rounding noise. So "zero" means zero up to float rounding of
//! the model's numeric constants; a lone tiny term (`1e-20 m`) stays nonzero.

use std::collections::BTreeMap;

use rustc_hash::FxHashMap as HashMap;

use super::eval::Env;
use super::expr::{Ctx, Expr, Node, Sym};

/// A factor of a monomial.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Atom {
    /// Symbolic parameter `p[i]`.
    Param(u32),
    /// `sin q_i`.
    Sin(u32),
    /// `cos q_i`.
    Cos(u32),
    /// Any other symbol used polynomially (never `Sym::P`).
    Sym(Sym),
}

impl Atom {
    fn from_sym(s: Sym) -> Atom {
        match s {
            Sym::P(i) => Atom::Param(i),
            _ => Atom::Sym(s),
        }
    }

    /// Is this a symbolic parameter?
    pub fn is_param(self) -> bool {
        matches!(self, Atom::Param(_))
    }
}

/// A product of atoms to nonzero integer powers, sorted by atom.
#[derive(Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Debug, Default)]
pub struct Monomial(Vec<(Atom, i32)>);

impl Monomial {
    /// The empty product, 1.
    pub fn one() -> Monomial {
        Monomial(Vec::new())
    }

    /// `a^k` (1 when `k == 0`).
    pub fn atom(a: Atom, k: i32) -> Monomial {
        if k == 0 { Monomial::one() } else { Monomial(vec![(a, k)]) }
    }

    /// The atoms and exponents, sorted by atom.
    pub fn factors(&self) -> &[(Atom, i32)] {
        &self.0
    }

    /// Is this the empty product?
    pub fn is_one(&self) -> bool {
        self.0.is_empty()
    }

    /// The exponent of `a` (0 when absent).
    pub fn exponent(&self, a: Atom) -> i32 {
        self.0.iter().find(|(b, _)| *b == a).map_or(0, |(_, k)| *k)
    }

    /// Sum of the exponents.
    pub fn degree(&self) -> i32 {
        self.0.iter().map(|(_, k)| k).sum()
    }

    /// `self * o`: exponents of equal atoms add, atoms whose exponents cancel drop out.
    pub fn mul(&self, o: &Monomial) -> Monomial {
        let mut out = Vec::with_capacity(self.0.len() + o.0.len());
        let (mut i, mut j) = (0, 0);
        while i < self.0.len() || j < o.0.len() {
            let pick = match (self.0.get(i), o.0.get(j)) {
                (Some(a), Some(b)) if a.0 == b.0 => {
                    i += 1;
                    j += 1;
                    (a.0, a.1 + b.1)
                }
                (Some(a), Some(b)) if a.0 < b.0 => {
                    i += 1;
                    *a
                }
                (Some(a), None) => {
                    i += 1;
                    *a
                }
                (_, Some(b)) => {
                    j += 1;
                    *b
                }
                (None, None) => unreachable!(),
            };
            if pick.1 != 0 {
                out.push(pick);
            }
        }
        Monomial(out)
    }

    /// The part made of atoms satisfying `keep`, and the rest.
    pub fn split(&self, keep: impl Fn(Atom) -> bool) -> (Monomial, Monomial) {
        let (a, b): (Vec<_>, Vec<_>) = self.0.iter().partition(|(x, _)| keep(*x));
        (Monomial(a), Monomial(b))
    }

    fn with_exponent(&self, a: Atom, k: i32) -> Monomial {
        let mut v: Vec<(Atom, i32)> = self.0.iter().copied().filter(|(b, _)| *b != a).collect();
        if k != 0 {
            v.push((a, k));
            v.sort();
        }
        Monomial(v)
    }
}

/// A coefficient with the magnitude of what went into it (for cancellation tests).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Coeff {
    value: f64,
    magnitude: f64,
}

/// Relative size below which a cancelled coefficient is rounding noise.
const CANCEL_TOL: f64 = 1e-12;

impl Coeff {
    fn new(value: f64) -> Coeff {
        Coeff { value, magnitude: value.abs() }
    }

    fn is_noise(self) -> bool {
        self.value.abs() <= CANCEL_TOL * self.magnitude
    }
}

/// How [`Poly::from_expr`] reduces and when it gives up.
#[derive(Clone, Copy, Debug)]
pub struct CanonOptions<'a> {
    /// First coordinate index `j` of each unit quaternion `q[j..j+4] = [qx, qy, qz, qs]`.
    pub unit_quaternions: &'a [usize],
    /// Abort when any intermediate polynomial exceeds this many terms.
    pub max_terms: usize,
}

impl Default for CanonOptions<'_> {
    fn default() -> Self {
        CanonOptions { unit_quaternions: &[], max_terms: 20_000 }
    }
}

/// Why an expression has no canonical [`Poly`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CanonError {
    /// An intermediate polynomial exceeded [`CanonOptions::max_terms`] (the value) terms.
    #[error("expansion exceeds {0} terms")]
    TooLarge(usize),
    /// The expression contains a square root.
    #[error("square roots are not polynomial")]
    Sqrt,
    /// A division by a sum.
    #[error("division by a non-monomial expression")]
    NonMonomialDivision,
    /// A negative power of `sin`, `cos` or a quaternion component.
    #[error("negative power of {0:?}, which has no Laurent form here")]
    NegativePower(Atom),
    /// `sin`/`cos` of an argument other than an integer combination of coordinates plus a constant.
    #[error("sin/cos of an argument that is not an integer combination of coordinates")]
    TrigArgument,
}

/// A sparse polynomial in canonical form (see the module docs).
#[derive(Clone, Debug, Default)]
pub struct Poly {
    terms: BTreeMap<Monomial, Coeff>,
    /// Largest coefficient magnitude that went into this polynomial: terms
    /// below `CANCEL_TOL` of it are rounding noise (e.g. `1e-16` entries of a
    /// numerically rotated axis, multiplied together).
    reference: f64,
}

/// Equal terms and coefficient values (the magnitude bookkeeping is not compared).
impl PartialEq for Poly {
    fn eq(&self, o: &Poly) -> bool {
        self.terms.len() == o.terms.len()
            && self.terms.iter().zip(&o.terms).all(|((ma, ca), (mb, cb))| ma == mb && ca.value == cb.value)
    }
}

/// The reduction rules and budget of one conversion.
struct Rules {
    /// `qs` coordinate index -> `[qx, qy, qz]` indices.
    quat_scalar: HashMap<u32, [u32; 3]>,
    /// All quaternion component indices.
    quat_member: Vec<u32>,
    max_terms: usize,
    /// Remaining monomial multiplications (cost guard against huge products).
    work: u64,
}

impl Rules {
    fn new(opts: &CanonOptions) -> Rules {
        let mut quat_scalar = HashMap::default();
        let mut quat_member = Vec::new();
        for &j in opts.unit_quaternions {
            let j = j as u32;
            quat_scalar.insert(j + 3, [j, j + 1, j + 2]);
            quat_member.extend([j, j + 1, j + 2, j + 3]);
        }
        Rules {
            quat_scalar,
            quat_member,
            max_terms: opts.max_terms,
            work: (opts.max_terms as u64).saturating_mul(2_000),
        }
    }

    fn allows_negative(&self, a: Atom) -> bool {
        match a {
            Atom::Param(_) => true,
            Atom::Sin(_) | Atom::Cos(_) => false,
            Atom::Sym(Sym::Q(i)) => !self.quat_member.contains(&i),
            Atom::Sym(_) => true,
        }
    }

    /// Rewrite one monomial into reduced monomials (`cos^2 = 1 - sin^2`, `qs^2 = 1 - |q_v|^2`).
    fn reduce(&self, m: Monomial, c: Coeff, out: &mut BTreeMap<Monomial, Coeff>) {
        let reducible = m.0.iter().find_map(|&(a, k)| match a {
            Atom::Cos(i) if k >= 2 => Some((a, k, vec![(1.0, Monomial::one()), (-1.0, Monomial::atom(Atom::Sin(i), 2))])),
            Atom::Sym(Sym::Q(i)) if k >= 2 => self.quat_scalar.get(&i).map(|v| {
                let mut r = vec![(1.0, Monomial::one())];
                r.extend(v.iter().map(|&j| (-1.0, Monomial::atom(Atom::Sym(Sym::Q(j)), 2))));
                (a, k, r)
            }),
            _ => None,
        });
        match reducible {
            None => add_to(out, m, c),
            Some((a, k, replacement)) => {
                let rest = m.with_exponent(a, k - 2);
                for (rc, rm) in replacement {
                    let c2 = Coeff { value: c.value * rc, magnitude: c.magnitude };
                    self.reduce(rest.mul(&rm), c2, out);
                }
            }
        }
    }
}

fn add_to(map: &mut BTreeMap<Monomial, Coeff>, m: Monomial, c: Coeff) {
    let e = map.entry(m).or_insert(Coeff { value: 0.0, magnitude: 0.0 });
    e.value += c.value;
    e.magnitude += c.magnitude;
}

impl Poly {
    /// The zero polynomial (no terms).
    pub fn zero() -> Poly {
        Poly::default()
    }

    /// The constant `c`.
    pub fn constant(c: f64) -> Poly {
        let mut p = Poly::zero();
        if c != 0.0 {
            p.terms.insert(Monomial::one(), Coeff::new(c));
            p.reference = c.abs();
        }
        p
    }

    fn noisy_constant(c: f64, magnitude: f64) -> Poly {
        Poly { terms: BTreeMap::from([(Monomial::one(), Coeff { value: c, magnitude })]), reference: magnitude }.cleaned()
    }

    /// `c m`.
    pub fn monomial(c: f64, m: Monomial) -> Poly {
        let mut p = Poly::zero();
        if c != 0.0 {
            p.terms.insert(m, Coeff::new(c));
            p.reference = c.abs();
        }
        p
    }

    /// Has every term cancelled?
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// No terms (the same as [`Poly::is_zero`]).
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Terms in canonical (monomial) order.
    pub fn terms(&self) -> impl Iterator<Item = (&Monomial, f64)> {
        self.terms.iter().map(|(m, c)| (m, c.value))
    }

    /// The constant value, if the polynomial is a constant.
    pub fn as_constant(&self) -> Option<f64> {
        match self.terms.len() {
            0 => Some(0.0),
            1 => self.terms.get(&Monomial::one()).map(|c| c.value),
            _ => None,
        }
    }

    fn cleaned(mut self) -> Poly {
        let floor = CANCEL_TOL * self.reference;
        self.terms.retain(|_, c| !c.is_noise() && c.value.abs() > floor);
        self
    }

    fn check(self, rules: &Rules) -> Result<Poly, CanonError> {
        if self.terms.len() > rules.max_terms {
            Err(CanonError::TooLarge(rules.max_terms))
        } else {
            Ok(self)
        }
    }

    /// `self + other` (no reduction needed: both are reduced).
    pub fn add(&self, other: &Poly) -> Poly {
        let mut out = self.terms.clone();
        for (m, c) in &other.terms {
            add_to(&mut out, m.clone(), *c);
        }
        Poly { terms: out, reference: self.reference.max(other.reference) }.cleaned()
    }

    /// `k self`.
    pub fn scale(&self, k: f64) -> Poly {
        if k == 0.0 {
            return Poly::zero();
        }
        let terms = self
            .terms
            .iter()
            .map(|(m, c)| (m.clone(), Coeff { value: c.value * k, magnitude: c.magnitude * k.abs() }))
            .collect();
        Poly { terms, reference: self.reference * k.abs() }
    }

    /// `self - other`.
    pub fn sub(&self, other: &Poly) -> Poly {
        self.add(&other.scale(-1.0))
    }

    fn mul_with(&self, other: &Poly, rules: &mut Rules) -> Result<Poly, CanonError> {
        let cost = (self.terms.len() as u64) * (other.terms.len() as u64);
        if cost > rules.work {
            return Err(CanonError::TooLarge(rules.max_terms));
        }
        rules.work -= cost;
        let mut out = BTreeMap::new();
        for (ma, ca) in &self.terms {
            for (mb, cb) in &other.terms {
                let c = Coeff { value: ca.value * cb.value, magnitude: ca.magnitude * cb.magnitude };
                rules.reduce(ma.mul(mb), c, &mut out);
            }
            if out.len() > rules.max_terms.saturating_mul(4) {
                return Err(CanonError::TooLarge(rules.max_terms));
            }
        }
        Poly { terms: out, reference: self.reference * other.reference }.cleaned().check(rules)
    }

    /// Product reduced with the trig identity only (no quaternion groups, no budget).
    pub fn mul(&self, other: &Poly) -> Poly {
        let mut rules = Rules::new(&CanonOptions { unit_quaternions: &[], max_terms: usize::MAX / 4096 });
        rules.work = u64::MAX;
        self.mul_with(other, &mut rules).unwrap_or_default()
    }

    /// Canonical form of `e`; `Err` when `e` is not a trig polynomial or grows too large.
    pub fn from_expr(ctx: &Ctx, e: Expr, opts: &CanonOptions) -> Result<Poly, CanonError> {
        let mut rules = Rules::new(opts);
        convert_all(ctx, &[e], &mut rules).pop().expect("one root, one result")
    }

    /// Canonical forms of several expressions, sharing work on common nodes
    /// (one budget for all; an error in one entry does not affect the others).
    pub fn from_exprs(ctx: &Ctx, es: &[Expr], opts: &CanonOptions) -> Vec<Result<Poly, CanonError>> {
        let mut rules = Rules::new(opts);
        rules.work = rules.work.saturating_mul(es.len().max(1) as u64);
        convert_all(ctx, es, &mut rules)
    }

    /// Back to the DAG: `sum coeff * prod atom^k`.
    pub fn to_expr(&self, ctx: &mut Ctx) -> Expr {
        let terms: Vec<Expr> = self.terms().map(|(m, c)| monomial_expr(ctx, c, m)).collect();
        ctx.sum(&terms)
    }

    /// Numeric value (tests, diagnostics).
    pub fn eval(&self, env: &Env) -> f64 {
        self.eval_parts(env, false)
    }

    /// Sum of the absolute values of everything that went into [`Poly::eval`]:
    /// the scale of its rounding error (an expanded polynomial can be far worse
    /// conditioned than the factored expression it came from).
    pub fn eval_magnitude(&self, env: &Env) -> f64 {
        self.eval_parts(env, true)
    }

    fn eval_parts(&self, env: &Env, magnitude: bool) -> f64 {
        let get = |s: Sym| {
            let (xs, i) = match s {
                Sym::Q(i) => (env.q, i),
                Sym::V(i) => (env.v, i),
                Sym::U(i) => (env.u, i),
                Sym::P(i) => (env.p, i),
                Sym::A(i) => (env.a, i),
            };
            xs.get(i as usize).copied().unwrap_or(f64::NAN)
        };
        self.terms
            .iter()
            .map(|(m, c)| {
                let c = if magnitude { c.magnitude } else { c.value };
                c * m
                    .factors()
                    .iter()
                    .map(|&(a, k)| {
                        let atom = match a {
                            Atom::Param(i) => get(Sym::P(i)),
                            Atom::Sin(i) => get(Sym::Q(i)).sin(),
                            Atom::Cos(i) => get(Sym::Q(i)).cos(),
                            Atom::Sym(s) => get(s),
                        };
                        if magnitude { atom.abs().powi(k) } else { atom.powi(k) }
                    })
                    .product::<f64>()
            })
            .sum()
    }
}

fn monomial_expr(ctx: &mut Ctx, c: f64, m: &Monomial) -> Expr {
    let mut fs = vec![ctx.num(c)];
    for &(a, k) in m.factors() {
        let base = match a {
            Atom::Param(i) => ctx.sym(Sym::P(i)),
            Atom::Sym(s) => ctx.sym(s),
            Atom::Sin(i) => {
                let q = ctx.sym(Sym::Q(i));
                ctx.sin(q)
            }
            Atom::Cos(i) => {
                let q = ctx.sym(Sym::Q(i));
                ctx.cos(q)
            }
        };
        fs.push(ctx.powi(base, k));
    }
    ctx.product(&fs)
}

/// Convert every node reachable from `roots` bottom up (ascending id is a
/// topological order, so no recursion and no stack-depth limit), dropping
/// each intermediate polynomial once its last parent has used it.
fn convert_all(ctx: &Ctx, roots: &[Expr], rules: &mut Rules) -> Vec<Result<Poly, CanonError>> {
    let order = ctx.reachable(roots);
    let mut pending_uses: HashMap<Expr, usize> = HashMap::default();
    for &e in &order {
        for &c in ctx.children(e) {
            *pending_uses.entry(c).or_insert(0) += 1;
        }
    }
    for &r in roots {
        *pending_uses.entry(r).or_insert(0) += 1;
    }
    let mut done: HashMap<Expr, Result<Poly, CanonError>> = HashMap::default();
    for &e in &order {
        // A failed child fails its parents (with the child's reason).
        let failed = ctx.children(e).iter().find_map(|c| done.get(c).and_then(|r| r.as_ref().err().cloned()));
        let result = match failed {
            Some(err) => Err(err),
            None => convert_node(ctx, e, rules, &done),
        };
        for &c in ctx.children(e) {
            if let Some(n) = pending_uses.get_mut(&c) {
                *n -= 1;
                if *n == 0 {
                    done.remove(&c);
                }
            }
        }
        done.insert(e, result);
    }
    roots.iter().map(|r| done.get(r).cloned().unwrap_or(Ok(Poly::zero()))).collect()
}

/// One node from its children's polynomials (all present and `Ok`).
fn convert_node(
    ctx: &Ctx,
    e: Expr,
    rules: &mut Rules,
    done: &HashMap<Expr, Result<Poly, CanonError>>,
) -> Result<Poly, CanonError> {
    let child = |c: &Expr| -> &Poly {
        match done.get(c) {
            Some(Ok(p)) => p,
            _ => unreachable!("children are converted first and failures propagate"),
        }
    };
    Ok(match ctx.node(e) {
        Node::Num(b) => Poly::constant(f64::from_bits(*b)),
        Node::Sym(s) => Poly::monomial(1.0, Monomial::atom(Atom::from_sym(*s), 1)),
        Node::Add(ts) => {
            let mut acc: BTreeMap<Monomial, Coeff> = BTreeMap::new();
            let mut reference: f64 = 0.0;
            for t in ts.iter() {
                reference = reference.max(child(t).reference);
                for (m, c) in &child(t).terms {
                    add_to(&mut acc, m.clone(), *c);
                }
                if acc.len() > rules.max_terms.saturating_mul(4) {
                    return Err(CanonError::TooLarge(rules.max_terms));
                }
            }
            Poly { terms: acc, reference }.cleaned().check(rules)?
        }
        Node::Mul(fs) => {
            let mut acc = Poly::constant(1.0);
            for f in fs.iter() {
                acc = acc.mul_with(child(f), rules)?;
            }
            acc
        }
        Node::Pow(b, k) => {
            let pb = child(b);
            if *k > 0 {
                power(pb, *k as u32, rules)?
            } else {
                let inv = invert_monomial(pb, rules)?;
                power(&inv, k.unsigned_abs(), rules)?
            }
        }
        Node::Sin(x) | Node::Cos(x) => {
            let (s, c) = sin_cos_of_linear(child(x), rules)?;
            if matches!(ctx.node(e), Node::Sin(_)) { s } else { c }
        }
        Node::Sqrt(_) => return Err(CanonError::Sqrt),
    })
}

fn power(p: &Poly, k: u32, rules: &mut Rules) -> Result<Poly, CanonError> {
    let mut result = Poly::constant(1.0);
    let mut base = p.clone();
    let mut k = k;
    while k > 0 {
        if k & 1 == 1 {
            result = result.mul_with(&base, rules)?;
        }
        k >>= 1;
        if k > 0 {
            base = base.mul_with(&base, rules)?;
        }
    }
    Ok(result)
}

/// `1 / (c m)` for a single-term polynomial whose atoms allow negative powers.
fn invert_monomial(p: &Poly, rules: &Rules) -> Result<Poly, CanonError> {
    let mut it = p.terms.iter();
    let (Some((m, c)), None) = (it.next(), it.next()) else {
        return Err(CanonError::NonMonomialDivision);
    };
    if let Some(&(a, _)) = m.factors().iter().find(|(a, k)| *k > 0 && !rules.allows_negative(*a)) {
        return Err(CanonError::NegativePower(a));
    }
    let inv = Monomial(m.factors().iter().map(|&(a, k)| (a, -k)).collect());
    Ok(Poly {
        terms: BTreeMap::from([(inv, Coeff { value: 1.0 / c.value, magnitude: 1.0 / c.value.abs() })]),
        reference: 1.0 / c.value.abs(),
    })
}

/// `(sin, cos)` of `c0 + sum n_i q_i` with integer `n_i` (angle addition).
fn sin_cos_of_linear(arg: &Poly, rules: &mut Rules) -> Result<(Poly, Poly), CanonError> {
    let mut s = Poly::zero();
    let mut c = Poly::constant(1.0);
    for (m, coeff) in arg.terms() {
        let (sk, ck) = match m.factors() {
            // sin and cos of a number carry an absolute error ~1e-16 of magnitude 1
            // (so cos(pi/2) cancels as noise).
            [] => (Poly::noisy_constant(coeff.sin(), 1.0), Poly::noisy_constant(coeff.cos(), 1.0)),
            [(Atom::Sym(Sym::Q(i)), 1)] => {
                let n = coeff.round();
                if (coeff - n).abs() > 1e-12 * coeff.abs().max(1.0) || n.abs() > 64.0 {
                    return Err(CanonError::TrigArgument);
                }
                multiple_angle(*i, n as i32, rules)?
            }
            _ => return Err(CanonError::TrigArgument),
        };
        // sin(a + b) = sin a cos b + cos a sin b; cos(a + b) = cos a cos b - sin a sin b
        let s_new = s.mul_with(&ck, rules)?.add(&c.mul_with(&sk, rules)?);
        let c_new = c.mul_with(&ck, rules)?.sub(&s.mul_with(&sk, rules)?);
        s = s_new.check(rules)?;
        c = c_new.check(rules)?;
    }
    Ok((s, c))
}

/// `(sin n q_i, cos n q_i)` by repeated angle addition.
fn multiple_angle(i: u32, n: i32, rules: &mut Rules) -> Result<(Poly, Poly), CanonError> {
    let s1 = Poly::monomial(1.0, Monomial::atom(Atom::Sin(i), 1));
    let c1 = Poly::monomial(1.0, Monomial::atom(Atom::Cos(i), 1));
    let (mut s, mut c) = (Poly::zero(), Poly::constant(1.0));
    for _ in 0..n.unsigned_abs() {
        let s_new = s.mul_with(&c1, rules)?.add(&c.mul_with(&s1, rules)?);
        let c_new = c.mul_with(&c1, rules)?.sub(&s.mul_with(&s1, rules)?);
        s = s_new;
        c = c_new;
    }
    if n < 0 {
        s = s.scale(-1.0); // sin(-x) = -sin x
    }
    Ok((s, c))
}

impl Ctx {
    /// Is `e` identically zero under the trig and unit-quaternion identities?
    /// `None` when it cannot be decided (not a trig polynomial, or too large).
    pub fn is_exact_zero(&self, e: Expr, opts: &CanonOptions) -> Option<bool> {
        if self.is_zero(e) {
            return Some(true);
        }
        Poly::from_expr(self, e, opts).ok().map(|p| p.is_zero())
    }

    /// Are `a` and `b` equal under the trig and unit-quaternion identities?
    /// (Their difference canonicalises to zero; `None`: undecided.)
    pub fn trig_equal(&mut self, a: Expr, b: Expr, opts: &CanonOptions) -> Option<bool> {
        if a == b {
            return Some(true);
        }
        let d = self.sub(a, b);
        self.is_exact_zero(d, opts)
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;

    fn q(c: &mut Ctx, i: u32) -> Expr {
        c.sym(Sym::Q(i))
    }

    fn canon(c: &Ctx, e: Expr) -> Poly {
        Poly::from_expr(c, e, &CanonOptions::default()).expect("representable")
    }

    #[test]
    fn pythagorean_identity_reduces_to_one() {
        let mut c = Ctx::new();
        let q0 = q(&mut c, 0);
        let s = c.sin(q0);
        let co = c.cos(q0);
        let s2 = c.powi(s, 2);
        let c2 = c.powi(co, 2);
        let e = c.add(s2, c2);
        assert_eq!(canon(&c, e).as_constant(), Some(1.0));
        // cos^2 is rewritten as 1 - sin^2 (the canonical choice), cos^3 as cos - cos sin^2.
        let one = c.one();
        let alt = c.sub(one, s2);
        assert_eq!(canon(&c, c2), canon(&c, alt));
        let c3 = c.powi(co, 3);
        let p = canon(&c, c3);
        assert!(p.terms().all(|(m, _)| m.exponent(Atom::Cos(0)) <= 1));
        assert_eq!(p.len(), 2);
        // A mixed product: sin^2 q0 cos^2 q1 + cos^2 q0 cos^2 q1 + sin^2 q1 = 1.
        let q1 = q(&mut c, 1);
        let s1 = c.sin(q1);
        let c1 = c.cos(q1);
        let s12 = c.powi(s1, 2);
        let c12 = c.powi(c1, 2);
        let a = c.mul(s2, c12);
        let b = c.mul(c2, c12);
        let e = c.sum(&[a, b, s12]);
        assert_eq!(c.is_exact_zero(e, &CanonOptions::default()), Some(false));
        let e1 = c.sub(e, one);
        assert_eq!(c.is_exact_zero(e1, &CanonOptions::default()), Some(true));
    }

    #[test]
    fn angle_addition_expands_sums_of_coordinates() {
        let mut c = Ctx::new();
        let (q0, q1) = (q(&mut c, 0), q(&mut c, 1));
        let sum = c.add(q0, q1);
        let lhs = c.sin(sum);
        let (s0, c0, s1, c1) = (c.sin(q0), c.cos(q0), c.sin(q1), c.cos(q1));
        let a = c.mul(s0, c1);
        let b = c.mul(c0, s1);
        let rhs = c.add(a, b);
        let opts = CanonOptions::default();
        assert_eq!(c.trig_equal(lhs, rhs, &opts), Some(true));
        assert_eq!(c.trig_equal(lhs, a, &opts), Some(false));
        // cos(2 q) = 1 - 2 sin^2 q
        let two_q = c.scale(2.0, q0);
        let cos2 = c.cos(two_q);
        let s02 = c.powi(s0, 2);
        let m = c.scale(-2.0, s02);
        let one = c.one();
        let rhs = c.add(one, m);
        assert_eq!(c.trig_equal(cos2, rhs, &opts), Some(true));
        // cos(q0 - q1 + pi/2) = -sin(q0 - q1): a numeric offset, and cos(pi/2) ~ 6e-17 cancels.
        let diff = c.sub(q0, q1);
        let half_pi = c.num(std::f64::consts::FRAC_PI_2);
        let shifted = c.add(diff, half_pi);
        let lhs = c.cos(shifted);
        let sd = c.sin(diff);
        let rhs = c.neg(sd);
        assert_eq!(c.trig_equal(lhs, rhs, &opts), Some(true));
        // sin(3 q) = 3 sin q - 4 sin^3 q
        let three_q = c.scale(3.0, q0);
        let s3 = c.sin(three_q);
        let s0_3 = c.powi(s0, 3);
        let t1 = c.scale(3.0, s0);
        let t2 = c.scale(-4.0, s0_3);
        let rhs = c.add(t1, t2);
        assert_eq!(c.trig_equal(s3, rhs, &opts), Some(true));
    }

    #[test]
    fn unit_quaternion_norm_is_used_only_when_declared() {
        let mut c = Ctx::new();
        // q[2..6] is a quaternion after two other coordinates.
        let quat = [2, 3, 4, 5].map(|i| q(&mut c, i));
        let r = c.quat_matrix(quat);
        let rt = c.transpose(&r);
        let rrt = c.mat_mul(&r, &rt);
        let unit = CanonOptions { unit_quaternions: &[2], ..Default::default() };
        let none = CanonOptions::default();
        let mut nonzero_without_norm = 0;
        for i in 0..3 {
            for j in 0..3 {
                let id = if i == j { c.one() } else { c.zero() };
                let d = c.sub(rrt[i][j], id);
                assert_eq!(c.is_exact_zero(d, &unit), Some(true), "entry {i}{j}");
                if c.is_exact_zero(d, &none) == Some(false) {
                    nonzero_without_norm += 1;
                }
            }
        }
        // Without the norm the diagonal is not 1 (off-diagonals vanish for any quaternion).
        assert!(nonzero_without_norm >= 3);
        // qs^2 never survives reduction.
        let e = c.powi(quat[3], 2);
        let p = Poly::from_expr(&c, e, &unit).unwrap();
        assert_eq!(p.len(), 4);
        assert!(p.terms().all(|(m, _)| m.exponent(Atom::Sym(Sym::Q(5))) == 0));
    }

    #[test]
    fn rodrigues_rotation_is_orthogonal_exactly() {
        let mut c = Ctx::new();
        let a = q(&mut c, 0);
        for axis in [[0.6, 0.0, 0.8], [1.0 / 3.0, 2.0 / 3.0, -2.0 / 3.0], [0.0, 0.0, 1.0]] {
            let r = c.axis_angle_matrix(axis, a);
            let rt = c.transpose(&r);
            let rrt = c.mat_mul(&r, &rt);
            for i in 0..3 {
                for j in 0..3 {
                    let id = if i == j { c.one() } else { c.zero() };
                    let d = c.sub(rrt[i][j], id);
                    assert_eq!(c.is_exact_zero(d, &CanonOptions::default()), Some(true), "{axis:?} {i}{j}");
                }
            }
            // R(a) R(b) = R(a + b) about the same axis (angle addition).
            let b = q(&mut c, 1);
            let rb = c.axis_angle_matrix(axis, b);
            let rab = c.mat_mul(&r, &rb);
            let ab = c.add(a, b);
            let r_sum = c.axis_angle_matrix(axis, ab);
            for i in 0..3 {
                for j in 0..3 {
                    assert_eq!(c.trig_equal(rab[i][j], r_sum[i][j], &CanonOptions::default()), Some(true));
                }
            }
        }
    }

    #[test]
    fn laurent_monomials_and_unrepresentable_forms() {
        let mut c = Ctx::new();
        let (m, l) = (c.sym(Sym::P(0)), c.sym(Sym::P(1)));
        let q0 = q(&mut c, 0);
        let opts = CanonOptions::default();
        // (m l + m q) / m = l + q
        let ml = c.mul(m, l);
        let mq = c.mul(m, q0);
        let num = c.add(ml, mq);
        let e = c.div(num, m);
        let lq = c.add(l, q0);
        assert_eq!(c.trig_equal(e, lq, &opts), Some(true));
        // 1 / (m l^2) is a single Laurent monomial.
        let l2 = c.powi(l, 2);
        let den = c.mul(m, l2);
        let one = c.one();
        let inv = c.div(one, den);
        let p = Poly::from_expr(&c, inv, &opts).unwrap();
        let (mono, coeff) = p.terms().next().unwrap();
        assert_eq!((mono.exponent(Atom::Param(0)), mono.exponent(Atom::Param(1)), coeff), (-1, -2, 1.0));
        // Division by a sum, sqrt, division by sin, trig of non-linear arguments: not representable.
        let sum = c.add(m, l);
        let e = c.div(one, sum);
        assert_eq!(Poly::from_expr(&c, e, &opts), Err(CanonError::NonMonomialDivision));
        let e = c.sqrt(m);
        assert_eq!(Poly::from_expr(&c, e, &opts), Err(CanonError::Sqrt));
        let s = c.sin(q0);
        let e = c.div(one, s);
        assert_eq!(Poly::from_expr(&c, e, &opts), Err(CanonError::NegativePower(Atom::Sin(0))));
        let q2 = c.powi(q0, 2);
        let e = c.sin(q2);
        assert_eq!(Poly::from_expr(&c, e, &opts), Err(CanonError::TrigArgument));
        let half = c.scale(0.5, q0);
        let e = c.cos(half);
        assert_eq!(Poly::from_expr(&c, e, &opts), Err(CanonError::TrigArgument));
        assert_eq!(c.is_exact_zero(e, &opts), None);
    }

    #[test]
    fn rounding_noise_cancels_but_real_terms_stay() {
        let mut c = Ctx::new();
        let m = c.sym(Sym::P(0));
        let q0 = q(&mut c, 0);
        let (s, co) = (c.sin(q0), c.cos(q0));
        let (s2, c2) = (c.powi(s, 2), c.powi(co, 2));
        // 0.1 m + 0.2 m cos^2 q + 0.2 m sin^2 q - 0.3 m: the constant part cancels to
        // 0.1 + 0.2 - 0.3 = 5.6e-17 only after cos^2 = 1 - sin^2, i.e. inside the canonical form.
        let a = c.scale(0.1, m);
        let k = c.num(0.2);
        let b = c.product(&[k, m, c2]);
        let d = c.product(&[k, m, s2]);
        let e0 = c.scale(-0.3, m);
        let e = c.sum(&[a, b, d, e0]);
        assert_eq!(c.is_exact_zero(e, &CanonOptions::default()), Some(true));
        // A genuinely small coefficient is not noise.
        let small = c.scale(1e-20, m);
        assert_eq!(c.is_exact_zero(small, &CanonOptions::default()), Some(false));
    }

    #[test]
    fn expansion_is_capped() {
        let mut c = Ctx::new();
        let qs: Vec<Expr> = (0..10).map(|i| q(&mut c, i)).collect();
        let s = c.sum(&qs);
        let e = c.powi(s, 6); // 5005 terms
        let small = CanonOptions { max_terms: 1000, ..Default::default() };
        assert_eq!(Poly::from_expr(&c, e, &small), Err(CanonError::TooLarge(1000)));
        assert_eq!(c.is_exact_zero(e, &small), None);
        let p = Poly::from_expr(&c, e, &CanonOptions { max_terms: 10_000, ..Default::default() }).unwrap();
        assert_eq!(p.len(), 5005);
    }

    #[test]
    fn to_expr_round_trips() {
        let mut c = Ctx::new();
        let (q0, q1, m) = (q(&mut c, 0), q(&mut c, 1), c.sym(Sym::P(0)));
        let sum = c.add(q0, q1);
        let s = c.sin(sum);
        let co = c.cos(q0);
        let inv = c.powi(m, -1);
        let e0 = c.product(&[s, co, inv]);
        let v = c.sym(Sym::V(0));
        let e = c.add(e0, v);
        let p = canon(&c, e);
        let back = p.to_expr(&mut c);
        assert_eq!(canon(&c, back), p);
        let env = Env { q: &[0.4, -1.1], p: &[2.5], v: &[0.7], ..Default::default() };
        let want = c.eval(e, &env);
        assert!((c.eval(back, &env) - want).abs() < 1e-14);
        assert!((p.eval(&env) - want).abs() < 1e-14);
    }
}
