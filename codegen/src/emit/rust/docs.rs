//! Doc comments of the generated items. Every `///` line of the module
//! comes from here, so a rule for their text (escaping, wrapping) has one place.

use proc_macro2::TokenStream;
use quote::quote;

/// One `///` line: `text` after a space, as rustdoc renders it.
pub(super) fn doc_line(text: &str) -> TokenStream {
    let line = format!(" {text}");
    quote!(#[doc = #line])
}

/// A `///` line for every line of `text`.
pub(super) fn doc_lines(text: &str) -> TokenStream {
    text.lines().map(doc_line).collect()
}
