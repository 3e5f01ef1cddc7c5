//! Time integrators over preallocated buffers: adaptive Dormand–Prince 5(4) with dense output
//! ([`DormandPrince`]), adaptive Dormand–Prince 8(5,3) with seventh-order dense output
//! ([`Dop853`]) for tight tolerances, adaptive Radau IIA of order 5 with dense output ([`Radau5`]) for stiff
//! couplings, fixed-step classical Runge–Kutta ([`Rk4`]) for real-time loops, and a fixed-step
//! L-stable implicit SDIRK method ([`Sdirk3`]).
//!
//! # Why not a crate
//! `differential-equations` (DoPri5, DOP853, Radau5) bounds its state type by `State<T>: Copy`
//! (see its `traits.rs`), so it takes `f64`, `SVector` and derived structs but no heap-backed
//! `DVector`; our models have run-time dimensions (the generic solver reads a spec at run time)
//! and one step must allocate nothing, including the closure and the reduced solve that the
//! crate's `ODE::diff` would call. `ode_solvers` pins nalgebra 0.34. The methods here are the
//! textbook ones (Hairer, Nørsett & Wanner, *Solving ODEs I*, II.4–II.6 for DOPRI5 and its
//! dense output; II.10 and `dop853.f` for DOP853; Alexander 1977 for SDIRK3) over buffers the integrator owns.
//!
//! # Observers
//! `integrate` calls `observer(t, x)` at the start and at every sample (adaptive) or step
//! (fixed-step); the sample state is projected by [`crate::OdeSystem::project`] first. The
//! observer returns `Err` to stop the run with that error.

mod auto;
mod dop853;
mod dopri5;
mod forward_differences;
mod radau5;
mod rk4;
mod sdirk;

pub use auto::{
    AUTO_DOP853_STABILITY, AUTO_DOP853_UP_TO_RTOL, IntegrationReport, IntegratorRun, Method,
    auto_explicit_method, integrate_sampled, integrate_sampled_with_steps,
};
pub(crate) use auto::{closed_loop_explicit_method, integrate_sampled_choosing};
pub use dop853::{Dop853, Dop853Options};
pub use dopri5::{DormandPrince, DormandPrinceOptions, Statistics};
pub use radau5::{Radau5, Radau5Options};
pub use rk4::Rk4;
pub use sdirk::{Sdirk3, SdirkOptions};

use crate::error::RuntimeError;
use crate::system::OdeSystem;

/// Called with `(t, x)` at output times; return `Err` to abort the integration.
pub trait Observer: FnMut(f64, &[f64]) -> Result<(), RuntimeError> {}
impl<F: FnMut(f64, &[f64]) -> Result<(), RuntimeError>> Observer for F {}

/// Called after every accepted step with the system, the step's end time `t_new` and the
/// step's dense output `state(t, out)` (the integrator's interpolant, valid on the step's
/// interval, not projected onto the constraints): for quantities that must see every step,
/// not only the output samples (extrema and integrals that may not depend on the sample
/// rate). Return `Err` to abort the integration.
///
/// After an automatic switch of integrator ([`integrate_sampled_with_steps`]) the second
/// integrator may restart before the last step the first one reported; a hook that
/// accumulates over time should ignore what lies before the time it has already reached.
pub type StepHook<'a, S> =
    dyn FnMut(&mut S, f64, &dyn Fn(f64, &mut [f64])) -> Result<(), RuntimeError> + 'a;

/// The hook that does nothing (for the plain sampled integrations).
pub(crate) fn no_step_hook<S: ?Sized>(
    _: &mut S,
    _: f64,
    _: &dyn Fn(f64, &mut [f64]),
) -> Result<(), RuntimeError> {
    Ok(())
}

/// An adaptive integrator with dense output, as the shared sampling loop
/// ([`integrate_on_grid`]) drives it.
pub(crate) trait Stepper {
    /// Time of the last accepted step (s).
    fn time(&self) -> f64;
    /// State at [`Stepper::time`].
    fn state(&self) -> &[f64];
    /// The last accepted step's interpolant at `t` (not projected).
    fn dense_output(&self, t: f64, out: &mut [f64]);
    /// Accepted steps since the start.
    fn accepted_steps(&self) -> usize;
    /// The step budget.
    fn max_steps(&self) -> usize;
    /// Take one accepted step, not beyond `t_limit`.
    fn advance<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t_limit: f64,
    ) -> Result<(), RuntimeError>;
    /// Whether to end the run after the current step (Dormand–Prince's stiffness test).
    fn should_stop(&self) -> bool {
        false
    }
}

/// Slack within which two times are the same instant (s): rounding of `t + h` sums.
fn same_time_slack(t: f64) -> f64 {
    1e-12 * t.abs().max(1.0)
}

/// The sampling loop both adaptive integrators share: from a started `integrator` at `t0`
/// (its state already projected), step to `t_end`, call `step_hook` after every accepted step
/// with that step's dense output, and `observer` at every grid time `origin + i·interval` in
/// `[t0, t_end]`, or in `(t0, t_end]` without `write_start` (a run that continues another
/// one, which wrote the samples up to `t0`), the dense output projected by
/// [`OdeSystem::project`]; `origin ≤ t0`.
/// `sample` is the integrator's scratch buffer of the state's length.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate_on_grid<I: Stepper, S: OdeSystem + ?Sized>(
    integrator: &mut I,
    system: &mut S,
    t0: f64,
    t_end: f64,
    origin: f64,
    interval: f64,
    write_start: bool,
    sample: &mut [f64],
    observer: &mut dyn Observer,
    step_hook: &mut StepHook<'_, S>,
) -> Result<(), RuntimeError> {
    let last = ((t_end - origin) / interval + 1e-9).floor() as usize;
    if write_start {
        observer(t0, integrator.state())?;
    }
    // The first grid time after t0 (beyond rounding).
    let mut next = ((t0 - origin) / interval).floor().max(0.0) as usize;
    while origin + next as f64 * interval <= t0 + same_time_slack(t0) {
        next += 1;
    }
    while integrator.time() < t_end {
        if integrator.accepted_steps() >= integrator.max_steps() {
            return Err(RuntimeError::TooManySteps {
                time: integrator.time(),
                steps: integrator.max_steps(),
            });
        }
        integrator.advance(system, t_end)?;
        let (t_new, this) = (integrator.time(), &*integrator);
        let dense = |t: f64, out: &mut [f64]| {
            if (t - t_new).abs() <= same_time_slack(t_new) {
                out.copy_from_slice(this.state());
            } else {
                this.dense_output(t, out);
            }
        };
        step_hook(system, t_new, &dense)?;
        while next <= last {
            let ts = origin + next as f64 * interval;
            if ts > t_new + same_time_slack(t_new) {
                break;
            }
            if (ts - t_new).abs() <= same_time_slack(t_new) {
                sample.copy_from_slice(integrator.state());
            } else {
                integrator.dense_output(ts, sample);
                system.project(ts, sample)?;
            }
            observer(ts, sample)?;
            next += 1;
        }
        if integrator.should_stop() {
            break;
        }
    }
    Ok(())
}

/// Number of equal fixed steps of about `h` covering `[t0, t_end]`, and their exact size.
pub(crate) fn fixed_steps(t0: f64, t_end: f64, h: f64) -> Result<(usize, f64), RuntimeError> {
    let span = t_end - t0;
    if !(h > 0.0) || !span.is_finite() || span < 0.0 || !h.is_finite() {
        return Err(RuntimeError::InvalidArgument {
            message: format!(
                "fixed-step integration needs t_end ≥ t0 and h > 0 (got t0 = {t0}, t_end = {t_end}, h = {h})"
            ),
        });
    }
    let steps = ((span / h) - 1e-9).ceil().max(0.0) as usize;
    if steps == 0 {
        return Ok((0, 0.0));
    }
    Ok((steps, span / steps as f64))
}

/// Check a state slice's length.
pub(crate) fn check_state(x: &[f64], n: usize) -> Result<(), RuntimeError> {
    if x.len() == n {
        Ok(())
    } else {
        Err(RuntimeError::InvalidArgument {
            message: format!("state has length {}, the system needs {n}", x.len()),
        })
    }
}
