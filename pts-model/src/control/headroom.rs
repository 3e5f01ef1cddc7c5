//! The internal model's headroom governor: a leak on the resonator states that sets in when
//! a command's peak over the last excitation period comes near its actuator limit, so that a
//! plant whose complete 1 Hz cancellation needs more force than the actuators have gets a
//! nearly sinusoidal command inside the limits instead of one clipped every cycle.
//!
//! Why: the resonators ([`super::lqg`]) drive the 1 Hz acceleration to zero whatever force
//! that takes ([`super::cancellation`]). On 8 of the 64 robustness corners (`k_xB`, `k_βB`
//! × 0.8, `k_A` × 1.2) that is ≈ 6.1 kN of rear actuator amplitude about its 5003 N static
//! share, more than the 0 N lower limit leaves, in the steady state and not only in the start
//! transient. Clamped at 0 N every cycle (with the back-calculation of [`super::lqg`]) the
//! 1 Hz residual is small (2.7 / 2.9 mg in `a_x` / `a_z`), but the clipped force rings the
//! structure: 2–6 Hz components of ~3 mg each, a peak of 19.1 mg. A soft start of the
//! resonators does not help (19.0 mg with a 1.5 s smoothstep on their input): the demand is
//! the plant's, at every cycle.
//!
//! Per sample `k` and command `i`, with the command offset `u_i` (N) and its limits
//! `[lower_i, upper_i]` about the feedforward (N; `lower_i ≤ 0 ≤ upper_i`):
//! - the utilisation `r_i = u_i/upper_i` if `u_i ≥ 0`, else `u_i/lower_i` (1 at the limit);
//! - its peak `ρ_i` over the last `window` samples (one excitation period);
//! - a leak that integrates the excess over the set point `ρ_*`:
//!   `ε_i ← clamp(ε_i + κ (ρ_i − ρ_*), 0, ε_max)`;
//! - the governed states of the next sample lose `C_ξ⁺ diag(ε) C_ξ ξ`, with `C_ξ` the law's
//!   output matrix of those states (full row rank): each command's share from the governed
//!   states shrinks by its own `ε_i` (`C_ξ C_ξ⁺ = I`), the other command's share is left as is,
//!   so the internal model gives up cancellation only where an actuator runs out of room, and
//!   the other actuator's resonator feedback makes up what it can.
//!
//! The integral makes the leak settle at the value that holds the peak command at `ρ_*` of
//! the room (a proportional leak either left the clamp in place or, strong enough to remove
//! it, set the resonators oscillating at half the excitation frequency). While no command
//! reaches `ρ_*` the leak stays 0 and the law is its linear self, and the closed-loop poles
//! and margins are those of the linear law. The nominal planar run is bit for bit the run
//! without the governor (`tests/control_lqg.rs`); its forces come down to 948 N (0.81 of the
//! room), the spatial run's to 801 N (0.84).

use std::ops::Range;

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::error::PtsError;

/// The governor's settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HeadroomSettings {
    /// Utilisation `ρ_*` (of the headroom, 0…1) the governor holds the peak command at.
    pub onset: f64,
    /// Largest leak `ε_max` per sample.
    pub max_leak_per_sample: f64,
    /// Integral gain `κ`: leak change per sample per unit of utilisation above `ρ_*`.
    pub integral_gain: f64,
}

impl Default for HeadroomSettings {
    /// `ρ_* = 0.9`, `ε_max = 5e-3` per sample (a 0.2 s time constant at 1 kHz), `κ = 3e-6`:
    /// measured on the worst corner (m_c, k_xB, k_βB, k_βA × 0.8, k_zB, k_A × 1.2), peak
    /// 5–10 s: κ = 1e-6: 9.4 mg, 3e-6: 6.2 mg, 1e-5: 7.5 mg (ρ_* = 0.9); ρ_* = 0.85 with
    /// κ = 3e-6: 7.2 mg. 0.9 also leaves room above the spatial run's forces (down to 801 N,
    /// 0.84 of the room).
    fn default() -> Self {
        HeadroomSettings {
            onset: 0.9,
            max_leak_per_sample: 5e-3,
            integral_gain: 3e-6,
        }
    }
}

/// The governor with its history (module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HeadroomGovernor {
    /// The resonator states it leaks.
    pub states: Range<usize>,
    /// Settings.
    pub settings: HeadroomSettings,
    /// Length of the peak window (samples).
    pub window: usize,
    /// `C_ξ`: the law's output per governed state (N per state unit).
    #[serde(skip)]
    output: DMatrix<f64>,
    /// `C_ξ⁺`.
    #[serde(skip)]
    inverse: DMatrix<f64>,
    /// Per output, the utilisation of the last `window` samples.
    #[serde(skip)]
    history: Vec<Vec<f64>>,
    /// Per output, the leak `ε` (per sample).
    #[serde(skip)]
    leak: Vec<f64>,
    #[serde(skip)]
    next: usize,
}

impl HeadroomGovernor {
    /// A governor on `states` with a peak window of `window` samples (≥ 1).
    pub fn new(
        states: Range<usize>,
        output: DMatrix<f64>,
        window: usize,
        settings: HeadroomSettings,
    ) -> Result<Self, PtsError> {
        let ok = window >= 1
            && settings.onset.is_finite()
            && (0.0..1.0).contains(&settings.onset)
            && settings.max_leak_per_sample.is_finite()
            && (0.0..1.0).contains(&settings.max_leak_per_sample);
        if !ok {
            return Err(PtsError::Usage(format!(
                "headroom governor: need a window ≥ 1 sample, 0 ≤ onset < 1 and 0 ≤ leak < 1, got {window}, {settings:?}"
            )));
        }
        if output.ncols() != states.len() {
            return Err(PtsError::Usage(format!(
                "headroom governor: {} states but an output matrix with {} columns",
                states.len(),
                output.ncols()
            )));
        }
        let inverse = output
            .clone()
            .pseudo_inverse(1e-12)
            .map_err(|e| PtsError::Usage(format!("headroom governor: {e}")))?;
        Ok(HeadroomGovernor {
            states,
            settings,
            window,
            history: vec![vec![0.0; window]; output.nrows()],
            leak: vec![0.0; output.nrows()],
            output,
            inverse,
            next: 0,
        })
    }

    /// Forget the history.
    pub fn reset(&mut self) {
        for h in &mut self.history {
            h.fill(0.0);
        }
        self.leak.fill(0.0);
        self.next = 0;
    }

    /// The utilisation of command `u` within `[lower, upper]` (module docs); a side with no
    /// room (`upper ≤ 0` or `lower ≥ 0`) counts as fully used when `u` points to it.
    pub fn utilisation(u: f64, lower: f64, upper: f64) -> f64 {
        let room = if u >= 0.0 { upper } else { -lower };
        if room > 0.0 {
            u.abs() / room
        } else if u == 0.0 {
            0.0
        } else {
            1.0
        }
    }

    /// The current leaks `ε_i` per command (per sample).
    pub fn leaks(&self) -> &[f64] {
        &self.leak
    }

    /// Record this sample's command offsets `u` (N) within `[lower, upper]` (N) and leak the
    /// governed part `next` of the next state (module docs).
    pub fn govern(&mut self, u: &[f64], lower: &[f64], upper: &[f64], next: &mut [f64]) {
        let HeadroomSettings {
            onset,
            max_leak_per_sample,
            integral_gain,
        } = self.settings;
        let mut leak = DVector::zeros(self.history.len());
        for (i, h) in self.history.iter_mut().enumerate() {
            h[self.next] = Self::utilisation(u[i], lower[i], upper[i]);
            let peak = h.iter().copied().fold(0.0, f64::max);
            self.leak[i] =
                (self.leak[i] + integral_gain * (peak - onset)).clamp(0.0, max_leak_per_sample);
            leak[i] = self.leak[i];
        }
        self.next = (self.next + 1) % self.window;
        if leak.iter().all(|&e| e == 0.0) {
            return;
        }
        let xi = DVector::from_column_slice(next);
        let out = &self.output * &xi;
        let delta = &self.inverse * out.component_mul(&leak);
        for (x, d) in next.iter_mut().zip(delta.iter()) {
            *x -= d;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn governor(window: usize) -> HeadroomGovernor {
        // Two commands from four states: u_1 = ξ_1 + ξ_3, u_2 = ξ_2 − ξ_4 (full row rank).
        let c = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, -1.0]);
        HeadroomGovernor::new(
            2..6,
            c,
            window,
            HeadroomSettings {
                onset: 0.9,
                max_leak_per_sample: 1e-2,
                integral_gain: 1e-3,
            },
        )
        .unwrap()
    }

    #[test]
    fn utilisation_is_the_used_share_of_the_room_on_the_commanded_side() {
        assert_eq!(
            HeadroomGovernor::utilisation(2500.0, -5000.0, 7000.0),
            2500.0 / 7000.0
        );
        assert_eq!(HeadroomGovernor::utilisation(-2500.0, -5000.0, 7000.0), 0.5);
        assert_eq!(HeadroomGovernor::utilisation(-6000.0, -5000.0, 7000.0), 1.2);
        // No room on the commanded side: fully used; no command: unused.
        assert_eq!(HeadroomGovernor::utilisation(-1.0, 0.0, 7000.0), 1.0);
        assert_eq!(HeadroomGovernor::utilisation(0.0, 0.0, 0.0), 0.0);
    }

    #[test]
    fn below_the_set_point_nothing_changes() {
        let mut g = governor(3);
        let mut next = [0.3, -0.2, 0.5, 0.7];
        for _ in 0..10 {
            g.govern(
                &[800.0, -4000.0],
                &[-5000.0, -5000.0],
                &[1000.0, 7000.0],
                &mut next,
            );
        }
        // Utilisations 0.8 and 0.8 < 0.9: bit for bit the same state.
        assert_eq!(next, [0.3, -0.2, 0.5, 0.7]);
        assert_eq!(g.leaks(), [0.0, 0.0]);
    }

    #[test]
    fn the_leak_integrates_the_windowed_peak_and_shrinks_only_that_command() {
        let mut g = governor(3);
        let (lower, upper) = ([-1000.0, -1000.0], [1000.0, 1000.0]);
        // One sample at 1.4 of the room on command 1, then quiet: the peak stays in the
        // 3-sample window for three samples, so the leak grows by κ (1.4 − 0.9) = 5e-4 three
        // times, then falls by κ · 0.9 per sample once the window has forgotten it.
        let mut leaks = Vec::new();
        for k in 0..5 {
            let u = if k == 0 { [-1400.0, 0.0] } else { [0.0, 0.0] };
            let mut next = [0.0; 4];
            g.govern(&u, &lower, &upper, &mut next);
            leaks.push(g.leaks()[0]);
            assert_eq!(g.leaks()[1], 0.0);
        }
        let expected = [5e-4, 1e-3, 1.5e-3, 6e-4, 0.0];
        for (l, e) in leaks.iter().zip(expected) {
            assert!((l - e).abs() < 1e-15, "{leaks:?}");
        }
        // A leak ε_1 on command 1 takes ε_1 of its governed share away and leaves command 2's.
        let mut g = governor(3);
        let mut next = [0.0; 4];
        g.govern(&[-1400.0, 0.0], &lower, &upper, &mut next);
        let mut next = [0.3, -0.2, 0.5, 0.7];
        let (u1, u2) = (next[0] + next[2], next[1] - next[3]);
        g.govern(&[0.0, 0.0], &lower, &upper, &mut next);
        let e1 = g.leaks()[0];
        assert!((e1 - 1e-3).abs() < 1e-15);
        assert!(
            ((next[0] + next[2]) - (1.0 - e1) * u1).abs() < 1e-14,
            "{next:?}"
        );
        assert!(((next[1] - next[3]) - u2).abs() < 1e-14, "{next:?}");
        // The leak is capped at ε_max.
        for _ in 0..100 {
            g.govern(&[-1e6, 0.0], &lower, &upper, &mut next);
        }
        assert_eq!(g.leaks()[0], 1e-2);
        g.reset();
        assert_eq!(g.leaks(), [0.0, 0.0]);
    }

    #[test]
    fn bad_settings_are_usage_errors() {
        let c = DMatrix::identity(2, 2);
        let s = HeadroomSettings::default();
        assert!(HeadroomGovernor::new(0..2, c.clone(), 0, s).is_err());
        assert!(HeadroomGovernor::new(0..3, c.clone(), 10, s).is_err());
        let bad = HeadroomSettings { onset: 1.0, ..s };
        assert!(HeadroomGovernor::new(0..2, c, 10, bad).is_err());
    }
}
