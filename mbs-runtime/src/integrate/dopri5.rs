//! Dormand–Prince 5(4) with step-size control and Hairer's fourth-order dense output.
//!
//! Coefficients and the dense-output polynomial follow Hairer, Nørsett & Wanner, *Solving
//! Ordinary Differential Equations I*, Table II.5.2 and Section II.6 (code DOPRI5).

use super::{Observer, check_state};
use crate::error::RuntimeError;
use crate::system::OdeSystem;

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Settings of [`DormandPrince`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DormandPrinceOptions {
    /// Relative tolerance per component. Default `1e-8`.
    pub relative_tolerance: f64,
    /// Absolute tolerance per component (state units). Default `1e-10`.
    pub absolute_tolerance: f64,
    /// First step (s); `None` picks one (Hairer's starting-step heuristic).
    pub initial_step: Option<f64>,
    /// Largest step (s). Default: unlimited.
    pub max_step: f64,
    /// Step budget per `integrate` call. Default 1 000 000.
    pub max_steps: usize,
    /// Stop [`DormandPrince::integrate`] early (with `Ok`, at the end of the step) when
    /// Hairer's stiffness test fires: `h |λ| > 3.25` (the estimate `‖k₇ − k₆‖ / ‖y₁ − y₆‖`
    /// of the dominant eigenvalue, at the edge of the stability region along the negative axis)
    /// on 15 accepted steps with fewer than 6 non-stiff ones in a row between them (HNW I,
    /// IV.2 and the DOPRI5 code). [`DormandPrince::stiffness_detected`] then tells when.
    /// Default `false`.
    pub stop_when_stiff: bool,
    /// An estimate of the spectral radius `ρ` of `∂f/∂x` (1/s), 0 if unknown (the default).
    /// With it the stiffness test also counts a step as stiff when `h ρ > 1`: twice what
    /// resolving a mode that fast takes (`h ρ ≲ 0.5`), so no accuracy-limited step can be there
    /// and the step is held by stability. The boundary itself is ≈ 3.3 along the negative real
    /// axis but lower for a lightly damped mode: the PTS with `k_A = 1e12` N/m ran 11 022
    /// accepted and 4 258 rejected steps in 0.05 s at `h ρ ≈ 1.3` with a threshold of 2.
    /// Hairer's estimate alone misses a stiff mode that rejections keep just inside the
    /// boundary on the accepted steps.
    pub spectral_radius: f64,
}

impl Default for DormandPrinceOptions {
    fn default() -> Self {
        DormandPrinceOptions {
            relative_tolerance: 1e-8,
            absolute_tolerance: 1e-10,
            initial_step: None,
            max_step: f64::INFINITY,
            max_steps: 1_000_000,
            stop_when_stiff: false,
            spectral_radius: 0.0,
        }
    }
}

impl DormandPrinceOptions {
    /// Options with both tolerances set.
    pub fn with_tolerances(relative: f64, absolute: f64) -> Self {
        DormandPrinceOptions {
            relative_tolerance: relative,
            absolute_tolerance: absolute,
            ..Self::default()
        }
    }
}

/// Work counters of an adaptive integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Statistics {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations (including those of finite-difference Jacobians).
    pub evaluations: usize,
    /// Jacobians formed (implicit integrators; 0 for the explicit ones).
    pub jacobians: usize,
    /// LU factorizations of the iteration matrices (implicit integrators).
    pub factorizations: usize,
}

/// Adaptive Dormand–Prince 5(4) integrator with dense output; all buffers owned, so
/// [`DormandPrince::step`] allocates nothing.
#[derive(Clone, Debug)]
pub struct DormandPrince {
    options: DormandPrinceOptions,
    t: f64,
    h: f64,
    y: Vec<f64>,
    k: [Vec<f64>; 7],
    y_new: Vec<f64>,
    stage: Vec<f64>,
    sample: Vec<f64>,
    dense: [Vec<f64>; 5],
    t_old: f64,
    h_old: f64,
    last_rejected: bool,
    /// Why the last trial step failed, if it did (reported if the step then shrinks to nothing).
    trial_failure: Option<RuntimeError>,
    /// Stiffness test: steps that looked stiff, non-stiff ones in a row, time it fired.
    stiff_steps: usize,
    nonstiff_steps: usize,
    stiff_at: Option<f64>,
    /// The last `h |λ|` estimate.
    stiffness_ratio: f64,
    /// The state component with the largest weighted error in the last trial step: the one
    /// that limits the step size (named if the step shrinks to nothing).
    worst_component: Option<usize>,
    stats: Statistics,
}

impl DormandPrince {
    /// Buffers for a state of length `n`.
    pub fn new(n: usize, options: DormandPrinceOptions) -> Self {
        let v = || vec![0.0; n];
        DormandPrince {
            options,
            t: 0.0,
            h: 0.0,
            y: v(),
            k: [v(), v(), v(), v(), v(), v(), v()],
            y_new: v(),
            stage: v(),
            sample: v(),
            dense: [v(), v(), v(), v(), v()],
            t_old: 0.0,
            h_old: 0.0,
            last_rejected: false,
            trial_failure: None,
            stiff_steps: 0,
            nonstiff_steps: 0,
            stiff_at: None,
            stiffness_ratio: 0.0,
            worst_component: None,
            stats: Statistics::default(),
        }
    }

    /// Current time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn state(&self) -> &[f64] {
        &self.y
    }

    /// Step size proposed for the next step (s).
    pub fn next_step(&self) -> f64 {
        self.h
    }

    /// When the stiffness test (see [`DormandPrinceOptions::stop_when_stiff`]) fired, with the
    /// `h |λ|` estimate then; `None` if it has not since the last start.
    pub fn stiffness_detected(&self) -> Option<(f64, f64)> {
        self.stiff_at.map(|t| (t, self.stiffness_ratio))
    }

    /// Work counters since the last [`DormandPrince::start`].
    pub fn statistics(&self) -> Statistics {
        self.stats
    }

    fn error_weight(&self, a: f64, b: f64) -> f64 {
        weight(&self.options, a, b)
    }

    /// Begin at `(t0, x0)`: project, evaluate the first slope, choose the first step.
    pub fn start<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        x0: &[f64],
    ) -> Result<(), RuntimeError> {
        let n = self.y.len();
        check_state(x0, n)?;
        let o = self.options;
        if !(o.relative_tolerance > 0.0) || !(o.absolute_tolerance >= 0.0) || !(o.max_step > 0.0) {
            return Err(RuntimeError::InvalidArgument {
                message: "Dormand–Prince needs relative_tolerance > 0, absolute_tolerance ≥ 0 and max_step > 0".into(),
            });
        }
        self.t = t0;
        self.y.copy_from_slice(x0);
        system.project(t0, &mut self.y)?;
        self.stats = Statistics::default();
        self.stiff_steps = 0;
        self.nonstiff_steps = 0;
        self.stiff_at = None;
        system.derivative(t0, &self.y, &mut self.k[0])?;
        // The warm start of the system's iterations (a loop closure) at the accepted start:
        // every rejected trial returns to the last accepted state's (see `step`).
        system.checkpoint();
        self.stats.evaluations += 1;
        self.last_rejected = false;
        self.h = match o.initial_step {
            Some(h) if h > 0.0 => h.min(o.max_step),
            _ => self.initial_step(system)?,
        };
        self.t_old = t0;
        self.h_old = 0.0;
        Ok(())
    }

    /// Hairer's starting-step heuristic (HNW I, II.4): [`first_step_probe`], one evaluation,
    /// [`first_step`].
    fn initial_step<S: OdeSystem + ?Sized>(&mut self, system: &mut S) -> Result<f64, RuntimeError> {
        let (h0, d1) = first_step_probe(&self.options, &self.y, &self.k[0]);
        for i in 0..self.y.len() {
            self.stage[i] = self.y[i] + h0 * self.k[0][i];
        }
        system.derivative(self.t + h0, &self.stage, &mut self.k[1])?;
        self.stats.evaluations += 1;
        Ok(first_step(
            &self.options,
            &self.y,
            &self.k[0],
            &self.k[1],
            h0,
            d1,
            5,
        ))
    }

    fn stage<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        h: f64,
        coefficients: &[(usize, f64)],
        into: usize,
    ) -> Result<(), RuntimeError> {
        for i in 0..self.y.len() {
            let mut s = 0.0;
            for &(j, a) in coefficients {
                s += a * self.k[j][i];
            }
            self.stage[i] = self.y[i] + h * s;
        }
        system.derivative(t, &self.stage, &mut self.k[into])?;
        self.stats.evaluations += 1;
        Ok(())
    }

    /// The stages of one trial step of size `h` from `(t, y)`: `k[1..=5]`, the candidate
    /// `y_new` and `k[6] = f(t + h, y_new)`.
    fn trial<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        h: f64,
    ) -> Result<(), RuntimeError> {
        let n = self.y.len();
        self.stage(system, t + C2 * h, h, &[(0, A21)], 1)?;
        self.stage(system, t + C3 * h, h, &[(0, A31), (1, A32)], 2)?;
        self.stage(system, t + C4 * h, h, &[(0, A41), (1, A42), (2, A43)], 3)?;
        self.stage(
            system,
            t + C5 * h,
            h,
            &[(0, A51), (1, A52), (2, A53), (3, A54)],
            4,
        )?;
        self.stage(
            system,
            t + h,
            h,
            &[(0, A61), (1, A62), (2, A63), (3, A64), (4, A65)],
            5,
        )?;
        for i in 0..n {
            let k = &self.k;
            self.y_new[i] = self.y[i]
                + h * (A71 * k[0][i]
                    + A73 * k[2][i]
                    + A74 * k[3][i]
                    + A75 * k[4][i]
                    + A76 * k[5][i]);
        }
        system.derivative(t + h, &self.y_new, &mut self.k[6])
    }

    /// Take one accepted step, not beyond `t_limit` (rejected trials are retried with smaller
    /// steps). Returns the new time.
    pub fn step<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t_limit: f64,
    ) -> Result<f64, RuntimeError> {
        let n = self.y.len();
        loop {
            let remaining = t_limit - self.t;
            let h = self.h.min(remaining);
            let h_min = 1e-14 * self.t.abs().max(1.0);
            if !(h > h_min) {
                let worst = self.worst_component;
                return Err(self.trial_failure.take().unwrap_or_else(|| match worst {
                    Some(i) => RuntimeError::StepSizeCollapsed {
                        time: self.t,
                        step: h,
                        component: system.state_name(i),
                    },
                    None => RuntimeError::StepSizeTooSmall {
                        time: self.t,
                        step: h,
                    },
                }));
            }
            let t = self.t;
            match self.trial(system, t, h) {
                Ok(()) => {}
                // A trial state of a too-large step can leave the region where the loops can
                // be closed (or where the model is finite): reject the step and retry with a
                // quarter of it, like an error-control rejection. If the step shrinks to
                // nothing, that failure (not a bare "step too small") is what is reported.
                Err(e) if recoverable_in_a_trial(&e) => {
                    system.restore_checkpoint();
                    self.stats.rejected += 1;
                    self.last_rejected = true;
                    self.h = 0.25 * h;
                    self.trial_failure = Some(e);
                    continue;
                }
                Err(e) => return Err(e),
            }
            self.stats.evaluations += 1;
            let mut err = 0.0;
            let (mut worst, mut worst_err) = (0, -1.0);
            for i in 0..n {
                let k = &self.k;
                let e = h
                    * (E1 * k[0][i]
                        + E3 * k[2][i]
                        + E4 * k[3][i]
                        + E5 * k[4][i]
                        + E6 * k[5][i]
                        + E7 * k[6][i]);
                let sk = self.error_weight(self.y[i], self.y_new[i]);
                let weighted = (e / sk).powi(2);
                // `!(≤)` so that a NaN error names its component.
                if !(weighted <= worst_err) {
                    (worst, worst_err) = (i, weighted);
                }
                err += weighted;
            }
            // The component that limits the step size, named if the step collapses.
            self.worst_component = Some(worst);
            let err = (err / n.max(1) as f64).sqrt();
            if err <= 1.0 {
                for i in 0..n {
                    let k = &self.k;
                    let diff = self.y_new[i] - self.y[i];
                    let bspl = h * k[0][i] - diff;
                    self.dense[0][i] = self.y[i];
                    self.dense[1][i] = diff;
                    self.dense[2][i] = bspl;
                    self.dense[3][i] = diff - h * k[6][i] - bspl;
                    self.dense[4][i] = h
                        * (D1 * k[0][i]
                            + D3 * k[2][i]
                            + D4 * k[3][i]
                            + D5 * k[4][i]
                            + D6 * k[5][i]
                            + D7 * k[6][i]);
                }
                self.stiffness_test(h, t + h, true);
                self.t_old = t;
                self.h_old = h;
                self.t = if h == remaining { t_limit } else { t + h };
                std::mem::swap(&mut self.y, &mut self.y_new);
                if system.project(self.t, &mut self.y)? {
                    system.derivative(self.t, &self.y, &mut self.k[0])?;
                    self.stats.evaluations += 1;
                } else {
                    self.k.swap(0, 6);
                }
                // The last evaluation was at the accepted state: its warm start is the one to
                // return to after a rejection. Without this, a rejected trial of a too-large
                // step leaves a loop closure's dependent coordinates at a far trial state, from
                // which the retry can close the loops on the mirrored assembly branch.
                system.checkpoint();
                self.stats.accepted += 1;
                self.trial_failure = None;
                let mut fac = if err == 0.0 {
                    10.0
                } else {
                    (0.9 * err.powf(-0.2)).clamp(0.2, 10.0)
                };
                if self.last_rejected {
                    fac = fac.min(1.0);
                }
                self.last_rejected = false;
                self.h = (h * fac).min(self.options.max_step);
                return Ok(self.t);
            }
            system.restore_checkpoint();
            self.stats.rejected += 1;
            self.last_rejected = true;
            if self.options.stop_when_stiff {
                // A trial rejected beyond the stability boundary is evidence of stiffness too
                // (the accepted steps of a stability-limited run sit just inside it).
                self.stiffness_test(h, t + h, false);
            }
            self.h = h * (0.9 * err.powf(-0.2)).clamp(0.2, 1.0);
        }
    }

    /// Hairer's stiffness test on a trial step (before `y_new` becomes `y`; a rejected trial
    /// counts only as stiff evidence, never as non-stiff): `stage`
    /// still holds the sixth stage's state, `k[5]` its slope, `k[6]` the slope at `y_new`.
    fn stiffness_test(&mut self, h: f64, t_new: f64, accepted: bool) {
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..self.y.len() {
            num += (self.k[6][i] - self.k[5][i]).powi(2);
            den += (self.y_new[i] - self.stage[i]).powi(2);
        }
        if !(den > 0.0) {
            return;
        }
        let hairer = h * (num / den).sqrt();
        let bound = h * self.options.spectral_radius;
        self.stiffness_ratio = hairer.max(bound);
        if hairer > 3.25 || bound > 1.0 {
            self.nonstiff_steps = 0;
            self.stiff_steps += 1;
            if self.stiff_steps >= 15 && self.stiff_at.is_none() {
                self.stiff_at = Some(t_new);
            }
        } else if accepted {
            self.nonstiff_steps += 1;
            if self.nonstiff_steps == 6 {
                self.stiff_steps = 0;
            }
        }
    }

    /// The dense-output state at `t` within the last accepted step (`t_old ≤ t ≤ t_new`).
    pub fn dense_output(&self, t: f64, out: &mut [f64]) {
        if self.h_old == 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let theta = (t - self.t_old) / self.h_old;
        let theta1 = 1.0 - theta;
        let d = &self.dense;
        for (i, o) in out.iter_mut().enumerate() {
            *o = d[0][i]
                + theta * (d[1][i] + theta1 * (d[2][i] + theta * (d[3][i] + theta1 * d[4][i])));
        }
    }

    /// Integrate from `t0` to `t_end`, calling `observer` at `t0 + i·sample_interval` (dense
    /// output, projected) for every such time up to `t_end`. `x` starts at `t0` and ends at
    /// `t_end` (or, with [`DormandPrinceOptions::stop_when_stiff`], where the stiffness test
    /// fired: [`DormandPrince::time`], every sample up to it written).
    pub fn integrate<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        x: &mut [f64],
        t_end: f64,
        sample_interval: f64,
        observer: impl Observer,
    ) -> Result<Statistics, RuntimeError> {
        let mut hook = super::no_step_hook::<S>;
        self.integrate_with_steps(system, t0, x, t_end, sample_interval, observer, &mut hook)
    }

    /// [`DormandPrince::integrate`], also calling `step_hook` after every accepted step with
    /// the step's dense output (see [`super::StepHook`]).
    #[allow(clippy::too_many_arguments)]
    pub fn integrate_with_steps<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        x: &mut [f64],
        t_end: f64,
        sample_interval: f64,
        mut observer: impl Observer,
        step_hook: &mut super::StepHook<'_, S>,
    ) -> Result<Statistics, RuntimeError> {
        if !(sample_interval > 0.0) || !(t_end >= t0) || !t_end.is_finite() {
            return Err(RuntimeError::InvalidArgument {
                message: format!(
                    "need t_end ≥ t0 and sample_interval > 0 (got t0 = {t0}, t_end = {t_end}, interval = {sample_interval})"
                ),
            });
        }
        self.start(system, t0, x)?;
        let mut sample = std::mem::take(&mut self.sample);
        let result = super::integrate_on_grid(
            self,
            system,
            t0,
            t_end,
            t0,
            sample_interval,
            true,
            &mut sample,
            &mut observer,
            step_hook,
        );
        self.sample = sample;
        result?;
        x.copy_from_slice(&self.y);
        Ok(self.stats)
    }
}

/// The error weight `atol + rtol · max(|a|, |b|)` of Dormand–Prince 5(4) and DOP853.
pub(super) fn weight(options: &DormandPrinceOptions, a: f64, b: f64) -> f64 {
    options.absolute_tolerance + options.relative_tolerance * a.abs().max(b.abs())
}

/// The first half of Hairer's starting-step heuristic (HNW I, II.4; `HINIT` of `dopri5.f` and
/// `dop853.f`), shared by both explicit pairs: from the state `y` and its slope `f0`, the probe
/// step `h0` (s) and the weighted norm `‖f0‖`. The caller evaluates the slope at
/// `y + h0 f0` (and, for a system with a warm start, decides where that leaves it).
pub(super) fn first_step_probe(
    options: &DormandPrinceOptions,
    y: &[f64],
    f0: &[f64],
) -> (f64, f64) {
    let n = y.len().max(1) as f64;
    let (mut d0, mut d1) = (0.0, 0.0);
    for (yi, fi) in y.iter().zip(f0) {
        let sk = weight(options, *yi, *yi);
        d0 += (yi / sk).powi(2);
        d1 += (fi / sk).powi(2);
    }
    let (d0, d1) = ((d0 / n).sqrt(), (d1 / n).sqrt());
    let h0 = if d0 < 1e-10 || d1 < 1e-10 {
        1e-6
    } else {
        0.01 * d0 / d1
    }
    .min(options.max_step);
    (h0, d1)
}

/// The second half of the heuristic: with the probe's slope `f1 = f(t + h0, y + h0 f0)`, the
/// first step (s) of a method of `order` (5 for Dormand–Prince 5(4), 8 for DOP853).
pub(super) fn first_step(
    options: &DormandPrinceOptions,
    y: &[f64],
    f0: &[f64],
    f1: &[f64],
    h0: f64,
    d1: f64,
    order: i32,
) -> f64 {
    let n = y.len().max(1) as f64;
    let mut d2 = 0.0;
    for ((yi, f0i), f1i) in y.iter().zip(f0).zip(f1) {
        let sk = weight(options, *yi, *yi);
        d2 += ((f1i - f0i) / sk).powi(2);
    }
    let d2 = (d2 / n).sqrt() / h0;
    let dm = d1.max(d2);
    let h1 = if dm <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / dm).powf(1.0 / f64::from(order))
    };
    (100.0 * h0).min(h1).min(options.max_step)
}

impl super::Stepper for DormandPrince {
    fn time(&self) -> f64 {
        self.t
    }

    fn state(&self) -> &[f64] {
        &self.y
    }

    fn dense_output(&self, t: f64, out: &mut [f64]) {
        DormandPrince::dense_output(self, t, out);
    }

    fn accepted_steps(&self) -> usize {
        self.stats.accepted
    }

    fn max_steps(&self) -> usize {
        self.options.max_steps
    }

    fn advance<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t_limit: f64,
    ) -> Result<(), RuntimeError> {
        self.step(system, t_limit).map(|_| ())
    }

    fn should_stop(&self) -> bool {
        self.options.stop_when_stiff && self.stiff_at.is_some()
    }
}

/// Errors of a trial stage that a smaller step can avoid: a loop that cannot be closed at the
/// trial state (or closed on another assembly branch), a singular closing Jacobian there, or a
/// non-finite value.
pub(crate) fn recoverable_in_a_trial(e: &RuntimeError) -> bool {
    matches!(
        e,
        RuntimeError::ClosureNotConverged { .. }
            | RuntimeError::ClosureBranchChanged { .. }
            | RuntimeError::SingularClosingJacobian { .. }
            | RuntimeError::NonFinite { .. }
    )
}
