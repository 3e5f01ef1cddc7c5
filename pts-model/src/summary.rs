//! The comfort summary of a scenario run: peak and RMS of the cabin acceleration in milli-g.
//!
//! The numbers do not depend on the output sample rate: [`ComfortIntegrator`] is fed every
//! accepted integrator step and evaluates `|a|` on the step's dense output (at its midpoint,
//! its end, and at the vertex of the parabola through the three when that is a maximum inside
//! the step). The peak is the largest of those values, the RMS the square root of the mean of
//! `|a|²` integrated by Simpson's rule over the steps. The CSV samples are not used.

use serde::Serialize;

use crate::error::PtsError;
use crate::ride_quality::{self, RideQuality};

/// One milli-g in m/s² (g = 9.81 m/s², the value the paper and `MODEL.md` use).
pub const MILLI_G: f64 = 9.81e-3;

/// The ride-comfort limit of the paper, in mg.
pub const COMFORT_LIMIT_MG: f64 = 10.0;

/// The window after the start-up transient (s): the paper's 5–10 s.
pub const STEADY_WINDOW_S: (f64, f64) = (5.0, 10.0);

/// Peak and RMS of `|a|` (mg) over a run, the fields of `pts simulate --json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComfortSummary {
    /// Peak `|a|` over the whole run (mg).
    pub peak_abs_acc_mg: f64,
    /// Time of that peak (s).
    pub peak_time_s: f64,
    /// Peak `|a|` over the part of 5–10 s the run covers (mg); `None` (JSON `null`) if the run
    /// ends at or before 5 s.
    pub peak_abs_acc_mg_5_10: Option<f64>,
    /// RMS of `|a|` over the part of 5–10 s the run covers (mg); `None` if it covers none.
    pub rms_abs_acc_mg_5_10: Option<f64>,
    /// The part of 5–10 s the window fields cover `[from, to]` (s); `None` if none.
    pub window_s: Option<[f64; 2]>,
    /// Whether `|a|` exceeds the 10 mg limit anywhere in the run.
    pub exceeds_10mg: bool,
    /// Wall-clock time of the simulation (s).
    pub wall_s: f64,
    /// What the numbers do not cover (an empty or cut 5–10 s window), also printed on stderr.
    pub warnings: Vec<String>,
}

/// The running peak and `∫|a|² dt` of a run, fed step by step.
#[derive(Clone, Debug, PartialEq)]
pub struct ComfortIntegrator {
    /// End of the part fed so far (s) and `|a|` there (mg).
    last: (f64, f64),
    /// Peak over the run `(|a| [mg], t [s])`.
    peak: (f64, f64),
    /// Peak inside the window (mg), if any of it was fed.
    window_peak: Option<f64>,
    /// `∫|a|² dt` over the window part fed so far (mg² s).
    window_square_integral: f64,
    /// Covered window `[from, to]` (s).
    window_covered: Option<[f64; 2]>,
}

impl ComfortIntegrator {
    /// Start at `t0` (s) with `|a| = a0` (mg).
    pub fn new(t0: f64, a0: f64) -> Self {
        let mut integrator = ComfortIntegrator {
            last: (t0, a0),
            peak: (a0, t0),
            window_peak: None,
            window_square_integral: 0.0,
            window_covered: None,
        };
        if in_window(t0) {
            integrator.window_peak = Some(a0);
            integrator.window_covered = Some([t0, t0]);
        }
        integrator
    }

    /// Feed the step from the last time fed to `t_end` (s); `abs_acc(t)` evaluates `|a|` (mg)
    /// on the step's dense output at any `t` in it. The step is split at the window's edges.
    ///
    /// # Errors
    /// The first error of `abs_acc`.
    pub fn step<E>(
        &mut self,
        t_end: f64,
        mut abs_acc: impl FnMut(f64) -> Result<f64, E>,
    ) -> Result<(), E> {
        let (from, to) = STEADY_WINDOW_S;
        for edge in [from, to] {
            if self.last.0 < edge && edge < t_end {
                self.piece(edge, &mut abs_acc)?;
            }
        }
        if self.last.0 < t_end {
            self.piece(t_end, &mut abs_acc)?;
        }
        Ok(())
    }

    /// One piece `[last, b]` that lies wholly inside or wholly outside the window.
    fn piece<E>(
        &mut self,
        b: f64,
        abs_acc: &mut impl FnMut(f64) -> Result<f64, E>,
    ) -> Result<(), E> {
        let (a, ga) = self.last;
        let half = 0.5 * (b - a);
        let mid = a + half;
        let gm = abs_acc(mid)?;
        let gb = abs_acc(b)?;
        let mut piece_peak = (ga, a).max_by_value((gm, mid)).max_by_value((gb, b));
        // The parabola through the three values, in θ = (t − mid)/half ∈ [−1, 1]:
        // p(θ) = gm + θ (gb − ga)/2 + θ² (ga + gb − 2 gm)/2. A maximum inside the piece is
        // where its slope vanishes; |a| is evaluated there (the parabola only locates it).
        let curvature = 0.5 * (ga + gb - 2.0 * gm);
        if curvature < 0.0 {
            let theta = -(gb - ga) / (4.0 * curvature);
            if theta.abs() < 1.0 {
                let t = mid + theta * half;
                piece_peak = piece_peak.max_by_value((abs_acc(t)?, t));
            }
        }
        self.peak = self.peak.max_by_value(piece_peak);
        if in_window(mid) {
            self.window_peak = Some(
                self.window_peak
                    .map_or(piece_peak.0, |p| p.max(piece_peak.0)),
            );
            // Simpson's rule on |a|²: exact for cubics, error O(h⁵) per step.
            self.window_square_integral += (b - a) / 6.0 * (ga * ga + 4.0 * gm * gm + gb * gb);
            let start = self.window_covered.map_or(a, |w| w[0]);
            self.window_covered = Some([start, b]);
        }
        self.last = (b, gb);
        Ok(())
    }

    /// The summary of what was fed, with the wall time (s) of the run.
    pub fn finish(&self, wall_s: f64) -> ComfortSummary {
        let (from, to) = STEADY_WINDOW_S;
        let mut warnings = Vec::new();
        let (window_peak, rms) = match self.window_covered {
            Some([a, b]) if b > a => (
                self.window_peak,
                Some((self.window_square_integral / (b - a)).sqrt()),
            ),
            _ => {
                warnings.push(format!(
                    "the run ends at {} s, before the {from}–{to} s window: its peak and RMS \
                     are not available",
                    self.last.0
                ));
                (None, None)
            }
        };
        let window = self.window_covered.filter(|[a, b]| b > a);
        if let Some([_, b]) = window
            && b < to
        {
            warnings.push(format!(
                "the run ends at {b} s: the {from}–{to} s peak and RMS cover {from}–{b} s only"
            ));
        }
        ComfortSummary {
            peak_abs_acc_mg: self.peak.0,
            peak_time_s: self.peak.1,
            peak_abs_acc_mg_5_10: window_peak,
            rms_abs_acc_mg_5_10: rms,
            window_s: window,
            exceeds_10mg: self.peak.0 > COMFORT_LIMIT_MG,
            wall_s,
            warnings,
        }
    }
}

fn in_window(t: f64) -> bool {
    (STEADY_WINDOW_S.0..=STEADY_WINDOW_S.1).contains(&t)
}

/// `(value, time)` pairs, the larger value kept (the earlier on a tie; NaN never wins over a
/// number, and a NaN peak stays NaN only if everything is NaN).
trait MaxByValue {
    fn max_by_value(self, other: Self) -> Self;
}

impl MaxByValue for (f64, f64) {
    fn max_by_value(self, other: Self) -> Self {
        if other.0 > self.0 || self.0.is_nan() {
            other
        } else {
            self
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
    use std::f64::consts::PI;

    /// Feed `g` over `[0, t_end]` in uneven steps (h cycling through 0.7, 1.3, 1.0 × `h`).
    fn feed(g: impl Fn(f64) -> f64, t_end: f64, h: f64) -> ComfortSummary {
        let mut integrator = ComfortIntegrator::new(0.0, g(0.0));
        let mut t = 0.0;
        let mut i = 0;
        while t < t_end {
            t = (t + h * [0.7, 1.3, 1.0][i % 3]).min(t_end);
            i += 1;
            integrator.step(t, |s| Ok::<_, ()>(g(s))).unwrap();
        }
        integrator.finish(1.5)
    }

    #[test]
    fn peak_between_steps_is_found_and_rms_is_the_integral() {
        // g = 3 + 2 sin(ωt), ω = 2π·1.3: peak 5 at ωt = π/2 + 2πk, whatever the steps.
        let w = 2.0 * PI * 1.3;
        let g = |t: f64| 3.0 + 2.0 * (w * t).sin();
        // Steps of ~0.01 s (about 77 per period), almost none landing on a maximum.
        let s = feed(g, 10.0, 0.01);
        // The refinement evaluates g at the vertex of the parabola through three points h/2
        // apart; the vertex is off the maximum by ~ g''' h² / g'' ~ ω h² ≈ 1e-3 s, which costs
        // ½ |g''| (1e-3 s)² ≈ ½ · 2ω² · 1e-6 ≈ 7e-5 at most; 1e-4 allows for that.
        assert!(
            (s.peak_abs_acc_mg - 5.0).abs() < 1e-4,
            "{}",
            s.peak_abs_acc_mg
        );
        assert!(s.peak_abs_acc_mg <= 5.0);
        assert!((s.peak_abs_acc_mg_5_10.unwrap() - 5.0).abs() < 1e-4);
        // ∫₅¹⁰ (3 + 2 sin ωt)² dt = 45 + 12 ∫ sin ωt + 4 ∫ sin² ωt, in closed form.
        let int_sin = ((w * 5.0).cos() - (w * 10.0).cos()) / w;
        let int_sin2 = 2.5 - ((2.0 * w * 10.0).sin() - (2.0 * w * 5.0).sin()) / (4.0 * w);
        let rms = ((45.0 + 12.0 * int_sin + 4.0 * int_sin2) / 5.0).sqrt();
        // Simpson per step of h ≤ 0.013 s: error ≤ h⁵/2880 · max|(g²)⁗| ≈ 3.7e-10/2880 · 2e5
        // ≈ 2.6e-8 per step, ≤ 1.3e-5 over the 500 steps of the window in the integral, so
        // ≤ 1.3e-5 / (2 · 5 s · 3.3) ≈ 4e-7 in the RMS.
        assert!(
            (s.rms_abs_acc_mg_5_10.unwrap() - rms).abs() < 1e-6,
            "{s:?} vs {rms}"
        );
        let [from, to] = s.window_s.unwrap();
        assert!((from - 5.0).abs() < 1e-12 && to == 10.0);
        assert!(!s.exceeds_10mg && s.warnings.is_empty());
        assert_eq!(s.wall_s, 1.5);
    }

    #[test]
    fn the_peak_does_not_depend_on_the_step_pattern() {
        let g = |t: f64| 20.0 * (2.0 * PI * t).sin().abs() * (-0.1 * t).exp();
        let coarse = feed(g, 10.0, 2e-3);
        let fine = feed(g, 10.0, 3e-4);
        // Exact: the first maximum of 20 e^{-0.1 t} |sin 2πt|, at tan 2πt = 20π: t ≈ 0.2492.
        let t_peak = (20.0 * PI).atan() / (2.0 * PI);
        let exact = g(t_peak);
        for s in [&coarse, &fine] {
            assert!(
                (s.peak_abs_acc_mg - exact).abs() < 1e-6,
                "{}",
                s.peak_abs_acc_mg
            );
            assert!((s.peak_time_s - t_peak).abs() < 1e-3);
            assert!(s.exceeds_10mg);
        }
    }

    #[test]
    fn empty_window_is_null_with_a_warning() {
        let s = feed(|t| 4.0 - t, 3.0, 0.01);
        assert_eq!(s.peak_abs_acc_mg_5_10, None);
        assert_eq!(s.rms_abs_acc_mg_5_10, None);
        assert_eq!(s.window_s, None);
        assert_eq!(s.peak_abs_acc_mg, 4.0);
        assert_eq!(s.warnings.len(), 1);
        assert!(
            s.warnings[0].contains("before the 5–10 s window"),
            "{:?}",
            s.warnings
        );
        let json = serde_json::to_value(&s).unwrap();
        assert!(json["peak_abs_acc_mg_5_10"].is_null() && json["rms_abs_acc_mg_5_10"].is_null());
    }

    #[test]
    fn a_cut_window_says_so() {
        // |a| = 2 constant: RMS 2 over whatever part of the window is covered.
        let s = feed(|_| 2.0, 7.0, 0.1);
        // The window starts where the step sums reach 5 s (to rounding) and ends at t_end.
        let [from, to] = s.window_s.unwrap();
        assert!((from - 5.0).abs() < 1e-12 && to == 7.0, "{from} {to}");
        assert!((s.rms_abs_acc_mg_5_10.unwrap() - 2.0).abs() < 1e-12);
        assert!(
            s.warnings[0].contains("cover 5–7 s only"),
            "{:?}",
            s.warnings
        );
    }
}
