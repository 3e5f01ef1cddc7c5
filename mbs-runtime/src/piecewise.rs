//! The piecewise functions generated code calls for spec expressions with `sign`, `min`,
//! `max`, `smoothstep` and `mod` (`modulo`: `mod` is a keyword)
//! (`mbs_codegen::symbolic::PIECEWISE_PATH` names this module).
//!
//! Every one propagates NaN (unlike `f64::max`, which returns the other operand) and
//! `sign(±0)` is `±0` (unlike `f64::signum`). Their kinks and derivative conventions are
//! documented in `mbs_spec::piecewise`, the definition the spec's own evaluation and the
//! symbolic engine use. This is a second copy because the two crates cannot share one: this
//! module is part of the `no_std` core, which must not depend on `mbs-spec` (std), and
//! `mbs-spec` cannot depend on `mbs-runtime` (a cycle). The tests hold the copies equal, bit
//! for bit, NaN included.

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

/// The floored remainder `x − p·floor(x/p)` (spec `mod(x, p)`): in `[0, p]` for `p > 0`, NaN
/// for `p = 0`.
#[inline]
#[must_use]
pub fn modulo(x: f64, p: f64) -> f64 {
    x - p * crate::math::floor(x / p)
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use mbs_spec::piecewise as spec;

    /// Values around every kink, signed zeros, infinities and NaN.
    const VALUES: [f64; 13] = [
        -2.5,
        -1.0,
        -1e-300,
        -0.0,
        0.0,
        1e-300,
        0.25,
        0.5,
        1.0,
        3.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];

    #[test]
    fn the_copies_agree_bit_for_bit() {
        for &a in &VALUES {
            assert_eq!(
                super::sign(a).to_bits(),
                spec::sign(a).to_bits(),
                "sign({a})"
            );
            assert_eq!(
                crate::math::floor(a).to_bits(),
                spec::floor(a).to_bits(),
                "floor({a})"
            );
            for &b in &VALUES {
                assert_eq!(
                    super::modulo(a, b).to_bits(),
                    spec::modulo(a, b).to_bits(),
                    "mod({a}, {b})"
                );
                assert_eq!(
                    super::max(a, b).to_bits(),
                    spec::max(a, b).to_bits(),
                    "max({a}, {b})"
                );
                assert_eq!(
                    super::min(a, b).to_bits(),
                    spec::min(a, b).to_bits(),
                    "min({a}, {b})"
                );
                for &c in &VALUES {
                    assert_eq!(
                        super::smoothstep(a, b, c).to_bits(),
                        spec::smoothstep(a, b, c).to_bits(),
                        "smoothstep({a}, {b}, {c})"
                    );
                }
            }
        }
    }
}
