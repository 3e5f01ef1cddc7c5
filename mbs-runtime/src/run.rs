//! Running a scenario (`mbs_spec::scenario::Scenario`) on any [`Multibody`] model: the start
//! (reference configuration or static equilibrium, coordinates overridden by name), the
//! inputs from the scenario's signals ([`SignalExcitation`]), either formulation, any of the
//! integrators, and the record of every output sample ([`Run`]): time, minimal coordinates and
//! velocities, inputs and outputs. This is the library code behind `mbs simulate`, usable on a
//! generated model as well as on the generic solver.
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
    DormandPrince, DormandPrinceOptions, Rk4, Sdirk3, SdirkOptions, Statistics,
};
use crate::loop_closure::LoopClosure;
use crate::model::Multibody;
use crate::multipliers::MultiplierSystem;
use crate::names::{minimal_index, reference_minimal};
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
    /// Accepted and rejected steps, right-hand sides (Dormand–Prince only).
    pub statistics: Option<Statistics>,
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
/// then the named overrides.
pub fn start_state<M: Multibody + ?Sized>(
    model: &M,
    scenario: &Scenario,
    excitation: &SignalExcitation,
) -> Result<(Vec<f64>, Vec<f64>), RuntimeError> {
    let mut y = reference_minimal(model)?;
    if scenario.start == Start::Equilibrium {
        let mut u = vec![0.0; model.dimensions().inputs];
        excitation.inputs_at(0.0, &vec![0.0; excitation_extra(excitation)], &mut u);
        y = equilibrium(model, &u, &y, StaticsOptions::default())?.minimal;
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

/// Run `scenario` on `model` (parameters as they are set; see [`apply_parameters`]).
/// `progress(t)` is called at every output sample while integrating.
pub fn simulate_scenario<M: Multibody + ?Sized>(
    model: &M,
    scenario: &Scenario,
    progress: impl FnMut(f64),
) -> Result<Run, RuntimeError> {
    check(scenario)?;
    let excitation = SignalExcitation::new(model, &scenario.inputs)?;
    let (y0, yd0) = start_state(model, scenario, &excitation)?;
    match scenario.formulation {
        Formulation::Partitioned => {
            let mut system = PartitionedSystem::new(model, excitation)?;
            let x0 = system.initial_state(&y0, &yd0)?;
            integrate(model, &mut system, x0, scenario, progress)
        }
        Formulation::Multipliers => {
            let mut closure = Partitioning::new(model)?;
            closure.close_positions(model, 0.0, &y0)?;
            closure.close_velocities(&yd0)?;
            let (open, open_velocity) = (
                closure.open_coordinates().to_vec(),
                closure.open_velocities().to_vec(),
            );
            let mut system = MultiplierSystem::new(model, excitation)?;
            let mut x0 = system.initial_state(&open, &open_velocity)?;
            system.project(0.0, &mut x0)?;
            integrate(model, &mut system, x0, scenario, progress)
        }
    }
}

fn integrate<M: Multibody + ?Sized, S: Recorded>(
    model: &M,
    system: &mut S,
    mut x: Vec<f64>,
    scenario: &Scenario,
    mut progress: impl FnMut(f64),
) -> Result<Run, RuntimeError> {
    let dims = model.dimensions();
    let n = x.len();
    let interval = 1.0 / scenario.rate_hz;
    // The observer cannot borrow the system the integrator drives, so it keeps the sampled
    // states; the outputs are evaluated afterwards.
    let mut times = Vec::new();
    let mut states = Vec::new();
    let mut observe = |t: f64, state: &[f64]| {
        times.push(t);
        states.extend_from_slice(state);
        progress(t);
        Ok(())
    };
    let statistics = match scenario.integrator {
        Integrator::DormandPrince => {
            let mut dopri = DormandPrince::new(
                n,
                DormandPrinceOptions::with_tolerances(
                    scenario.relative_tolerance,
                    scenario.absolute_tolerance,
                ),
            );
            Some(dopri.integrate(system, 0.0, &mut x, scenario.t_end, interval, observe)?)
        }
        fixed => {
            // Fixed steps of at most `step` (default a tenth of the sample interval), from
            // sample to sample, so that every sample falls on a step.
            let step = scenario.step.unwrap_or(interval / 10.0).min(interval);
            let samples = (scenario.t_end * scenario.rate_hz * (1.0 + 1e-12)).floor() as usize;
            let mut rk4 = Rk4::new(n);
            let mut sdirk = Sdirk3::new(n, SdirkOptions::default());
            system.project(0.0, &mut x)?;
            observe(0.0, &x)?;
            for i in 0..samples {
                let (from, to) = (i as f64 * interval, (i + 1) as f64 * interval);
                let quiet = |_: f64, _: &[f64]| Ok(());
                match fixed {
                    Integrator::Rk4 => rk4.integrate(system, from, &mut x, to, step, quiet)?,
                    _ => sdirk.integrate(system, from, &mut x, to, step, quiet)?,
                }
                observe(to, &x)?;
            }
            None
        }
    };
    let f = dims.minimal_coordinates;
    let samples = times.len();
    let mut run = Run {
        coordinates: vec![0.0; samples * f],
        velocities: vec![0.0; samples * f],
        inputs: vec![0.0; samples * dims.inputs],
        outputs: vec![0.0; samples * dims.outputs],
        times,
        minimal: f,
        input_count: dims.inputs,
        output_count: dims.outputs,
        statistics,
    };
    for (i, state) in states.chunks_exact(n).enumerate() {
        system.record(
            run.times[i],
            state,
            &mut run.coordinates[i * f..(i + 1) * f],
            &mut run.velocities[i * f..(i + 1) * f],
            &mut run.inputs[i * dims.inputs..(i + 1) * dims.inputs],
            &mut run.outputs[i * dims.outputs..(i + 1) * dims.outputs],
        )?;
    }
    Ok(run)
}
