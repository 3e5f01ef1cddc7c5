//! The chapter-5 run on the spatial model: the rail disturbance of [`RailDisturbance`] on top
//! of held spatial inputs, from the equilibrium of those inputs, integrated in the
//! partitioned formulation; the comfort figures of `|a|` (the cabin CoG's acceleration, all
//! three world components, mg) over every accepted step, as `pts simulate` does for the
//! planar model ([`ComfortIntegrator`]).

use std::time::Instant;

use mbs_runtime::{
    Method, Multibody, OdeSystem, PartitionedSystem, RuntimeError, StaticsOptions, equilibrium,
    integrate_sampled_with_steps,
};

use crate::error::PtsError;
use crate::paper;
use crate::scenario::RailDisturbance;
use crate::simulation::reference_minimal;
use crate::summary::{ComfortIntegrator, ComfortSummary, MILLI_G};

use super::output3;

/// One output sample of a spatial run.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample3d {
    /// Time (s).
    pub t: f64,
    /// Cabin CoG acceleration `[a_x, a_y, a_z]` (m/s², world).
    pub cabin_acceleration: [f64; 3],
    /// `max |c(y^b)|` (m).
    pub closing_residual: f64,
}

/// A spatial chapter-5 run.
#[derive(Clone, Debug)]
pub struct Trajectory3d {
    /// Samples at the output rate.
    pub samples: Vec<Sample3d>,
    /// Peak and RMS of `|a|` over every accepted step.
    pub comfort: ComfortSummary,
    /// Accepted integrator steps.
    pub steps: usize,
}

/// Integrator settings of [`simulate_chapter5`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOptions {
    /// End time (s).
    pub t_end: f64,
    /// Output rate (Hz).
    pub rate_hz: f64,
    /// Relative and absolute tolerance (state units).
    pub tolerances: (f64, f64),
    /// The integrator: Radau IIA 5 for the stiff reduction, `auto` otherwise.
    pub integrator: Method,
}

impl Default for RunOptions {
    /// 0–10 s, 100 Hz samples, rtol 1e-10, atol 1e-12, Radau IIA 5 (the practically rigid
    /// guides of the reduction are far too stiff for an explicit method).
    fn default() -> Self {
        RunOptions {
            t_end: paper::SCENARIO_DURATION_S,
            rate_hz: 100.0,
            tolerances: (1e-10, 1e-12),
            integrator: Method::Radau5,
        }
    }
}

/// The chapter-5 disturbance (`T_d` through `F(s)`, `F_dx`, 1 Hz, the paper's amplitudes) on
/// top of `held` (one value per input of `model`), from the equilibrium of `held`.
pub fn simulate_chapter5<M: Multibody + ?Sized>(
    model: &M,
    held: Vec<f64>,
    options: &RunOptions,
) -> Result<Trajectory3d, PtsError> {
    let started = Instant::now();
    let dims = model.dimensions();
    let guess = reference_minimal(model)?;
    let rest = equilibrium(model, &held, &guess, StaticsOptions::default())?;
    let excitation = RailDisturbance::new(
        model,
        held,
        paper::DISTURBANCE_TORQUE_AMPLITUDE,
        paper::DISTURBANCE_FORCE_AMPLITUDE,
        paper::EXCITATION_FREQUENCY_HZ,
    )?;
    let acceleration = output3(model, "cabin_acceleration")?;
    let mut system = PartitionedSystem::new(model, excitation)?;
    let mut x = system.initial_state(&rest.minimal, &vec![0.0; rest.minimal.len()])?;
    let n = x.len();
    let mut outputs = vec![0.0; dims.outputs];
    let abs_acc = |system: &mut PartitionedSystem<'_, M, RailDisturbance, _>,
                   t: f64,
                   state: &[f64],
                   outputs: &mut [f64]| {
        system.outputs(t, state, outputs)?;
        let a = &outputs[acceleration..acceleration + 3];
        Ok::<f64, RuntimeError>((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt() / MILLI_G)
    };
    let a0 = abs_acc(&mut system, 0.0, &x, &mut outputs)?;
    let mut comfort = ComfortIntegrator::new(0.0, a0);
    let mut point = vec![0.0; n];
    let mut step_outputs = vec![0.0; dims.outputs];
    let mut steps = 0usize;
    let mut hook = |system: &mut PartitionedSystem<'_, M, RailDisturbance, _>,
                    t_new: f64,
                    dense: &dyn Fn(f64, &mut [f64])|
     -> Result<(), RuntimeError> {
        steps += 1;
        comfort.step(t_new, |t| {
            dense(t, &mut point);
            system.project(t, &mut point)?;
            abs_acc(system, t, &point, &mut step_outputs)
        })
    };
    let mut times = Vec::new();
    let mut states = Vec::new();
    integrate_sampled_with_steps(
        options.integrator,
        &mut system,
        0.0,
        &mut x,
        options.t_end,
        1.0 / options.rate_hz,
        options.tolerances.0,
        options.tolerances.1,
        |t, state: &[f64]| {
            times.push(t);
            states.extend_from_slice(state);
            Ok(())
        },
        &mut hook,
    )?;
    let mut c = vec![0.0; dims.constraints];
    let mut samples = Vec::with_capacity(times.len());
    for (&t, state) in times.iter().zip(states.chunks_exact(n)) {
        system.outputs(t, state, &mut outputs)?;
        let open = system.closure().open_coordinates().to_vec();
        model.closing_conditions(&open, &mut c)?;
        samples.push(Sample3d {
            t,
            cabin_acceleration: [
                outputs[acceleration],
                outputs[acceleration + 1],
                outputs[acceleration + 2],
            ],
            closing_residual: c.iter().fold(0.0, |m: f64, v| m.max(v.abs())),
        });
    }
    Ok(Trajectory3d {
        samples,
        comfort: comfort.finish(started.elapsed().as_secs_f64()),
        steps,
    })
}
