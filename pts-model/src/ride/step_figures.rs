//! The per-axis comfort figures of a ride from every accepted integrator step, not from the
//! output samples, so that they do not depend on the output rate.
//!
//! [`StepFigures`] is fed each accepted step and evaluates the three channels (the cabin's
//! `a_x`, `a_y`, `a_z − a_ref`, m/s²) on the step's dense output, projected onto the loops, at
//! the step's midpoint and end, and per channel at the vertex of the parabola through the
//! three values of `|a|` when that is a maximum inside the step. The peak of a channel is the
//! largest of those `|a|`, its RMS the square root of `∫ a² dt / T` by Simpson's rule over the
//! steps (exact for cubics; the steps are the integrator's, at rtol 1e-8 far shorter than the
//! channel's fastest oscillation). It is the scheme of `summary::ComfortIntegrator` (the planar
//! `|a|` over the paper's fixed 5–10 s window), for three signed channels over a window
//! `t ≥ from` that a ride or a constant-speed run chooses.

use super::run::AxisComfort;
use crate::summary::MILLI_G;

/// The channels: world x, y, and z with the profile's acceleration taken out.
pub const AXES: [&str; 3] = ["x", "y", "z"];

/// Running peak and `∫ a² dt` per channel over the part of a run at `t ≥ from`.
#[derive(Clone, Debug, PartialEq)]
pub struct StepFigures {
    /// Start of the window (s).
    from: f64,
    /// End of the part fed so far (s) and the channels there (m/s²).
    last: (f64, [f64; 3]),
    /// Peak `|a|` per channel (m/s²) inside the window.
    peak: [f64; 3],
    /// `∫ a² dt` per channel over the window fed so far (m²/s³).
    square_integral: [f64; 3],
    /// Covered part of the window `[from, to]` (s), once any of it was fed.
    covered: Option<(f64, f64)>,
}

impl StepFigures {
    /// Start at `t0` (s) with the channels `a0` (m/s²); the figures cover `t ≥ from` (s).
    #[must_use]
    pub fn new(t0: f64, a0: [f64; 3], from: f64) -> Self {
        let mut figures = StepFigures {
            from,
            last: (t0, a0),
            peak: [0.0; 3],
            square_integral: [0.0; 3],
            covered: None,
        };
        if t0 >= from {
            figures.peak = a0.map(f64::abs);
            figures.covered = Some((t0, t0));
        }
        figures
    }

    /// Feed the step from the last time fed to `t_end` (s); `channels(t)` evaluates the three
    /// channels (m/s²) on the step's dense output at any `t` in it. What lies before the time
    /// already reached (a restart after a switch of integrator) is ignored; a step across
    /// `from` is split there.
    ///
    /// # Errors
    /// The first error of `channels`.
    pub fn step<E>(
        &mut self,
        t_end: f64,
        mut channels: impl FnMut(f64) -> Result<[f64; 3], E>,
    ) -> Result<(), E> {
        if self.last.0 < self.from && self.from < t_end {
            self.piece(self.from, &mut channels)?;
        }
        if self.last.0 < t_end {
            self.piece(t_end, &mut channels)?;
        }
        Ok(())
    }

    /// One piece `[last, b]`, wholly before or wholly inside the window.
    fn piece<E>(
        &mut self,
        b: f64,
        channels: &mut impl FnMut(f64) -> Result<[f64; 3], E>,
    ) -> Result<(), E> {
        let (a, va) = self.last;
        let half = 0.5 * (b - a);
        let mid = a + half;
        let vm = channels(mid)?;
        let vb = channels(b)?;
        if mid >= self.from {
            for k in 0..3 {
                let (ga, gm, gb) = (va[k].abs(), vm[k].abs(), vb[k].abs());
                let mut peak = self.peak[k].max(ga).max(gm).max(gb);
                // The parabola through the three |a|, in θ = (t − mid)/half ∈ [−1, 1]: a
                // maximum inside the piece where its slope vanishes; |a| is evaluated there.
                let curvature = 0.5 * (ga + gb - 2.0 * gm);
                if curvature < 0.0 {
                    let theta = -(gb - ga) / (4.0 * curvature);
                    if theta.abs() < 1.0 {
                        peak = peak.max(channels(mid + theta * half)?[k].abs());
                    }
                }
                // A NaN channel makes the peak NaN (f64::max would drop it).
                self.peak[k] = if [ga, gm, gb].iter().any(|v| v.is_nan()) {
                    f64::NAN
                } else {
                    peak
                };
                self.square_integral[k] +=
                    (b - a) / 6.0 * (va[k] * va[k] + 4.0 * vm[k] * vm[k] + vb[k] * vb[k]);
            }
            let start = self.covered.map_or(a, |c| c.0);
            self.covered = Some((start, b));
        }
        self.last = (b, vb);
        Ok(())
    }

    /// Peak and RMS per channel (mg) over the covered window; zeros if none of it was fed.
    #[must_use]
    pub fn figures(&self) -> Vec<AxisComfort> {
        let span = self.covered.map_or(0.0, |(a, b)| b - a);
        AXES.iter()
            .enumerate()
            .map(|(k, axis)| AxisComfort {
                axis: (*axis).to_owned(),
                peak_mg: self.peak[k] / MILLI_G,
                rms_mg: if span > 0.0 {
                    (self.square_integral[k] / span).sqrt() / MILLI_G
                } else {
                    0.0
                },
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::StepFigures;
    use crate::summary::MILLI_G;

    /// A sine of amplitude A on x, a constant on y and a ramp on z, fed in uneven steps:
    /// peak A and RMS A/√2 over whole periods, the constant's own value, and the ramp's RMS
    /// `√(∫ t² dt / T)` by hand, none of which any sampling grid sees exactly.
    #[test]
    fn hand_values_from_uneven_steps() {
        let w = 2.0 * std::f64::consts::PI * 3.0;
        let channels = |t: f64| Ok::<_, ()>([2.0 * (w * t).sin(), -0.5, t]);
        let from = 1.0;
        let mut figures = StepFigures::new(0.0, channels(0.0).unwrap(), from);
        let mut t: f64 = 0.0;
        let mut k = 0;
        while t < 3.0 {
            // Steps of 2.3 ms to 7.1 ms, none aligned with the sine's crests.
            let h = [2.3e-3, 7.1e-3, 4.4e-3][k % 3];
            t = (t + h).min(3.0);
            figures.step(t, channels).unwrap();
            k += 1;
        }
        let f = figures.figures();
        let mg = |v: f64| v / MILLI_G;
        // Peak: the parabola's vertex is evaluated, so the crest is found to rounding of the
        // vertex location (|Δθ|² · curvature: below 1e-6 relative at these steps).
        assert!(
            (f[0].peak_mg - mg(2.0)).abs() < 1e-6 * mg(2.0),
            "{:?}",
            f[0]
        );
        // RMS over 6 whole periods (1–3 s): A/√2; Simpson with h ≤ 7 ms on sin²: ~1e-7.
        let rms = 2.0 / 2.0_f64.sqrt();
        assert!((f[0].rms_mg - mg(rms)).abs() < 1e-6 * mg(rms), "{:?}", f[0]);
        assert!((f[1].peak_mg - mg(0.5)).abs() < 1e-12 && (f[1].rms_mg - mg(0.5)).abs() < 1e-9);
        // z = t over 1–3 s: peak 3, RMS √((27 − 1)/3 / 2) = √(13/3); Simpson is exact here.
        assert!((f[2].peak_mg - mg(3.0)).abs() < 1e-9, "{:?}", f[2]);
        let ramp = (13.0_f64 / 3.0).sqrt();
        assert!(
            (f[2].rms_mg - mg(ramp)).abs() < 1e-9 * mg(ramp),
            "{:?}",
            f[2]
        );
    }

    /// A restart before the time reached (after a switch of integrator) is not counted twice.
    #[test]
    fn overlapping_steps_are_fed_once() {
        let channels = |_: f64| Ok::<_, ()>([1.0, 1.0, 1.0]);
        let mut figures = StepFigures::new(0.0, [1.0; 3], 0.0);
        figures.step(1.0, channels).unwrap();
        figures.step(0.5, channels).unwrap();
        figures.step(2.0, channels).unwrap();
        let f = figures.figures();
        assert!((f[0].rms_mg - 1.0 / MILLI_G).abs() < 1e-9, "{f:?}");
    }
}
