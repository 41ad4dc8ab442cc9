//! Expressions and statements of the generated function bodies as a small
//! syntax tree, and their text.
//!
//! A statement that fits on its line is written by the printer
//! ([`super::printer`]) straight to text ([`Stmt::Line`]). For the others
//! the printer writes the expression as a flat run of operands and
//! operators, as the `quote!` tokens were; [`parse`] groups it by Rust's
//! precedence exactly as `syn` did, and [`Stmt::lay_out`] feeds the tree to
//! the line breaker ([`super::layout`]) with the boxes and breaks
//! `prettyplease` 0.3 uses for each kind of expression (its `expr.rs` and
//! `stmt.rs`), so the text is the same bytes as before.

use std::borrow::Cow;

use super::layout::{INDENT, Layout, push_spaces};
use crate::emit::EmitError;

/// A binary operator of the generated expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Op {
    Add,
    Sub,
    Mul,
    Div,
}

impl Op {
    fn text(self) -> &'static str {
        match self {
            Op::Add => "+",
            Op::Sub => "-",
            Op::Mul => "*",
            Op::Div => "/",
        }
    }

    fn precedence(self) -> u8 {
        match self {
            Op::Add | Op::Sub => 1,
            Op::Mul | Op::Div => 2,
        }
    }
}

/// An expression as `syn` parses the generated tokens; names are borrowed
/// from the function being emitted.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Code<'a> {
    /// An identifier, a literal or a path (`eomgen_runtime::math::sin`).
    Word(Cow<'a, str>),
    /// `p.name`: a field of the parameters.
    Param(&'a str),
    /// `base.member`.
    Field(Box<Code<'a>>, Cow<'a, str>),
    /// `-x`.
    Neg(Box<Code<'a>>),
    /// `(x)`.
    Paren(Box<Code<'a>>),
    /// `l op r`: both operands in one allocation.
    Binary(Box<[Code<'a>; 2]>, Op),
    /// `receiver.method(args)`.
    Method(Box<Code<'a>>, Cow<'a, str>, Vec<Code<'a>>),
    /// `path(args)`.
    Call(&'static str, Vec<Code<'a>>),
    /// `base[index]`.
    Index(Box<Code<'a>>, Cow<'a, str>),
    /// `&x`.
    Ref(Box<Code<'a>>),
    /// `[a, b, c]` of names (never one of `prettyplease`'s "simple" arrays
    /// of integer literals).
    Array(Vec<Code<'a>>),
    /// `(a, b)`: two or more elements.
    Tuple(Vec<Code<'a>>),
}

/// One element of a flat run: an operand or an operator (`-` is unary at
/// the start and after an operator, binary after an operand).
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Tok<'a> {
    Operand(Code<'a>),
    Plus,
    Minus,
    Star,
    Slash,
}

/// Groups a flat run by precedence, left-associative, unary `-` binding
/// tightest: the tree `syn` builds from the same tokens.
pub(super) fn parse<'a>(run: impl Iterator<Item = Tok<'a>>, function: &str) -> Result<Code<'a>, EmitError> {
    let mut it = run.peekable();
    let code = binary(&mut it, 0, function)?;
    match it.next() {
        None => Ok(code),
        Some(t) => Err(bug(function, &format!("unexpected {t:?}"))),
    }
}


fn bug(function: &str, what: &str) -> EmitError {
    EmitError::Syntax(format!("expression of `{function}`: {what}"))
}

fn binary<'a, I: Iterator<Item = Tok<'a>>>(
    it: &mut std::iter::Peekable<I>,
    min: u8,
    function: &str,
) -> Result<Code<'a>, EmitError> {
    let mut lhs = unary(it, function)?;
    loop {
        let op = match it.peek() {
            Some(Tok::Plus) => Op::Add,
            Some(Tok::Minus) => Op::Sub,
            Some(Tok::Star) => Op::Mul,
            Some(Tok::Slash) => Op::Div,
            _ => return Ok(lhs),
        };
        if op.precedence() < min {
            return Ok(lhs);
        }
        it.next();
        let rhs = binary(it, op.precedence() + 1, function)?;
        lhs = Code::Binary(Box::new([lhs, rhs]), op);
    }
}

fn unary<'a, I: Iterator<Item = Tok<'a>>>(it: &mut std::iter::Peekable<I>, function: &str) -> Result<Code<'a>, EmitError> {
    match it.next() {
        Some(Tok::Minus) => Ok(Code::Neg(Box::new(unary(it, function)?))),
        Some(Tok::Operand(c)) => Ok(c),
        other => Err(bug(function, &format!("operand expected, found {other:?}"))),
    }
}

/// `l op r` as `prettyplease`'s `expr_binary` lays it out.
fn lay_out_binary<'a>(p: &mut Layout<'a>, l: &'a Code<'_>, op: &'a str, r: &'a Code<'_>) {
    p.ibox(INDENT);
    p.ibox(-INDENT);
    l.lay_out(p);
    p.end();
    p.space();
    p.word(op);
    p.nbsp();
    r.lay_out(p);
    p.end();
}

/// `open elems close` with the elements broken one per line when they do not fit.
fn bracketed<'a>(p: &mut Layout<'a>, open: &'a str, elems: &'a [Code<'_>], close: &'a str) {
    p.word(open);
    p.cbox(INDENT);
    p.zerobreak();
    elements(p, elems);
    p.shift(-INDENT);
    p.end();
    p.word(close);
}

impl<'c> Code<'c> {
    /// `prettyplease`'s `expr` for the kinds of expression here.
    fn lay_out<'a>(&'a self, p: &mut Layout<'a>) {
        match self {
            Code::Word(s) => p.word(s),
            Code::Param(..) | Code::Field(..) | Code::Method(..) => {
                p.cbox(INDENT);
                self.lay_out_prefix(p);
                p.end();
            }
            Code::Neg(x) => {
                p.word("-");
                x.lay_out(p);
            }
            Code::Paren(x) => {
                p.word("(");
                x.lay_out(p);
                p.word(")");
            }
            Code::Binary(lr, op) => {
                let [l, r] = &**lr;
                lay_out_binary(p, l, op.text(), r);
            }
            Code::Call(path, args) => {
                p.word(path);
                p.word("(");
                call_args(p, args);
                p.word(")");
            }
            Code::Index(base, i) => {
                base.lay_out(p);
                p.word("[");
                p.word(i);
                p.word("]");
            }
            Code::Ref(x) => {
                p.word("&");
                x.lay_out(p);
            }
            // `prettyplease`'s `expr_tuple`.
            Code::Tuple(elems) => bracketed(p, "(", elems, ")"),
            Code::Array(elems) if elems.is_empty() => p.word("[]"),
            // `prettyplease`'s `expr_array` of elements that are not simple.
            Code::Array(elems) => bracketed(p, "[", elems, "]"),
        }
    }

    /// `prettyplease`'s `prefix_subexpr`: a receiver chain without its own box.
    fn lay_out_prefix<'a>(&'a self, p: &mut Layout<'a>) {
        match self {
            Code::Param(name) => {
                p.cbox(-INDENT);
                p.word("p");
                p.end();
                p.zerobreak();
                p.word(".");
                p.word(name);
            }
            Code::Field(base, member) => {
                base.lay_out_prefix(p);
                p.zerobreak();
                p.word(".");
                p.word(member);
            }
            Code::Method(recv, method, args) => {
                recv.lay_out_prefix(p);
                p.zerobreak();
                p.word(".");
                p.word(method);
                p.cbox(0);
                p.word("(");
                call_args(p, args);
                p.word(")");
                p.end();
            }
            Code::Call(path, args) => {
                p.cbox(-INDENT);
                p.word(path);
                p.end();
                p.word("(");
                call_args(p, args);
                p.word(")");
            }
            Code::Index(base, i) => {
                base.lay_out_prefix(p);
                p.word("[");
                p.word(i);
                p.word("]");
            }
            _ => {
                p.cbox(-INDENT);
                self.lay_out(p);
                p.end();
            }
        }
    }

    /// One-line text that tokenizes to this expression (`-` spaced off, so
    /// `- 2.0` stays a negation of a literal, as `quote!` wrote it).
    #[cfg(test)]
    pub(super) fn write_flat(&self, out: &mut String) {
        self.write_line(out, "- ");
    }

    /// The expression on one line, unary minus written as `neg`: with `"-"`
    /// the layout of a box that fits (every break its blank space).
    pub(super) fn write_line(&self, out: &mut String, neg: &str) {
        match self {
            Code::Word(s) => out.push_str(s),
            Code::Param(name) => {
                out.push_str("p.");
                out.push_str(name);
            }
            Code::Field(base, member) => {
                base.write_line(out, neg);
                out.push('.');
                out.push_str(member);
            }
            Code::Neg(x) => {
                out.push_str(neg);
                x.write_line(out, neg);
            }
            Code::Paren(x) => {
                out.push('(');
                x.write_line(out, neg);
                out.push(')');
            }
            Code::Binary(lr, op) => {
                let [l, r] = &**lr;
                l.write_line(out, neg);
                out.push(' ');
                out.push_str(op.text());
                out.push(' ');
                r.write_line(out, neg);
            }
            Code::Method(recv, method, args) => {
                recv.write_line(out, neg);
                out.push('.');
                out.push_str(method);
                write_list(out, ('(', ')'), args, neg);
            }
            Code::Call(path, args) => {
                out.push_str(path);
                write_list(out, ('(', ')'), args, neg);
            }
            Code::Index(base, i) => {
                base.write_line(out, neg);
                out.push('[');
                out.push_str(i);
                out.push(']');
            }
            Code::Ref(x) => {
                out.push('&');
                x.write_line(out, neg);
            }
            Code::Array(elems) => write_list(out, ('[', ']'), elems, neg),
            Code::Tuple(elems) => write_list(out, ('(', ')'), elems, neg),
        }
    }
}

/// Comma-separated elements, the last with a trailing comma when its line
/// breaks (`prettyplease`'s `trailing_comma` loop).
fn elements<'a>(p: &mut Layout<'a>, elems: &'a [Code<'_>]) {
    for (k, e) in elems.iter().enumerate() {
        e.lay_out(p);
        if k + 1 == elems.len() {
            p.trailing_comma();
        } else {
            p.word(",");
            p.space();
        }
    }
}

/// `open a, b, c close` on one line (call arguments, array elements).
fn write_list(out: &mut String, (open, close): (char, char), items: &[Code<'_>], neg: &str) {
    out.push(open);
    for (k, a) in items.iter().enumerate() {
        if k > 0 {
            out.push_str(", ");
        }
        a.write_line(out, neg);
    }
    out.push(close);
}

/// `prettyplease`'s `call_args` (none of ours is block-like).
fn call_args<'a>(p: &mut Layout<'a>, args: &'a [Code<'_>]) {
    p.cbox(INDENT);
    p.zerobreak();
    elements(p, args);
    p.shift(-INDENT);
    p.end();
}

/// A statement of a straight-line body.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Stmt<'a> {
    /// `let name = value;`
    Let(&'a str, Code<'a>),
    /// `let [a, _, c] = value;`: names (or `_`) bound to an array's entries.
    LetArray(Vec<&'a str>, Code<'a>),
    /// `place = value;`
    Assign(Code<'a>, Code<'a>),
    /// `value` ending the block (no `;`).
    Tail(Code<'a>),
    /// A statement already written on one line that fits
    /// ([`fits_line`]), without indentation and newline.
    Line(String),
}

/// Whether a statement written on one line (with its `;`) fits at column
/// `indent`: then [`write_stmts`] prints it as it is.
pub(super) fn fits_line(line: &str, indent: usize) -> bool {
    line.len() <= Layout::line_space(indent)
}

impl Stmt<'_> {
    /// `prettyplease`'s `stmt` for a `let` and for an assignment with `;`.
    fn lay_out<'a>(&'a self, p: &mut Layout<'a>) {
        match self {
            Stmt::Let(name, value) => {
                p.ibox(0);
                p.word("let ");
                p.word(name);
                p.word(" = ");
                p.neverbreak();
                value.lay_out(p);
                p.end();
                p.word(";");
            }
            Stmt::LetArray(names, value) => {
                // `prettyplease`'s `pat_slice` has no box of its own.
                p.ibox(0);
                p.word("let ");
                p.word("[");
                for (k, name) in names.iter().enumerate() {
                    p.word(name);
                    if k + 1 == names.len() {
                        p.trailing_comma();
                    } else {
                        p.word(",");
                        p.space();
                    }
                }
                p.word("]");
                p.word(" = ");
                p.neverbreak();
                value.lay_out(p);
                p.end();
                p.word(";");
            }
            Stmt::Assign(place, value) => {
                p.ibox(0);
                p.ibox(0);
                place.lay_out(p);
                p.word(" = ");
                p.neverbreak();
                value.lay_out(p);
                p.end();
                p.word(";");
                p.end();
            }
            Stmt::Tail(value) => {
                p.ibox(0);
                value.lay_out(p);
                p.end();
            }
            // Never reached from `write_stmts` (a `Line` fits).
            Stmt::Line(text) => p.word(text),
        }
        p.hardbreak();
    }

    /// The statement on one line (without indentation and newline).
    fn write_line(&self, out: &mut String) {
        match self {
            Stmt::Let(name, value) => {
                out.push_str("let ");
                out.push_str(name);
                out.push_str(" = ");
                value.write_line(out, "-");
            }
            Stmt::LetArray(names, value) => {
                out.push_str("let [");
                out.push_str(&names.join(", "));
                out.push_str("] = ");
                value.write_line(out, "-");
            }
            Stmt::Assign(place, value) => {
                place.write_line(out, "-");
                out.push_str(" = ");
                value.write_line(out, "-");
            }
            Stmt::Tail(value) => {
                value.write_line(out, "-");
                return;
            }
            Stmt::Line(text) => {
                out.push_str(text);
                return;
            }
        }
        out.push(';');
    }
}

/// The statements as lines indented by `indent` columns, each ending in `\n`,
/// appended to `out`. A statement that fits in the line (with its `;`)
/// prints on one line, every break as its blank space, which is what the
/// layout gives then (no break is ever taken in a box that fits); only the
/// longer ones go through [`Layout`]. Each statement is laid out on its
/// own: `prettyplease` ends one with a hard break in the broken block of
/// the body, which leaves nothing pending for the next.
pub(super) fn write_stmts(stmts: &[Stmt<'_>], indent: usize, out: String) -> String {
    let space = Layout::line_space(indent);
    // One printer for the body: its buffers are reused statement to statement.
    let mut p = Layout::new(indent, out);
    for s in stmts {
        let out = p.text_mut();
        let start = out.len();
        push_spaces(out, indent);
        s.write_line(out);
        if out.len() - start - indent <= space {
            out.push('\n');
        } else {
            out.truncate(start);
            p.restart(indent);
            s.lay_out(&mut p);
            p.flush();
        }
    }
    p.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic generator of runs shaped like the printer's: sums of
    /// products of names, literals, parameters, parentheses, method and
    /// function calls, with names long enough to make lines wrap.
    struct Gen(u64);

    const NAMES: [&str; 6] = ["q0", "t12", "vel_link2_wz", "r_forearm_link_10", "inv_d_3", "aba_12_articulated_inertia_55"];

    impl Gen {
        fn below(&mut self, n: u64) -> u64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 33) % n
        }

        fn pick(&mut self) -> &'static str {
            NAMES[self.below(NAMES.len() as u64) as usize]
        }

        fn atom(&mut self, depth: u32) -> Code<'static> {
            let choice = if depth == 0 { self.below(3) } else { self.below(8) };
            match choice {
                0 => Code::Word(Cow::Borrowed(self.pick())),
                1 => Code::Param(self.pick()),
                2 => Code::Word(Cow::Borrowed(["2.0", "0.5", "1e-20", "9.81"][self.below(4) as usize])),
                3 | 4 => Code::Paren(Box::new(parse(self.run(depth - 1).into_iter(), "t").unwrap())),
                5 => Code::Method(Box::new(self.atom(depth - 1)), ["sin", "cos", "sqrt"][self.below(3) as usize].into(), vec![]),
                6 => Code::Method(Box::new(self.atom(depth - 1)), "powi".into(), vec![Code::Word(Cow::Borrowed("3"))]),
                _ => {
                    let arg = parse(self.run(depth - 1).into_iter(), "t").unwrap();
                    Code::Call("eomgen_runtime::libm::pow", vec![arg, Code::Word(Cow::Borrowed("3.0"))])
                }
            }
        }

        fn run(&mut self, depth: u32) -> Vec<Tok<'static>> {
            let mut run = Vec::new();
            for t in 0..1 + self.below(5) {
                match (t, self.below(2)) {
                    (0, 0) => {}
                    (0, _) => run.push(Tok::Minus),
                    (_, 0) => run.push(Tok::Plus),
                    _ => run.push(Tok::Minus),
                }
                for f in 0..1 + self.below(4) {
                    if f > 0 {
                        run.push(if self.below(5) == 0 { Tok::Slash } else { Tok::Star });
                    }
                    run.push(Tok::Operand(self.atom(depth)));
                }
            }
            run
        }
    }

    fn flat(run: &[Tok<'_>]) -> String {
        let mut s = String::new();
        for t in run {
            match t {
                Tok::Operand(c) => c.write_flat(&mut s),
                Tok::Plus => s.push('+'),
                Tok::Minus => s.push('-'),
                Tok::Star => s.push('*'),
                Tok::Slash => s.push('/'),
            }
            s.push(' ');
        }
        s
    }

    /// What `prettyplease` makes of `stmts` as the body of a method.
    fn prettyplease_body(stmts: &str) -> String {
        let file = syn::parse_file(&format!("impl T {{ fn f(&self) {{ {stmts} }} }}")).expect("parses");
        let text = prettyplease::unparse(&file);
        let lines: Vec<&str> = text.lines().collect();
        // `impl T {`, `    fn f(&self) {`, the body, `    }`, `}`.
        lines[2..lines.len() - 2].iter().map(|l| format!("{l}\n")).collect()
    }

    /// The tree the run parses into and its layout are those of `syn` and
    /// `prettyplease`, on expressions up to several lines long.
    #[test]
    fn statements_lay_out_as_prettyplease_prints_them() {
        let mut g = Gen(7);
        let mut wrapped = 0;
        for case in 0..300 {
            let name = format!("t_{case}");
            let mut stmts = Vec::new();
            let mut source = String::new();
            for k in 0..3 {
                let run = g.run(2);
                source.push_str(&match k {
                    0 => format!("let t_{case} = {};", flat(&run)),
                    1 => format!("out[3][4] = {};", flat(&run)),
                    _ => format!("out.1[2] = {};", flat(&run)),
                });
                let value = parse(run.into_iter(), "t").unwrap();
                stmts.push(match k {
                    0 => Stmt::Let(&name, value),
                    1 => Stmt::Assign(Code::Index(Box::new(Code::Index(Box::new(Code::Word("out".into())), "3".into())), "4".into()), value),
                    _ => Stmt::Assign(Code::Index(Box::new(Code::Field(Box::new(Code::Word("out".into())), "1".into())), "2".into()), value),
                });
            }
            let ours = write_stmts(&stmts, 8, String::new());
            assert_eq!(ours, prettyplease_body(&source), "case {case}: {source}");
            wrapped += usize::from(ours.lines().count() > 3);
        }
        assert!(wrapped > 50, "only {wrapped} cases wrap lines");
    }

    /// Array patterns, calls with an array argument and array tails, short
    /// and long enough to wrap, as `prettyplease` prints them.
    #[test]
    fn arrays_lay_out_as_prettyplease_prints_them() {
        let mut g = Gen(11);
        let mut wrapped = 0;
        for case in 0..120 {
            let len = 1 + g.below(if case % 3 == 0 { 4 } else { 40 }) as usize;
            let names: Vec<&str> = (0..len).map(|_| if g.below(6) == 0 { "_" } else { g.pick() }).collect();
            let elems = |names: &[&'static str]| {
                Code::Array(names.iter().map(|n| Code::Word(Cow::Borrowed(*n))).collect())
            };
            let named: Vec<&'static str> = names.iter().map(|n| if *n == "_" { "q0" } else { *n }).collect();
            let mut args = vec![Code::Word(Cow::Borrowed("q")), Code::Word(Cow::Borrowed("v"))];
            args.truncate(g.below(3) as usize);
            if g.below(4) > 0 {
                args.push(Code::Ref(Box::new(elems(&named[..1 + g.below(len as u64) as usize]))));
            }
            let call = Code::Method(Box::new(Code::Word(Cow::Borrowed("self"))), "fn_with_a_long_name_part12".into(), args);
            let mut call_text = String::new();
            call.write_flat(&mut call_text);
            let stmts = vec![
                Stmt::LetArray(names.clone(), Code::Word(Cow::Borrowed("*inputs"))),
                Stmt::LetArray(named.clone(), call),
                Stmt::Tail(elems(&named)),
            ];
            let source = format!(
                "let [{}] = *inputs; let [{}] = {call_text}; [{}]",
                names.join(", "),
                named.join(", "),
                named.join(", ")
            );
            let ours = write_stmts(&stmts, 8, String::new());
            assert_eq!(ours, prettyplease_body(&source), "case {case}: {source}");
            wrapped += usize::from(ours.lines().count() > 3);
        }
        assert!(wrapped > 30, "only {wrapped} cases wrap lines");
    }

    #[test]
    fn runs_group_by_precedence() {
        let w = |s: &'static str| Tok::Operand(Code::Word(Cow::Borrowed(s)));
        let run = vec![Tok::Minus, w("a"), Tok::Star, w("b"), Tok::Minus, w("c"), Tok::Slash, w("d"), Tok::Plus, w("e")];
        let mut text = String::new();
        parse(run.into_iter(), "f").unwrap().write_flat(&mut text);
        assert_eq!(text, "- a * b - c / d + e");
        let tree = parse(vec![w("a"), Tok::Minus, w("b"), Tok::Minus, w("c")].into_iter(), "f").unwrap();
        let Code::Binary(operands, Op::Sub) = tree else { panic!("not a difference: {tree:?}") };
        assert!(matches!(operands[0], Code::Binary(_, Op::Sub)), "left-associative");
        assert!(parse(vec![w("a"), Tok::Plus].into_iter(), "f").is_err());
        assert!(parse(vec![w("a"), w("b")].into_iter(), "f").is_err());
    }
}
