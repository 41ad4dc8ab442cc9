//! Doc comments of the generated items: every `///` line made from text
//! (the table's docs, parameter fields, the model type, operation counts,
//! helper parts) comes from here, so a rule for that text (escaping,
//! wrapping) has one place. Fixed lines are written in the `quote!` templates.

use proc_macro2::TokenStream;
use quote::quote;

use crate::symbolic::OpCounts;

/// One `///` line: `text` after a space, as rustdoc renders it.
pub(super) fn doc_line(text: &str) -> TokenStream {
    let line = format!(" {text}");
    quote!(#[doc = #line])
}

/// A `///` line for every line of `text`.
pub(super) fn doc_lines(text: &str) -> TokenStream {
    text.lines().map(doc_line).collect()
}

/// An empty `///` line, then the operation counts of a function.
pub(super) fn ops_doc(ops: &OpCounts) -> TokenStream {
    let line = format!(" Operations: {ops}.");
    quote! {
        #[doc = ""]
        #[doc = #line]
    }
}
