//! Doc comments of the generated items: every `///` line made from text
//! (the table's docs, parameter fields, the model type, operation counts)
//! comes from here, so a rule for that text (escaping, wrapping) has one
//! place; as tokens for the items `prettyplease` prints, as text for the
//! methods written directly ([`super::item`]). Fixed lines are written in
//! the `quote!` templates, the helper parts' line in `function`.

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

/// The text of a `///` line for every line of `text` (see [`doc_lines`]).
pub(super) fn doc_texts(text: &str) -> impl Iterator<Item = String> + '_ {
    text.lines().map(str::to_string)
}

/// An empty `///` line, then the operation counts of a function (texts).
pub(super) fn ops_doc_texts(ops: &OpCounts) -> [String; 2] {
    [String::new(), format!("Operations: {ops}.")]
}
