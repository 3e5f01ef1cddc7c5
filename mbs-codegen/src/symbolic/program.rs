//! Common-subexpression elimination: turns a set of output expressions into an ordered
//! straight-line [`Program`] of temporaries, with operation counts before and after.
//!
//! The arena is hash-consed, so equal subexpressions already share one node; CSE here means
//! deciding which shared nodes become named temporaries (every non-leaf node used more than
//! once, or whose inline expression would nest deeper than [`MAX_INLINE_DEPTH`]), and
//! inlining the rest into their single user. Temporaries appear in increasing node id, i.e.
//! children first, so the program order is deterministic.

use std::fmt;

use super::arena::Arena;
use super::node::{ExprId, Func, Node, SymbolId};

/// Inline expressions nest at most this deep; a deeper node becomes a temporary (keeps the
/// emitted code readable and the evaluator's recursion bounded).
pub const MAX_INLINE_DEPTH: u32 = 8;

/// Numbers of floating-point operations, by kind.
///
/// Conventions: an n-ary sum costs `n − 1` adds (subtractions count as adds); a product of
/// `n` factors costs `n − 1` muls; each division (also `1/x`) one div; negation is free;
/// `powi`, `powf`, `exp`, `ln` and `abs` count as `other`; `sin`, `cos`, `tan`, `atan2` as
/// `trig`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCounts {
    /// Additions and subtractions.
    pub add: u64,
    /// Multiplications.
    pub mul: u64,
    /// Divisions.
    pub div: u64,
    /// Square roots.
    pub sqrt: u64,
    /// `sin`, `cos`, `tan`, `atan2` calls.
    pub trig: u64,
    /// `powi`, `powf`, `exp`, `ln`, `abs` calls.
    pub other: u64,
}

impl OpCounts {
    /// Sum of all kinds (saturating).
    #[must_use]
    pub fn total(&self) -> u64 {
        self.add
            .saturating_add(self.mul)
            .saturating_add(self.div)
            .saturating_add(self.sqrt)
            .saturating_add(self.trig)
            .saturating_add(self.other)
    }

    fn plus_scaled(&mut self, o: &OpCounts, m: u64) {
        self.add = self.add.saturating_add(o.add.saturating_mul(m));
        self.mul = self.mul.saturating_add(o.mul.saturating_mul(m));
        self.div = self.div.saturating_add(o.div.saturating_mul(m));
        self.sqrt = self.sqrt.saturating_add(o.sqrt.saturating_mul(m));
        self.trig = self.trig.saturating_add(o.trig.saturating_mul(m));
        self.other = self.other.saturating_add(o.other.saturating_mul(m));
    }

    fn count_func(&mut self, f: Func) {
        match f {
            Func::Sqrt => self.sqrt += 1,
            Func::Sin | Func::Cos | Func::Tan => self.trig += 1,
            Func::Exp | Func::Ln | Func::Abs | Func::Sign | Func::Floor => self.other += 1,
        }
    }
}

impl fmt::Display for OpCounts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ops (add {}, mul {}, div {}, sqrt {}, trig {}, other {})",
            self.total(),
            self.add,
            self.mul,
            self.div,
            self.sqrt,
            self.trig,
            self.other
        )
    }
}

/// An expression of the straight-line program: leaves, temporaries, and operations in the
/// form they are emitted.
#[derive(Clone, Debug)]
pub(crate) enum PExpr {
    /// A numeric literal.
    Num(f64),
    /// A symbol, bound by the caller.
    Sym(SymbolId),
    /// A temporary `t{i}` defined earlier.
    Temp(u32),
    /// `±a ± b ± …`; `true` marks a subtracted item. The first item is subtracted only if
    /// all are.
    Sum(Vec<(bool, PExpr)>),
    /// `±(n₀ · n₁ · …) / (d₀ · d₁ · …)`; an empty numerator is `1`.
    Prod {
        neg: bool,
        num: Vec<PExpr>,
        den: Vec<PExpr>,
    },
    /// `base.powi(k)`, `k ≥ 2`.
    Powi(Box<PExpr>, i32),
    /// `arg.f()`.
    Call(Func, Box<PExpr>),
    /// `base.powf(exponent)`.
    Pow(Box<PExpr>, Box<PExpr>),
    /// `y.atan2(x)`.
    Atan2(Box<PExpr>, Box<PExpr>),
    /// `max(a, b)` (a free function under `PIECEWISE_PATH`).
    Max(Box<PExpr>, Box<PExpr>),
    /// `min(a, b)` (a free function under `PIECEWISE_PATH`).
    Min(Box<PExpr>, Box<PExpr>),
}

impl PExpr {
    fn depth(&self) -> u32 {
        match self {
            PExpr::Num(_) | PExpr::Sym(_) | PExpr::Temp(_) => 0,
            PExpr::Sum(items) => 1 + items.iter().map(|(_, e)| e.depth()).max().unwrap_or(0),
            PExpr::Prod { num, den, .. } => {
                1 + num.iter().chain(den).map(PExpr::depth).max().unwrap_or(0)
            }
            PExpr::Powi(a, _) | PExpr::Call(_, a) => 1 + a.depth(),
            PExpr::Pow(a, b) | PExpr::Atan2(a, b) | PExpr::Max(a, b) | PExpr::Min(a, b) => {
                1 + a.depth().max(b.depth())
            }
        }
    }

    pub(crate) fn eval(&self, temps: &[f64], value: &dyn Fn(SymbolId) -> f64) -> f64 {
        match self {
            PExpr::Num(v) => *v,
            PExpr::Sym(s) => value(*s),
            PExpr::Temp(t) => temps[*t as usize],
            PExpr::Sum(items) => {
                let mut acc = 0.0;
                for (i, (negated, e)) in items.iter().enumerate() {
                    let v = e.eval(temps, value);
                    acc = match (i, negated) {
                        (0, false) => v,
                        (0, true) => -v,
                        (_, false) => acc + v,
                        (_, true) => acc - v,
                    };
                }
                acc
            }
            PExpr::Prod { neg, num, den } => {
                let mut n = match num.first() {
                    Some(first) => first.eval(temps, value),
                    None => 1.0,
                };
                for e in num.iter().skip(1) {
                    n *= e.eval(temps, value);
                }
                if *neg {
                    n = -n;
                }
                if let Some(first) = den.first() {
                    let mut d = first.eval(temps, value);
                    for e in den.iter().skip(1) {
                        d *= e.eval(temps, value);
                    }
                    n / d
                } else {
                    n
                }
            }
            PExpr::Powi(a, k) => a.eval(temps, value).powi(*k),
            PExpr::Call(f, a) => f.apply(a.eval(temps, value)),
            PExpr::Pow(a, b) => libm::pow(a.eval(temps, value), b.eval(temps, value)),
            PExpr::Atan2(y, x) => libm::atan2(y.eval(temps, value), x.eval(temps, value)),
            PExpr::Max(a, b) => {
                mbs_spec::piecewise::max(a.eval(temps, value), b.eval(temps, value))
            }
            PExpr::Min(a, b) => {
                mbs_spec::piecewise::min(a.eval(temps, value), b.eval(temps, value))
            }
        }
    }

    fn count(&self, c: &mut OpCounts) {
        match self {
            PExpr::Num(_) | PExpr::Sym(_) | PExpr::Temp(_) => {}
            PExpr::Sum(items) => {
                c.add += items.len().saturating_sub(1) as u64;
                items.iter().for_each(|(_, e)| e.count(c));
            }
            PExpr::Prod { num, den, .. } => {
                c.mul += num.len().saturating_sub(1) as u64 + den.len().saturating_sub(1) as u64;
                if !den.is_empty() {
                    c.div += 1;
                }
                num.iter().chain(den).for_each(|e| e.count(c));
            }
            PExpr::Powi(a, _) => {
                c.other += 1;
                a.count(c);
            }
            PExpr::Call(f, a) => {
                c.count_func(*f);
                a.count(c);
            }
            PExpr::Pow(a, b) | PExpr::Max(a, b) | PExpr::Min(a, b) => {
                c.other += 1;
                a.count(c);
                b.count(c);
            }
            PExpr::Atan2(y, x) => {
                c.trig += 1;
                y.count(c);
                x.count(c);
            }
        }
    }
}

/// An ordered straight-line program: temporaries `t0, t1, …` (each defined once, before its
/// first use) and one expression per output, computing all outputs together.
#[derive(Clone, Debug)]
pub struct Program {
    /// `temps[i]` defines `t{i}`.
    pub(crate) temps: Vec<PExpr>,
    pub(crate) outputs: Vec<PExpr>,
    before: OpCounts,
    /// Path of a `fn(f64) -> (f64, f64)` returning `(sin x, cos x)`, used for temporaries that
    /// are the sine and the cosine of the same operand ([`Program::pair_sin_cos`]).
    pub(crate) sin_cos: Option<String>,
}

/// Operations of one arena node evaluated on its own (children as values).
fn node_ops(arena: &Arena, n: ExprId) -> OpCounts {
    let mut c = OpCounts::default();
    match arena.node(n) {
        Node::Num(_) | Node::Var(_) => {}
        Node::Add(t) => c.add = t.len() as u64 - 1,
        Node::Mul(f) => {
            let sign_only = arena.as_number(f[0]) == Some(-1.0);
            c.mul = f.len() as u64 - 1 - u64::from(sign_only);
        }
        Node::Powi(_, k) => {
            if *k < 0 {
                c.div = 1;
            }
            if k.unsigned_abs() >= 2 {
                c.other = 1;
            }
        }
        Node::Pow(_) | Node::Max(_) | Node::Min(_) => c.other = 1,
        Node::Call(f, _) => c.count_func(*f),
        Node::Atan2(_) => c.trig = 1,
    }
    c
}

impl Program {
    /// Emit temporaries that are the sine and the cosine of the same operand as one call
    /// `let (ts, tc) = {path}(x);` of a function returning `(sin x, cos x)` (e.g.
    /// `::mbs_runtime::math::sin_cos`), instead of `x.sin()` and `x.cos()`. The operation counts
    /// still count two trigonometric functions.
    pub fn pair_sin_cos(&mut self, path: &str) {
        self.sin_cos = Some(path.to_owned());
    }

    /// For each temporary, its partner if it is `sin x` or `cos x` and the other one is a
    /// temporary too: `(sine temp, cosine temp)`, keyed by both temps.
    pub(crate) fn sin_cos_pairs(&self) -> Vec<Option<(usize, usize)>> {
        fn leaf_key(e: &PExpr) -> Option<(u8, u64)> {
            match e {
                PExpr::Sym(s) => Some((0, u64::from(s.0))),
                PExpr::Temp(t) => Some((1, u64::from(*t))),
                _ => None,
            }
        }
        let mut pairs = vec![None; self.temps.len()];
        if self.sin_cos.is_none() {
            return pairs;
        }
        let mut sines: Vec<((u8, u64), usize)> = Vec::new();
        let mut cosines: Vec<((u8, u64), usize)> = Vec::new();
        for (i, e) in self.temps.iter().enumerate() {
            if let PExpr::Call(f, a) = e {
                match (f, leaf_key(a)) {
                    (Func::Sin, Some(k)) => sines.push((k, i)),
                    (Func::Cos, Some(k)) => cosines.push((k, i)),
                    _ => {}
                }
            }
        }
        for &(key, s) in &sines {
            if let Some(&(_, c)) = cosines.iter().find(|(k, _)| *k == key) {
                pairs[s] = Some((s, c));
                pairs[c] = Some((s, c));
            }
        }
        pairs
    }

    /// Builds the program computing `outputs` (CSE over all of them together).
    #[must_use]
    pub fn new(arena: &Arena, outputs: &[ExprId]) -> Program {
        // The nodes to compute, children first, and the sums computed as `part + the other
        // terms` (see `Arena::sum_part`), by position in `order`.
        let (order, parted) = operand_order(arena, outputs);
        // Position of each node in `order`, indexed densely by node id (a hash map here cost
        // more than the rest of the CSE on million-node programs).
        let mut pos = Positions(vec![u32::MAX; arena.len()]);
        for (i, n) in order.iter().enumerate() {
            pos.0[n.index()] = u32::try_from(i).expect("more than 2^32 nodes");
        }
        let pos = &pos;
        let operands = |i: usize, n: ExprId| -> &[ExprId] {
            match &parted[i] {
                Some(list) => list,
                None => arena.node(n).children(),
            }
        };
        let mut uses = vec![0u32; order.len()];
        for (i, &n) in order.iter().enumerate() {
            for c in operands(i, n) {
                uses[pos.at(*c)] += 1;
            }
        }
        for o in outputs {
            uses[pos.at(*o)] += 1;
        }

        // Tree operation counts: multiplicity of each node = number of paths from outputs.
        let mut mult = vec![0u64; order.len()];
        for o in outputs {
            mult[pos.at(*o)] += 1;
        }
        let mut before = OpCounts::default();
        for (i, &n) in order.iter().enumerate().rev() {
            let m = mult[i];
            before.plus_scaled(&node_ops(arena, n), m);
            for c in arena.node(n).children() {
                let j = pos.at(*c);
                mult[j] = mult[j].saturating_add(m);
            }
        }

        let mut temp_of: Vec<Option<u32>> = vec![None; order.len()];
        let mut inline: Vec<Option<PExpr>> = vec![None; order.len()];
        let mut temps: Vec<PExpr> = Vec::new();
        for (i, &n) in order.iter().enumerate() {
            if matches!(arena.node(n), Node::Num(_) | Node::Var(_)) {
                continue;
            }
            let e = build(arena, n, operands(i, n), &mut |c| {
                take(arena, c, pos, &temp_of, &mut inline)
            });
            if uses[i] > 1 || e.depth() > MAX_INLINE_DEPTH {
                temp_of[i] = Some(u32::try_from(temps.len()).expect("more than 2^32 temporaries"));
                temps.push(e);
            } else {
                inline[i] = Some(e);
            }
        }
        let outputs = outputs
            .iter()
            .map(|o| take(arena, *o, pos, &temp_of, &mut inline))
            .collect();
        Program {
            temps,
            outputs,
            before,
            sin_cos: None,
        }
    }

    /// Operation counts of the outputs evaluated as trees, i.e. without any sharing (a
    /// subexpression used k times counts k times). Computed with memoised path
    /// multiplicities in linear time, saturating at `u64::MAX`.
    #[must_use]
    pub fn op_counts_before(&self) -> OpCounts {
        self.before
    }

    /// Operation counts of the program as emitted (each temporary computed once).
    #[must_use]
    pub fn op_counts_after(&self) -> OpCounts {
        let mut c = OpCounts::default();
        self.temps
            .iter()
            .chain(&self.outputs)
            .for_each(|e| e.count(&mut c));
        c
    }

    /// Number of temporaries.
    #[must_use]
    pub fn temp_count(&self) -> usize {
        self.temps.len()
    }

    /// Number of outputs.
    #[must_use]
    pub fn output_count(&self) -> usize {
        self.outputs.len()
    }

    /// Runs the program with the same operations, in the same order, as the emitted code
    /// (bit-identical results); `out` receives one value per output (`out.len()` must equal
    /// the output count). Differs from [`Arena::eval`] only by rounding: e.g. a reciprocal
    /// `1/x` used several times is one temporary multiplied into its users, where
    /// [`Arena::eval`] divides by `x` in each.
    pub fn eval(&self, value: &dyn Fn(SymbolId) -> f64, out: &mut [f64]) {
        assert_eq!(out.len(), self.outputs.len(), "one slot per output");
        let mut t = Vec::with_capacity(self.temps.len());
        for e in &self.temps {
            let v = e.eval(&t, value);
            t.push(v);
        }
        for (o, e) in out.iter_mut().zip(&self.outputs) {
            *o = e.eval(&t, value);
        }
    }
}

/// The position of each node of a program in its topological order, by node id.
struct Positions(Vec<u32>);

impl Positions {
    /// The position of `e`, which must be reachable.
    fn at(&self, e: ExprId) -> usize {
        let i = self.0[e.index()];
        debug_assert!(i != u32::MAX, "node {e:?} is not in the program");
        i as usize
    }
}

/// The operands of a node as the program computes it, where they differ from its children.
type Operands = Option<Box<[ExprId]>>;

/// The nodes a program for `outputs` computes, sorted by id (children first), and for each
/// of them (by position) its operands as computed if they differ from its children: a sum
/// with a [`Arena::sum_part`] is computed as the part, then the terms not in the part.
///
/// This never costs additions: along a chain of parts `S ⊃ P₁ ⊃ P₂ ⊃ …` that nothing else
/// uses, `S = P₁ + (S∖P₁)`, `P₁ = P₂ + (P₁∖P₂)`, … add up to `|S| − 1` additions, as the flat
/// sum does; and every part that is also used elsewhere (`ω_{k−1}` in `ω_k = ω_{k−1} + θ̇_k`
/// and in the velocities of link `k − 1`), or is the part of several sums, is computed once,
/// saving `|P| − 1` additions per further use. So a chain's accumulated sums (angular
/// velocities, positions, subtree wrenches) cost one addition per link instead of growing
/// with the depth up to the simplifier's flattening limit. The value is the same sum, added
/// up in another order (rounding only); every original node stays computed, because a
/// part's own operands cover the terms it replaces.
fn operand_order(arena: &Arena, outputs: &[ExprId]) -> (Vec<ExprId>, Vec<Operands>) {
    let mut seen = vec![false; arena.len()];
    let mut stack: Vec<ExprId> = outputs.to_vec();
    let mut order = Vec::new();
    let mut lists: Vec<(ExprId, Box<[ExprId]>)> = Vec::new();
    let mut part_terms: Vec<ExprId> = Vec::new();
    while let Some(n) = stack.pop() {
        if seen[n.index()] {
            continue;
        }
        seen[n.index()] = true;
        order.push(n);
        if let (Node::Add(terms), Some(part)) = (arena.node(n), arena.sum_part(n)) {
            part_terms.clear();
            part_terms.extend_from_slice(arena.node(part).children());
            part_terms.sort_unstable();
            let mut list = Vec::with_capacity(terms.len() + 1 - part_terms.len());
            list.push(part);
            list.extend(
                terms
                    .iter()
                    .filter(|t| part_terms.binary_search(t).is_err())
                    .copied(),
            );
            stack.extend_from_slice(&list);
            lists.push((n, list.into_boxed_slice()));
        } else {
            stack.extend_from_slice(arena.node(n).children());
        }
    }
    order.sort_unstable();
    let mut parted: Vec<Operands> = vec![None; order.len()];
    for (n, list) in lists {
        let i = order
            .binary_search(&n)
            .expect("listed nodes are in the order");
        parted[i] = Some(list);
    }
    (order, parted)
}

/// The expression referring to node `c` from its parent: its temporary, its leaf value, or
/// its inline expression (moved out: an inlined node has exactly one use).
fn take(
    arena: &Arena,
    c: ExprId,
    pos: &Positions,
    temp_of: &[Option<u32>],
    inline: &mut [Option<PExpr>],
) -> PExpr {
    match arena.node(c) {
        Node::Num(v) => PExpr::Num(*v),
        Node::Var(s) => PExpr::Sym(*s),
        _ => {
            let i = pos.at(c);
            match temp_of[i] {
                Some(t) => PExpr::Temp(t),
                None => inline[i]
                    .take()
                    .expect("an inlined node has exactly one use"),
            }
        }
    }
}

/// Builds the emitted form of node `n` from its operands' references; `operands` are the
/// node's children, except for a sum computed from its part (see [`parted_sums`]).
fn build(
    arena: &Arena,
    n: ExprId,
    operands: &[ExprId],
    child: &mut dyn FnMut(ExprId) -> PExpr,
) -> PExpr {
    match arena.node(n) {
        Node::Num(v) => PExpr::Num(*v),
        Node::Var(s) => PExpr::Sym(*s),
        Node::Add(_) => {
            let terms = operands;
            let mut items: Vec<(bool, PExpr)> = Vec::with_capacity(terms.len());
            let mut constant: Option<(bool, PExpr)> = None;
            for &t in terms.iter() {
                let item = match child(t) {
                    PExpr::Num(v) if v < 0.0 => (true, PExpr::Num(-v)),
                    PExpr::Prod {
                        neg: true,
                        num,
                        den,
                    } => (
                        true,
                        PExpr::Prod {
                            neg: false,
                            num,
                            den,
                        },
                    ),
                    PExpr::Sum(inner) => {
                        items.extend(inner);
                        continue;
                    }
                    e => (false, e),
                };
                if matches!(item.1, PExpr::Num(_)) && constant.is_none() {
                    constant = Some(item);
                } else {
                    items.push(item);
                }
            }
            // Constant last (`x + 1.0`), and a positive term first when there is one.
            items.extend(constant);
            if items[0].0
                && let Some(k) = items.iter().position(|(negated, _)| !negated)
            {
                let first = items.remove(k);
                items.insert(0, first);
            }
            PExpr::Sum(items)
        }
        Node::Mul(factors) => {
            let mut neg = false;
            let mut num = Vec::with_capacity(factors.len());
            let mut den = Vec::new();
            for &f in factors.iter() {
                match child(f) {
                    PExpr::Num(v) if v < 0.0 => {
                        neg = !neg;
                        if v != -1.0 {
                            num.push(PExpr::Num(-v));
                        }
                    }
                    PExpr::Prod {
                        neg: inner_neg,
                        num: n2,
                        den: d2,
                    } => {
                        neg ^= inner_neg;
                        num.extend(n2);
                        den.extend(d2);
                    }
                    e => num.push(e),
                }
            }
            if !neg && den.is_empty() && num.len() == 1 {
                return num.pop().unwrap_or(PExpr::Num(1.0));
            }
            PExpr::Prod { neg, num, den }
        }
        Node::Powi(b, k) => {
            let base = child(*b);
            if *k > 0 {
                PExpr::Powi(Box::new(base), *k)
            } else {
                let d = if *k == -1 {
                    base
                } else {
                    PExpr::Powi(Box::new(base), -*k)
                };
                PExpr::Prod {
                    neg: false,
                    num: Vec::new(),
                    den: vec![d],
                }
            }
        }
        Node::Pow([a, b]) => {
            let a = child(*a);
            PExpr::Pow(Box::new(a), Box::new(child(*b)))
        }
        Node::Call(f, a) => PExpr::Call(*f, Box::new(child(*a))),
        Node::Atan2([y, x]) => {
            let y = child(*y);
            PExpr::Atan2(Box::new(y), Box::new(child(*x)))
        }
        Node::Max([a, b]) => {
            let a = child(*a);
            PExpr::Max(Box::new(a), Box::new(child(*b)))
        }
        Node::Min([a, b]) => {
            let a = child(*a);
            PExpr::Min(Box::new(a), Box::new(child(*b)))
        }
    }
}
