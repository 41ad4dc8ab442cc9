//! Derivatives and substitution on the DAG, memoised per call so shared
//! subexpressions are visited once.

use rustc_hash::FxHashMap as HashMap;

use super::expr::{Ctx, Expr, Node, Sym};

impl Ctx {
    /// `d e / d s`.
    pub fn diff(&mut self, e: Expr, s: Sym) -> Expr {
        self.diff_all(&[e], s)[0]
    }

    /// Derivatives of many expressions with respect to one symbol, sharing work.
    pub fn diff_all(&mut self, es: &[Expr], s: Sym) -> Vec<Expr> {
        let seeds: HashMap<Sym, Expr> = [(s, self.one())].into_iter().collect();
        self.directional_all(es, &seeds)
    }

    /// Directional derivatives (forward mode): `sum_s (d e / d s) seeds[s]`
    /// for every `e` of `es`, each node differentiated once; symbols not in
    /// `seeds` are constants.
    pub fn directional_all(&mut self, es: &[Expr], seeds: &HashMap<Sym, Expr>) -> Vec<Expr> {
        let mut memo = HashMap::default();
        es.iter().map(|&e| self.diff_memo(e, seeds, &mut memo)).collect()
    }

    fn diff_memo(&mut self, e: Expr, s: &HashMap<Sym, Expr>, memo: &mut HashMap<Expr, Expr>) -> Expr {
        if let Some(&d) = memo.get(&e) {
            return d;
        }
        let d = match self.node(e).clone() {
            Node::Num(_) => self.zero(),
            Node::Sym(t) => s.get(&t).copied().unwrap_or(self.zero()),
            Node::Add(terms) => {
                let ds: Vec<Expr> = terms.iter().map(|&t| self.diff_memo(t, s, memo)).collect();
                self.sum(&ds)
            }
            Node::Mul(factors) => {
                // product rule: sum_i f_i' prod_{j != i} f_j
                let mut terms = Vec::new();
                for i in 0..factors.len() {
                    let di = self.diff_memo(factors[i], s, memo);
                    if self.is_zero(di) {
                        continue;
                    }
                    let mut fs: Vec<Expr> = factors.to_vec();
                    fs[i] = di;
                    terms.push(self.product(&fs));
                }
                self.sum(&terms)
            }
            Node::Pow(base, k) => {
                let db = self.diff_memo(base, s, memo);
                if self.is_zero(db) {
                    self.zero()
                } else {
                    let p = self.powi(base, k - 1);
                    let k = self.num(k as f64);
                    self.product(&[k, p, db])
                }
            }
            Node::Sin(x) => {
                let dx = self.diff_memo(x, s, memo);
                let c = self.cos(x);
                self.mul(c, dx)
            }
            Node::Cos(x) => {
                let dx = self.diff_memo(x, s, memo);
                let sn = self.sin(x);
                let m = self.neg(sn);
                self.mul(m, dx)
            }
            Node::Sqrt(x) => {
                let dx = self.diff_memo(x, s, memo);
                if self.is_zero(dx) {
                    self.zero()
                } else {
                    let r = self.sqrt(x);
                    let two_r = self.scale(2.0, r);
                    self.div(dx, two_r)
                }
            }
        };
        memo.insert(e, d);
        d
    }

    /// Replace symbols by expressions (symbols not in `map` stay).
    pub fn subs(&mut self, e: Expr, map: &HashMap<Sym, Expr>) -> Expr {
        let mut memo = HashMap::default();
        self.subs_memo(e, map, &mut memo)
    }

    /// [`Ctx::subs`] of many expressions with one map, sharing work.
    pub fn subs_all(&mut self, es: &[Expr], map: &HashMap<Sym, Expr>) -> Vec<Expr> {
        let mut memo = HashMap::default();
        es.iter().map(|&e| self.subs_memo(e, map, &mut memo)).collect()
    }

    fn subs_memo(&mut self, e: Expr, map: &HashMap<Sym, Expr>, memo: &mut HashMap<Expr, Expr>) -> Expr {
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let r = match self.node(e).clone() {
            Node::Num(_) => e,
            Node::Sym(s) => map.get(&s).copied().unwrap_or(e),
            Node::Add(ts) => {
                let ts: Vec<Expr> = ts.iter().map(|&t| self.subs_memo(t, map, memo)).collect();
                self.sum(&ts)
            }
            Node::Mul(fs) => {
                let fs: Vec<Expr> = fs.iter().map(|&f| self.subs_memo(f, map, memo)).collect();
                self.product(&fs)
            }
            Node::Pow(b, k) => {
                let b = self.subs_memo(b, map, memo);
                self.powi(b, k)
            }
            Node::Sin(x) => {
                let x = self.subs_memo(x, map, memo);
                self.sin(x)
            }
            Node::Cos(x) => {
                let x = self.subs_memo(x, map, memo);
                self.cos(x)
            }
            Node::Sqrt(x) => {
                let x = self.subs_memo(x, map, memo);
                self.sqrt(x)
            }
        };
        memo.insert(e, r);
        r
    }
}
