//! Expressions of a [`Program`] as [`Code`]: float literals, parentheses by
//! position, and the [`Infix`] descriptions printed term by term.

use std::borrow::Cow;
use std::str::FromStr;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use rustc_hash::FxHashMap as HashMap;

use super::code::{Code, Tok, parse};
use crate::emit::EmitError;
use crate::symbolic::{Ctx, Expr, Factor, Func, Infix, Operand, Program, Sign, Sym, Term};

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

/// Prints the [`Infix`] descriptions of one program as flat runs of
/// operands and operators (see [`code`](super::code)), appended to a run.
pub(super) struct Printer<'a> {
    pub(super) ctx: &'a Ctx,
    pub(super) program: &'a Program,
    /// Final identifiers of the program's temporaries.
    pub(super) temp_names: &'a HashMap<Expr, String>,
    /// Expression of each free symbol the function may read.
    pub(super) leaves: &'a HashMap<Sym, Code<'a>>,
    pub(super) function: &'a str,
    /// `sqrt` and `powi` through `eomgen_runtime::libm` functions instead of
    /// `f64` methods (std-only); sin and cos are `eomgen_runtime::math` calls either way.
    pub(super) no_std: bool,
}

type Run<'a> = Vec<Tok<'a>>;

impl<'a> Printer<'a> {
    /// The right-hand side of a statement or an output: `d` grouped as `syn` parses it.
    pub(super) fn expr(&self, d: &Infix) -> Result<Code<'a>, EmitError> {
        let mut run = Vec::new();
        self.infix(d, Pos::Top, &mut run)?;
        parse(run.into_iter(), self.function)
    }

    /// An operand as a whole right-hand side.
    pub(super) fn operand_expr(&self, e: Expr) -> Result<Code<'a>, EmitError> {
        let mut run = Vec::new();
        self.operand(e, Pos::Top, &mut run)?;
        parse(run.into_iter(), self.function)
    }

    fn leaf(&self, s: Sym, run: &mut Run<'a>) -> Result<(), EmitError> {
        let code = self.leaves.get(&s).cloned().ok_or_else(|| EmitError::UnexpectedSymbol {
            function: self.function.to_string(),
            symbol: format!("{s:?}"),
        })?;
        run.push(Tok::Operand(code));
        Ok(())
    }

    fn num(&self, x: f64, pos: Pos, run: &mut Run<'a>) -> Result<(), EmitError> {
        let lit = Code::Word(Cow::Owned(float_text(x, self.function)?));
        match (x < 0.0, pos) {
            (false, _) => run.push(Tok::Operand(lit)),
            (true, Pos::Top) => run.extend([Tok::Minus, Tok::Operand(lit)]),
            (true, _) => run.push(Tok::Operand(Code::Paren(Box::new(Code::Neg(Box::new(lit)))))),
        }
        Ok(())
    }

    /// The run from `start` on, parsed, as one operand: `(..)` when `paren`.
    fn group(&self, start: usize, paren: bool, run: &mut Run<'a>) -> Result<Code<'a>, EmitError> {
        let inner = parse(run.drain(start..), self.function)?;
        Ok(if paren { Code::Paren(Box::new(inner)) } else { inner })
    }

    /// An operand that must be one expression (a receiver or an argument).
    fn atom(&self, e: Expr, pos: Pos, run: &mut Run<'a>) -> Result<Code<'a>, EmitError> {
        let start = run.len();
        self.operand(e, pos, run)?;
        self.group(start, false, run)
    }

    fn operand(&self, e: Expr, pos: Pos, run: &mut Run<'a>) -> Result<(), EmitError> {
        match self.program.operand(self.ctx, e) {
            Operand::Num(x) => self.num(x, pos, run),
            Operand::Sym(s) => self.leaf(s, run),
            Operand::Named(e) => {
                let name = self
                    .temp_names
                    .get(&e)
                    .ok_or_else(|| EmitError::Syntax(format!("temporary {e:?} of `{}` has no name", self.function)))?;
                run.push(Tok::Operand(Code::Word(Cow::Borrowed(name))));
                Ok(())
            }
            Operand::Inline(d) => self.infix(&d, pos, run),
        }
    }

    fn infix(&self, d: &Infix, pos: Pos, run: &mut Run<'a>) -> Result<(), EmitError> {
        match d {
            Infix::Num(x) => self.num(*x, pos, run)?,
            Infix::Sym(s) => self.leaf(*s, run)?,
            Infix::Sum(terms) => {
                let start = run.len();
                for (i, (sign, t)) in terms.iter().enumerate() {
                    match (i, sign) {
                        (0, Sign::Plus) => {}
                        (_, Sign::Plus) => run.push(Tok::Plus),
                        (_, Sign::Minus) => run.push(Tok::Minus),
                    }
                    self.term(t, run)?;
                }
                if pos != Pos::Top {
                    let c = self.group(start, true, run)?;
                    run.push(Tok::Operand(c));
                }
            }
            Infix::Product(sign, t) => {
                let start = run.len();
                if sign.is_minus() {
                    run.push(Tok::Minus);
                }
                self.term(t, run)?;
                let wrap = match pos {
                    Pos::Top => false,
                    Pos::Factor => sign.is_minus() || !t.den.is_empty(),
                    Pos::Base => true,
                };
                if wrap {
                    let c = self.group(start, true, run)?;
                    run.push(Tok::Operand(c));
                }
            }
            Infix::Call(f, x) => {
                // sin and cos through the runtime's inlined functions in both
                // modes (glibc's out-of-line `sincos` was a fifth of the instructions
                // of small models), by full path: no model identifier shadows it.
                let func = match f {
                    Func::Sin => "eomgen_runtime::math::sin",
                    Func::Cos => "eomgen_runtime::math::cos",
                    Func::Sqrt if self.no_std => "eomgen_runtime::libm::sqrt",
                    Func::Sqrt => {
                        let recv = self.atom(*x, Pos::Base, run)?;
                        run.push(Tok::Operand(Code::Method(Box::new(recv), "sqrt", Vec::new())));
                        return Ok(());
                    }
                };
                let arg = self.atom(*x, Pos::Top, run)?;
                run.push(Tok::Operand(Code::Call(func, vec![arg])));
            }
        }
        Ok(())
    }

    /// `b`, `b * b`, `b.powi(k)` (no_std: `libm::pow(b, k)`).
    fn factor(&self, f: &Factor, pos: Pos, run: &mut Run<'a>) -> Result<(), EmitError> {
        match f.exp {
            1 => self.operand(f.base, pos, run)?,
            2 => {
                let b = self.atom(f.base, Pos::Base, run)?;
                run.extend([Tok::Operand(b.clone()), Tok::Star, Tok::Operand(b)]);
            }
            k if self.no_std => {
                let b = self.atom(f.base, Pos::Top, run)?;
                let k = Code::Word(Cow::Owned(float_text(f64::from(k), self.function)?));
                run.push(Tok::Operand(Code::Call("eomgen_runtime::libm::pow", vec![b, k])));
            }
            k => {
                let b = self.atom(f.base, Pos::Base, run)?;
                let k = Code::Word(Cow::Owned(i32::try_from(k).unwrap_or(i32::MAX).to_string()));
                run.push(Tok::Operand(Code::Method(Box::new(b), "powi", vec![k])));
            }
        }
        Ok(())
    }

    fn factors(&self, coeff: Option<f64>, fs: &[Factor], run: &mut Run<'a>) -> Result<(), EmitError> {
        let mut first = true;
        if let Some(c) = coeff {
            self.num(c, Pos::Top, run)?;
            first = false;
        }
        for f in fs {
            if !first {
                run.push(Tok::Star);
            }
            first = false;
            self.factor(f, Pos::Factor, run)?;
        }
        Ok(())
    }

    /// `c * a * b / (d * e)` with `c > 0` (the sign is the caller's).
    fn term(&self, t: &Term, run: &mut Run<'a>) -> Result<(), EmitError> {
        let coeff = t.shows_coeff().then_some(t.coeff);
        self.factors(coeff, &t.num, run)?;
        match t.den.as_slice() {
            [] => {}
            [single] if single.exp == 1 => {
                run.push(Tok::Slash);
                self.operand(single.base, Pos::Base, run)?;
            }
            [single] if single.exp > 2 => {
                run.push(Tok::Slash);
                self.factor(single, Pos::Base, run)?;
            }
            many => {
                run.push(Tok::Slash);
                let start = run.len();
                self.factors(None, many, run)?;
                let c = self.group(start, true, run)?;
                run.push(Tok::Operand(c));
            }
        }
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
