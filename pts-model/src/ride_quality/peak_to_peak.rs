//! Peak-to-peak values of a weighted acceleration, as ISO 18738-1 defines them.
//!
//! Implementation of the definitions:
//! - The record is cut at its zero crossings into half-cycles: maximal runs of samples of one
//!   sign (a sample exactly 0 belongs to no run and neither ends nor starts one).
//! - A *peak* is the sample of largest magnitude within one half-cycle (signed, with its time).
//! - A *peak-to-peak value* is the sum of the magnitudes of two consecutive peaks (they are of
//!   opposite sign by construction).
//! - Only complete half-cycles count: the first and last runs of the record are cut by its ends
//!   and are dropped. A peak-to-peak value belongs to an evaluation window when both of its
//!   peaks lie in it, so filtering the whole record and then windowing does not truncate
//!   half-cycles at the window edges.
//! - *Maximum peak-to-peak*: the largest such value in the window; *A95 peak-to-peak*: the
//!   level that 95 % of them are at or below, taken as the nearest-rank 95th percentile (the
//!   smallest value with at least 95 % of the values ≤ it).

use serde::Serialize;

/// The peak-to-peak statistics of one signal over a window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PeakToPeak {
    /// Largest peak-to-peak value (signal units).
    pub maximum: f64,
    /// A95 peak-to-peak value (signal units).
    pub a95: f64,
    /// Number of peak-to-peak values in the window.
    pub count: usize,
}

/// A signed peak and its time (s).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Peak {
    t: f64,
    value: f64,
}

/// The peaks of the complete half-cycles of `(t, value)` samples.
fn half_cycle_peaks(times: &[f64], values: &[f64]) -> Vec<Peak> {
    let mut peaks = Vec::new();
    let mut current: Option<Peak> = None;
    for (&t, &v) in times.iter().zip(values) {
        if v == 0.0 || !v.is_finite() {
            continue;
        }
        match current {
            Some(p) if (p.value > 0.0) == (v > 0.0) => {
                if v.abs() > p.value.abs() {
                    current = Some(Peak { t, value: v });
                }
            }
            Some(p) => {
                peaks.push(p);
                current = Some(Peak { t, value: v });
            }
            None => current = Some(Peak { t, value: v }),
        }
    }
    // `peaks` holds every finished run; its first entry is the run cut by the record's start.
    if !peaks.is_empty() {
        peaks.remove(0);
    }
    peaks
}

/// Peak-to-peak statistics of `values` sampled at `times` (s), over the peak pairs whose both
/// peaks lie in `window` (s). `None` when the window holds no complete pair, or when a value is
/// not finite (a non-finite sample makes the figure meaningless, not zero).
pub fn peak_to_peak(
    times: &[f64],
    values: &[f64],
    window: std::ops::RangeInclusive<f64>,
) -> Option<PeakToPeak> {
    if values.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let peaks = half_cycle_peaks(times, values);
    let mut pp: Vec<f64> = peaks
        .windows(2)
        .filter(|w| window.contains(&w[0].t) && window.contains(&w[1].t))
        .map(|w| w[0].value.abs() + w[1].value.abs())
        .collect();
    if pp.is_empty() {
        return None;
    }
    pp.sort_by(f64::total_cmp);
    let n = pp.len();
    // Nearest rank: the ⌈0.95 n⌉-th smallest value (1-based).
    let rank = (95 * n).div_ceil(100);
    Some(PeakToPeak {
        maximum: pp[n - 1],
        a95: pp[rank - 1],
        count: n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn a_sine_has_twice_its_amplitude() {
        // 3 sin(2π t) at 1 kHz over 0–10 s, sampled off its zero crossings (t + 0.25 ms), so
        // every half-cycle is complete and its peak sampled within 0.25 ms of the crest:
        // relative error 1 − cos(2π · 2.5e-4) = 1.2e-6.
        let times: Vec<f64> = (0..10_000).map(|i| (f64::from(i) + 0.25) * 1e-3).collect();
        let values: Vec<f64> = times.iter().map(|t| 3.0 * (2.0 * PI * t).sin()).collect();
        let pp = peak_to_peak(&times, &values, 5.0..=10.0).unwrap();
        assert!((pp.maximum - 6.0).abs() < 6.0 * 2e-6, "{pp:?}");
        assert!((pp.a95 - 6.0).abs() < 6.0 * 2e-6, "{pp:?}");
        // Complete half-cycles peaking in 5–10 s: 5.25, 5.75, …, 9.25 (nine; the one at 9.75
        // is still running when the record ends), so eight pairs.
        assert_eq!(pp.count, 8);
    }

    #[test]
    fn maximum_and_a95_of_hand_made_peaks() {
        // Half-cycles of one sample each, alternating sign: +1, −2, +3, …, +21. Peaks (after
        // dropping the first run, −0.5): 1, −2, 3, −4, …, −20 (the last run is not finished,
        // so 21 is not a peak).
        let mut values = vec![-0.5];
        for k in 1..=21 {
            values.push(if k % 2 == 1 {
                f64::from(k)
            } else {
                -f64::from(k)
            });
        }
        let times: Vec<f64> = (0..values.len()).map(|i| i as f64).collect();
        let pp = peak_to_peak(&times, &values, 0.0..=100.0).unwrap();
        // Pairs (1,2), (2,3), …, (19,20): values 3, 5, …, 39; nineteen of them.
        assert_eq!(pp.count, 19);
        assert_eq!(pp.maximum, 39.0);
        // Nearest rank ⌈0.95 · 19⌉ = 19: the largest.
        assert_eq!(pp.a95, 39.0);
        // A window that keeps pairs up to the peak at t = 11 (value −11): 3, 5, …, 21 (ten);
        // rank ⌈9.5⌉ = 10 → 21.
        let pp = peak_to_peak(&times, &values, 0.0..=11.0).unwrap();
        assert_eq!((pp.count, pp.maximum, pp.a95), (10, 21.0, 21.0));
        // 41 peaks of magnitude 1 but one of 50: 40 pairs, two of them (5 %) touch the outlier
        // (51), the other 38 are 2. Rank ⌈38⌉ = 38: A95 is 2, the maximum 51.
        let mut v = vec![-0.1];
        for k in 0..42 {
            let amplitude = if k == 20 { 50.0 } else { 1.0 };
            v.push(if k % 2 == 0 { amplitude } else { -amplitude });
        }
        let t: Vec<f64> = (0..v.len()).map(|i| i as f64).collect();
        let pp = peak_to_peak(&t, &v, 0.0..=100.0).unwrap();
        assert_eq!(pp.count, 40);
        assert_eq!(pp.maximum, 51.0);
        assert_eq!(pp.a95, 2.0);
    }

    #[test]
    fn no_pairs_or_a_nan_give_none() {
        assert_eq!(peak_to_peak(&[0.0, 1.0], &[1.0, 2.0], 0.0..=1.0), None);
        assert_eq!(
            peak_to_peak(&[0.0, 1.0, 2.0], &[1.0, f64::NAN, -1.0], 0.0..=2.0),
            None
        );
    }
}
