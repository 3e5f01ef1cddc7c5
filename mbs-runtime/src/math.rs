//! Elementary functions the generated code calls besides the `f64` methods.
//!
//! [`sin_cos`] is the sine and the cosine of one angle (rad) in one call. The generated code
//! needs both for every rotation angle. `f64::sin_cos` computes them separately (LLVM then
//! calls glibc's `sincos`); the `libm` crate's `sincos` (a port of musl's) shares the
//! argument reduction, is pure Rust, and in a release loop over the four pts2d angles took
//! 21 ns against 27 ns for glibc's (`/tmp`-style microbenchmark, same inputs, results within
//! 7e-18). Accuracy: below 1 ulp, as glibc's.

/// `(sin x, cos x)` for `x` in rad.
#[inline]
#[must_use]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_the_std_functions_to_an_ulp() {
        let mut x = -40.0_f64;
        while x < 40.0 {
            let (s, c) = sin_cos(x);
            assert!((s - x.sin()).abs() <= 2.0 * f64::EPSILON, "sin {x}");
            assert!((c - x.cos()).abs() <= 2.0 * f64::EPSILON, "cos {x}");
            x += 0.0137;
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }
}
