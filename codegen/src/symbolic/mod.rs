//! Our own symbolic engine: a hash-consed expression DAG with simplification
//! at construction, derivatives, substitution and numeric evaluation.

mod calculus;
mod canonical;
mod cse;
mod eval;
mod expr;
mod linalg;
pub mod print;

pub use canonical::{Atom, CanonError, CanonOptions, Monomial, Poly};
pub use cse::{Chunk, CseOptions, OpCounts, Program, Temp, sanitize_ident};
pub use eval::{Env, Tape};
pub use expr::{Ctx, Expr, Node, Sym};
pub use linalg::{M3, V3, snap_unit};
pub use print::{Factor, Factors, Flavor, Func, Infix, Operand, RenderOptions, Rendered, Sign, SymNames, Term, render_entries};

#[cfg(test)]
mod proptests;
#[cfg(test)]
mod tests;
