//! Seeded random states `(y^b, ẏ^b)`, so that every benchmark, generated, generic or peer,
//! evaluates exactly the same points in every run.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The seed every benchmark uses unless told otherwise.
pub const DEFAULT_SEED: u64 = 0x6d62_735f_6265_6e63;

/// One state: open-loop coordinates (rad) and velocities (rad/s).
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// `y^b` (rad).
    pub y: Vec<f64>,
    /// `ẏ^b` (rad/s).
    pub yd: Vec<f64>,
}

/// `count` states of `n` coordinates: angles uniform in [−π, π], velocities in [−2, 2] rad/s.
/// Deterministic in `(n, count, seed)`.
pub fn seeded_states(n: usize, count: usize, seed: u64) -> Vec<State> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (n as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
    (0..count)
        .map(|_| State {
            y: (0..n)
                .map(|_| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI))
                .collect(),
            yd: (0..n).map(|_| rng.random_range(-2.0..2.0)).collect(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_are_reproducible_and_in_range() {
        let a = seeded_states(7, 16, DEFAULT_SEED);
        assert_eq!(a, seeded_states(7, 16, DEFAULT_SEED));
        assert_ne!(a, seeded_states(7, 16, DEFAULT_SEED + 1));
        for s in &a {
            assert_eq!((s.y.len(), s.yd.len()), (7, 7));
            assert!(s.y.iter().all(|v| v.abs() <= std::f64::consts::PI));
            assert!(s.yd.iter().all(|v| v.abs() <= 2.0));
        }
    }
}
