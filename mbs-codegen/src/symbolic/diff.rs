//! Symbolic differentiation: partial derivatives with respect to a symbol (memoised per
//! `(node, symbol)`, so a shared subtree is differentiated once) and the total time
//! derivative through the chain rule over coordinates and their velocities.

use rustc_hash::{FxHashMap, FxHashSet};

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
        let d_children: Vec<ExprId> = node
            .children()
            .iter()
            .map(|&c| self.d_child(c, s))
            .collect();
        let d_var = match node {
            Node::Var(v) if v == s => self.one(),
            _ => self.zero(),
        };
        self.chain_rule(n, &node, &d_children, d_var)
    }

    /// One step of the chain rule: the derivative of node `n` (whose content is `node`) given
    /// the derivatives of its children, in `node.children()` order, and `d_var`, the
    /// derivative to use if `n` is a symbol. Shared by [`Arena::diff`] (derivative along one
    /// symbol) and [`Arena::tangents`] (along a direction in several symbols at once).
    fn chain_rule(
        &mut self,
        n: ExprId,
        node: &Node,
        d_children: &[ExprId],
        d_var: ExprId,
    ) -> ExprId {
        match node {
            Node::Num(_) => self.zero(),
            Node::Var(_) => d_var,
            Node::Add(_) => {
                let d: Vec<ExprId> = d_children
                    .iter()
                    .copied()
                    .filter(|&d| !self.is_zero(d))
                    .collect();
                self.sum(&d)
            }
            Node::Mul(factors) => {
                // Product rule: Σ_i (∂f_i) · Π_{j≠i} f_j over the factors with a derivative.
                let mut terms = Vec::new();
                let mut others: Vec<ExprId> = Vec::with_capacity(factors.len());
                for (i, &df) in d_children.iter().enumerate() {
                    if self.is_zero(df) {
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
                    others.push(df);
                    terms.push(self.product(&others));
                }
                self.sum(&terms)
            }
            &Node::Powi(b, k) => {
                // d(b^k) = k · b^(k-1) · db
                let db = d_children[0];
                let kk = self.num(f64::from(k));
                let p = self.powi(b, k - 1);
                self.product(&[kk, p, db])
            }
            &Node::Pow([a, b]) => {
                let (da, db) = (d_children[0], d_children[1]);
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
            &Node::Call(f, a) => {
                let da = d_children[0];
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
                    // d|a| = sign(a) da: 0 at the kink a = 0 (the mean of the one-sided
                    // derivatives), NaN where a is NaN.
                    Func::Abs => self.sign(a),
                    // d sign(a) = 0, also at the jump (by convention).
                    Func::Sign => self.zero(),
                    // d floor(a) = 0 between the jumps, and by convention at them (the
                    // product with `da` below keeps a `da` that can be NaN).
                    Func::Floor => self.zero(),
                };
                self.product(&[outer, da])
            }
            &Node::Atan2([y, x]) => {
                // d atan2(y, x) = (x dy - y dx) / (x² + y²)
                let (dy, dx) = (d_children[0], d_children[1]);
                let a = self.mul(x, dy);
                let b = self.mul(y, dx);
                let num = self.sub(a, b);
                let x2 = self.powi(x, 2);
                let y2 = self.powi(y, 2);
                let den = self.add(x2, y2);
                self.div(num, den)
            }
            // d max(a, b) = ½(da + db) + ½ sign(a − b)(da − db): the larger operand's
            // derivative, the mean of both at a tie; d min the same with − before the sign.
            &Node::Max([a, b]) => self.select_derivative(a, b, d_children, 1.0),
            &Node::Min([a, b]) => self.select_derivative(a, b, d_children, -1.0),
        }
    }

    /// `½(da + db) + side · ½ sign(a − b)(da − db)` (`side` +1 for max, −1 for min).
    fn select_derivative(
        &mut self,
        a: ExprId,
        b: ExprId,
        d_children: &[ExprId],
        side: f64,
    ) -> ExprId {
        let (da, db) = (d_children[0], d_children[1]);
        if self.is_zero(da) && self.is_zero(db) {
            return self.zero();
        }
        let half = self.num(0.5);
        let sum = self.add(da, db);
        let mean = self.mul(half, sum);
        let gap = self.sub(a, b);
        let sign = self.sign(gap);
        let diff = self.sub(da, db);
        let factor = self.num(0.5 * side);
        let jump = self.product(&[factor, sign, diff]);
        self.add(mean, jump)
    }

    /// Forward-mode directional derivatives (tangents) of `outputs`: for each output `e`,
    /// `Σ_i ∂e/∂s_i · v_i` where `seeds` lists the pairs `(s_i, v_i)` (a symbol and the
    /// expression of its tangent, typically a fresh symbol). One pass over the DAG below the
    /// outputs, whatever the number of seeds: linear in the DAG size, where
    /// [`Arena::time_derivative`] (one [`Arena::diff`] per pair) is linear in the DAG size
    /// times the number of pairs. Mathematically the two agree; the expressions may differ.
    pub fn tangents(&mut self, outputs: &[ExprId], seeds: &[(SymbolId, ExprId)]) -> Vec<ExprId> {
        let seed_of: FxHashMap<SymbolId, ExprId> = seeds.iter().copied().collect();
        self.ensure_free_symbols(outputs);
        let touches = |arena: &Arena, e: ExprId| {
            arena
                .known_free_symbols(e)
                .iter()
                .any(|s| seed_of.contains_key(s))
        };
        // The nodes below the outputs that depend on a seeded symbol, children first.
        let order = self.reachable_where(outputs, |n| touches(self, n));
        // Tangents by node id, dense (zero where a node does not depend on a seed): a hash
        // map here cost a large part of the pass on million-node DAGs. Nodes created during
        // the pass are never looked up.
        let zero = self.zero();
        let mut tangent: Vec<ExprId> = vec![zero; self.len()];
        let mut d_children: Vec<ExprId> = Vec::new();
        for n in order {
            let node = self.node(n).clone();
            d_children.clear();
            d_children.extend(node.children().iter().map(|c| tangent[c.index()]));
            let d_var = match node {
                Node::Var(v) => seed_of.get(&v).copied().unwrap_or(zero),
                _ => zero,
            };
            tangent[n.index()] = self.chain_rule(n, &node, &d_children, d_var);
        }
        outputs.iter().map(|e| tangent[e.index()]).collect()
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
