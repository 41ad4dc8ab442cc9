//! One method of a generated impl block as text: its `///` lines,
//! attributes, signature and body, laid out as `prettyplease` 0.3 prints
//! the item (its `impl_item_fn`, `signature`, `type_tuple`; the signature
//! goes through the same line breaker as the statements, [`super::layout`]).
//! The module skeleton holds a marker item in its place
//! ([`super::function::ModuleCx::item`]), so `syn` never parses a method.

use super::code::{Stmt, write_stmts};
use super::layout::{INDENT, Layout, push_spaces};

/// Indentation of a method (`impl T {` > `fn`).
pub(super) const ITEM_INDENT: usize = 4;

/// A return type: plain (`f64`, `[[f64; 3]; 4]`: no breaks) or a tuple of them.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Ty {
    Plain(String),
    Tuple(Vec<String>),
}

/// A method to write.
pub(super) struct Method<'s> {
    /// `///` lines (text after the `/// `; empty for `///`).
    pub(super) docs: Vec<String>,
    /// Attribute lines, e.g. `#[inline]`.
    pub(super) attrs: Vec<&'static str>,
    pub(super) public: bool,
    pub(super) name: &'s str,
    /// Arguments after `&self`, e.g. `q: &[f64; 7]`.
    pub(super) args: Vec<String>,
    pub(super) ret: Ty,
    pub(super) body: Vec<Stmt<'s>>,
}

impl Method<'_> {
    /// The item's lines at [`ITEM_INDENT`], each ending in `\n`.
    pub(super) fn text(&self) -> String {
        let mut out = String::with_capacity(256 + 48 * self.body.len());
        for doc in &self.docs {
            // `prettyplease` writes `#[doc = " text"]` as `///` and the text, trailing spaces trimmed.
            push_spaces(&mut out, ITEM_INDENT);
            out.push_str("/// ");
            out.push_str(doc);
            out.truncate(out.trim_end_matches(' ').len());
            out.push('\n');
        }
        for attr in &self.attrs {
            push_spaces(&mut out, ITEM_INDENT);
            out.push_str(attr);
            out.push('\n');
        }
        out = self.signature(out);
        out = write_stmts(&self.body, ITEM_INDENT + INDENT as usize, out);
        push_spaces(&mut out, ITEM_INDENT);
        out.push_str("}\n");
        out
    }

    /// `pub fn name(&self, args) -> ret {` and its line break, appended to
    /// `out`: `prettyplease`'s boxes of `impl_item_fn` up to the body.
    fn signature(&self, out: String) -> String {
        let mut p = Layout::new(ITEM_INDENT, out);
        p.cbox(INDENT);
        if self.public {
            p.word("pub ");
        }
        p.word("fn ");
        p.word(self.name);
        p.word("(");
        p.neverbreak();
        p.cbox(0);
        p.zerobreak();
        p.word("&self");
        for arg in &self.args {
            p.word(",");
            p.space();
            p.word(arg);
        }
        p.trailing_comma();
        p.shift(-INDENT);
        p.end();
        p.word(")");
        p.cbox(-INDENT);
        p.word(" -> ");
        ty(&mut p, &self.ret);
        p.end();
        p.nbsp();
        p.word("{");
        p.hardbreak();
        // The body follows: closing the box here prints it broken, as the
        // body's own hard breaks make it in `prettyplease`.
        p.end();
        p.finish()
    }
}

/// `prettyplease`'s `ty` for a return type (a one-element "tuple" is a
/// parenthesized type, as `syn` parses `(T)`).
fn ty<'a>(p: &mut Layout<'a>, ty: &'a Ty) {
    match ty {
        Ty::Plain(t) => p.word(t),
        Ty::Tuple(elems) if elems.len() == 1 => {
            p.word("(");
            p.word(&elems[0]);
            p.word(")");
        }
        Ty::Tuple(elems) => {
            p.word("(");
            p.cbox(INDENT);
            p.zerobreak();
            for (k, e) in elems.iter().enumerate() {
                p.word(e);
                if k + 1 == elems.len() {
                    p.trailing_comma();
                } else {
                    p.word(",");
                    p.space();
                }
            }
            p.shift(-INDENT);
            p.end();
            p.word(")");
        }
    }
}
