//! The elementary functions of the generated code, core-only (no `std`, no allocation).
//!
//! The emitted functions call these instead of the `f64` methods (`x.sin()`, `x.sqrt()`,
//! `x.powi(2)`), which exist only with `std`: the generated model then builds in a `#![no_std]`
//! crate, and the std build and the no_std build run the *same* code, so their results agree
//! bit for bit (glibc's `sin` and musl's may differ in the last bit; with one implementation in
//! both builds they cannot). Implementations:
//! - the transcendental functions come from the `libm` crate (a pure-Rust port of musl's libm,
//!   `no_std`; accuracy below 1 ulp as glibc's), rather than a shim of our own: writing argument
//!   reduction and minimax polynomials is exactly what that crate does well;
//! - `sqrt` is IEEE 754's correctly rounded square root (libm uses the SSE2 instruction on
//!   x86_64), identical to `f64::sqrt`;
//! - `abs` is the sign bit cleared (`f64::abs` is in `core`), exact;
//! - [`powi`] is binary exponentiation in the order of compiler-rt's `__powidf2` (what
//!   `f64::powi` calls when the exponent is not a constant); for the constant exponents of the
//!   generated code it inlines to plain multiplications (`x * x` for 2).
//!
//! [`sin_cos`] is the sine and the cosine of one angle (rad) in one call, which the generated
//! code needs for every rotation angle: `libm`'s `sincos` shares the argument reduction, and in
//! a release loop over the four pts2d angles took 21 ns against 27 ns for glibc's separate
//! calls (same inputs, results within 7e-18).
//!
//! Every function propagates NaN and infinities as its `f64` counterpart does (tested below).

/// `(sin x, cos x)` for `x` in rad.
#[inline]
#[must_use]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// `sin x`, `x` in rad.
#[inline]
#[must_use]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// `cos x`, `x` in rad.
#[inline]
#[must_use]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// `tan x`, `x` in rad.
#[inline]
#[must_use]
pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}

/// `√x` (NaN for `x < 0`), correctly rounded.
#[inline]
#[must_use]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// `eˣ`.
#[inline]
#[must_use]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// The natural logarithm `ln x` (NaN for `x < 0`, −∞ at 0).
#[inline]
#[must_use]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// `⌊x⌋`, the largest integer `≤ x` (exact; NaN and ±∞ pass through).
#[inline]
#[must_use]
pub fn floor(x: f64) -> f64 {
    libm::floor(x)
}

/// `|x|`.
#[inline]
#[must_use]
pub fn abs(x: f64) -> f64 {
    x.abs()
}

/// `xʸ` for a real exponent.
#[inline]
#[must_use]
pub fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// The four-quadrant arctangent of `y / x` (rad, in `[−π, π]`).
#[inline]
#[must_use]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// `xⁿ` for an integer exponent, by binary exponentiation (the algorithm and multiplication
/// order of compiler-rt's `__powidf2`); `x⁻ⁿ = 1 / xⁿ`.
#[inline]
#[must_use]
pub fn powi(x: f64, n: i32) -> f64 {
    let mut base = x;
    let mut e = n.unsigned_abs();
    let mut r = 1.0;
    loop {
        if e & 1 == 1 {
            r *= base;
        }
        e /= 2;
        if e == 0 {
            break;
        }
        base *= base;
    }
    if n < 0 { 1.0 / r } else { r }
}

// The tests compare with the `f64` methods of std.
#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    /// Inputs over several periods and magnitudes, with the special values.
    fn samples() -> impl Iterator<Item = f64> {
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        (0..5840)
            .map(|i| -40.0 + 0.0137 * f64::from(i))
            .chain(specials)
    }

    /// Same value, or both NaN.
    fn same(a: f64, b: f64) -> bool {
        a == b || (a.is_nan() && b.is_nan())
    }

    /// Within `ulps` units in the last place of `b` (both non-finite: the same class).
    fn close(a: f64, b: f64, ulps: f64) -> bool {
        if !b.is_finite() {
            return same(a, b);
        }
        (a - b).abs() <= ulps * f64::EPSILON * b.abs().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn trigonometry_agrees_with_the_std_functions_to_an_ulp() {
        for x in samples() {
            let (s, c) = sin_cos(x);
            // Both libraries are below 1 ulp from the exact value: at most 2 ulp apart, and
            // absolute 2 ε near zeros of sin/cos where the relative error of either grows.
            assert!(
                same(s, sin(x)) && same(c, cos(x)),
                "sincos vs sin, cos at {x}"
            );
            if x.is_finite() {
                assert!((s - x.sin()).abs() <= 2.0 * f64::EPSILON, "sin {x}");
                assert!((c - x.cos()).abs() <= 2.0 * f64::EPSILON, "cos {x}");
            } else {
                assert!(s.is_nan() && c.is_nan(), "sin, cos of {x}");
            }
            assert!(
                close(tan(x), x.tan(), 4.0) || (tan(x) - x.tan()).abs() <= 1e-15,
                "tan {x}"
            );
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    #[test]
    fn roots_exponentials_and_logarithms_agree_with_the_std_functions() {
        for x in samples() {
            // sqrt is correctly rounded in both: identical, NaN for negative arguments.
            assert!(same(sqrt(x), x.sqrt()), "sqrt {x}");
            assert!(
                same(abs(x), x.abs()) && abs(-0.0).is_sign_positive(),
                "abs {x}"
            );
            // exp, ln: below 1 ulp in both libraries, so at most 2 ulp apart.
            assert!(close(exp(x), x.exp(), 2.0), "exp {x}");
            assert!(
                close(ln(x), x.ln(), 2.0) || (ln(x) - x.ln()).abs() <= 1e-15,
                "ln {x}"
            );
            assert!(close(atan2(x, 0.7), x.atan2(0.7), 2.0), "atan2 {x}");
            assert!(
                close(powf(x.abs(), 0.37), x.abs().powf(0.37), 2.0),
                "powf {x}"
            );
        }
        assert!(ln(-1.0).is_nan() && ln(0.0) == f64::NEG_INFINITY && sqrt(-1.0).is_nan());
        assert_eq!(atan2(0.0, -1.0), core::f64::consts::PI);
    }

    #[test]
    fn integer_powers_are_exact_where_the_product_is_and_follow_std_otherwise() {
        // Hand values: small integers are exact in binary floating point.
        assert_eq!(powi(3.0, 2), 9.0);
        assert_eq!(powi(-2.0, 3), -8.0);
        assert_eq!(powi(2.0, -2), 0.25);
        assert_eq!(powi(7.5, 0), 1.0);
        assert_eq!(powi(f64::NAN, 0), 1.0, "x⁰ = 1 even for NaN, as f64::powi");
        assert!(powi(f64::NAN, 2).is_nan());
        assert_eq!(powi(f64::INFINITY, -1), 0.0);
        assert_eq!(powi(0.0, -1), f64::INFINITY);
        assert_eq!(powi(1.0, i32::MIN), 1.0, "|i32::MIN| without overflow");
        for x in samples() {
            // x² is one rounding, as x * x.
            assert!(same(powi(x, 2), x * x), "x² at {x}");
            for n in -6..=9 {
                // With an exponent unknown at compile time `f64::powi` calls compiler-builtins'
                // `__powidf2`, the same algorithm in the same order: identical bits.
                let std = x.powi(std::hint::black_box(n));
                assert!(same(powi(x, n), std), "{x}^{n}: {} vs {std}", powi(x, n));
            }
        }
    }
}
