//! Presentation MathML of the printed equations: the grouped canonical
//! polynomials of [`Poly::grouped`] and, for large entries, the
//! [`Infix`] descriptions of `symbolic::print` (the same structure the text
//! and LaTeX printers walk). Browsers render MathML natively.

use crate::number_format::human;
use crate::symbolic::print::{Factor, Func, GroupedTerm, Infix, Sign, Term, infix};
use crate::symbolic::{Atom, Ctx, Expr, Monomial, Node, Poly, Sym};

use super::names::Symbols;

const TIMES: &str = "<mo>&#x2062;</mo>"; // invisible times
const APPLY: &str = "<mo>&#x2061;</mo>"; // function application

fn row(parts: &[String]) -> String {
    if parts.len() == 1 { parts[0].clone() } else { format!("<mrow>{}</mrow>", parts.concat()) }
}

fn paren(inner: &str) -> String {
    format!("<mrow><mo>(</mo>{inner}<mo>)</mo></mrow>")
}

/// A number: `<mn>2</mn>`, `<mn>1.5</mn><mo>&#xB7;</mo><msup><mn>10</mn><mn>-7</mn></msup>`.
/// Digits as [`human`] rounds them.
pub fn number(x: f64) -> String {
    let s = human(x.abs());
    let body = match s.split_once('e') {
        Some((m, e)) => format!("<mrow><mn>{m}</mn><mo>&#xB7;</mo><msup><mn>10</mn><mn>{e}</mn></msup></mrow>"),
        None => format!("<mn>{s}</mn>"),
    };
    if x < 0.0 { format!("<mrow><mo>&#x2212;</mo>{body}</mrow>") } else { body }
}

fn join_signed(terms: &[(Sign, String)]) -> String {
    if terms.is_empty() {
        return "<mn>0</mn>".into();
    }
    let mut parts = Vec::new();
    for (i, (sign, t)) in terms.iter().enumerate() {
        match (i, sign) {
            (0, Sign::Plus) => {}
            (_, Sign::Plus) => parts.push("<mo>+</mo>".to_owned()),
            (_, Sign::Minus) => parts.push("<mo>&#x2212;</mo>".to_owned()),
        }
        parts.push(t.clone());
    }
    row(&parts)
}

fn power(base: String, k: u32) -> String {
    if k == 1 { base } else { format!("<msup>{base}<mn>{k}</mn></msup>") }
}

/// `sin q1`, `sin² q1` as a textbook writes them.
fn trig(f: &str, arg: String, k: u32) -> String {
    format!("<mrow>{}{APPLY}{arg}</mrow>", power(format!("<mi>{f}</mi>"), k))
}

fn atom(a: Atom, k: u32, symbols: &Symbols) -> String {
    match a {
        Atom::Param(i) => power(symbols.name(Sym::P(i)).mathml, k),
        Atom::Sym(s) => power(symbols.name(s).mathml, k),
        Atom::Sin(i) => trig("sin", symbols.name(Sym::Q(i)).mathml, k),
        Atom::Cos(i) => trig("cos", symbols.name(Sym::Q(i)).mathml, k),
    }
}

fn pieces(m: &Monomial, symbols: &Symbols, num: &mut Vec<String>, den: &mut Vec<String>) {
    for &(a, k) in m.factors() {
        let s = atom(a, k.unsigned_abs(), symbols);
        if k > 0 { num.push(s) } else { den.push(s) }
    }
}

fn product(coeff: Option<f64>, num: Vec<String>, den: Vec<String>) -> String {
    let mut n: Vec<String> = coeff.map(number).into_iter().collect();
    n.extend(num);
    if n.is_empty() {
        n.push("<mn>1</mn>".into());
    }
    let n = row(&[n.join(TIMES)]);
    if den.is_empty() {
        return n;
    }
    format!("<mfrac><mrow>{n}</mrow><mrow>{}</mrow></mfrac>", den.join(TIMES))
}

fn grouped_term(t: &GroupedTerm, symbols: &Symbols) -> String {
    let (mut num, mut den) = (Vec::new(), Vec::new());
    pieces(&t.params, symbols, &mut num, &mut den);
    if !t.inner.is_empty() {
        let inner: Vec<(Sign, String)> = t
            .inner
            .iter()
            .enumerate()
            .map(|(k, (sign, _, m))| {
                let (mut n, mut d) = (Vec::new(), Vec::new());
                pieces(m, symbols, &mut n, &mut d);
                (*sign, product(t.inner_shown_coeff(k), n, d))
            })
            .collect();
        num.push(paren(&join_signed(&inner)));
    }
    pieces(&t.state, symbols, &mut num, &mut den);
    product(t.shown_coeff(), num, den)
}

/// A canonical polynomial grouped as [`Poly::render`] groups it.
pub fn poly(p: &Poly, symbols: &Symbols) -> String {
    let terms: Vec<(Sign, String)> = p.grouped().iter().map(|t| (t.sign, grouped_term(t, symbols))).collect();
    join_signed(&terms)
}

/// Where an operand stands, deciding parentheses (as in `symbolic::print`).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Pos {
    Top,
    Factor,
    Base,
    Arg,
}

/// MathML over [`Infix`] descriptions, with some nodes printed by name.
pub struct Printer<'a> {
    /// The expressions' context.
    pub ctx: &'a Ctx,
    /// Names of the symbols.
    pub symbols: &'a Symbols,
    /// MathML of a node printed by name (`None`: inline it).
    pub named: &'a dyn Fn(Expr) -> Option<String>,
}

impl Printer<'_> {
    fn is_named(&self, e: Expr) -> bool {
        (self.named)(e).is_some()
    }

    /// Node `e` by its own structure (a named `e` too: the right side of its definition).
    pub fn node(&self, e: Expr) -> String {
        let d = infix(self.ctx, e, &|x| self.is_named(x));
        self.infix(&d, Pos::Top)
    }

    /// `e` as an operand: by name if named, else inline.
    pub fn expr(&self, e: Expr) -> String {
        self.operand(e, Pos::Top)
    }

    fn operand(&self, e: Expr, pos: Pos) -> String {
        match self.ctx.node(e) {
            Node::Num(b) => self.num(f64::from_bits(*b), pos),
            Node::Sym(s) => self.symbols.name(*s).mathml,
            _ => match (self.named)(e) {
                Some(name) => name,
                None => {
                    let d = infix(self.ctx, e, &|x| self.is_named(x));
                    self.infix(&d, pos)
                }
            },
        }
    }

    fn num(&self, x: f64, pos: Pos) -> String {
        let s = number(x);
        if x < 0.0 && pos != Pos::Top && pos != Pos::Arg { paren(&s) } else { s }
    }

    fn infix(&self, d: &Infix, pos: Pos) -> String {
        match d {
            Infix::Num(x) => self.num(*x, pos),
            Infix::Sym(s) => self.symbols.name(*s).mathml,
            Infix::Sum(terms) => {
                let terms: Vec<(Sign, String)> = terms.iter().map(|(s, t)| (*s, self.term(t))).collect();
                let s = join_signed(&terms);
                if matches!(pos, Pos::Factor | Pos::Base) { paren(&s) } else { s }
            }
            Infix::Product(sign, t) => {
                let mut s = self.term(t);
                if sign.is_minus() {
                    s = format!("<mrow><mo>&#x2212;</mo>{s}</mrow>");
                }
                let wrap = match pos {
                    Pos::Top | Pos::Arg => false,
                    Pos::Factor => sign.is_minus(),
                    Pos::Base => true,
                };
                if wrap { paren(&s) } else { s }
            }
            Infix::Call(f, x) => self.call(*f, *x, 1),
        }
    }

    fn call(&self, f: Func, x: Expr, k: u32) -> String {
        match f {
            Func::Sqrt => power(format!("<msqrt>{}</msqrt>", self.operand(x, Pos::Top)), k),
            Func::Sin | Func::Cos => {
                let simple = matches!(self.ctx.node(x), Node::Sym(_)) || self.is_named(x);
                let arg = self.operand(x, Pos::Arg);
                trig(f.name(), if simple { arg } else { paren(&arg) }, k)
            }
        }
    }

    fn factor(&self, f: &Factor) -> String {
        if f.exp == 1 {
            return self.operand(f.base, Pos::Factor);
        }
        if !self.is_named(f.base)
            && let Infix::Call(func, x) = infix(self.ctx, f.base, &|e| self.is_named(e))
        {
            return self.call(func, x, f.exp);
        }
        power(self.operand(f.base, Pos::Base), f.exp)
    }

    fn term(&self, t: &Term) -> String {
        let mut num: Vec<String> = t.shows_coeff().then(|| number(t.coeff)).into_iter().collect();
        num.extend(t.num.iter().map(|f| self.factor(f)));
        if num.is_empty() {
            num.push("<mn>1</mn>".into());
        }
        let n = row(&[num.join(TIMES)]);
        if t.den.is_empty() {
            return n;
        }
        let d: Vec<String> = t.den.iter().map(|f| self.factor(f)).collect();
        format!("<mfrac><mrow>{n}</mrow><mrow>{}</mrow></mfrac>", d.join(TIMES))
    }
}
