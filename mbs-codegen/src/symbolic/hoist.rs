//! Hoisting of constant subexpressions: the parts of a set of expressions that depend only on
//! "constant" symbols (the model's parameters) are replaced by fresh symbols, and their
//! definitions are returned, so that the emitted code computes them once per parameter set
//! instead of at every evaluation.
//!
//! Two kinds of constant parts are hoisted:
//! - a **whole constant node** with at least one operation, used by a node that is not
//!   constant or itself one of the roots (`1/m`, `m₁ + m₂`, `sqrt(k)`, `l₁ l₂ m₂`);
//! - the **constant factors of a mixed product**, two or more of them, as one product:
//!   `2 · m · l · cos q` becomes `h · cos q` with `h = 2 m l`; likewise the **constant terms of
//!   a mixed sum** as one sum (`I_x − I_y + m l² + x` becomes `h + x`). Sums and products are
//!   n-ary and flattened, so these constant parts are not nodes of their own before this pass.
//!
//! A sum computed from a part ([`Arena::sum_part`], the structure the CSE adds a long sum up
//! from) keeps it: the rewritten part's terms, then the sum's other terms with their constants
//! grouped, so the part carries over to the rewritten sum.
//!
//! # Values
//! The rewrite re-associates sums and products (`(2 m l) · cos q` instead of `2 · m · l · cos
//! q` in the order of the factors): results agree to rounding, nothing else. No operand is dropped
//! and no rule of the simplifier applies that did not apply before (each hoisted part becomes
//! a fresh symbol, which meets no like term or like factor), so a NaN or an infinity in a
//! parameter reaches every result it reached before.

use rustc_hash::FxHashMap;

use super::arena::Arena;
use super::node::{ExprId, Node, SymbolId};

/// What [`hoist`] did.
#[derive(Clone, Debug, Default)]
pub struct Hoisting {
    /// The rewritten roots, in the order given.
    pub roots: Vec<ExprId>,
    /// The hoisted parts: `(symbol, definition)`, the definition in the constant symbols
    /// only; numbered in order of creation, and a definition never refers to a hoisted symbol.
    pub constants: Vec<(SymbolId, ExprId)>,
}

/// Replace the constant parts of `roots` (module docs). A symbol is constant if
/// `is_constant` says so; the `i`-th hoisted part gets the symbol named `name(i)`, which must
/// be a name not used in `arena` before.
pub fn hoist(
    arena: &mut Arena,
    roots: &[ExprId],
    is_constant: &dyn Fn(SymbolId) -> bool,
    name: &dyn Fn(usize) -> String,
) -> Hoisting {
    // The sums' parts too (the CSE computes a sum from its part, which need not be an operand
    // of anything): they are rewritten as well and stay the parts of the rewritten sums.
    let mut seeds = roots.to_vec();
    let mut seeded: rustc_hash::FxHashSet<ExprId> = seeds.iter().copied().collect();
    let nodes = loop {
        let nodes = arena.reachable(&seeds);
        let before = seeds.len();
        for &n in &nodes {
            if let Some(part) = arena.sum_part(n)
                && nodes.binary_search(&part).is_err()
                && seeded.insert(part)
            {
                seeds.push(part);
            }
        }
        if seeds.len() == before {
            break nodes;
        }
    };
    let len = arena.len();
    // Per reachable node (dense by id): constant, and whether it computes anything (a bare
    // parameter, a number or a negated parameter costs nothing to evaluate in place).
    let mut constant = vec![false; len];
    let mut has_op = vec![false; len];
    for &n in &nodes {
        let node = arena.node(n);
        constant[n.index()] = match node {
            Node::Num(_) => true,
            Node::Var(s) => is_constant(*s),
            other => other.children().iter().all(|c| constant[c.index()]),
        };
        has_op[n.index()] = match node {
            Node::Num(_) | Node::Var(_) => false,
            Node::Mul(f) if f.len() == 2 && arena.as_number(f[0]) == Some(-1.0) => {
                has_op[f[1].index()]
            }
            _ => true,
        };
    }
    let mut rewrite = Rewrite {
        constant,
        has_op,
        rewritten: FxHashMap::default(),
        hoister: Hoister {
            symbol_of: FxHashMap::default(),
            constants: Vec::new(),
            name,
        },
    };
    for &n in &nodes {
        if rewrite.constant[n.index()] {
            continue;
        }
        // A non-constant node: its constant operands with an operation become symbols, the
        // others their rewritten selves.
        let node = arena.node(n).clone();
        let r = match &node {
            Node::Mul(factors) => {
                // The constant factors (a sign alone is free and stays), as one product.
                let sign = arena.as_number(factors[0]) == Some(-1.0);
                let (start, mut out) = if sign {
                    (1, vec![factors[0]])
                } else {
                    (0, Vec::new())
                };
                rewrite.grouped(arena, &factors[start..], Arena::product, &mut out);
                arena.product(&out)
            }
            Node::Add(terms) => {
                // A sum computed from its part (`Arena::sum_part`) keeps it: the rewritten
                // part's terms, then the other terms with their constants as one sum.
                let part = (arena.sum_part(n))
                    .filter(|p| !rewrite.constant[p.index()])
                    .map(|p| (p, rewrite.rewritten[&p]))
                    .filter(|&(_, new)| matches!(arena.node(new), Node::Add(_)));
                let mut out: Vec<ExprId> = Vec::new();
                let mut own: Vec<ExprId> = terms.to_vec();
                if let Some((old, new)) = part {
                    let mut in_part: Vec<ExprId> = arena.node(old).children().to_vec();
                    in_part.sort_unstable();
                    own.retain(|t| in_part.binary_search(t).is_err());
                    out.extend_from_slice(arena.node(new).children());
                }
                rewrite.grouped(arena, &own, Arena::sum, &mut out);
                let sum = arena.sum(&out);
                if let Some((_, new)) = part {
                    arena.record_sum_part(sum, &mut [new]);
                }
                sum
            }
            other => {
                let children: Vec<(ExprId, ExprId)> = (other.children().iter())
                    .map(|&c| (c, rewrite.operand(arena, c)))
                    .collect();
                let child = |c: ExprId| {
                    (children.iter())
                        .find(|(old, _)| *old == c)
                        .map_or(c, |(_, new)| *new)
                };
                arena.rebuild(other, &child)
            }
        };
        rewrite.rewritten.insert(n, r);
    }
    let roots = (roots.iter()).map(|&r| rewrite.operand(arena, r)).collect();
    Hoisting {
        roots,
        constants: rewrite.hoister.constants,
    }
}

/// The rewrite in progress: per reachable node (dense by id) whether it is constant and
/// whether it computes anything, the rewritten non-constant nodes, the hoisted parts.
struct Rewrite<'n> {
    constant: Vec<bool>,
    has_op: Vec<bool>,
    rewritten: FxHashMap<ExprId, ExprId>,
    hoister: Hoister<'n>,
}

impl Rewrite<'_> {
    /// What stands for `c` in a non-constant parent (or as a root): a constant with an
    /// operation becomes its symbol, a free constant (a parameter, a number) stays, a
    /// non-constant node is its rewritten self.
    fn operand(&mut self, arena: &mut Arena, c: ExprId) -> ExprId {
        if !self.constant[c.index()] {
            self.rewritten[&c]
        } else if self.has_op[c.index()] {
            self.hoister.symbol(arena, c)
        } else {
            c
        }
    }

    /// The operands `items` of an n-ary sum or product into `out`: two or more constants
    /// among them as one symbol for their `combine` (sum or product), the rest as
    /// [`Rewrite::operand`]s.
    fn grouped(
        &mut self,
        arena: &mut Arena,
        items: &[ExprId],
        combine: fn(&mut Arena, &[ExprId]) -> ExprId,
        out: &mut Vec<ExprId>,
    ) {
        let constants: Vec<ExprId> = (items.iter())
            .copied()
            .filter(|i| self.constant[i.index()])
            .collect();
        if constants.len() >= 2 {
            let part = combine(arena, &constants);
            out.push(self.hoister.symbol(arena, part));
            out.extend(
                (items.iter())
                    .filter(|i| !self.constant[i.index()])
                    .map(|i| self.rewritten[i]),
            );
        } else {
            for &i in items {
                out.push(self.operand(arena, i));
            }
        }
    }
}

/// The hoisted parts found so far, one symbol per distinct definition.
struct Hoister<'n> {
    symbol_of: FxHashMap<ExprId, ExprId>,
    constants: Vec<(SymbolId, ExprId)>,
    name: &'n dyn Fn(usize) -> String,
}

impl Hoister<'_> {
    /// The symbol (as an expression) standing for the constant `definition`.
    fn symbol(&mut self, arena: &mut Arena, definition: ExprId) -> ExprId {
        if let Some(&v) = self.symbol_of.get(&definition) {
            return v;
        }
        let s = arena.symbol(&(self.name)(self.constants.len()));
        self.constants.push((s, definition));
        let v = arena.var(s);
        self.symbol_of.insert(definition, v);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `a` (parameter), `b` (parameter), `x` (state) and the arena.
    fn setup() -> (Arena, [SymbolId; 3]) {
        let mut a = Arena::new();
        let s = [a.symbol("a"), a.symbol("b"), a.symbol("x")];
        (a, s)
    }

    fn value(h: &Hoisting, arena: &Arena, e: ExprId, point: [f64; 3]) -> f64 {
        let base = |s: SymbolId| point.get(s.index()).copied().unwrap_or(f64::NAN);
        let constants: Vec<(SymbolId, f64)> = (h.constants.iter())
            .map(|&(s, d)| (s, arena.eval(d, &base)))
            .collect();
        arena.eval(e, &|s| {
            constants
                .iter()
                .find(|(c, _)| *c == s)
                .map_or_else(|| base(s), |(_, v)| *v)
        })
    }

    #[test]
    fn constant_factors_of_a_product_become_one_symbol_and_values_agree() {
        let (mut a, [sa, sb, sx]) = setup();
        let (va, vb, vx) = (a.var(sa), a.var(sb), a.var(sx));
        let two = a.num(2.0);
        let cx = a.cos(vx);
        // 2 a b cos x + a / b + x a
        let p = a.product(&[two, va, vb, cx]);
        let inv_b = a.powi(vb, -1);
        let q = a.mul(va, inv_b);
        let r = a.mul(vx, va);
        let e = a.sum(&[p, q, r]);
        let is_param = |s: SymbolId| s != sx;
        let h = hoist(&mut a, &[e], &is_param, &|i| format!("h{i}"));
        // 2 a b and a/b hoisted; x a has one constant factor and stays.
        assert_eq!(
            h.constants.len(),
            2,
            "{:?}",
            a.display(h.roots[0]).to_string()
        );
        for point in [[0.3, -1.7, 0.9], [2.0, 5.0, -3.0], [1e-3, 7.0, 100.0]] {
            let want = a.eval(e, &|s| point[s.index()]);
            let got = value(&h, &a, h.roots[0], point);
            assert!(
                (got - want).abs() <= 4.0 * f64::EPSILON * want.abs(),
                "{got} vs {want}"
            );
        }
        // Non-finite parameters reach the result as before: b = 0 makes a/b infinite.
        let want = a.eval(e, &|s| [1.0, 0.0, 0.5][s.index()]);
        let got = value(&h, &a, h.roots[0], [1.0, 0.0, 0.5]);
        assert_eq!(got.is_nan(), want.is_nan());
        assert_eq!(got, want);
        let nan = value(&h, &a, h.roots[0], [f64::NAN, 1.0, 0.5]);
        assert!(nan.is_nan());
    }

    #[test]
    fn constant_roots_are_hoisted_and_free_ones_are_not() {
        let (mut a, [sa, sb, sx]) = setup();
        let (va, vb) = (a.var(sa), a.var(sb));
        let sum = a.add(va, vb);
        let neg = a.neg(va);
        let is_param = |s: SymbolId| s != sx;
        let h = hoist(&mut a, &[sum, va, neg], &is_param, &|i| format!("h{i}"));
        assert_eq!(h.constants, vec![(h.constants[0].0, sum)]);
        assert_eq!(h.roots[1], va);
        assert_eq!(h.roots[2], neg, "a negated parameter costs nothing");
        assert_eq!(a.as_symbol(h.roots[0]), Some(h.constants[0].0));
    }

    #[test]
    fn a_shared_constant_is_one_symbol_and_a_sum_keeps_its_part() {
        let (mut a, [sa, sb, sx]) = setup();
        let (va, vb, vx) = (a.var(sa), a.var(sb), a.var(sx));
        let sx_ = a.sin(vx);
        let cx = a.cos(vx);
        let ab_s = a.product(&[va, vb, sx_]);
        let ab_c = a.product(&[va, vb, cx]);
        // part = a b sin x + x; whole = part + a b cos x (built by flattening the part)
        let part = a.add(ab_s, vx);
        let whole = a.add(part, ab_c);
        assert_eq!(a.sum_part(whole), Some(part));
        let is_param = |s: SymbolId| s != sx;
        let h = hoist(&mut a, &[whole, part], &is_param, &|i| format!("h{i}"));
        assert_eq!(h.constants.len(), 1, "a b once");
        assert_eq!(a.sum_part(h.roots[0]), Some(h.roots[1]));
    }

    #[test]
    fn constant_terms_of_a_sum_become_one_symbol_also_beside_a_part() {
        let (mut a, [sa, sb, sx]) = setup();
        let (va, vb, vx) = (a.var(sa), a.var(sb), a.var(sx));
        let ab = a.mul(va, vb);
        let sin_x = a.sin(vx);
        let a_sin = a.mul(va, sin_x);
        // part = a + b + a sin x; whole = part + a b + x + 3 (flattened from the part)
        let part = a.sum(&[va, vb, a_sin]);
        let three = a.num(3.0);
        let whole = a.sum(&[part, ab, vx, three]);
        assert_eq!(a.sum_part(whole), Some(part));
        let is_param = |s: SymbolId| s != sx;
        let h = hoist(&mut a, &[whole, part], &is_param, &|i| format!("h{i}"));
        // a + b in the part, a b + 3 beside it.
        assert_eq!(h.constants.len(), 2);
        assert_eq!(a.sum_part(h.roots[0]), Some(h.roots[1]));
        for point in [[0.3, -1.7, 0.9], [2.0, 5.0, -3.0]] {
            for (old, new) in [(whole, h.roots[0]), (part, h.roots[1])] {
                let want = a.eval(old, &|s| point[s.index()]);
                let got = value(&h, &a, new, point);
                assert!((got - want).abs() <= 8.0 * f64::EPSILON * want.abs().max(1.0));
            }
        }
    }
}
