//! Products that differ only by their sign share one temporary; negated and copied
//! temporaries are folded into their users. A pass over a finished straight-line
//! [`Program`](super::Program), after the CSE.
//!
//! The arena keeps a product's sign inside the product (`−l·cos q` is the node
//! `(−1)·l·cos q`), so `l·cos q` and `−l·cos q` are different nodes, and where both occur the
//! CSE computes `l·cos q` twice. Such pairs are frequent in the derived equations: a lever arm
//! and its negation, a rotation entry in `M` and in `−k`, a product of an angular velocity and
//! a length in two entries with opposite signs (pts2d's `evaluate`: 30 of its 230
//! multiplications). This pass
//! 1. finds every product of two or more leaf factors (temporaries, symbols), signed or not,
//!    with no numeric factor and no denominator, and gives each such *core* (the factors, in
//!    order) that occurs at least twice one temporary, placed before its first use; each
//!    occurrence becomes that temporary, negated if the product was (`-t`);
//! 2. then substitutes every temporary that is a leaf or a negated leaf (`let t8 = -t4;`, also
//!    `let t36 = -y[0];` from the arena's `(−1)·y₀` used twice) into its users, where a
//!    negation is absorbed by a sum (`a + -t4` becomes `a - t4`) or a product (it flips the
//!    product's sign), and is written `-t4` elsewhere.
//!
//! # Values
//! Bit for bit the same results as the program before the pass, for every input, NaN and ±∞
//! included: negation is exact and commutes with rounding, `a - b` is `a + (-b)` in IEEE 754,
//! `-a + b` is `b - a` (addition commutes), and the factors of a core are multiplied in their
//! original order. Products with a numeric factor are left alone: moving even a factor two
//! (`2.0 * (a * b)` for `(2.0 * a) * b`) can round differently in the subnormal range.

use rustc_hash::FxHashMap;

use super::node::SymbolId;
use super::program::PExpr;

/// A leaf of a product's core: a temporary or a symbol.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Leaf {
    Temp(u32),
    Sym(u32),
}

impl Leaf {
    fn of(e: &PExpr) -> Option<Leaf> {
        match e {
            PExpr::Temp(t) => Some(Leaf::Temp(*t)),
            PExpr::Sym(s) => Some(Leaf::Sym(s.0)),
            _ => None,
        }
    }
}

/// The core of `e` if it is a shareable product (module docs): its leaf factors in order.
fn core(e: &PExpr) -> Option<Vec<Leaf>> {
    let PExpr::Prod { num, den, .. } = e else {
        return None;
    };
    if !den.is_empty() {
        return None;
    }
    let leaves = num.iter().map(Leaf::of).collect::<Option<Vec<Leaf>>>()?;
    (leaves.len() >= 2).then_some(leaves)
}

/// The direct subexpressions of `e`, mutably.
fn children_mut(e: &mut PExpr) -> Vec<&mut PExpr> {
    match e {
        PExpr::Num(_) | PExpr::Sym(_) | PExpr::Temp(_) => Vec::new(),
        PExpr::Sum(items) => items.iter_mut().map(|(_, e)| e).collect(),
        PExpr::Prod { num, den, .. } => num.iter_mut().chain(den.iter_mut()).collect(),
        PExpr::Powi(a, _) | PExpr::Call(_, a) => vec![&mut **a],
        PExpr::Pow(a, b) | PExpr::Atan2(a, b) | PExpr::Max(a, b) | PExpr::Min(a, b) => {
            vec![&mut **a, &mut **b]
        }
    }
}

/// Calls `f` on every subexpression of `e`, parents before children.
fn visit(e: &PExpr, f: &mut dyn FnMut(&PExpr)) {
    f(e);
    match e {
        PExpr::Num(_) | PExpr::Sym(_) | PExpr::Temp(_) => {}
        PExpr::Sum(items) => items.iter().for_each(|(_, e)| visit(e, f)),
        PExpr::Prod { num, den, .. } => num.iter().chain(den).for_each(|e| visit(e, f)),
        PExpr::Powi(a, _) | PExpr::Call(_, a) => visit(a, f),
        PExpr::Pow(a, b) | PExpr::Atan2(a, b) | PExpr::Max(a, b) | PExpr::Min(a, b) => {
            visit(a, f);
            visit(b, f);
        }
    }
}

/// The pass (module docs) over a program's temporaries and outputs; a temporary's index is
/// its position in `temps`, and every temporary is defined before it is used.
pub(crate) fn share_signed_products(temps: &mut Vec<PExpr>, outputs: &mut [PExpr]) {
    share_cores(temps, outputs);
    fold_trivial_temps(temps, outputs);
}

/// Step 1: one temporary per core that occurs at least twice.
fn share_cores(temps: &mut Vec<PExpr>, outputs: &mut [PExpr]) {
    // Occurrences of each core and the first place (temporary index; outputs count as
    // `temps.len()`) it occurs in.
    let mut seen: FxHashMap<Vec<Leaf>, (u32, usize)> = FxHashMap::default();
    let places = temps
        .iter()
        .enumerate()
        .chain(outputs.iter().map(|o| (temps.len(), o)).collect::<Vec<_>>());
    for (place, e) in places {
        visit(e, &mut |sub| {
            if let Some(c) = core(sub) {
                seen.entry(c).or_insert((0, place)).0 += 1;
            }
        });
    }
    // The shared cores by first place, in a deterministic order (the map is not iterated for
    // the result's order: sorted by place, then by the leaves).
    let mut shared: Vec<(usize, Vec<Leaf>)> = seen
        .into_iter()
        .filter(|(_, (count, _))| *count >= 2)
        .map(|(c, (_, place))| (place, c))
        .collect();
    if shared.is_empty() {
        return;
    }
    shared.sort_unstable_by(|a, b| {
        a.0.cmp(&b.0).then_with(|| {
            let key = |l: &Leaf| match l {
                Leaf::Temp(t) => (0u8, *t),
                Leaf::Sym(s) => (1u8, *s),
            };
            a.1.iter().map(key).cmp(b.1.iter().map(key))
        })
    });
    // New numbering: the cores shared before temporary `i` come right before it.
    let old_len = temps.len();
    let mut new_index = vec![0u32; old_len];
    let mut core_index: FxHashMap<Vec<Leaf>, u32> = FxHashMap::default();
    let mut order: Vec<Result<usize, Vec<Leaf>>> = Vec::with_capacity(old_len + shared.len());
    let mut next = shared.into_iter().peekable();
    for (i, slot) in new_index.iter_mut().enumerate() {
        while let Some((_, c)) = next.next_if(|(place, _)| *place == i) {
            core_index.insert(c.clone(), order.len() as u32);
            order.push(Err(c));
        }
        *slot = order.len() as u32;
        order.push(Ok(i));
    }
    for (_, c) in next {
        core_index.insert(c.clone(), order.len() as u32);
        order.push(Err(c));
    }
    let leaf_expr = |l: Leaf| match l {
        Leaf::Temp(t) => PExpr::Temp(new_index[t as usize]),
        Leaf::Sym(s) => PExpr::Sym(SymbolId(s)),
    };
    let mut old: Vec<Option<PExpr>> = std::mem::take(temps).into_iter().map(Some).collect();
    for slot in order {
        temps.push(match slot {
            Ok(i) => {
                let mut e = old[i].take().expect("each temporary is moved once");
                replace(&mut e, &core_index, &new_index);
                e
            }
            Err(c) => PExpr::Prod {
                neg: false,
                num: c.iter().map(|&l| leaf_expr(l)).collect(),
                den: Vec::new(),
            },
        });
    }
    for o in outputs.iter_mut() {
        replace(o, &core_index, &new_index);
    }
}

/// Top-down over `e` (old numbering): a shared core becomes the core's temporary, negated
/// if the product was; every other temporary is renumbered.
fn replace(e: &mut PExpr, core_index: &FxHashMap<Vec<Leaf>, u32>, new_index: &[u32]) {
    if let Some(&t) = core(e).and_then(|c| core_index.get(&c))
        && let PExpr::Prod { neg, .. } = e
    {
        *e = if *neg {
            PExpr::Prod {
                neg: true,
                num: vec![PExpr::Temp(t)],
                den: Vec::new(),
            }
        } else {
            PExpr::Temp(t)
        };
        return;
    }
    match e {
        PExpr::Temp(t) => *t = new_index[*t as usize],
        other => {
            for c in children_mut(other) {
                replace(c, core_index, new_index);
            }
        }
    }
}

/// What a trivial temporary stands for: a leaf, negated or not.
#[derive(Clone, Copy)]
struct Alias {
    neg: bool,
    leaf: Leaf,
}

/// Step 2: temporaries that are a leaf or a negated leaf are substituted into their users.
fn fold_trivial_temps(temps: &mut Vec<PExpr>, outputs: &mut [PExpr]) {
    let mut alias: Vec<Option<Alias>> = vec![None; temps.len()];
    let mut new_index = vec![0u32; temps.len()];
    let resolve = |alias: &[Option<Alias>], new_index: &[u32], l: Leaf| -> Alias {
        match l {
            Leaf::Temp(t) => match alias[t as usize] {
                Some(a) => a,
                None => Alias {
                    neg: false,
                    leaf: Leaf::Temp(new_index[t as usize]),
                },
            },
            sym => Alias {
                neg: false,
                leaf: sym,
            },
        }
    };
    let mut kept = 0u32;
    let mut out: Vec<PExpr> = Vec::with_capacity(temps.len());
    for (i, mut e) in std::mem::take(temps).into_iter().enumerate() {
        substitute(&mut e, &|l| resolve(&alias, &new_index, l));
        unwrap_single(&mut e);
        let trivial = match &e {
            PExpr::Temp(_) | PExpr::Sym(_) => Leaf::of(&e).map(|leaf| Alias { neg: false, leaf }),
            PExpr::Prod {
                neg: true,
                num,
                den,
            } if den.is_empty() && num.len() == 1 => {
                Leaf::of(&num[0]).map(|leaf| Alias { neg: true, leaf })
            }
            _ => None,
        };
        match trivial {
            // Already renumbered by `substitute`: a temporary leaf here is a new index.
            Some(a) => alias[i] = Some(a),
            None => {
                new_index[i] = kept;
                kept += 1;
                out.push(e);
            }
        }
    }
    *temps = out;
    for o in outputs.iter_mut() {
        substitute(o, &|l| resolve(&alias, &new_index, l));
    }
}

/// The expression of an alias: the leaf, negated if it is.
fn alias_expr(a: Alias) -> PExpr {
    let leaf = match a.leaf {
        Leaf::Temp(t) => PExpr::Temp(t),
        Leaf::Sym(s) => PExpr::Sym(SymbolId(s)),
    };
    if a.neg {
        PExpr::Prod {
            neg: true,
            num: vec![leaf],
            den: Vec::new(),
        }
    } else {
        leaf
    }
}

/// Replaces every temporary of `e` by what `resolve` says it stands for (a renumbered
/// temporary or an alias), absorbing negations into sums and products.
fn substitute(e: &mut PExpr, resolve: &dyn Fn(Leaf) -> Alias) {
    match e {
        PExpr::Num(_) | PExpr::Sym(_) => {}
        PExpr::Temp(t) => *e = alias_expr(resolve(Leaf::Temp(*t))),
        PExpr::Sum(items) => {
            for (negated, item) in items.iter_mut() {
                substitute(item, resolve);
                // `a + -(x)` is `a - x` (IEEE 754 defines subtraction so).
                if let PExpr::Prod {
                    neg: neg @ true, ..
                } = item
                {
                    *neg = false;
                    *negated = !*negated;
                }
                unwrap_single(item);
            }
            // `-a + b` is `b - a` exactly (addition commutes); further items are not moved,
            // which would change the order of the additions.
            if items.len() > 1 && items[0].0 && !items[1].0 {
                items.swap(0, 1);
            }
        }
        PExpr::Prod { neg, num, den } => {
            for f in num.iter_mut().chain(den.iter_mut()) {
                substitute(f, resolve);
                // `a · (−x)` is `−(a · x)`, `a / (−x)` is `−(a / x)`: exact.
                if let PExpr::Prod {
                    neg: true,
                    num: inner,
                    den: inner_den,
                } = f
                    && inner.len() == 1
                    && inner_den.is_empty()
                {
                    *neg = !*neg;
                    *f = inner.pop().expect("one factor");
                }
            }
        }
        PExpr::Powi(a, _) | PExpr::Call(_, a) => substitute(a, resolve),
        PExpr::Pow(a, b) | PExpr::Atan2(a, b) | PExpr::Max(a, b) | PExpr::Min(a, b) => {
            substitute(a, resolve);
            substitute(b, resolve);
        }
    }
}

/// A product of one factor with no sign is that factor.
fn unwrap_single(e: &mut PExpr) {
    if let PExpr::Prod {
        neg: false,
        num,
        den,
    } = e
        && num.len() == 1
        && den.is_empty()
    {
        *e = num.pop().expect("one factor");
    }
}

#[cfg(test)]
mod tests {
    use super::super::node::Func;
    use super::super::program::OpCounts;
    use super::*;

    fn run(temps: &[PExpr], outputs: &[PExpr], value: &dyn Fn(SymbolId) -> f64) -> Vec<f64> {
        let mut t = Vec::new();
        for e in temps {
            let v = e.eval(&t, value);
            t.push(v);
        }
        outputs.iter().map(|e| e.eval(&t, value)).collect()
    }

    fn muls(temps: &[PExpr], outputs: &[PExpr]) -> u64 {
        let mut c = OpCounts::default();
        temps.iter().chain(outputs).for_each(|e| e.count(&mut c));
        c.mul
    }

    fn prod(neg: bool, num: Vec<PExpr>) -> PExpr {
        PExpr::Prod {
            neg,
            num,
            den: Vec::new(),
        }
    }

    #[test]
    fn a_product_and_its_negation_share_one_multiplication() {
        let (a, b) = (PExpr::Sym(SymbolId(0)), PExpr::Sym(SymbolId(1)));
        let mut temps = vec![PExpr::Call(Func::Cos, Box::new(a.clone()))];
        // out0 = -(cos a · b), out1 = cos a · b, out2 = c - (-(cos a · b)) through a temporary.
        let core = || vec![PExpr::Temp(0), b.clone()];
        temps.push(prod(true, core()));
        let mut outputs = vec![
            prod(true, core()),
            prod(false, core()),
            PExpr::Sum(vec![
                (false, PExpr::Sym(SymbolId(2))),
                (true, PExpr::Temp(1)),
            ]),
        ];
        let value = |s: SymbolId| [0.7, -1.3, 0.25][s.0 as usize];
        let before = run(&temps, &outputs, &value);
        assert_eq!(muls(&temps, &outputs), 3);
        share_signed_products(&mut temps, &mut outputs);
        // One temporary for cos a · b; the negated temporary is folded into the sum.
        assert_eq!(temps.len(), 2, "{temps:?}");
        assert_eq!(muls(&temps, &outputs), 1);
        let PExpr::Sum(items) = &outputs[2] else {
            panic!("{:?}", outputs[2]);
        };
        assert!(!items[1].0, "c − (−t) is written c + t: {items:?}");
        let after = run(&temps, &outputs, &value);
        assert_eq!(before, after);
        // Hand value: cos(0.7) · (−1.3).
        assert!((after[0] - 0.7f64.cos() * 1.3).abs() < 1e-15);
    }

    #[test]
    fn numeric_factors_and_denominators_are_not_moved() {
        let (a, b) = (PExpr::Sym(SymbolId(0)), PExpr::Sym(SymbolId(1)));
        let mut temps = Vec::new();
        let mut outputs = vec![
            prod(false, vec![PExpr::Num(2.0), a.clone(), b.clone()]),
            prod(true, vec![PExpr::Num(3.0), a.clone(), b.clone()]),
            prod(false, vec![a.clone(), b.clone()]),
            PExpr::Prod {
                neg: true,
                num: vec![a.clone(), b.clone()],
                den: vec![PExpr::Sym(SymbolId(2))],
            },
        ];
        share_signed_products(&mut temps, &mut outputs);
        // (2 a) b and 2 (a b) can round apart (subnormals), (3 a) b and 3 (a b) in general;
        // a b / c is left as it is, so the bare a b occurs once.
        assert!(temps.is_empty(), "{temps:?}");
        assert_eq!(muls(&temps, &outputs), 6);
    }

    /// A random program of products and sums of leaves with random signs and numeric factors,
    /// some of them sharing cores.
    fn random_program(seed: u64) -> (Vec<PExpr>, Vec<PExpr>) {
        let mut state = seed | 1;
        let mut next = move |n: u64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state % n
        };
        let mut temps: Vec<PExpr> = Vec::new();
        let mut outputs = Vec::new();
        for i in 0..40 {
            let leaf = |k: u64, defined: usize| -> PExpr {
                if defined > 0 && k.is_multiple_of(2) {
                    PExpr::Temp((k / 2 % defined as u64) as u32)
                } else {
                    PExpr::Sym(SymbolId((k % 4) as u32))
                }
            };
            let defined = temps.len();
            let e = match next(4) {
                0 | 1 => {
                    // A product of two leaves from a small pool, so cores repeat.
                    let mut num = Vec::new();
                    match next(4) {
                        0 => num.push(PExpr::Num(2.0)),
                        1 => num.push(PExpr::Num(-0.5)),
                        2 => num.push(PExpr::Num(3.0)),
                        _ => {}
                    }
                    num.push(leaf(next(6), defined.min(3)));
                    num.push(leaf(next(6), defined.min(3)));
                    prod(next(2) == 0, num)
                }
                2 => PExpr::Sum(
                    (0..2 + next(3))
                        .map(|_| (next(2) == 0, leaf(next(8), defined)))
                        .collect(),
                ),
                _ => prod(true, vec![leaf(next(8), defined)]),
            };
            if i % 5 == 4 {
                outputs.push(e);
            } else {
                temps.push(e);
            }
        }
        outputs.extend((0..temps.len()).map(|t| PExpr::Temp(t as u32)));
        (temps, outputs)
    }

    #[test]
    fn random_programs_keep_every_value_bit_for_bit_with_no_more_multiplications() {
        let specials = [0.0, -0.0, f64::INFINITY, f64::NAN, 1e308, 1e-310];
        let mut shared_some = false;
        for seed in 1..400u64 {
            let (mut temps, mut outputs) = random_program(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15));
            let values: Vec<[f64; 4]> = (0..6)
                .map(|k| {
                    let s = seed as f64;
                    [0.3 + s, -1.7 * s, specials[k], 2.5 - 0.01 * s]
                })
                .collect();
            let before: Vec<Vec<f64>> = values
                .iter()
                .map(|v| run(&temps, &outputs, &|s: SymbolId| v[s.0 as usize]))
                .collect();
            let m0 = muls(&temps, &outputs);
            share_signed_products(&mut temps, &mut outputs);
            let m1 = muls(&temps, &outputs);
            assert!(m1 <= m0, "seed {seed}: {m0} → {m1}");
            shared_some |= m1 < m0;
            for (v, b) in values.iter().zip(&before) {
                let after = run(&temps, &outputs, &|s: SymbolId| v[s.0 as usize]);
                for (x, y) in after.iter().zip(b) {
                    assert!(
                        x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
                        "seed {seed}: {x} vs {y}"
                    );
                }
            }
        }
        assert!(shared_some, "the random programs exercise the sharing");
    }
}
