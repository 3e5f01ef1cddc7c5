//! Re-partitioning during a run: switching the independent (minimal) coordinates of the
//! run-time-sized loop closure ([`Partitioning`]) when its dependent block `C_d = ∂c/∂y_d`
//! becomes ill-conditioned, as when a four-bar moves towards the position where its chosen
//! input link stops determining the others (a rocker at its extreme: crank and coupler in
//! line).
//!
//! # The design
//! The integrator's state is `x = [y, ẏ, extra]` in the *current* minimal coordinates, so a
//! new partition is a new state: [`integrate_repartitioned`] restarts the integration there.
//! 1. **Detect**, after every accepted step, through the integrators' step hook: the condition
//!    figure of `C_d` is the LU pivot ratio `min |u_kk| / max |u_kk|` of `C_d` at the last
//!    closure, scaled to be dimensionless (rows by the closing conditions' scales, columns by
//!    the coordinates': the model's length for lengths, 1 rad for angles;
//!    [`crate::closed_loop::figure_scales`], [`Partitioning::dependent_pivot_ratio`]; one
//!    `q × q` LU per step). Below
//!    [`RepartitionOptions::threshold`] (default [`REPARTITION_THRESHOLD`]) the closure is
//!    evaluated again at the step's end state and the figure confirmed there.
//! 2. **Choose** the new dependent coordinates as the pivot columns of a column-pivoted QR of
//!    the full `C` at that configuration, scaled the same way ([`crate::choose_partition_for`],
//!    as at the start). If the
//!    choice is the current partition (nothing better exists), the run continues and the
//!    threshold is halved for it, so the test does not fire on every step.
//! 3. **Map** the state: `y^b`, `ẏ^b` of the old closure at the step's end are exact (closed to
//!    the Newton tolerance and on `C ẏ^b + c_t = 0`), and the new minimal state is their
//!    entries at the new minimal indices; the excitation's extra states carry over.
//! 4. **Continue**: a fresh [`Partitioning`] with the new partition, warm-started at `y^b`,
//!    replaces the old one in the system ([`PartitionedSystem::replace_closure`]), and the
//!    integration starts again from that step's end with the same method and tolerances
//!    (its first step size chosen anew).
//!
//! Sampling is the driver's own: every accepted step's dense output is sampled on the one grid
//! `t0 + i·interval`, so the samples continue across a restart without a gap or a repeat; the
//! observer sees each sample with the system closed there, so it reads `y^b` and `ẏ^b` (which
//! do not depend on the partition) and the partition in use
//! ([`Partitioning::minimal_indices`]). The [`RepartitionedRun`] lists every re-partition:
//! time, old and new minimal coordinates, the figure before and after.
//!
//! The restart costs the integrator's start (one or two right-hand sides, the initial step
//! size; with [`Method::Auto`] its stiffness probe), once per re-partition. Scaled, the figure
//! and the choice are the same whatever the units and the mechanism's size (a slider-crank in
//! mm and in m agree to 1e-12, `tests/pivot_figure.rs`), so one threshold means the same for
//! every model.
//!
//! ```
//! # use mbs_runtime::{ConstantInputs, GenericModel, Method, Multibody, PartitionedSystem};
//! # use mbs_runtime::repartition::{RepartitionOptions, integrate_repartitioned};
//! # fn demo(model: &GenericModel, x: &mut [f64]) -> Result<(), mbs_runtime::RuntimeError> {
//! let mut system = PartitionedSystem::new(model, ConstantInputs(vec![]))?;
//! let run = integrate_repartitioned(
//!     Method::Auto, &mut system, 0.0, x, 2.0, 0.01, 1e-9, 1e-11,
//!     RepartitionOptions::default(),
//!     |system, t, _x| {
//!         let open_coordinates = system.closure().open_coordinates(); // y^b at t
//!         # let _ = (t, open_coordinates);
//!         Ok(())
//!     },
//! )?;
//! for event in &run.repartitions {
//!     // "t = 0.064612 s: minimal `t3` → `t1` (pivot figure of C_d 9.94e-3 → 9.74e-1)"
//!     println!("{event}");
//! }
//! # Ok(()) }
//! ```

use crate::closed_loop::{ClosureOptions, Partitioning, figure_scales, scaled_block_pivot_ratio};
use crate::error::RuntimeError;
use crate::excitation::Excitation;
use crate::integrate::{
    IntegrationReport, Method, closed_loop_explicit_method, integrate_sampled_choosing,
};
use crate::model::Multibody;
use crate::partition_choice::choose_partition_for;
use crate::system::{OdeSystem, PartitionedSystem};

/// The default [`RepartitionOptions::threshold`]: re-partition when the pivot figure of
/// `C_d` (its LU pivot ratio, dimensionless: [`crate::closed_loop::figure_scales`]) falls
/// below 1e-2. A Newton step or a solve with `C_d` then amplifies rounding and the
/// coordinates' sensitivities, in units of the model's length and radians, by about 100 more
/// than at a figure near 1, and the closure still converges well, so the switch happens while
/// the old partition is still usable; far enough from 1 that a well-chosen partition does not
/// fire it (measured at the reference configurations: 0.18 for pts2d, 0.75 for the
/// slider-crank, 1.0 for the distance pendulum, `tests/automatic_partition.rs`).
pub const REPARTITION_THRESHOLD: f64 = 1e-2;

/// Settings of [`integrate_repartitioned`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RepartitionOptions {
    /// Re-partition when `min |u_kk| / max |u_kk|` of the scaled `C_d` falls below this (default
    /// [`REPARTITION_THRESHOLD`]).
    pub threshold: f64,
    /// The Newton settings of the new closures (default [`ClosureOptions::default`]).
    pub closure: ClosureOptions,
    /// At most this many re-partitions in one run (default 1000): a mechanism that would
    /// switch back and forth without end is an error, not a hang.
    pub max_repartitions: usize,
}

impl Default for RepartitionOptions {
    fn default() -> Self {
        RepartitionOptions {
            threshold: REPARTITION_THRESHOLD,
            closure: ClosureOptions::default(),
            max_repartitions: 1000,
        }
    }
}

/// One re-partition of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Repartition {
    /// When (s): the end of the accepted step at which the figure fell below the threshold.
    pub time: f64,
    /// The minimal coordinates before, as indices into `y^b`.
    pub old_minimal: Vec<usize>,
    /// The minimal coordinates after, as indices into `y^b`.
    pub new_minimal: Vec<usize>,
    /// Their spec names before.
    pub old_names: Vec<String>,
    /// Their spec names after.
    pub new_names: Vec<String>,
    /// The pivot figure (scaled LU pivot ratio, [`Partitioning::dependent_pivot_ratio`]) of
    /// the old `C_d` there.
    pub pivot_ratio_before: f64,
    /// The pivot figure of the new `C_d` there.
    pub pivot_ratio_after: f64,
}

impl std::fmt::Display for Repartition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let quoted = |names: &[String]| {
            names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        write!(
            f,
            "t = {:.6} s: minimal {} → {} (pivot figure of C_d {:.2e} → {:.2e})",
            self.time,
            quoted(&self.old_names),
            quoted(&self.new_names),
            self.pivot_ratio_before,
            self.pivot_ratio_after
        )
    }
}

/// What [`integrate_repartitioned`] ran.
#[derive(Clone, Debug, PartialEq)]
pub struct RepartitionedRun {
    /// Every re-partition, in time order.
    pub repartitions: Vec<Repartition>,
    /// The integrators of the last stretch (from the last re-partition, or the start, to the
    /// end).
    pub last_integration: IntegrationReport,
    /// Every stretch before the last, in time order (empty without a re-partition): stretch
    /// `k` ends at `repartitions[k].time`.
    pub earlier_stretches: Vec<Stretch>,
    /// Accepted steps over the whole run, every stretch counted.
    pub accepted_steps: usize,
}

/// One stretch of a re-partitioned run integrated in one partition, up to a re-partition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stretch {
    /// The method asked for ([`Method::Auto`] may have switched to Radau5 inside it).
    pub method: Method,
    /// Start of the stretch (s).
    pub from: f64,
    /// End of the stretch (s), the time of the re-partition that ended it.
    pub to: f64,
    /// Accepted steps in it.
    pub accepted_steps: usize,
}

/// A re-partition found in the step hook, carried out after the integrator stopped.
struct Pending {
    time: f64,
    state: Vec<f64>,
    ratio: f64,
    minimal: Vec<usize>,
}

/// Integrate `system` from `(t0, x)` to `t_end` with `method` (tolerances `rtol`, `atol`),
/// re-partitioning its loop closure whenever the dependent block becomes ill-conditioned (see
/// the module docs). `observer(system, t, x)` is called at `t0 + i·sample_interval` up to
/// `t_end`, with the system closed at `(t, x)`: `system.closure()` holds `y^b`, `ẏ^b` and
/// the current partition, in whose minimal coordinates `x` is. On return `x` is the state at
/// `t_end` in the partition of `system.closure()`.
///
/// # Errors
/// Those of the integration, the closure and the observer; more than
/// [`RepartitionOptions::max_repartitions`] re-partitions; a configuration at which no
/// partition can close the loops (`C` of rank below `q`).
#[allow(clippy::too_many_arguments)]
pub fn integrate_repartitioned<'a, M, E, O>(
    method: Method,
    system: &mut PartitionedSystem<'a, M, E, Partitioning>,
    t0: f64,
    x: &mut [f64],
    t_end: f64,
    sample_interval: f64,
    rtol: f64,
    atol: f64,
    options: RepartitionOptions,
    mut observer: O,
) -> Result<RepartitionedRun, RuntimeError>
where
    M: Multibody + ?Sized,
    E: Excitation,
    O: FnMut(
        &mut PartitionedSystem<'a, M, E, Partitioning>,
        f64,
        &[f64],
    ) -> Result<(), RuntimeError>,
{
    if !(sample_interval > 0.0) || !(t_end >= t0) || !t_end.is_finite() || !t0.is_finite() {
        return Err(RuntimeError::InvalidArgument {
            message: format!(
                "need t0 ≤ t_end and sample_interval > 0 (got t0 = {t0}, t_end = {t_end}, \
                 interval = {sample_interval})"
            ),
        });
    }
    let model = system.model();
    let f = model.dimensions().minimal_coordinates;
    let n = x.len();
    let last = ((t_end - t0) / sample_interval + 1e-9).floor() as usize;
    let slack = |t: f64| 1e-12 * t.abs().max(1.0);
    system.close_state(t0, x)?;
    observer(system, t0, x)?;
    let mut next = 1_usize;
    let mut from = t0;
    let mut repartitions = Vec::new();
    let mut earlier_stretches = Vec::new();
    let mut accepted_steps = 0;
    let mut sample = vec![0.0; n];
    loop {
        let accepted_before = accepted_steps;
        let mut threshold = options.threshold;
        let mut pending: Option<Pending> = None;
        let mut hook = |sys: &mut PartitionedSystem<'a, M, E, Partitioning>,
                        t_new: f64,
                        dense: &dyn Fn(f64, &mut [f64])|
         -> Result<(), RuntimeError> {
            accepted_steps += 1;
            // From the last closure, a stage of the step just accepted (free).
            let figure = sys.closure().dependent_pivot_ratio();
            while next <= last {
                let ts = t0 + next as f64 * sample_interval;
                if ts > t_new + slack(t_new) {
                    break;
                }
                dense(ts, &mut sample);
                sys.project(ts, &mut sample)?;
                sys.close_state(ts, &sample)?;
                observer(sys, ts, &sample)?;
                next += 1;
            }
            if !(figure < threshold) || t_new >= t_end - slack(t_end) {
                return Ok(());
            }
            // Confirm at the step's end, and choose from the full C there.
            let mut state = vec![0.0; n];
            dense(t_new, &mut state);
            sys.close_state(t_new, &state)?;
            let ratio = sys.closure().dependent_pivot_ratio();
            if !(ratio < threshold) {
                return Ok(());
            }
            let dims = sys.model().dimensions();
            let mut cj = nalgebra::DMatrix::zeros(dims.constraints, dims.open_coordinates);
            // At the inputs of that closure (read by closures that inputs drive).
            sys.model().closing_jacobian_with_inputs(
                sys.closure().open_coordinates(),
                sys.inputs(),
                t_new,
                &mut cj,
            )?;
            let choice = choose_partition_for(sys.model(), &cj).map_err(|e| match e {
                RuntimeError::SingularClosingJacobian {
                    constraint,
                    at,
                    pivot,
                    partition,
                    ..
                } => RuntimeError::SingularClosingJacobian {
                    time: t_new,
                    constraint,
                    at,
                    pivot,
                    residual: 0.0,
                    partition,
                },
                other => other,
            })?;
            if choice.minimal == sys.closure().minimal_indices() {
                // Nothing better: keep going, and ask again only once it is twice as bad.
                threshold = 0.5 * ratio;
                return Ok(());
            }
            pending = Some(Pending {
                time: t_new,
                state,
                ratio,
                minimal: choice.minimal,
            });
            Err(RuntimeError::InvalidArgument {
                message: format!("re-partition at t = {t_new} s (stops the integrator)"),
            })
        };
        // Under `auto`, Dormand–Prince 5(4) (`closed_loop_explicit_method`).
        let outcome = integrate_sampled_choosing(
            method,
            closed_loop_explicit_method,
            system,
            from,
            x,
            t_end,
            sample_interval,
            rtol,
            atol,
            |_: f64, _: &[f64]| Ok(()),
            &mut hook,
        );
        let Some(p) = pending else {
            return Ok(RepartitionedRun {
                repartitions,
                last_integration: outcome?,
                earlier_stretches,
                accepted_steps,
            });
        };
        // The integrator was stopped at the re-partition (the hook's error), so it returned no
        // report: the stretch is what the hook saw.
        earlier_stretches.push(Stretch {
            method,
            from,
            to: p.time,
            accepted_steps: accepted_steps - accepted_before,
        });
        if repartitions.len() >= options.max_repartitions {
            return Err(RuntimeError::InvalidArgument {
                message: format!(
                    "more than {} re-partitions by t = {} s: the mechanism keeps degenerating; \
                     use the multiplier formulation",
                    options.max_repartitions, p.time
                ),
            });
        }
        // The hook closed the old partition at (p.time, p.state): y^b, ẏ^b are exact there.
        let yb = system.closure().open_coordinates().to_vec();
        let ydb = system.closure().open_velocities().to_vec();
        let mut closure = Partitioning::with_minimal(model, &p.minimal, options.closure)?;
        closure.set_warm_start(&yb)?;
        for (k, &i) in closure.minimal_indices().iter().enumerate() {
            x[k] = yb[i];
            x[f + k] = ydb[i];
        }
        x[2 * f..].copy_from_slice(&p.state[2 * f..]);
        closure.close_positions_with_inputs(model, p.time, system.inputs(), &x[..f])?;
        closure.close_velocities(&x[f..2 * f])?;
        let ratio_after = closure.dependent_pivot_ratio();
        let new_minimal = closure.minimal_indices().to_vec();
        let old = system.replace_closure(closure)?;
        let names = |indices: &[usize]| -> Vec<String> {
            indices
                .iter()
                .map(|&i| model.coordinate_name(i).to_owned())
                .collect()
        };
        repartitions.push(Repartition {
            time: p.time,
            old_names: names(old.minimal_indices()),
            new_names: names(&new_minimal),
            old_minimal: old.minimal_indices().to_vec(),
            new_minimal,
            pivot_ratio_before: p.ratio,
            pivot_ratio_after: ratio_after,
        });
        from = p.time;
    }
}

/// The pivot figure of the dependent block of `model`'s closing Jacobian `cj` (`q × f^b`) for
/// the dependent columns `dependent`: the scaled LU pivot ratio
/// ([`crate::closed_loop::figure_scales`]) [`integrate_repartitioned`] watches, for a
/// partition not in use.
pub fn dependent_pivot_ratio<M: Multibody + ?Sized>(
    model: &M,
    cj: &nalgebra::DMatrix<f64>,
    dependent: &[usize],
) -> f64 {
    let (rows, columns) = figure_scales(model);
    let block_columns: Vec<f64> = dependent.iter().map(|&d| columns[d]).collect();
    scaled_block_pivot_ratio(&rows, &block_columns, |r, k| cj[(r, dependent[k])])
}
