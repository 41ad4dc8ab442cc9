//! The Rust emitter: one module per model, implementing
//! [`eomgen_runtime::Dynamics`].
//!
//! Every method is a straight-line program of [`Program`](crate::symbolic::Program)
//! (CSE of the DAG): a `let` per named temporary, the outputs written into a
//! fixed array. The items around the methods (the parameter struct, the
//! model type, the impl blocks and their constants, the few delegating
//! methods) are built with `quote`, parsed by `syn` (so a bug in the
//! emitter is an [`EmitError`], not a compile error in the user's crate)
//! and formatted by `prettyplease`. The methods computing programs (nearly
//! all of the text) are written as text directly: their `///` lines,
//! attributes and signature (`item`), and the statements of the body, each
//! printed straight to one line when it fits and otherwise built as a small
//! syntax tree (`code`) and laid out by the same line-breaking algorithm with
//! the same boxes (`layout`); each stands in the skeleton as a marker item
//! until the text is assembled. The bytes are those `prettyplease` prints,
//! without parsing the methods. The CSE program of each function is computed once
//! ([`Outputs::compiled`](crate::outputs::Outputs::compiled)), shared with
//! the choice of the forward-dynamics route.
//! Output is deterministic: the same model gives the same bytes.
//!
//! The functions are those of [`crate::outputs`], restricted to
//! [`EmitOptions::functions`]. The module implements `Dynamics` only when the
//! selection holds every method of the trait; otherwise the selected trait
//! methods are inherent `pub fn`s with the same signatures.
//!
//! Parts: `printer` (expressions as one line of text or as `code`), `code`
//! (expressions and statements, their boxes and breaks), `layout` (line
//! breaking), `item` (a method as text), `function` (one function from its
//! table entry), `module` (the items), `header` (the `//` comment), `docs`
//! (the `///` lines made from text).

mod code;
mod docs;
mod function;
mod header;
mod item;
mod layout;
mod module;
mod printer;

use proc_macro2::TokenStream;
use quote::quote;

use super::{EmitError, EmitOptions};
use crate::derive::Derived;
pub use crate::outputs::quaternion_offsets;
use crate::outputs::{Outputs, completes_derivatives_trait, completes_trait};
use crate::symbolic::OpCounts;

/// Names of the functions of the generated code with their op counts, in
/// emission order (the header comment lists the same).
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionStats {
    /// The function's name in the generated code ([`crate::outputs::OutputFn::name`]).
    pub name: &'static str,
    /// Its operations as emitted.
    pub ops: OpCounts,
    /// `let` statements of its straight-line program.
    pub temporaries: usize,
}

/// Lints allowed on the generated items, each for a reason that is not a defect:
/// - `approx_constant`: model data may equal pi, 1/sqrt(2), ... to the digits given;
/// - `excessive_precision`, `unreadable_literal`: literals are shortest round-trip digits;
/// - `too_many_lines`, `similar_names`, `many_single_char_names`: straight-line
///   programs are long and name coordinates alike (`base_wx`, `base_wy`);
/// - `eq_op`: a few entries still print as `s - s` for a small sum `s`
///   (exactly 0): a numeric multiple of a sum is not yet distributed when
///   sums are collected (`symbolic::expr::Ctx::sum`);
/// - `suboptimal_flops`, `imprecise_flops`: the code follows the derived
///   expressions term by term (the interpreter evaluates the same order).
fn allowed_lints() -> TokenStream {
    quote! {
        #[allow(
            clippy::approx_constant,
            clippy::excessive_precision,
            clippy::unreadable_literal,
            clippy::too_many_lines,
            clippy::similar_names,
            clippy::many_single_char_names,
            clippy::suboptimal_flops,
            clippy::imprecise_flops,
            clippy::eq_op
        )]
    }
}

/// The module text and per-function statistics.
pub fn emit_with_stats(d: &Derived, opts: &EmitOptions) -> Result<(String, Vec<FunctionStats>), EmitError> {
    let cx = function::ModuleCx::new(d, opts);
    let outputs = Outputs::with_cse(d, cx.cse_options());
    let functions = outputs.closure(&opts.functions);
    let with_trait = completes_trait(&functions);
    let with_derivatives = completes_derivatives_trait(&functions);
    let methods = module::methods(&cx, &outputs, &functions, (with_trait, with_derivatives))?;
    let params = module::params_item(&cx)?;
    let ty = module::type_items(&d.model, &methods.inherent_fns);
    let dynamics = if with_trait { module::trait_impl(&d.model, &methods.trait_fns) } else { TokenStream::new() };
    let derivatives =
        if with_derivatives { module::derivatives_impl(&d.model, &methods.derivative_fns) } else { TokenStream::new() };
    let runtime_check = crate::runtime_version::runtime_check();
    let file = quote! {
        #runtime_check

        #params

        #ty

        #dynamics

        #derivatives
    };
    let parsed: syn::File = syn::parse2(file).map_err(|e| EmitError::Syntax(e.to_string()))?;
    // Items are spaced before the methods go in (their markers count as
    // items): the skeleton is a small part of the text.
    let body = fill_texts(&module::space_items(&prettyplease::unparse(&parsed)), &cx.texts.borrow())?;
    Ok((format!("{}{body}", header::header(d, opts, &methods.stats, with_trait)), methods.stats))
}

/// `text` with every marker item `__eomgen_item!(k);` replaced by the
/// `k`-th method written as text (at [`item::ITEM_INDENT`]).
fn fill_texts(text: &str, items: &[String]) -> Result<String, EmitError> {
    let mut out = String::with_capacity(text.len() + items.iter().map(String::len).sum::<usize>());
    let mut filled = 0;
    for line in text.split_inclusive('\n') {
        let body = line.trim_start_matches(' ');
        let k = body
            .strip_prefix(function::TEXT_MARKER)
            .and_then(|r| r.strip_prefix("!("))
            .and_then(|r| r.trim_end().strip_suffix(");"))
            .and_then(|k| k.parse::<usize>().ok());
        match k.and_then(|k| items.get(k)) {
            Some(_) if line.len() - body.len() != item::ITEM_INDENT => {
                return Err(EmitError::Syntax(format!("method at column {}", line.len() - body.len())));
            }
            Some(text) => {
                out.push_str(text);
                filled += 1;
            }
            None => out.push_str(line),
        }
    }
    if filled != items.len() {
        return Err(EmitError::Syntax(format!("{filled} of {} methods placed", items.len())));
    }
    Ok(out)
}

/// The module text of a derived model (see the module docs).
pub fn emit(d: &Derived, opts: &EmitOptions) -> Result<String, EmitError> {
    emit_with_stats(d, opts).map(|(text, _)| text)
}
