//! Expressions as Rust tokens: float literals, parentheses by position, and
//! the [`Infix`] descriptions of a [`Program`] printed term by term.

use std::collections::HashMap;
use std::str::FromStr;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use crate::emit::EmitError;
use crate::symbolic::{Ctx, Expr, Factor, Func, Infix, Operand, Program, Sign, Sym, Term};

pub(super) fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

/// A float literal: shortest round-trip digits, exponent form far from 1.
/// Exact on purpose: the text printers round to 10 digits
/// ([`crate::number_format::human`]), the generated code must not.
/// Non-finite values are an error (`quote` would panic, rustc would reject).
pub(super) fn float_lit(x: f64, function: &str) -> Result<Literal, EmitError> {
    if !x.is_finite() {
        return Err(EmitError::NonFinite { function: function.to_string(), value: x });
    }
    let a = x.abs();
    let mut s = if a == 0.0 || (1e-5..1e15).contains(&a) { format!("{a}") } else { format!("{a:e}") };
    if !s.contains(['.', 'e']) {
        s.push_str(".0");
    }
    Literal::from_str(&s).map_err(|e| EmitError::Syntax(format!("float literal {s}: {e}")))
}

/// A possibly negative float as tokens (`-` followed by the literal).
pub(super) fn float_tokens(x: f64, function: &str) -> Result<TokenStream, EmitError> {
    let lit = float_lit(x, function)?;
    Ok(if x < 0.0 { quote!(-#lit) } else { quote!(#lit) })
}

/// Where an operand stands, deciding parentheses (as in `symbolic::print`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Pos {
    /// Whole right-hand side, or a term of a sum.
    Top,
    /// A factor of a product.
    Factor,
    /// Receiver of a method call (`x.powi(3)`, `x.sin()`) or a lone
    /// denominator: anything compound is wrapped.
    Base,
}

/// Prints the [`Infix`] descriptions of one program as tokens.
pub(super) struct Printer<'a> {
    pub(super) ctx: &'a Ctx,
    pub(super) program: &'a Program,
    /// Final identifiers of the program's temporaries.
    pub(super) temp_names: &'a HashMap<Expr, Ident>,
    /// Tokens of each free symbol the function may read.
    pub(super) leaves: &'a HashMap<Sym, TokenStream>,
    pub(super) function: &'a str,
    /// Math through `eomgen_runtime::libm` functions instead of `f64` methods (std-only).
    pub(super) no_std: bool,
}

impl Printer<'_> {
    fn leaf(&self, s: Sym) -> Result<TokenStream, EmitError> {
        self.leaves.get(&s).cloned().ok_or_else(|| EmitError::UnexpectedSymbol {
            function: self.function.to_string(),
            symbol: format!("{s:?}"),
        })
    }

    fn num(&self, x: f64, pos: Pos) -> Result<TokenStream, EmitError> {
        let t = float_tokens(x, self.function)?;
        Ok(if x < 0.0 && pos != Pos::Top { quote!((#t)) } else { t })
    }

    pub(super) fn operand(&self, e: Expr, pos: Pos) -> Result<TokenStream, EmitError> {
        match self.program.operand(self.ctx, e) {
            Operand::Num(x) => self.num(x, pos),
            Operand::Sym(s) => self.leaf(s),
            Operand::Named(e) => {
                let name = self
                    .temp_names
                    .get(&e)
                    .ok_or_else(|| EmitError::Syntax(format!("temporary {e:?} of `{}` has no name", self.function)))?;
                Ok(quote!(#name))
            }
            Operand::Inline(d) => self.infix(&d, pos),
        }
    }

    pub(super) fn infix(&self, d: &Infix, pos: Pos) -> Result<TokenStream, EmitError> {
        Ok(match d {
            Infix::Num(x) => self.num(*x, pos)?,
            Infix::Sym(s) => self.leaf(*s)?,
            Infix::Sum(terms) => {
                let mut ts = TokenStream::new();
                for (i, (sign, t)) in terms.iter().enumerate() {
                    let term = self.term(t)?;
                    ts.extend(match (i, sign) {
                        (0, Sign::Plus) => term,
                        (0, Sign::Minus) => quote!(-#term),
                        (_, Sign::Plus) => quote!(+ #term),
                        (_, Sign::Minus) => quote!(- #term),
                    });
                }
                if pos == Pos::Top { ts } else { quote!((#ts)) }
            }
            Infix::Product(sign, t) => {
                let term = self.term(t)?;
                let ts = if sign.is_minus() { quote!(-#term) } else { term };
                let wrap = match pos {
                    Pos::Top => false,
                    Pos::Factor => sign.is_minus() || !t.den.is_empty(),
                    Pos::Base => true,
                };
                if wrap { quote!((#ts)) } else { ts }
            }
            Infix::Call(f, x) if self.no_std => {
                let arg = self.operand(*x, Pos::Top)?;
                let func = ident(match f {
                    Func::Sin => "sin",
                    Func::Cos => "cos",
                    Func::Sqrt => "sqrt",
                });
                quote!(eomgen_runtime::libm::#func(#arg))
            }
            Infix::Call(f, x) => {
                let recv = self.operand(*x, Pos::Base)?;
                match f {
                    Func::Sin => quote!(#recv.sin()),
                    Func::Cos => quote!(#recv.cos()),
                    Func::Sqrt => quote!(#recv.sqrt()),
                }
            }
        })
    }

    /// `b`, `b * b`, `b.powi(k)` (no_std: `libm::pow(b, k)`).
    fn factor(&self, f: &Factor, pos: Pos) -> Result<TokenStream, EmitError> {
        Ok(match f.exp {
            1 => self.operand(f.base, pos)?,
            2 => {
                let b = self.operand(f.base, Pos::Base)?;
                quote!(#b * #b)
            }
            k if self.no_std => {
                let b = self.operand(f.base, Pos::Top)?;
                let k = float_lit(f64::from(k), self.function)?;
                quote!(eomgen_runtime::libm::pow(#b, #k))
            }
            k => {
                let b = self.operand(f.base, Pos::Base)?;
                let k = Literal::i32_unsuffixed(i32::try_from(k).unwrap_or(i32::MAX));
                quote!(#b.powi(#k))
            }
        })
    }

    fn factors(&self, coeff: Option<f64>, fs: &[Factor]) -> Result<TokenStream, EmitError> {
        let mut ts = TokenStream::new();
        let mut first = true;
        if let Some(c) = coeff {
            ts.extend(float_tokens(c, self.function)?);
            first = false;
        }
        for f in fs {
            if !first {
                ts.extend(quote!(*));
            }
            first = false;
            ts.extend(self.factor(f, Pos::Factor)?);
        }
        Ok(ts)
    }

    /// `c * a * b / (d * e)` with `c > 0` (the sign is the caller's).
    fn term(&self, t: &Term) -> Result<TokenStream, EmitError> {
        let coeff = t.shows_coeff().then_some(t.coeff);
        let mut ts = self.factors(coeff, &t.num)?;
        match t.den.as_slice() {
            [] => {}
            [single] if single.exp == 1 => {
                let d = self.operand(single.base, Pos::Base)?;
                ts.extend(quote!(/ #d));
            }
            [single] if single.exp > 2 => {
                let d = self.factor(single, Pos::Base)?;
                ts.extend(quote!(/ #d));
            }
            many => {
                let d = self.factors(None, many)?;
                ts.extend(quote!(/ (#d)));
            }
        }
        Ok(ts)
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
