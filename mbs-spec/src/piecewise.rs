//! The piecewise functions of spec expressions (`sign`, `min`, `max`, `smoothstep`, `floor`,
//! `mod`), as `f64`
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
//! - `floor(x)`: jumps by +1 at every integer; derivative 0 everywhere (also at the jumps).
//! - `mod(x, p) = x − p·floor(x/p)`: drops by `p` at every `x = k p`; derivatives `1` in `x`
//!   and `−floor(x/p)` in `p` (also at the jumps, from the convention for `floor`).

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

/// `floor(x)`: the largest integer `≤ x`; NaN and `±∞` pass through. Exact, so `f64::floor`
/// here and `libm::floor` in `mbs_runtime::math::floor` (what the generated code calls) give
/// the same bits (tested there).
#[inline]
#[must_use]
pub fn floor(x: f64) -> f64 {
    x.floor()
}

/// The floored remainder `x − p·floor(x/p)` (spec `mod(x, p)`): in `[0, p]` for `p > 0`, of
/// period `p`; NaN for `p = 0` and for non-finite operands. Written as the formula (not
/// `f64::rem_euclid`, which rounds differently) so that it is bit for bit what the
/// generated code computes from `floor`.
#[inline]
#[must_use]
pub fn modulo(x: f64, p: f64) -> f64 {
    x - p * floor(x / p)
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

    #[test]
    fn floor_and_mod_by_hand() {
        assert_eq!(
            (floor(2.5), floor(-2.5), floor(3.0), floor(-0.0)),
            (2.0, -3.0, 3.0, -0.0)
        );
        assert!(floor(f64::NAN).is_nan());
        assert_eq!(floor(f64::NEG_INFINITY), f64::NEG_INFINITY);
        // 7.5 = 1·5 + 2.5; −1 = −1·5 + 4; 10 = 2·5 + 0; a negative period folds into [p, 0].
        assert_eq!(modulo(7.5, 5.0), 2.5);
        assert_eq!(modulo(-1.0, 5.0), 4.0);
        assert_eq!(modulo(10.0, 5.0), 0.0);
        assert_eq!(modulo(1.0, -5.0), -4.0);
        // No period, or no value: NaN, never a number.
        assert!(modulo(1.0, 0.0).is_nan() && modulo(0.0, 0.0).is_nan());
        assert!(modulo(f64::INFINITY, 5.0).is_nan() && modulo(f64::NAN, 5.0).is_nan());
    }
}
