//! The cabin accelerometers: one biaxial accelerometer at the cabin CoG `C_c` measuring the
//! world-frame acceleration `[a_x, a_z]` (m/s², the model's `cabin_acceleration` output),
//! sampled at the controller rate, with optional white Gaussian noise from a seeded generator
//! (ChaCha8, Box–Muller), so that runs are reproducible.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The accelerometer's noise: standard deviation per axis (m/s²) and the seed.
#[derive(Clone, Debug)]
pub struct Accelerometer {
    noise_std: f64,
    rng: ChaCha8Rng,
}

impl Accelerometer {
    /// Noise of standard deviation `noise_std` (m/s², 0 for an ideal sensor), seeded `seed`.
    pub fn new(noise_std: f64, seed: u64) -> Self {
        Accelerometer {
            noise_std,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The measurement of the true acceleration `a` (m/s²).
    pub fn measure(&mut self, a: [f64; 2]) -> [f64; 2] {
        if self.noise_std == 0.0 {
            return a;
        }
        let (n1, n2) = self.gaussian_pair();
        [a[0] + self.noise_std * n1, a[1] + self.noise_std * n2]
    }

    /// Two independent standard normal numbers (Box–Muller).
    fn gaussian_pair(&mut self) -> (f64, f64) {
        // u1 in (0, 1]: the logarithm stays finite.
        let u1 = 1.0 - self.rng.random::<f64>();
        let u2 = self.rng.random::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let phi = 2.0 * std::f64::consts::PI * u2;
        (r * phi.cos(), r * phi.sin())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_has_its_standard_deviation_and_is_reproducible() {
        let mut s = Accelerometer::new(0.01, 7);
        let n = 20_000;
        let samples: Vec<[f64; 2]> = (0..n).map(|_| s.measure([0.0, 1.0])).collect();
        let mean_z = samples.iter().map(|v| v[1]).sum::<f64>() / n as f64;
        let var_x = samples.iter().map(|v| v[0] * v[0]).sum::<f64>() / n as f64;
        // Standard error of the mean 0.01/√20000 = 7e-5; of the variance ~1e-4 · √(2/n) = 1e-6.
        assert!((mean_z - 1.0).abs() < 4e-4, "{mean_z}");
        assert!((var_x.sqrt() - 0.01).abs() < 3e-4, "{}", var_x.sqrt());
        let mut again = Accelerometer::new(0.01, 7);
        assert_eq!(again.measure([0.0, 1.0]), samples[0]);
        assert_eq!(Accelerometer::new(0.0, 1).measure([0.5, 0.25]), [0.5, 0.25]);
    }
}
