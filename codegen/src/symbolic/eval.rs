//! Numeric evaluation: a tape of the reachable nodes in topological order,
//! so the interpreter (`eomgen eval`, `eomgen simulate`) evaluates each shared
//! node once, exactly as the emitted code does.

use super::expr::{Ctx, Expr, Node, Sym};

/// Values of the free symbols; a symbol whose index is out of range evaluates to NaN.
#[derive(Debug, Clone, Copy, Default)]
pub struct Env<'a> {
    /// `q[i]`: position coordinates.
    pub q: &'a [f64],
    /// `v[i]`: velocity coordinates.
    pub v: &'a [f64],
    /// `u[i]`: inputs.
    pub u: &'a [f64],
    /// `p[i]`: symbolic parameter values.
    pub p: &'a [f64],
    /// `vdot[i]`: accelerations (inverse dynamics, reactions).
    pub a: &'a [f64],
}

impl Env<'_> {
    fn get(&self, s: Sym) -> f64 {
        let (xs, i) = match s {
            Sym::Q(i) => (self.q, i),
            Sym::V(i) => (self.v, i),
            Sym::U(i) => (self.u, i),
            Sym::P(i) => (self.p, i),
            Sym::A(i) => (self.a, i),
        };
        xs.get(i as usize).copied().unwrap_or(f64::NAN)
    }
}

#[derive(Debug, Clone, Copy)]
enum Op {
    Num(f64),
    Sym(Sym),
    Add(u32, u32),
    Mul(u32, u32),
    Pow(u32, i32),
    Sin(u32),
    Cos(u32),
    Sqrt(u32),
}

/// A compiled evaluation order for a fixed set of outputs.
#[derive(Debug, Clone)]
pub struct Tape {
    ops: Vec<Op>,
    /// Flattened operand lists of n-ary nodes (slot indices).
    operands: Vec<u32>,
    outputs: Vec<u32>,
}

impl Tape {
    /// The nodes reachable from `outputs` in ascending id (children first), one slot each.
    pub fn new(ctx: &Ctx, outputs: &[Expr]) -> Tape {
        let order = ctx.reachable(outputs);
        let mut slot = vec![u32::MAX; ctx.len()];
        for (i, e) in order.iter().enumerate() {
            slot[e.index()] = i as u32;
        }
        let mut operands = Vec::new();
        let nary = |xs: &[Expr], operands: &mut Vec<u32>| {
            let start = operands.len() as u32;
            operands.extend(xs.iter().map(|x| slot[x.index()]));
            (start, xs.len() as u32)
        };
        let ops = order
            .iter()
            .map(|&e| match ctx.node(e) {
                Node::Num(b) => Op::Num(f64::from_bits(*b)),
                Node::Sym(s) => Op::Sym(*s),
                Node::Add(xs) => {
                    let (s, n) = nary(xs, &mut operands);
                    Op::Add(s, n)
                }
                Node::Mul(xs) => {
                    let (s, n) = nary(xs, &mut operands);
                    Op::Mul(s, n)
                }
                Node::Pow(x, k) => Op::Pow(slot[x.index()], *k),
                Node::Sin(x) => Op::Sin(slot[x.index()]),
                Node::Cos(x) => Op::Cos(slot[x.index()]),
                Node::Sqrt(x) => Op::Sqrt(slot[x.index()]),
            })
            .collect();
        let outputs = outputs.iter().map(|e| slot[e.index()]).collect();
        Tape { ops, operands, outputs }
    }

    /// Number of outputs.
    pub fn num_outputs(&self) -> usize {
        self.outputs.len()
    }

    /// Size of the scratch buffer `eval_with` needs.
    pub fn scratch_len(&self) -> usize {
        self.ops.len()
    }

    /// Evaluate into `out` (length = number of outputs), reusing `scratch`.
    pub fn eval_with(&self, env: &Env, scratch: &mut Vec<f64>, out: &mut [f64]) {
        scratch.clear();
        scratch.reserve(self.ops.len());
        for op in &self.ops {
            let x = match *op {
                Op::Num(x) => x,
                Op::Sym(s) => env.get(s),
                Op::Add(s, n) => self.operands[s as usize..(s + n) as usize]
                    .iter()
                    .map(|&i| scratch[i as usize])
                    .sum(),
                Op::Mul(s, n) => self.operands[s as usize..(s + n) as usize]
                    .iter()
                    .map(|&i| scratch[i as usize])
                    .product(),
                Op::Pow(x, k) => scratch[x as usize].powi(k),
                Op::Sin(x) => scratch[x as usize].sin(),
                Op::Cos(x) => scratch[x as usize].cos(),
                Op::Sqrt(x) => scratch[x as usize].sqrt(),
            };
            scratch.push(x);
        }
        for (o, &i) in out.iter_mut().zip(&self.outputs) {
            *o = scratch[i as usize];
        }
    }

    /// The outputs at `env`, in the order given to [`Tape::new`].
    pub fn eval(&self, env: &Env) -> Vec<f64> {
        let mut out = vec![0.0; self.outputs.len()];
        self.eval_with(env, &mut Vec::new(), &mut out);
        out
    }
}

impl Ctx {
    /// Evaluate one expression (convenience; build a [`Tape`] for repeated use).
    pub fn eval(&self, e: Expr, env: &Env) -> f64 {
        Tape::new(self, &[e]).eval(env)[0]
    }
}
