//! The chapter-5 run: start from the static equilibrium of the Eq. 4 inputs, integrate the
//! closed-loop model under the [`RailDisturbance`] with the chosen [`Method`] (by default
//! `auto`: DOP853 at the default tolerances, Dormand–Prince 5(4) where the model is stiff on
//! the sample grid, switching to Radau IIA 5 if the stiffness test fires, as it does for
//! practically rigid couplings such as `k_A = 1e12`; [`mbs_runtime::auto_explicit_method`])
//! and dense output, and record at
//! every output sample the open-loop state, the disturbances, the cabin acceleration and the
//! closing residuals. The comfort summary ([`ComfortSummary`]) is taken over every accepted
//! step of the integrator that ran, not from the samples, so it does not depend on `--rate`.
//!
//! # Tolerances
//! The default [`DEFAULT_RTOL`] `= 1e-8`, [`DEFAULT_ATOL`] `= 1e-10` (state units: m, rad, m/s,
//! rad/s, filter states), with `auto` running DOP853 at them, give the comfort figures at the
//! floor of their own accuracy: against DOP853 at rtol 1e-13 they are off by 7.0e-10 mg
//! (3.4e-11 relative), as much as Dormand–Prince 5(4) at rtol 1e-10 (5.8e-10 mg), the default
//! before, with 2.2× fewer right-hand sides and 5.6× fewer steps (README, "Chapter 5 at the
//! accuracy of the default"). The frame's rotation is ~2e-3 rad and the cabin's displacement
//! ~1e-3 m, so 1e-10 absolute is seven digits below them. That is what lets the two
//! formulations and the two solvers agree to 1e-8 on the figures, far below the 0.1 mg they
//! can show; looser tolerances move the peak of `|a|` visibly only above rtol ~ 1e-6. The
//! loops are closed to the closure's own tolerance at every sample, whatever the integrator's.

use std::time::Instant;

use mbs_runtime::{
    Equilibrium, Excitation, IntegrationReport, LoopClosure, Method, Multibody, MultiplierSystem,
    OdeSystem, PartitionedSystem, Partitioning, RuntimeError, StaticsOptions, Statistics,
    equilibrium, integrate_sampled_with_steps,
};

use crate::error::PtsError;
use crate::model::{FixedClosure, Pts2dModel};
use crate::scenario::{RailDisturbance, eq4_inputs, input_index};
use crate::summary::{ComfortIntegrator, ComfortSummary, MILLI_G};

/// How the closed loops are handled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    /// Coordinate partitioning: the six minimal coordinates, the loops closed by Newton.
    Partitioned,
    /// Lagrange multipliers in all ten open-loop coordinates, with projection.
    Multipliers,
}

/// Settings of a scenario run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationOptions {
    /// End time (s); the run starts at 0.
    pub t_end: f64,
    /// Output sample rate (Hz).
    pub rate_hz: f64,
    /// Loop-closure formulation.
    pub formulation: Formulation,
    /// Relative tolerance of the integrator per state component.
    pub relative_tolerance: f64,
    /// Absolute tolerance of the integrator per state component (state units).
    pub absolute_tolerance: f64,
    /// The integrator (default [`Method::Auto`]).
    pub integrator: Method,
}

/// The default relative tolerance of [`SimulationOptions`] and `pts simulate` (module docs).
pub const DEFAULT_RTOL: f64 = 1e-8;

/// The default absolute tolerance (state units: m, rad, m/s, rad/s, filter states).
pub const DEFAULT_ATOL: f64 = 1e-10;

impl Default for SimulationOptions {
    /// The paper's run: 0–10 s, 1 kHz, partitioned, [`DEFAULT_RTOL`], [`DEFAULT_ATOL`], the
    /// integrator chosen automatically.
    fn default() -> Self {
        SimulationOptions {
            t_end: crate::paper::SCENARIO_DURATION_S,
            rate_hz: 1000.0,
            formulation: Formulation::Partitioned,
            relative_tolerance: DEFAULT_RTOL,
            absolute_tolerance: DEFAULT_ATOL,
            integrator: Method::Auto,
        }
    }
}

/// One output sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Open-loop coordinates `y^b` (m, rad), in the model's order.
    pub coordinates: Vec<f64>,
    /// Open-loop velocities `ẏ^b` (m/s, rad/s).
    pub velocities: Vec<f64>,
    /// Disturbance torque `T_d` (N m).
    pub disturbance_torque: f64,
    /// Disturbance force `F_dx` (N).
    pub disturbance_force: f64,
    /// Acceleration of the cabin CoG in the world frame `[a_x, a_z]` (m/s²).
    pub cabin_acceleration: [f64; 2],
    /// `max |c(y^b)|` (m).
    pub closing_residual: f64,
    /// `max |C ẏ^b|` (m/s).
    pub velocity_residual: f64,
}

impl Sample {
    /// `|a|` in milli-g.
    pub fn abs_acc_mg(&self) -> f64 {
        self.cabin_acceleration[0].hypot(self.cabin_acceleration[1]) / MILLI_G
    }
}

/// The result of a scenario run.
#[derive(Clone, Debug)]
pub struct Trajectory {
    /// The starting equilibrium.
    pub start: Equilibrium,
    /// Output samples at `t = i / rate`, `i = 0, 1, …`.
    pub samples: Vec<Sample>,
    /// Integrator work, all integrators added up.
    pub statistics: Statistics,
    /// Which integrators ran, over which intervals, why, and their work.
    pub integration: IntegrationReport,
    /// Wall-clock time of integration and output evaluation (s).
    pub wall_s: f64,
    /// Peak and RMS of `|a|` over every integrator step (independent of the sample rate).
    pub comfort: ComfortSummary,
}

/// The static equilibrium under the Eq. 4 inputs, from the reference configuration.
pub fn eq4_equilibrium<M: Multibody + ?Sized>(model: &M) -> Result<Equilibrium, PtsError> {
    let u = eq4_inputs(model)?;
    let guess = reference_minimal(model)?;
    Ok(equilibrium(model, &u, &guess, StaticsOptions::default())?)
}

/// The minimal coordinates of the reference configuration (m, rad).
pub fn reference_minimal<M: Multibody + ?Sized>(model: &M) -> Result<Vec<f64>, PtsError> {
    let n = model.dimensions().open_coordinates;
    let mut reference = vec![0.0; n];
    model.reference_coordinates(&mut reference)?;
    Ok((0..n)
        .filter(|&i| model.is_minimal(i))
        .map(|i| reference[i])
        .collect())
}

/// Index of the first component of output `name` (its `_x` component; `_z` follows).
pub fn output_index<M: Multibody + ?Sized>(model: &M, name: &str) -> Result<usize, PtsError> {
    let x = format!("{name}_x");
    let z = format!("{name}_z");
    (0..model.dimensions().outputs)
        .find(|&i| model.output_name(i) == x)
        .filter(|&i| i + 1 < model.dimensions().outputs && model.output_name(i + 1) == z)
        .ok_or_else(|| PtsError::Missing(format!("outputs `{x}`, `{z}`")))
}

/// Check the options: positive finite horizon and rate, at most 10⁷ samples.
pub fn check_options(options: &SimulationOptions) -> Result<(), PtsError> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(options.t_end) {
        return Err(PtsError::Usage(format!(
            "--t-end must be a positive number of seconds, got {}",
            options.t_end
        )));
    }
    if !positive(options.rate_hz) {
        return Err(PtsError::Usage(format!(
            "--rate must be a positive number of samples per second, got {}",
            options.rate_hz
        )));
    }
    if options.t_end * options.rate_hz > 1e7 {
        return Err(PtsError::Usage(format!(
            "--t-end {} at --rate {} would write {:.0} samples; at most 10^7",
            options.t_end,
            options.rate_hz,
            options.t_end * options.rate_hz
        )));
    }
    if !positive(options.relative_tolerance) || !positive(options.absolute_tolerance) {
        return Err(PtsError::Usage(format!(
            "--rtol and --atol must be positive, got {} and {}",
            options.relative_tolerance, options.absolute_tolerance
        )));
    }
    Ok(())
}

/// `(y^b, ẏ^b, u)` borrowed from a formulation's workspace.
type OpenState<'s> = (&'s [f64], &'s [f64], &'s [f64]);

/// The open-loop view of a formulation's state, for the samples.
trait OpenLoopView: OdeSystem {
    /// Evaluate at `(t, x)`: write the outputs, return `(y^b, ẏ^b, u)`.
    fn open_state<'s>(
        &'s mut self,
        t: f64,
        x: &'s [f64],
        outputs: &mut [f64],
    ) -> Result<OpenState<'s>, RuntimeError>;
}

impl<M: Multibody + ?Sized, E: Excitation, C: LoopClosure<M>> OpenLoopView
    for PartitionedSystem<'_, M, E, C>
{
    fn open_state<'s>(
        &'s mut self,
        t: f64,
        x: &'s [f64],
        outputs: &mut [f64],
    ) -> Result<OpenState<'s>, RuntimeError> {
        self.outputs(t, x, outputs)?;
        let closure = self.closure();
        Ok((
            closure.open_coordinates(),
            closure.open_velocities(),
            self.inputs(),
        ))
    }
}

impl<M: Multibody + ?Sized, E: Excitation> OpenLoopView for MultiplierSystem<'_, M, E> {
    fn open_state<'s>(
        &'s mut self,
        t: f64,
        x: &'s [f64],
        outputs: &mut [f64],
    ) -> Result<OpenState<'s>, RuntimeError> {
        self.outputs(t, x, outputs)?;
        let n = self.model().dimensions().open_coordinates;
        Ok((&x[..n], &x[n..2 * n], self.inputs()))
    }
}

/// Run the chapter-5 scenario on `model`. `progress(t)` is called at every output sample. The
/// partitioned formulation closes the loops with the run-time-sized [`Partitioning`] (any
/// model); see [`simulate_fixed`] for the generated model's fixed-size closure.
pub fn simulate<M: Multibody + ?Sized>(
    model: &M,
    options: &SimulationOptions,
    progress: impl FnMut(f64),
) -> Result<Trajectory, PtsError> {
    simulate_with(model, || Partitioning::new(model), options, progress)
}

/// [`simulate`] on the generated model, closing the loops of the partitioned formulation with
/// the fixed-size [`FixedClosure`] (same results to rounding, faster).
pub fn simulate_fixed(
    model: &Pts2dModel,
    options: &SimulationOptions,
    progress: impl FnMut(f64),
) -> Result<Trajectory, PtsError> {
    simulate_with(model, || FixedClosure::new(model), options, progress)
}

/// [`simulate`] with the loop closure `closure()` builds (used by the partitioned formulation
/// only).
pub fn simulate_with<M: Multibody + ?Sized, C: LoopClosure<M>>(
    model: &M,
    closure: impl FnOnce() -> Result<C, RuntimeError>,
    options: &SimulationOptions,
    progress: impl FnMut(f64),
) -> Result<Trajectory, PtsError> {
    check_options(options)?;
    let started = Instant::now();
    let start = eq4_equilibrium(model)?;
    let excitation = RailDisturbance::paper(model)?;
    let (samples, integration, comfort) = match options.formulation {
        Formulation::Partitioned => {
            let mut system = PartitionedSystem::with_closure(model, excitation, closure()?)?;
            let rest = vec![0.0; start.minimal.len()];
            let x0 = system.initial_state(&start.minimal, &rest)?;
            run(model, &mut system, x0, options, progress)?
        }
        Formulation::Multipliers => {
            let mut system = MultiplierSystem::new(model, excitation)?;
            let rest = vec![0.0; start.open.len()];
            let mut x0 = system.initial_state(&start.open, &rest)?;
            system.project(0.0, &mut x0)?;
            run(model, &mut system, x0, options, progress)?
        }
    };
    let wall_s = started.elapsed().as_secs_f64();
    Ok(Trajectory {
        start,
        samples,
        statistics: integration.total(),
        integration,
        wall_s,
        comfort: comfort.finish(wall_s),
    })
}

fn run<M: Multibody + ?Sized, S: OpenLoopView>(
    model: &M,
    system: &mut S,
    mut x: Vec<f64>,
    options: &SimulationOptions,
    mut progress: impl FnMut(f64),
) -> Result<(Vec<Sample>, IntegrationReport, ComfortIntegrator), PtsError> {
    let dims = model.dimensions();
    let torque = input_index(model, "T_d")?;
    let force = input_index(model, "F_dx")?;
    let acceleration = output_index(model, "cabin_acceleration")?;
    let n = x.len();
    let mut outputs = vec![0.0; dims.outputs];
    // |a| (mg) at a state of the run; the system's outputs close the loop there.
    let abs_acc = |system: &mut S, t: f64, state: &[f64], outputs: &mut [f64]| {
        system.open_state(t, state, outputs)?;
        Ok::<f64, RuntimeError>(outputs[acceleration].hypot(outputs[acceleration + 1]) / MILLI_G)
    };
    let a0 = abs_acc(system, 0.0, &x, &mut outputs)?;
    let mut comfort = ComfortIntegrator::new(0.0, a0);
    // The comfort numbers see every accepted step (not only the output samples): `|a|` on the
    // step's dense output, projected onto the closing conditions.
    let mut point = vec![0.0; n];
    let mut step_outputs = vec![0.0; dims.outputs];
    let mut comfort_hook =
        |system: &mut S, t_new: f64, dense: &dyn Fn(f64, &mut [f64])| -> Result<(), RuntimeError> {
            comfort.step(t_new, |t| {
                dense(t, &mut point);
                system.project(t, &mut point)?;
                abs_acc(system, t, &point, &mut step_outputs)
            })
        };
    // The observer cannot borrow the system the integrator is driving, so it keeps the sampled
    // states and the outputs are evaluated afterwards.
    let mut times = Vec::new();
    let mut states = Vec::new();
    let integration = integrate_sampled_with_steps(
        options.integrator,
        system,
        0.0,
        &mut x,
        options.t_end,
        1.0 / options.rate_hz,
        options.relative_tolerance,
        options.absolute_tolerance,
        |t, state| {
            times.push(t);
            states.extend_from_slice(state);
            progress(t);
            Ok(())
        },
        &mut comfort_hook,
    )?;
    let mut c = vec![0.0; dims.constraints];
    let mut cj = nalgebra::DMatrix::zeros(dims.constraints, dims.open_coordinates);
    let mut samples = Vec::with_capacity(times.len());
    for (&t, state) in times.iter().zip(states.chunks_exact(n)) {
        let (y, yd, u) = system.open_state(t, state, &mut outputs)?;
        let (y, yd) = (y.to_vec(), yd.to_vec());
        let (disturbance_torque, disturbance_force) = (u[torque], u[force]);
        model.closing_conditions(&y, &mut c)?;
        model.closing_jacobian(&y, &mut cj)?;
        let velocity_residual = (0..dims.constraints)
            .map(|i| {
                (0..dims.open_coordinates)
                    .map(|j| cj[(i, j)] * yd[j])
                    .sum::<f64>()
                    .abs()
            })
            .fold(0.0, f64::max);
        samples.push(Sample {
            t,
            coordinates: y,
            velocities: yd,
            disturbance_torque,
            disturbance_force,
            cabin_acceleration: [outputs[acceleration], outputs[acceleration + 1]],
            closing_residual: c.iter().fold(0.0, |m: f64, v| m.max(v.abs())),
            velocity_residual,
        });
    }
    Ok((samples, integration, comfort))
}
