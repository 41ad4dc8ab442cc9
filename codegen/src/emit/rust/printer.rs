//! Expressions of a [`Program`] as [`Code`]: float literals, parentheses by
//! position, and the [`Infix`] descriptions printed term by term.

use std::borrow::Cow;
use std::str::FromStr;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use rustc_hash::FxHashMap as HashMap;

use super::code::{Code, Tok, parse};
use crate::emit::EmitError;
use crate::symbolic::{Ctx, Expr, Factor, Func, Infix, Node, Program, Sign, Sym, Term};

pub(super) fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

/// The digits of a float literal: shortest round-trip digits of `|x|`,
/// exponent form far from 1. Exact on purpose: the text printers round to
/// 10 digits ([`crate::number_format::human`]), the generated code must not.
/// Non-finite values are an error (rustc would reject them).
pub(super) fn float_text(x: f64, function: &str) -> Result<String, EmitError> {
    if !x.is_finite() {
        return Err(EmitError::NonFinite { function: function.to_string(), value: x });
    }
    let a = x.abs();
    let mut s = if a == 0.0 || (1e-5..1e15).contains(&a) { format!("{a}") } else { format!("{a:e}") };
    if !s.contains(['.', 'e']) {
        s.push_str(".0");
    }
    Ok(s)
}

/// A float literal (see [`float_text`]) as a token.
pub(super) fn float_lit(x: f64, function: &str) -> Result<Literal, EmitError> {
    let s = float_text(x, function)?;
    Literal::from_str(&s).map_err(|e| EmitError::Syntax(format!("float literal {s}: {e}")))
}

/// A possibly negative float as tokens (`-` followed by the literal).
pub(super) fn float_tokens(x: f64, function: &str) -> Result<TokenStream, EmitError> {
    let lit = float_lit(x, function)?;
    Ok(if x < 0.0 { quote!(-#lit) } else { quote!(#lit) })
}

/// Where an operand stands, deciding parentheses (as in `symbolic::print`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pos {
    /// Whole right-hand side, or a term of a sum.
    Top,
    /// A factor of a product.
    Factor,
    /// Receiver of a method call (`x.powi(3)`, `x.sin()`) or a lone
    /// denominator: anything compound is wrapped.
    Base,
}

/// Prints the [`Infix`] descriptions of one program term by term into a
/// [`Sink`]: a run of tokens parsed into [`Code`] (for statements that need
/// line breaking), or the one-line text directly.
pub(super) struct Printer<'a> {
    pub(super) ctx: &'a Ctx,
    pub(super) program: &'a Program,
    /// Final identifiers of the program's temporaries, by index.
    pub(super) temp_names: &'a [Cow<'a, str>],
    /// Expression of each free symbol the function may read.
    pub(super) leaves: &'a HashMap<Sym, Code<'a>>,
    pub(super) function: &'a str,
    /// `sqrt` and `powi` through `eomgen_runtime::libm` functions instead of
    /// `f64` methods (std-only); sin and cos are `eomgen_runtime::math` calls either way.
    pub(super) no_std: bool,
    /// Float literals printed so far, by the bits of `|x|` ([`float_text`] of them).
    pub(super) literals: &'a std::cell::RefCell<HashMap<u64, String>>,
}

impl<'a> Printer<'a> {
    /// The right-hand side of a statement or an output: `d` grouped as `syn` parses it.
    pub(super) fn expr(&self, d: &Infix) -> Result<Code<'a>, EmitError> {
        let mut run = Run::new(self.function);
        self.infix(d, Pos::Top, &mut run)?;
        run.finish()
    }

    /// An operand as a whole right-hand side.
    pub(super) fn operand_expr(&self, e: Expr) -> Result<Code<'a>, EmitError> {
        let mut run = Run::new(self.function);
        self.operand(e, Pos::Top, &mut run)?;
        run.finish()
    }

    /// [`Printer::expr`] on one line, appended to `out`: the text
    /// `Code::write_line` gives for it, without building the tree.
    pub(super) fn expr_line(&self, d: &Infix, out: &mut String) -> Result<(), EmitError> {
        self.infix(d, Pos::Top, &mut Line::new(out))
    }

    /// [`Printer::operand_expr`] on one line, appended to `out`.
    pub(super) fn operand_line(&self, e: Expr, out: &mut String) -> Result<(), EmitError> {
        self.operand(e, Pos::Top, &mut Line::new(out))
    }

    fn leaf<S: Sink<'a>>(&self, s: Sym, sink: &mut S) -> Result<(), EmitError> {
        let code = self.leaves.get(&s).ok_or_else(|| EmitError::UnexpectedSymbol {
            function: self.function.to_string(),
            symbol: format!("{s:?}"),
        })?;
        sink.code(code);
        Ok(())
    }

    fn num<S: Sink<'a>>(&self, x: f64, pos: Pos, sink: &mut S) -> Result<(), EmitError> {
        let literals = self.literals(x)?;
        let lit = &literals[&x.abs().to_bits()];
        match (x < 0.0, pos) {
            (false, _) => sink.literal(lit),
            (true, Pos::Top) => {
                sink.op(Tok::Minus);
                sink.literal(lit);
            }
            (true, _) => sink.operand(Code::Paren(Box::new(Code::Neg(Box::new(Code::Word(Cow::Owned(lit.clone()))))))),
        }
        Ok(())
    }

    /// The literals, holding [`float_text`] of `x` (formatted once per magnitude).
    fn literals(&self, x: f64) -> Result<std::cell::Ref<'_, HashMap<u64, String>>, EmitError> {
        let key = x.abs().to_bits();
        if !self.literals.borrow().contains_key(&key) {
            let s = float_text(x, self.function)?;
            self.literals.borrow_mut().insert(key, s);
        }
        Ok(self.literals.borrow())
    }

    /// Operand `e` as [`Program::operand`] classifies it (a literal, a leaf,
    /// a temporary by name, else inline), with one lookup of the temporary.
    fn operand<S: Sink<'a>>(&self, e: Expr, pos: Pos, sink: &mut S) -> Result<(), EmitError> {
        match self.ctx.node(e) {
            Node::Num(b) => self.num(f64::from_bits(*b), pos, sink),
            Node::Sym(s) => self.leaf(*s, sink),
            _ => match self.program.temp_of(e) {
                Some(i) => {
                    let name = self.temp_names.get(i).ok_or_else(|| {
                        EmitError::Syntax(format!("temporary {e:?} of `{}` has no name", self.function))
                    })?;
                    sink.operand(Code::Word(Cow::Borrowed(name)));
                    Ok(())
                }
                None => self.infix(&self.program.inline(self.ctx, e), pos, sink),
            },
        }
    }

    fn infix<S: Sink<'a>>(&self, d: &Infix, pos: Pos, sink: &mut S) -> Result<(), EmitError> {
        match d {
            Infix::Num(x) => self.num(*x, pos, sink)?,
            Infix::Sym(s) => self.leaf(*s, sink)?,
            Infix::Sum(terms) => {
                let start = (pos != Pos::Top).then(|| sink.open(&Group::Paren));
                for (i, (sign, t)) in terms.iter().enumerate() {
                    match (i, sign) {
                        (0, Sign::Plus) => {}
                        (_, Sign::Plus) => sink.op(Tok::Plus),
                        (_, Sign::Minus) => sink.op(Tok::Minus),
                    }
                    self.term(t, sink)?;
                }
                if let Some(start) = start {
                    sink.close(start, Group::Paren)?;
                }
            }
            Infix::Product(sign, t) => {
                let wrap = match pos {
                    Pos::Top => false,
                    Pos::Factor => sign.is_minus() || !t.den.is_empty(),
                    Pos::Base => true,
                };
                let start = wrap.then(|| sink.open(&Group::Paren));
                if sign.is_minus() {
                    sink.op(Tok::Minus);
                }
                self.term(t, sink)?;
                if let Some(start) = start {
                    sink.close(start, Group::Paren)?;
                }
            }
            Infix::Call(f, x) => self.call(*f, *x, sink)?,
        }
        Ok(())
    }

    /// `sin(x)`, `cos(x)`: `eomgen_runtime::math::sin(x)` in both modes; `sqrt(x)`: `x.sqrt()` (no_std: `eomgen_runtime::libm::sqrt(x)`).
    fn call<S: Sink<'a>>(&self, f: Func, x: Expr, sink: &mut S) -> Result<(), EmitError> {
        // sin and cos through the runtime's inlined functions in both modes
        // (glibc's out-of-line `sincos` was a fifth of the instructions of
        // small models), by full path: no model identifier shadows it.
        let group = match f {
            Func::Sin => Group::Call("eomgen_runtime::math::sin"),
            Func::Cos => Group::Call("eomgen_runtime::math::cos"),
            Func::Sqrt if self.no_std => Group::Call("eomgen_runtime::libm::sqrt"),
            Func::Sqrt => Group::Method("sqrt"),
        };
        self.grouped(x, group, sink)
    }

    /// Operand `e` as the one expression of `group` (a receiver, an argument).
    fn grouped<S: Sink<'a>>(&self, e: Expr, group: Group<'a>, sink: &mut S) -> Result<(), EmitError> {
        let pos = if matches!(group, Group::Call(_) | Group::CallWith(..)) { Pos::Top } else { Pos::Base };
        let start = sink.open(&group);
        self.operand(e, pos, sink)?;
        sink.close(start, group)
    }

    /// `b`, `b * b`, `b.powi(k)` (no_std: `libm::pow(b, k)`).
    fn factor<S: Sink<'a>>(&self, f: &Factor, pos: Pos, sink: &mut S) -> Result<(), EmitError> {
        match f.exp {
            1 => self.operand(f.base, pos, sink),
            2 => self.grouped(f.base, Group::Square, sink),
            k if self.no_std => {
                let k = float_text(f64::from(k), self.function)?;
                self.grouped(f.base, Group::CallWith("eomgen_runtime::libm::pow", Cow::Owned(k)), sink)
            }
            k => {
                let k = i32::try_from(k).unwrap_or(i32::MAX).to_string();
                self.grouped(f.base, Group::MethodWith("powi", Cow::Owned(k)), sink)
            }
        }
    }

    fn factors<S: Sink<'a>>(&self, coeff: Option<f64>, fs: &[Factor], sink: &mut S) -> Result<(), EmitError> {
        let mut first = true;
        if let Some(c) = coeff {
            self.num(c, Pos::Top, sink)?;
            first = false;
        }
        for f in fs {
            if !first {
                sink.op(Tok::Star);
            }
            first = false;
            self.factor(f, Pos::Factor, sink)?;
        }
        Ok(())
    }

    /// `c * a * b / (d * e)` with `c > 0` (the sign is the caller's).
    fn term<S: Sink<'a>>(&self, t: &Term, sink: &mut S) -> Result<(), EmitError> {
        let coeff = t.shows_coeff().then_some(t.coeff);
        self.factors(coeff, &t.num, sink)?;
        match t.den.as_slice() {
            [] => {}
            [single] if single.exp == 1 => {
                sink.op(Tok::Slash);
                self.operand(single.base, Pos::Base, sink)?;
            }
            [single] if single.exp > 2 => {
                sink.op(Tok::Slash);
                self.factor(single, Pos::Base, sink)?;
            }
            many => {
                sink.op(Tok::Slash);
                let start = sink.open(&Group::Paren);
                self.factors(None, many, sink)?;
                sink.close(start, Group::Paren)?;
            }
        }
        Ok(())
    }
}

/// What a stretch of the output between [`Sink::open`] and [`Sink::close`]
/// becomes: one operand made of the expression printed in it.
#[derive(Clone, Debug, PartialEq)]
enum Group<'a> {
    /// `(x)`.
    Paren,
    /// `x * x`.
    Square,
    /// `x.method()`.
    Method(&'static str),
    /// `x.method(arg)`.
    MethodWith(&'static str, Cow<'a, str>),
    /// `path(x)`.
    Call(&'static str),
    /// `path(x, arg)`.
    CallWith(&'static str, Cow<'a, str>),
}

/// Where the printer writes: operands, operators and groups, in order.
trait Sink<'a> {
    fn operand(&mut self, c: Code<'a>);
    /// A float literal's text (the text sink copies it without a `Code`).
    fn literal(&mut self, text: &str);
    /// A leaf's expression (borrowed: the text sink only reads it).
    fn code(&mut self, c: &Code<'a>);
    fn op(&mut self, t: Tok<'a>);
    /// Starts `group`; the position to pass to [`Sink::close`].
    fn open(&mut self, group: &Group<'a>) -> usize;
    /// Ends the group opened at `start`.
    fn close(&mut self, start: usize, group: Group<'a>) -> Result<(), EmitError>;
}

/// A flat run of tokens, grouped by [`parse`] into the tree `syn` builds.
struct Run<'a> {
    toks: Vec<Tok<'a>>,
    function: &'a str,
}

impl<'a> Run<'a> {
    fn new(function: &'a str) -> Run<'a> {
        Run { toks: Vec::with_capacity(32), function }
    }

    fn finish(self) -> Result<Code<'a>, EmitError> {
        parse(self.toks.into_iter(), self.function)
    }
}

impl<'a> Sink<'a> for Run<'a> {
    fn operand(&mut self, c: Code<'a>) {
        self.toks.push(Tok::Operand(c));
    }

    fn literal(&mut self, text: &str) {
        self.toks.push(Tok::Operand(Code::Word(Cow::Owned(text.to_owned()))));
    }

    fn code(&mut self, c: &Code<'a>) {
        self.toks.push(Tok::Operand(c.clone()));
    }

    fn op(&mut self, t: Tok<'a>) {
        self.toks.push(t);
    }

    fn open(&mut self, _: &Group<'a>) -> usize {
        self.toks.len()
    }

    fn close(&mut self, start: usize, group: Group<'a>) -> Result<(), EmitError> {
        let inner = parse(self.toks.drain(start..), self.function)?;
        let word = |w: Cow<'a, str>| Code::Word(w);
        let code = match group {
            Group::Paren => Code::Paren(Box::new(inner)),
            Group::Square => {
                self.toks.extend([Tok::Operand(inner.clone()), Tok::Star]);
                inner
            }
            Group::Method(m) => Code::Method(Box::new(inner), m.into(), Vec::new()),
            Group::MethodWith(m, arg) => Code::Method(Box::new(inner), m.into(), vec![word(arg)]),
            Group::Call(path) => Code::Call(path, vec![inner]),
            Group::CallWith(path, arg) => Code::Call(path, vec![inner, word(arg)]),
        };
        self.toks.push(Tok::Operand(code));
        Ok(())
    }
}

/// The expression on one line, as [`Code::write_line`] writes the tree
/// [`Run`] would build: operators spaced, unary minus attached.
struct Line<'o> {
    out: &'o mut String,
    /// Whether an operand was just written (a `-` now is binary).
    after_operand: bool,
}

impl<'o> Line<'o> {
    fn new(out: &'o mut String) -> Line<'o> {
        Line { out, after_operand: false }
    }
}

impl<'a> Sink<'a> for Line<'_> {
    fn operand(&mut self, c: Code<'a>) {
        self.code(&c);
    }

    fn literal(&mut self, text: &str) {
        self.out.push_str(text);
        self.after_operand = true;
    }

    fn code(&mut self, c: &Code<'a>) {
        c.write_line(self.out, "-");
        self.after_operand = true;
    }

    fn op(&mut self, t: Tok<'a>) {
        self.out.push_str(match (t, self.after_operand) {
            (Tok::Minus, false) => "-",
            (Tok::Minus, true) => " - ",
            (Tok::Plus, _) => " + ",
            (Tok::Star, _) => " * ",
            (Tok::Slash, _) => " / ",
            (Tok::Operand(_), _) => "",
        });
        self.after_operand = false;
    }

    fn open(&mut self, group: &Group<'a>) -> usize {
        match *group {
            Group::Paren => self.out.push('('),
            Group::Call(path) | Group::CallWith(path, _) => {
                self.out.push_str(path);
                self.out.push('(');
            }
            Group::Square | Group::Method(_) | Group::MethodWith(..) => {}
        }
        self.after_operand = false;
        self.out.len()
    }

    fn close(&mut self, start: usize, group: Group<'a>) -> Result<(), EmitError> {
        match group {
            Group::Paren | Group::Call(_) => self.out.push(')'),
            Group::CallWith(_, arg) => {
                self.out.push_str(", ");
                self.out.push_str(&arg);
                self.out.push(')');
            }
            Group::Square => {
                let base = self.out[start..].to_owned();
                self.out.push_str(" * ");
                self.out.push_str(&base);
            }
            Group::Method(m) => {
                self.out.push('.');
                self.out.push_str(m);
                self.out.push_str("()");
            }
            Group::MethodWith(m, arg) => {
                self.out.push('.');
                self.out.push_str(m);
                self.out.push('(');
                self.out.push_str(&arg);
                self.out.push(')');
            }
        }
        self.after_operand = true;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_are_finite_floats() {
        let lit = |x: f64| float_tokens(x, "f").map(|t| t.to_string());
        assert_eq!(lit(3.0).as_deref(), Ok("3.0"));
        assert_eq!(lit(-0.5).as_deref(), Ok("- 0.5"));
        assert_eq!(lit(1e-20).as_deref(), Ok("1e-20"));
        assert_eq!(lit(2.5e300).as_deref(), Ok("2.5e300"));
        assert!(matches!(lit(f64::NAN), Err(EmitError::NonFinite { .. })));
        assert!(matches!(lit(f64::INFINITY), Err(EmitError::NonFinite { .. })));
    }
}
