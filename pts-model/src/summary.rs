//! The comfort summary of a scenario run: peak and RMS of the cabin acceleration in milli-g.

use serde::Serialize;

use crate::error::PtsError;
use crate::ride_quality::{self, RideQuality};

/// One milli-g in m/s² (g = 9.81 m/s², the value the paper and `MODEL.md` use).
pub const MILLI_G: f64 = 9.81e-3;

/// The ride-comfort limit of the paper, in mg.
pub const COMFORT_LIMIT_MG: f64 = 10.0;

/// Peak and RMS of `|a|` (mg) over a run, the fields of `pts simulate --json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComfortSummary {
    /// Peak `|a|` over the whole run (mg).
    pub peak_abs_acc_mg: f64,
    /// Peak `|a|` over 5–10 s (mg), after the start-up transient.
    pub peak_abs_acc_mg_5_10: f64,
    /// RMS of `|a|` over 5–10 s (mg).
    pub rms_abs_acc_mg_5_10: f64,
    /// Whether `|a|` exceeds the 10 mg limit anywhere in the run.
    pub exceeds_10mg: bool,
    /// Wall-clock time of the simulation (s).
    pub wall_s: f64,
}

impl ComfortSummary {
    /// Summarise `(t [s], |a| [mg])` samples. The 5–10 s window takes the samples with
    /// `5 ≤ t ≤ 10`; its fields are zero if the run has none there.
    pub fn from_samples(samples: &[(f64, f64)], wall_s: f64) -> Self {
        let peak = samples.iter().map(|s| s.1).fold(0.0, f64::max);
        let window: Vec<f64> = samples
            .iter()
            .filter(|s| (5.0..=10.0).contains(&s.0))
            .map(|s| s.1)
            .collect();
        let peak_window = window.iter().copied().fold(0.0, f64::max);
        let rms_window = if window.is_empty() {
            0.0
        } else {
            (window.iter().map(|a| a * a).sum::<f64>() / window.len() as f64).sqrt()
        };
        ComfortSummary {
            peak_abs_acc_mg: peak,
            peak_abs_acc_mg_5_10: peak_window,
            rms_abs_acc_mg_5_10: rms_window,
            exceeds_10mg: peak > COMFORT_LIMIT_MG,
            wall_s,
        }
    }
}

/// The `pts simulate` summary: the unweighted figures above (same JSON fields) and, beside
/// them, the ISO 18738-1 ride-quality figures (JSON field `iso_18738_1`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComfortReport {
    /// The paper's unweighted figures.
    #[serde(flatten)]
    pub comfort: ComfortSummary,
    /// Weighted peak-to-peak figures per axis over 5–10 s.
    pub iso_18738_1: RideQuality,
}

/// [`ComfortReport`] of `comfort` and the cabin accelerations `(t [s], a_x, a_z [m/s²])`.
pub fn comfort_report(
    comfort: ComfortSummary,
    accelerations: &[(f64, f64, f64)],
) -> Result<ComfortReport, PtsError> {
    Ok(ComfortReport {
        comfort,
        iso_18738_1: RideQuality::from_samples(accelerations, ride_quality::iso18738::WINDOW_S)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_of_a_sine_is_amplitude_over_sqrt2() {
        // |a| = 20 |sin(2π t)| sampled at 1 kHz over 0–10 s. The window holds 5001 samples; the
        // first 5000 span five whole periods, where Σ sin² = 5000/2 exactly, and the last one is
        // sin(20π) = 0, so the RMS is 20 √(2500/5001).
        let samples: Vec<(f64, f64)> = (0..=10_000)
            .map(|i| {
                let t = f64::from(i) * 1e-3;
                (t, 20.0 * (2.0 * std::f64::consts::PI * t).sin().abs())
            })
            .collect();
        let s = ComfortSummary::from_samples(&samples, 1.5);
        assert!((s.rms_abs_acc_mg_5_10 - 20.0 * (2500.0f64 / 5001.0).sqrt()).abs() < 1e-9);
        assert!((s.peak_abs_acc_mg - 20.0).abs() < 1e-9);
        assert!(s.exceeds_10mg);
        assert_eq!(s.wall_s, 1.5);
    }

    #[test]
    fn below_limit_does_not_exceed() {
        let samples = [(0.0, 1.0), (6.0, 9.99), (7.0, 3.0)];
        let s = ComfortSummary::from_samples(&samples, 0.0);
        assert!(!s.exceeds_10mg);
        assert_eq!(s.peak_abs_acc_mg_5_10, 9.99);
        assert!((s.rms_abs_acc_mg_5_10 - ((9.99f64.powi(2) + 9.0) / 2.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn empty_window_is_zero() {
        let s = ComfortSummary::from_samples(&[(1.0, 4.0)], 0.0);
        assert_eq!(s.peak_abs_acc_mg_5_10, 0.0);
        assert_eq!(s.rms_abs_acc_mg_5_10, 0.0);
        assert_eq!(s.peak_abs_acc_mg, 4.0);
    }
}
