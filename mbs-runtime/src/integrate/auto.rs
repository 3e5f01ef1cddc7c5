//! The integrator a user does not have to choose: explicit Dormand–Prince 5(4) while the step
//! size is limited by accuracy, Radau IIA 5 from the moment it is limited by stability.
//!
//! [`integrate_sampled`] runs the chosen [`Method`]; with [`Method::Auto`] it starts with
//! [`DormandPrince`] and its stiffness test on (Hairer's: `h |λ| > 3.25` on 15 accepted steps,
//! see [`DormandPrinceOptions::stop_when_stiff`]) and, when the test fires, continues from that
//! state and time with [`Radau5`] on the same sample grid. The switch is one way: a model that
//! is stiff once (a stiff coupling) stays stiff; switching back, as LSODA does, would pay off
//! only for transients that are stiff for a while, which the models here do not have.
//! The [`IntegrationReport`] says which integrator ran over which interval, why, and its work.

use super::{DormandPrince, DormandPrinceOptions, Observer, Radau5, Radau5Options, Statistics};
use crate::error::RuntimeError;
use crate::system::OdeSystem;

/// Which integrator to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Dormand–Prince until the stiffness test fires, then Radau IIA 5.
    Auto,
    /// Dormand–Prince 5(4) throughout.
    DormandPrince,
    /// Radau IIA 5 throughout.
    Radau5,
}

impl Method {
    /// The name used on command lines and in reports (`auto`, `dopri5`, `radau5`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::DormandPrince => "dopri5",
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
    mut observer: impl Observer,
) -> Result<IntegrationReport, RuntimeError> {
    let n = x.len();
    let radau = |system: &mut S, from: f64, x: &mut [f64], observer: &mut dyn Observer| {
        let mut radau = Radau5::new(n, Radau5Options::with_tolerances(rtol, atol));
        let statistics =
            radau.integrate_on_grid(system, from, x, t_end, t0, sample_interval, observer)?;
        Ok::<_, RuntimeError>(IntegratorRun {
            method: Method::Radau5,
            from,
            to: t_end,
            statistics,
        })
    };
    match method {
        Method::Radau5 => Ok(IntegrationReport {
            runs: vec![radau(system, t0, x, &mut observer)?],
            reason: "radau5 asked for".into(),
        }),
        Method::DormandPrince | Method::Auto => {
            let options = DormandPrinceOptions {
                stop_when_stiff: method == Method::Auto,
                ..DormandPrinceOptions::with_tolerances(rtol, atol)
            };
            let mut dopri = DormandPrince::new(n, options);
            let statistics =
                dopri.integrate(system, t0, x, t_end, sample_interval, &mut observer)?;
            let mut runs = vec![IntegratorRun {
                method: Method::DormandPrince,
                from: t0,
                to: dopri.time(),
                statistics,
            }];
            let reason = match dopri.stiffness_detected() {
                Some((t, ratio)) if method == Method::Auto && t < t_end => {
                    runs.push(radau(system, t, x, &mut observer)?);
                    format!(
                        "auto: dopri5's stiffness test fired at t = {t:.6} s (h·|λ| ≈ {ratio:.2} > \
                         3.25 on 15 steps: the step is limited by stability, not accuracy), \
                         radau5 from there"
                    )
                }
                _ if method == Method::Auto => {
                    "auto: dopri5 throughout (the stiffness test did not fire)".into()
                }
                _ => "dopri5 asked for".into(),
            };
            Ok(IntegrationReport { runs, reason })
        }
    }
}
