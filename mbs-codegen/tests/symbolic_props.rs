//! Property tests of the symbolic engine on random expression trees: simplified values
//! against direct `f64` evaluation of the unsimplified tree, derivatives against central
//! finite differences (Richardson-extrapolated), substitution, and the CSE program against
//! the arena evaluator.
//!
//! The engine works in real arithmetic (see the `symbolic::simplify` docs), so every
//! comparison is restricted to points inside the real domain of the expression: points
//! where an intermediate value is not finite, or where an `atan2` sits on its branch cut
//! (`y = 0, x ≤ 0`, where IEEE's signed zero picks `±π`), are skipped, as are points where
//! the first-order rounding analysis behind the tolerances does not hold.
//!
//! Deterministic in CI: the RNG seed is fixed ([`SEED`]). Explore other seeds locally with
//! `PROPTEST_RNG_SEED=<n>` (and more cases with `PROPTEST_CASES=<n>`); `PROPTEST_VERBOSE=1`
//! lists every skipped case with its reason.

#[path = "symbolic_props/rounding.rs"]
mod rounding;

use std::collections::BTreeMap;

use mbs_codegen::symbolic::{Arena, ExprId, Program, SymbolId};
use proptest::prelude::*;
use proptest::test_runner::{RngSeed, TestCaseError};
use rounding::{arena_reference, direct};

/// The fixed RNG seed of the CI runs. The properties also pass for seeds 1..=60 (512 cases)
/// and 100..=109 (8192 cases each), checked with
/// `for i in $(seq 1 60); do PROPTEST_RNG_SEED=$i cargo test --test symbolic_props; done`.
const SEED: u64 = 0x5eed_5ab1_e000_0003;

/// Test configuration: `cases` cases from the fixed [`SEED`], unless `PROPTEST_RNG_SEED`
/// (resp. `PROPTEST_CASES`) is set in the environment. At most one skipped case per
/// accepted one (the skip rates are 5–30 %).
fn config(cases: u32) -> ProptestConfig {
    let env = ProptestConfig::default(); // reads the PROPTEST_* variables
    let set = |var: &str| std::env::var_os(var).is_some();
    let cases = if set("PROPTEST_CASES") {
        env.cases
    } else {
        cases
    };
    ProptestConfig {
        cases,
        max_global_rejects: cases,
        rng_seed: if set("PROPTEST_RNG_SEED") {
            env.rng_seed
        } else {
            RngSeed::Fixed(SEED)
        },
        failure_persistence: None,
        ..env
    }
}

/// An unsimplified expression tree over the symbols x0, x1, x2.
#[derive(Clone, Debug)]
enum Tree {
    X(usize),
    C(f64),
    Add(Box<Tree>, Box<Tree>),
    Sub(Box<Tree>, Box<Tree>),
    Mul(Box<Tree>, Box<Tree>),
    Div(Box<Tree>, Box<Tree>),
    Neg(Box<Tree>),
    Powi(Box<Tree>, i32),
    Sin(Box<Tree>),
    Cos(Box<Tree>),
    Tan(Box<Tree>),
    Exp(Box<Tree>),
    Ln(Box<Tree>),
    Sqrt(Box<Tree>),
    Abs(Box<Tree>),
    Atan2(Box<Tree>, Box<Tree>),
    Pow(Box<Tree>, Box<Tree>),
    Sign(Box<Tree>),
    Floor(Box<Tree>),
    Max(Box<Tree>, Box<Tree>),
    Min(Box<Tree>, Box<Tree>),
}

fn tree(with_abs: bool) -> impl Strategy<Value = Tree> {
    let leaf = prop_oneof![
        3 => (0..3usize).prop_map(Tree::X),
        1 => prop::sample::select(vec![0.0, 1.0, -1.0, 2.0, 0.5, 3.0, -2.5, 0.1, 0.75])
            .prop_map(Tree::C),
    ];
    leaf.prop_recursive(5, 48, 2, move |inner| {
        let b = |t| Box::new(t);
        let unary = prop_oneof![
            inner.clone().prop_map(move |a| Tree::Neg(b(a))),
            (inner.clone(), -3..5i32).prop_map(move |(a, n)| Tree::Powi(b(a), n)),
            inner.clone().prop_map(move |a| Tree::Sin(b(a))),
            inner.clone().prop_map(move |a| Tree::Cos(b(a))),
            inner.clone().prop_map(move |a| Tree::Tan(b(a))),
            inner.clone().prop_map(move |a| Tree::Exp(b(a))),
            inner.clone().prop_map(move |a| Tree::Ln(b(a))),
            inner.clone().prop_map(move |a| Tree::Sqrt(b(a))),
            inner.clone().prop_map(move |a| if with_abs {
                Tree::Abs(b(a))
            } else {
                Tree::Neg(b(a))
            }),
            // Kinks and jumps only where finite differences are not taken.
            inner.clone().prop_map(move |a| if with_abs {
                Tree::Sign(b(a))
            } else {
                Tree::Neg(b(a))
            }),
            inner.clone().prop_map(move |a| if with_abs {
                Tree::Floor(b(a))
            } else {
                Tree::Neg(b(a))
            }),
        ];
        let binary = prop_oneof![
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Add(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Sub(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Mul(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Div(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Atan2(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Pow(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| if with_abs {
                Tree::Max(b(x), b(y))
            } else {
                Tree::Add(b(x), b(y))
            }),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| if with_abs {
                Tree::Min(b(x), b(y))
            } else {
                Tree::Sub(b(x), b(y))
            }),
        ];
        prop_oneof![2 => binary, 1 => unary]
    })
}

/// Builds the tree through the simplifying constructors.
fn build(a: &mut Arena, t: &Tree, syms: &[SymbolId; 3]) -> ExprId {
    match t {
        Tree::X(i) => a.var(syms[*i]),
        Tree::C(c) => a.num(*c),
        Tree::Add(x, y) => {
            let (x, y) = (build(a, x, syms), build(a, y, syms));
            a.add(x, y)
        }
        Tree::Sub(x, y) => {
            let (x, y) = (build(a, x, syms), build(a, y, syms));
            a.sub(x, y)
        }
        Tree::Mul(x, y) => {
            let (x, y) = (build(a, x, syms), build(a, y, syms));
            a.mul(x, y)
        }
        Tree::Div(x, y) => {
            let (x, y) = (build(a, x, syms), build(a, y, syms));
            a.div(x, y)
        }
        Tree::Neg(x) => {
            let x = build(a, x, syms);
            a.neg(x)
        }
        Tree::Powi(x, n) => {
            let x = build(a, x, syms);
            a.powi(x, *n)
        }
        Tree::Sin(x) => {
            let x = build(a, x, syms);
            a.sin(x)
        }
        Tree::Cos(x) => {
            let x = build(a, x, syms);
            a.cos(x)
        }
        Tree::Tan(x) => {
            let x = build(a, x, syms);
            a.tan(x)
        }
        Tree::Exp(x) => {
            let x = build(a, x, syms);
            a.exp(x)
        }
        Tree::Ln(x) => {
            let x = build(a, x, syms);
            a.ln(x)
        }
        Tree::Sqrt(x) => {
            let x = build(a, x, syms);
            a.sqrt(x)
        }
        Tree::Abs(x) => {
            let x = build(a, x, syms);
            a.abs(x)
        }
        Tree::Atan2(y, x) => {
            let (y, x) = (build(a, y, syms), build(a, x, syms));
            a.atan2(y, x)
        }
        Tree::Pow(x, y) => {
            let (x, y) = (build(a, x, syms), build(a, y, syms));
            a.pow(x, y)
        }
        Tree::Sign(x) => {
            let x = build(a, x, syms);
            a.sign(x)
        }
        Tree::Floor(x) => {
            let x = build(a, x, syms);
            a.floor(x)
        }
        Tree::Max(x, y) => {
            let (x, y) = (build(a, x, syms), build(a, y, syms));
            a.max(x, y)
        }
        Tree::Min(x, y) => {
            let (x, y) = (build(a, x, syms), build(a, y, syms));
            a.min(x, y)
        }
    }
}

fn setup(t: &Tree) -> (Arena, [SymbolId; 3], ExprId) {
    let mut a = Arena::new();
    let syms = [a.symbol("x0"), a.symbol("x1"), a.symbol("x2")];
    let e = build(&mut a, t, &syms);
    (a, syms, e)
}

/// A point in `[-2, 2]³`, or (60 % of the cases) in the positive octant, where `ln`,
/// `sqrt` and `powf` of the coordinates are defined: keeps the share of skipped cases
/// (mostly `ln`, `sqrt`, `powf` of negative values) below 30 %.
fn point() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        2 => [-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64],
        3 => [0.05..2.0f64, 0.05..2.0f64, 0.05..2.0f64],
    ]
}

fn at(syms: &[SymbolId; 3], x: &[f64; 3]) -> impl Fn(SymbolId) -> f64 {
    let (syms, x) = (*syms, *x);
    move |s| x[syms.iter().position(|k| *k == s).unwrap()]
}

/// Finite-difference estimates of `∂t/∂x_i`: central differences with one Richardson step
/// (error O(h⁴)) at steps `h` and `h/2`, and the largest `|t|` over the stencil.
struct Fd {
    coarse: f64,
    fine: f64,
    scale: f64,
}

fn finite_differences(t: &Tree, x: &[f64; 3], i: usize, h: f64) -> Fd {
    let mut scale = direct(t, x).0.abs();
    let mut at = |d: f64| {
        let mut y = *x;
        y[i] += d;
        let v = direct(t, &y).0;
        scale = scale.max(v.abs());
        v
    };
    let mut central = |h: f64| (at(h) - at(-h)) / (2.0 * h);
    let (c1, c2, c4) = (central(h), central(h / 2.0), central(h / 4.0));
    Fd {
        coarse: (4.0 * c2 - c1) / 3.0,
        fine: (4.0 * c4 - c2) / 3.0,
        scale,
    }
}

/// Simplification preserves the value: the simplified DAG evaluates to the directly
/// evaluated unsimplified tree within 1e-12 relative to the rounding-sensitivity magnitude
/// (≥ |value|; ε·m is the rounding noise of either evaluation order), wherever the
/// unsimplified tree is in the real domain.
fn check_simplified(t: &Tree, x: &[f64; 3]) -> Result<(), TestCaseError> {
    let (v, m, r) = direct(t, x);
    prop_assume!(!r.off_domain && m.is_finite(), "outside the real domain");
    let (a, syms, e) = setup(t);
    let s = a.eval(e, &at(&syms, x));
    prop_assert!(
        (s - v).abs() <= 1e-12 * m,
        "simplified {s} vs direct {v} (m = {m}) for {}",
        a.display(e)
    );
    Ok(())
}

/// ∂t/∂x_i against Richardson-extrapolated central differences of the unsimplified tree,
/// relative 1e-6. Skipped where the derivative does not exist (`singular`), outside the
/// real domain, where `t` is ill-conditioned, or where the finite difference has not
/// converged.
fn check_derivative(t: &Tree, x: &[f64; 3], i: usize) -> Result<(), TestCaseError> {
    let (_, m, r) = direct(t, x);
    prop_assume!(!r.off_domain && m.is_finite(), "outside the real domain");
    prop_assume!(!r.singular, "on a singularity of the derivative");
    let fd = finite_differences(t, x, i, 1e-3);
    prop_assume!(
        fd.coarse.is_finite() && fd.fine.is_finite(),
        "stencil leaves the domain"
    );
    // The noise floors below (∝ m) assume that rounding perturbs t by ε·m ≪ its size.
    // Where ε·m > 1e-8·S (S the largest |t| on the stencil), t is ill-conditioned, e.g.
    // sin(exp(x⁻²)) near 0, whose argument is ~1e30: its values are rounding noise at that
    // level, the difference quotients are noise of size ~S/h, far below the noise floor
    // 1e-11·m, so they would pass for a converged zero although no FD resolves the
    // derivative. (S = 0: t is exactly 0 on the whole stencil, FD = 0 exactly; kept.)
    prop_assume!(
        fd.scale == 0.0 || 2.2e-16 * m <= 1e-8 * fd.scale,
        "ill-conditioned"
    );
    // Richardson error O(h⁴·t⁽⁵⁾) drops 16× per halving: convergence check, with a noise
    // floor 1e-11·m ≈ 20·ε·m/h for derivatives that are zero up to rounding.
    prop_assume!(
        (fd.coarse - fd.fine).abs() <= 1e-8 * fd.fine.abs().max(1e-3 * m),
        "finite difference not converged"
    );
    let (mut a, syms, e) = setup(t);
    let d = a.diff(e, syms[i]);
    let sym = a.eval(d, &at(&syms, x));
    // Relative 1e-6; the absolute floor 1e-9·m covers true zeros, where the finite
    // difference carries rounding noise of order ε·m/h ≈ 1e-13·m.
    let tol = 1e-6 * sym.abs().max(fd.fine.abs()) + 1e-9 * m;
    prop_assert!(
        (sym - fd.fine).abs() <= tol,
        "d/dx{i}: symbolic {sym} vs FD {} for {}",
        fd.fine,
        a.display(e)
    );
    Ok(())
}

/// The CSE program computes the values of the arena evaluator, for an expression and its
/// three partial derivatives together (shared subexpressions across outputs). The two
/// evaluate the same real expression in different operation orders (e.g. a shared `1/x`
/// is a temporary multiplied into its users, while `Arena::eval` divides by `x` once), so
/// they agree to rounding: within 1e-12·m, `m` from the rounding analysis of the DAG. An
/// output is compared where its DAG is in the real domain with finite `m`; elsewhere an
/// ulp can legitimately flip the result (`powf` of a negative base at an exponent
/// `1 − ε` vs `1`, `1/(x·x⁻¹ − 1)`).
fn check_program(t: &Tree, x: &[f64; 3]) -> Result<(), TestCaseError> {
    let (mut a, syms, e) = setup(t);
    let mut outs = vec![e];
    for s in syms {
        outs.push(a.diff(e, s));
    }
    let value = at(&syms, x);
    let p = Program::new(&a, &outs);
    prop_assert!(p.op_counts_after().total() <= p.op_counts_before().total());
    let mut got = vec![0.0; outs.len()];
    p.eval(&value, &mut got);
    let mut compared = 0;
    for (k, (o, g)) in outs.iter().zip(&got).enumerate() {
        let Some((_, m)) = arena_reference(&a, *o, &value) else {
            continue;
        };
        compared += 1;
        let want = a.eval(*o, &value);
        prop_assert!(
            (want - g).abs() <= 1e-12 * m || want == *g,
            "output {k}: program {g} vs arena {want} (m = {m}) for {}",
            a.display(*o)
        );
    }
    prop_assume!(compared > 0, "no output in the real domain");
    Ok(())
}

/// Substituting x0 := x1·x2 + 0.5 agrees with evaluating the tree at that point.
fn check_substitution(t: &Tree, x: &[f64; 3]) -> Result<(), TestCaseError> {
    let y = [x[1] * x[2] + 0.5, x[1], x[2]];
    let (v, m, r) = direct(t, &y);
    prop_assume!(!r.off_domain && m.is_finite(), "outside the real domain");
    let (mut a, syms, e) = setup(t);
    let (v1, v2) = (a.var(syms[1]), a.var(syms[2]));
    let prod = a.mul(v1, v2);
    let half = a.num(0.5);
    let r = a.add(prod, half);
    let map = BTreeMap::from([(syms[0], r)]);
    let sub = a.substitute(e, &map);
    prop_assert!(!a.depends_on(sub, syms[0]));
    let s = a.eval(sub, &at(&syms, x));
    // The substituted value x1·x2 + 0.5 is itself rounded: a relative perturbation of x0.
    let m_sub = m + (x[1] * x[2]).abs() * 4.0 * m;
    prop_assert!((s - v).abs() <= 1e-12 * m_sub, "{s} vs {v} (m = {m})");
    Ok(())
}

/// Evaluates the unsimplified tree and reports whether some operation overflowed: its
/// operands were finite, its real value is finite, and its `f64` result is not. (A
/// non-finite result from finite operands is otherwise a real singularity: a division by
/// zero, a negative power of zero, `ln` of a non-positive, `sqrt` of a negative, `powf` of
/// a negative base with a non-integral exponent or of zero with a negative one.)
fn overflowed(t: &Tree, x: &[f64; 3]) -> (f64, bool) {
    fn go(t: &Tree, x: &[f64; 3], over: &mut bool) -> f64 {
        fn out(over: &mut bool, v: f64, operands: &[f64], singular: bool) -> f64 {
            if !v.is_finite() && operands.iter().all(|o| o.is_finite()) && !singular {
                *over = true;
            }
            v
        }
        match t {
            Tree::X(i) => x[*i],
            Tree::C(c) => *c,
            Tree::Add(a, b) => {
                let (a, b) = (go(a, x, over), go(b, x, over));
                out(over, a + b, &[a, b], false)
            }
            Tree::Sub(a, b) => {
                let (a, b) = (go(a, x, over), go(b, x, over));
                out(over, a - b, &[a, b], false)
            }
            Tree::Mul(a, b) => {
                let (a, b) = (go(a, x, over), go(b, x, over));
                out(over, a * b, &[a, b], false)
            }
            Tree::Div(a, b) => {
                let (a, b) = (go(a, x, over), go(b, x, over));
                out(over, a / b, &[a, b], b == 0.0)
            }
            Tree::Neg(a) => -go(a, x, over),
            Tree::Powi(a, n) => {
                let a = go(a, x, over);
                out(over, a.powi(*n), &[a], a == 0.0 && *n < 0)
            }
            Tree::Sin(a) => go(a, x, over).sin(),
            Tree::Cos(a) => go(a, x, over).cos(),
            Tree::Tan(a) => go(a, x, over).tan(),
            Tree::Exp(a) => {
                let a = go(a, x, over);
                out(over, a.exp(), &[a], false)
            }
            Tree::Ln(a) => {
                let a = go(a, x, over);
                out(over, a.ln(), &[a], a <= 0.0)
            }
            Tree::Sqrt(a) => {
                let a = go(a, x, over);
                out(over, a.sqrt(), &[a], a < 0.0)
            }
            Tree::Abs(a) => go(a, x, over).abs(),
            Tree::Atan2(a, b) => go(a, x, over).atan2(go(b, x, over)),
            Tree::Pow(a, b) => {
                let (a, b) = (go(a, x, over), go(b, x, over));
                let singular = (a < 0.0 && b.fract() != 0.0) || (a == 0.0 && b < 0.0);
                out(over, a.powf(b), &[a, b], singular)
            }
            Tree::Sign(a) => mbs_spec::piecewise::sign(go(a, x, over)),
            Tree::Floor(a) => mbs_spec::piecewise::floor(go(a, x, over)),
            Tree::Max(a, b) => mbs_spec::piecewise::max(go(a, x, over), go(b, x, over)),
            Tree::Min(a, b) => mbs_spec::piecewise::min(go(a, x, over), go(b, x, over)),
        }
    }
    let mut over = false;
    let v = go(t, x, &mut over);
    (v, over)
}

/// No rewrite turns NaN or ∞ into a number: wherever the unsimplified tree evaluates to a
/// non-finite value because of a real singularity (not a float overflow of finite real
/// values, see `symbolic::simplify`), the simplified DAG is not finite either. This is what
/// `0·x → 0` and `x − x → 0` broke before they were restricted to operands that are finite
/// for every finite input.
fn check_non_finite_kept(t: &Tree, x: &[f64; 3]) -> Result<(), TestCaseError> {
    let (v, over) = overflowed(t, x);
    prop_assume!(!v.is_finite(), "the tree is finite here");
    prop_assume!(!over, "a float overflow, not a singularity");
    let (a, syms, e) = setup(t);
    let s = a.eval(e, &at(&syms, x));
    prop_assert!(
        !s.is_finite(),
        "simplified {s}, unsimplified {v}, for {}",
        a.display(e)
    );
    Ok(())
}

/// Trees whose leaves are zero more often than in [`tree`], so that `0·x`, `x − x` and
/// `x/0` meet singular operands in a large share of the cases.
fn tree_with_zeros() -> impl Strategy<Value = Tree> {
    let leaf = prop_oneof![
        3 => (0..3usize).prop_map(Tree::X),
        2 => Just(Tree::C(0.0)),
        1 => prop::sample::select(vec![1.0, -1.0, 2.0, 0.5]).prop_map(Tree::C),
    ];
    leaf.prop_recursive(4, 24, 2, |inner| {
        let b = |t| Box::new(t);
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Add(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Sub(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Mul(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Div(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Pow(b(x), b(y))),
            (inner.clone(), -2..3i32).prop_map(move |(a, n)| Tree::Powi(b(a), n)),
            inner.clone().prop_map(move |a| Tree::Ln(b(a))),
            inner.clone().prop_map(move |a| Tree::Sqrt(b(a))),
            inner.clone().prop_map(move |a| Tree::Sin(b(a))),
            inner.clone().prop_map(move |a| Tree::Neg(b(a))),
            inner.clone().prop_map(move |a| Tree::Sign(b(a))),
            inner.clone().prop_map(move |a| Tree::Floor(b(a))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Max(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Min(b(x), b(y))),
        ]
    })
}

/// Points with exact zeros and equal coordinates, where poles of the trees sit.
fn point_with_zeros() -> impl Strategy<Value = [f64; 3]> {
    let coordinate = prop_oneof![1 => Just(0.0), 1 => Just(1.0), 2 => -2.0..2.0f64];
    [coordinate.clone(), coordinate.clone(), coordinate]
}

proptest! {
    // Most random trees are finite at a random point: accepted cases are the non-finite
    // ones (10–30 %), so rejects may outnumber them.
    #![proptest_config(ProptestConfig { max_global_rejects: 20_000, ..config(512) })]

    #[test]
    fn non_finite_values_are_never_simplified_away(t in tree_with_zeros(), x in point_with_zeros()) {
        check_non_finite_kept(&t, &x)?;
    }

    #[test]
    fn non_finite_values_stay_in_general_trees(t in tree(true), x in point()) {
        check_non_finite_kept(&t, &x)?;
    }
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn simplified_value_matches_unsimplified(t in tree(true), x in point()) {
        check_simplified(&t, &x)?;
    }

    #[test]
    fn derivative_matches_finite_differences(t in tree(false), x in point(), i in 0..3usize) {
        check_derivative(&t, &x, i)?;
    }

    #[test]
    fn program_matches_arena_eval(t in tree(true), x in point()) {
        check_program(&t, &x)?;
    }

    #[test]
    fn substitution_matches_direct(t in tree(true), x in point()) {
        check_substitution(&t, &x)?;
    }
}

// Regression cases: minimal failing inputs found by earlier random runs.

fn x(i: usize) -> Box<Tree> {
    Box::new(Tree::X(i))
}

fn c(v: f64) -> Box<Tree> {
    Box::new(Tree::C(v))
}

fn is_reject(r: &Result<(), TestCaseError>) -> bool {
    matches!(r, Err(TestCaseError::Reject(_)))
}

/// `atan2(-(x2 - x2), x1)` at `x1 < 0`: the tree evaluates `atan2(-0.0, x1) = -π`, the
/// simplified `atan2(0, x1) = π`. On the branch cut: skipped, in every property that
/// evaluates the tree; off the cut (`x1 > 0`) all agree.
#[test]
fn atan2_on_its_branch_cut_is_skipped() {
    let zero = Box::new(Tree::Neg(Box::new(Tree::Sub(x(2), x(2)))));
    let t = Tree::Atan2(zero, x(1));
    let on_cut = [0.3, -1.25, 0.7];
    let (v, _, r) = direct(&t, &on_cut);
    assert_eq!(v, -std::f64::consts::PI);
    assert!(r.off_domain);
    assert!(is_reject(&check_simplified(&t, &on_cut)));
    let sub = Tree::Atan2(Box::new(Tree::Mul(x(1), Box::new(Tree::Abs(c(0.0))))), x(1));
    assert!(is_reject(&check_substitution(&sub, &on_cut)));
    let zero = Box::new(Tree::Neg(Box::new(Tree::Sub(x(2), x(2)))));
    let lin = Tree::Sub(
        x(0),
        Box::new(Tree::Mul(x(1), Box::new(Tree::Atan2(zero, x(0))))),
    );
    assert!(is_reject(&check_derivative(&lin, &[-0.5, 0.4, 0.2], 1)));
    let off_cut = [0.3, 1.25, 0.7];
    assert!(check_simplified(&t, &off_cut).is_ok());
    assert!(check_substitution(&sub, &off_cut).is_ok());
    assert!(check_derivative(&lin, &[0.5, 0.4, 0.2], 1).is_ok());
    assert!(check_derivative(&lin, &[0.5, 0.4, 0.2], 0).is_ok());
}

/// `(x0 + x0)^(-x2/x2)` at `x0 < 0`: x2⁻¹ is shared with the derivative, so the program
/// computes `t1 = 1/x2; -t1*x2` (= -1 + ulp) where `Arena::eval` divides `-x2/x2 = -1`
/// exactly, and `powf` of a negative base is NaN off the integers. Both are roundings of
/// the same real value at a discontinuity of `powf`: skipped. The same sharing at a
/// well-conditioned point agrees to rounding.
#[test]
fn program_and_arena_differ_only_by_rounding() {
    let t = Tree::Pow(
        Box::new(Tree::Add(x(0), x(0))),
        Box::new(Tree::Div(Box::new(Tree::Neg(x(2))), x(2))),
    );
    let at_cut = [-0.22803550135547918, 0.0, 1.2807908229852263];
    let (a, syms, e) = setup(&t);
    assert!(arena_reference(&a, e, &at(&syms, &at_cut)).is_none());
    // The derivatives are compared (and agree), the value itself is skipped.
    assert!(check_program(&t, &at_cut).is_ok());
    assert!(check_program(&t, &[0.8, 0.0, 1.2807908229852263]).is_ok());
    let shared = Tree::Div(
        x(0),
        Box::new(Tree::Add(c(-1.0), Box::new(Tree::Div(x(2), x(2))))),
    );
    // x0/(x2/x2 - 1): a pole of the real expression at every point (arena: 0/0 = NaN,
    // program: 0/(-ulp) = -0), skipped; its zero derivative d/dx1 is compared.
    let point = [0.0, 0.0, 0.024463722243421183];
    let (a, syms, e) = setup(&shared);
    assert!(arena_reference(&a, e, &at(&syms, &point)).is_none());
    assert!(check_program(&shared, &point).is_ok());
}

/// `sin(exp(x0⁻²))` near 0: the argument of `sin` is ~1e30, the function value is rounding
/// noise, and the Richardson estimates at two step sizes "agree" only within the noise
/// floor 1e-11·m ≈ 1e20 (they are ~1e3, the symbolic derivative ~1e32). Skipped as
/// ill-conditioned; at a moderate point the derivative is checked.
#[test]
fn ill_conditioned_finite_differences_are_skipped() {
    let t = Tree::Sin(Box::new(Tree::Exp(Box::new(Tree::Powi(x(0), -2)))));
    let near_zero = [0.123, 0.5, 0.5];
    let (_, m, _) = direct(&t, &near_zero);
    let fd = finite_differences(&t, &near_zero, 0, 1e-3);
    // The old convergence check alone accepted this point.
    assert!((fd.coarse - fd.fine).abs() <= 1e-8 * fd.fine.abs().max(1e-3 * m));
    assert!(is_reject(&check_derivative(&t, &near_zero, 0)));
    assert!(check_derivative(&t, &[1.5, 0.5, 0.5], 0).is_ok());
}

/// The two inputs of the former `symbolic_props.proptest-regressions` file (an `x2 = 0`
/// sign case of `sin(x0 − x2)/x0`, and `(x0 + x0)/x0`, whose `x·x⁻¹` is not cancelled).
#[test]
fn formerly_persisted_failures_pass() {
    let t = Tree::Div(Box::new(Tree::Sin(Box::new(Tree::Sub(x(0), x(2))))), x(0));
    let p = [-0.08911971451855312, 0.0, 0.0];
    for i in 0..3 {
        assert!(check_derivative(&t, &p, i).is_ok());
    }
    let t = Tree::Div(Box::new(Tree::Add(x(0), x(0))), x(0));
    let p = [-0.6235017642528476, 0.0, 0.0];
    assert!(check_simplified(&t, &p).is_ok());
    assert!(check_program(&t, &p).is_ok());
    assert!(check_substitution(&t, &p).is_ok());
}

/// The issue-13 examples: `-9.81 + 0/0`, `0*(1/0)`, `1/0 - 1/0` and `0·(1/y)` at `y = 0`
/// are NaN before and after simplification; `0·sin x`, `x − x`, `0·(1/2)` and `0·√(x² + 1)`
/// (operands finite for every finite `x`) still fold to 0, which the planar folding needs.
#[test]
fn singular_operands_are_not_dropped() {
    let nan_trees = [
        Tree::Add(c(-9.81), Box::new(Tree::Div(c(0.0), c(0.0)))),
        Tree::Mul(c(0.0), Box::new(Tree::Div(c(1.0), c(0.0)))),
        Tree::Sub(
            Box::new(Tree::Div(c(1.0), c(0.0))),
            Box::new(Tree::Div(c(1.0), c(0.0))),
        ),
        Tree::Mul(c(0.0), Box::new(Tree::Div(c(1.0), x(1)))),
        Tree::Mul(c(0.0), Box::new(Tree::Ln(x(1)))),
    ];
    for t in &nan_trees {
        let (a, syms, e) = setup(t);
        let v = a.eval(e, &at(&syms, &[0.5, 0.0, 0.0]));
        assert!(v.is_nan(), "{} = {v}", a.display(e));
        assert!(!a.is_zero(e), "{}", a.display(e));
    }
    let sqrt_sum = Tree::Sqrt(Box::new(Tree::Add(Box::new(Tree::Powi(x(0), 2)), c(1.0))));
    let zero_trees = [
        Tree::Mul(c(0.0), Box::new(Tree::Sin(x(0)))),
        Tree::Sub(x(0), x(0)),
        Tree::Mul(c(0.0), Box::new(Tree::Div(c(1.0), c(2.0)))),
        Tree::Mul(c(0.0), Box::new(sqrt_sum.clone())),
        Tree::Mul(c(0.0), Box::new(Tree::Div(x(0), Box::new(sqrt_sum)))),
    ];
    for t in &zero_trees {
        let (a, _, e) = setup(t);
        assert!(a.is_zero(e), "{}", a.display(e));
    }
}

/// A coefficient that would overflow is not folded into a non-finite constant: `1e308·x·10`
/// keeps both numbers, every stored constant is finite, and the value is the unsimplified
/// one (`1e308·x` first, then `·10`: ∞ for x = 1, and 1e308 for x = 0.1 … as rounded).
#[test]
fn overflowing_constants_are_not_folded() {
    let t = Tree::Mul(Box::new(Tree::Mul(c(1e308), x(0))), c(10.0));
    let (a, syms, e) = setup(&t);
    for n in a.reachable(&[e]) {
        if let Some(v) = a.as_number(n) {
            assert!(v.is_finite(), "stored constant {v}");
        }
    }
    assert_eq!(a.eval(e, &at(&syms, &[1.0, 0.0, 0.0])), f64::INFINITY);
    let s = Tree::Add(Box::new(Tree::Add(c(1e308), x(0))), c(1e308));
    let (a, syms, e) = setup(&s);
    assert!(
        a.reachable(&[e])
            .iter()
            .all(|&n| a.as_number(n).is_none_or(f64::is_finite))
    );
    assert_eq!(a.eval(e, &at(&syms, &[0.0, 0.0, 0.0])), f64::INFINITY);
}
