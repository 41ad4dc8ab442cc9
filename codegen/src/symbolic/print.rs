//! How a node reads as infix, in one place, and the text and LaTeX printers
//! built on it.
//!
//! [`infix`] describes one node in terms of its children: a sum of signed
//! terms (`a - 2*b`), a product with a numerator and a denominator
//! (`a*b / (c*d)`), a function call. Every printer walks these descriptions:
//! the plain-text printer ([`Ctx::display`]), LaTeX ([`Ctx::latex`]), the
//! straight-line program as text ([`super::Program::to_text`]) and the Rust
//! token emitter (`emit::rust`). Which children are *named* (a temporary of
//! a [`super::Program`], printed by name) and which are inlined is decided by
//! the caller through the `named` predicate.
//!
//! Conventions of the description:
//! - a coefficient `-1` is a sign, never a multiplication;
//! - a term with a negative coefficient in a sum is a subtraction, and the
//!   first printed term of a sum is a positive one when there is one;
//! - a factor `x^-k` of a product goes to the denominator;
//! - a factor `x^k` keeps its exponent ([`Factor::exp`]); the Rust emitter
//!   prints `x * x` for `exp == 2` and `x.powi(k)` otherwise (a
//!   [`super::Program`] names every compound base of a power, so `x` is a
//!   name or a leaf there).

use std::collections::{BTreeMap, HashMap};

use crate::number_format::human;

use super::canonical::{Atom, CanonOptions, Monomial, Poly};
use super::cse::{CseOptions, Program};
use super::expr::{Ctx, Expr, Node, Sym};

/// The sign of a term in a sum, or of a product standing alone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sign {
    /// `+` (or no sign on a first term).
    Plus,
    /// `-`.
    Minus,
}

impl Sign {
    fn of(c: f64) -> Sign {
        if c < 0.0 { Sign::Minus } else { Sign::Plus }
    }

    /// Is this [`Sign::Minus`]?
    pub fn is_minus(self) -> bool {
        self == Sign::Minus
    }
}

/// `base^exp` with `exp >= 1`; `base` is printed as an operand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Factor {
    /// The base, printed as an operand.
    pub base: Expr,
    /// The exponent, >= 1.
    pub exp: u32,
}

/// The factors of a numerator or denominator (a few, held inline).
pub type Factors = smallvec::SmallVec<[Factor; 4]>;

/// `coeff * num[0] * num[1] ... / (den[0] * den[1] ...)` with `coeff > 0`.
///
/// `coeff` is printed when it is not 1 or when `num` is empty (`1 / x`, `3`).
#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    /// The coefficient's magnitude (> 0; the sign is the term's [`Sign`]).
    pub coeff: f64,
    /// Factors of the numerator.
    pub num: Factors,
    /// Factors of the denominator (from negative exponents).
    pub den: Factors,
}

impl Term {
    /// Is the coefficient printed (`2*x`, `1/x`, `3`) or implicit (`x`)?
    pub fn shows_coeff(&self) -> bool {
        self.coeff != 1.0 || self.num.is_empty()
    }
}

/// A function of one argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func {
    /// `sin` (radians).
    Sin,
    /// `cos` (radians).
    Cos,
    /// Square root.
    Sqrt,
}

impl Func {
    /// `sin`, `cos` or `sqrt`: the Rust method, libm function and LaTeX macro name.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Sqrt => "sqrt",
        }
    }
}

/// How one node reads as infix, in terms of child expressions.
#[derive(Clone, Debug, PartialEq)]
pub enum Infix {
    /// A numeric constant.
    Num(f64),
    /// A free symbol.
    Sym(Sym),
    /// `±t0 ± t1 ± ...` (>= 2 terms; the first is `Plus` unless all are `Minus`).
    Sum(Vec<(Sign, Term)>),
    /// A product, power or negation standing alone (`-x` is `Product(Minus, x)`).
    Product(Sign, Term),
    /// `f(x)` of a child `x`.
    Call(Func, Expr),
}

/// A child as a printer meets it: a literal, a leaf, a name, or a node to inline.
#[derive(Clone, Debug, PartialEq)]
pub enum Operand {
    /// A numeric constant.
    Num(f64),
    /// A free symbol.
    Sym(Sym),
    /// A node printed by its name (e.g. a temporary of a program).
    Named(Expr),
    /// A node printed inline, described by its [`Infix`].
    Inline(Infix),
}

/// Classify child `e`: literals and leaves first, then `named`, else inline.
pub fn operand(ctx: &Ctx, e: Expr, named: &dyn Fn(Expr) -> bool) -> Operand {
    match ctx.node(e) {
        Node::Num(b) => Operand::Num(f64::from_bits(*b)),
        Node::Sym(s) => Operand::Sym(*s),
        _ if named(e) => Operand::Named(e),
        _ => Operand::Inline(infix(ctx, e, named)),
    }
}

/// Describe node `e` (its own structure; `named` only decides whether its
/// children are decomposed further, e.g. a named `x^-1` stays a factor).
pub fn infix(ctx: &Ctx, e: Expr, named: &dyn Fn(Expr) -> bool) -> Infix {
    match ctx.node(e) {
        Node::Num(b) => Infix::Num(f64::from_bits(*b)),
        Node::Sym(s) => Infix::Sym(*s),
        Node::Add(ts) => {
            let mut terms: Vec<(Sign, Term)> = ts.iter().map(|&t| signed_term(ctx, t, named)).collect();
            if let Some(i) = terms.iter().position(|(s, _)| *s == Sign::Plus) {
                let first = terms.remove(i);
                terms.insert(0, first);
            }
            Infix::Sum(terms)
        }
        Node::Mul(_) | Node::Pow(..) => {
            let (s, t) = product_term(ctx, e, named);
            Infix::Product(s, t)
        }
        Node::Sin(x) => Infix::Call(Func::Sin, *x),
        Node::Cos(x) => Infix::Call(Func::Cos, *x),
        Node::Sqrt(x) => Infix::Call(Func::Sqrt, *x),
    }
}

/// A term of a sum: a named or leaf child is one factor, a product is decomposed.
fn signed_term(ctx: &Ctx, t: Expr, named: &dyn Fn(Expr) -> bool) -> (Sign, Term) {
    match ctx.node(t) {
        Node::Num(b) => {
            let c = f64::from_bits(*b);
            (Sign::of(c), Term { coeff: c.abs(), num: Factors::new(), den: Factors::new() })
        }
        Node::Mul(_) | Node::Pow(..) if !named(t) => product_term(ctx, t, named),
        _ => {
            (Sign::Plus, Term { coeff: 1.0, num: smallvec::smallvec![Factor { base: t, exp: 1 }], den: Factors::new() })
        }
    }
}

/// Decompose a `Mul` or `Pow` node into sign, coefficient, numerator and denominator.
fn product_term(ctx: &Ctx, e: Expr, named: &dyn Fn(Expr) -> bool) -> (Sign, Term) {
    let mut term = Term { coeff: 1.0, num: Factors::new(), den: Factors::new() };
    let mut sign = Sign::Plus;
    let push = |term: &mut Term, f: Expr| match ctx.node(f) {
        Node::Pow(base, k) if !named(f) => {
            let factor = Factor { base: *base, exp: k.unsigned_abs() };
            if *k > 0 { term.num.push(factor) } else { term.den.push(factor) }
        }
        _ => term.num.push(Factor { base: f, exp: 1 }),
    };
    match ctx.node(e) {
        Node::Mul(fs) => {
            for &f in fs.iter() {
                if let Some(c) = ctx.as_num(f) {
                    sign = Sign::of(c);
                    term.coeff = c.abs();
                } else {
                    push(&mut term, f);
                }
            }
        }
        Node::Pow(base, k) => {
            let factor = Factor { base: *base, exp: k.unsigned_abs() };
            if *k > 0 { term.num.push(factor) } else { term.den.push(factor) }
        }
        _ => push(&mut term, e),
    }
    (sign, term)
}

// ---- printers ----------------------------------------------------------------

/// Output flavour of [`Printer`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flavor {
    /// `2*m1*l1*cos(q[1]) - x^2/(a + b)`.
    Text,
    /// `2 m_{1} l_{1} \cos q_{1} - \frac{x^{2}}{a + b}`.
    Latex,
}

/// Where an operand stands, deciding parentheses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pos {
    /// Whole expression or a term of a sum.
    Top,
    /// A factor of a product.
    Factor,
    /// Base of a power or a lone denominator: anything compound is wrapped.
    Base,
    /// Argument of a function.
    Arg,
}

/// A text or LaTeX printer over [`Infix`] descriptions.
pub struct Printer<'a> {
    /// The arena the printed expressions live in.
    pub ctx: &'a Ctx,
    /// Text or LaTeX.
    pub flavor: Flavor,
    /// Display name of a leaf.
    pub leaf: &'a dyn Fn(Sym) -> String,
    /// Name of a node printed by name (`None`: inline it).
    pub named: &'a dyn Fn(Expr) -> Option<String>,
}

/// Default text name of a leaf: `q[0]`, `v[0]`, `u[0]`, `p[0]`, `vdot[0]`.
pub fn default_text_name(s: Sym) -> String {
    match s {
        Sym::Q(i) => format!("q[{i}]"),
        Sym::V(i) => format!("v[{i}]"),
        Sym::U(i) => format!("u[{i}]"),
        Sym::P(i) => format!("p[{i}]"),
        Sym::A(i) => format!("vdot[{i}]"),
    }
}

/// Default LaTeX name of a leaf: `q_{0}`, `v_{0}`, `u_{0}`, `p_{0}`, `\dot{v}_{0}`.
pub fn default_latex_name(s: Sym) -> String {
    match s {
        Sym::Q(i) => format!("q_{{{i}}}"),
        Sym::V(i) => format!("v_{{{i}}}"),
        Sym::U(i) => format!("u_{{{i}}}"),
        Sym::P(i) => format!("p_{{{i}}}"),
        Sym::A(i) => format!("\\dot{{v}}_{{{i}}}"),
    }
}

/// A number as people read it: [`human`]'s digits (at most
/// [`SIGNIFICANT_DIGITS`](crate::number_format::SIGNIFICANT_DIGITS)
/// significant digits, exponent form for very large or small magnitudes),
/// in LaTeX with the exponent as `1.5 \cdot 10^{-7}`. Printed equations are
/// read, never parsed back; emitted Rust keeps exact round-trip literals
/// (`float_lit` in `emit::rust`).
pub(crate) fn format_num(x: f64, flavor: Flavor) -> String {
    let s = human(x);
    match flavor {
        Flavor::Text => s,
        Flavor::Latex => match s.split_once('e') {
            Some((m, e)) => format!("{m} \\cdot 10^{{{e}}}"),
            None => s,
        },
    }
}

impl Printer<'_> {
    fn is_named(&self, e: Expr) -> bool {
        (self.named)(e).is_some()
    }

    /// Print node `e` as a whole (a named `e` is still printed by its own structure).
    pub fn node(&self, e: Expr) -> String {
        let mut out = String::new();
        let d = infix(self.ctx, e, &|x| self.is_named(x));
        self.infix(&d, Pos::Top, &mut out);
        out
    }

    /// Print `e` as an operand: by name if named, else inline.
    pub fn expr(&self, e: Expr) -> String {
        let mut out = String::new();
        self.operand(e, Pos::Top, &mut out);
        out
    }

    fn operand(&self, e: Expr, pos: Pos, out: &mut String) {
        match self.ctx.node(e) {
            Node::Num(b) => self.num(f64::from_bits(*b), pos, out),
            Node::Sym(s) => out.push_str(&(self.leaf)(*s)),
            _ => match (self.named)(e) {
                Some(name) => out.push_str(&name),
                None => {
                    let d = infix(self.ctx, e, &|x| self.is_named(x));
                    self.infix(&d, pos, out);
                }
            },
        }
    }

    fn num(&self, x: f64, pos: Pos, out: &mut String) {
        let s = format_num(x, self.flavor);
        if x < 0.0 && pos != Pos::Top && pos != Pos::Arg {
            self.paren(&s, out);
        } else {
            out.push_str(&s);
        }
    }

    fn paren(&self, inner: &str, out: &mut String) {
        match self.flavor {
            Flavor::Text => {
                out.push('(');
                out.push_str(inner);
                out.push(')');
            }
            Flavor::Latex => {
                out.push_str("\\left(");
                out.push_str(inner);
                out.push_str("\\right)");
            }
        }
    }

    fn infix(&self, d: &Infix, pos: Pos, out: &mut String) {
        match d {
            Infix::Num(x) => self.num(*x, pos, out),
            Infix::Sym(s) => out.push_str(&(self.leaf)(*s)),
            Infix::Sum(terms) => {
                let mut s = String::new();
                for (i, (sign, t)) in terms.iter().enumerate() {
                    match (i, sign) {
                        (0, Sign::Plus) => {}
                        (0, Sign::Minus) => s.push('-'),
                        (_, Sign::Plus) => s.push_str(" + "),
                        (_, Sign::Minus) => s.push_str(" - "),
                    }
                    self.term(t, &mut s);
                }
                if matches!(pos, Pos::Factor | Pos::Base) {
                    self.paren(&s, out);
                } else {
                    out.push_str(&s);
                }
            }
            Infix::Product(sign, t) => {
                let mut s = String::new();
                if sign.is_minus() {
                    s.push('-');
                }
                self.term(t, &mut s);
                let wrap = match pos {
                    Pos::Top | Pos::Arg => false,
                    Pos::Factor => sign.is_minus() || !t.den.is_empty(),
                    Pos::Base => true,
                };
                if wrap { self.paren(&s, out) } else { out.push_str(&s) }
            }
            Infix::Call(f, x) => self.call(*f, *x, None, out),
        }
    }

    /// `sin(x)`, `\sin q_{1}`, `\sin^{2} q_{1}`, `\sqrt{x}`.
    fn call(&self, f: Func, x: Expr, power: Option<u32>, out: &mut String) {
        match self.flavor {
            Flavor::Text => {
                out.push_str(f.name());
                out.push('(');
                self.operand(x, Pos::Arg, out);
                out.push(')');
                if let Some(k) = power {
                    out.push_str(&format!("^{k}"));
                }
            }
            Flavor::Latex => {
                let mut arg = String::new();
                self.operand(x, Pos::Arg, &mut arg);
                if f == Func::Sqrt {
                    out.push_str(&format!("\\sqrt{{{arg}}}"));
                    if let Some(k) = power {
                        out.push_str(&format!("^{{{k}}}"));
                    }
                    return;
                }
                out.push('\\');
                out.push_str(f.name());
                if let Some(k) = power {
                    out.push_str(&format!("^{{{k}}}"));
                }
                let simple = matches!(self.ctx.node(x), Node::Sym(_)) || self.is_named(x);
                if simple {
                    out.push(' ');
                    out.push_str(&arg);
                } else {
                    self.paren(&arg, out);
                }
            }
        }
    }

    fn factor(&self, f: &Factor, out: &mut String) {
        if f.exp == 1 {
            self.operand(f.base, Pos::Factor, out);
            return;
        }
        // sin(x)^2 reads as \sin^{2} x in LaTeX.
        if !self.is_named(f.base)
            && let Infix::Call(func, x) = infix(self.ctx, f.base, &|e| self.is_named(e))
            && (func != Func::Sqrt || self.flavor == Flavor::Text)
        {
            self.call(func, x, Some(f.exp), out);
            return;
        }
        self.operand(f.base, Pos::Base, out);
        match self.flavor {
            Flavor::Text => out.push_str(&format!("^{}", f.exp)),
            Flavor::Latex => out.push_str(&format!("^{{{}}}", f.exp)),
        }
    }

    fn factors(&self, coeff: Option<f64>, fs: &[Factor], out: &mut String) {
        let sep = match self.flavor {
            Flavor::Text => "*",
            Flavor::Latex => " ",
        };
        let mut first = true;
        if let Some(c) = coeff {
            out.push_str(&format_num(c, self.flavor));
            first = false;
        }
        for f in fs {
            if !first {
                out.push_str(sep);
            }
            first = false;
            self.factor(f, out);
        }
    }

    fn term(&self, t: &Term, out: &mut String) {
        let coeff = t.shows_coeff().then_some(t.coeff);
        match self.flavor {
            Flavor::Text => {
                self.factors(coeff, &t.num, out);
                if t.den.is_empty() {
                    return;
                }
                out.push('/');
                if let [single] = t.den.as_slice() {
                    if single.exp == 1 {
                        self.operand(single.base, Pos::Base, out);
                    } else {
                        self.factor(single, out);
                    }
                } else {
                    let mut d = String::new();
                    self.factors(None, &t.den, &mut d);
                    self.paren(&d, out);
                }
            }
            Flavor::Latex => {
                if t.den.is_empty() {
                    self.factors(coeff, &t.num, out);
                    return;
                }
                let mut n = String::new();
                self.factors(coeff, &t.num, &mut n);
                let mut d = String::new();
                self.factors(None, &t.den, &mut d);
                out.push_str(&format!("\\frac{{{n}}}{{{d}}}"));
            }
        }
    }
}

impl Ctx {
    /// Plain-text infix form of `e` (debugging, `eomgen show`), fully inlined,
    /// with leaves named `q[0]`, `v[0]`, `u[0]`, `p[0]`, `vdot[0]`.
    pub fn display(&self, e: Expr) -> String {
        self.display_with(e, &default_text_name)
    }

    /// Plain-text infix form of `e` with caller-chosen leaf names.
    ///
    /// A DAG whose fully inlined form would be large or deep (shared nodes
    /// repeat when inlined) is printed as the expression over named
    /// intermediates followed by `where` lines instead.
    pub fn display_with(&self, e: Expr, leaf: &dyn Fn(Sym) -> String) -> String {
        const MAX_INLINE_NODES: u64 = 400;
        const MAX_INLINE_DEPTH: u32 = 40;
        let (size, depth) = self.inline_extent(e);
        if size <= MAX_INLINE_NODES && depth <= MAX_INLINE_DEPTH {
            return Printer { ctx: self, flavor: Flavor::Text, leaf, named: &|_| None }.expr(e);
        }
        let opts = CseOptions { temp_prefix: "w".into(), max_inline_ops: 24, max_inline_depth: 6, ..CseOptions::default() };
        let program = Program::with_options(self, &[e], &opts);
        let named = |x: Expr| program.name_of(x).map(str::to_owned);
        let p = Printer { ctx: self, flavor: Flavor::Text, leaf, named: &named };
        let mut out = p.expr(e);
        out.push_str("\nwhere");
        for t in &program.temps {
            out.push_str(&format!("\n  {} = {}", t.name, p.node(t.expr)));
        }
        out
    }

    /// Node count (saturating) and depth of the fully inlined tree of `e`.
    fn inline_extent(&self, e: Expr) -> (u64, u32) {
        let order = self.reachable(&[e]);
        let mut extent: HashMap<Expr, (u64, u32)> = HashMap::with_capacity(order.len());
        for &n in &order {
            let (mut size, mut depth) = (1u64, 0u32);
            for c in self.children(n) {
                let (s, d) = extent[c];
                size = size.saturating_add(s);
                depth = depth.max(d + 1);
            }
            extent.insert(n, (size, depth));
        }
        extent[&e]
    }

    /// LaTeX form of `e`, fully inlined, with caller-chosen leaf names
    /// (e.g. [`default_latex_name`]).
    pub fn latex(&self, e: Expr, leaf: &dyn Fn(Sym) -> String) -> String {
        Printer { ctx: self, flavor: Flavor::Latex, leaf, named: &|_| None }.expr(e)
    }
}

// ---- equations as a person would write them -----------------------------------


/// Display names of a symbol: `(text, latex)`, e.g. `("m2", "m_{2}")`.
pub type SymNames<'a> = &'a dyn Fn(Sym) -> (String, String);

/// Default `(text, latex)` names: [`default_text_name`], [`default_latex_name`].
pub fn default_names(s: Sym) -> (String, String) {
    (default_text_name(s), default_latex_name(s))
}

fn sym_name(names: SymNames, flavor: Flavor, s: Sym) -> String {
    let (t, l) = names(s);
    match flavor {
        Flavor::Text => t,
        Flavor::Latex => l,
    }
}

/// `m2^2`, `sin(q[1])^2`, `\sin^{2} q_{1}`, `l_{1}^{2}` for `|k|`.
fn atom_power(flavor: Flavor, a: Atom, k: u32, names: SymNames) -> String {
    let pow = |base: String| match (k, flavor) {
        (1, _) => base,
        (_, Flavor::Text) => format!("{base}^{k}"),
        (_, Flavor::Latex) => format!("{base}^{{{k}}}"),
    };
    let trig = |f: &str, i: u32| {
        let q = sym_name(names, flavor, Sym::Q(i));
        match (flavor, k) {
            (Flavor::Text, 1) => format!("{f}({q})"),
            (Flavor::Text, _) => format!("{f}({q})^{k}"),
            (Flavor::Latex, 1) => format!("\\{f} {q}"),
            (Flavor::Latex, _) => format!("\\{f}^{{{k}}} {q}"),
        }
    };
    match a {
        Atom::Param(i) => pow(sym_name(names, flavor, Sym::P(i))),
        Atom::Sym(s) => pow(sym_name(names, flavor, s)),
        Atom::Sin(i) => trig("sin", i),
        Atom::Cos(i) => trig("cos", i),
    }
}

/// `coeff * num... / (den...)` from already printed pieces.
fn product_text(flavor: Flavor, coeff: Option<f64>, num: &[String], den: &[String]) -> String {
    let sep = if flavor == Flavor::Text { "*" } else { " " };
    let mut n: Vec<String> = coeff.map(|c| format_num(c, flavor)).into_iter().collect();
    n.extend(num.iter().cloned());
    if n.is_empty() {
        n.push("1".into());
    }
    let n = n.join(sep);
    if den.is_empty() {
        return n;
    }
    let d = den.join(sep);
    match flavor {
        Flavor::Text if den.len() == 1 && !d.contains('^') => format!("{n}/{d}"),
        Flavor::Text => format!("{n}/({d})"),
        Flavor::Latex => format!("\\frac{{{n}}}{{{d}}}"),
    }
}

/// Printed atoms of a monomial, split into numerator and denominator.
fn monomial_pieces(flavor: Flavor, m: &Monomial, names: SymNames) -> (Vec<String>, Vec<String>) {
    let mut num = Vec::new();
    let mut den = Vec::new();
    for &(a, k) in m.factors() {
        let s = atom_power(flavor, a, k.unsigned_abs(), names);
        if k > 0 { num.push(s) } else { den.push(s) }
    }
    (num, den)
}

fn join_signed(terms: &[(Sign, String)]) -> String {
    let mut s = String::new();
    for (i, (sign, t)) in terms.iter().enumerate() {
        match (i, sign) {
            (0, Sign::Plus) => {}
            (0, Sign::Minus) => s.push('-'),
            (_, Sign::Plus) => s.push_str(" + "),
            (_, Sign::Minus) => s.push_str(" - "),
        }
        s.push_str(t);
    }
    if s.is_empty() {
        s.push('0');
    }
    s
}

/// The common factor of parameter monomials: atoms in all of them with the
/// same exponent sign, to the smallest magnitude.
fn common_factor(ms: &[&Monomial]) -> Monomial {
    let Some(first) = ms.first() else { return Monomial::one() };
    let mut g = Monomial::one();
    for &(a, k) in first.factors() {
        let mut best = k;
        for m in &ms[1..] {
            let e = m.exponent(a);
            if e.signum() != k.signum() {
                best = 0;
                break;
            }
            if e.abs() < best.abs() {
                best = e;
            }
        }
        if best != 0 {
            g = g.mul(&Monomial::atom(a, best));
        }
    }
    g
}

fn inverse(m: &Monomial) -> Monomial {
    m.factors().iter().fold(Monomial::one(), |acc, &(a, k)| acc.mul(&Monomial::atom(a, -k)))
}

/// One printed term of [`Poly::render`]:
/// `sign * coeff * params * (inner[0] + inner[1] ...) * state`.
///
/// A lone term has an empty `inner`; a collected group has the common
/// parameter factor in `params` and the rest of each member in `inner`.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupedTerm {
    /// Sign of the whole term.
    pub sign: Sign,
    /// Magnitude of the coefficient (> 0); see [`GroupedTerm::shown_coeff`].
    pub coeff: f64,
    /// Parameter factor (atoms with negative exponents go to the denominator).
    pub params: Monomial,
    /// The parenthesised parameter sum of a group: `(sign, |coeff|, monomial)`.
    pub inner: Vec<(Sign, f64, Monomial)>,
    /// The non-parameter part: `sin`, `cos`, coordinates, rates, inputs.
    pub state: Monomial,
}

/// Is a coefficient printed: when it is not 1, or when it stands alone in its numerator.
fn coeff_shown(coeff: f64, has_numerator: bool) -> Option<f64> {
    (coeff != 1.0 || !has_numerator).then_some(coeff)
}

fn has_positive_atom(m: &Monomial) -> bool {
    m.factors().iter().any(|&(_, k)| k > 0)
}

impl GroupedTerm {
    /// The coefficient if it is printed (`2*m2*l1`, `1/I1`, `3`), `None` for an implicit 1.
    pub fn shown_coeff(&self) -> Option<f64> {
        let has_numerator = !self.inner.is_empty() || has_positive_atom(&self.params) || has_positive_atom(&self.state);
        coeff_shown(self.coeff, has_numerator)
    }

    /// The coefficient of inner member `k` if it is printed.
    pub fn inner_shown_coeff(&self, k: usize) -> Option<f64> {
        let (_, c, m) = &self.inner[k];
        coeff_shown(*c, has_positive_atom(m))
    }
}

impl Poly {
    /// The terms as a person would group them: by their non-parameter part
    /// (`sin`, `cos`, coordinates, rates), each group's parameter polynomial
    /// with its common parameter factor, a shared sign and a shared
    /// coefficient magnitude pulled out. [`Poly::render`] prints this.
    pub fn grouped(&self) -> Vec<GroupedTerm> {
        let mut groups: BTreeMap<(i32, Monomial), Vec<(Monomial, f64)>> = BTreeMap::new();
        for (m, c) in self.terms() {
            let (params, state) = m.split(Atom::is_param);
            groups.entry((state.degree(), state)).or_default().push((params, c));
        }
        let mut out = Vec::new();
        for ((_, state), members) in groups {
            let g = common_factor(&members.iter().map(|m| &m.0).collect::<Vec<_>>());
            if members.len() == 1 || (state.is_one() && g.is_one()) {
                // Each term on its own: `2*m2*l1*lc2*cos(q2)`.
                for (params, c) in members {
                    out.push(GroupedTerm { sign: Sign::of(c), coeff: c.abs(), params, inner: vec![], state: state.clone() });
                }
                continue;
            }
            // `g * (inner) * state` with g the common parameter factor.
            let g_inv = inverse(&g);
            let all_negative = members.iter().all(|(_, c)| *c < 0.0);
            let first_abs = members[0].1.abs();
            let shared_coeff = members.iter().all(|(_, c)| c.abs() == first_abs).then_some(first_abs);
            let outer_coeff = shared_coeff.unwrap_or(1.0);
            let inner = members
                .iter()
                .map(|(params, c)| {
                    let c = c / outer_coeff * if all_negative { -1.0 } else { 1.0 };
                    (Sign::of(c), c.abs(), params.mul(&g_inv))
                })
                .collect();
            let sign = if all_negative { Sign::Minus } else { Sign::Plus };
            out.push(GroupedTerm { sign, coeff: outer_coeff, params: g, inner, state });
        }
        out
    }

    /// The polynomial as a person would write it ([`Poly::grouped`]):
    /// `I1 + I2 + m1*lc1^2 + m2*(l1^2 + lc2^2) + 2*m2*l1*lc2*cos(q2)`.
    pub fn render(&self, flavor: Flavor, names: SymNames) -> String {
        let mut out: Vec<(Sign, String)> = Vec::new();
        for t in self.grouped() {
            let (mut num, mut den) = monomial_pieces(flavor, &t.params, names);
            if !t.inner.is_empty() {
                let inner: Vec<(Sign, String)> = (0..t.inner.len())
                    .map(|k| {
                        let (sign, _, m) = &t.inner[k];
                        let (n, d) = monomial_pieces(flavor, m, names);
                        (*sign, product_text(flavor, t.inner_shown_coeff(k), &n, &d))
                    })
                    .collect();
                let inner = join_signed(&inner);
                num.push(match flavor {
                    Flavor::Text => format!("({inner})"),
                    Flavor::Latex => format!("\\left({inner}\\right)"),
                });
            }
            let (state_num, state_den) = monomial_pieces(flavor, &t.state, names);
            num.extend(state_num);
            den.extend(state_den);
            out.push((t.sign, product_text(flavor, t.shown_coeff(), &num, &den)));
        }
        join_signed(&out)
    }
}

/// Knobs of [`render_entries`].
#[derive(Clone, Copy, Debug)]
pub struct RenderOptions<'a> {
    /// How entries are brought to canonical form ([`Poly::from_exprs`]).
    pub canon: CanonOptions<'a>,
    /// Entries with more canonical terms than this are printed via named intermediates.
    pub max_terms: usize,
}

impl Default for RenderOptions<'_> {
    fn default() -> Self {
        RenderOptions { canon: CanonOptions { max_terms: 2_000, ..CanonOptions::default() }, max_terms: 12 }
    }
}

/// Printed equations: one string per entry, plus the "where" definitions the
/// large entries use (`w3 = ...`), shared among them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rendered {
    /// One printed entry per input expression, in order.
    pub entries: Vec<String>,
    /// `(name, right-hand side)` of each intermediate the entries use, in definition order.
    pub definitions: Vec<(String, String)>,
}

/// Print entries (e.g. of a mass matrix) as a person would: small trig
/// polynomials in grouped canonical form ([`Poly::render`]), everything else
/// (large, or with square roots or divisions by sums) as a CSE program over
/// named intermediates `w0, w1, ...` instead of a wall of text.
pub fn render_entries(ctx: &Ctx, entries: &[Expr], flavor: Flavor, names: SymNames, opts: &RenderOptions) -> Rendered {
    let polys = Poly::from_exprs(ctx, entries, &opts.canon);
    let mut out: Vec<Option<String>> = polys
        .iter()
        .map(|p| match p {
            Ok(p) if p.len() <= opts.max_terms => Some(p.render(flavor, names)),
            _ => None,
        })
        .collect();
    let large: Vec<Expr> = entries.iter().zip(&out).filter(|(_, s)| s.is_none()).map(|(e, _)| *e).collect();
    let mut definitions = Vec::new();
    if !large.is_empty() {
        let cse = CseOptions { temp_prefix: "w".into(), max_inline_ops: 24, max_inline_depth: 6, ..CseOptions::default() };
        let program = Program::with_options(ctx, &large, &cse);
        let display = |name: &str| match flavor {
            Flavor::Text => name.to_owned(),
            Flavor::Latex => super::cse::latex_ident(name),
        };
        let named = |e: Expr| program.name_of(e).map(display);
        let leaf = |s: Sym| sym_name(names, flavor, s);
        let printer = Printer { ctx, flavor, leaf: &leaf, named: &named };
        for t in &program.temps {
            definitions.push((display(&t.name), printer.node(t.expr)));
        }
        let mut printed = large.iter().map(|&e| printer.expr(e));
        for slot in out.iter_mut().filter(|s| s.is_none()) {
            *slot = printed.next();
        }
    }
    Rendered { entries: out.into_iter().map(Option::unwrap_or_default).collect(), definitions }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Double pendulum: p0 = m1, p1 = m2, p2 = l1, p3 = lc1, p4 = lc2, p5 = I1, p6 = I2.
    fn names(s: Sym) -> (String, String) {
        const T: [&str; 7] = ["m1", "m2", "l1", "lc1", "lc2", "I1", "I2"];
        const L: [&str; 7] = ["m_{1}", "m_{2}", "l_{1}", "l_{c1}", "l_{c2}", "I_{1}", "I_{2}"];
        match s {
            Sym::P(i) => (T[i as usize].into(), L[i as usize].into()),
            Sym::Q(i) => (format!("q{}", i + 1), format!("q_{{{}}}", i + 1)),
            _ => default_names(s),
        }
    }

    #[test]
    fn infix_text_uses_subtraction_division_and_powers() {
        let mut c = Ctx::new();
        let [a, b, d] = [0, 1, 2].map(|i| c.sym(Sym::P(i)));
        let q = c.sym(Sym::Q(0));
        let two_b = c.scale(2.0, b);
        let diff = c.sub(a, two_b); // a - 2 b
        let s = c.sin(q);
        let s2 = c.powi(s, 2);
        let num = c.mul(diff, s2);
        let den = c.add(a, d);
        let e = c.div(num, den);
        assert_eq!(c.display(e), "(p[0] - 2*p[1])*sin(q[0])^2/(p[0] + p[2])");
        let ne = c.neg(q);
        let one = c.one();
        let m = c.sub(ne, one);
        assert_eq!(c.display(m), "-1 - q[0]");
        let inv = c.powi(d, -2);
        assert_eq!(c.display(inv), "1/p[2]^2");
        let lat = |s: Sym| default_latex_name(s);
        assert_eq!(
            c.latex(e, &lat),
            "\\frac{\\left(p_{0} - 2 p_{1}\\right) \\sin^{2} q_{0}}{\\left(p_{0} + p_{2}\\right)}"
        );
    }

    fn pendulum_m11(c: &mut Ctx) -> Expr {
        let p: Vec<Expr> = (0..7).map(|i| c.sym(Sym::P(i))).collect();
        let (m1, m2, l1, lc1, lc2, i1, i2) = (p[0], p[1], p[2], p[3], p[4], p[5], p[6]);
        let q2 = c.sym(Sym::Q(1));
        let cq2 = c.cos(q2);
        // I1 + I2 + m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q2), built unexpanded
        let lc1_2 = c.powi(lc1, 2);
        let l1_2 = c.powi(l1, 2);
        let lc2_2 = c.powi(lc2, 2);
        let two = c.num(2.0);
        let cross = c.product(&[two, l1, lc2, cq2]);
        let inner = c.sum(&[l1_2, lc2_2, cross]);
        let t1 = c.mul(m1, lc1_2);
        let t2 = c.mul(m2, inner);
        c.sum(&[i1, i2, t1, t2])
    }

    #[test]
    fn polynomials_print_grouped_like_a_textbook() {
        let mut c = Ctx::new();
        let e = pendulum_m11(&mut c);
        let p = Poly::from_expr(&c, e, &CanonOptions::default()).unwrap();
        assert_eq!(p.render(Flavor::Text, &names), "m1*lc1^2 + m2*l1^2 + m2*lc2^2 + I1 + I2 + 2*m2*l1*lc2*cos(q2)");
        assert_eq!(
            p.render(Flavor::Latex, &names),
            "m_{1} l_{c1}^{2} + m_{2} l_{1}^{2} + m_{2} l_{c2}^{2} + I_{1} + I_{2} + 2 m_{2} l_{1} l_{c2} \\cos q_{2}"
        );
        // Terms sharing a trig part are collected with their common parameter factor.
        let [m1, m2, l1] = [0, 1, 2].map(|i| c.sym(Sym::P(i)));
        let q1 = c.sym(Sym::Q(0));
        let s = c.sin(q1);
        let k = c.num(-3.0);
        let a = c.product(&[k, m1, l1, s]);
        let b = c.product(&[k, m2, l1, s]);
        let v = c.sym(Sym::V(0));
        let i1 = c.sym(Sym::P(5));
        let w = c.div(v, i1);
        let e = c.sum(&[a, b, w]);
        let p = Poly::from_expr(&c, e, &CanonOptions::default()).unwrap();
        assert_eq!(p.render(Flavor::Text, &names), "-3*l1*(m1 + m2)*sin(q1) + v[0]/I1");
        assert_eq!(p.render(Flavor::Latex, &names), "-3 l_{1} \\left(m_{1} + m_{2}\\right) \\sin q_{1} + \\frac{v_{0}}{I_{1}}");
    }

    #[test]
    fn large_or_irrational_entries_fall_back_to_named_intermediates() {
        let mut c = Ctx::new();
        let small = pendulum_m11(&mut c);
        // sqrt is not polynomial; (sum of 8 coordinates)^3 has far more than 12 terms.
        let m = c.sym(Sym::P(0));
        let root = c.sqrt(m);
        let qs: Vec<Expr> = (0..8).map(|i| c.sym(Sym::Q(i))).collect();
        let s = c.sum(&qs);
        let cube = c.powi(s, 3);
        let big = c.mul(root, cube);
        let r = render_entries(&c, &[small, big, root], Flavor::Text, &names, &RenderOptions::default());
        assert_eq!(r.entries[0], "m1*lc1^2 + m2*l1^2 + m2*lc2^2 + I1 + I2 + 2*m2*l1*lc2*cos(q2)");
        // sqrt(m1) is shared by the two fallback entries: one definition, used by name.
        assert_eq!(r.definitions.len(), 2, "{r:?}");
        assert_eq!(r.definitions[0], ("w0".to_string(), "sqrt(m1)".to_string()));
        assert_eq!(r.definitions[1].0, "w1");
        assert_eq!(r.entries[1], "w0*w1^3");
        assert_eq!(r.entries[2], "w0");
        let lat = render_entries(&c, &[big], Flavor::Latex, &names, &RenderOptions::default());
        // Alone, sqrt(m1) is used once and stays inline.
        assert_eq!(lat.entries[0], "\\sqrt{m_{1}} w_{0}^{3}");
        assert_eq!(lat.definitions[0].1, "q_{2} + q_{1} + q_{3} + q_{4} + q_{5} + q_{6} + q_{7} + q_{8}"); // DAG (id) order
    }
}

#[cfg(test)]
mod display_tests {
    use super::*;

    #[test]
    fn shared_dags_display_with_named_intermediates() {
        let mut c = Ctx::new();
        // x_{k+1} = sin(x_k) * x_k + x_k: inlining doubles at every step.
        let mut x = c.sym(Sym::Q(0));
        for _ in 0..12 {
            let s = c.sin(x);
            let p = c.mul(s, x);
            x = c.add(p, x);
        }
        let text = c.display(x);
        assert!(text.len() < 4000, "{}", text.len());
        assert!(text.contains("\nwhere\n  s_q0 = sin(q[0])\n  w0 = q[0] + q[0]*s_q0\n"), "{text}");
        // A small expression stays inline.
        let q = c.sym(Sym::Q(1));
        let s = c.sin(q);
        assert_eq!(c.display(s), "sin(q[1])");
    }

    #[test]
    fn numbers_print_with_at_most_ten_significant_digits() {
        let mut c = Ctx::new();
        let q = c.sym(Sym::Q(0));
        let third = c.scale(1.0 / 3.0, q);
        assert_eq!(c.display(third), "0.3333333333*q[0]");
        let noise = c.num(0.1 * 0.1);
        assert_eq!(c.display(noise), "0.01");
        let tiny = c.scale(-1.5e-7, q);
        assert_eq!(c.display(tiny), "-1.5e-7*q[0]");
        assert_eq!(c.latex(tiny, &default_latex_name), "-1.5 \\cdot 10^{-7} q_{0}");
    }
}
