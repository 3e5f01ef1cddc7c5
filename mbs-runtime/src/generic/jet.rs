//! Second-order forward jets along the velocity, evaluated over the kinematic tape.
//!
//! For every slot `v(y^b)` the jet holds the value, the gradient `∂v/∂y^b` (f^b entries), the
//! first directional derivative `d1 = ∇v · ẏ` (= `v̇`) and the second `d2 = ẏᵀ ∇²v ẏ` (the
//! part of `v̈` that does not involve `ÿ`). The rules are the chain rule of a univariate Taylor
//! expansion along `ẏ`: for `φ(a)`: `d1 = φ′ a1`, `d2 = φ′ a2 + φ″ a1²`; for `a·b`:
//! `d2 = a2 b + 2 a1 b1 + a b2`.

use mbs_spec::Function;

use super::real::Real;
use super::tape::{Op, Tape};

/// Preallocated jet storage for one tape.
#[derive(Clone, Debug)]
pub(crate) struct Jets<S> {
    /// Gradient length, `f^b`.
    pub n: usize,
    /// Values.
    pub v: Vec<S>,
    /// First directional derivatives `∇v · ẏ`.
    pub d1: Vec<S>,
    /// Second directional derivatives `ẏᵀ ∇²v ẏ`.
    pub d2: Vec<S>,
    /// Gradients, slot-major: slot `k` occupies `g[k n .. (k+1) n]`.
    pub g: Vec<S>,
    /// Per prescribed coordinate `[y_p, ẏ_p, ÿ_p]`: the leaves [`Op::Prescribed`] of the
    /// kinematic tape (a motion along the curve, gradient zero: not a coordinate of `y^b`).
    pub motion: Vec<[S; 3]>,
    /// Time `t` (s): on the motion tape the leaf [`Op::Time`] is the curve parameter
    /// (`d1 = 1`, `d2 = 0`), so a slot's `d1`, `d2` are its exact `d/dt`, `d²/dt²`.
    pub time: S,
}

impl<S: Real> Jets<S> {
    /// Storage for `slots` jets of gradient length `n`.
    pub fn new(slots: usize, n: usize) -> Self {
        Jets {
            n,
            v: vec![S::zero(); slots],
            d1: vec![S::zero(); slots],
            d2: vec![S::zero(); slots],
            g: vec![S::zero(); slots * n],
            motion: Vec::new(),
            time: S::zero(),
        }
    }

    /// The same, with room for `count` prescribed motions.
    pub fn with_motions(mut self, count: usize) -> Self {
        self.motion = vec![[S::zero(); 3]; count];
        self
    }

    /// The gradient of slot `k`.
    pub fn gradient(&self, k: usize) -> &[S] {
        &self.g[k * self.n..(k + 1) * self.n]
    }

    /// Slot `k` = `φ(a)` with `φ(a) = f0`, `φ′ = f1`, `φ″ = f2`.
    fn unary(&mut self, k: usize, a: usize, f0: S, f1: S, f2: S) {
        let (a1, a2) = (self.d1[a], self.d2[a]);
        self.v[k] = f0;
        self.d1[k] = f1 * a1;
        self.d2[k] = f1 * a2 + f2 * a1 * a1;
        self.combine(k, a, f1, a, S::zero());
    }

    /// Gradient of slot `k` = `ca ∇a + cb ∇b`.
    fn combine(&mut self, k: usize, a: usize, ca: S, b: usize, cb: S) {
        let n = self.n;
        let (done, rest) = self.g.split_at_mut(k * n);
        let (ga, gb) = (&done[a * n..(a + 1) * n], &done[b * n..(b + 1) * n]);
        for ((out, &x), &z) in rest[..n].iter_mut().zip(ga).zip(gb) {
            *out = ca * x + cb * z;
        }
    }

    /// A constant (or unused) slot: value `v`, every derivative zero.
    fn constant(&mut self, k: usize, v: S) {
        let n = self.n;
        self.v[k] = v;
        self.d1[k] = S::zero();
        self.d2[k] = S::zero();
        self.g[k * n..(k + 1) * n].fill(S::zero());
    }
}

impl Tape {
    /// Evaluate the kinematic tape with jets at `(y^b, ẏ^b)`; `folded` are the folded
    /// parameter constants.
    pub fn evaluate_jets<S: Real>(&self, folded: &[f64], y: &[S], yd: &[S], jets: &mut Jets<S>) {
        let one = S::constant(1.0);
        let two = S::constant(2.0);
        for (k, &op) in self.ops.iter().enumerate() {
            match op {
                Op::Folded(p) => jets.constant(k, S::constant(folded[p])),
                Op::Coordinate(i) => {
                    jets.constant(k, y[i]);
                    jets.d1[k] = yd[i];
                    jets.g[k * jets.n + i] = one;
                }
                Op::Neg(a) => {
                    let m = -one;
                    jets.unary(k, a, -jets.v[a], m, S::zero());
                }
                Op::Add(a, b) | Op::Sub(a, b) => {
                    let s = if matches!(op, Op::Add(..)) { one } else { -one };
                    jets.v[k] = jets.v[a] + s * jets.v[b];
                    jets.d1[k] = jets.d1[a] + s * jets.d1[b];
                    jets.d2[k] = jets.d2[a] + s * jets.d2[b];
                    jets.combine(k, a, one, b, s);
                }
                Op::Mul(a, b) => {
                    let (va, vb) = (jets.v[a], jets.v[b]);
                    let (a1, b1) = (jets.d1[a], jets.d1[b]);
                    jets.v[k] = va * vb;
                    jets.d1[k] = a1 * vb + va * b1;
                    jets.d2[k] = jets.d2[a] * vb + two * a1 * b1 + va * jets.d2[b];
                    jets.combine(k, a, vb, b, va);
                }
                Op::Div(a, b) => {
                    // q = a / b, so a = q b: q1 = (a1 − q b1)/b, q2 = (a2 − 2 q1 b1 − q b2)/b.
                    let (va, vb) = (jets.v[a], jets.v[b]);
                    let q = va / vb;
                    let b1 = jets.d1[b];
                    let q1 = (jets.d1[a] - q * b1) / vb;
                    jets.v[k] = q;
                    jets.d1[k] = q1;
                    jets.d2[k] = (jets.d2[a] - two * q1 * b1 - q * jets.d2[b]) / vb;
                    jets.combine(k, a, one / vb, b, -q / vb);
                }
                Op::PowFolded(a, p) => {
                    let (x, p) = (jets.v[a], folded[p]);
                    let f1 = if p == 0.0 {
                        S::zero()
                    } else {
                        x.powc(p - 1.0) * S::constant(p)
                    };
                    let f2 = if p == 0.0 || p == 1.0 {
                        S::zero()
                    } else {
                        x.powc(p - 2.0) * S::constant(p * (p - 1.0))
                    };
                    jets.unary(k, a, x.powc(p), f1, f2);
                }
                Op::Pow(a, b) => {
                    // a^b = exp(w) with w = b ln a.
                    let (va, vb) = (jets.v[a], jets.v[b]);
                    let (a1, b1) = (jets.d1[a], jets.d1[b]);
                    let ln_a = va.ln();
                    let l1 = a1 / va;
                    let l2 = jets.d2[a] / va - l1 * l1;
                    let w1 = b1 * ln_a + vb * l1;
                    let w2 = jets.d2[b] * ln_a + two * b1 * l1 + vb * l2;
                    let v = va.powf(vb);
                    jets.v[k] = v;
                    jets.d1[k] = v * w1;
                    jets.d2[k] = v * (w2 + w1 * w1);
                    jets.combine(k, a, v * vb / va, b, v * ln_a);
                }
                Op::Atan2(a, b) => {
                    // θ = atan2(s, c), ρ = s² + c²: θ1 = (c s1 − s c1)/ρ,
                    // θ2 = (c s2 − s c2)/ρ − θ1 ρ1/ρ with ρ1 = 2 (s s1 + c c1).
                    let (s, c) = (jets.v[a], jets.v[b]);
                    let (s1, c1) = (jets.d1[a], jets.d1[b]);
                    let rho = s * s + c * c;
                    let theta1 = (c * s1 - s * c1) / rho;
                    let rho1 = two * (s * s1 + c * c1);
                    jets.v[k] = s.atan2(c);
                    jets.d1[k] = theta1;
                    jets.d2[k] = (c * jets.d2[a] - s * jets.d2[b]) / rho - theta1 * rho1 / rho;
                    jets.combine(k, a, c / rho, b, -s / rho);
                }
                Op::Call(f, a) => {
                    let x = jets.v[a];
                    let (f0, f1, f2) = match f {
                        Function::Sin => {
                            let (s, c) = x.sin_cos();
                            (s, c, -s)
                        }
                        Function::Cos => {
                            let (s, c) = x.sin_cos();
                            (c, -s, -c)
                        }
                        Function::Tan => {
                            let t = x.tan();
                            let sec2 = one + t * t;
                            (t, sec2, two * t * sec2)
                        }
                        Function::Sqrt => {
                            let r = x.sqrt();
                            (r, S::constant(0.5) / r, S::constant(-0.25) / (r * x))
                        }
                        Function::Exp => {
                            let e = x.exp();
                            (e, e, e)
                        }
                        Function::Ln => (x.ln(), one / x, -one / (x * x)),
                        Function::Abs => (
                            x.abs(),
                            S::constant(super::real::sign(x.value())),
                            S::zero(),
                        ),
                        // Derivative 0, also at the jump (the convention of the spec).
                        Function::Sign => (x.sign(), S::zero(), S::zero()),
                        // A staircase: derivatives 0 between the jumps, and by convention at
                        // them.
                        Function::Floor => (x.floor(), S::zero(), S::zero()),
                        // Lowered to binary operations; never a one-argument call.
                        Function::Atan2
                        | Function::Max
                        | Function::Min
                        | Function::SmoothStep
                        | Function::Mod => (S::constant(f64::NAN), S::zero(), S::zero()),
                    };
                    jets.unary(k, a, f0, f1, f2);
                }
                Op::Max(a, b) | Op::Min(a, b) => {
                    // The selected operand's jet; at a tie the mean of both (the spec's
                    // derivative convention at the kink); NaN if either value is.
                    let (va, vb) = (jets.v[a], jets.v[b]);
                    let v = if matches!(op, Op::Max(..)) {
                        va.max(vb)
                    } else {
                        va.min(vb)
                    };
                    let (wa, wb) = if v.value().is_nan() {
                        (S::constant(f64::NAN), S::constant(f64::NAN))
                    } else if va.value() == vb.value() {
                        (S::constant(0.5), S::constant(0.5))
                    } else if v.value() == va.value() {
                        (one, S::zero())
                    } else {
                        (S::zero(), one)
                    };
                    jets.v[k] = v;
                    jets.d1[k] = wa * jets.d1[a] + wb * jets.d1[b];
                    jets.d2[k] = wa * jets.d2[a] + wb * jets.d2[b];
                    jets.combine(k, a, wa, b, wb);
                }
                Op::Prescribed(j) => {
                    let [v, v1, v2] = jets.motion[j];
                    jets.constant(k, v);
                    jets.d1[k] = v1;
                    jets.d2[k] = v2;
                }
                // Only on the motion tape (validation keeps `t` out of frame placements).
                Op::Time => {
                    jets.constant(k, jets.time);
                    jets.d1[k] = one;
                }
                // Parameter-tape and load-tape leaves never appear on the kinematic or motion
                // tape (inputs only where the spec gives the derivatives: evaluated as values).
                Op::Literal(_)
                | Op::Number(_)
                | Op::Derived(..)
                | Op::Input(_)
                | Op::Velocity(_)
                | Op::Kinematic(_) => jets.constant(k, S::constant(f64::NAN)),
            }
        }
    }
}
