//! The JSON summary of a run: per output component and per output's magnitude (the Euclidean
//! norm of its components, e.g. `|a|`), the peak of the absolute value, its time and the RMS,
//! over the whole run and over the scenario's window. Samples are equally spaced, so the RMS is
//! the root of the mean square over the samples in the interval (both ends included).

use serde::Serialize;

/// Peak and RMS of one series over one interval.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Statistics {
    /// Largest `|value|` (the series' unit).
    pub peak: f64,
    /// Time of the peak (s), the first one if several samples share it.
    pub time_of_peak: f64,
    /// Root mean square (the series' unit).
    pub rms: f64,
    /// Samples in the interval.
    pub samples: usize,
}

impl Statistics {
    /// Over the samples `(t, value)` with `from ≤ t ≤ to`; `None` if there are none.
    pub fn of(samples: &[(f64, f64)], from: f64, to: f64) -> Option<Statistics> {
        let inside: Vec<(f64, f64)> = samples
            .iter()
            .copied()
            .filter(|s| from <= s.0 && s.0 <= to)
            .collect();
        let first = inside.first()?;
        let (mut time_of_peak, mut peak) = (first.0, first.1.abs());
        for &(t, v) in &inside {
            // `>` keeps the first peak; a NaN sample becomes the peak, visibly.
            if v.abs() > peak || (v.is_nan() && !peak.is_nan()) {
                (time_of_peak, peak) = (t, v.abs());
            }
        }
        let rms = (inside.iter().map(|s| s.1 * s.1).sum::<f64>() / inside.len() as f64).sqrt();
        Some(Statistics {
            peak,
            time_of_peak,
            rms,
            samples: inside.len(),
        })
    }
}

/// The run and window statistics of one series.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeriesSummary {
    /// Name of the series (an output component, or `name` for the magnitude).
    pub name: String,
    /// Its unit.
    pub unit: String,
    /// Over the whole run.
    pub run: Option<Statistics>,
    /// Over the scenario's window, if it has one.
    pub window: Option<Statistics>,
}

impl SeriesSummary {
    /// Summarise `samples` over the run `[0, t_end]` and the optional window.
    pub fn new(
        name: &str,
        unit: &str,
        samples: &[(f64, f64)],
        t_end: f64,
        window: Option<[f64; 2]>,
    ) -> SeriesSummary {
        SeriesSummary {
            name: name.to_owned(),
            unit: unit.to_owned(),
            run: Statistics::of(samples, 0.0, t_end),
            window: window.and_then(|[a, b]| Statistics::of(samples, a, b)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_time_and_rms_of_a_sampled_sine() {
        // 3 sin(2π t) at 1 kHz on [0, 1]: 1001 samples whose squares sum to 1000 · 9/2 (whole
        // period) plus sin²(2π) ≈ 0, so RMS = 3 √(500/1001); the peak 3 at t = 0.25 s.
        let samples: Vec<(f64, f64)> = (0..=1000)
            .map(|i| {
                let t = f64::from(i) * 1e-3;
                (t, 3.0 * (2.0 * std::f64::consts::PI * t).sin())
            })
            .collect();
        let s = Statistics::of(&samples, 0.0, 1.0).unwrap();
        assert!(
            (s.rms - 3.0 * (500.0f64 / 1001.0).sqrt()).abs() < 1e-12,
            "{}",
            s.rms
        );
        assert!((s.peak - 3.0).abs() < 1e-15);
        assert_eq!(s.time_of_peak, 0.25);
        assert_eq!(s.samples, 1001);
        let window = Statistics::of(&samples, 0.5, 0.8).unwrap();
        // On [0.5, 0.8] the largest |value| is at 0.75 s (the trough −3).
        assert_eq!(window.time_of_peak, 0.75);
        assert!(Statistics::of(&samples, 2.0, 3.0).is_none());
    }
}
