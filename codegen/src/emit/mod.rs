//! Emitters: from a [`Derived`](crate::derive::Derived) to source text.
//!
//! The straight-line programs themselves (which DAG nodes get a named `let`,
//! op counts) come from [`crate::symbolic::Program`]; this module holds what
//! every emitter shares: options, errors and the model hash (identifiers:
//! [`crate::ident`]).
//! [`rust`] turns the programs into a Rust module.

pub mod rust;

pub use crate::ident::{Namer, camel_ident, snake_ident};
use crate::outputs::Selection;

/// Options of the emitters.
#[derive(Debug, Clone)]
pub struct EmitOptions {
    /// Where the model came from (shown in the header comment), e.g. `models/satellite.toml`.
    pub source_name: Option<String>,
    /// The model file's bytes, hashed into the header comment (FNV-1a 64).
    /// Without them the canonical form of the validated model is hashed.
    pub source_bytes: Option<Vec<u8>>,
    /// Functions with more `let`s than this are split into helper functions
    /// of at most this many statements: rustc's debug info nests one scope
    /// per `let`, and a few thousand overflow its stack (and its time grows).
    pub max_statements_per_fn: usize,
    /// Emit code for `#![no_std]` crates: `sqrt` and `powi` become calls of
    /// `eomgen_runtime::libm` (the `f64` methods need `std`; `sin` and `cos`
    /// are `eomgen_runtime::math` calls in both modes). The
    /// crate then depends on `eomgen-runtime` with `default-features = false`.
    pub no_std: bool,
    /// The functions to emit (default: all). See [`crate::outputs`] for the
    /// names, and [`rust`] for what happens to the `Dynamics` impl.
    pub functions: Selection,
}

impl Default for EmitOptions {
    fn default() -> Self {
        EmitOptions {
            source_name: None,
            source_bytes: None,
            max_statements_per_fn: 400,
            no_std: false,
            functions: Selection::all(),
        }
    }
}

/// Why a model could not be emitted. Never a user-input problem for a
/// validated model; these guard the generated text itself.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EmitError {
    /// A constant in an expression is NaN or infinite (would not compile, or would poison results).
    #[error("non-finite constant {value} in `{function}`")]
    NonFinite {
        /// The generated function the constant is in.
        function: String,
        /// The constant.
        value: f64,
    },
    /// An expression of `function` contains a symbol the function has no argument for.
    #[error("`{function}` depends on {symbol}, which is not one of its arguments")]
    UnexpectedSymbol {
        /// The generated function.
        function: String,
        /// The symbol, debug-printed ([`Sym`](crate::symbolic::Sym), e.g. `Q(3)`).
        symbol: String,
    },
    /// A derivative function was selected but the model was derived without
    /// `DeriveOptions::derivatives`.
    #[error("`{function}` needs the derivatives: derive with `DeriveOptions {{ derivatives: true, .. }}`")]
    NotDerived {
        /// The selected derivative function.
        function: String,
    },
    /// The generated text did not parse as Rust (an emitter bug).
    #[error("generated code does not parse: {0}")]
    Syntax(String),
}

/// FNV-1a, 64 bit: a stable fingerprint of the model for the header comment.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_matches_reference_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }
}
