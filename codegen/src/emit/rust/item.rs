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

#[cfg(test)]
mod tests {
    use std::borrow::Cow;

    use super::*;
    use crate::emit::rust::code::Code;

    /// What `prettyplease` makes of `item` inside an impl block, without
    /// the `impl T {` and `}` lines.
    fn prettyplease_item(item: &str) -> String {
        let file = syn::parse_file(&format!("impl T {{ {item} }}")).expect("parses");
        let text = prettyplease::unparse(&file);
        let lines: Vec<&str> = text.lines().collect();
        lines[1..lines.len() - 1].iter().map(|l| format!("{l}\n")).collect()
    }

    /// Methods with short and long names, few and many arguments, plain and
    /// tuple return types: the text is `prettyplease`'s, whether or not the
    /// signature breaks.
    #[test]
    fn methods_lay_out_as_prettyplease_prints_them() {
        let names = ["f", "forward_dynamics", "inverse_dynamics_derivatives_part12"];
        let arg_sets: [&[&str]; 3] =
            [&[], &["q: &[f64; 7]", "_v: &[f64; 6]"], &["q: &[f64; 10]", "v: &[f64; 9]", "u: &[f64; 3]", "inputs: &[f64; 252]"]];
        let rets = [
            Ty::Plain("f64".into()),
            Ty::Plain("[[f64; 9]; 24]".into()),
            Ty::Tuple(vec!["[[f64; 18]; 18]".into(), "[[f64; 3]; 18]".into()]),
            Ty::Tuple(vec!["[[f64; 19]; 19]".into(), "[[f64; 19]; 19]".into(), "[[f64; 13]; 19]".into()]),
        ];
        let mut broken = 0;
        for (k, name) in names.iter().enumerate() {
            for args in arg_sets {
                for ret in &rets {
                    let public = k % 2 == 0;
                    let body = vec![Stmt::Tail(Code::Word(Cow::Borrowed("out")))];
                    let docs = vec!["Docs `with` code.".to_string(), String::new(), "Operations: 3 add.".to_string()];
                    let attrs = if args.is_empty() { vec!["#[inline]"] } else { Vec::new() };
                    let args = args.iter().map(|a| a.to_string()).collect();
                    let m = Method { docs, attrs, public, name, args, ret: ret.clone(), body };
                    let ret_text = match ret {
                        Ty::Plain(t) => t.clone(),
                        Ty::Tuple(ts) => format!("({})", ts.join(", ")),
                    };
                    let source = format!(
                        "/// Docs `with` code.\n///\n/// Operations: 3 add.\n{} {} fn {name}(&self, {}) -> {ret_text} {{ out }}",
                        m.attrs.join(" "),
                        if public { "pub" } else { "" },
                        m.args.join(", "),
                    );
                    let ours = m.text();
                    assert_eq!(ours, prettyplease_item(&source), "{source}");
                    broken += usize::from(ours.lines().any(|l| l.trim() == "&self,"));
                }
            }
        }
        assert!(broken > 5, "only {broken} signatures break");
    }
}
