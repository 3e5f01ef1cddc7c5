//! The hash-consed expression arena: node storage, interning, symbol table, free-symbol sets,
//! traversal, numeric evaluation and substitution. The simplifying constructors live in
//! `simplify.rs`, differentiation in `diff.rs`.

use std::collections::BTreeMap;
use std::fmt;

use std::hash::{Hash, Hasher};

use rustc_hash::FxHashMap;

use super::node::{ExprId, Func, Node, SymbolId};

/// Index of an interned, sorted set of symbols (the free symbols of a node).
type SetId = u32;

/// The free-symbol set of a node not computed yet ([`Arena::ensure_free_symbols`]). Sets are
/// computed on first use, not when a node is interned: most nodes of a large derivation (the
/// residual tangent of a 200-link chain, millions of nodes) are never asked, and merging their
/// operands' sets (hundreds of symbols each) was the largest single cost of building them.
/// Invariant: a node whose set is known has every descendant's set known.
const UNKNOWN_SET: SetId = SetId::MAX;

/// Nodes with more operands than this get their free-symbol set by one merge of all the
/// operands' sets, not by pairwise unions.
const MERGED_OPERANDS: usize = 8;

/// What the simplifier knows about a node's value, for every finite assignment of the
/// symbols it contains (computed once per node, from its children).
#[derive(Clone, Copy, Debug)]
struct Domain {
    /// Finite everywhere: see [`Arena::is_total`].
    total: bool,
    /// `≥ 0` wherever defined.
    nonnegative: bool,
    /// `> 0` wherever defined.
    positive: bool,
}

/// A hash-consed expression DAG.
///
/// Invariant: every child id of a node is smaller than the node's own id (children before
/// parents), so a forward loop over ids is a topological traversal. Interning uses a
/// `FxHashMap<Node, ExprId>` (rustc-hash: a multiply–rotate hash several times faster than
/// SipHash on the small integer keys here; the keys are not attacker-controlled, so DoS
/// resistance is not needed). Hash maps are only looked up, never iterated, so nothing
/// downstream depends on their order.
#[derive(Debug, Clone)]
pub struct Arena {
    nodes: Vec<Node>,
    /// Free-symbol set of each node, parallel to `nodes`.
    node_sets: Vec<SetId>,
    /// What is known about each node's value for every finite assignment of its symbols,
    /// parallel to `nodes` (see [`Domain`]).
    domains: Vec<Domain>,
    /// The hash-consing table: `(hash, id)` of every node, compared against `nodes[id]`.
    /// hashbrown's `HashTable` (rather than a map keyed by `Node`) keeps one copy of each node,
    /// so interning allocates once per node and dropping the arena frees each node once.
    memo: hashbrown::HashTable<(u64, ExprId)>,
    symbols: Vec<String>,
    symbol_ids: FxHashMap<String, SymbolId>,
    sets: Vec<Box<[SymbolId]>>,
    set_ids: FxHashMap<Box<[SymbolId]>, SetId>,
    union_memo: FxHashMap<(SetId, SetId), SetId>,
    pub(crate) diff_memo: FxHashMap<(ExprId, SymbolId), ExprId>,
    /// `−S` of each long sum `S` negated so far ([`Arena::neg`] distributes over its terms,
    /// `O(terms)` interning; the same sum is negated again and again in vector algebra).
    pub(crate) neg_memo: FxHashMap<ExprId, ExprId>,
    /// For a sum built by flattening smaller sums into it: the largest of them whose terms
    /// all survived unchanged (see [`Arena::sum_part`]). Recorded when the sum is first
    /// built; never changes the node or its value.
    pub(crate) sum_parts: FxHashMap<ExprId, ExprId>,
    /// Scratch for merging many operands' symbol sets ([`Arena::merge_sets`]): per symbol,
    /// the merge in which it was last taken. Grows with the symbol table; never shrinks.
    merge_marks: Vec<u32>,
    /// The current merge's mark (0 is never a mark, so a fresh entry is unmarked).
    merge_generation: u32,
    pub(crate) zero: ExprId,
    pub(crate) one: ExprId,
}

impl Default for Arena {
    fn default() -> Self {
        Self::new()
    }
}

impl Arena {
    /// An empty arena (holding only the constants 0 and 1).
    #[must_use]
    pub fn new() -> Self {
        let empty: Box<[SymbolId]> = Box::new([]);
        let mut set_ids = FxHashMap::default();
        set_ids.insert(empty.clone(), 0);
        let mut arena = Arena {
            nodes: Vec::new(),
            node_sets: Vec::new(),
            domains: Vec::new(),
            memo: hashbrown::HashTable::new(),
            symbols: Vec::new(),
            symbol_ids: FxHashMap::default(),
            sets: vec![empty],
            set_ids,
            union_memo: FxHashMap::default(),
            diff_memo: FxHashMap::default(),
            neg_memo: FxHashMap::default(),
            sum_parts: FxHashMap::default(),
            merge_marks: Vec::new(),
            merge_generation: 0,
            zero: ExprId(0),
            one: ExprId(0),
        };
        arena.zero = arena.intern(Node::Num(0.0));
        arena.one = arena.intern(Node::Num(1.0));
        arena
    }

    /// Interns `name`: the same name always gives the same id. Names are free-form.
    pub fn symbol(&mut self, name: &str) -> SymbolId {
        if let Some(&s) = self.symbol_ids.get(name) {
            return s;
        }
        let s = SymbolId(u32::try_from(self.symbols.len()).expect("more than 2^32 symbols"));
        self.symbols.push(name.to_owned());
        self.symbol_ids.insert(name.to_owned(), s);
        s
    }

    /// The name a symbol was interned with.
    #[must_use]
    pub fn symbol_name(&self, s: SymbolId) -> &str {
        &self.symbols[s.index()]
    }

    /// Number of interned symbols.
    #[must_use]
    pub fn symbol_count(&self) -> usize {
        self.symbols.len()
    }

    /// The expression consisting of the symbol `s`.
    pub fn var(&mut self, s: SymbolId) -> ExprId {
        self.intern(Node::Var(s))
    }

    /// A numeric constant. `-0.0` is stored as `0.0`; `v` should be finite (non-finite
    /// constants are stored, but the simplification rules assume finite values).
    pub fn num(&mut self, v: f64) -> ExprId {
        let v = if v == 0.0 { 0.0 } else { v };
        self.intern(Node::Num(v))
    }

    /// The constant 0.
    pub fn zero(&mut self) -> ExprId {
        self.zero
    }

    /// The constant 1.
    pub fn one(&mut self) -> ExprId {
        self.one
    }

    /// The node behind an id.
    #[must_use]
    pub fn node(&self, e: ExprId) -> &Node {
        &self.nodes[e.index()]
    }

    /// The value of `e` if it is a numeric constant.
    #[must_use]
    pub fn as_number(&self, e: ExprId) -> Option<f64> {
        match self.node(e) {
            Node::Num(v) => Some(*v),
            _ => None,
        }
    }

    /// Whether `e` is the constant 0.
    #[must_use]
    pub fn is_zero(&self, e: ExprId) -> bool {
        e == self.zero
    }

    /// Whether `e` is the constant 1.
    #[must_use]
    pub fn is_one(&self, e: ExprId) -> bool {
        e == self.one
    }

    /// The symbol if `e` is a bare symbol.
    #[must_use]
    pub fn as_symbol(&self, e: ExprId) -> Option<SymbolId> {
        match self.node(e) {
            Node::Var(s) => Some(*s),
            _ => None,
        }
    }

    /// Total number of nodes in the arena.
    #[must_use]
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false: a new arena already holds the constants 0 and 1.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Whether `e` contains the symbol `s` (O(log n): a binary search in the node's
    /// free-symbol set, computed on first use).
    #[must_use]
    pub fn depends_on(&mut self, e: ExprId, s: SymbolId) -> bool {
        self.free_symbols(e).binary_search(&s).is_ok()
    }

    /// The free symbols of `e`, sorted by id (computed on first use, with those of every node
    /// below `e`, then kept).
    #[must_use]
    pub fn free_symbols(&mut self, e: ExprId) -> &[SymbolId] {
        self.ensure_free_symbols(&[e]);
        self.known_free_symbols(e)
    }

    /// Computes the free-symbol sets of every node reachable from `roots` that has none yet,
    /// children first (iterative: any depth). Afterwards [`Arena::known_free_symbols`] may be
    /// used on all of them from `&self`.
    pub(crate) fn ensure_free_symbols(&mut self, roots: &[ExprId]) {
        // Unknown nodes only: below a known node everything is known (the invariant).
        let mut pending: Vec<ExprId> = Vec::new();
        let mut stack: Vec<ExprId> = (roots.iter().copied())
            .filter(|r| self.node_sets[r.index()] == UNKNOWN_SET)
            .collect();
        while let Some(n) = stack.pop() {
            if self.node_sets[n.index()] != UNKNOWN_SET {
                continue;
            }
            // Marked as being computed (0 is overwritten below, in id order).
            self.node_sets[n.index()] = 0;
            pending.push(n);
            for &c in self.nodes[n.index()].children() {
                if self.node_sets[c.index()] == UNKNOWN_SET {
                    stack.push(c);
                }
            }
        }
        // Children have smaller ids than their parents: ascending order is children first.
        pending.sort_unstable();
        for n in pending {
            let set = self.set_from_children(n);
            self.node_sets[n.index()] = set;
        }
    }

    /// The free symbols of `e`, which must have been computed
    /// ([`Arena::ensure_free_symbols`] on an expression containing `e`).
    pub(crate) fn known_free_symbols(&self, e: ExprId) -> &[SymbolId] {
        let set = self.node_sets[e.index()];
        debug_assert_ne!(set, UNKNOWN_SET, "free symbols of {e:?} not computed");
        &self.sets[set as usize]
    }

    /// A sum whose terms are all terms of the sum `e`, if `e` was built by flattening it into
    /// a larger sum (`ω_k = ω_{k−1} + θ̇_k` of a chain of revolute joints: the part of `ω_k`
    /// is `ω_{k−1}`). The simplifier flattens small sums into their parent (so that like
    /// terms meet and cancel); this keeps the structure it flattened, so that the program
    /// computes `e` as `part + (the other terms)`, and a part shared by several sums or used
    /// on its own once, instead of adding up all of `e`'s terms again (see `program.rs`).
    /// The canonical form and the value of `e` do not depend on it.
    #[must_use]
    pub fn sum_part(&self, e: ExprId) -> Option<ExprId> {
        self.sum_parts.get(&e).copied()
    }

    /// Whether `e` is finite (a real number) for **every** finite assignment of its symbols:
    /// it has no pole (`1/x`, `tan x`), no domain error (`sqrt`, `ln`, `powf` of a base that
    /// can be negative or zero) and no non-finite constant. Rounding overflow of finite
    /// real values is not a singularity (see `simplify.rs`). Only such operands may be
    /// dropped by a rewrite (`0·x → 0`, `x − x → 0`).
    #[must_use]
    pub fn is_total(&self, e: ExprId) -> bool {
        self.domains[e.index()].total
    }

    /// Whether `e` is `≥ 0` wherever it is defined.
    fn is_nonnegative(&self, e: ExprId) -> bool {
        self.domains[e.index()].nonnegative
    }

    /// Whether `e` is `> 0` wherever it is defined.
    pub(crate) fn is_positive(&self, e: ExprId) -> bool {
        self.domains[e.index()].positive
    }

    /// The [`Domain`] of a node from its children's (children are interned first).
    fn domain_of(&self, node: &Node) -> Domain {
        let all = |ids: &[ExprId], f: &dyn Fn(ExprId) -> bool| ids.iter().all(|&c| f(c));
        let total = |c: ExprId| self.is_total(c);
        let nonneg = |c: ExprId| self.is_nonnegative(c);
        let positive = |c: ExprId| self.is_positive(c);
        match node {
            Node::Num(v) => Domain {
                total: v.is_finite(),
                nonnegative: *v >= 0.0,
                positive: *v > 0.0,
            },
            Node::Var(_) => Domain {
                total: true,
                nonnegative: false,
                positive: false,
            },
            Node::Add(terms) => Domain {
                total: all(terms, &total),
                nonnegative: all(terms, &nonneg),
                positive: all(terms, &nonneg) && terms.iter().any(|&t| positive(t)),
            },
            Node::Mul(factors) => Domain {
                total: all(factors, &total),
                nonnegative: all(factors, &nonneg),
                positive: all(factors, &positive),
            },
            Node::Powi(b, n) => Domain {
                // A negative power is a pole wherever the base can be zero.
                total: total(*b) && (*n > 0 || positive(*b)),
                nonnegative: n % 2 == 0 || nonneg(*b),
                positive: positive(*b),
            },
            Node::Pow([b, e]) => Domain {
                // powf: NaN for a negative base, a pole at 0 for negative exponents.
                total: total(*b) && positive(*b) && total(*e),
                nonnegative: true,
                positive: positive(*b),
            },
            Node::Call(f, a) => {
                let a = *a;
                match f {
                    Func::Sin | Func::Cos => Domain {
                        total: total(a),
                        nonnegative: false,
                        positive: false,
                    },
                    Func::Tan => Domain {
                        total: false,
                        nonnegative: false,
                        positive: false,
                    },
                    Func::Abs => Domain {
                        total: total(a),
                        nonnegative: true,
                        positive: positive(a),
                    },
                    Func::Sign => Domain {
                        total: total(a),
                        nonnegative: nonneg(a),
                        positive: positive(a),
                    },
                    Func::Exp => Domain {
                        total: total(a),
                        nonnegative: true,
                        positive: true,
                    },
                    Func::Sqrt => Domain {
                        total: total(a) && nonneg(a),
                        nonnegative: true,
                        positive: positive(a),
                    },
                    Func::Ln => Domain {
                        total: total(a) && positive(a),
                        nonnegative: false,
                        positive: false,
                    },
                    // floor(x) ≥ 0 iff x ≥ 0; floor(0.5) = 0, so never known positive.
                    Func::Floor => Domain {
                        total: total(a),
                        nonnegative: nonneg(a),
                        positive: false,
                    },
                }
            }
            // `f64::atan2` is finite for all finite arguments (0 at the origin).
            Node::Atan2(ab) => Domain {
                total: all(ab, &total),
                nonnegative: false,
                positive: false,
            },
            // Finite operands give a finite result; the larger is ≥ 0 if either is.
            Node::Max(ab) => Domain {
                total: all(ab, &total),
                nonnegative: ab.iter().any(|&c| nonneg(c)),
                positive: ab.iter().any(|&c| positive(c)),
            },
            Node::Min(ab) => Domain {
                total: all(ab, &total),
                nonnegative: all(ab, &nonneg),
                positive: all(ab, &positive),
            },
        }
    }

    /// Stores `node` (already in canonical form) unless an equal node exists; returns its id.
    pub(crate) fn intern(&mut self, node: Node) -> ExprId {
        let hash = {
            let mut hasher = rustc_hash::FxHasher::default();
            node.hash(&mut hasher);
            hasher.finish()
        };
        let nodes = &self.nodes;
        if let Some(&(_, id)) = self
            .memo
            .find(hash, |&(h, id)| h == hash && nodes[id.index()] == node)
        {
            return id;
        }
        let id = ExprId(u32::try_from(self.nodes.len()).expect("more than 2^32 nodes"));
        debug_assert!(
            node.children().iter().all(|c| *c < id),
            "children must precede their parent"
        );
        let set = match &node {
            Node::Var(s) => self.intern_set(Box::new([*s])),
            _ if node.children().is_empty() => 0,
            _ => UNKNOWN_SET,
        };
        let domain = self.domain_of(&node);
        self.nodes.push(node);
        self.node_sets.push(set);
        self.domains.push(domain);
        self.memo.insert_unique(hash, (hash, id), |&(h, _)| h);
        id
    }

    /// The free-symbol set of `n` from its children's, which are known.
    fn set_from_children(&mut self, n: ExprId) -> SetId {
        let children = self.nodes[n.index()].children();
        // Many operands (a sum over every body): one merge of all their sets. Pairwise unions
        // would intern every intermediate set, `O(k²)` symbols for `k` operands with distinct
        // symbols (the potential energy of 10 000 bodies). Few operands keep the memoised
        // pairwise unions (cheap when the same pair recurs).
        if children.len() > MERGED_OPERANDS {
            let mut operand_sets: Vec<SetId> = (children.iter())
                .map(|c| self.node_sets[c.index()])
                .filter(|&cs| cs != 0)
                .collect();
            self.merge_sets(&mut operand_sets)
        } else {
            let operand_sets: Vec<SetId> =
                children.iter().map(|c| self.node_sets[c.index()]).collect();
            let mut set = 0;
            for cs in operand_sets {
                set = self.union(set, cs);
            }
            set
        }
    }

    /// The union of many symbol sets in one pass: each distinct set once, each symbol taken the
    /// first time it is seen (a mark per symbol instead of a search), then one sort of the
    /// distinct symbols. Concatenating the operands' sets and sorting them all was
    /// `O(k s log(k s))` for `k` operands sharing `s` symbols, most of the time of a 200-link
    /// chain's derivation (the tangents' long sums, each operand depending on most
    /// coordinates); this is `O(k log k + k s + d log d)` for `d` distinct symbols.
    fn merge_sets(&mut self, operand_sets: &mut Vec<SetId>) -> SetId {
        operand_sets.sort_unstable();
        operand_sets.dedup();
        match operand_sets.as_slice() {
            [] => return 0,
            [only] => return *only,
            _ => {}
        }
        self.merge_generation = match self.merge_generation.checked_add(1) {
            Some(g) => g,
            None => {
                // After 2^32 − 1 merges: forget every mark and start again at 1.
                self.merge_marks.iter_mut().for_each(|m| *m = 0);
                1
            }
        };
        let generation = self.merge_generation;
        if self.merge_marks.len() < self.symbols.len() {
            self.merge_marks.resize(self.symbols.len(), 0);
        }
        // The largest set first: when the union adds nothing to it (nested sets, as along a
        // chain), it is the result, found without hashing the merged set again.
        let largest = operand_sets
            .iter()
            .copied()
            .max_by_key(|&cs| (self.sets[cs as usize].len(), std::cmp::Reverse(cs)))
            .unwrap_or(0);
        let mut merged: Vec<SymbolId> = Vec::new();
        for &cs in std::iter::once(&largest).chain(operand_sets.iter().filter(|&&cs| cs != largest))
        {
            for &symbol in self.sets[cs as usize].iter() {
                let mark = &mut self.merge_marks[symbol.0 as usize];
                if *mark != generation {
                    *mark = generation;
                    merged.push(symbol);
                }
            }
        }
        if merged.len() == self.sets[largest as usize].len() {
            return largest;
        }
        merged.sort_unstable();
        self.intern_set(merged.into_boxed_slice())
    }

    fn intern_set(&mut self, set: Box<[SymbolId]>) -> SetId {
        if let Some(&id) = self.set_ids.get(&set) {
            return id;
        }
        let id = SetId::try_from(self.sets.len()).expect("more than 2^32 symbol sets");
        self.sets.push(set.clone());
        self.set_ids.insert(set, id);
        id
    }

    fn union(&mut self, a: SetId, b: SetId) -> SetId {
        if a == b || b == 0 {
            return a;
        }
        if a == 0 {
            return b;
        }
        let key = (a.min(b), a.max(b));
        if let Some(&u) = self.union_memo.get(&key) {
            return u;
        }
        let (x, y) = (&self.sets[a as usize], &self.sets[b as usize]);
        let mut merged = Vec::with_capacity(x.len() + y.len());
        let (mut i, mut j) = (0, 0);
        while i < x.len() && j < y.len() {
            match x[i].cmp(&y[j]) {
                std::cmp::Ordering::Less => {
                    merged.push(x[i]);
                    i += 1;
                }
                std::cmp::Ordering::Greater => {
                    merged.push(y[j]);
                    j += 1;
                }
                std::cmp::Ordering::Equal => {
                    merged.push(x[i]);
                    i += 1;
                    j += 1;
                }
            }
        }
        merged.extend_from_slice(&x[i..]);
        merged.extend_from_slice(&y[j..]);
        let u = if merged.len() == x.len() {
            a
        } else if merged.len() == y.len() {
            b
        } else {
            self.intern_set(merged.into_boxed_slice())
        };
        self.union_memo.insert(key, u);
        u
    }

    /// All nodes reachable from `roots` (including them), sorted by id, i.e. children first.
    /// Iterative: safe on arbitrarily deep DAGs.
    #[must_use]
    pub fn reachable(&self, roots: &[ExprId]) -> Vec<ExprId> {
        self.reachable_where(roots, |_| true)
    }

    /// Like [`Arena::reachable`], but does not descend into (nor return) nodes for which
    /// `keep` is false.
    pub(crate) fn reachable_where(
        &self,
        roots: &[ExprId],
        keep: impl Fn(ExprId) -> bool,
    ) -> Vec<ExprId> {
        // A dense flag per node, not a hash set: large DAGs (millions of nodes) are visited
        // several times per model, and the hash set's probing dominated.
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<ExprId> = roots.to_vec();
        let mut out = Vec::new();
        while let Some(n) = stack.pop() {
            if seen[n.index()] || !keep(n) {
                continue;
            }
            seen[n.index()] = true;
            out.push(n);
            stack.extend_from_slice(self.node(n).children());
        }
        out.sort_unstable();
        out
    }

    /// Number of distinct nodes reachable from `roots` (the DAG size of these expressions).
    #[must_use]
    pub fn dag_size(&self, roots: &[ExprId]) -> usize {
        self.reachable(roots).len()
    }

    /// Evaluates `e` numerically; `value` gives the value of each symbol. Each distinct
    /// subexpression is evaluated once, with plain `f64` arithmetic (a product's factors
    /// with negative powers are collected into one denominator and divided once). Agrees
    /// with [`Program::eval`](super::Program::eval) to rounding (the operation order
    /// differs; see the module docs, "Arithmetic").
    #[must_use]
    pub fn eval(&self, e: ExprId, value: &dyn Fn(SymbolId) -> f64) -> f64 {
        let order = self.reachable(&[e]);
        let mut slot: FxHashMap<ExprId, f64> = FxHashMap::default();
        slot.reserve(order.len());
        for &n in &order {
            let v = self.eval_node(n, &|c| slot[&c], value);
            slot.insert(n, v);
        }
        slot[&e]
    }

    /// Evaluates one node given the values of its children.
    pub(crate) fn eval_node(
        &self,
        n: ExprId,
        child: &dyn Fn(ExprId) -> f64,
        value: &dyn Fn(SymbolId) -> f64,
    ) -> f64 {
        match self.node(n) {
            Node::Num(v) => *v,
            Node::Var(s) => value(*s),
            Node::Add(terms) => terms.iter().map(|t| child(*t)).fold(0.0, |a, b| a + b),
            Node::Mul(factors) => {
                let mut num = 1.0;
                let mut den: Option<f64> = None;
                for &f in factors.iter() {
                    match self.node(f) {
                        Node::Powi(b, k) if *k < 0 => {
                            let d = if *k == -1 {
                                child(*b)
                            } else {
                                child(*b).powi(-*k)
                            };
                            den = Some(den.map_or(d, |x| x * d));
                        }
                        _ => num *= child(f),
                    }
                }
                match den {
                    Some(d) => num / d,
                    None => num,
                }
            }
            Node::Powi(b, k) => {
                if *k < 0 {
                    let d = if *k == -1 {
                        child(*b)
                    } else {
                        child(*b).powi(-*k)
                    };
                    1.0 / d
                } else {
                    child(*b).powi(*k)
                }
            }
            Node::Pow([a, b]) => libm::pow(child(*a), child(*b)),
            Node::Call(f, a) => f.apply(child(*a)),
            Node::Atan2([y, x]) => libm::atan2(child(*y), child(*x)),
            Node::Max([a, b]) => mbs_spec::piecewise::max(child(*a), child(*b)),
            Node::Min([a, b]) => mbs_spec::piecewise::min(child(*a), child(*b)),
        }
    }

    /// Replaces symbols by expressions everywhere in `e` and re-simplifies the result.
    /// Subexpressions free of the substituted symbols are reused unchanged.
    pub fn substitute(&mut self, e: ExprId, map: &BTreeMap<SymbolId, ExprId>) -> ExprId {
        if map.is_empty() {
            return e;
        }
        // Whether `n` holds a substituted symbol: the smaller of its free symbols and the
        // map is the one walked, so that substituting all N coordinates of a model into each
        // of its N frame positions is not N² lookups.
        self.ensure_free_symbols(&[e]);
        let touched = |arena: &Arena, n: ExprId| {
            let set = arena.known_free_symbols(n);
            if set.len() <= map.len() {
                set.iter().any(|s| map.contains_key(s))
            } else {
                map.keys().any(|k| set.binary_search(k).is_ok())
            }
        };
        let order = self.reachable_where(&[e], |n| touched(self, n));
        let mut new: FxHashMap<ExprId, ExprId> = FxHashMap::default();
        for n in order {
            let get = |c: ExprId| *new.get(&c).unwrap_or(&c);
            let node = self.node(n).clone();
            let r = match node {
                Node::Var(s) => *map.get(&s).unwrap_or(&n),
                other => self.rebuild(&other, &get),
            };
            new.insert(n, r);
        }
        *new.get(&e).unwrap_or(&e)
    }

    /// Rebuilds `node` with each child mapped by `child`, through the simplifying constructors.
    pub(crate) fn rebuild(&mut self, node: &Node, child: &dyn Fn(ExprId) -> ExprId) -> ExprId {
        match node {
            Node::Num(v) => self.num(*v),
            Node::Var(s) => self.var(*s),
            Node::Add(terms) => {
                let t: Vec<ExprId> = terms.iter().map(|c| child(*c)).collect();
                self.sum(&t)
            }
            Node::Mul(factors) => {
                let f: Vec<ExprId> = factors.iter().map(|c| child(*c)).collect();
                self.product(&f)
            }
            Node::Powi(b, k) => self.powi(child(*b), *k),
            Node::Pow([a, b]) => self.pow(child(*a), child(*b)),
            Node::Call(f, a) => self.call(*f, child(*a)),
            Node::Atan2([y, x]) => self.atan2(child(*y), child(*x)),
            Node::Max([a, b]) => self.max(child(*a), child(*b)),
            Node::Min([a, b]) => self.min(child(*a), child(*b)),
        }
    }

    /// A value that formats `e` as an infix expression (the tree, with shared subexpressions
    /// repeated — meant for small expressions in tests and docs).
    #[must_use]
    pub fn display(&self, e: ExprId) -> Display<'_> {
        Display { arena: self, e }
    }
}

/// Infix formatting of one expression; see [`Arena::display`].
#[derive(Debug)]
pub struct Display<'a> {
    arena: &'a Arena,
    e: ExprId,
}

impl fmt::Display for Display<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Precedence: 1 sum, 2 product, 3 unary minus / power, 4 atom. Built bottom-up over
        // the topological order, so no recursion.
        let a = self.arena;
        let order = a.reachable(&[self.e]);
        let mut text: FxHashMap<ExprId, (String, u8)> = FxHashMap::default();
        for &n in &order {
            let wrap = |c: ExprId, min: u8| {
                let (s, p) = &text[&c];
                if *p < min {
                    format!("({s})")
                } else {
                    s.clone()
                }
            };
            let entry = match a.node(n) {
                Node::Num(v) => (format!("{v:?}"), if *v < 0.0 { 3 } else { 4 }),
                Node::Var(s) => (a.symbol_name(*s).to_owned(), 4),
                Node::Add(terms) => {
                    let mut s = String::new();
                    for (i, t) in terms.iter().enumerate() {
                        let body = wrap(*t, 2);
                        match body.strip_prefix('-') {
                            Some(rest) if i > 0 => {
                                s.push_str(" - ");
                                s.push_str(rest);
                            }
                            _ => {
                                if i > 0 {
                                    s.push_str(" + ");
                                }
                                s.push_str(&body);
                            }
                        }
                    }
                    (s, 1)
                }
                Node::Mul(factors) => {
                    let parts: Vec<String> = factors.iter().map(|c| wrap(*c, 3)).collect();
                    (parts.join("*"), 2)
                }
                Node::Powi(b, k) => (format!("{}^{k}", wrap(*b, 4)), 3),
                Node::Pow([b, x]) => (format!("{}^{}", wrap(*b, 4), wrap(*x, 4)), 3),
                Node::Call(func, x) => (format!("{}({})", func.method_name(), text[x].0), 4),
                Node::Atan2([y, x]) => (format!("atan2({}, {})", text[y].0, text[x].0), 4),
                Node::Max([a, b]) => (format!("max({}, {})", text[a].0, text[b].0), 4),
                Node::Min([a, b]) => (format!("min({}, {})", text[a].0, text[b].0), 4),
            };
            text.insert(n, entry);
        }
        f.write_str(&text[&self.e].0)
    }
}

/// Convenience: the `Func` of a call node, if `e` is one.
impl Arena {
    /// The function and argument if `e` is an elementary-function call.
    #[must_use]
    pub fn as_call(&self, e: ExprId) -> Option<(Func, ExprId)> {
        match self.node(e) {
            Node::Call(f, a) => Some((*f, *a)),
            _ => None,
        }
    }
}
