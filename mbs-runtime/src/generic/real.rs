//! The number types the generic solver computes with: plain `f64` for `evaluate`, and a
//! forward-mode dual number ([`Dual`]) that carries one directional derivative, so that
//! `residual_jacobians` differentiates the very same evaluation exactly (one pass per column).
//!
//! A dual number is a few lines; a crate (e.g. `num-dual`) would add a dependency and its own
//! trait zoo for what is needed here: the four arithmetic operations and nine functions.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// A real-number type the kinematics and dynamics are generic over.
pub(crate) trait Real:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
{
    /// A constant (zero derivative).
    fn constant(x: f64) -> Self;
    /// The value part.
    fn value(self) -> f64;
    /// sin(x)
    fn sin(self) -> Self;
    /// cos(x)
    fn cos(self) -> Self;
    /// `(sin x, cos x)` in one call (the value through [`crate::math::sin_cos`], as the
    /// generated code computes it).
    fn sin_cos(self) -> (Self, Self);
    /// tan(x)
    fn tan(self) -> Self;
    /// sqrt(x)
    fn sqrt(self) -> Self;
    /// exp(x)
    fn exp(self) -> Self;
    /// ln(x)
    fn ln(self) -> Self;
    /// |x|
    fn abs(self) -> Self;
    /// atan2(self, x)
    fn atan2(self, x: Self) -> Self;
    /// self^p with a constant exponent p.
    fn powc(self, p: f64) -> Self;
    /// self^e with a variable exponent (through exp(e ln self) where e varies).
    fn powf(self, e: Self) -> Self;
    /// sign(x) (`crate::piecewise::sign`): derivative 0.
    fn sign(self) -> Self;
    /// floor(x) (`crate::math::floor`): derivative 0 (also at the jumps, by convention).
    fn floor(self) -> Self;
    /// max(self, o), NaN if either is; at a tie the mean of the two derivatives.
    fn max(self, o: Self) -> Self;
    /// min(self, o), NaN if either is; at a tie the mean of the two derivatives.
    fn min(self, o: Self) -> Self;
    /// Zero.
    fn zero() -> Self {
        Self::constant(0.0)
    }
}

impl Real for f64 {
    fn constant(x: f64) -> Self {
        x
    }
    fn value(self) -> f64 {
        self
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
    fn sin_cos(self) -> (Self, Self) {
        crate::math::sin_cos(self)
    }
    fn tan(self) -> Self {
        f64::tan(self)
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn exp(self) -> Self {
        f64::exp(self)
    }
    fn ln(self) -> Self {
        f64::ln(self)
    }
    fn abs(self) -> Self {
        f64::abs(self)
    }
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    fn powc(self, p: f64) -> Self {
        f64::powf(self, p)
    }
    fn powf(self, e: Self) -> Self {
        f64::powf(self, e)
    }
    fn sign(self) -> Self {
        crate::piecewise::sign(self)
    }
    fn floor(self) -> Self {
        crate::math::floor(self)
    }
    fn max(self, o: Self) -> Self {
        crate::piecewise::max(self, o)
    }
    fn min(self, o: Self) -> Self {
        crate::piecewise::min(self, o)
    }
}

/// A dual number `v + ε e` with `ε² = 0`: the value and one directional derivative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Dual {
    /// Value.
    pub v: f64,
    /// Derivative along the seeded direction.
    pub e: f64,
}

impl Dual {
    /// A variable with the given value and seed derivative.
    pub fn new(v: f64, e: f64) -> Self {
        Dual { v, e }
    }

    /// Apply a function with value `f` and derivative `df` at `self.v`.
    fn chain(self, f: f64, df: f64) -> Self {
        Dual {
            v: f,
            e: df * self.e,
        }
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.v + o.v, self.e + o.e)
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.v - o.v, self.e - o.e)
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self.v * o.v, self.e * o.v + self.v * o.e)
    }
}

impl Div for Dual {
    type Output = Dual;
    fn div(self, o: Dual) -> Dual {
        let q = self.v / o.v;
        Dual::new(q, (self.e - q * o.e) / o.v)
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual::new(-self.v, -self.e)
    }
}

impl AddAssign for Dual {
    fn add_assign(&mut self, o: Dual) {
        *self = *self + o;
    }
}

impl SubAssign for Dual {
    fn sub_assign(&mut self, o: Dual) {
        *self = *self - o;
    }
}

impl Real for Dual {
    fn constant(x: f64) -> Self {
        Dual::new(x, 0.0)
    }
    fn value(self) -> f64 {
        self.v
    }
    fn sin(self) -> Self {
        self.chain(self.v.sin(), self.v.cos())
    }
    fn cos(self) -> Self {
        self.chain(self.v.cos(), -self.v.sin())
    }
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = crate::math::sin_cos(self.v);
        (self.chain(s, c), self.chain(c, -s))
    }
    fn tan(self) -> Self {
        let t = self.v.tan();
        self.chain(t, 1.0 + t * t)
    }
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s)
    }
    fn exp(self) -> Self {
        let x = self.v.exp();
        self.chain(x, x)
    }
    fn ln(self) -> Self {
        self.chain(self.v.ln(), 1.0 / self.v)
    }
    fn abs(self) -> Self {
        self.chain(self.v.abs(), sign(self.v))
    }
    fn atan2(self, x: Self) -> Self {
        let rho = self.v * self.v + x.v * x.v;
        Dual::new(self.v.atan2(x.v), (x.v * self.e - self.v * x.e) / rho)
    }
    fn powc(self, p: f64) -> Self {
        self.chain(self.v.powf(p), power_slope(self.v, p))
    }
    fn powf(self, e: Self) -> Self {
        let v = self.v.powf(e.v);
        let from_base = power_slope(self.v, e.v) * self.e;
        let from_exponent = if e.e == 0.0 {
            0.0
        } else {
            v * self.v.ln() * e.e
        };
        Dual::new(v, from_base + from_exponent)
    }
    fn sign(self) -> Self {
        Dual::new(crate::piecewise::sign(self.v), 0.0)
    }
    fn floor(self) -> Self {
        // `0 · e`, as the symbolic engine's `0 · da`: zero, or NaN where the seed is.
        Dual::new(crate::math::floor(self.v), 0.0 * self.e)
    }
    fn max(self, o: Self) -> Self {
        select(self, o, crate::piecewise::max(self.v, o.v))
    }
    fn min(self, o: Self) -> Self {
        select(self, o, crate::piecewise::min(self.v, o.v))
    }
}

/// The dual of `min`/`max` with value `v`: the derivative of the operand whose value was
/// selected, the mean of both at a tie, NaN when the value is NaN.
fn select(a: Dual, b: Dual, v: f64) -> Dual {
    let e = if v.is_nan() {
        v
    } else if a.v == b.v {
        0.5 * (a.e + b.e)
    } else if v == a.v {
        a.e
    } else {
        b.e
    };
    Dual::new(v, e)
}

/// The derivative of `|x|`: its sign, zero at zero.
pub(crate) fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// `d(x^p)/dx = p x^(p−1)`, exactly zero for `p = 0` (so `0^0` has slope 0, not NaN).
pub(crate) fn power_slope(x: f64, p: f64) -> f64 {
    if p == 0.0 { 0.0 } else { p * x.powf(p - 1.0) }
}
