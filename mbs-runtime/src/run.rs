//! Running a scenario (`mbs_spec::scenario::Scenario`) on any [`Multibody`] model: the start
//! (reference configuration or static equilibrium, coordinates overridden by name), the
//! inputs from the scenario's signals ([`SignalExcitation`]), either formulation, any of the
//! integrators, and the record of every output sample ([`Run`]): time, minimal coordinates and
//! velocities, inputs and outputs. This is the library code behind `mbs simulate`, usable on a
//! generated model as well as on the generic solver.
//!
//! # Re-partitioning
//! A partitioned run of a model with closed loops and an adaptive integrator (`auto`,
//! `dopri5`, `dop853`, `radau5`) goes through [`crate::integrate_repartitioned`] unless the
//! scenario says `repartition = false`: when the dependent block of the closing Jacobian
//! degenerates (a four-bar whose minimal rocker angle reaches its extreme), the minimal
//! coordinates are switched and the integration restarts there ([`Run::repartitions`] lists
//! every switch). The recorded columns keep their meaning across a switch: `coordinates` and
//! `velocities` are always the run's *starting* minimal coordinates (the spec's `minimal`
//! ones), read from the closed `y^b`, `ẏ^b`; only [`Sample::state`], the integrator's own
//! state, is in the partition in use. With nothing to re-partition the run is the one without
//! it, sample for sample (`mbs-cli/tests/repartition.rs` compares the files byte for byte).
//!
//! ```
//! # fn demo(model: &mut dyn mbs_runtime::Multibody, scenario: &mbs_spec::scenario::Scenario)
//! # -> Result<(), mbs_runtime::RuntimeError> {
//! use mbs_runtime::run::{apply_parameters, simulate_scenario};
//! apply_parameters(model, scenario)?;
//! let run = simulate_scenario(model, scenario, |_t| {})?;
//! println!("{} samples, last at {} s", run.times.len(), run.times.last().unwrap_or(&0.0));
//! # Ok(()) }
//! ```

use mbs_spec::scenario::{Formulation, Integrator, Scenario, Start};

use crate::closed_loop::Partitioning;
use crate::error::RuntimeError;
use crate::integrate::{
    IntegrationReport, Method, Rk4, Sdirk3, SdirkOptions, Statistics, auto_explicit_method,
    closed_loop_explicit_method, integrate_sampled_choosing,
};
use crate::loop_closure::LoopClosure;
use crate::model::Multibody;
use crate::multipliers::MultiplierSystem;
use crate::names::{minimal_index, reference_minimal};
use crate::repartition::{Repartition, RepartitionOptions, Stretch, integrate_repartitioned};
use crate::signals::SignalExcitation;
use crate::statics::{StaticsOptions, equilibrium};
use crate::system::{OdeSystem, PartitionedSystem};

/// Every output sample of a run, as row-major tables (one row per sample).
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Sample times (s): `i / rate` for `i = 0, 1, …` up to `t_end`.
    pub times: Vec<f64>,
    /// Minimal coordinates `y` (m, rad), `f` per sample.
    pub coordinates: Vec<f64>,
    /// Minimal velocities `ẏ` (m/s, rad/s), `f` per sample.
    pub velocities: Vec<f64>,
    /// Inputs `u`, one per model input per sample.
    pub inputs: Vec<f64>,
    /// Output components, one per model output component per sample.
    pub outputs: Vec<f64>,
    /// `f`, the minimal coordinates per sample.
    pub minimal: usize,
    /// Model inputs per sample.
    pub input_count: usize,
    /// Output components per sample.
    pub output_count: usize,
    /// Accepted and rejected steps, right-hand sides (the adaptive integrators only). After a
    /// re-partition, `accepted` counts every stretch, the other counts the last one only
    /// (the integrator stopped at a re-partition reports nothing).
    pub statistics: Option<Statistics>,
    /// Which adaptive integrators ran over which interval, and why (`None` for `rk4`,
    /// `sdirk3`); after a re-partition, over the stretch from the last one to the end.
    pub integration: Option<IntegrationReport>,
    /// Every switch of the minimal coordinates during the run, in time order (empty if none,
    /// or with `repartition = false`).
    pub repartitions: Vec<Repartition>,
    /// The stretches before the last re-partition (empty if none): stretch `k` ends at
    /// `repartitions[k].time`.
    pub stretches: Vec<Stretch>,
}

impl Run {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The time series `(t, value)` of output component `k`.
    pub fn output_series(&self, k: usize) -> Vec<(f64, f64)> {
        self.times
            .iter()
            .enumerate()
            .map(|(i, &t)| (t, self.outputs[i * self.output_count + k]))
            .collect()
    }

    /// Output component `k` at sample `i`.
    pub fn output(&self, i: usize, k: usize) -> f64 {
        self.outputs[i * self.output_count + k]
    }
}

/// Set the scenario's parameter overrides on `model`.
pub fn apply_parameters<M: Multibody + ?Sized>(
    model: &mut M,
    scenario: &Scenario,
) -> Result<(), RuntimeError> {
    for (name, value) in &scenario.parameters {
        model.set_parameter(name, *value)?;
    }
    Ok(())
}

/// The starting minimal coordinates and velocities of `scenario`: the reference
/// configuration or the static equilibrium under the inputs at t = 0 (filter states zero),
/// then the named overrides. Overrides of dependent coordinates or velocities are checked
/// against the loop closure (an error beyond [`crate::START_TOLERANCE`], never a silent move).
pub fn start_state<M: Multibody + ?Sized>(
    model: &M,
    scenario: &Scenario,
    excitation: &SignalExcitation,
) -> Result<(Vec<f64>, Vec<f64>), RuntimeError> {
    let mut y = reference_minimal(model)?;
    if scenario.start == Start::Equilibrium {
        let u = inputs_at_start(model, excitation);
        y = equilibrium(model, &u, &y, StaticsOptions::default())?.minimal;
    }
    let names = scenario
        .initial_coordinates
        .iter()
        .chain(&scenario.initial_velocities);
    let mut dependent_given = false;
    for (name, _) in names {
        dependent_given |= minimal_index(model, name).is_err();
    }
    if dependent_given {
        return consistent_scenario_start(model, scenario, &y, &inputs_at_start(model, excitation));
    }
    for (name, value) in &scenario.initial_coordinates {
        y[minimal_index(model, name)?] = *value;
    }
    let mut yd = vec![0.0; y.len()];
    for (name, value) in &scenario.initial_velocities {
        yd[minimal_index(model, name)?] = *value;
    }
    Ok((y, yd))
}

/// A scenario start that names dependent coordinates or velocities: the minimal ones (given,
/// or `start` from the reference or equilibrium) fix the state, and each given dependent value
/// must lie on the closure within [`crate::START_TOLERANCE`] (`crate::consistent_start`).
fn consistent_scenario_start<M: Multibody + ?Sized>(
    model: &M,
    scenario: &Scenario,
    start: &[f64],
    u: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), RuntimeError> {
    let n = model.dimensions().open_coordinates;
    let mut reference = vec![0.0; n];
    model.reference_coordinates(&mut reference)?;
    let (mut coordinates, mut velocities) = (vec![None; n], vec![None; n]);
    let minimal: Vec<usize> = (0..n).filter(|&i| model.is_minimal(i)).collect();
    for (&i, &value) in minimal.iter().zip(start) {
        coordinates[i] = Some(value);
    }
    for (name, value) in &scenario.initial_coordinates {
        coordinates[crate::names::coordinate_index(model, name)?] = Some(*value);
    }
    for (name, value) in &scenario.initial_velocities {
        velocities[crate::names::coordinate_index(model, name)?] = Some(*value);
    }
    let start = crate::consistent_start::consistent_start_with_inputs(
        model,
        &reference,
        &coordinates,
        &velocities,
        u,
        crate::consistent_start::START_TOLERANCE,
    )
    .map_err(|e| match e {
        RuntimeError::InvalidArgument { message } => RuntimeError::InvalidArgument {
            message: format!("scenario `{}`: {message}", scenario.name),
        },
        other => other,
    })?;
    Ok((start.minimal, start.minimal_velocities))
}

/// The scenario's inputs at t = 0 (filter states zero): where the equilibrium start is taken
/// and where closures driven by inputs are closed at the start.
fn inputs_at_start<M: Multibody + ?Sized>(model: &M, excitation: &SignalExcitation) -> Vec<f64> {
    let mut u = vec![0.0; model.dimensions().inputs];
    excitation.inputs_at(0.0, &vec![0.0; excitation_extra(excitation)], &mut u);
    u
}

fn excitation_extra(excitation: &SignalExcitation) -> usize {
    use crate::excitation::Excitation;
    excitation.extra_states()
}

/// Check the run settings the scenario format cannot: positive finite horizon and rate.
fn check(scenario: &Scenario) -> Result<(), RuntimeError> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    let bad = |message: String| Err(RuntimeError::InvalidArgument { message });
    if !positive(scenario.t_end) || !positive(scenario.rate_hz) {
        return bad(format!(
            "scenario `{}`: t_end ({} s) and rate ({} Hz) must be positive",
            scenario.name, scenario.t_end, scenario.rate_hz
        ));
    }
    if !positive(scenario.relative_tolerance) || !positive(scenario.absolute_tolerance) {
        return bad(format!(
            "scenario `{}`: rtol and atol must be positive",
            scenario.name
        ));
    }
    if scenario.t_end * scenario.rate_hz > mbs_spec::scenario::MAX_SAMPLES {
        return bad(format!(
            "scenario `{}`: {} s at {} Hz is more than 10^7 samples",
            scenario.name, scenario.t_end, scenario.rate_hz
        ));
    }
    Ok(())
}

/// A formulation's state seen as the recorded quantities.
trait Recorded: OdeSystem {
    /// Write the minimal coordinates and velocities, the inputs and the outputs at `(t, x)`.
    fn record(
        &mut self,
        t: f64,
        x: &[f64],
        y: &mut [f64],
        yd: &mut [f64],
        u: &mut [f64],
        out: &mut [f64],
    ) -> Result<(), RuntimeError>;
}

impl<M: Multibody + ?Sized, C: LoopClosure<M>> Recorded
    for PartitionedSystem<'_, M, SignalExcitation, C>
{
    fn record(
        &mut self,
        t: f64,
        x: &[f64],
        y: &mut [f64],
        yd: &mut [f64],
        u: &mut [f64],
        out: &mut [f64],
    ) -> Result<(), RuntimeError> {
        let f = y.len();
        self.outputs(t, x, out)?;
        y.copy_from_slice(&x[..f]);
        yd.copy_from_slice(&x[f..2 * f]);
        u.copy_from_slice(self.inputs());
        Ok(())
    }
}

impl<M: Multibody + ?Sized> Recorded for MultiplierSystem<'_, M, SignalExcitation> {
    fn record(
        &mut self,
        t: f64,
        x: &[f64],
        y: &mut [f64],
        yd: &mut [f64],
        u: &mut [f64],
        out: &mut [f64],
    ) -> Result<(), RuntimeError> {
        let model = self.model();
        let n = model.dimensions().open_coordinates;
        self.outputs(t, x, out)?;
        let minimal = (0..n).filter(|&i| model.is_minimal(i));
        for (k, i) in minimal.enumerate() {
            y[k] = x[i];
            yd[k] = x[n + i];
        }
        u.copy_from_slice(self.inputs());
        Ok(())
    }
}

/// One output sample, as an observer of [`observe_scenario`] sees it while the integration
/// runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<'a> {
    /// Time (s).
    pub t: f64,
    /// The integrator's state at `t` (the formulation's: minimal or open-loop coordinates and
    /// velocities, then the filters' states). After a re-partition its first `2 f` entries
    /// are the *new* minimal coordinates and velocities (see the module docs); `coordinates`
    /// and `velocities` keep their meaning.
    pub state: &'a [f64],
    /// The run's starting minimal coordinates `y` (m, rad): the spec's `minimal` ones, the
    /// same ones before and after any re-partition.
    pub coordinates: &'a [f64],
    /// Their velocities `ẏ` (m/s, rad/s).
    pub velocities: &'a [f64],
    /// Inputs `u` (N, N m).
    pub inputs: &'a [f64],
    /// Output components (m, m/s, m/s²), in the order of `Multibody::output_name`.
    pub outputs: &'a [f64],
}

/// What integrated a scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Integration {
    /// Which adaptive integrators ran over which interval, and why (`auto`, `dopri5`,
    /// `dop853`, `radau5`); `None` for the fixed-step ones (`rk4`, `sdirk3`).
    pub report: Option<IntegrationReport>,
    /// The work of the adaptive integrators added up (steps, right-hand sides, Jacobians);
    /// after a re-partition as [`Run::statistics`].
    pub statistics: Option<Statistics>,
    /// Every re-partition, in time order ([`Run::repartitions`]).
    pub repartitions: Vec<Repartition>,
    /// The stretches before the last re-partition ([`Run::stretches`]).
    pub stretches: Vec<Stretch>,
}

impl Integration {
    /// One line: the integrators that ran and why, or the fixed-step method.
    pub fn describe(&self, scenario: &Scenario) -> String {
        match &self.report {
            Some(report) => {
                let runs: Vec<String> = report
                    .runs
                    .iter()
                    .map(|r| {
                        format!(
                            "{} {}–{} s ({} steps)",
                            r.method.name(),
                            r.from,
                            r.to,
                            r.statistics.accepted
                        )
                    })
                    .collect();
                let earlier: Vec<String> = self
                    .stretches
                    .iter()
                    .zip(&self.repartitions)
                    .map(|(s, r)| {
                        format!(
                            "{} {}–{} s ({} steps), re-partitioned at {r}, then ",
                            s.method.name(),
                            s.from,
                            s.to,
                            s.accepted_steps
                        )
                    })
                    .collect();
                format!(
                    "{}{}; {}",
                    earlier.concat(),
                    runs.join(", then "),
                    report.reason
                )
            }
            None => format!(
                "{} with fixed steps of at most {} s",
                integrator_name(scenario.integrator),
                fixed_step(scenario)
            ),
        }
    }
}

/// The name of a scenario integrator as the scenario format spells it.
pub fn integrator_name(integrator: Integrator) -> &'static str {
    match integrator {
        Integrator::Auto => "auto",
        Integrator::DormandPrince => "dopri5",
        Integrator::Dop853 => "dop853",
        Integrator::Radau5 => "radau5",
        Integrator::Rk4 => "rk4",
        Integrator::Sdirk3 => "sdirk3",
    }
}

/// The state at the end of a scenario ([`simulate_scenario_to_end`]).
#[derive(Clone, Debug, PartialEq)]
pub struct FinalState {
    /// The end time (s), the scenario's `t_end`.
    pub t: f64,
    /// Minimal coordinates `y` (m, rad).
    pub coordinates: Vec<f64>,
    /// Minimal velocities `ẏ` (m/s, rad/s).
    pub velocities: Vec<f64>,
    /// Inputs `u` at `t`.
    pub inputs: Vec<f64>,
    /// Output components at `t`.
    pub outputs: Vec<f64>,
    /// What integrated it.
    pub integration: Integration,
}

/// Run `scenario` on `model` (parameters as they are set; see [`apply_parameters`]) and
/// record every output sample. `progress(t)` is called at every output sample while
/// integrating.
pub fn simulate_scenario<M: Multibody + ?Sized>(
    model: &M,
    scenario: &Scenario,
    mut progress: impl FnMut(f64),
) -> Result<Run, RuntimeError> {
    let dims = model.dimensions();
    let mut run = Run {
        times: Vec::new(),
        coordinates: Vec::new(),
        velocities: Vec::new(),
        inputs: Vec::new(),
        outputs: Vec::new(),
        minimal: dims.minimal_coordinates,
        input_count: dims.inputs,
        output_count: dims.outputs,
        statistics: None,
        integration: None,
        repartitions: Vec::new(),
        stretches: Vec::new(),
    };
    let integration = observe_scenario(model, scenario, |sample| {
        run.times.push(sample.t);
        run.coordinates.extend_from_slice(sample.coordinates);
        run.velocities.extend_from_slice(sample.velocities);
        run.inputs.extend_from_slice(sample.inputs);
        run.outputs.extend_from_slice(sample.outputs);
        progress(sample.t);
        Ok(())
    })?;
    run.statistics = integration.statistics;
    run.integration = integration.report;
    run.repartitions = integration.repartitions;
    run.stretches = integration.stretches;
    Ok(run)
}

/// Run `scenario` on `model` and hand every output sample (`i / rate` up to `t_end`), with
/// the inputs and outputs evaluated at it, to `observer` while the integration runs; nothing
/// is recorded, so a long run needs no memory for its samples. `observer` returns `Err` to stop
/// the run with that error.
///
/// # Example
/// ```
/// # fn demo(model: &dyn mbs_runtime::Multibody, scenario: &mbs_spec::scenario::Scenario)
/// # -> Result<(), mbs_runtime::RuntimeError> {
/// use mbs_runtime::{observe_scenario, output_index};
/// let k = output_index(model, "body_acceleration_z")?;
/// let mut peak = 0.0_f64; // m/s²
/// let integration = observe_scenario(model, scenario, |sample| {
///     peak = peak.max(sample.outputs[k].abs());
///     Ok(())
/// })?;
/// println!("peak {peak} m/s²; {}", integration.describe(scenario));
/// # Ok(()) }
/// ```
pub fn observe_scenario<M: Multibody + ?Sized>(
    model: &M,
    scenario: &Scenario,
    observer: impl FnMut(&Sample<'_>) -> Result<(), RuntimeError>,
) -> Result<Integration, RuntimeError> {
    check(scenario)?;
    drive(model, scenario, 1.0 / scenario.rate_hz, observer)
}

/// Run `scenario` on `model` to its end time without sampling on the way (the adaptive
/// integrators take the steps their tolerances allow, the scenario's `rate` is ignored except
/// for the default fixed step of `rk4`/`sdirk3`) and return the final state.
///
/// # Example
/// ```
/// # fn demo(model: &dyn mbs_runtime::Multibody, scenario: &mbs_spec::scenario::Scenario)
/// # -> Result<(), mbs_runtime::RuntimeError> {
/// use mbs_runtime::{minimal_index, simulate_scenario_to_end};
/// let end = simulate_scenario_to_end(model, scenario)?;
/// let z = minimal_index(model, "z_s")?;
/// println!("z_s({} s) = {} m", end.t, end.coordinates[z]);
/// # Ok(()) }
/// ```
pub fn simulate_scenario_to_end<M: Multibody + ?Sized>(
    model: &M,
    scenario: &Scenario,
) -> Result<FinalState, RuntimeError> {
    check(scenario)?;
    let mut last = None;
    let integration = drive(model, scenario, scenario.t_end, |sample| {
        last = Some(FinalState {
            t: sample.t,
            coordinates: sample.coordinates.to_vec(),
            velocities: sample.velocities.to_vec(),
            inputs: sample.inputs.to_vec(),
            outputs: sample.outputs.to_vec(),
            integration: Integration {
                report: None,
                statistics: None,
                repartitions: Vec::new(),
                stretches: Vec::new(),
            },
        });
        Ok(())
    })?;
    let mut last = last.ok_or_else(|| RuntimeError::InvalidArgument {
        message: format!("scenario `{}`: no final sample", scenario.name),
    })?;
    last.integration = integration;
    Ok(last)
}

/// The fixed step of `rk4` and `sdirk3` (s): the scenario's `step`, by default a tenth of
/// the sample interval, at most the sample interval.
fn fixed_step(scenario: &Scenario) -> f64 {
    let interval = 1.0 / scenario.rate_hz;
    scenario.step.unwrap_or(interval / 10.0).min(interval)
}

/// Start, build the formulation's system (and a second one that evaluates the recorded
/// quantities while the first one is driven), integrate with samples every `interval` (s).
fn drive<M: Multibody + ?Sized>(
    model: &M,
    scenario: &Scenario,
    interval: f64,
    observer: impl FnMut(&Sample<'_>) -> Result<(), RuntimeError>,
) -> Result<Integration, RuntimeError> {
    let excitation = SignalExcitation::new(model, &scenario.inputs)?;
    let (y0, yd0) = start_state(model, scenario, &excitation)?;
    match scenario.formulation {
        Formulation::Partitioned => {
            let mut recorder = PartitionedSystem::new(model, excitation.clone())?;
            let mut system = PartitionedSystem::new(model, excitation)?;
            let x0 = system.initial_state(&y0, &yd0)?;
            if let Some(method) = adaptive_method(scenario.integrator)
                && scenario.repartition
                && model.dimensions().constraints > 0
            {
                return integrate_repartitioning(
                    model,
                    method,
                    &mut system,
                    &mut recorder,
                    x0,
                    scenario,
                    interval,
                    observer,
                );
            }
            // Closed loops keep Dormand–Prince 5(4) under `auto` with the partition kept as
            // well, as the re-partitioning driver does: the same run either way when nothing
            // is re-partitioned.
            let auto_explicit = if model.dimensions().constraints > 0 {
                closed_loop_explicit_method
            } else {
                auto_explicit_method
            };
            integrate(
                model,
                &mut system,
                &mut recorder,
                x0,
                scenario,
                interval,
                auto_explicit,
                observer,
            )
        }
        Formulation::Multipliers => {
            let mut closure = Partitioning::new(model)?;
            let u0 = inputs_at_start(model, &excitation);
            closure.close_positions_with_inputs(model, 0.0, &u0, &y0)?;
            closure.close_velocities(&yd0)?;
            let (open, open_velocity) = (
                closure.open_coordinates().to_vec(),
                closure.open_velocities().to_vec(),
            );
            let mut recorder = MultiplierSystem::new(model, excitation.clone())?;
            let mut system = MultiplierSystem::new(model, excitation)?;
            let mut x0 = system.initial_state(&open, &open_velocity)?;
            system.project(0.0, &mut x0)?;
            integrate(
                model,
                &mut system,
                &mut recorder,
                x0,
                scenario,
                interval,
                auto_explicit_method,
                observer,
            )
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn integrate<M: Multibody + ?Sized, S: Recorded>(
    model: &M,
    system: &mut S,
    recorder: &mut S,
    mut x: Vec<f64>,
    scenario: &Scenario,
    interval: f64,
    auto_explicit: fn(f64, f64, f64) -> Method,
    mut observer: impl FnMut(&Sample<'_>) -> Result<(), RuntimeError>,
) -> Result<Integration, RuntimeError> {
    let dims = model.dimensions();
    let f = dims.minimal_coordinates;
    // The sample's buffers, allocated once.
    let (mut y, mut yd) = (vec![0.0; f], vec![0.0; f]);
    let (mut u, mut out) = (vec![0.0; dims.inputs], vec![0.0; dims.outputs]);
    let mut observe = |t: f64, state: &[f64]| {
        recorder.record(t, state, &mut y, &mut yd, &mut u, &mut out)?;
        observer(&Sample {
            t,
            state,
            coordinates: &y,
            velocities: &yd,
            inputs: &u,
            outputs: &out,
        })
    };
    if let Some(method) = adaptive_method(scenario.integrator) {
        let mut no_hook = crate::integrate::no_step_hook::<S>;
        let report = integrate_sampled_choosing(
            method,
            auto_explicit,
            system,
            0.0,
            &mut x,
            scenario.t_end,
            interval,
            scenario.relative_tolerance,
            scenario.absolute_tolerance,
            observe,
            &mut no_hook,
        )?;
        return Ok(Integration {
            statistics: Some(report.total()),
            report: Some(report),
            repartitions: Vec::new(),
            stretches: Vec::new(),
        });
    }
    // Fixed steps of at most `step`, from sample to sample, so that every sample falls on a
    // step.
    let step = fixed_step(scenario).min(interval);
    let samples = (scenario.t_end / interval * (1.0 + 1e-12)).floor() as usize;
    let n = x.len();
    let mut rk4 = Rk4::new(n);
    let mut sdirk = Sdirk3::new(n, SdirkOptions::default());
    system.project(0.0, &mut x)?;
    observe(0.0, &x)?;
    for i in 0..samples {
        let (from, to) = (i as f64 * interval, (i + 1) as f64 * interval);
        let quiet = |_: f64, _: &[f64]| Ok(());
        match scenario.integrator {
            Integrator::Rk4 => rk4.integrate(system, from, &mut x, to, step, quiet)?,
            _ => sdirk.integrate(system, from, &mut x, to, step, quiet)?,
        }
        observe(to, &x)?;
    }
    Ok(Integration {
        report: None,
        statistics: None,
        repartitions: Vec::new(),
        stretches: Vec::new(),
    })
}

/// The adaptive method of a scenario integrator (`None` for the fixed-step `rk4`, `sdirk3`).
fn adaptive_method(integrator: Integrator) -> Option<Method> {
    match integrator {
        Integrator::Auto => Some(Method::Auto),
        Integrator::DormandPrince => Some(Method::DormandPrince),
        Integrator::Dop853 => Some(Method::Dop853),
        Integrator::Radau5 => Some(Method::Radau5),
        Integrator::Rk4 | Integrator::Sdirk3 => None,
    }
}

/// The partitioned run through [`integrate_repartitioned`]. The recorder follows the
/// integrating system's partition (a fresh closure warm-started at the closed `y^b` the first
/// time it sees a new one), and the recorded coordinates and velocities are read from the
/// closed `y^b`, `ẏ^b` at the run's starting minimal indices, so they keep their meaning across
/// a switch (and equal `x[..2f]` bit for bit before any: the closure copies them into `y^b`).
#[allow(clippy::too_many_arguments)]
fn integrate_repartitioning<'a, M: Multibody + ?Sized>(
    model: &'a M,
    method: Method,
    system: &mut PartitionedSystem<'a, M, SignalExcitation, Partitioning>,
    recorder: &mut PartitionedSystem<'a, M, SignalExcitation, Partitioning>,
    mut x: Vec<f64>,
    scenario: &Scenario,
    interval: f64,
    mut observer: impl FnMut(&Sample<'_>) -> Result<(), RuntimeError>,
) -> Result<Integration, RuntimeError> {
    let dims = model.dimensions();
    let f = dims.minimal_coordinates;
    let recorded = system.closure().minimal_indices().to_vec();
    // The sample's buffers, allocated once.
    let (mut y, mut yd) = (vec![0.0; f], vec![0.0; f]);
    let (mut u, mut out) = (vec![0.0; dims.inputs], vec![0.0; dims.outputs]);
    let options = RepartitionOptions::default();
    let run = integrate_repartitioned(
        method,
        system,
        0.0,
        &mut x,
        scenario.t_end,
        interval,
        scenario.relative_tolerance,
        scenario.absolute_tolerance,
        options,
        |sys, t, state| {
            let minimal = sys.closure().minimal_indices();
            if recorder.closure().minimal_indices() != minimal {
                let mut closure = Partitioning::with_minimal(model, minimal, options.closure)?;
                closure.set_warm_start(sys.closure().open_coordinates())?;
                recorder.replace_closure(closure)?;
            }
            recorder.outputs(t, state, &mut out)?;
            let closure = recorder.closure();
            let (yb, ydb) = (closure.open_coordinates(), closure.open_velocities());
            for (k, &i) in recorded.iter().enumerate() {
                y[k] = yb[i];
                yd[k] = ydb[i];
            }
            u.copy_from_slice(recorder.inputs());
            observer(&Sample {
                t,
                state,
                coordinates: &y,
                velocities: &yd,
                inputs: &u,
                outputs: &out,
            })
        },
    )?;
    let mut statistics = run.last_integration.total();
    statistics.accepted = run.accepted_steps;
    Ok(Integration {
        statistics: Some(statistics),
        report: Some(run.last_integration),
        repartitions: run.repartitions,
        stretches: run.earlier_stretches,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GenericModel;
    use crate::names::output_index;

    /// `tests/specs/spring_mass.toml`: `m z̈ = −k z − d ż − m g + F`, m = 2 kg, k = 800 N/m,
    /// d = 4 N s/m (ω = 20 rad/s, ζ = 0.05).
    fn spring_mass() -> GenericModel {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../tests/specs/spring_mass.toml");
        GenericModel::new(&mbs_spec::load(&path).unwrap()).unwrap()
    }

    /// The closed form from rest at `z = 0` under gravity and a constant force `F` (N):
    /// `z(t) = z_e (1 − e^{−ζωt} (cos ω_d t + ζ/√(1−ζ²) sin ω_d t))`, `z_e = (F − m g)/k`.
    fn closed_form(t: f64, force: f64) -> (f64, f64) {
        let (m, k, d, g): (f64, f64, f64, f64) = (2.0, 800.0, 4.0, 9.81);
        let omega = (k / m).sqrt();
        let zeta = d / (2.0 * (k * m).sqrt());
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        let ze = (force - m * g) / k;
        let decay = (-zeta * omega * t).exp();
        let s = zeta / (1.0 - zeta * zeta).sqrt();
        let z = ze * (1.0 - decay * ((wd * t).cos() + s * (wd * t).sin()));
        // ż = z_e e^{−ζωt} (ω/√(1−ζ²)) sin ω_d t
        let zd = ze * decay * omega / (1.0 - zeta * zeta).sqrt() * (wd * t).sin();
        (z, zd)
    }

    fn scenario(integrator: Integrator) -> Scenario {
        let mut scenario = Scenario::new("step", 1.3);
        scenario.integrator = integrator;
        scenario.relative_tolerance = 1e-10;
        scenario.absolute_tolerance = 1e-12;
        scenario.inputs.push(mbs_spec::scenario::InputSignal {
            input: "F".into(),
            signal: mbs_spec::scenario::Signal::Constant(5.0),
            filter: None,
        });
        scenario
    }

    #[test]
    fn the_final_state_matches_the_closed_form_for_every_integrator() {
        let model = spring_mass();
        let (z, zd) = closed_form(1.3, 5.0);
        // Bounds on the error of z (m); ż's is 20 times (ω = 20 rad/s). Measured: the
        // adaptive methods at rtol 1e-10, atol 1e-12 (|z| ≈ 0.02 m over 4 periods) 2.5e-12 m
        // (DOPRI5), DOP853 within the same bound, and 9.7e-13 m (Radau5), ż 8.1e-11 m/s; RK4 at h = 1 ms (fourth order, error
        // ∝ (ωh)⁴) 1.5e-10 m, 1.7e-9 m/s; SDIRK3 (third order, L-stable, damps more) 1.5e-8 m,
        // 4.6e-7 m/s. Each bound is a few times the measured error, below what the next
        // lower order would give.
        for (integrator, tolerance, adaptive) in [
            (Integrator::Auto, 1e-10, true),
            (Integrator::DormandPrince, 1e-10, true),
            (Integrator::Dop853, 1e-10, true),
            (Integrator::Radau5, 1e-10, true),
            (Integrator::Rk4, 1e-9, false),
            (Integrator::Sdirk3, 1e-7, false),
        ] {
            let end = simulate_scenario_to_end(&model, &scenario(integrator)).unwrap();
            assert_eq!(end.t, 1.3);
            assert!(
                (end.coordinates[0] - z).abs() < tolerance
                    && (end.velocities[0] - zd).abs() < 20.0 * tolerance,
                "{integrator:?}: {:?} vs {z}, {zd}",
                (end.coordinates[0], end.velocities[0])
            );
            assert_eq!(end.inputs, [5.0]);
            // The output is the attachment point's position: (x, z) = (0, z).
            assert!((end.outputs[1] - end.coordinates[0]).abs() < 1e-15);
            assert_eq!(end.integration.report.is_some(), adaptive);
        }
    }

    #[test]
    fn the_observer_sees_every_sample_with_its_outputs() {
        let model = spring_mass();
        let scenario = scenario(Integrator::Auto);
        let k = output_index(&model, "mass_position_z").unwrap();
        let mut seen = Vec::new();
        let integration = observe_scenario(&model, &scenario, |sample| {
            let (z, _) = closed_form(sample.t, 5.0);
            // The output at the sample is the coordinate (same point), and both follow the
            // closed form to the tolerances (see above).
            assert!((sample.outputs[k] - sample.coordinates[0]).abs() < 1e-15);
            assert!((sample.coordinates[0] - z).abs() < 1e-8, "t = {}", sample.t);
            assert_eq!(sample.state[0], sample.coordinates[0]);
            seen.push(sample.t);
            Ok(())
        })
        .unwrap();
        // 1.3 s at 100 Hz: samples 0, 0.01, …, 1.3.
        assert_eq!(seen.len(), 131);
        assert!(
            seen.iter()
                .enumerate()
                .all(|(i, &t)| (t - i as f64 / 100.0).abs() < 1e-12)
        );
        let report = integration.report.unwrap();
        assert_eq!(report.runs.len(), 1, "{}", report.reason);
        // rtol 1e-10 and ρ · 10 ms = 0.2 (ω = 20 rad/s): auto's explicit method is DOP853.
        assert_eq!(report.runs[0].method, Method::Dop853);
        assert!(report.reason.contains("did not fire"), "{}", report.reason);
        // An observer's error stops the run.
        let stopped = observe_scenario(&model, &scenario, |sample| {
            if sample.t > 0.5 {
                Err(RuntimeError::InvalidArgument {
                    message: "enough".into(),
                })
            } else {
                Ok(())
            }
        });
        assert!(stopped.unwrap_err().to_string().contains("enough"));
    }
}
