//! Expressions of a [`Program`] as [`Code`]: float literals, parentheses by
//! position, and the [`Infix`] descriptions printed term by term.

use std::collections::HashMap;
use std::str::FromStr;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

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
/// operands and operators (see [`code`](super::code)).
pub(super) struct Printer<'a> {
    pub(super) ctx: &'a Ctx,
    pub(super) program: &'a Program,
    /// Final identifiers of the program's temporaries.
    pub(super) temp_names: &'a HashMap<Expr, String>,
    /// Expression of each free symbol the function may read.
    pub(super) leaves: &'a HashMap<Sym, Code>,
    pub(super) function: &'a str,
    /// Math through `eomgen_runtime::libm` functions instead of `f64` methods (std-only).
    pub(super) no_std: bool,
}

/// A run that is one operand.
fn single(c: Code) -> Vec<Tok> {
    vec![Tok::Operand(c)]
}

impl Printer<'_> {
    /// The right-hand side of a statement or an output: `d` grouped as `syn` parses it.
    pub(super) fn expr(&self, d: &Infix) -> Result<Code, EmitError> {
        parse(self.infix(d, Pos::Top)?, self.function)
    }

    /// An operand as a whole right-hand side.
    pub(super) fn operand_expr(&self, e: Expr) -> Result<Code, EmitError> {
        parse(self.operand(e, Pos::Top)?, self.function)
    }

    fn leaf(&self, s: Sym) -> Result<Vec<Tok>, EmitError> {
        let code = self.leaves.get(&s).cloned().ok_or_else(|| EmitError::UnexpectedSymbol {
            function: self.function.to_string(),
            symbol: format!("{s:?}"),
        })?;
        Ok(single(code))
    }

    fn num(&self, x: f64, pos: Pos) -> Result<Vec<Tok>, EmitError> {
        let lit = Code::Word(float_text(x, self.function)?);
        Ok(match (x < 0.0, pos) {
            (false, _) => single(lit),
            (true, Pos::Top) => vec![Tok::Minus, Tok::Operand(lit)],
            (true, _) => single(Code::Paren(Box::new(Code::Neg(Box::new(lit))))),
        })
    }

    /// `(run)` as one operand.
    fn paren(&self, run: Vec<Tok>) -> Result<Vec<Tok>, EmitError> {
        Ok(single(Code::Paren(Box::new(parse(run, self.function)?))))
    }

    /// An operand that must be one (a receiver or an argument).
    fn atom(&self, e: Expr, pos: Pos) -> Result<Code, EmitError> {
        parse(self.operand(e, pos)?, self.function)
    }

    fn operand(&self, e: Expr, pos: Pos) -> Result<Vec<Tok>, EmitError> {
        match self.program.operand(self.ctx, e) {
            Operand::Num(x) => self.num(x, pos),
            Operand::Sym(s) => self.leaf(s),
            Operand::Named(e) => {
                let name = self
                    .temp_names
                    .get(&e)
                    .ok_or_else(|| EmitError::Syntax(format!("temporary {e:?} of `{}` has no name", self.function)))?;
                Ok(single(Code::Word(name.clone())))
            }
            Operand::Inline(d) => self.infix(&d, pos),
        }
    }

    fn infix(&self, d: &Infix, pos: Pos) -> Result<Vec<Tok>, EmitError> {
        Ok(match d {
            Infix::Num(x) => self.num(*x, pos)?,
            Infix::Sym(s) => self.leaf(*s)?,
            Infix::Sum(terms) => {
                let mut run = Vec::new();
                for (i, (sign, t)) in terms.iter().enumerate() {
                    match (i, sign) {
                        (0, Sign::Plus) => {}
                        (_, Sign::Plus) => run.push(Tok::Plus),
                        (_, Sign::Minus) => run.push(Tok::Minus),
                    }
                    run.extend(self.term(t)?);
                }
                if pos == Pos::Top { run } else { self.paren(run)? }
            }
            Infix::Product(sign, t) => {
                let mut run = if sign.is_minus() { vec![Tok::Minus] } else { Vec::new() };
                run.extend(self.term(t)?);
                let wrap = match pos {
                    Pos::Top => false,
                    Pos::Factor => sign.is_minus() || !t.den.is_empty(),
                    Pos::Base => true,
                };
                if wrap { self.paren(run)? } else { run }
            }
            Infix::Call(f, x) if self.no_std => {
                let arg = self.atom(*x, Pos::Top)?;
                let func = match f {
                    Func::Sin => "eomgen_runtime::libm::sin",
                    Func::Cos => "eomgen_runtime::libm::cos",
                    Func::Sqrt => "eomgen_runtime::libm::sqrt",
                };
                single(Code::Call(func, vec![arg]))
            }
            Infix::Call(f, x) => {
                let recv = self.atom(*x, Pos::Base)?;
                let method = match f {
                    Func::Sin => "sin",
                    Func::Cos => "cos",
                    Func::Sqrt => "sqrt",
                };
                single(Code::Method(Box::new(recv), method, Vec::new()))
            }
        })
    }

    /// `b`, `b * b`, `b.powi(k)` (no_std: `libm::pow(b, k)`).
    fn factor(&self, f: &Factor, pos: Pos) -> Result<Vec<Tok>, EmitError> {
        Ok(match f.exp {
            1 => self.operand(f.base, pos)?,
            2 => {
                let b = self.atom(f.base, Pos::Base)?;
                vec![Tok::Operand(b.clone()), Tok::Star, Tok::Operand(b)]
            }
            k if self.no_std => {
                let b = self.atom(f.base, Pos::Top)?;
                let k = Code::Word(float_text(f64::from(k), self.function)?);
                single(Code::Call("eomgen_runtime::libm::pow", vec![b, k]))
            }
            k => {
                let b = self.atom(f.base, Pos::Base)?;
                let k = Code::Word(i32::try_from(k).unwrap_or(i32::MAX).to_string());
                single(Code::Method(Box::new(b), "powi", vec![k]))
            }
        })
    }

    fn factors(&self, coeff: Option<f64>, fs: &[Factor]) -> Result<Vec<Tok>, EmitError> {
        let mut run = Vec::new();
        if let Some(c) = coeff {
            run.extend(self.num(c, Pos::Top)?);
        }
        for f in fs {
            if !run.is_empty() {
                run.push(Tok::Star);
            }
            run.extend(self.factor(f, Pos::Factor)?);
        }
        Ok(run)
    }

    /// `c * a * b / (d * e)` with `c > 0` (the sign is the caller's).
    fn term(&self, t: &Term) -> Result<Vec<Tok>, EmitError> {
        let coeff = t.shows_coeff().then_some(t.coeff);
        let mut run = self.factors(coeff, &t.num)?;
        match t.den.as_slice() {
            [] => {}
            [single] if single.exp == 1 => {
                run.push(Tok::Slash);
                run.extend(self.operand(single.base, Pos::Base)?);
            }
            [single] if single.exp > 2 => {
                run.push(Tok::Slash);
                run.extend(self.factor(single, Pos::Base)?);
            }
            many => {
                let d = self.factors(None, many)?;
                run.push(Tok::Slash);
                run.extend(self.paren(d)?);
            }
        }
        Ok(run)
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
