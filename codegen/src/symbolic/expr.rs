//! The expression DAG: hash-consed nodes with simplification at construction.
//!
//! Every node lives once in a [`Ctx`] arena (structurally equal nodes are one
//! node), so shared subexpressions are shared by construction and the emitter
//! only has to name the nodes used more than once. Children always have
//! smaller ids than their parents, so arena order is a topological order.
//!
//! Normal forms kept by the constructors:
//! - `Add` has >= 2 terms, equal terms collected (`2x + 3x = 5x`, a sum of
//!   coefficients within a relative 1e-15 of cancelling is 0), at most
//!   one numeric term (first), other terms sorted by id; a nested small sum,
//!   or a numeric multiple of one, is flattened only when its terms merge
//!   with others (`a + b - (a + b) = 0`, `2 (a + b) - 2 a = 2 b`), else it
//!   stays one term (a sum shared by several sums is added up once);
//! - `Mul` has >= 2 factors, flattened, equal bases collected into integer
//!   powers (`x * x^-1 = 1`), at most one numeric coefficient (first, != 1);
//!   a product marked [`Ctx::whole`] stays one factor of the products built
//!   from it, so CSE computes it once (`l = h d^-1`, then `l x` is one `mul`);
//! - subtraction is `a + (-1) b`, negation `(-1) x`, division `a b^-1`;
//! - `Pow` has an integer exponent other than 0 and 1 and a non-numeric base.

use std::hash::{Hash, Hasher};

use rustc_hash::FxHashMap as HashMap;
use smallvec::SmallVec;

/// Largest nested sum that [`Ctx::sum`] may flatten into its parent.
pub const FLATTEN_MAX: usize = 8;

/// Terms of a sum as `(coefficient, rest)`.
type Terms = SmallVec<[(f64, Expr); 8]>;

/// `(rest, coefficient)` of the terms of a sum being built, or `(base,
/// exponent)` of the factors of a product, ascending by the node.
type Collected<T> = SmallVec<[(Expr, T); 8]>;

/// Sort `(node, value)` pairs by node (stably) and add the values of equal
/// nodes in the order given, starting from `zero`: what accumulating them
/// one by one in an ordered map gives, bit for bit.
fn accumulate<T: Copy + std::ops::Add<Output = T>>(pairs: &mut Collected<T>, zero: T) {
    accumulate_with(pairs, zero, |a, b| a + b);
}

/// [`accumulate`] with `add` in place of `+` (the first value of a key is `add(zero, x)`).
fn accumulate_with<T: Copy>(pairs: &mut Collected<T>, zero: T, add: impl Fn(T, T) -> T) {
    if pairs.len() == 1 {
        pairs[0].1 = add(zero, pairs[0].1);
        return;
    }
    pairs.sort_by_key(|p| p.0);
    let mut kept = 0;
    for i in 0..pairs.len() {
        let (e, x) = pairs[i];
        if kept > 0 && pairs[kept - 1].0 == e {
            pairs[kept - 1].1 = add(pairs[kept - 1].1, x);
        } else {
            pairs[kept] = (e, add(zero, x));
            kept += 1;
        }
    }
    pairs.truncate(kept);
}

/// The value of `key` in `pairs` (ascending by node), if present.
fn lookup<T: Copy>(pairs: &[(Expr, T)], key: Expr) -> Option<T> {
    pairs.binary_search_by_key(&key, |p| p.0).ok().map(|i| pairs[i].1)
}

/// `a + b`, snapped to an exact 0 when the two nearly cancel (relative 1e-15).
fn merge(a: f64, b: f64) -> f64 {
    let s = a + b;
    if s.abs() <= 1e-15 * a.abs().max(b.abs()) { 0.0 } else { s }
}

/// A set of nodes, one bit per node index: the lookups of [`Ctx::whole`]
/// marks are among the most frequent in building sums and products.
#[derive(Default, Clone)]
struct NodeSet(Vec<u64>);

impl NodeSet {
    fn contains(&self, e: &Expr) -> bool {
        self.0.get(e.index() / 64).is_some_and(|w| (w >> (e.index() % 64)) & 1 == 1)
    }

    fn insert(&mut self, e: Expr) {
        let w = e.index() / 64;
        if self.0.len() <= w {
            self.0.resize(w + 1, 0);
        }
        self.0[w] |= 1 << (e.index() % 64);
    }
}

/// A handle to a node of a [`Ctx`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Expr(pub(crate) u32);

impl Expr {
    /// Position of the node in its [`Ctx`] arena (children have smaller indices than parents).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A free symbol: a coordinate, velocity, input, symbolic parameter or acceleration.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Sym {
    /// Position coordinate `q[i]`.
    Q(u32),
    /// Velocity coordinate `v[i]`.
    V(u32),
    /// Input `u[i]`.
    U(u32),
    /// Symbolic parameter `p[i]` (index into `Model::parameters()`).
    P(u32),
    /// Acceleration `vdot[i]` (inverse dynamics, reactions).
    A(u32),
}

/// One node of the DAG, in the normal forms listed in the module docs.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// A finite number, stored by its bits (`-0.0` is normalised to `0.0`).
    Num(u64),
    /// A free symbol.
    Sym(Sym),
    /// Sum of >= 2 terms: the numeric term first if any, the others by ascending id.
    Add(Box<[Expr]>),
    /// Product of >= 2 factors: the numeric coefficient (!= 1) first if any, the others by ascending id.
    Mul(Box<[Expr]>),
    /// `base^k` with a non-numeric base and an integer `k` other than 0 and 1.
    Pow(Expr, i32),
    /// `sin(x)` (radians).
    Sin(Expr),
    /// `cos(x)` (radians).
    Cos(Expr),
    /// `sqrt(x)` (a numeric `x` is folded only when it is >= 0).
    Sqrt(Expr),
}

/// A node as the hash-consing index sees it: [`Node`] with its children
/// borrowed, so that a lookup builds nothing.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Key<'a> {
    Num(u64),
    Sym(Sym),
    Add(&'a [Expr]),
    Mul(&'a [Expr]),
    Pow(Expr, i32),
    Sin(Expr),
    Cos(Expr),
    Sqrt(Expr),
}

impl Key<'_> {
    fn of(node: &Node) -> Key<'_> {
        match node {
            Node::Num(b) => Key::Num(*b),
            Node::Sym(s) => Key::Sym(*s),
            Node::Add(xs) => Key::Add(xs),
            Node::Mul(xs) => Key::Mul(xs),
            Node::Pow(x, k) => Key::Pow(*x, *k),
            Node::Sin(x) => Key::Sin(*x),
            Node::Cos(x) => Key::Cos(*x),
            Node::Sqrt(x) => Key::Sqrt(*x),
        }
    }

    fn to_node(self) -> Node {
        match self {
            Key::Num(b) => Node::Num(b),
            Key::Sym(s) => Node::Sym(s),
            Key::Add(xs) => Node::Add(xs.into()),
            Key::Mul(xs) => Node::Mul(xs.into()),
            Key::Pow(x, k) => Node::Pow(x, k),
            Key::Sin(x) => Node::Sin(x),
            Key::Cos(x) => Node::Cos(x),
            Key::Sqrt(x) => Node::Sqrt(x),
        }
    }

    fn hash(&self) -> u64 {
        let mut h = rustc_hash::FxHasher::default();
        Hash::hash(self, &mut h);
        h.finish()
    }
}

/// The arena of expression nodes.
#[derive(Default, Clone)]
pub struct Ctx {
    nodes: Vec<Node>,
    /// Every node's id, found by its [`Key`] (each node is stored once, in `nodes`).
    index: hashbrown::HashTable<Expr>,
    /// Readable names for intermediates (`omega_bus_x`), first name wins;
    /// the emitters use them for the `let`s of shared nodes.
    names: HashMap<Expr, String>,
    /// Products that later products keep as one factor ([`Ctx::whole`]).
    whole: NodeSet,
    /// Is a power among them (see [`Ctx::collects_unchanged`])?
    whole_powers: bool,
    /// The node -1, once [`Ctx::neg`] has built it.
    minus_one: Option<Expr>,
}

impl Ctx {
    /// An arena holding only the constants 0 and 1 ([`Ctx::zero`], [`Ctx::one`]).
    pub fn new() -> Self {
        Ctx::with_capacity(0)
    }

    /// [`Ctx::new`] with room for `nodes` nodes before the arena and its
    /// index grow (each growth copies the arena and rehashes every node).
    pub fn with_capacity(nodes: usize) -> Self {
        let mut ctx = Ctx { nodes: Vec::with_capacity(nodes), index: hashbrown::HashTable::with_capacity(nodes), ..Ctx::default() };
        // Fixed ids for the constants used everywhere.
        ctx.intern(Node::Num(0f64.to_bits()));
        ctx.intern(Node::Num(1f64.to_bits()));
        ctx
    }

    /// Number of nodes in the arena.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Is the arena empty (only for `Ctx::default()`; [`Ctx::new`] holds 0 and 1)?
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node `e` refers to.
    pub fn node(&self, e: Expr) -> &Node {
        &self.nodes[e.index()]
    }

    fn intern(&mut self, node: Node) -> Expr {
        self.intern_key(Key::of(&node))
    }

    /// The id of the node `key` describes, added to the arena if new.
    fn intern_key(&mut self, key: Key<'_>) -> Expr {
        let hash = key.hash();
        let nodes = &self.nodes;
        if let Some(&e) = self.index.find(hash, |&e| Key::of(&nodes[e.index()]) == key) {
            return e;
        }
        let e = Expr(self.nodes.len() as u32);
        self.nodes.push(key.to_node());
        let nodes = &self.nodes;
        self.index.insert_unique(hash, e, |&x| Key::of(&nodes[x.index()]).hash());
        e
    }

    /// Give `e` a readable name for emitted code, unless it is a leaf or
    /// already named. Returns `e`, so it can wrap a construction.
    pub fn name(&mut self, e: Expr, name: impl Into<String>) -> Expr {
        if !matches!(self.node(e), Node::Num(_) | Node::Sym(_)) {
            self.names.entry(e).or_insert_with(|| name.into());
        }
        e
    }

    /// Mark a product (or power, or sum) to be kept as one factor of the
    /// products (one term of the sums) built from it afterwards, not
    /// flattened into them, so that its value is computed once: `whole(a b)`
    /// times `c` is `(a b) c`, one `mul` once `a b` is computed. Use it for
    /// factors that do not cancel with their co-factors (a whole node's
    /// bases or terms are not collected with the others). Returns `e`.
    pub fn whole(&mut self, e: Expr) -> Expr {
        if matches!(self.node(e), Node::Mul(_) | Node::Pow(..) | Node::Add(_)) {
            self.whole.insert(e);
            self.whole_powers |= matches!(self.node(e), Node::Pow(..));
        }
        e
    }

    /// [`Ctx::whole`] of `e` without its sign: a product with a negative
    /// coefficient, `-c a b`, becomes `-(c a b)` with `c a b` kept whole, so
    /// that the sums and products built from it absorb the sign for free.
    pub fn whole_unsigned(&mut self, e: Expr) -> Expr {
        if let Node::Mul(f) = self.node(e)
            && let Some(c) = self.as_num(f[0])
            && c < 0.0
        {
            let mut rest = f.to_vec();
            rest[0] = self.num(-c);
            let p = self.product(&rest);
            let p = self.whole(p);
            return self.neg(p);
        }
        self.whole(e)
    }

    /// The product `a b`, marked [`Ctx::whole`].
    pub fn mul_whole(&mut self, a: Expr, b: Expr) -> Expr {
        let p = self.mul(a, b);
        self.whole(p)
    }

    /// The readable name given to `e`, if any.
    pub fn name_of(&self, e: Expr) -> Option<&str> {
        self.names.get(&e).map(String::as_str)
    }

    /// Name the components of a vector `<name>_x`, `<name>_y`, `<name>_z`.
    pub fn name_v3(&mut self, v: [Expr; 3], name: &str) -> [Expr; 3] {
        for (e, c) in v.iter().zip(["x", "y", "z"]) {
            self.name(*e, format!("{name}_{c}"));
        }
        v
    }

    // ---- leaves -------------------------------------------------------------

    /// A numeric constant. Non-finite values are a derivation bug: they are
    /// kept out of the DAG so that emitted code never contains NaN literals.
    pub fn num(&mut self, x: f64) -> Expr {
        debug_assert!(x.is_finite(), "non-finite constant in a derivation");
        let x = if x == 0.0 || !x.is_finite() { 0.0 } else { x };
        self.intern(Node::Num(x.to_bits()))
    }

    /// The constant 0.
    pub fn zero(&self) -> Expr {
        Expr(0)
    }

    /// The constant 1.
    pub fn one(&self) -> Expr {
        Expr(1)
    }

    /// The leaf of symbol `s`.
    pub fn sym(&mut self, s: Sym) -> Expr {
        self.intern(Node::Sym(s))
    }

    /// The value of a numeric node.
    pub fn as_num(&self, e: Expr) -> Option<f64> {
        match self.node(e) {
            Node::Num(bits) => Some(f64::from_bits(*bits)),
            _ => None,
        }
    }

    /// Is `e` the constant 0 (structurally; see [`Ctx::is_exact_zero`] for identities)?
    pub fn is_zero(&self, e: Expr) -> bool {
        e == self.zero()
    }

    // ---- sums ---------------------------------------------------------------

    /// `a + b` ([`Ctx::sum`] of two terms).
    pub fn add(&mut self, a: Expr, b: Expr) -> Expr {
        self.sum(&[a, b])
    }

    /// `a - b`, stored as `a + (-1) b`.
    pub fn sub(&mut self, a: Expr, b: Expr) -> Expr {
        let nb = self.neg(b);
        self.sum(&[a, nb])
    }

    /// `-a`, stored as `(-1) a`.
    pub fn neg(&mut self, a: Expr) -> Expr {
        // The node -1 is looked up once: negations are very common products.
        let m1 = match self.minus_one {
            Some(m1) => m1,
            None => {
                let m1 = self.num(-1.0);
                self.minus_one = Some(m1);
                m1
            }
        };
        debug_assert_eq!(m1, self.num(-1.0), "the cached -1");
        self.mul(m1, a)
    }

    /// n-ary sum with collection of equal terms. A nested sum (of at most
    /// `FLATTEN_MAX` terms, and not marked [`Ctx::whole`]), or a numeric
    /// multiple of one, is flattened into it only when that merges or cancels
    /// its terms with the others (`Ctx::distributes`): otherwise it stays
    /// one term, so a sum shared by several sums is added up once. Recursions
    /// pass sums through unchanged (a rotation's unit entry), and flattening
    /// them level after level would also copy O(n) terms per level.
    pub fn sum(&mut self, terms: &[Expr]) -> Expr {
        if let Some(s) = self.sum_of_one(terms) {
            debug_assert_eq!(s, self.sum_by_rules(terms), "one plain term");
            return s;
        }
        // The most common shape (a dot product, a difference) has nothing
        // to collect or flatten: built directly, without rebuilding terms.
        if let Some(s) = self.sum_of_distinct(terms) {
            debug_assert_eq!(s, self.sum_by_rules(terms), "distinct terms");
            return s;
        }
        self.sum_by_rules(terms)
    }

    /// The sum when no term but at most one is 0 and that one is neither a
    /// sum nor a product (nothing to split, collect or flatten): 0 or that
    /// term. Rotations about one axis make most terms of their products 0.
    /// `None` otherwise. Builds no node, as the general rules build none then.
    fn sum_of_one(&self, terms: &[Expr]) -> Option<Expr> {
        let mut found = None;
        for &t in terms {
            if t != self.zero() && found.replace(t).is_some() {
                return None;
            }
        }
        match found.map(|t| (t, self.node(t))) {
            None => Some(self.zero()),
            Some((_, Node::Add(_) | Node::Mul(_))) => None,
            Some((t, _)) => Some(t),
        }
    }

    /// The sum when the general rules keep every term as it is: zeros
    /// dropped, at most one other number (first), no two terms with the
    /// same rest (nothing to collect), no nested sum they flatten; the
    /// others ordered by rest, as the general rules order them. `None` for
    /// other shapes. Rests are split off as the general rules split them,
    /// in the same order, so the same nodes are added to the arena.
    fn sum_of_distinct(&mut self, terms: &[Expr]) -> Option<Expr> {
        let mut constant = None;
        // (rest, term) of every term but the number, and the nested sums among the rests.
        let mut kept: SmallVec<[(Expr, Expr); 8]> = SmallVec::new();
        let mut nested: SmallVec<[Expr; 4]> = SmallVec::new();
        for &t in terms {
            if t == self.zero() {
                continue;
            }
            if matches!(self.node(t), Node::Num(_)) {
                if constant.replace(t).is_some() {
                    return None;
                }
                continue;
            }
            let (c, rest) = self.split_coefficient(t);
            if !self.rebuilds(t, c, rest) {
                return None;
            }
            if self.may_flatten(rest) {
                nested.push(rest);
            }
            kept.push((rest, t));
        }
        kept.sort_unstable_by_key(|p| p.0);
        if kept.windows(2).any(|w| w[0].0 == w[1].0) {
            return None;
        }
        if !nested.is_empty() && !self.keeps_nested(&mut nested, &kept, constant.is_some()) {
            return None;
        }
        Some(self.sum_node(constant, &kept))
    }

    /// The sum of `constant` (first) and the terms of `kept`, in order:
    /// 0, the one term, or the `Add` node of them. Up to eight terms are
    /// gathered on the stack (most sums have two or three).
    fn sum_node(&mut self, constant: Option<Expr>, kept: &[(Expr, Expr)]) -> Expr {
        let mut buf = [self.zero(); 8];
        let n = usize::from(constant.is_some()) + kept.len();
        if n > buf.len() {
            let out: SmallVec<[Expr; 16]> = constant.into_iter().chain(kept.iter().map(|p| p.1)).collect();
            return self.intern_key(Key::Add(&out));
        }
        for (slot, t) in buf.iter_mut().zip(constant.into_iter().chain(kept.iter().map(|p| p.1))) {
            *slot = t;
        }
        match n {
            0 => self.zero(),
            1 => buf[0],
            _ => self.intern_key(Key::Add(&buf[..n])),
        }
    }

    /// Does [`Ctx::term`] of `c rest` (split from `t`) give `t` back?
    fn rebuilds(&self, t: Expr, c: f64, rest: Expr) -> bool {
        if !self.collects_unchanged(rest) {
            return false;
        }
        if c == 1.0 {
            return true;
        }
        // `term` spreads a rest's factors unless the rest is kept whole.
        let spread = matches!(self.node(rest), Node::Mul(_)) && !self.whole.contains(&rest);
        matches!(self.node(t), Node::Mul(fs) if spread == (fs.len() > 2))
    }

    /// Is `rest` a sum that [`Ctx::sum`] may flatten into its parent?
    fn may_flatten(&self, rest: Expr) -> bool {
        matches!(self.node(rest), Node::Add(inner) if inner.len() <= FLATTEN_MAX && !self.whole.contains(&rest))
    }

    /// Do the general rules keep each of the `nested` sums one term, as no
    /// term of theirs merges with another (`Ctx::distributes`)? Their terms
    /// must not share a rest with each other or with a term of the sum
    /// (`kept`), and a number among them must not meet a constant. Splits
    /// their terms in the order the general rules do (ascending sum).
    fn keeps_nested(&mut self, nested: &mut [Expr], kept: &[(Expr, Expr)], constant: bool) -> bool {
        nested.sort_unstable();
        let mut claimed: SmallVec<[Expr; 16]> = kept.iter().map(|p| p.0).collect();
        for &s in nested.iter() {
            for i in 0..self.children(s).len() {
                let (_, rest) = self.split_coefficient(self.children(s)[i]);
                if constant && matches!(self.node(rest), Node::Num(_)) {
                    return false;
                }
                claimed.push(rest);
            }
        }
        claimed.sort_unstable();
        !claimed.windows(2).any(|w| w[0] == w[1])
    }

    /// [`Ctx::sum`] by its general rules.
    fn sum_by_rules(&mut self, terms: &[Expr]) -> Expr {
        let mut constant = 0.0;
        let mut collected: Collected<f64> = SmallVec::with_capacity(terms.len());
        let mut nested: Collected<f64> = SmallVec::new();
        for &t in terms {
            match self.node(t) {
                Node::Num(bits) => constant = merge(constant, f64::from_bits(*bits)),
                _ => {
                    let (c, rest) = self.split_coefficient(t);
                    match self.node(rest) {
                        Node::Add(inner) if inner.len() <= FLATTEN_MAX && !self.whole.contains(&rest) => {
                            nested.push((rest, c))
                        }
                        _ => collected.push((rest, c)),
                    }
                }
            }
        }
        // Equal terms' coefficients that nearly cancel snap to 0 (`merge`).
        accumulate_with(&mut collected, 0.0, merge);
        if !nested.is_empty() {
            accumulate(&mut nested, 0.0);
            self.flatten_nested(&nested, &mut collected, &mut constant);
        }
        let mut out: SmallVec<[Expr; 8]> = SmallVec::with_capacity(collected.len() + 1);
        if constant != 0.0 {
            out.push(self.num(constant));
        }
        for &(rest, c) in collected.iter() {
            if c != 0.0 {
                out.push(self.term(c, rest));
            }
        }
        match out.len() {
            0 => self.zero(),
            1 => out[0],
            _ => self.intern_key(Key::Add(&out)),
        }
    }

    /// Add the nested sums `nested` (node -> coefficient) to `collected`:
    /// flattened where [`Ctx::distributes`] says so, else as one term each.
    fn flatten_nested(&mut self, nested: &[(Expr, f64)], collected: &mut Collected<f64>, constant: &mut f64) {
        // The split terms of every nested sum, one after the other: `spans[k]` are sum k's.
        let mut split: Terms = SmallVec::new();
        let mut spans: SmallVec<[std::ops::Range<usize>; 4]> = SmallVec::new();
        for &(s, _) in nested {
            let start = split.len();
            for i in 0..self.children(s).len() {
                let t = self.children(s)[i];
                let term = self.split_coefficient(t);
                split.push(term);
            }
            spans.push(start..split.len());
        }
        let mut elsewhere: Collected<usize> = split.iter().map(|&(_, rest)| (rest, 1)).collect();
        accumulate(&mut elsewhere, 0);
        let flatten: SmallVec<[bool; 4]> = nested
            .iter()
            .zip(&spans)
            .map(|(&(_, c), span)| self.distributes(c, &split[span.clone()], collected, &elsewhere, *constant))
            .collect();
        // Updates of `collected` in order, applied per node below: (node, value, merged?).
        let mut updates: SmallVec<[(Expr, f64, bool); 16]> = SmallVec::new();
        for ((&(s, c), span), flat) in nested.iter().zip(spans).zip(flatten) {
            if !flat {
                updates.push((s, c, false));
                continue;
            }
            for &(ci, rest) in &split[span] {
                match self.as_num(rest) {
                    Some(x) => *constant = merge(*constant, c * ci * x),
                    None => updates.push((rest, c * ci, true)),
                }
            }
        }
        apply_updates(collected, updates);
    }

    /// Is flattening `c (sum of inner)` into a sum of `collected` terms (plus
    /// `constant`) no more additions than keeping the nested sum one term,
    /// which may be shared? `m` of its terms merge with others (plain terms,
    /// or, per `elsewhere`, the terms of other nested sums), `z` of them
    /// cancel: flattened, `len - m - z` terms remain instead of one. A
    /// coefficient that nearly cancels (relative 1e-15) is snapped to 0.
    fn distributes(
        &self,
        c: f64,
        inner: &[(f64, Expr)],
        collected: &[(Expr, f64)],
        elsewhere: &[(Expr, usize)],
        constant: f64,
    ) -> bool {
        let (mut m, mut z) = (0, 0);
        for (ci, rest) in inner {
            let num = self.as_num(*rest);
            let existing = if num.is_some() { (constant != 0.0).then_some(constant) } else { lookup(collected, *rest) };
            if let Some(a) = existing {
                m += 1;
                if merge(a, c * ci * num.unwrap_or(1.0)) == 0.0 {
                    z += 1;
                }
            } else if num.is_none() && lookup(elsewhere, *rest).unwrap_or(0) > 1 {
                m += 1;
            }
        }
        m >= 1 && m + z + 1 >= inner.len()
    }

    /// The term `c rest` of a sum, for a `rest` in normal form and not
    /// numeric (a [`Ctx::split_coefficient`] rest): what `mul(num(c), rest)`
    /// gives, built directly (`rest`'s factors are already collected).
    fn term(&mut self, c: f64, rest: Expr) -> Expr {
        let coeff = if c == 1.0 { self.one() } else { self.num(c) };
        if !c.is_finite() || !self.collects_unchanged(rest) {
            return self.mul(coeff, rest);
        }
        if c == 1.0 {
            debug_assert_eq!(rest, self.mul(coeff, rest), "a rest in normal form");
            return rest;
        }
        let t = match self.node(rest) {
            Node::Mul(fs) if !self.whole.contains(&rest) => {
                let factors: SmallVec<[Expr; 8]> = std::iter::once(coeff).chain(fs.iter().copied()).collect();
                self.intern_key(Key::Mul(&factors))
            }
            _ => self.intern_key(Key::Mul(&[coeff, rest])),
        };
        debug_assert_eq!(t, self.mul(coeff, rest), "a rest in normal form");
        t
    }

    /// Does [`Ctx::product`] collect the factors of `e` (a node in normal
    /// form) into the same factors in the same order today? Not when a factor
    /// is a power marked [`Ctx::whole`]: it may have been marked after `e`
    /// was built (then `e` is ordered by its base, a product now by itself).
    #[inline]
    fn collects_unchanged(&self, e: Expr) -> bool {
        if !self.whole_powers {
            return true;
        }
        match self.node(e) {
            Node::Mul(fs) if !self.whole.contains(&e) => {
                fs.iter().all(|f| !(matches!(self.node(*f), Node::Pow(..)) && self.whole.contains(f)))
            }
            _ => true,
        }
    }

    /// `c * rest` with `c` numeric: the coefficient of a term.
    #[inline]
    fn split_coefficient(&mut self, t: Expr) -> (f64, Expr) {
        if let Node::Mul(factors) = self.node(t)
            && let Node::Num(bits) = self.node(factors[0])
        {
            let c = f64::from_bits(*bits);
            if factors.len() == 2 {
                return (c, factors[1]);
            }
            let rest: SmallVec<[Expr; 8]> = factors[1..].into();
            return (c, self.intern_key(Key::Mul(&rest)));
        }
        (1.0, t)
    }

    // ---- products -----------------------------------------------------------

    /// `a * b` ([`Ctx::product`] of two factors).
    pub fn mul(&mut self, a: Expr, b: Expr) -> Expr {
        self.product(&[a, b])
    }

    /// `a / b`, stored as `a b^-1`.
    pub fn div(&mut self, a: Expr, b: Expr) -> Expr {
        let inv = self.powi(b, -1);
        self.mul(a, inv)
    }

    /// `c * a` for a number `c`.
    pub fn scale(&mut self, c: f64, a: Expr) -> Expr {
        let c = self.num(c);
        self.mul(c, a)
    }

    /// n-ary product with flattening and collection of equal bases.
    pub fn product(&mut self, factors: &[Expr]) -> Expr {
        // Two factors the general rules below keep as they are (`a b`,
        // `a^2`, `c b` for a number `c`), built directly.
        if let &[a, b] = factors
            && let Some(p) = self.product_of_two(a, b)
        {
            debug_assert_eq!(p, self.product_by_rules(factors), "two plain factors");
            return p;
        }
        self.product_by_rules(factors)
    }

    /// `a b` when the general rules keep both as they are (`a b`, `a^2`,
    /// `c b` for a number `c`), built directly; `None` otherwise.
    fn product_of_two(&mut self, a: Expr, b: Expr) -> Option<Expr> {
        // A factor 0 makes the general rules' coefficient 0 whatever the
        // other factor is, and two numbers make a number: most products of
        // a rotation's entries are one of these.
        if a == self.zero() || b == self.zero() {
            return Some(self.zero());
        }
        if let (Some(x), Some(y)) = (self.as_num(a), self.as_num(b)) {
            let c = x * y;
            return Some(if c == 0.0 || !c.is_finite() { self.zero() } else { self.num(c) });
        }
        let (plain_a, plain_b) = (self.is_plain_factor(a), self.is_plain_factor(b));
        if plain_a && plain_b {
            return Some(if a == b {
                self.intern_key(Key::Pow(a, 2))
            } else {
                self.intern_key(Key::Mul(&[a.min(b), a.max(b)]))
            });
        }
        for (n, x, plain) in [(a, b, plain_b), (b, a, plain_a)] {
            match (self.as_num(n), plain) {
                (Some(c), true) => {
                    return Some(if c == 0.0 {
                        self.zero()
                    } else if c == 1.0 {
                        x
                    } else {
                        self.intern_key(Key::Mul(&[n, x]))
                    });
                }
                (Some(c), false) => return self.scaled_product(c, x),
                _ => {}
            }
        }
        None
    }

    /// `c x` for a number `c` and a product `x` whose factors the general
    /// rules collect unchanged: `x`'s factors with the coefficient `c`
    /// times `x`'s; `None` for any other `x`.
    fn scaled_product(&mut self, c: f64, x: Expr) -> Option<Expr> {
        let Node::Mul(fs) = self.node(x) else { return None };
        if self.whole.contains(&x) || !self.collects_unchanged(x) {
            return None;
        }
        let (inner, rest) = match self.as_num(fs[0]) {
            Some(c0) => (c0, &fs[1..]),
            None => (1.0, &fs[..]),
        };
        let coeff = c * inner;
        if coeff == 0.0 || !coeff.is_finite() {
            return Some(self.zero());
        }
        let rest: SmallVec<[Expr; 8]> = rest.into();
        if coeff == 1.0 {
            return Some(if rest.len() == 1 { rest[0] } else { self.intern_key(Key::Mul(&rest)) });
        }
        let k = self.num(coeff);
        let factors: SmallVec<[Expr; 8]> = std::iter::once(k).chain(rest).collect();
        Some(self.intern_key(Key::Mul(&factors)))
    }

    /// [`Ctx::product`] by its general rules.
    fn product_by_rules(&mut self, factors: &[Expr]) -> Expr {
        let mut coeff = 1.0;
        let mut powers: Collected<i32> = SmallVec::new();
        for &f in factors {
            self.collect_factor(f, &mut coeff, &mut powers);
        }
        if coeff == 0.0 || !coeff.is_finite() {
            return self.zero();
        }
        accumulate(&mut powers, 0);
        self.product_node(coeff, &powers)
    }

    /// Multiply the number `f` into `coeff`, or add `f`'s bases and
    /// exponents to `powers`, a product not kept whole factor by factor, in order.
    fn collect_factor(&self, f: Expr, coeff: &mut f64, powers: &mut Collected<i32>) {
        match self.node(f) {
            Node::Num(bits) => *coeff *= f64::from_bits(*bits),
            Node::Mul(inner) if !self.whole.contains(&f) => {
                for &g in inner.iter() {
                    self.collect_factor(g, coeff, powers);
                }
            }
            Node::Pow(base, k) if !self.whole.contains(&f) => powers.push((*base, *k)),
            _ => powers.push((f, 1)),
        }
    }

    /// `coeff * prod(base^e)` of collected powers (ascending by base), in normal form.
    fn product_node(&mut self, coeff: f64, powers: &[(Expr, i32)]) -> Expr {
        let mut out: SmallVec<[Expr; 8]> = SmallVec::with_capacity(powers.len() + 1);
        for &(base, e) in powers {
            if e != 0 {
                out.push(self.pow_node(base, e));
            }
        }
        if out.is_empty() {
            return self.num(coeff);
        }
        if coeff != 1.0 {
            let c = self.num(coeff);
            out.insert(0, c);
        }
        if out.len() == 1 {
            return out[0];
        }
        self.intern_key(Key::Mul(&out))
    }

    /// Is `f` a factor that [`Ctx::product`] keeps as it is, exponent 1:
    /// not a number, not a product or power it flattens?
    fn is_plain_factor(&self, f: Expr) -> bool {
        match self.node(f) {
            Node::Num(_) => false,
            Node::Mul(_) | Node::Pow(..) => self.whole.contains(&f),
            _ => true,
        }
    }

    fn pow_node(&mut self, base: Expr, e: i32) -> Expr {
        if e == 1 { base } else { self.intern(Node::Pow(base, e)) }
    }

    /// Integer power; distributes over products (`(2 a)^-1 = 0.5 a^-1`).
    pub fn powi(&mut self, a: Expr, e: i32) -> Expr {
        match (self.as_num(a), e) {
            (_, 0) => self.one(),
            (_, 1) => a,
            (Some(x), _) => self.num(x.powi(e)),
            _ => self.product_pow(a, e),
        }
    }

    fn product_pow(&mut self, a: Expr, e: i32) -> Expr {
        // Collect as a one-factor product raised to e: reuses the Mul rules.
        let mut coeff = 1.0;
        let mut powers: Collected<i32> = SmallVec::new();
        match self.node(a) {
            Node::Mul(fs) => {
                for f in fs.iter() {
                    match self.node(*f) {
                        Node::Num(bits) => coeff *= f64::from_bits(*bits).powi(e),
                        Node::Pow(b, k) => powers.push((*b, k * e)),
                        _ => powers.push((*f, e)),
                    }
                }
            }
            Node::Pow(b, k) => powers.push((*b, k * e)),
            _ => powers.push((a, e)),
        }
        accumulate(&mut powers, 0);
        let mut factors: SmallVec<[Expr; 8]> = SmallVec::with_capacity(powers.len() + 1);
        if coeff != 1.0 {
            factors.push(self.num(coeff));
        }
        for &(b, k) in powers.iter() {
            if k != 0 {
                factors.push(self.pow_node(b, k));
            }
        }
        self.product(&factors)
    }

    // ---- functions ----------------------------------------------------------

    /// `sin(a)`: folded for a number, and `sin(-c x) = -sin(c x)` keeps the argument's coefficient positive.
    pub fn sin(&mut self, a: Expr) -> Expr {
        if let Some(x) = self.as_num(a) {
            return self.num(x.sin());
        }
        let (c, rest) = self.split_coefficient(a);
        if c < 0.0 {
            let pos = self.scale(-c, rest);
            let s = self.intern(Node::Sin(pos));
            return self.neg(s);
        }
        self.intern(Node::Sin(a))
    }

    /// `cos(a)`: folded for a number, and `cos(-c x) = cos(c x)` keeps the argument's coefficient positive.
    pub fn cos(&mut self, a: Expr) -> Expr {
        if let Some(x) = self.as_num(a) {
            return self.num(x.cos());
        }
        let (c, rest) = self.split_coefficient(a);
        if c < 0.0 {
            let pos = self.scale(-c, rest);
            return self.intern(Node::Cos(pos));
        }
        self.intern(Node::Cos(a))
    }

    /// `sqrt(a)`: folded for a number >= 0, else a [`Node::Sqrt`].
    pub fn sqrt(&mut self, a: Expr) -> Expr {
        match self.as_num(a) {
            Some(x) if x >= 0.0 => self.num(x.sqrt()),
            _ => self.intern(Node::Sqrt(a)),
        }
    }

    // ---- structure ----------------------------------------------------------

    /// The direct children of a node.
    pub fn children(&self, e: Expr) -> &[Expr] {
        match self.node(e) {
            Node::Num(_) | Node::Sym(_) => &[],
            Node::Add(xs) | Node::Mul(xs) => xs,
            Node::Pow(x, _) | Node::Sin(x) | Node::Cos(x) | Node::Sqrt(x) => std::slice::from_ref(x),
        }
    }

    /// All nodes reachable from `roots`, children before parents (ascending id).
    pub fn reachable(&self, roots: &[Expr]) -> Vec<Expr> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<Expr> = roots.to_vec();
        let mut found = Vec::new();
        while let Some(e) = stack.pop() {
            if !std::mem::replace(&mut seen[e.index()], true) {
                found.push(e);
                stack.extend_from_slice(self.children(e));
            }
        }
        // Sorting what was found is cheaper than scanning a large arena.
        if found.len() * (found.len().max(2).ilog2() as usize) < self.nodes.len() {
            found.sort_unstable();
            return found;
        }
        seen.iter().enumerate().filter(|(_, s)| **s).map(|(i, _)| Expr(i as u32)).collect()
    }

    /// Number of nodes reachable from `roots`: the size of the DAG.
    pub fn dag_size(&self, roots: &[Expr]) -> usize {
        self.reachable(roots).len()
    }

    /// Does `e` contain the symbol `s`?
    pub fn depends_on(&self, e: Expr, s: Sym) -> bool {
        self.reachable(&[e]).iter().any(|&n| self.node(n) == &Node::Sym(s))
    }
}

/// Apply `updates` (node, value, merged?) to `collected` (ascending by node),
/// each node's in the order given: `+=` the value, or, when merged, add it
/// with [`merge`]'s snapping; a node not yet present starts at 0.
fn apply_updates(collected: &mut Collected<f64>, mut updates: SmallVec<[(Expr, f64, bool); 16]>) {
    updates.sort_by_key(|u| u.0);
    let old = std::mem::take(collected);
    let mut old = old.into_iter().peekable();
    let mut updates = updates.into_iter().peekable();
    while let Some(&(e, _, _)) = updates.peek() {
        while let Some(&(o, c)) = old.peek()
            && o < e
        {
            collected.push((o, c));
            old.next();
        }
        let mut value = match old.peek() {
            Some(&(o, c)) if o == e => {
                old.next();
                c
            }
            _ => 0.0,
        };
        while let Some(&(u, x, merged)) = updates.peek()
            && u == e
        {
            value = if merged { merge(value, x) } else { value + x };
            updates.next();
        }
        collected.push((e, value));
    }
    collected.extend(old);
}
