//! The jerk-limited travel profile of a ride: from rest at height 0 to rest at height `H`
//! (m) with speed, acceleration and jerk bounded by `V` (m/s), `A` (m/s²), `J` (m/s³). Seven
//! segments of constant jerk `+J, 0, −J, 0 (cruise), −J, 0, +J`; where `V` or `A` cannot be
//! reached over `H` (or `A` within `V`), the plateaus shrink to zero and the peak speed is the
//! largest one that fits (found by bisection, the distance being increasing in it).
//!
//! Written here rather than taken from a crate: it is twenty lines of closed-form kinematics,
//! and the project's crates (DEPENDENCIES.md) hold no trajectory generator.

use crate::error::PtsError;

/// Position, speed, acceleration and jerk of the profile at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TravelState {
    /// Height (m).
    pub position: f64,
    /// Speed (m/s).
    pub speed: f64,
    /// Acceleration (m/s²).
    pub acceleration: f64,
    /// Jerk (m/s³).
    pub jerk: f64,
}

/// A jerk-limited point-to-point profile.
#[derive(Clone, Debug, PartialEq)]
pub struct TravelProfile {
    /// `(start time [s], start state, jerk [m/s³])` per segment, seven of them.
    segments: Vec<(f64, TravelState)>,
    /// End time (s).
    duration: f64,
    /// The peak speed reached (m/s, ≤ V).
    peak_speed: f64,
}

/// Duration of the acceleration phase to speed `v` and its distance: `(T_j, T_a, d_a)`.
fn acceleration_phase(v: f64, a: f64, j: f64) -> (f64, f64, f64) {
    let (tj, ta) = if v * j >= a * a {
        (a / j, v / a + a / j)
    } else {
        let tj = (v / j).sqrt();
        (tj, 2.0 * tj)
    };
    // Symmetric in time: the mean speed of the phase is v/2.
    (tj, ta, 0.5 * v * ta)
}

impl TravelProfile {
    /// The profile over `height` (m) with bounds `speed` (m/s), `accel` (m/s²), `jerk` (m/s³).
    ///
    /// # Errors
    /// [`PtsError::Usage`] unless every argument is positive and finite.
    pub fn new(height: f64, speed: f64, accel: f64, jerk: f64) -> Result<Self, PtsError> {
        for (name, value, unit) in [
            ("height", height, "m"),
            ("speed", speed, "m/s"),
            ("acceleration", accel, "m/s²"),
            ("jerk", jerk, "m/s³"),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(PtsError::Usage(format!(
                    "the travel {name} must be positive and finite, got {value} {unit}"
                )));
            }
        }
        let mut v = speed;
        if 2.0 * acceleration_phase(v, accel, jerk).2 > height {
            let (mut lo, mut hi) = (0.0, speed);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if 2.0 * acceleration_phase(mid, accel, jerk).2 > height {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            v = lo;
        }
        let (tj, ta, da) = acceleration_phase(v, accel, jerk);
        let tc = ((height - 2.0 * da) / v).max(0.0);
        let durations = [tj, ta - 2.0 * tj, tj, tc, tj, ta - 2.0 * tj, tj];
        let jerks = [jerk, 0.0, -jerk, 0.0, -jerk, 0.0, jerk];
        let mut segments = Vec::with_capacity(7);
        let mut t = 0.0;
        let mut state = TravelState {
            position: 0.0,
            speed: 0.0,
            acceleration: 0.0,
            jerk: jerks[0],
        };
        for (k, (&d, &j)) in durations.iter().zip(&jerks).enumerate() {
            state.jerk = j;
            segments.push((t, state));
            state = advance(state, d);
            t += d;
            if k == 6 {
                state.jerk = 0.0;
            }
        }
        Ok(TravelProfile {
            segments,
            duration: t,
            peak_speed: v,
        })
    }

    /// End time (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The peak speed (m/s).
    pub fn peak_speed(&self) -> f64 {
        self.peak_speed
    }

    /// The state at time `t` (s): at rest at 0 before the start, at rest at the end after it.
    pub fn at(&self, t: f64) -> TravelState {
        if t <= 0.0 {
            return TravelState {
                position: 0.0,
                speed: 0.0,
                acceleration: 0.0,
                jerk: 0.0,
            };
        }
        if t >= self.duration {
            let (t0, s0) = self.segments[6];
            let mut end = advance(s0, self.duration - t0);
            end.speed = 0.0;
            end.acceleration = 0.0;
            end.jerk = 0.0;
            return end;
        }
        let k = self
            .segments
            .iter()
            .rposition(|(t0, _)| *t0 <= t)
            .unwrap_or(0);
        let (t0, s0) = self.segments[k];
        advance(s0, t - t0)
    }
}

/// The state after `dt` (s) of constant jerk.
fn advance(s: TravelState, dt: f64) -> TravelState {
    TravelState {
        position: s.position
            + s.speed * dt
            + s.acceleration * dt * dt / 2.0
            + s.jerk * dt * dt * dt / 6.0,
        speed: s.speed + s.acceleration * dt + s.jerk * dt * dt / 2.0,
        acceleration: s.acceleration + s.jerk * dt,
        jerk: s.jerk,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_profile_has_the_closed_form_duration_and_respects_its_bounds() {
        // Both plateaus reached: T = H/V + V/A + A/J (the textbook seven-segment profile).
        let (h, v, a, j) = (60.0, 4.0, 1.0, 1.0);
        let p = TravelProfile::new(h, v, a, j).unwrap();
        let expected = h / v + v / a + a / j;
        assert!((p.duration() - expected).abs() < 1e-12, "{}", p.duration());
        let end = p.at(p.duration());
        assert!((end.position - h).abs() < 1e-9, "{end:?}");
        let n = 20000;
        let dt = p.duration() / n as f64;
        for i in 0..n {
            let s = p.at(i as f64 * dt);
            assert!(s.speed <= v + 1e-12 && s.acceleration.abs() <= a + 1e-12);
            assert!(s.jerk.abs() <= j && s.speed >= -1e-12);
            // Central differences of the position give the speed (O(dt²) = 1e-6 here).
            if i > 0 {
                let t = i as f64 * dt;
                let fd = (p.at(t + 1e-4).position - p.at(t - 1e-4).position) / 2e-4;
                assert!((fd - s.speed).abs() < 1e-6, "t = {t}: {fd} vs {}", s.speed);
            }
        }
    }

    #[test]
    fn short_ride_lowers_the_peak_speed_and_still_ends_at_rest_at_the_height() {
        let p = TravelProfile::new(3.0, 10.0, 1.2, 1.0).unwrap();
        assert!(p.peak_speed() < 10.0);
        let end = p.at(p.duration());
        assert!((end.position - 3.0).abs() < 1e-9, "{end:?}");
        let before_end = p.at(p.duration() - 1e-9);
        assert!(before_end.speed.abs() < 1e-8 && before_end.acceleration.abs() < 1e-6);
    }

    #[test]
    fn bad_bounds_are_usage_errors() {
        for args in [
            (0.0, 1.0, 1.0, 1.0),
            (1.0, -1.0, 1.0, 1.0),
            (1.0, 1.0, f64::NAN, 1.0),
        ] {
            assert!(matches!(
                TravelProfile::new(args.0, args.1, args.2, args.3),
                Err(PtsError::Usage(_))
            ));
        }
    }
}
