//! The LQG controller with an internal model of the 1 Hz rail excitation.
//!
//! Damping alone cannot bring the cabin below 10 mg (issue 18: the steady forced response at
//! 1 Hz is ≈ 15.2 mg horizontal, 8.8 mg vertical), so the controller rejects the excitation
//! itself. The travel speed fixes its frequency (10 m/s over a 10 m period: 1 Hz), so the
//! controller carries an internal model of it: for each measured acceleration `a_x`, `a_z` a
//! discrete resonator with its poles exactly at `e^{±jωT}`, `ω = 2π · 1 Hz`,
//!
//! ```text
//! ξ_{k+1} = R(ωT) ξ_k + [0, T]' y_k,   R(θ) = [[cos θ, sin θ], [−sin θ, cos θ]]
//! ```
//!
//! (`ξ` in m/s: the acceleration integrated at 1 Hz). The loop gain is infinite at 1 Hz, so
//! a 1 Hz excitation entering anywhere leaves no steady 1 Hz acceleration at the sensor, for
//! every plant the loop keeps stable (the internal-model principle) — which is what makes the
//! rejection robust to the cabin mass and the stiffnesses.
//!
//! **Regulator** (LQR on the augmented design model `z = [x; ξ]`, `x` the sampled plant with
//! the actuator lags of [`super::design`]): cost `Σ q_a |y_k|² + q_ξ |ξ_k|² + r |u_k|²`, the
//! acceleration `y = C x` unweighted in frequency except through the resonators (a weighting
//! with infinite gain at 1 Hz; the ISO W_k/W_d filters are not used in the design because
//! the target is the unweighted 10 mg line). `u = −K_x x̂ − K_ξ ξ`.
//!
//! **Estimator** (steady-state discrete Kalman predictor of `x` from the two accelerometer
//! signals; no stroke sensors): process noise enters with the actuator commands (standard
//! deviation `σ_u` N per sample, through `Γ`; the rail excitation itself is left to the
//! resonators), sensor noise `σ_y` m/s² per axis, white and independent.
//! `x̂_{k+1} = Φ x̂_k + Γ u_k + L (y_k − C x̂_k)`,
//! `L = Φ P C' (C P C' + V)⁻¹`, `P` from the dual DARE.
//!
//! The controller, input `y` (m/s²), output command offsets (N), state `[x̂; ξ]`:
//! `A_c = [[Φ − Γ K_x − L C, −Γ K_ξ], [0, R]]`, `B_c = [L; B_r]`, `C_c = [−K_x, −K_ξ]`,
//! `D_c = 0` (the command of sample `k` uses `y` up to `k − 1`: one sample of computation time).
//!
//! **Anti-windup.** The actuators cannot pull (0 N) nor push beyond 12 kN. The law carries
//! the saturation gain `E = [Γ; −K_ξ⁺]` (`state_space` module docs): the observer propagates
//! the clamped command (`x̂_{k+1} = Φ x̂_k + Γ sat(u_k) + L (y_k − C x̂_k)`), and the
//! resonators are pulled back by what the clamp took away (back-calculation:
//! `−K_ξ ΔΞ = sat(u) − u`, `K_ξ` of full row rank). Inside the limits the law is unchanged.
//!
//! **Headroom.** Where the plant's complete 1 Hz cancellation needs more force than the room
//! between the static share and a limit ([`super::cancellation`]: on 8 of the 64 robustness
//! corners, ≈ 6.1 kN of rear actuator amplitude against 5003 N down to 0 N), the clamp acts
//! every cycle; with the anti-windup above the 1 Hz residual stays small, but the clipped
//! force rings the structure (peak 19.1 mg on the worst corner). The law therefore carries a
//! [`HeadroomGovernor`] on the resonator states ([`super::headroom`]): when a command's peak
//! over the last excitation period exceeds 0.9 of its room, the resonators' share of that
//! command leaks until the peak settles there, trading part of the cancellation for a force
//! that stays inside the limits (worst corner 6.2 mg). Below 0.9 of the room — the nominal
//! planar and spatial runs — it does nothing.

use std::f64::consts::PI;

use nalgebra::DMatrix;
use serde::Serialize;

use super::design::DesignModel;
use super::headroom::{HeadroomGovernor, HeadroomSettings};
use super::riccati::{DareSolution, solve_dare};
use super::state_space::DiscreteLti;
use crate::error::PtsError;

/// Frequency of the rail excitation (Hz): 10 m/s over the 10 m excitation period.
pub const EXCITATION_HZ: f64 = 1.0;

/// The LQG design's weights and noise levels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LqgWeights {
    /// Frequency of the internal model (Hz).
    pub excitation_hz: f64,
    /// Weight `q_a` on the squared cabin acceleration (per (m/s²)²).
    pub acceleration_weight: f64,
    /// Weight `q_ξ` on the squared resonator states (per (m/s)²).
    pub resonator_weight: f64,
    /// Weight `r` on the squared command offsets (per N²).
    pub force_weight: f64,
    /// Process noise with the commands, standard deviation per sample (N).
    pub process_noise_n: f64,
    /// Accelerometer noise, standard deviation per axis (m/s²).
    pub sensor_noise_mps2: f64,
}

impl Default for LqgWeights {
    /// The tuned design, picked from a grid of `q_a ∈ {0, 1, 1e2}`, `r ∈ {1e-7 … 1e-4}`,
    /// `q_ξ ∈ {1e3, 1e4, 1e5}`, `σ_u ∈ {10 … 1e4}` N, `σ_y ∈ {1e-3, 1e-2, 1e-1}` m/s², for the
    /// loop-at-a-time margins, the nonlinear chapter-5 peak, and stability of the design
    /// model with the cabin mass and all stiffnesses at ±20 %:
    /// - `q_ξ/r = 1e10` sets how fast the resonators cancel the 1 Hz response (the slowest
    ///   resonator pole of the closed loop has `|z| = 0.99858`, a time constant of 0.7 s);
    /// - `q_a = 0`: weighting the broadband acceleration as well (`q_a = 1e2`) lowered the
    ///   gain margin (21 → 17 dB) and the robustness without lowering the peak;
    /// - `σ_y = 1e-2 m/s²` (≈ 1 mg, a MEMS accelerometer), `σ_u = 100 N`: a filter that trusts
    ///   the measurements less than `σ_u/σ_y = 1e6` would (GM 24 dB, PM 59° nominal) but keeps
    ///   the loop stable with every stiffness at +20 %, which the faster filter does not
    ///   (spectral radius 1.003 there).
    fn default() -> Self {
        LqgWeights {
            excitation_hz: EXCITATION_HZ,
            acceleration_weight: 0.0,
            resonator_weight: 1.0e5,
            force_weight: 1.0e-5,
            process_noise_n: 100.0,
            sensor_noise_mps2: 1.0e-2,
        }
    }
}

impl LqgWeights {
    fn check(&self) -> Result<(), PtsError> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        if pos(self.excitation_hz)
            && nonneg(self.acceleration_weight)
            && nonneg(self.resonator_weight)
            && pos(self.force_weight)
            && pos(self.process_noise_n)
            && pos(self.sensor_noise_mps2)
        {
            Ok(())
        } else {
            Err(PtsError::Usage(format!(
                "LQG weights: need a positive frequency, force weight and noise levels and non-negative state weights, got {self:?}"
            )))
        }
    }
}

/// One Riccati problem `(A, B, Q, R)` of the design, as handed to [`solve_dare`].
#[derive(Clone, Debug)]
pub struct RiccatiProblem {
    /// `A`.
    pub a: DMatrix<f64>,
    /// `B`.
    pub b: DMatrix<f64>,
    /// `Q`.
    pub q: DMatrix<f64>,
    /// `R`.
    pub r: DMatrix<f64>,
}

/// The resonators `(R, B_r)` for `outputs` channels at `hz` (Hz) sampled at `period_s` (s).
pub fn resonators(hz: f64, period_s: f64, outputs: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let theta = 2.0 * PI * hz * period_s;
    let (s, c) = theta.sin_cos();
    let mut a = DMatrix::zeros(2 * outputs, 2 * outputs);
    let mut b = DMatrix::zeros(2 * outputs, outputs);
    for i in 0..outputs {
        let j = 2 * i;
        a[(j, j)] = c;
        a[(j, j + 1)] = s;
        a[(j + 1, j)] = -s;
        a[(j + 1, j + 1)] = c;
        b[(j + 1, i)] = period_s;
    }
    (a, b)
}

/// One period of the excitation `1/hz` (s) in samples of `period_s` (s), at least 1.
pub fn excitation_period_samples(hz: f64, period_s: f64) -> usize {
    ((1.0 / (hz * period_s)).round() as usize).max(1)
}

/// The regulator's Riccati problem on `z = [x; ξ]`.
pub fn regulator_problem(design: &DesignModel, w: &LqgWeights) -> Result<RiccatiProblem, PtsError> {
    w.check()?;
    let n = design.phi.nrows();
    let p = design.c.nrows();
    let m = design.gamma.ncols();
    let (ar, br) = resonators(w.excitation_hz, design.period_s, p);
    let na = n + 2 * p;
    let mut a = DMatrix::zeros(na, na);
    a.view_mut((0, 0), (n, n)).copy_from(&design.phi);
    a.view_mut((n, 0), (2 * p, n)).copy_from(&(&br * &design.c));
    a.view_mut((n, n), (2 * p, 2 * p)).copy_from(&ar);
    let mut b = DMatrix::zeros(na, m);
    b.view_mut((0, 0), (n, m)).copy_from(&design.gamma);
    let mut q = DMatrix::zeros(na, na);
    q.view_mut((0, 0), (n, n))
        .copy_from(&(design.c.transpose() * &design.c * w.acceleration_weight));
    for i in n..na {
        q[(i, i)] = w.resonator_weight;
    }
    let r = DMatrix::identity(m, m) * w.force_weight;
    Ok(RiccatiProblem { a, b, q, r })
}

/// The Kalman filter's (dual) Riccati problem: `(Φ', C', σ_u² Γ Γ', σ_y² I)`.
pub fn estimator_problem(design: &DesignModel, w: &LqgWeights) -> Result<RiccatiProblem, PtsError> {
    w.check()?;
    let p = design.c.nrows();
    Ok(RiccatiProblem {
        a: design.phi.transpose(),
        b: design.c.transpose(),
        q: &design.gamma * design.gamma.transpose() * w.process_noise_n.powi(2),
        r: DMatrix::identity(p, p) * w.sensor_noise_mps2.powi(2),
    })
}

/// An LQG design.
#[derive(Clone, Debug)]
pub struct Lqg {
    /// The weights it was designed with.
    pub weights: LqgWeights,
    /// The regulator's DARE solution (gain `[K_x, K_ξ]`).
    pub regulator: DareSolution,
    /// The estimator's DARE solution (its gain is `L'`).
    pub estimator: DareSolution,
    /// `K_x` (N per plant state unit).
    pub state_gain: DMatrix<f64>,
    /// `K_ξ` (N per m/s).
    pub resonator_gain: DMatrix<f64>,
    /// `L` (plant state units per m/s²).
    pub estimator_gain: DMatrix<f64>,
    /// The sampled law (input: measured `[a_x, a_z]`, output: command offsets, N).
    pub controller: DiscreteLti,
}

/// Design the LQG with internal model on `design` (see the module docs).
pub fn design_lqg(design: &DesignModel, weights: &LqgWeights) -> Result<Lqg, PtsError> {
    let reg = regulator_problem(design, weights)?;
    let est = estimator_problem(design, weights)?;
    let regulator = solve_dare(&reg.a, &reg.b, &reg.q, &reg.r)?;
    let estimator = solve_dare(&est.a, &est.b, &est.q, &est.r)?;
    let n = design.phi.nrows();
    let p = design.c.nrows();
    let m = design.gamma.ncols();
    let kx = regulator.gain.view((0, 0), (m, n)).into_owned();
    let kxi = regulator.gain.view((0, n), (m, 2 * p)).into_owned();
    let l = estimator.gain.transpose();
    let (ar, br) = resonators(weights.excitation_hz, design.period_s, p);
    let nc = n + 2 * p;
    let mut a = DMatrix::zeros(nc, nc);
    a.view_mut((0, 0), (n, n))
        .copy_from(&(&design.phi - &design.gamma * &kx - &l * &design.c));
    a.view_mut((0, n), (n, 2 * p))
        .copy_from(&(-(&design.gamma * &kxi)));
    a.view_mut((n, n), (2 * p, 2 * p)).copy_from(&ar);
    let mut b = DMatrix::zeros(nc, p);
    b.view_mut((0, 0), (n, p)).copy_from(&l);
    b.view_mut((n, 0), (2 * p, p)).copy_from(&br);
    let mut c = DMatrix::zeros(m, nc);
    c.view_mut((0, 0), (m, n)).copy_from(&(-&kx));
    c.view_mut((0, n), (m, 2 * p)).copy_from(&(-&kxi));
    let d = DMatrix::zeros(m, p);
    // Anti-windup (module docs): the observer propagates the clamped command, the resonators
    // are pulled back by the clamp's excess; `K_ξ` (2 × 4) has full row rank, so `K_ξ K_ξ⁺ = I`.
    // The headroom governor leaks the resonators' share of a command that runs out of room.
    let mut e = DMatrix::zeros(nc, m);
    e.view_mut((0, 0), (n, m)).copy_from(&design.gamma);
    if let Ok(back) = kxi.clone().pseudo_inverse(1e-12) {
        e.view_mut((n, 0), (2 * p, m)).copy_from(&(-back));
    }
    let governed = c.columns(n, 2 * p).into_owned();
    let controller = DiscreteLti::new(a, b, c, d, design.period_s)
        .with_saturation_gain(e)
        .with_headroom(HeadroomGovernor::new(
            n..n + 2 * p,
            governed,
            excitation_period_samples(weights.excitation_hz, design.period_s),
            HeadroomSettings::default(),
        )?);
    Ok(Lqg {
        weights: *weights,
        regulator,
        estimator,
        state_gain: kx,
        resonator_gain: kxi,
        estimator_gain: l,
        controller,
    })
}
