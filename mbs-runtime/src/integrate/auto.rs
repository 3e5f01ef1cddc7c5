//! The integrator a user does not have to choose: an explicit Dormand–Prince pair while the
//! step size is limited by accuracy, Radau IIA 5 from the moment it is limited by stability.
//!
//! [`integrate_sampled`] runs the chosen [`Method`]; with [`Method::Auto`] it estimates the
//! spectral radius `ρ` of the Jacobian at the start (the system's exact Jacobian if it has
//! one, else forward differences, `n + 1` right-hand sides; eigenvalues by Schur), picks the
//! explicit method ([`auto_explicit_method`]), runs it with its stiffness test on (Hairer's
//! `h |λ| > 3.25` for Dormand–Prince 5(4), `> 6.1` for DOP853, or `h ρ` beyond the method's
//! stability bound, on 15 accepted steps, see [`DormandPrinceOptions::stop_when_stiff`]) and,
//! when the test fires, continues from that state and time with [`Radau5`] on the same sample
//! grid. If the explicit method fails before the test fires (its step shrinking to nothing,
//! a loop it cannot close at a trial state), the run continues with Radau5 from the last
//! sample, and the report says why. The switch is one way: a model that is stiff once (a
//! stiff coupling) stays stiff; switching back, as LSODA does, would pay off only for
//! transients that are stiff for a while, which the models here do not have.
//! The [`IntegrationReport`] says which integrator ran over which interval, why, and its work.
//!
//! # The explicit method
//! DOP853 at `rtol ≤ 1e-8` ([`AUTO_DOP853_UP_TO_RTOL`]), Dormand–Prince 5(4) above. On the
//! chapter-5 scenario of pts2d (README, "Chapter 5 at the accuracy of the default") DOP853 at
//! rtol 1e-8 gives the comfort figures as accurately as Dormand–Prince 5(4) at 1e-10 (7.0e-10
//! against 5.8e-10 mg from a 1e-13 reference) with 79 553 right-hand sides against 178 350
//! and 5 278 steps against 29 667. At rtol 1e-7 the fifth-order pair is cheaper (46 364
//! right-hand sides against 55 655), and there DOP853's steps (~3 ms) also reach its
//! conservative spectral bound `h ρ > 2` (`ρ = 690 1/s`), so that its stiffness test fired on
//! pts2d's multiplier formulation at t = 0.079 s and handed a non-stiff run to Radau5; at
//! 1e-8 and below its steps stay under it.
//!
//! Auto runs Dormand–Prince 5(4) also where `ρ` times the sample interval exceeds DOP853's
//! stability bound ([`AUTO_DOP853_STABILITY`]): such a model is stiff on the scale the user
//! samples, and there DOP853's steps can stay accuracy-limited far below its stability bound
//! for long (the loop closure's rounding times a stiffness of 1e12 N/m is noise in the
//! forces), so that its stiffness test does not fire: pts2d with `k_A = 1e12` (`ρ = 3e5 1/s`,
//! 1 kHz samples) ran DOP853 into its step limit at t = 0.38 s with 24 % of the trials
//! rejected, while Dormand–Prince 5(4)'s test fires after 14 steps and Radau5 finishes the
//! 10 s in 0.35 s at rtol 1e-10 (`pts-model/tests/stiff_simulation.rs`).
//!
//! Closed loops that the run-time-sized closure may re-partition (`integrate_repartitioned`
//! and the scenario runner's partitioned runs of models with closing conditions, with or
//! without `repartition`) keep Dormand–Prince 5(4) under `auto` at every tolerance
//! (`closed_loop_explicit_method`): the switch is decided at accepted steps, and shorter steps
//! decide it nearer the threshold.

use nalgebra::DMatrix;

use super::forward_differences::ForwardDifferences;
use super::{
    Dop853, DormandPrince, DormandPrinceOptions, Observer, Radau5, Radau5Options, Statistics,
};
use crate::error::RuntimeError;
use crate::system::OdeSystem;

/// Which integrator to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// An explicit pair ([`auto_explicit_method`]: DOP853 at tight tolerances, else
    /// Dormand–Prince 5(4)) until its stiffness test fires, then Radau IIA 5.
    Auto,
    /// Dormand–Prince 5(4) throughout.
    DormandPrince,
    /// Dormand–Prince 8(5,3) (DOP853) throughout.
    Dop853,
    /// Radau IIA 5 throughout.
    Radau5,
}

impl Method {
    /// The name used on command lines and in reports (`auto`, `dopri5`, `dop853`, `radau5`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::DormandPrince => "dopri5",
            Method::Dop853 => "dop853",
            Method::Radau5 => "radau5",
        }
    }
}

/// One integrator's share of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct IntegratorRun {
    /// The integrator (never [`Method::Auto`]).
    pub method: Method,
    /// Interval it covered (s).
    pub from: f64,
    /// End of the interval (s).
    pub to: f64,
    /// Its steps and right-hand sides.
    pub statistics: Statistics,
}

/// What [`integrate_sampled`] ran.
#[derive(Clone, Debug, PartialEq)]
pub struct IntegrationReport {
    /// The integrators in the order they ran.
    pub runs: Vec<IntegratorRun>,
    /// Why: the choice asked for, or where and how the stiffness test fired.
    pub reason: String,
}

impl IntegrationReport {
    /// The work of all runs added up.
    pub fn total(&self) -> Statistics {
        let mut sum = Statistics::default();
        for run in &self.runs {
            let s = run.statistics;
            sum.accepted += s.accepted;
            sum.rejected += s.rejected;
            sum.evaluations += s.evaluations;
            sum.jacobians += s.jacobians;
            sum.factorizations += s.factorizations;
        }
        sum
    }
}

/// Integrate `system` from `(t0, x)` to `t_end` with `method` at tolerances `rtol`, `atol`
/// (state units), calling `observer` at `t0 + i·sample_interval` up to `t_end`; `x` ends at
/// `t_end`.
///
/// # Example
/// ```
/// # use mbs_runtime::{Method, OdeSystem, RuntimeError, integrate_sampled};
/// /// `ẋ = −1000 (x − cos t)`: stiff, the solution follows `cos t`.
/// struct Relaxation;
/// impl OdeSystem for Relaxation {
///     fn dimension(&self) -> usize { 1 }
///     fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
///         dx[0] = -1000.0 * (x[0] - t.cos());
///         Ok(())
///     }
/// }
/// let mut x = [1.0];
/// let report = integrate_sampled(
///     Method::Auto, &mut Relaxation, 0.0, &mut x, 10.0, 0.1, 1e-8, 1e-10, |_, _| Ok(()),
/// )?;
/// println!("{}", report.reason); // which integrators ran, and why
/// assert!((x[0] - 10.0_f64.cos()).abs() < 1e-2);
/// # Ok::<(), RuntimeError>(())
/// ```
#[allow(clippy::too_many_arguments)]
pub fn integrate_sampled<S: OdeSystem + ?Sized>(
    method: Method,
    system: &mut S,
    t0: f64,
    x: &mut [f64],
    t_end: f64,
    sample_interval: f64,
    rtol: f64,
    atol: f64,
    observer: impl Observer,
) -> Result<IntegrationReport, RuntimeError> {
    let mut hook = super::no_step_hook::<S>;
    integrate_sampled_with_steps(
        method,
        system,
        t0,
        x,
        t_end,
        sample_interval,
        rtol,
        atol,
        observer,
        &mut hook,
    )
}

/// [`integrate_sampled`], also calling `step_hook` after every accepted step of whichever
/// integrator runs, with that step's dense output (see [`super::StepHook`]; after a switch the
/// second integrator may restart before the first one's last reported step).
#[allow(clippy::too_many_arguments)]
pub fn integrate_sampled_with_steps<S: OdeSystem + ?Sized>(
    method: Method,
    system: &mut S,
    t0: f64,
    x: &mut [f64],
    t_end: f64,
    sample_interval: f64,
    rtol: f64,
    atol: f64,
    observer: impl Observer,
    step_hook: &mut super::StepHook<'_, S>,
) -> Result<IntegrationReport, RuntimeError> {
    integrate_sampled_choosing(
        method,
        auto_explicit_method,
        system,
        t0,
        x,
        t_end,
        sample_interval,
        rtol,
        atol,
        observer,
        step_hook,
    )
}

/// The explicit method of [`Method::Auto`] for closed loops in minimal coordinates that the
/// run-time-sized closure may re-partition (`crate::repartition`, the scenario runner):
/// Dormand–Prince 5(4) at every tolerance. The pivot figure is watched at accepted steps, and
/// DOP853's 3–4 times longer ones decide a switch later, nearer the singular block, where the
/// error of the stretch before it is amplified by up to 1 / pivot ratio: on the rocker
/// four-bar of `tests/specs/rocker_four_bar.toml` DOP853 left 5.5e-7, 2.3e-7, 4.0e-9 rad
/// against the multipliers at rtol 1e-10, 1e-11, 1e-12, Dormand–Prince 2.3e-7, 1.4e-8, 1.0e-8
/// (`mbs-runtime/tests/repartition.rs`).
pub(crate) fn closed_loop_explicit_method(_rtol: f64, _rho: f64, _interval: f64) -> Method {
    Method::DormandPrince
}

/// [`integrate_sampled_with_steps`] with [`Method::Auto`]'s explicit method chosen by
/// `auto_explicit(rtol, ρ, sample interval)` ([`auto_explicit_method`] or
/// [`closed_loop_explicit_method`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate_sampled_choosing<S: OdeSystem + ?Sized>(
    method: Method,
    auto_explicit: fn(f64, f64, f64) -> Method,
    system: &mut S,
    t0: f64,
    x: &mut [f64],
    t_end: f64,
    sample_interval: f64,
    rtol: f64,
    atol: f64,
    observer: impl Observer,
    step_hook: &mut super::StepHook<'_, S>,
) -> Result<IntegrationReport, RuntimeError> {
    run_sampled(
        method,
        auto_explicit,
        system,
        t0,
        x,
        t_end,
        sample_interval,
        rtol,
        atol,
        observer,
        step_hook,
    )
    .map_err(|e| system.explain_failure(e))
}

/// [`integrate_sampled_with_steps`] before the system explains a failure.
#[allow(clippy::too_many_arguments)]
fn run_sampled<S: OdeSystem + ?Sized>(
    method: Method,
    auto_explicit: fn(f64, f64, f64) -> Method,
    system: &mut S,
    t0: f64,
    x: &mut [f64],
    t_end: f64,
    sample_interval: f64,
    rtol: f64,
    atol: f64,
    mut observer: impl Observer,
    step_hook: &mut super::StepHook<'_, S>,
) -> Result<IntegrationReport, RuntimeError> {
    let n = x.len();
    let radau = |system: &mut S,
                 from: f64,
                 write_start: bool,
                 x: &mut [f64],
                 observer: &mut dyn Observer,
                 step_hook: &mut super::StepHook<'_, S>| {
        let mut radau = Radau5::new(n, Radau5Options::with_tolerances(rtol, atol));
        // From the start it writes the first sample; continuing a run it does not, even
        // when that run got no further than its start.
        let statistics = radau.continue_on_grid(
            system,
            from,
            x,
            t_end,
            t0,
            sample_interval,
            write_start,
            observer,
            step_hook,
        )?;
        Ok::<_, RuntimeError>(IntegratorRun {
            method: Method::Radau5,
            from,
            to: t_end,
            statistics,
        })
    };
    match method {
        Method::Radau5 => Ok(IntegrationReport {
            runs: vec![radau(system, t0, true, x, &mut observer, step_hook)?],
            reason: "radau5 asked for".into(),
        }),
        Method::DormandPrince | Method::Dop853 | Method::Auto => {
            let auto = method == Method::Auto;
            let (rho, probe) = if auto {
                spectral_radius(system, t0, x)?
            } else {
                (0.0, 0)
            };
            // Auto's explicit method: DOP853 at tight tolerances on a model that is not stiff
            // on the sample grid, else Dormand–Prince 5(4) (see the module docs).
            let explicit_method = if auto {
                auto_explicit(rtol, rho, sample_interval)
            } else {
                method
            };
            let options = DormandPrinceOptions {
                stop_when_stiff: auto,
                spectral_radius: rho,
                ..DormandPrinceOptions::with_tolerances(rtol, atol)
            };
            let mut dopri = Explicit::new(explicit_method, n, options);
            let name = explicit_method.name();
            // The last sample written, to continue from if Dormand–Prince fails.
            let mut last_sample = (t0, x.to_vec());
            // Whether the observer or the step hook stopped the run: their error is the
            // caller's (e.g. a re-partition, `crate::repartition`), not a failure of
            // Dormand–Prince for Radau5 to get past.
            let stopped_by_caller = std::cell::Cell::new(false);
            // After every accepted step the system's warm start (a loop closure's dependent
            // coordinates) is at the accepted state: remember it, so that a fallback does not
            // start from where rejected or failed trial states left it. DOP853 checkpoints
            // itself at the accepted state, before its dense-output stages (evaluated after
            // it, inside the step): a checkpoint after them would be at the last of those.
            // Whichever method runs, an error of the step hook is the caller's.
            let checkpoint_here = auto && explicit_method == Method::DormandPrince;
            let mut watched_hook = |system: &mut S, t: f64, dense: &dyn Fn(f64, &mut [f64])| {
                if checkpoint_here {
                    system.checkpoint();
                }
                step_hook(system, t, dense).inspect_err(|_| stopped_by_caller.set(true))
            };
            if auto {
                system.checkpoint();
            }
            let outcome = dopri.integrate_with_steps(
                system,
                t0,
                x,
                t_end,
                sample_interval,
                |t, state| {
                    last_sample.0 = t;
                    last_sample.1.copy_from_slice(state);
                    observer(t, state).inspect_err(|_| stopped_by_caller.set(true))
                },
                &mut watched_hook,
            );
            let mut statistics = dopri.statistics();
            statistics.evaluations += probe;
            statistics.jacobians += usize::from(auto);
            let mut runs = vec![IntegratorRun {
                method: dopri.method(),
                from: t0,
                to: dopri.time(),
                statistics,
            }];
            if let Err(e) = outcome {
                if !auto
                    || stopped_by_caller.get()
                    || dopri.statistics().accepted == 0 && !recoverable(&e)
                {
                    return Err(e);
                }
                // Continue from the last sample written: the steps after it may already carry
                // the instability that made Dormand–Prince fail.
                let failed_at = dopri.time();
                let t = last_sample.0;
                x.copy_from_slice(&last_sample.1);
                system.restore_checkpoint();
                runs[0].to = t;
                runs.push(radau(system, t, false, x, &mut observer, step_hook)?);
                return Ok(IntegrationReport {
                    runs,
                    reason: format!(
                        "auto: {name} failed after t = {failed_at:.6} s ({e}); radau5 from the \
                         last sample before, t = {t:.6} s (spectral radius at the start \
                         {rho:.3e} 1/s)"
                    ),
                });
            }
            let reason = match dopri.stiffness_detected() {
                Some((_, ratio)) if auto && dopri.time() < t_end => {
                    // Where the integration stopped (the end of the step after the test fired).
                    let t = dopri.time();
                    runs.push(radau(system, t, false, x, &mut observer, step_hook)?);
                    format!(
                        "auto: {name}'s stiffness test fired at t = {t:.6} s (h·|λ| ≈ {ratio:.2} \
                         on 15 steps, with |λ| up to the spectral radius {rho:.3e} 1/s: the step \
                         is limited by stability, not accuracy); radau5 from there"
                    )
                }
                _ if auto => format!(
                    "auto: {name} throughout (the stiffness test did not fire; spectral radius \
                     at the start {rho:.3e} 1/s)"
                ),
                _ => format!("{name} asked for"),
            };
            Ok(IntegrationReport { runs, reason })
        }
    }
}

/// Auto runs DOP853 as its explicit method at relative tolerances up to this one (and
/// Dormand–Prince 5(4) above it; see the module docs for the measurements behind it).
pub const AUTO_DOP853_UP_TO_RTOL: f64 = 1e-8;

/// DOP853's stability boundary on the negative real axis, `h |λ| ≈ 6.1` (Hairer's stiffness
/// threshold in `dop853.f`): auto runs DOP853 only where `ρ · sample interval` is within it,
/// i.e. where the explicit method could take steps as long as the samples.
pub const AUTO_DOP853_STABILITY: f64 = super::dop853::HAIRER_STIFF;

/// The explicit method [`Method::Auto`] starts with at relative tolerance `rtol`, for a model
/// whose Jacobian has spectral radius `rho` (1/s) at the start, sampled every
/// `sample_interval` (s): [`Method::Dop853`] when `rtol ≤` [`AUTO_DOP853_UP_TO_RTOL`] and
/// `rho · sample_interval ≤` [`AUTO_DOP853_STABILITY`], else [`Method::DormandPrince`], whose
/// stiffness test hands a stiff model over to Radau IIA 5 early.
///
/// ```
/// use mbs_runtime::{Method, auto_explicit_method};
/// // pts2d's chapter-5 run: ρ = 690 1/s sampled at 1 kHz, rtol 1e-8.
/// assert_eq!(auto_explicit_method(1e-8, 690.0, 1e-3), Method::Dop853);
/// // The same with practically rigid actuators (k_A = 1e12): ρ = 3e5 1/s.
/// assert_eq!(auto_explicit_method(1e-8, 3e5, 1e-3), Method::DormandPrince);
/// assert_eq!(auto_explicit_method(1e-7, 690.0, 1e-3), Method::DormandPrince);
/// ```
pub fn auto_explicit_method(rtol: f64, rho: f64, sample_interval: f64) -> Method {
    if rtol <= AUTO_DOP853_UP_TO_RTOL && rho * sample_interval <= AUTO_DOP853_STABILITY {
        Method::Dop853
    } else {
        Method::DormandPrince
    }
}

/// The explicit integrator of a run: Dormand–Prince 5(4) or 8(5,3), behind one interface.
// One value per run, on the stack: the size difference (1 kB against 0.7 kB) costs nothing.
#[allow(clippy::large_enum_variant)]
enum Explicit {
    Dopri5(DormandPrince),
    Dop853(Dop853),
}

impl Explicit {
    fn new(method: Method, n: usize, options: DormandPrinceOptions) -> Self {
        match method {
            Method::Dop853 => Explicit::Dop853(Dop853::new(n, options)),
            _ => Explicit::Dopri5(DormandPrince::new(n, options)),
        }
    }

    fn method(&self) -> Method {
        match self {
            Explicit::Dopri5(_) => Method::DormandPrince,
            Explicit::Dop853(_) => Method::Dop853,
        }
    }

    fn time(&self) -> f64 {
        match self {
            Explicit::Dopri5(d) => d.time(),
            Explicit::Dop853(d) => d.time(),
        }
    }

    fn statistics(&self) -> Statistics {
        match self {
            Explicit::Dopri5(d) => d.statistics(),
            Explicit::Dop853(d) => d.statistics(),
        }
    }

    fn stiffness_detected(&self) -> Option<(f64, f64)> {
        match self {
            Explicit::Dopri5(d) => d.stiffness_detected(),
            Explicit::Dop853(d) => d.stiffness_detected(),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn integrate_with_steps<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        x: &mut [f64],
        t_end: f64,
        sample_interval: f64,
        observer: impl Observer,
        step_hook: &mut super::StepHook<'_, S>,
    ) -> Result<Statistics, RuntimeError> {
        match self {
            Explicit::Dopri5(d) => {
                d.integrate_with_steps(system, t0, x, t_end, sample_interval, observer, step_hook)
            }
            Explicit::Dop853(d) => {
                d.integrate_with_steps(system, t0, x, t_end, sample_interval, observer, step_hook)
            }
        }
    }
}

/// Failures of Dormand–Prince that an L-stable implicit method can get past: the step
/// shrinking to nothing (with or without the component named: Dormand–Prince names it once
/// it has an error estimate), a loop not closable (or a model not finite) at a trial state.
fn recoverable(e: &RuntimeError) -> bool {
    matches!(
        e,
        RuntimeError::StepSizeTooSmall { .. } | RuntimeError::StepSizeCollapsed { .. }
    ) || super::dopri5::recoverable_in_a_trial(e)
}

/// `ρ(∂f/∂x)` at `(t, x)` (1/s) by forward differences (steps `√(ε max(1e-5, |x_j|))`) and
/// the eigenvalues of the real Schur form; the row-sum norm (an upper bound) if the Schur
/// iteration does not converge. Returns `ρ` and the right-hand sides spent.
fn spectral_radius<S: OdeSystem + ?Sized>(
    system: &mut S,
    t: f64,
    x: &[f64],
) -> Result<(f64, usize), RuntimeError> {
    let n = x.len();
    let mut jac = DMatrix::zeros(n, n);
    let spent = if system.jacobian(t, x, &mut jac)? {
        0
    } else {
        ForwardDifferences::new(n).jacobian(
            system,
            t,
            x,
            |x| (f64::EPSILON * x.abs().max(1e-5)).sqrt(),
            &mut jac,
        )?
    };
    if jac.iter().any(|v| !v.is_finite()) {
        return Ok((0.0, spent));
    }
    let row_sum = (0..n)
        .map(|i| jac.row(i).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let rho = nalgebra::linalg::Schur::try_new(jac, f64::EPSILON, 10_000)
        .map(|schur| {
            schur
                .complex_eigenvalues()
                .iter()
                .map(|l| l.norm())
                .fold(0.0, f64::max)
        })
        .unwrap_or(row_sum);
    Ok((rho, spent))
}
