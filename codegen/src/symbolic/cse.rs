//! Common-subexpression elimination: a straight-line program of named
//! temporaries for a set of output expressions.
//!
//! The DAG already shares equal subexpressions (hash-consing), so CSE only
//! has to decide which shared nodes get a name: every node used more than
//! once among the outputs, every compound base of a power (so `x^2` can be
//! emitted as `x * x`), sin/cos of a coordinate (`s_q3`, `c_q3`), and nodes
//! whose inlined form would get too deep or too large (rustc and readers
//! both suffer). Everything else is inlined at its single use.
//!
//! Walking a program (what an emitter does):
//! ```ignore
//! for (i, temp) in program.temps.iter().enumerate() {
//!     // `let <temp.name> = <rhs>;` where rhs = program.rhs(ctx, i)
//! }
//! for (k, &out) in program.outputs.iter().enumerate() {
//!     // `out[k] = <operand>;` where operand = program.operand(ctx, out)
//! }
//! ```
//! An [`Infix`] names its children by `Expr`; print each child with
//! [`Program::operand`] (a literal, a leaf, a temporary by name, or another
//! inline [`Infix`]) and recurse. [`OpCounts`] counts the operations of the
//! program printed exactly that way.

use rustc_hash::FxHashSet as HashSet;
use std::ops::Range;

use super::eval::Env;
use super::expr::{Ctx, Expr, Node, Sym};
use super::print::{self, Factor, Flavor, Func, Infix, Operand, Printer, Sign, Term};

/// Knobs of [`Program::with_options`]; `Default` is what the emitters use.
#[derive(Debug, Clone)]
pub struct CseOptions {
    /// Name `sin q_i` / `cos q_i` even when used once (`s_q3`, `c_q3`).
    pub name_trig_of_coordinates: bool,
    /// A node whose inlined form would nest deeper than this gets a name.
    pub max_inline_depth: usize,
    /// A node whose inlined form would have more operations than this gets a name.
    pub max_inline_ops: usize,
    /// Identifiers temporaries must not take (the emitter's own variables).
    pub reserved: Vec<String>,
    /// Prefix of numbered temporaries (`t0`, `t1`, ...; `w` for "where" clauses).
    pub temp_prefix: String,
    /// Order the temporaries as a depth-first walk from the outputs (in
    /// output order) first needs them, instead of by ascending node id: each
    /// is computed just before its first use, which keeps fewer values alive
    /// at once in compiled code (see [`Program::output_ready`]).
    pub depth_first: bool,
    /// With [`CseOptions::depth_first`], walk from the last output to the
    /// first (the order they are written in stays).
    pub last_output_first: bool,
}

impl Default for CseOptions {
    fn default() -> Self {
        CseOptions {
            name_trig_of_coordinates: true,
            max_inline_depth: 12,
            max_inline_ops: 64,
            reserved: ["q", "v", "u", "p", "vdot", "out", "params", "state", "self", "t", "x", "dx"]
                .map(String::from)
                .to_vec(),
            temp_prefix: "t".to_owned(),
            depth_first: false,
            last_output_first: false,
        }
    }
}

/// One assignment `let name = expr;`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Temp {
    /// A valid, unique Rust identifier.
    pub name: String,
    /// The node the temporary holds.
    pub expr: Expr,
}

/// An ordered list of temporaries (each uses only leaves and earlier
/// temporaries) plus the outputs as expressions over leaves and temporaries.
#[derive(Debug, Clone)]
pub struct Program {
    /// The temporaries, in an order where each uses only earlier ones.
    pub temps: Vec<Temp>,
    /// The outputs, in the order given (leaves, temporaries or inline nodes).
    pub outputs: Vec<Expr>,
    /// Index of the temporary holding each node, by node index ([`NOT_NAMED`]
    /// for the others; nodes past the end are not named): printing and
    /// counting look a node up for every operand, a hash lookup per operand
    /// was a tenth of emitting small models.
    temp_index: Vec<u32>,
    /// The free symbols the outputs read, ascending by node.
    symbols: Vec<Sym>,
}

/// Operations of a program as printed (see [`Program`]).
///
/// An n-ary sum is n-1 `add` (subtractions included), a negation is one
/// `add`, a product of n factors is n-1 `mul`, a product with a denominator
/// is one `div` (plus the `mul`s inside numerator and denominator),
/// `x^2` is one `mul`, `x^k` with `k >= 3` is one `pow`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct OpCounts {
    /// Additions and subtractions (a negation counts as one).
    pub add: usize,
    /// Multiplications (`x^2` counts as one).
    pub mul: usize,
    /// Divisions (one per product with a denominator).
    pub div: usize,
    /// sin + cos.
    pub trig: usize,
    /// Square roots.
    pub sqrt: usize,
    /// `powi` calls (`x^k`, `k >= 3`).
    pub pow: usize,
}

impl OpCounts {
    /// All operations, each counted once.
    pub fn total(&self) -> usize {
        self.add + self.mul + self.div + self.trig + self.sqrt + self.pow
    }
}

impl std::ops::Add for OpCounts {
    type Output = OpCounts;
    fn add(self, o: OpCounts) -> OpCounts {
        OpCounts {
            add: self.add + o.add,
            mul: self.mul + o.mul,
            div: self.div + o.div,
            trig: self.trig + o.trig,
            sqrt: self.sqrt + o.sqrt,
            pow: self.pow + o.pow,
        }
    }
}

impl std::fmt::Display for OpCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} add, {} mul, {} div, {} trig, {} sqrt, {} pow ({} total)",
            self.add,
            self.mul,
            self.div,
            self.trig,
            self.sqrt,
            self.pow,
            self.total()
        )
    }
}

/// A run of consecutive temporaries for one emitted function (see [`Program::chunks`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Chunk {
    /// Indices into [`Program::temps`].
    pub temps: Range<usize>,
    /// Temporaries of earlier chunks this chunk reads (ascending).
    pub inputs: Vec<usize>,
}

/// Temporaries are named from node names by the crate's one identifier rule.
pub use crate::ident::sanitize_ident;

impl Program {
    /// CSE with the default options.
    pub fn new(ctx: &Ctx, outputs: &[Expr]) -> Program {
        Program::with_options(ctx, outputs, &CseOptions::default())
    }

    /// CSE of `outputs`: names every non-leaf node used more than once, every compound base of a power,
    /// (per `opts`) sin/cos of coordinates, and nodes past the inlining limits; temporaries in ascending id.
    pub fn with_options(ctx: &Ctx, outputs: &[Expr], opts: &CseOptions) -> Program {
        Program::with_scratch(ctx, outputs, opts, &mut Vec::new())
    }

    /// [`Program::with_options`] with a table of the arena's size reused
    /// between runs on one arena (`scratch`: empty or all `u32::MAX` on
    /// entry, all `u32::MAX` on return): a run then touches only the nodes
    /// it reaches.
    pub(crate) fn with_scratch(ctx: &Ctx, outputs: &[Expr], opts: &CseOptions, scratch: &mut Vec<u32>) -> Program {
        // Children first, and the position of every reachable node in
        // `order`: the tables below are by position.
        let order = reachable_slots(ctx, outputs, scratch);
        let slot: &[u32] = scratch;
        let named = required_names(ctx, outputs, opts, &order, slot);
        // `order` is children first but not by id: what must be ascending
        // by id (the symbols, the sin/cos and the temporaries of the
        // topological order) is sorted on its own.
        let mut leaves: Vec<Expr> = order.iter().copied().filter(|&e| matches!(ctx.node(e), Node::Sym(_))).collect();
        leaves.sort_unstable();
        let symbols = leaves
            .iter()
            .filter_map(|&e| match ctx.node(e) {
                Node::Sym(s) => Some(*s),
                _ => None,
            })
            .collect();

        // Names, in topological order (or depth first, see `CseOptions::depth_first`).
        let named_order: Vec<Expr> = if opts.depth_first {
            let visit: Vec<Expr> = match opts.last_output_first {
                true => outputs.iter().rev().copied().collect(),
                false => outputs.to_vec(),
            };
            depth_first_order(ctx, &visit, &order, slot, &named)
        } else {
            let mut named_order: Vec<Expr> = order.iter().zip(&named).filter(|(_, n)| **n).map(|(&e, _)| e).collect();
            named_order.sort_unstable();
            named_order
        };
        for e in &order {
            scratch[e.index()] = UNSEEN;
        }
        let (temps, temp_index) = name_temps(ctx, named_order, opts);
        Program { temps, outputs: outputs.to_vec(), temp_index, symbols }
    }

    /// The free symbols the outputs read (each once).
    pub fn symbols(&self) -> &[Sym] {
        &self.symbols
    }

    /// For each output, how many temporaries must be computed before it can
    /// be written: one past the last temporary its printed form reads (0
    /// when it reads none). An emitter may write output `k` right after
    /// temporary `output_ready()[k] - 1` instead of at the end.
    pub fn output_ready(&self, ctx: &Ctx) -> Vec<usize> {
        self.outputs
            .iter()
            .map(|&o| match self.temp_of(o) {
                Some(j) => j + 1,
                None => {
                    let mut last = 0;
                    self.named_children(ctx, o, &mut |j| last = last.max(j + 1));
                    last
                }
            })
            .collect()
    }

    /// Index of the temporary holding `e`, if `e` is named.
    pub fn temp_of(&self, e: Expr) -> Option<usize> {
        self.temp_index.get(e.index()).filter(|&&i| i != NOT_NAMED).map(|&i| i as usize)
    }

    /// Name of the temporary holding `e`, if `e` is named.
    pub fn name_of(&self, e: Expr) -> Option<&str> {
        self.temp_of(e).map(|i| self.temps[i].name.as_str())
    }

    /// Is `e` printed by name?
    pub fn is_named(&self, e: Expr) -> bool {
        self.temp_index.get(e.index()).is_some_and(|&i| i != NOT_NAMED)
    }

    /// The right-hand side of temporary `i`, its children named or inline.
    pub fn rhs(&self, ctx: &Ctx, i: usize) -> Infix {
        print::infix(ctx, self.temps[i].expr, &|e| self.is_named(e))
    }

    /// The [`Infix`] of `e` printed inline (not by name), its children named
    /// or inline: what [`Program::operand`] holds for an inline node.
    pub fn inline(&self, ctx: &Ctx, e: Expr) -> Infix {
        print::infix(ctx, e, &|x| self.is_named(x))
    }

    /// How child `e` prints: literal, leaf, temporary (by name) or inline.
    /// Use it for outputs too (an output may be a temporary or a leaf).
    pub fn operand(&self, ctx: &Ctx, e: Expr) -> Operand {
        print::operand(ctx, e, &|x| self.is_named(x))
    }

    /// Operation counts of the whole program: what walking the [`Infix`] of
    /// every temporary and output counts, read off the DAG directly.
    pub fn op_counts(&self, ctx: &Ctx) -> OpCounts {
        let mut c = OpCounts::default();
        for t in &self.temps {
            self.count_node(ctx, t.expr, &mut c);
        }
        for &o in &self.outputs {
            self.count_inline(ctx, o, &mut c);
        }
        c
    }

    /// Operations of `e` as an operand: none for a leaf or a temporary.
    fn count_inline(&self, ctx: &Ctx, e: Expr, c: &mut OpCounts) {
        if !matches!(ctx.node(e), Node::Num(_) | Node::Sym(_)) && !self.is_named(e) {
            self.count_node(ctx, e, c);
        }
    }

    /// Operations of `e`'s [`Infix`] (its inline children included).
    fn count_node(&self, ctx: &Ctx, e: Expr, c: &mut OpCounts) {
        match ctx.node(e) {
            Node::Num(_) | Node::Sym(_) => {}
            Node::Add(ts) => {
                c.add += ts.len() - 1;
                let mut plus = false;
                for &t in ts.iter() {
                    plus |= !self.count_signed_term(ctx, t, c).is_minus();
                }
                if !plus {
                    c.add += 1; // leading negation
                }
            }
            Node::Mul(_) | Node::Pow(..) => {
                if self.count_product(ctx, e, c).is_minus() {
                    c.add += 1;
                }
            }
            Node::Sin(x) | Node::Cos(x) => {
                c.trig += 1;
                self.count_inline(ctx, *x, c);
            }
            Node::Sqrt(x) => {
                c.sqrt += 1;
                self.count_inline(ctx, *x, c);
            }
        }
    }

    /// A term of a sum (as `print::signed_term` reads it): its sign, its operations counted.
    fn count_signed_term(&self, ctx: &Ctx, t: Expr, c: &mut OpCounts) -> Sign {
        match ctx.node(t) {
            Node::Num(b) => {
                if f64::from_bits(*b) < 0.0 {
                    Sign::Minus
                } else {
                    Sign::Plus
                }
            }
            Node::Mul(_) | Node::Pow(..) if !self.is_named(t) => self.count_product(ctx, t, c),
            _ => {
                self.count_inline(ctx, t, c);
                Sign::Plus
            }
        }
    }

    /// A product or power as `print::product_term` decomposes it: its
    /// sign, its operations (as `count_term` of that term) counted.
    fn count_product(&self, ctx: &Ctx, e: Expr, c: &mut OpCounts) -> Sign {
        let (mut sign, mut coeff, mut num, mut den) = (Sign::Plus, 1.0, 0, 0);
        let mut factor = |base: Expr, k: i32, c: &mut OpCounts| {
            if k > 0 {
                num += 1;
            } else {
                den += 1;
            }
            match k.unsigned_abs() {
                1 => {}
                2 => c.mul += 1,
                _ => c.pow += 1,
            }
            self.count_inline(ctx, base, c);
        };
        let mut push = |f: Expr, c: &mut OpCounts| match ctx.node(f) {
            Node::Pow(base, k) if !self.is_named(f) => factor(*base, *k, c),
            _ => factor(f, 1, c),
        };
        match ctx.node(e) {
            Node::Mul(fs) => {
                for &f in fs.iter() {
                    match ctx.as_num(f) {
                        Some(x) => {
                            sign = if x < 0.0 { Sign::Minus } else { Sign::Plus };
                            coeff = x.abs();
                        }
                        None => push(f, c),
                    }
                }
            }
            Node::Pow(base, k) => factor(*base, *k, c),
            _ => push(e, c),
        }
        let n = num + usize::from(coeff != 1.0 && num > 0);
        c.mul += n.saturating_sub(1);
        if den > 0 {
            c.div += 1;
            c.mul += den - 1;
        }
        sign
    }

    /// [`Program::op_counts`] by walking the [`Infix`] descriptions (the
    /// definition the direct count must agree with).
    #[cfg(test)]
    pub(crate) fn op_counts_by_infix(&self, ctx: &Ctx) -> OpCounts {
        let mut c = OpCounts::default();
        for (i, _) in self.temps.iter().enumerate() {
            let d = self.rhs(ctx, i);
            self.count_infix(ctx, &d, &mut c);
        }
        for &o in &self.outputs {
            self.count_operand(ctx, o, &mut c);
        }
        c
    }

    #[cfg(test)]
    fn count_operand(&self, ctx: &Ctx, e: Expr, c: &mut OpCounts) {
        if let Operand::Inline(d) = self.operand(ctx, e) {
            self.count_infix(ctx, &d, c);
        }
    }

    #[cfg(test)]
    fn count_infix(&self, ctx: &Ctx, d: &Infix, c: &mut OpCounts) {
        match d {
            Infix::Num(_) | Infix::Sym(_) => {}
            Infix::Sum(terms) => {
                c.add += terms.len() - 1;
                if terms[0].0.is_minus() {
                    c.add += 1; // leading negation
                }
                for (_, t) in terms {
                    self.count_term(ctx, t, c);
                }
            }
            Infix::Product(sign, t) => {
                if sign.is_minus() {
                    c.add += 1;
                }
                self.count_term(ctx, t, c);
            }
            Infix::Call(f, x) => {
                match f {
                    Func::Sin | Func::Cos => c.trig += 1,
                    Func::Sqrt => c.sqrt += 1,
                }
                self.count_operand(ctx, *x, c);
            }
        }
    }

    #[cfg(test)]
    fn count_factors(&self, ctx: &Ctx, fs: &[Factor], c: &mut OpCounts) {
        for f in fs {
            match f.exp {
                1 => {}
                2 => c.mul += 1,
                _ => c.pow += 1,
            }
            self.count_operand(ctx, f.base, c);
        }
    }

    #[cfg(test)]
    fn count_term(&self, ctx: &Ctx, t: &Term, c: &mut OpCounts) {
        let n = t.num.len() + usize::from(t.coeff != 1.0 && !t.num.is_empty());
        c.mul += n.saturating_sub(1);
        self.count_factors(ctx, &t.num, c);
        if !t.den.is_empty() {
            c.div += 1;
            c.mul += t.den.len() - 1;
            self.count_factors(ctx, &t.den, c);
        }
    }

    /// Evaluate the program as printed: walk the [`Infix`] of each temporary
    /// and output (signs, divisions and powers as an emitter writes them).
    /// Used by tests to check that the program means what the DAG means.
    pub fn eval(&self, ctx: &Ctx, env: &Env) -> Vec<f64> {
        let mut values = vec![0.0; self.temps.len()];
        for i in 0..self.temps.len() {
            let d = self.rhs(ctx, i);
            values[i] = self.eval_infix(ctx, &d, env, &values);
        }
        self.outputs.iter().map(|&o| self.eval_operand(ctx, o, env, &values)).collect()
    }

    fn eval_operand(&self, ctx: &Ctx, e: Expr, env: &Env, values: &[f64]) -> f64 {
        match self.operand(ctx, e) {
            Operand::Num(x) => x,
            Operand::Sym(s) => env_get(env, s),
            Operand::Named(e) => values[self.temp_of(e).expect("a named operand is a temporary")],
            Operand::Inline(d) => self.eval_infix(ctx, &d, env, values),
        }
    }

    fn eval_infix(&self, ctx: &Ctx, d: &Infix, env: &Env, values: &[f64]) -> f64 {
        let term = |t: &Term| {
            let fac = |fs: &[Factor]| {
                fs.iter()
                    .map(|f| {
                        let b = self.eval_operand(ctx, f.base, env, values);
                        match f.exp {
                            1 => b,
                            2 => b * b,
                            k => b.powi(k as i32),
                        }
                    })
                    .product::<f64>()
            };
            let n = t.coeff * fac(&t.num);
            if t.den.is_empty() { n } else { n / fac(&t.den) }
        };
        let signed = |s: Sign, x: f64| if s.is_minus() { -x } else { x };
        match d {
            Infix::Num(x) => *x,
            Infix::Sym(s) => env_get(env, *s),
            Infix::Sum(terms) => terms.iter().map(|(s, t)| signed(*s, term(t))).sum(),
            Infix::Product(s, t) => signed(*s, term(t)),
            Infix::Call(f, x) => {
                let x = self.eval_operand(ctx, *x, env, values);
                match f {
                    Func::Sin => x.sin(),
                    Func::Cos => x.cos(),
                    Func::Sqrt => x.sqrt(),
                }
            }
        }
    }

    /// The program as text, one assignment a line, then `out[k] = ...`.
    pub fn to_text(&self, ctx: &Ctx, leaf: &dyn Fn(Sym) -> String) -> String {
        self.render(ctx, Flavor::Text, leaf, "out")
    }

    /// The program as LaTeX lines (`w_{3} &= ...`), for "where" clauses.
    pub fn to_latex(&self, ctx: &Ctx, leaf: &dyn Fn(Sym) -> String, output_names: &[String]) -> String {
        let named = |e: Expr| self.name_of(e).map(latex_ident);
        let p = Printer { ctx, flavor: Flavor::Latex, leaf, named: &named };
        let mut s = String::new();
        for t in &self.temps {
            s.push_str(&format!("{} &= {} \\\\\n", latex_ident(&t.name), p.node(t.expr)));
        }
        for (k, &o) in self.outputs.iter().enumerate() {
            let lhs = output_names.get(k).cloned().unwrap_or_else(|| format!("y_{{{k}}}"));
            s.push_str(&format!("{lhs} &= {} \\\\\n", p.expr(o)));
        }
        s
    }

    fn render(&self, ctx: &Ctx, flavor: Flavor, leaf: &dyn Fn(Sym) -> String, out: &str) -> String {
        let named = |e: Expr| self.name_of(e).map(str::to_owned);
        let p = Printer { ctx, flavor, leaf, named: &named };
        let mut s = String::new();
        for t in &self.temps {
            s.push_str(&format!("{} = {}\n", t.name, p.node(t.expr)));
        }
        for (k, &o) in self.outputs.iter().enumerate() {
            s.push_str(&format!("{out}[{k}] = {}\n", p.expr(o)));
        }
        s
    }

    /// Split the temporaries into runs of at most `max_statements` (>= 1), each
    /// with the earlier temporaries it reads, so an emitter can put each run
    /// in its own function and keep rustc's per-function work bounded.
    pub fn chunks(&self, ctx: &Ctx, max_statements: usize) -> Vec<Chunk> {
        let max = max_statements.max(1);
        let mut out = Vec::new();
        let mut start = 0;
        while start < self.temps.len() {
            let end = (start + max).min(self.temps.len());
            let mut inputs: Vec<usize> = Vec::new();
            for i in start..end {
                self.named_children(ctx, self.temps[i].expr, &mut |j| {
                    if j < start {
                        inputs.push(j)
                    }
                });
            }
            inputs.sort_unstable();
            inputs.dedup();
            out.push(Chunk { temps: start..end, inputs });
            start = end;
        }
        out
    }

    /// Temporaries the printed form of `e` (or of an output) reads directly.
    pub fn named_children(&self, ctx: &Ctx, e: Expr, f: &mut dyn FnMut(usize)) {
        let mut stack: Vec<Expr> = ctx.children(e).to_vec();
        while let Some(c) = stack.pop() {
            match self.temp_of(c) {
                Some(j) => f(j),
                None => stack.extend_from_slice(ctx.children(c)),
            }
        }
    }
}

/// `prefix` followed by the decimal digits of `n` (`t12`), without the formatting machinery.
fn numbered(prefix: &str, n: usize) -> String {
    let mut s = String::with_capacity(prefix.len() + 4);
    s.push_str(prefix);
    push_number(&mut s, n);
    s
}

/// Appends the decimal digits of `n`.
fn push_number(s: &mut String, mut n: usize) {
    let mut digits = [0u8; 20];
    let mut start = digits.len();
    loop {
        start -= 1;
        digits[start] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    // ASCII digits: always UTF-8.
    s.push_str(std::str::from_utf8(&digits[start..]).unwrap_or_default());
}

/// The nodes of `named` in the order a depth-first walk from `outputs` (in
/// order; the named nodes each node reads oldest first) finishes them:
/// children before parents, each node just before the first one that reads
/// it. Iterative, as
/// chains of thousands of temporaries are common. Sines and cosines of
/// leaves come first, in ascending id: compiled, they are calls, which
/// clobber every floating-point register, so they are cheapest where
/// nothing else is alive yet. `reachable` holds every node the outputs
/// reach (children first), `slot` the position of each in it (by node
/// index) and `named` whether the node at each position is named: flags by
/// position instead of hash sets.
fn depth_first_order(ctx: &Ctx, outputs: &[Expr], reachable: &[Expr], slot: &[u32], named: &[bool]) -> Vec<Expr> {
    let at = |e: Expr| slot[e.index()] as usize;
    let mut order: Vec<Expr> = reachable
        .iter()
        .zip(named)
        .filter(|&(&e, &n)| {
            n && matches!(ctx.node(e), Node::Sin(x) | Node::Cos(x) if matches!(ctx.node(*x), Node::Sym(_)))
        })
        .map(|(&e, _)| e)
        .collect();
    order.sort_unstable();
    let mut placed = vec![false; reachable.len()];
    for &e in &order {
        placed[at(e)] = true;
    }
    // (node, its named children already pushed)
    let mut stack: Vec<(Expr, bool)> = Vec::new();
    let mut kids = Vec::new();
    let mut inline = Vec::new();
    for &o in outputs {
        stack.push((o, false));
        while let Some((e, expanded)) = stack.pop() {
            if placed[at(e)] {
                continue;
            }
            if expanded {
                placed[at(e)] = true;
                if named[at(e)] {
                    order.push(e);
                }
                continue;
            }
            stack.push((e, true));
            // The named nodes the printed form of `e` reads, oldest first.
            kids.clear();
            inline.clear();
            inline.extend_from_slice(ctx.children(e));
            while let Some(c) = inline.pop() {
                if named[at(c)] {
                    kids.push(c);
                } else {
                    inline.extend_from_slice(ctx.children(c));
                }
            }
            kids.sort_unstable();
            kids.dedup();
            stack.extend(kids.iter().rev().filter(|&&c| !placed[at(c)]).map(|&c| (c, false)));
        }
    }
    order
}

/// The nodes `outputs` reach, children before parents (a depth-first
/// post-order: no sort, no scan of the arena), writing into `slot`, by node
/// index, the position of each in that list (`slot` is all [`UNSEEN`] on
/// entry, grown to the arena's size). One table serves as the visited set too.
fn reachable_slots(ctx: &Ctx, outputs: &[Expr], slot: &mut Vec<u32>) -> Vec<Expr> {
    /// Being visited: its children are not all placed yet.
    const OPEN: u32 = UNSEEN - 1;
    if slot.len() < ctx.len() {
        slot.resize(ctx.len(), UNSEEN);
    }
    // (node, its children already pushed)
    let mut stack: Vec<(Expr, bool)> = outputs.iter().rev().map(|&e| (e, false)).collect();
    let mut found = Vec::new();
    while let Some((e, expanded)) = stack.pop() {
        if expanded {
            slot[e.index()] = found.len() as u32;
            found.push(e);
        } else if slot[e.index()] == UNSEEN {
            slot[e.index()] = OPEN;
            stack.push((e, true));
            stack.extend(ctx.children(e).iter().filter(|c| slot[c.index()] == UNSEEN).map(|&c| (c, false)));
        }
    }
    found
}

/// A node without a temporary, in [`Program`]'s index of temporaries.
const NOT_NAMED: u32 = u32::MAX;

/// A node not reached, in the tables of [`reachable_slots`].
const UNSEEN: u32 = u32::MAX;

/// The temporaries holding `order`, in that order, and the index of each
/// node: a node's own name (sanitized), `s_q3` / `c_q3` for sin/cos of a
/// coordinate, else the next numbered name; each made unique against the
/// reserved names and the names before it.
fn name_temps(ctx: &Ctx, order: Vec<Expr>, opts: &CseOptions) -> (Vec<Temp>, Vec<u32>) {
    let mut names = Names::new(&opts.reserved, order.len());
    let len = order.iter().map(|e| e.index() + 1).max().unwrap_or(0);
    let mut temp_index = vec![NOT_NAMED; len];
    for &e in &order {
        let trig_of_q = match ctx.node(e) {
            Node::Sin(x) | Node::Cos(x) => match ctx.node(*x) {
                Node::Sym(Sym::Q(i)) => Some(*i as usize),
                _ => None,
            },
            _ => None,
        };
        let name = match (ctx.name_of(e), trig_of_q) {
            (Some(n), _) => names.unique(sanitize_ident(n)),
            (None, Some(i)) => {
                let prefix = if matches!(ctx.node(e), Node::Sin(_)) { "s_q" } else { "c_q" };
                names.unique(numbered(prefix, i))
            }
            (None, None) => names.numbered(&opts.temp_prefix),
        };
        temp_index[e.index()] = names.len() as u32;
        names.push(name);
    }
    let temps = names.into_names().into_iter().zip(order).map(|(name, expr)| Temp { name, expr }).collect();
    (temps, temp_index)
}

/// The names of a program's temporaries so far and the names they must
/// avoid: a name is taken when either holds it. Each name is stored once
/// (the table holds indices into `names`), not cloned into a set.
struct Names<'r> {
    reserved: HashSet<&'r str>,
    names: Vec<String>,
    index: hashbrown::HashTable<u32>,
    /// Next number [`Names::numbered`] tries.
    counter: usize,
    /// Scratch text of [`Names::numbered`]'s candidates.
    candidate: String,
}

impl<'r> Names<'r> {
    fn new(reserved: &'r [String], capacity: usize) -> Names<'r> {
        Names {
            reserved: reserved.iter().map(String::as_str).collect(),
            names: Vec::with_capacity(capacity),
            index: hashbrown::HashTable::with_capacity(capacity),
            counter: 0,
            candidate: String::new(),
        }
    }

    fn hash(name: &str) -> u64 {
        use std::hash::BuildHasher;
        rustc_hash::FxBuildHasher.hash_one(name)
    }

    fn is_taken(&self, name: &str) -> bool {
        self.reserved.contains(name) || self.index.find(Names::hash(name), |&i| self.names[i as usize] == name).is_some()
    }

    /// `base`, or the first free `base_2`, `base_3`, ...
    fn unique(&self, base: String) -> String {
        if !self.is_taken(&base) {
            return base;
        }
        (2..).map(|k| format!("{base}_{k}")).find(|c| !self.is_taken(c)).expect("an unbounded range finds a free name")
    }

    /// The next free `prefix` + number (`t0`, `t1`, ...; numbers of taken names are skipped).
    fn numbered(&mut self, prefix: &str) -> String {
        // Candidates are written into one buffer; only the free one is copied.
        let mut candidate = std::mem::take(&mut self.candidate);
        loop {
            candidate.clear();
            candidate.push_str(prefix);
            push_number(&mut candidate, self.counter);
            self.counter += 1;
            if !self.is_taken(&candidate) {
                let name = candidate.as_str().to_owned();
                self.candidate = candidate;
                return name;
            }
        }
    }

    fn len(&self) -> usize {
        self.names.len()
    }

    /// Takes `name` (free: from [`Names::unique`] or [`Names::numbered`]).
    fn push(&mut self, name: String) {
        let i = self.names.len() as u32;
        let names = &self.names;
        self.index.insert_unique(Names::hash(&name), i, |&j| Names::hash(&names[j as usize]));
        self.names.push(name);
    }

    fn into_names(self) -> Vec<String> {
        self.names
    }
}

/// `w3` -> `w_{3}`, `omega_bus_x` -> `\mathit{omega\_bus\_x}`.
pub(crate) fn latex_ident(name: &str) -> String {
    let split = name.find(|c: char| c.is_ascii_digit()).unwrap_or(name.len());
    let (head, digits) = name.split_at(split);
    if !head.is_empty() && head.len() <= 1 && digits.chars().all(|c| c.is_ascii_digit()) && !digits.is_empty() {
        return format!("{head}_{{{digits}}}");
    }
    format!("\\mathit{{{}}}", name.replace('_', "\\_"))
}

fn env_get(env: &Env, s: Sym) -> f64 {
    let (xs, i) = match s {
        Sym::Q(i) => (env.q, i),
        Sym::V(i) => (env.v, i),
        Sym::U(i) => (env.u, i),
        Sym::P(i) => (env.p, i),
        Sym::A(i) => (env.a, i),
    };
    xs.get(i as usize).copied().unwrap_or(f64::NAN)
}


/// Which reachable nodes (by position in `order`, `slot` mapping a node to
/// its position) get a name: those used more than once, the bases of
/// powers, sin/cos of coordinates if asked, and those whose inlined form
/// would exceed the depth or size limits (bottom up; a leaf, or a named
/// node for its parents, counts depth and size 0).
fn required_names(ctx: &Ctx, outputs: &[Expr], opts: &CseOptions, order: &[Expr], slot: &[u32]) -> Vec<bool> {
    let at = |e: Expr| slot[e.index()] as usize;
    let is_leaf = |e: Expr| matches!(ctx.node(e), Node::Num(_) | Node::Sym(_));
    let mut uses = vec![0u32; order.len()];
    for &e in order {
        for &c in ctx.children(e) {
            uses[at(c)] += 1;
        }
    }
    for &o in outputs {
        uses[at(o)] += 1;
    }
    let mut named = vec![false; order.len()];
    for (i, &e) in order.iter().enumerate() {
        if is_leaf(e) {
            continue;
        }
        if uses[i] > 1 {
            named[i] = true;
        }
        match ctx.node(e) {
            Node::Pow(b, k) if k.unsigned_abs() >= 2 && !is_leaf(*b) => named[at(*b)] = true,
            Node::Sin(x) | Node::Cos(x) if opts.name_trig_of_coordinates && matches!(ctx.node(*x), Node::Sym(Sym::Q(_))) => {
                named[i] = true
            }
            _ => {}
        }
    }
    let mut depth = vec![0usize; order.len()];
    let mut size = vec![0usize; order.len()];
    for (i, &e) in order.iter().enumerate() {
        if is_leaf(e) {
            continue;
        }
        let (mut d, mut s) = (0, 1);
        for &c in ctx.children(e) {
            let j = at(c);
            if !named[j] {
                d = d.max(depth[j]);
                s += size[j];
            }
        }
        let (d, s) = (d + 1, s + ctx.children(e).len().saturating_sub(1));
        if d > opts.max_inline_depth || s > opts.max_inline_ops {
            named[i] = true;
        }
        if !named[i] {
            (depth[i], size[i]) = (d, s);
        }
    }
    named
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(q: &'a [f64], p: &'a [f64]) -> Env<'a> {
        Env { q, p, ..Default::default() }
    }

    #[test]
    fn shared_nodes_are_named_once_and_single_uses_inlined() {
        let mut c = Ctx::new();
        let q0 = c.sym(Sym::Q(0));
        let q1 = c.sym(Sym::Q(1));
        let m = c.sym(Sym::P(0));
        let s = c.add(q0, q1); // used twice
        let a = c.mul(s, m);
        let b = c.sin(s);
        let single = c.mul(q0, q1); // used once
        let e = c.add(b, single);
        c.name(s, "angle sum");
        let prog = Program::new(&c, &[a, e]);
        let names: Vec<&str> = prog.temps.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["angle_sum"]);
        assert!(!prog.is_named(single));
        let text = prog.to_text(&c, &print::default_text_name);
        assert_eq!(text, "angle_sum = q[0] + q[1]\nout[0] = p[0]*angle_sum\nout[1] = sin(angle_sum) + q[0]*q[1]\n");
        let x = [0.3, -1.2];
        let pv = [2.5];
        let got = prog.eval(&c, &env(&x, &pv));
        assert!((got[0] - (0.3 - 1.2) * 2.5).abs() < 1e-15);
        assert!((got[1] - ((0.3f64 - 1.2).sin() + 0.3 * -1.2)).abs() < 1e-15);
    }

    #[test]
    fn trig_of_coordinates_and_power_bases_are_named() {
        let mut c = Ctx::new();
        let q3 = c.sym(Sym::Q(3));
        let v = c.sym(Sym::V(0));
        let s = c.sin(q3);
        let co = c.cos(q3);
        let sum = c.add(v, co);
        let sq = c.powi(sum, 2);
        let e = c.mul(s, sq);
        let prog = Program::new(&c, &[e]);
        let names: Vec<&str> = prog.temps.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["s_q3", "c_q3", "t0"]);
        let counts = prog.op_counts(&c);
        // s_q3, c_q3: 2 trig; t0 = v + c_q3: 1 add; s_q3 * t0 * t0: 2 mul.
        assert_eq!(counts, OpCounts { add: 1, mul: 2, trig: 2, ..Default::default() });
    }

    #[test]
    fn op_counts_follow_printing_rules() {
        let mut c = Ctx::new();
        let [a, b, d, e] = [0, 1, 2, 3].map(|i| c.sym(Sym::P(i)));
        // a - 2 b: one add (a subtraction), one mul.
        let two_b = c.scale(2.0, b);
        let x = c.sub(a, two_b);
        let p = Program::new(&c, &[x]);
        assert_eq!(p.op_counts(&c), OpCounts { add: 1, mul: 1, ..Default::default() });
        // a b / (d e): 1 mul in the numerator, 1 in the denominator, 1 div.
        let num = c.mul(a, b);
        let den = c.mul(d, e);
        let y = c.div(num, den);
        let p = Program::new(&c, &[y]);
        assert_eq!(p.op_counts(&c), OpCounts { mul: 2, div: 1, ..Default::default() });
        assert_eq!(p.to_text(&c, &print::default_text_name), "out[0] = p[0]*p[1]/(p[2]*p[3])\n");
        // -a: one negation; a^3: one pow; a^2: one mul.
        let na = c.neg(a);
        let a3 = c.powi(a, 3);
        let a2 = c.powi(a, 2);
        let p = Program::new(&c, &[na, a3, a2]);
        assert_eq!(p.op_counts(&c), OpCounts { add: 1, mul: 1, pow: 1, ..Default::default() });
        // 1/a shared: named once, one div.
        let inv = c.powi(a, -1);
        let u = c.mul(inv, b);
        let w = c.mul(inv, d);
        let p = Program::new(&c, &[u, w]);
        assert_eq!(p.temps.len(), 1);
        assert_eq!(p.op_counts(&c), OpCounts { mul: 2, div: 1, ..Default::default() });
        assert_eq!(p.to_text(&c, &print::default_text_name), "t0 = 1/p[0]\nout[0] = t0*p[1]\nout[1] = t0*p[2]\n");
    }

    #[test]
    fn depth_first_schedule_computes_each_temporary_just_before_its_first_use() {
        let mut c = Ctx::new();
        let [a, b] = [0, 1].map(|i| c.sym(Sym::V(i)));
        let x = c.add(a, b); // lower id, read by the second output
        let y = c.mul(a, b); // read by the first output
        let (sx, cx) = (c.sin(x), c.cos(x));
        let (sy, cy) = (c.sin(y), c.cos(y));
        let late = c.add(sx, cx);
        let early = c.add(sy, cy);
        let text = |depth_first: bool, last_output_first: bool| {
            let opts = CseOptions { depth_first, last_output_first, ..CseOptions::default() };
            let prog = Program::with_options(&c, &[early, late], &opts);
            let vals = prog.eval(&c, &Env { v: &[0.3, -1.1], ..Default::default() });
            assert_eq!(vals, [(-0.33f64).sin() + (-0.33f64).cos(), (-0.8f64).sin() + (-0.8f64).cos()]);
            (prog.to_text(&c, &print::default_text_name), prog.output_ready(&c))
        };
        let ascending = "t0 = v[0] + v[1]\nt1 = v[0]*v[1]\nout[0] = sin(t1) + cos(t1)\nout[1] = sin(t0) + cos(t0)\n";
        assert_eq!(text(false, false), (ascending.to_owned(), vec![2, 1]));
        let first_use = "t0 = v[0]*v[1]\nt1 = v[0] + v[1]\nout[0] = sin(t0) + cos(t0)\nout[1] = sin(t1) + cos(t1)\n";
        assert_eq!(text(true, false), (first_use.to_owned(), vec![1, 2]));
        // Walked from the last output: its temporary first, the outputs still in their order.
        assert_eq!(text(true, true), (ascending.to_owned(), vec![2, 1]));
    }

    /// One position table reused run after run (as `Outputs` does) gives
    /// the programs of fresh runs, and is left empty for the next.
    #[test]
    fn a_reused_position_table_gives_the_programs_of_fresh_runs() {
        let mut c = Ctx::new();
        let [a, b, q] = [Sym::V(0), Sym::V(1), Sym::Q(0)].map(|s| c.sym(s));
        let sq = c.sin(q);
        let ab = c.mul(a, b);
        let shared = c.add(ab, sq);
        let sq2 = c.mul(shared, shared);
        let first = c.add(sq2, a);
        let cq = c.cos(q);
        let second = c.mul(shared, cq);
        let third = c.add(first, second);
        let mut scratch = Vec::new();
        for depth_first in [false, true] {
            let opts = CseOptions { depth_first, ..CseOptions::default() };
            for outputs in [vec![first], vec![second, first], vec![third, second], vec![a, first]] {
                let fresh = Program::with_options(&c, &outputs, &opts);
                let reused = Program::with_scratch(&c, &outputs, &opts, &mut scratch);
                assert_eq!(reused.temps, fresh.temps, "{outputs:?}, depth first {depth_first}");
                assert_eq!(reused.symbols(), fresh.symbols());
                assert!(fresh.temps.len() >= 2, "{outputs:?}: {:?}", fresh.temps);
                assert!(scratch.iter().all(|&s| s == UNSEEN), "table left dirty after {outputs:?}");
            }
        }
        // The symbols ascend by node, whatever order the walk meets them in.
        let prog = Program::new(&c, &[third]);
        assert_eq!(prog.symbols(), [Sym::V(0), Sym::V(1), Sym::Q(0)]);
    }

    #[test]
    fn output_ready_is_one_past_the_last_temporary_an_output_reads() {
        let mut c = Ctx::new();
        let [a, b] = [0, 1].map(|i| c.sym(Sym::V(i)));
        let x = c.add(a, b);
        let y = c.mul(x, a);
        let z = c.sin(y);
        let w = c.cos(y);
        let (u, leaf) = (c.add(z, w), c.mul(a, b));
        // x, y named (two uses each); u reads y; leaf reads no temporary; y itself is temporary 1.
        let prog = Program::new(&c, &[u, leaf, y, x]);
        assert_eq!(prog.temps.len(), 2);
        assert_eq!(prog.output_ready(&c), [2, 0, 2, 1]);
    }

    #[test]
    fn names_are_valid_unique_identifiers() {
        assert_eq!(sanitize_ident("omega bus.x"), "omega_bus_x");
        assert_eq!(sanitize_ident("3d"), "_3d");
        assert_eq!(sanitize_ident("fn"), "fn_");
        assert_eq!(sanitize_ident(""), "_t");
        let mut c = Ctx::new();
        let q0 = c.sym(Sym::Q(0));
        let q1 = c.sym(Sym::Q(1));
        let a = c.add(q0, q1);
        let b = c.mul(q0, q1);
        c.name(a, "w");
        c.name(b, "w");
        let prog = Program::new(&c, &[a, a, b, b]);
        let names: Vec<&str> = prog.temps.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["w", "w_2"]);
    }

    #[test]
    fn numbered_names_are_prefix_and_decimal_digits() {
        for n in [0, 7, 10, 99, 1203, usize::MAX] {
            assert_eq!(numbered("t", n), format!("t{n}"));
        }
        assert_eq!(numbered("w_", 42), "w_42");
    }

    #[test]
    fn chunks_cover_the_program_and_list_their_inputs() {
        let mut c = Ctx::new();
        let mut x = c.sym(Sym::Q(0));
        let mut outs = Vec::new();
        for i in 0..10 {
            let k = c.num(i as f64 + 2.0);
            let y = c.add(x, k);
            x = c.mul(y, y);
            outs.push(x);
        }
        let prog = Program::new(&c, &outs);
        let chunks = prog.chunks(&c, 4);
        assert_eq!(chunks.iter().map(|ch| ch.temps.len()).sum::<usize>(), prog.temps.len());
        for w in chunks.windows(2) {
            assert_eq!(w[0].temps.end, w[1].temps.start);
            assert!(!w[1].inputs.is_empty());
            assert!(w[1].inputs.iter().all(|&i| i < w[1].temps.start));
        }
    }
}
