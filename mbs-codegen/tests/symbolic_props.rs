//! Property tests of the symbolic engine on random expression trees: simplified values
//! against direct `f64` evaluation of the unsimplified tree, derivatives against central
//! finite differences (Richardson-extrapolated), substitution, and the CSE program against
//! the arena evaluator.

use std::collections::BTreeMap;

use mbs_codegen::symbolic::{Arena, ExprId, Program, SymbolId};
use proptest::prelude::*;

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
        ];
        let binary = prop_oneof![
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Add(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Sub(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Mul(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Div(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Atan2(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Tree::Pow(b(x), b(y))),
        ];
        prop_oneof![2 => binary, 1 => unary]
    })
}

/// Direct evaluation of the tree with plain `f64` arithmetic, returning the value and a
/// first-order rounding-sensitivity magnitude `m`: if every operation (and leaf) is perturbed
/// by a relative `ε`, the result moves by at most about `ε·m`. Two evaluations of
/// algebraically equal expressions therefore agree to a small multiple of `ε·m`, even where
/// cancellation makes the value itself tiny. `singular` is set when an argument sits exactly
/// on a singularity of a derivative (0 under `abs`, `sqrt`, `ln`, a division, a negative power,
/// or the base of `powf`).
struct Direct {
    singular: bool,
}

impl Direct {
    fn eval(&mut self, t: &Tree, x: &[f64; 3]) -> (f64, f64) {
        match t {
            Tree::X(i) => (x[*i], x[*i].abs()),
            Tree::C(c) => (*c, c.abs()),
            Tree::Add(a, b) => {
                let ((a, ma), (b, mb)) = (self.eval(a, x), self.eval(b, x));
                (a + b, ma + mb + (a + b).abs())
            }
            Tree::Sub(a, b) => {
                let ((a, ma), (b, mb)) = (self.eval(a, x), self.eval(b, x));
                (a - b, ma + mb + (a - b).abs())
            }
            Tree::Mul(a, b) => {
                let ((a, ma), (b, mb)) = (self.eval(a, x), self.eval(b, x));
                (a * b, ma * b.abs() + a.abs() * mb + (a * b).abs())
            }
            Tree::Div(a, b) => {
                let ((a, ma), (b, mb)) = (self.eval(a, x), self.eval(b, x));
                self.mark(b);
                let v = a / b;
                (v, ma / b.abs() + v.abs() * mb / b.abs() + v.abs())
            }
            Tree::Neg(a) => {
                let (a, ma) = self.eval(a, x);
                (-a, ma)
            }
            Tree::Powi(a, n) => {
                let (a, ma) = self.eval(a, x);
                if *n < 0 {
                    self.mark(a);
                }
                let v = a.powi(*n);
                (v, (f64::from(*n) * a.powi(n - 1)).abs() * ma + v.abs())
            }
            Tree::Sin(a) => {
                let (a, ma) = self.eval(a, x);
                (a.sin(), a.cos().abs() * ma + a.sin().abs())
            }
            Tree::Cos(a) => {
                let (a, ma) = self.eval(a, x);
                (a.cos(), a.sin().abs() * ma + a.cos().abs())
            }
            Tree::Tan(a) => {
                let (a, ma) = self.eval(a, x);
                (a.tan(), ma / a.cos().powi(2) + a.tan().abs())
            }
            Tree::Exp(a) => {
                let (a, ma) = self.eval(a, x);
                (a.exp(), a.exp() * ma + a.exp())
            }
            Tree::Ln(a) => {
                let (a, ma) = self.eval(a, x);
                self.mark(a);
                (a.ln(), ma / a.abs() + a.ln().abs())
            }
            Tree::Sqrt(a) => {
                let (a, ma) = self.eval(a, x);
                self.mark(a);
                (a.sqrt(), ma / (2.0 * a.sqrt()) + a.sqrt())
            }
            Tree::Abs(a) => {
                let (a, ma) = self.eval(a, x);
                self.mark(a);
                (a.abs(), ma)
            }
            Tree::Atan2(y, xx) => {
                let ((y, my), (xv, mx)) = (self.eval(y, x), self.eval(xx, x));
                self.mark(xv * xv + y * y);
                let v = y.atan2(xv);
                (
                    v,
                    (xv.abs() * my + y.abs() * mx) / (xv * xv + y * y) + v.abs(),
                )
            }
            Tree::Pow(a, b) => {
                let ((a, ma), (b, mb)) = (self.eval(a, x), self.eval(b, x));
                self.mark(a);
                let v = a.powf(b);
                let m = (b * a.powf(b - 1.0)).abs() * ma + (v * a.ln()).abs() * mb + v.abs();
                (v, m)
            }
        }
    }

    fn mark(&mut self, v: f64) {
        if v == 0.0 {
            self.singular = true;
        }
    }
}

fn direct(t: &Tree, x: &[f64; 3]) -> (f64, f64, bool) {
    let mut d = Direct { singular: false };
    let (v, m) = d.eval(t, x);
    (v, m, d.singular)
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
    }
}

fn setup(t: &Tree) -> (Arena, [SymbolId; 3], ExprId) {
    let mut a = Arena::new();
    let syms = [a.symbol("x0"), a.symbol("x1"), a.symbol("x2")];
    let e = build(&mut a, t, &syms);
    (a, syms, e)
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    [-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64]
}

/// Central difference with one Richardson step (error O(h⁴)).
fn richardson(t: &Tree, x: &[f64; 3], i: usize, h: f64) -> f64 {
    let at = |d: f64| {
        let mut y = *x;
        y[i] += d;
        direct(t, &y).0
    };
    let central = |h: f64| (at(h) - at(-h)) / (2.0 * h);
    (4.0 * central(h / 2.0) - central(h)) / 3.0
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, failure_persistence: None, ..ProptestConfig::default() })]

    /// Simplification preserves the value: the simplified DAG evaluates to the directly
    /// evaluated unsimplified tree within 1e-12 relative to the rounding-sensitivity
    /// magnitude (≥ |value|; ε·m is the rounding noise of either evaluation order), wherever
    /// the unsimplified tree is defined (finite).
    #[test]
    fn simplified_value_matches_unsimplified(t in tree(true), x in point()) {
        let (v, m, _) = direct(&t, &x);
        prop_assume!(v.is_finite() && m.is_finite());
        let (a, syms, e) = setup(&t);
        let s = a.eval(e, &|s| x[syms.iter().position(|k| *k == s).unwrap()]);
        prop_assert!((s - v).abs() <= 1e-12 * m, "simplified {s} vs direct {v} (m = {m}) for {}", a.display(e));
    }

    /// ∂e/∂x_i against Richardson-extrapolated central differences of the unsimplified tree,
    /// relative 1e-6. Skipped at points where the derivative does not exist or the finite
    /// difference is not converged (two step sizes disagree by more than 1e-8 relative).
    #[test]
    fn derivative_matches_finite_differences(t in tree(false), x in point(), i in 0..3usize) {
        let (v, m, singular) = direct(&t, &x);
        prop_assume!(v.is_finite() && m.is_finite() && !singular);
        let h = 1e-3;
        let (r1, r2) = (richardson(&t, &x, i, h), richardson(&t, &x, i, h / 2.0));
        prop_assume!(r1.is_finite() && r2.is_finite());
        // Richardson error O(h⁴·f⁽⁵⁾) halves 16× per halving: convergence check.
        prop_assume!((r1 - r2).abs() <= 1e-8 * r2.abs().max(1e-3 * m));
        let (mut a, syms, e) = setup(&t);
        let d = a.diff(e, syms[i]);
        let sym = a.eval(d, &|s| x[syms.iter().position(|k| *k == s).unwrap()]);
        // Relative 1e-6; the absolute floor 1e-9·m covers true zeros, where the finite
        // difference carries rounding noise of order ε·m/h ≈ 1e-13·m.
        let tol = 1e-6 * sym.abs().max(r2.abs()) + 1e-9 * m;
        prop_assert!((sym - r2).abs() <= tol, "d/dx{i}: symbolic {sym} vs FD {r2} for {}", a.display(e));
    }

    /// The CSE program computes the same values as the arena evaluator, for an expression
    /// and its three partial derivatives together (shared subexpressions across outputs).
    #[test]
    fn program_matches_arena_eval(t in tree(true), x in point()) {
        let (mut a, syms, e) = setup(&t);
        let mut outs = vec![e];
        for s in syms {
            outs.push(a.diff(e, s));
        }
        let value = |s: SymbolId| x[syms.iter().position(|k| *k == s).unwrap()];
        let p = Program::new(&a, &outs);
        let mut got = vec![0.0; outs.len()];
        p.eval(&value, &mut got);
        for (o, g) in outs.iter().zip(&got) {
            let want = a.eval(*o, &value);
            prop_assert!(want.is_nan() && g.is_nan() || (want - g).abs() <= 1e-12 * want.abs().max(1.0) || want == *g,
                "program {g} vs arena {want}");
        }
        prop_assert!(p.op_counts_after().total() <= p.op_counts_before().total());
    }

    /// Substituting x0 := x1·x2 + 0.5 agrees with evaluating the tree at that point.
    #[test]
    fn substitution_matches_direct(t in tree(true), x in point()) {
        let y = [x[1] * x[2] + 0.5, x[1], x[2]];
        let (v, m, _) = direct(&t, &y);
        prop_assume!(v.is_finite() && m.is_finite());
        let (mut a, syms, e) = setup(&t);
        let (v1, v2) = (a.var(syms[1]), a.var(syms[2]));
        let prod = a.mul(v1, v2);
        let half = a.num(0.5);
        let r = a.add(prod, half);
        let map = BTreeMap::from([(syms[0], r)]);
        let sub = a.substitute(e, &map);
        prop_assert!(!a.depends_on(sub, syms[0]));
        let s = a.eval(sub, &|s| x[syms.iter().position(|k| *k == s).unwrap()]);
        // The substituted value x1·x2 + 0.5 is itself rounded: a relative perturbation of x0.
        let m_sub = m + (x[1] * x[2]).abs() * 4.0 * m;
        prop_assert!((s - v).abs() <= 1e-12 * m_sub, "{s} vs {v} (m = {m})");
    }
}
