//! The linear actuators as first-order force lags with saturation and rate limit.
//!
//! Each actuator force `F` follows its command `F_c` through
//! `Ḟ = clamp((sat(F_c) − F) / τ, −Ḟ_max, Ḟ_max)`, `τ = 1/(2π f_a)`, with
//! `sat(F_c) = clamp(F_c, F_min, F_max)`. The limits:
//! - force 0 … 12 kN: the static share is 5003 N each (Eq. 4), and cancelling the 1 Hz forced
//!   response takes dynamic amplitudes of about 4.0 kN and 1.0 kN (issue 18), so 5 kN ± 7 kN
//!   leaves ~75 % headroom above the larger one; the lower bound 0 N keeps the actuator pushing
//!   (a telescopic actuator carrying the cabin does not pull it down);
//! - rate 250 kN/s: a 4 kN sine at 1 Hz needs 2π · 4 kN/s = 25 kN/s; ten times that leaves
//!   room for the control of the 10–20 Hz modes;
//! - bandwidth 20 Hz (τ = 8.0 ms): a fast electrical linear drive, twenty times the 1 Hz
//!   excitation.

use std::f64::consts::PI;

use serde::Serialize;

/// Limits and dynamics of one actuator (both are alike).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ActuatorParameters {
    /// Bandwidth `f_a` of the force lag (Hz).
    pub bandwidth_hz: f64,
    /// Smallest force (N).
    pub force_min_n: f64,
    /// Largest force (N).
    pub force_max_n: f64,
    /// Largest force rate `|Ḟ|` (N/s).
    pub rate_limit_n_per_s: f64,
}

impl Default for ActuatorParameters {
    /// 20 Hz, 0 … 12 kN, 250 kN/s (see the module docs for why).
    fn default() -> Self {
        ActuatorParameters {
            bandwidth_hz: 20.0,
            force_min_n: 0.0,
            force_max_n: 12_000.0,
            rate_limit_n_per_s: 250_000.0,
        }
    }
}

impl ActuatorParameters {
    /// Time constant `τ = 1/(2π f_a)` (s).
    pub fn time_constant_s(&self) -> f64 {
        1.0 / (2.0 * PI * self.bandwidth_hz)
    }

    /// `Ḟ` (N/s) for force `force` (N) and command `command` (N).
    pub fn force_rate(&self, force: f64, command: f64) -> f64 {
        let target = command.clamp(self.force_min_n, self.force_max_n);
        ((target - force) / self.time_constant_s())
            .clamp(-self.rate_limit_n_per_s, self.rate_limit_n_per_s)
    }

    /// One of `n` equal parts of this actuator working side by side (a spatial pair, `n = 2`):
    /// the same bandwidth, the force and rate limits divided by `n`, so that the `n` parts
    /// commanded alike have this actuator's limits.
    pub fn split(&self, n: usize) -> Self {
        let n = n.max(1) as f64;
        ActuatorParameters {
            bandwidth_hz: self.bandwidth_hz,
            force_min_n: self.force_min_n / n,
            force_max_n: self.force_max_n / n,
            rate_limit_n_per_s: self.rate_limit_n_per_s / n,
        }
    }

    /// Check that the numbers make a usable actuator.
    pub fn check(&self) -> Result<(), crate::error::PtsError> {
        let ok = self.bandwidth_hz.is_finite()
            && self.bandwidth_hz > 0.0
            && self.force_min_n.is_finite()
            && self.force_max_n.is_finite()
            && self.force_min_n < self.force_max_n
            && self.rate_limit_n_per_s > 0.0;
        if ok {
            Ok(())
        } else {
            Err(crate::error::PtsError::Usage(format!(
                "actuator: need a positive finite bandwidth, force_min < force_max and a positive rate limit, got {self:?}"
            )))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lag_saturation_and_rate_limit() {
        let a = ActuatorParameters::default();
        // Inside the limits: (F_c − F)/τ with τ = 1/(40π).
        let rate = a.force_rate(5000.0, 5010.0);
        assert!((rate - 10.0 * 40.0 * PI).abs() < 1e-9, "{rate}");
        // A command above 12 kN is clamped to 12 kN before the lag, and the rate to 250 kN/s.
        assert_eq!(a.force_rate(11_999.0, 1e9), 1.0 * 40.0 * PI);
        assert_eq!(a.force_rate(0.0, 12_000.0), 250_000.0);
        assert_eq!(a.force_rate(5000.0, -1e9), -250_000.0);
        assert!(
            ActuatorParameters {
                bandwidth_hz: 0.0,
                ..a
            }
            .check()
            .is_err()
        );
        assert!(a.check().is_ok());
    }
}
