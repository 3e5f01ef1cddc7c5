//! The piecewise functions of spec expressions (`sign`, `min`, `max`, `smoothstep`), as `f64`
//! functions: the one definition of their values that [`crate::Expr::eval`], the generated
//! code (through `mbs_runtime::piecewise`, a re-export) and the generic solver share.
//!
//! `f64::min`/`f64::max` return the other operand when one is NaN, and `f64::signum` gives
//! `±1` at `±0`: both would turn an invalid value into a plausible number, so these are
//! written out. Every function here propagates NaN.
//!
//! Kinks and their derivative conventions (the symbolic engine and the generic solver use the
//! same ones):
//! - `abs(x)`: kink at 0, value 0, derivative `sign(x)`, so 0 at the kink.
//! - `sign(x)`: jump at 0, value 0 there; derivative 0 everywhere (also at the jump).
//! - `min(a, b)`, `max(a, b)`: kink where `a = b`; the derivative is the selected operand's,
//!   and the mean `(a' + b')/2` at a tie (written `(a' + b' ∓ sign(a − b)(a' − b'))/2`).
//! - `smoothstep(x, x0, x1)`: continuously differentiable; its derivative is 0 at both ends.

/// `sign(x)`: `-1` for `x < 0`, `+1` for `x > 0`, `x` itself for `±0` and NaN.
#[inline]
#[must_use]
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        x
    }
}

/// The larger of `a` and `b`; NaN if either is NaN.
#[inline]
#[must_use]
pub fn max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        // `a + b` is NaN here: no literal needed for it.
        a + b
    } else if a >= b {
        a
    } else {
        b
    }
}

/// The smaller of `a` and `b`; NaN if either is NaN.
#[inline]
#[must_use]
pub fn min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        a + b
    } else if a <= b {
        a
    } else {
        b
    }
}

/// The cubic Hermite step: 0 for `x ≤ x0`, 1 for `x ≥ x1`, `s²(3 − 2s)` with
/// `s = (x − x0)/(x1 − x0)` in between. Needs `x0 < x1` (otherwise NaN or a jump).
#[inline]
#[must_use]
pub fn smoothstep(x: f64, x0: f64, x1: f64) -> f64 {
    let s = min(max((x - x0) / (x1 - x0), 0.0), 1.0);
    s * s * (3.0 - 2.0 * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_propagates_and_zero_has_sign_zero() {
        assert!(max(f64::NAN, 1.0).is_nan() && max(1.0, f64::NAN).is_nan());
        assert!(min(f64::NAN, 1.0).is_nan() && min(1.0, f64::NAN).is_nan());
        assert!(sign(f64::NAN).is_nan());
        assert_eq!(sign(0.0), 0.0);
        assert_eq!((sign(-3.0), sign(2e-300)), (-1.0, 1.0));
        assert_eq!((max(-1.0, 2.0), min(-1.0, 2.0)), (2.0, -1.0));
        assert_eq!(max(f64::INFINITY, f64::INFINITY), f64::INFINITY);
    }

    #[test]
    fn smoothstep_hits_its_ends_and_midpoint() {
        // Hand values: s = 0, 1/2, 1 give 0, 1/2, 1; s = 1/4 gives (1/16)(5/2) = 5/32.
        assert_eq!(smoothstep(-1.0, 0.0, 2.0), 0.0);
        assert_eq!(smoothstep(1.0, 0.0, 2.0), 0.5);
        assert_eq!(smoothstep(0.5, 0.0, 2.0), 5.0 / 32.0);
        assert_eq!(smoothstep(3.0, 0.0, 2.0), 1.0);
        assert!(smoothstep(f64::NAN, 0.0, 1.0).is_nan());
    }
}
