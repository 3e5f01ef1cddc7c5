//! The ISO 18738-1 ride-quality figures of a run: per axis, the cabin acceleration weighted
//! (x horizontal: W_d; z vertical: W_k), then its maximum and A95 peak-to-peak value over the
//! evaluation window, in mg (1 mg = 9.81e-3 m/s², as the paper's figures).
//!
//! The whole record is filtered from its start (filter state zero; the runs start at rest in
//! equilibrium, where the acceleration is zero), and the peak-to-peak values are taken over the
//! window only, so the filters' start-up transient (the 0.4 Hz high pass settles in ~3 s) stays
//! outside the chapter-5 window of 5–10 s.

use serde::Serialize;

use super::peak_to_peak::{PeakToPeak, peak_to_peak};
use super::weighting::{DigitalWeighting, Weighting};
use crate::error::PtsError;
use crate::summary::MILLI_G;

/// The evaluation window of the chapter-5 figures (s), as the unweighted 5–10 s figures.
pub const WINDOW_S: (f64, f64) = (5.0, 10.0);

/// One axis's figures (mg); `None` (JSON `null`) when the window has no complete
/// peak-to-peak pair.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AxisRideQuality {
    /// The weighting applied (`W_d` or `W_k`).
    pub weighting: &'static str,
    /// Maximum peak-to-peak of the weighted acceleration over the window (mg).
    pub max_peak_to_peak_mg: Option<f64>,
    /// A95 peak-to-peak of the weighted acceleration over the window (mg).
    pub a95_peak_to_peak_mg: Option<f64>,
    /// Number of peak-to-peak values the figures are taken from.
    pub peak_to_peak_count: usize,
}

impl AxisRideQuality {
    fn new(weighting: Weighting, pp: Option<PeakToPeak>) -> Self {
        AxisRideQuality {
            weighting: weighting.name(),
            max_peak_to_peak_mg: pp.map(|p| p.maximum / MILLI_G),
            a95_peak_to_peak_mg: pp.map(|p| p.a95 / MILLI_G),
            peak_to_peak_count: pp.map_or(0, |p| p.count),
        }
    }
}

/// The ISO 18738-1 figures of the cabin acceleration, per axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RideQuality {
    /// Window start (s).
    pub window_start_s: f64,
    /// Window end (s).
    pub window_end_s: f64,
    /// Horizontal axis x, W_d.
    pub x: AxisRideQuality,
    /// Vertical axis z, W_k.
    pub z: AxisRideQuality,
}

impl RideQuality {
    /// From uniformly sampled `(t [s], a_x [m/s²], a_z [m/s²])` over `window` (s). The sample
    /// rate is taken from the times, which must be uniform (to 1e-6 of a step). A record of
    /// fewer than two samples has no figures (all `None`).
    pub fn from_samples(samples: &[(f64, f64, f64)], window: (f64, f64)) -> Result<Self, PtsError> {
        let times: Vec<f64> = samples.iter().map(|s| s.0).collect();
        let rate = if times.len() < 2 {
            None
        } else {
            Some(uniform_rate(&times)?)
        };
        let axis = |weighting: Weighting, values: Vec<f64>| -> Result<AxisRideQuality, PtsError> {
            let Some(rate) = rate else {
                return Ok(AxisRideQuality::new(weighting, None));
            };
            let weighted = DigitalWeighting::filter(weighting, rate, &values)?;
            Ok(AxisRideQuality::new(
                weighting,
                peak_to_peak(&times, &weighted, window.0..=window.1),
            ))
        };
        Ok(RideQuality {
            window_start_s: window.0,
            window_end_s: window.1,
            x: axis(Weighting::Wd, samples.iter().map(|s| s.1).collect())?,
            z: axis(Weighting::Wk, samples.iter().map(|s| s.2).collect())?,
        })
    }

    /// The figures as lines of the text summary.
    pub fn render(&self) -> String {
        let mg = |v: Option<f64>| v.map_or_else(|| "     n/a".to_owned(), |v| format!("{v:8.3}"));
        let mut text = format!(
            "ISO 18738-1, {}–{} s (weighted; peak-to-peak):\n",
            self.window_start_s, self.window_end_s
        );
        for (axis, q) in [("x", &self.x), ("z", &self.z)] {
            text += &format!(
                "  {axis} ({})  max {} mg   A95 {} mg   ({} values)\n",
                q.weighting,
                mg(q.max_peak_to_peak_mg),
                mg(q.a95_peak_to_peak_mg),
                q.peak_to_peak_count
            );
        }
        text
    }
}

/// The rate (Hz) of uniformly spaced `times` (s).
fn uniform_rate(times: &[f64]) -> Result<f64, PtsError> {
    let step = (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64;
    let uniform = step > 0.0
        && times
            .windows(2)
            .all(|w| ((w[1] - w[0]) - step).abs() <= 1e-6 * step);
    if !uniform {
        return Err(PtsError::Usage(
            "ride quality needs uniformly spaced, increasing sample times".to_owned(),
        ));
    }
    Ok(1.0 / step)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn a_steady_sine_gives_twice_the_weighted_amplitude() {
        // a_x = 10 mg sin(2π t), a_z = 5 mg sin(2π · 5 t) at 1 kHz over 0–10 s (off the zero
        // crossings). The weighted steady sine has amplitude |W(f)| A, so the peak-to-peak is
        // 2 |W(f)| A. Tolerance 0.5 %: the Tustin warping and the filters' start-up transient,
        // which has decayed to below 1e-3 of the amplitude by 5 s (0.4 Hz high pass,
        // e^{-1.78 · 5}), and the sampled crest.
        let samples: Vec<(f64, f64, f64)> = (0..10_001)
            .map(|i| {
                let t = (f64::from(i) + 0.1) * 1e-3;
                (
                    t,
                    10.0 * MILLI_G * (2.0 * PI * t).sin(),
                    5.0 * MILLI_G * (2.0 * PI * 5.0 * t).sin(),
                )
            })
            .collect();
        let q = RideQuality::from_samples(&samples, WINDOW_S).unwrap();
        let x = 2.0 * Weighting::Wd.magnitude(1.0) * 10.0;
        let z = 2.0 * Weighting::Wk.magnitude(5.0) * 5.0;
        for (got, want) in [
            (q.x.max_peak_to_peak_mg.unwrap(), x),
            (q.x.a95_peak_to_peak_mg.unwrap(), x),
            (q.z.max_peak_to_peak_mg.unwrap(), z),
            (q.z.a95_peak_to_peak_mg.unwrap(), z),
        ] {
            assert!((got / want - 1.0).abs() < 5e-3, "{got} vs {want}");
        }
        assert_eq!((q.x.weighting, q.z.weighting), ("W_d", "W_k"));
        assert!(q.render().contains("W_k"));
    }

    #[test]
    fn non_uniform_times_are_an_error_and_one_sample_has_no_figures() {
        let samples = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (3.0, 0.0, 0.0)];
        assert!(RideQuality::from_samples(&samples, WINDOW_S).is_err());
        let single = RideQuality::from_samples(&samples[..1], WINDOW_S).unwrap();
        assert_eq!(single.x.max_peak_to_peak_mg, None);
        assert_eq!(single.z.peak_to_peak_count, 0);
    }
}
