//! First-order rounding analysis for the property tests: the direct `f64` evaluation of an
//! unsimplified [`Tree`], and a reference analysis of an arena DAG, each giving a value, a
//! rounding-sensitivity magnitude and the domain flags raised on the way.

use std::collections::HashMap;

use mbs_codegen::symbolic::{Arena, ExprId, Func, Node, SymbolId};

use super::Tree;

/// A value and its first-order rounding-sensitivity magnitude `m`: if every operation (and
/// leaf) is perturbed by a relative `ε`, the value moves by at most about `ε·m`. Two
/// evaluations of algebraically equal expressions (or of one expression in two operation
/// orders) therefore agree to a small multiple of `ε·m`, even where cancellation makes the
/// value itself tiny.
pub type Vm = (f64, f64);

/// The rounding analysis of single operations, shared by the tree and the DAG evaluators,
/// with the flags it raises along the way.
#[derive(Default)]
pub struct Rounding {
    /// An argument sits exactly on a singularity of a derivative: 0 under `abs`, `sqrt`,
    /// `ln`, a division, a negative power, the base of `powf`, or `atan2(0, 0)`.
    pub singular: bool,
    /// Outside the real domain the engine works in: an intermediate value is not finite, or
    /// an `atan2(y, x)` is evaluated on its branch cut `y = 0, x ≤ 0`, where the result
    /// (`±π`, or `0` vs `π` at the origin) depends on the sign of a zero.
    pub off_domain: bool,
}

impl Rounding {
    fn mark_singular(&mut self, v: f64) {
        if v == 0.0 {
            self.singular = true;
        }
    }

    /// Records the result of one operation.
    fn out(&mut self, (v, m): Vm) -> Vm {
        if !v.is_finite() {
            self.off_domain = true;
        }
        (v, m)
    }

    /// An n-ary sum (left to right, as the arena evaluates it): each of the `n − 1`
    /// roundings is relative to a partial sum, bounded by `Σ|v_i|` (by `|v|` for the last).
    fn sum(&mut self, terms: &[Vm]) -> Vm {
        let v = terms.iter().fold(0.0, |acc, t| acc + t.0);
        let abs: f64 = terms.iter().map(|t| t.0.abs()).sum();
        let inner: f64 = terms.iter().map(|t| t.1).sum();
        let partial = terms.len().saturating_sub(2) as f64 * abs;
        self.out((v, inner + partial + v.abs()))
    }

    /// An n-ary product of already evaluated factors (value `v`, computed by the caller in
    /// its own order): a relative rounding of any partial product is a relative error of
    /// the result, so the `n − 1` roundings add `(n − 1)·|v|`.
    fn product(&mut self, v: f64, factors: &[Vm]) -> Vm {
        let mut m = (factors.len().saturating_sub(1)) as f64 * v.abs();
        for (i, (_, mi)) in factors.iter().enumerate() {
            let others: f64 = factors
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, f)| f.0.abs())
                .product();
            m += mi * others;
        }
        self.out((v, m))
    }

    fn div(&mut self, (a, ma): Vm, (b, mb): Vm) -> Vm {
        self.mark_singular(b);
        let v = a / b;
        self.out((v, ma / b.abs() + v.abs() * mb / b.abs() + v.abs()))
    }

    fn powi(&mut self, (a, ma): Vm, n: i32) -> Vm {
        if n == 0 {
            return (1.0, 0.0);
        }
        if n < 0 {
            self.mark_singular(a);
        }
        let v = a.powi(n);
        let dv = (f64::from(n) * a.powi(n - 1)).abs();
        self.out((v, dv * ma + f64::from(n.unsigned_abs()) * v.abs()))
    }

    fn call(&mut self, f: Func, (a, ma): Vm) -> Vm {
        let v = f.apply(a);
        let slope = match f {
            Func::Sqrt => {
                self.mark_singular(a);
                1.0 / (2.0 * v)
            }
            Func::Sin => a.cos().abs(),
            Func::Cos => a.sin().abs(),
            Func::Tan => 1.0 / a.cos().powi(2),
            Func::Exp => v,
            Func::Ln => {
                self.mark_singular(a);
                1.0 / a.abs()
            }
            Func::Abs => {
                self.mark_singular(a);
                1.0
            }
            // A jump at 0: where rounding alone can flip the argument's sign, the two
            // evaluations may legitimately differ by up to 2, so the point is off the domain.
            Func::Sign => {
                self.mark_singular(a);
                self.near_jump(a, ma);
                0.0
            }
            // Jumps at every integer: off the domain within rounding of one.
            Func::Floor => {
                self.near_jump(a - a.round(), ma);
                0.0
            }
        };
        self.out((v, slope * ma + v.abs()))
    }

    /// The value of `a` is within its rounding sensitivity of 0 (a jump or branch switch).
    fn near_jump(&mut self, a: f64, ma: f64) {
        if a.abs() <= 1e3 * f64::EPSILON * ma {
            self.off_domain = true;
        }
    }

    /// `max`/`min`: continuous, the selected operand's value, as sensitive as either.
    fn select(&mut self, v: f64, (a, ma): Vm, (b, mb): Vm) -> Vm {
        self.near_jump(a - b, ma + mb);
        self.out((v, ma.max(mb)))
    }

    fn pow(&mut self, (a, ma): Vm, (b, mb): Vm) -> Vm {
        self.mark_singular(a);
        let v = a.powf(b);
        // For a < 0, ln a is NaN: powf is discontinuous in the exponent there, m is NaN
        // and the point is skipped.
        let m = (b * a.powf(b - 1.0)).abs() * ma + (v * a.ln()).abs() * mb + v.abs();
        self.out((v, m))
    }

    fn atan2(&mut self, (y, my): Vm, (x, mx): Vm) -> Vm {
        let r2 = x * x + y * y;
        self.mark_singular(r2);
        if y == 0.0 && x <= 0.0 {
            self.off_domain = true;
        }
        let v = y.atan2(x);
        self.out((v, (x.abs() * my + y.abs() * mx) / r2 + v.abs()))
    }
}

/// Direct evaluation of the unsimplified tree with plain `f64` arithmetic.
fn direct_eval(r: &mut Rounding, t: &Tree, x: &[f64; 3]) -> Vm {
    let mut ev = |t: &Tree| direct_eval(r, t, x);
    match t {
        Tree::X(i) => (x[*i], x[*i].abs()),
        Tree::C(c) => (*c, c.abs()),
        Tree::Add(a, b) => {
            let (a, b) = (ev(a), ev(b));
            r.sum(&[a, b])
        }
        Tree::Sub(a, b) => {
            let (a, (b, mb)) = (ev(a), ev(b));
            r.sum(&[a, (-b, mb)])
        }
        Tree::Mul(a, b) => {
            let (a, b) = (ev(a), ev(b));
            r.product(a.0 * b.0, &[a, b])
        }
        Tree::Div(a, b) => {
            let (a, b) = (ev(a), ev(b));
            r.div(a, b)
        }
        Tree::Neg(a) => {
            let (a, ma) = ev(a);
            (-a, ma)
        }
        Tree::Powi(a, n) => {
            let a = ev(a);
            r.powi(a, *n)
        }
        Tree::Sin(a) => {
            let a = ev(a);
            r.call(Func::Sin, a)
        }
        Tree::Cos(a) => {
            let a = ev(a);
            r.call(Func::Cos, a)
        }
        Tree::Tan(a) => {
            let a = ev(a);
            r.call(Func::Tan, a)
        }
        Tree::Exp(a) => {
            let a = ev(a);
            r.call(Func::Exp, a)
        }
        Tree::Ln(a) => {
            let a = ev(a);
            r.call(Func::Ln, a)
        }
        Tree::Sqrt(a) => {
            let a = ev(a);
            r.call(Func::Sqrt, a)
        }
        Tree::Abs(a) => {
            let a = ev(a);
            r.call(Func::Abs, a)
        }
        Tree::Atan2(y, xx) => {
            let (y, xx) = (ev(y), ev(xx));
            r.atan2(y, xx)
        }
        Tree::Pow(a, b) => {
            let (a, b) = (ev(a), ev(b));
            r.pow(a, b)
        }
        Tree::Sign(a) => {
            let a = ev(a);
            r.call(Func::Sign, a)
        }
        Tree::Floor(a) => {
            let a = ev(a);
            r.call(Func::Floor, a)
        }
        Tree::Max(a, b) => {
            let (a, b) = (ev(a), ev(b));
            r.select(mbs_spec::piecewise::max(a.0, b.0), a, b)
        }
        Tree::Min(a, b) => {
            let (a, b) = (ev(a), ev(b));
            r.select(mbs_spec::piecewise::min(a.0, b.0), a, b)
        }
    }
}

/// The direct value, its sensitivity magnitude and the flags raised.
pub fn direct(t: &Tree, x: &[f64; 3]) -> (f64, f64, Rounding) {
    let mut r = Rounding::default();
    let (v, m) = direct_eval(&mut r, t, x);
    (v, m, r)
}

/// The rounding analysis of `e` over the arena DAG, with values computed as
/// `Arena::eval` computes them (a product's negative powers collected into one
/// denominator); `None` outside the real domain or where `m` is not finite.
pub fn arena_reference(a: &Arena, e: ExprId, x: &dyn Fn(SymbolId) -> f64) -> Option<Vm> {
    let mut r = Rounding::default();
    let mut at: HashMap<ExprId, Vm> = HashMap::new();
    for n in a.reachable(&[e]) {
        let get = |c: &ExprId| at[c];
        let vm = match a.node(n) {
            Node::Num(v) => (*v, v.abs()),
            Node::Var(s) => (x(*s), x(*s).abs()),
            Node::Add(t) => r.sum(&t.iter().map(get).collect::<Vec<_>>()),
            Node::Mul(f) => {
                let (mut num, mut den) = (1.0, None::<f64>);
                for c in f.iter() {
                    match a.node(*c) {
                        Node::Powi(b, k) if *k < 0 => {
                            let d = at[b].0.powi(-*k);
                            den = Some(den.map_or(d, |p| p * d));
                        }
                        _ => num *= at[c].0,
                    }
                }
                let v = den.map_or(num, |d| num / d);
                r.product(v, &f.iter().map(get).collect::<Vec<_>>())
            }
            Node::Powi(b, k) if *k < 0 => {
                let d = r.powi(at[b], -*k);
                r.div((1.0, 0.0), d)
            }
            Node::Powi(b, k) => r.powi(at[b], *k),
            Node::Pow([b, p]) => r.pow(at[b], at[p]),
            Node::Call(f, c) => r.call(*f, at[c]),
            Node::Atan2([y, xx]) => r.atan2(at[y], at[xx]),
            Node::Max([p, q]) => r.select(mbs_spec::piecewise::max(at[p].0, at[q].0), at[p], at[q]),
            Node::Min([p, q]) => r.select(mbs_spec::piecewise::min(at[p].0, at[q].0), at[p], at[q]),
        };
        at.insert(n, vm);
    }
    let (v, m) = at[&e];
    (!r.off_domain && m.is_finite()).then_some((v, m))
}
