//! One generated function from its table entry: the CSE program of its
//! expressions as `let`s, the outputs written into a fixed array, and for
//! long programs helper parts of at most `max_statements` statements.

use std::borrow::Cow;
use std::cell::RefCell;
use std::collections::BTreeSet;
use std::ops::Range;

use rustc_hash::FxHashMap as HashMap;

use proc_macro2::{Ident, Literal, TokenStream};
use quote::quote;

use super::FunctionStats;
use super::code::{Code, Stmt, fits_line};
use super::docs::{doc_texts, ops_doc_texts};
use super::item::{ITEM_INDENT, Method, Ty};
use super::printer::{Printer, ident};
use crate::derive::Derived;
use crate::emit::{EmitError, EmitOptions};
use crate::ident::Namer;
use crate::outputs::{Arg, Compiled, OutputFn, Shape};
use crate::symbolic::{Chunk, CseOptions, Expr, Node, Program, Sym};

/// Everything one model's functions share.
pub(super) struct ModuleCx<'a> {
    pub(super) d: &'a Derived,
    /// Field identifier of every symbolic parameter, in `Sym::P` order.
    pub(super) param_fields: Vec<Ident>,
    /// The same as text.
    param_names: Vec<String>,
    /// Identifiers of q, v and u entries in their functions (`base_qx`, `wheel_x_rate`).
    q_idents: Vec<String>,
    v_idents: Vec<String>,
    u_idents: Vec<String>,
    /// Names of the accelerations `vdot[i]`.
    a_idents: Vec<String>,
    /// See [`EmitOptions::no_std`].
    no_std: bool,
    /// See [`EmitOptions::max_statements_per_fn`].
    max_statements: usize,
    /// Methods written as text: the tokens hold a marker item in their
    /// place ([`ModuleCx::item`]).
    pub(super) texts: RefCell<Vec<String>>,
    /// Text of each float literal printed so far, by the bits of its
    /// magnitude: the same few constants recur in every function, and the
    /// shortest-digits formatting is the dearest part of printing one.
    literals: RefCell<HashMap<u64, String>>,
}

/// Indentation of a statement of a method body (`impl T {` > `fn` > body).
const BODY_INDENT: usize = ITEM_INDENT + 4;

/// The macro name of the marker item `__eomgen_item!(k);` standing for
/// the `k`-th method written as text until the module text is assembled.
pub(super) const TEXT_MARKER: &str = "__eomgen_item";

/// A function's tokens (a marker item), the helper parts it calls
/// (inherent methods, markers too) and its statistics.
pub(super) struct Emitted {
    pub(super) tokens: TokenStream,
    pub(super) helpers: TokenStream,
    pub(super) stats: FunctionStats,
}

/// Reserved in every function: arguments, outputs, the parameter binding.
const RESERVED: &[&str] = &["q", "v", "u", "vdot", "p", "out", "params", "self"];

impl ModuleCx<'_> {
    pub(super) fn new<'a>(d: &'a Derived, opts: &EmitOptions) -> ModuleCx<'a> {
        let mut fields = Namer::new();
        let param_names: Vec<String> = d.params.iter().map(|p| fields.fresh(&p.ident)).collect();
        let param_fields = param_names.iter().map(|p| ident(p)).collect();
        // Coordinates get their own namespace per function; names are unique
        // among themselves and never clash with the reserved ones.
        let mut state = Namer::new();
        for r in RESERVED {
            state.reserve(r);
        }
        let m = &d.model;
        let q_idents = m.q_names().iter().map(|n| state.fresh(n)).collect();
        let v_idents = m.v_names().iter().map(|n| state.fresh(n)).collect();
        let u_idents = m.u_names().iter().map(|n| state.fresh(n)).collect();
        let a_idents = m.v_names().iter().map(|n| state.fresh(&format!("{n}_dot"))).collect();
        let (no_std, max_statements) = (opts.no_std, opts.max_statements_per_fn.max(1));
        let texts = RefCell::new(Vec::new());
        ModuleCx { d, param_fields, param_names, q_idents, v_idents, u_idents, a_idents, no_std, max_statements, texts, literals: RefCell::default() }
    }

    /// The marker item standing for `method`, written now as text.
    fn item(&self, method: &Method<'_>) -> TokenStream {
        let mut texts = self.texts.borrow_mut();
        let k = Literal::usize_unsuffixed(texts.len());
        texts.push(method.text());
        let marker = ident(TEXT_MARKER);
        quote!(#marker!(#k);)
    }

    /// Options of the CSE runs of this module's functions: temporaries avoid
    /// the reserved names and the coordinates.
    pub(super) fn cse_options(&self) -> CseOptions {
        CseOptions { reserved: self.reserved(), depth_first: true, ..CseOptions::default() }
    }

    fn idents(&self, a: Arg) -> &[String] {
        match a {
            Arg::Q => &self.q_idents,
            Arg::V => &self.v_idents,
            Arg::U => &self.u_idents,
            Arg::A => &self.a_idents,
        }
    }

    /// Names temporaries must not take: the reserved ones and the coordinates.
    fn reserved(&self) -> Vec<String> {
        let mut reserved: Vec<String> = RESERVED.iter().map(|s| s.to_string()).collect();
        for a in [Arg::Q, Arg::V, Arg::U, Arg::A] {
            reserved.extend(self.idents(a).iter().cloned());
        }
        reserved
    }

    /// Tokens of every symbol in `used`: coordinates by name, parameters
    /// through `p`; a symbol of an array the function does not take is an error.
    fn leaves(&self, f: &OutputFn, used: &BTreeSet<Sym>) -> Result<HashMap<Sym, Code<'_>>, EmitError> {
        let mut leaves = HashMap::default();
        for &s in used {
            let tokens = match (s, Arg::of(s)) {
                (Sym::P(i), _) => self.param_names.get(i as usize).map(|p| Code::Param(p)),
                (Sym::Q(i) | Sym::V(i) | Sym::U(i) | Sym::A(i), Some(a)) if f.args.contains(&a) => {
                    self.idents(a).get(i as usize).map(|n| Code::Word(Cow::Borrowed(n)))
                }
                _ => None,
            };
            let tokens = tokens.ok_or_else(|| EmitError::UnexpectedSymbol {
                function: f.name.to_string(),
                symbol: format!("{s:?}"),
            })?;
            leaves.insert(s, tokens);
        }
        Ok(leaves)
    }

    /// The function `f` computing `exprs` by `compiled` (the CSE of `exprs`
    /// with [`ModuleCx::cse_options`]), `pub` when `public`.
    pub(super) fn function(
        &self,
        f: &OutputFn,
        exprs: &[Expr],
        compiled: &Compiled,
        public: bool,
    ) -> Result<Emitted, EmitError> {
        let fx = FnCx::new(self, f, exprs, &compiled.program)?;
        let chunks = fx.chunks();
        let tail = if chunks.is_empty() { fx.tail_temp() } else { None };
        let (ret, mut result) = fx.result(tail)?;
        let assigns = match &mut result {
            Ending::Filled(_, assigns) => std::mem::take(assigns),
            Ending::Tail(_) => Vec::new(),
        };
        let filled = !assigns.is_empty();
        let (args, mut body, helpers) =
            if chunks.is_empty() { fx.straight_body(tail, assigns)? } else { fx.chunked_body(&chunks, assigns)? };
        match result {
            Ending::Tail(value) => body.push(value),
            Ending::Filled(zero, _) if !filled => body.push(Stmt::Tail(zero)),
            Ending::Filled(zero, _) => {
                body.insert(0, Stmt::Let("mut out", zero));
                body.push(Stmt::Tail(out()));
            }
        }
        let ops = compiled.ops;
        let mut attrs = Vec::new();
        if ops.total() <= 40 {
            attrs.push("#[inline]");
        }
        // The derivatives return tuples of fixed-size matrices.
        if matches!(f.shape, Shape::Matrices(_)) {
            attrs.push("#[allow(clippy::type_complexity)]");
        }
        let docs = doc_texts(f.doc).chain(ops_doc_texts(&ops)).collect();
        let tokens = self.item(&Method { docs, attrs, public, name: f.name, args, ret, body });
        let stats = FunctionStats { name: f.name, ops, temporaries: fx.program.temps.len() };
        Ok(Emitted { tokens, helpers, stats })
    }

    /// Arguments `q: &[f64; NQ]`, ... of a function (`_q` when no symbol of
    /// the array is in `arg_used`), and the prologue destructuring the
    /// coordinates in `destructured` and binding `p` when it reads parameters.
    fn prologue(
        &self,
        args: &[Arg],
        arg_used: &BTreeSet<Sym>,
        destructured: &BTreeSet<Sym>,
    ) -> (Vec<String>, Vec<Stmt<'_>>) {
        let m = &self.d.model;
        let mut body = Vec::new();
        let mut arg_tokens = Vec::new();
        for &a in args {
            let n = a.len(m);
            let name = a.name();
            let passed = (0..n).any(|i| arg_used.contains(&a.sym(i)));
            let read = (0..n).any(|i| destructured.contains(&a.sym(i)));
            let unused = if passed || read { "" } else { "_" };
            arg_tokens.push(format!("{unused}{name}: &[f64; {n}]"));
            if read {
                body.push(self.destructure(a, destructured));
            }
        }
        if destructured.iter().any(|s| matches!(s, Sym::P(_))) {
            body.push(Stmt::Let("p", Code::Word(Cow::Borrowed("&self.params"))));
        }
        (arg_tokens, body)
    }

    /// `let [q0, _, q2] = *q;`: the entries of `a` in `destructured` by name.
    fn destructure(&self, a: Arg, destructured: &BTreeSet<Sym>) -> Stmt<'_> {
        let idents = self.idents(a);
        let pats = (0..a.len(&self.d.model))
            .map(|i| if destructured.contains(&a.sym(i)) { idents[i].as_str() } else { "_" })
            .collect();
        Stmt::LetArray(pats, Code::Word(Cow::Owned(format!("*{}", a.name()))))
    }
}

/// One function being emitted: its program, the names of its temporaries
/// and the tokens of its leaves.
struct FnCx<'a> {
    cx: &'a ModuleCx<'a>,
    f: &'a OutputFn,
    exprs: &'a [Expr],
    /// Symbols the function reads.
    used: BTreeSet<Sym>,
    program: &'a Program,
    /// Final name of each temporary, by index.
    temp_names: Vec<Cow<'a, str>>,
    leaves: HashMap<Sym, Code<'a>>,
}

impl<'a> FnCx<'a> {
    fn new(
        cx: &'a ModuleCx<'a>,
        f: &'a OutputFn,
        exprs: &'a [Expr],
        program: &'a Program,
    ) -> Result<FnCx<'a>, EmitError> {
        let ctx = &cx.d.ctx;
        let used: BTreeSet<Sym> = if program.outputs == exprs {
            program.symbols().iter().copied().collect()
        } else {
            ctx.reachable(exprs)
                .into_iter()
                .filter_map(|e| match ctx.node(e) {
                    Node::Sym(s) => Some(*s),
                    _ => None,
                })
                .collect()
        };
        let leaves = cx.leaves(f, &used)?;
        // Final temporary names: snake_case, unique against the coordinates.
        // CSE names are already unique and avoid the reserved names and the
        // coordinates (`ModuleCx::cse_options`): when all are snake_case they stay.
        let temp_names = if program.temps.iter().all(|t| crate::ident::is_snake_case(&t.name)) {
            program.temps.iter().map(|t| Cow::Borrowed(t.name.as_str())).collect()
        } else {
            let mut namer = Namer::new();
            for r in &cx.reserved() {
                namer.reserve(r);
            }
            program.temps.iter().map(|t| Cow::Owned(namer.fresh(&t.name))).collect()
        };
        Ok(FnCx { cx, f, exprs, used, program, temp_names, leaves })
    }

    fn printer(&self) -> Printer<'_> {
        Printer {
            ctx: &self.cx.d.ctx,
            program: self.program,
            temp_names: &self.temp_names,
            leaves: &self.leaves,
            function: self.f.name,
            no_std: self.cx.no_std,
            literals: &self.cx.literals,
        }
    }

    /// `let name = rhs;` of temporary `i`: written as text when it fits
    /// on its line (most do), else as a tree for the line breaker.
    fn let_statement(&self, i: usize) -> Result<Stmt<'_>, EmitError> {
        let (name, rhs) = (self.name_of(i), self.program.rhs(&self.cx.d.ctx, i));
        let mut line = String::with_capacity(2 * BODY_INDENT + name.len() + 64);
        line.push_str("let ");
        line.push_str(name);
        line.push_str(" = ");
        self.printer().expr_line(&rhs, &mut line)?;
        line.push(';');
        if fits_line(&line, BODY_INDENT) {
            return Ok(Stmt::Line(line));
        }
        Ok(Stmt::Let(name, self.printer().expr(&rhs)?))
    }

    fn name_of(&self, i: usize) -> &str {
        &self.temp_names[i]
    }

    /// Symbols printed directly by `roots` (not through a temporary).
    fn direct_leaves(&self, mut roots: Vec<Expr>) -> BTreeSet<Sym> {
        let ctx = &self.cx.d.ctx;
        let mut found = BTreeSet::new();
        while let Some(x) = roots.pop() {
            match ctx.node(x) {
                Node::Sym(s) => {
                    found.insert(*s);
                }
                Node::Num(_) => {}
                _ if self.program.is_named(x) => {}
                _ => roots.extend_from_slice(ctx.children(x)),
            }
        }
        found
    }

    /// Symbols the right-hand sides of temporaries `range` print directly.
    fn temp_leaves(&self, range: Range<usize>) -> BTreeSet<Sym> {
        let ctx = &self.cx.d.ctx;
        self.direct_leaves(range.flat_map(|i| ctx.children(self.program.temps[i].expr).to_vec()).collect())
    }

    /// Long programs go into helper functions of at most `max_statements`
    /// lets each: rustc's debug info nests one lexical scope per `let`, and
    /// thousands of them overflow its stack.
    fn chunks(&self) -> Vec<Chunk> {
        let n = self.cx.max_statements;
        if self.program.temps.len() > n { self.program.chunks(&self.cx.d.ctx, n) } else { Vec::new() }
    }

    /// A scalar result held by the last temporary is the tail expression
    /// itself (`let t = ..; t` is clippy's `let_and_return`).
    fn tail_temp(&self) -> Option<usize> {
        let temps = &self.program.temps;
        match self.f.shape {
            Shape::Scalar => temps.last().filter(|t| t.expr == self.exprs[0]).map(|_| temps.len() - 1),
            _ => None,
        }
    }

    /// Arguments and body of a function with all its `let`s inline, each
    /// output written as soon as its temporaries are (`assigns`, by readiness).
    fn straight_body<'s>(
        &'s self,
        tail: Option<usize>,
        assigns: Vec<Assign<'s>>,
    ) -> Result<(Vec<String>, Vec<Stmt<'s>>, TokenStream), EmitError> {
        let n = self.program.temps.len();
        // Every symbol the outputs reach is printed by some `let` or output
        // when all temporaries are in this body.
        let used_here: BTreeSet<Sym> = if self.program.outputs == self.exprs {
            self.used.clone()
        } else {
            self.temp_leaves(0..n).into_iter().chain(self.direct_leaves(self.exprs.to_vec())).collect()
        };
        let (args, mut stmts) = self.cx.prologue(self.f.args, &used_here, &used_here);
        let mut pending = assigns.into_iter().peekable();
        for i in 0..n {
            while let Some(a) = pending.next_if(|a| a.ready <= i) {
                stmts.push(a.stmt);
            }
            if Some(i) != tail {
                stmts.push(self.let_statement(i)?);
            }
        }
        stmts.extend(pending.map(|a| a.stmt));
        Ok((args, stmts, TokenStream::new()))
    }

    /// Arguments, body and helper parts of a function split into `chunks`.
    /// The entry passes whole arrays on and destructures only what its
    /// outputs read; it writes each output after the part that completes it.
    fn chunked_body<'s>(
        &'s self,
        chunks: &[Chunk],
        assigns: Vec<Assign<'s>>,
    ) -> Result<(Vec<String>, Vec<Stmt<'s>>, TokenStream), EmitError> {
        let needed_later = self.needed_later(chunks);
        let mut helpers = TokenStream::new();
        let mut parts = Vec::new();
        for (k, chunk) in chunks.iter().enumerate() {
            let exports: Vec<usize> = chunk.temps.clone().filter(|j| needed_later.contains(j)).collect();
            if exports.is_empty() {
                continue;
            }
            let (helper, args) = self.part(k, chunk, &exports)?;
            helpers.extend(helper);
            parts.push((format!("{}_part{}", self.f.name, k + 1), args, chunk, exports));
        }
        let (args, mut stmts) = self.cx.prologue(self.f.args, &self.used, &self.direct_leaves(self.exprs.to_vec()));
        let mut pending = assigns.into_iter().peekable();
        for (part, part_args, chunk, exports) in parts {
            while let Some(a) = pending.next_if(|a| a.ready <= chunk.temps.start) {
                stmts.push(a.stmt);
            }
            stmts.push(self.call(part, &part_args, &chunk.inputs, &exports));
        }
        stmts.extend(pending.map(|a| a.stmt));
        Ok((args, stmts, helpers))
    }

    /// `let [exports] = self.part(args, &[inputs]);`.
    fn call(&self, part: String, args: &[Arg], inputs: &[usize], exports: &[usize]) -> Stmt<'_> {
        let mut call_args: Vec<Code> = args.iter().map(|a| Code::Word(Cow::Borrowed(a.name()))).collect();
        if !inputs.is_empty() {
            call_args.push(Code::Ref(Box::new(self.names_array(inputs))));
        }
        let call = Code::Method(Box::new(Code::Word(Cow::Borrowed("self"))), Cow::Owned(part), call_args);
        Stmt::LetArray(exports.iter().map(|&j| self.name_of(j)).collect(), call)
    }

    /// `[a, b, c]` of the names of temporaries `temps`.
    fn names_array(&self, temps: &[usize]) -> Code<'_> {
        Code::Array(temps.iter().map(|&j| Code::Word(Cow::Borrowed(self.name_of(j)))).collect())
    }

    /// Temporaries read after their chunk: by a later chunk or an output.
    fn needed_later(&self, chunks: &[Chunk]) -> BTreeSet<usize> {
        let mut needed: BTreeSet<usize> = chunks.iter().flat_map(|c| c.inputs.iter().copied()).collect();
        for &o in self.exprs {
            match self.program.temp_of(o) {
                Some(j) => {
                    needed.insert(j);
                }
                None => self.program.named_children(&self.cx.d.ctx, o, &mut |j| {
                    needed.insert(j);
                }),
            }
        }
        needed
    }

    /// Helper part `k` (computing `chunk`, returning `exports`) and the
    /// arrays the entry function passes it.
    fn part(&self, k: usize, chunk: &Chunk, exports: &[usize]) -> Result<(TokenStream, Vec<Arg>), EmitError> {
        let leaves = self.temp_leaves(chunk.temps.clone());
        let args: Vec<Arg> =
            self.f.args.iter().copied().filter(|a| leaves.iter().any(|s| Arg::of(*s) == Some(*a))).collect();
        let (mut sig, mut stmts) = self.cx.prologue(&args, &leaves, &leaves);
        let part = format!("{}_part{}", self.f.name, k + 1);
        if !chunk.inputs.is_empty() {
            sig.push(format!("inputs: &[f64; {}]", chunk.inputs.len()));
            let names = chunk.inputs.iter().map(|&j| self.name_of(j)).collect();
            stmts.push(Stmt::LetArray(names, Code::Word(Cow::Borrowed("*inputs"))));
        }
        for i in chunk.temps.clone() {
            stmts.push(self.let_statement(i)?);
        }
        stmts.push(Stmt::Tail(self.names_array(exports)));
        let docs = vec![format!("Part {} of `{}`: temporaries it computes that later parts use.", k + 1, self.f.name)];
        let ret = Ty::Plain(format!("[f64; {}]", exports.len()));
        let method = Method { docs, attrs: Vec::new(), public: false, name: &part, args: sig, ret, body: stmts };
        Ok((self.cx.item(&method), args))
    }

    /// The return type and how the body produces the result.
    fn result(&self, tail: Option<usize>) -> Result<(Ty, Ending<'_>), EmitError> {
        let printer = self.printer();
        let ctx = &self.cx.d.ctx;
        Ok(match &self.f.shape {
            Shape::Scalar => {
                let mut line = String::with_capacity(2 * BODY_INDENT + 64);
                let rhs = tail.map(|i| self.program.rhs(ctx, i));
                match &rhs {
                    Some(d) => printer.expr_line(d, &mut line)?,
                    None => printer.operand_line(self.exprs[0], &mut line)?,
                }
                let value = if fits_line(&line, BODY_INDENT) {
                    Stmt::Line(line)
                } else {
                    Stmt::Tail(match &rhs {
                        Some(d) => printer.expr(d)?,
                        None => printer.operand_expr(self.exprs[0])?,
                    })
                };
                (Ty::Plain("f64".to_string()), Ending::Tail(value))
            }
            &Shape::Vector(n) => {
                let assigns = self.assignments(|k| index(out(), &[k]))?;
                (Ty::Plain(format!("[f64; {n}]")), Ending::Filled(word(format!("[0.0; {n}]")), assigns))
            }
            &Shape::Matrix(rows, cols) => {
                let assigns = self.assignments(|k| index(out(), &[k / cols, k % cols]))?;
                let zero = word(format!("[[0.0; {cols}]; {rows}]"));
                (Ty::Plain(format!("[[f64; {cols}]; {rows}]")), Ending::Filled(zero, assigns))
            }
            Shape::Matrices(blocks) => self.matrices_result(blocks)?,
        })
    }

    /// A tuple of matrices: `out.b[r][c] = ..` for every nonzero entry of block `b`.
    fn matrices_result(&self, blocks: &[(usize, usize)]) -> Result<(Ty, Ending<'_>), EmitError> {
        let starts: Vec<usize> = blocks.iter().scan(0, |at, (r, c)| Some(std::mem::replace(at, *at + r * c))).collect();
        let types = blocks.iter().map(|&(r, c)| format!("[[f64; {c}]; {r}]")).collect();
        let zeros: Vec<Code> = blocks.iter().map(|&(r, c)| word(format!("[[0.0; {c}]; {r}]"))).collect();
        // One element in parentheses is not a tuple (`syn` parses `(x)` as a parenthesized expression).
        let zero = match <[Code; 1]>::try_from(zeros) {
            Ok([one]) => Code::Paren(Box::new(one)),
            Err(zeros) => Code::Tuple(zeros),
        };
        let assigns = self.assignments(|k| {
            let b = starts.iter().rposition(|&s| s <= k).unwrap_or(0);
            let (local, cols) = (k - starts[b], blocks[b].1);
            index(Code::Field(Box::new(out()), Cow::Owned(b.to_string())), &[local / cols, local % cols])
        })?;
        Ok((Ty::Tuple(types), Ending::Filled(zero, assigns)))
    }

    /// `place(k) = output k;` for every output that is not zero, ordered by
    /// when it can be written ([`Program::output_ready`]; stable, so outputs
    /// ready at the same point keep their order).
    fn assignments(&self, place: impl Fn(usize) -> Code<'static>) -> Result<Vec<Assign<'_>>, EmitError> {
        let printer = self.printer();
        let zero = self.cx.d.ctx.zero();
        let ready = self.program.output_ready(&self.cx.d.ctx);
        let mut assigns = Vec::new();
        for (k, &e) in self.exprs.iter().enumerate().filter(|(_, e)| **e != zero) {
            let place = place(k);
            let mut line = String::with_capacity(2 * BODY_INDENT + 64);
            place.write_line(&mut line, "-");
            line.push_str(" = ");
            printer.operand_line(e, &mut line)?;
            line.push(';');
            let stmt =
                if fits_line(&line, BODY_INDENT) { Stmt::Line(line) } else { Stmt::Assign(place, printer.operand_expr(e)?) };
            assigns.push(Assign { ready: ready[k], stmt });
        }
        assigns.sort_by_key(|a| a.ready);
        Ok(assigns)
    }
}

/// How a function's body ends: a scalar tail expression, or the zero value
/// of its array type that the output assignments fill.
enum Ending<'a> {
    Tail(Stmt<'a>),
    Filled(Code<'static>, Vec<Assign<'a>>),
}

/// `out[..] = value;` and how many temporaries must precede it.
struct Assign<'a> {
    ready: usize,
    stmt: Stmt<'a>,
}

fn out() -> Code<'static> {
    Code::Word(Cow::Borrowed("out"))
}

/// `base[i][j]..`.
fn index(base: Code<'static>, at: &[usize]) -> Code<'static> {
    at.iter().fold(base, |b, i| Code::Index(Box::new(b), Cow::Owned(i.to_string())))
}

fn word(text: String) -> Code<'static> {
    Code::Word(Cow::Owned(text))
}
