//! Symbolic differentiation: partial derivatives with respect to a symbol (memoised per
//! `(node, symbol)`, so a shared subtree is differentiated once) and the total time
//! derivative through the chain rule over coordinates and their velocities.

use rustc_hash::FxHashSet;

use super::arena::Arena;
use super::node::{ExprId, Func, Node, SymbolId};

impl Arena {
    /// `∂e/∂s`, simplified. Memoised across calls: differentiating the same node again (or a
    /// subexpression of an already differentiated node) costs one hash lookup. Nodes that do
    /// not contain `s` are skipped via [`Arena::depends_on`]. Iterative (no recursion), so
    /// arbitrarily deep DAGs are fine; the work is linear in the number of nodes of `e` that
    /// depend on `s` (times the operand count of n-ary products).
    pub fn diff(&mut self, e: ExprId, s: SymbolId) -> ExprId {
        if !self.depends_on(e, s) {
            return self.zero();
        }
        if let Some(&d) = self.diff_memo.get(&(e, s)) {
            return d;
        }
        // Nodes below `e` that depend on `s` and are not yet differentiated, children first.
        let mut seen = FxHashSet::default();
        let mut stack = vec![e];
        let mut order = Vec::new();
        while let Some(n) = stack.pop() {
            if !self.depends_on(n, s) || self.diff_memo.contains_key(&(n, s)) || !seen.insert(n) {
                continue;
            }
            order.push(n);
            stack.extend_from_slice(self.node(n).children());
        }
        order.sort_unstable();
        for n in order {
            let d = self.diff_node(n, s);
            self.diff_memo.insert((n, s), d);
        }
        self.diff_memo[&(e, s)]
    }

    /// The derivative of a child: known (memoised) or zero.
    fn d_child(&mut self, c: ExprId, s: SymbolId) -> ExprId {
        if !self.depends_on(c, s) {
            return self.zero();
        }
        self.diff_memo[&(c, s)]
    }

    /// Differentiates one node whose children's derivatives are already memoised.
    fn diff_node(&mut self, n: ExprId, s: SymbolId) -> ExprId {
        let node = self.node(n).clone();
        match node {
            Node::Num(_) => self.zero(),
            Node::Var(v) => {
                if v == s {
                    self.one()
                } else {
                    self.zero()
                }
            }
            Node::Add(terms) => {
                let mut d = Vec::with_capacity(terms.len());
                for &t in terms.iter() {
                    if self.depends_on(t, s) {
                        d.push(self.d_child(t, s));
                    }
                }
                self.sum(&d)
            }
            Node::Mul(factors) => {
                // Product rule: Σ_i (∂f_i) · Π_{j≠i} f_j over the factors that depend on s.
                let mut terms = Vec::new();
                let mut others: Vec<ExprId> = Vec::with_capacity(factors.len());
                for (i, &f) in factors.iter().enumerate() {
                    if !self.depends_on(f, s) {
                        continue;
                    }
                    others.clear();
                    others.extend(
                        factors
                            .iter()
                            .enumerate()
                            .filter(|(j, _)| *j != i)
                            .map(|(_, g)| *g),
                    );
                    others.push(self.d_child(f, s));
                    terms.push(self.product(&others));
                }
                self.sum(&terms)
            }
            Node::Powi(b, k) => {
                // d(b^k) = k · b^(k-1) · db
                let db = self.d_child(b, s);
                let kk = self.num(f64::from(k));
                let p = self.powi(b, k - 1);
                self.product(&[kk, p, db])
            }
            Node::Pow([a, b]) => {
                let da = self.d_child(a, s);
                let db = self.d_child(b, s);
                let mut terms = Vec::with_capacity(2);
                if !self.is_zero(da) {
                    // b · a^(b-1) · da
                    let m1 = self.num(-1.0);
                    let bm1 = self.add(b, m1);
                    let p = self.pow(a, bm1);
                    terms.push(self.product(&[b, p, da]));
                }
                if !self.is_zero(db) {
                    // a^b · ln(a) · db
                    let la = self.ln(a);
                    terms.push(self.product(&[n, la, db]));
                }
                self.sum(&terms)
            }
            Node::Call(f, a) => {
                let da = self.d_child(a, s);
                let outer = match f {
                    // d√a = da / (2√a)
                    Func::Sqrt => {
                        let half = self.num(0.5);
                        let inv = self.powi(n, -1);
                        self.product(&[half, inv])
                    }
                    Func::Sin => self.cos(a),
                    Func::Cos => {
                        let sa = self.sin(a);
                        self.neg(sa)
                    }
                    // d tan a = (1 + tan² a) da
                    Func::Tan => {
                        let one = self.one();
                        let t2 = self.powi(n, 2);
                        self.add(one, t2)
                    }
                    Func::Exp => n,
                    Func::Ln => self.powi(a, -1),
                    // d|a| = a/|a| da (undefined at 0, like the derivative)
                    Func::Abs => {
                        let inv = self.powi(n, -1);
                        self.product(&[a, inv])
                    }
                };
                self.product(&[outer, da])
            }
            Node::Atan2([y, x]) => {
                // d atan2(y, x) = (x dy - y dx) / (x² + y²)
                let dy = self.d_child(y, s);
                let dx = self.d_child(x, s);
                let a = self.mul(x, dy);
                let b = self.mul(y, dx);
                let num = self.sub(a, b);
                let x2 = self.powi(x, 2);
                let y2 = self.powi(y, 2);
                let den = self.add(x2, y2);
                self.div(num, den)
            }
        }
    }

    /// The total time derivative `de/dt = Σ_i ∂e/∂q_i · q̇_i` for `e` depending on time only
    /// through the coordinates: `chain` lists `(q_i, qdot_i)` pairs (coordinate symbol, symbol
    /// of its time derivative). Listing `(qdot_i, qddot_i)` pairs as well gives the derivative
    /// of expressions in both `y` and `ẏ`. Pairs whose coordinate `e` does not contain are
    /// skipped.
    pub fn time_derivative(&mut self, e: ExprId, chain: &[(SymbolId, SymbolId)]) -> ExprId {
        let mut terms = Vec::new();
        for &(q, qdot) in chain {
            if !self.depends_on(e, q) {
                continue;
            }
            let d = self.diff(e, q);
            let v = self.var(qdot);
            terms.push(self.mul(d, v));
        }
        self.sum(&terms)
    }
}
