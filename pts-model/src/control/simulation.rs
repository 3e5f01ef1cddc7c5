//! The closed loop on a nonlinear model: the chapter-5 run (planar or spatial) or a ride, with
//! the actuator lags as extra states and a sampled controller designed on the planar model.
//!
//! On the spatial model the controller runs unchanged: its two commands go to the rear and
//! the front actuator pair, split evenly over the halves of each pair ([`super::plant`]), and
//! its accelerometer reads the spatial cabin CoG's in-plane world acceleration `[a_x, a_z]`,
//! the same point and components as on the planar model (`a_y` reaches only the figures).
//!
//! At each sample `t_k = k T`: the accelerometer reads the cabin CoG acceleration of the
//! current state (it depends on the actuator forces, which are states), the controller turns
//! it into command offsets (computation time neglected), the commands (static share + offset)
//! are held over `[t_k, t_{k+1})`, and DoPri5 integrates that segment. Integration restarts at
//! every sample because the held command jumps there. Without a controller the commands stay
//! at the static share and the run is the passive scenario.

use std::time::Instant;

use mbs_runtime::{
    DormandPrince, DormandPrinceOptions, Excitation, Multibody, OdeSystem, PartitionedSystem,
    StaticsOptions, equilibrium,
};

use super::actuator::ActuatorParameters;
use super::plant::{ActiveExcitation, ActuatorLayout};
use super::sensor::Accelerometer;
use super::state_space::DiscreteLti;
use crate::error::PtsError;
use crate::model3d::output3;
use crate::model3d::statics::holding_input_vector;
use crate::paper;
use crate::scenario::{RailDisturbance, input_index};
use crate::simulation::{eq4_equilibrium, output_index, reference_minimal};
use crate::summary::{ComfortIntegrator, ComfortSummary};

/// Settings of a closed-loop run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOptions {
    /// End time (s).
    pub t_end: f64,
    /// Controller (and output) sample period (s).
    pub period_s: f64,
    /// DoPri5 relative tolerance.
    pub relative_tolerance: f64,
    /// DoPri5 absolute tolerance (state units; the actuator forces in N).
    pub absolute_tolerance: f64,
    /// The actuators.
    pub actuator: ActuatorParameters,
    /// Accelerometer noise standard deviation (m/s²), 0 for none.
    pub noise_std: f64,
    /// Seed of the noise.
    pub seed: u64,
}

impl Default for ControlOptions {
    /// 0–10 s at 1 kHz, `rtol = 1e-9`, `atol = 1e-10`, default actuators, no noise.
    fn default() -> Self {
        ControlOptions {
            t_end: crate::paper::SCENARIO_DURATION_S,
            period_s: 1.0 / super::design::SAMPLE_RATE_HZ,
            relative_tolerance: 1e-9,
            absolute_tolerance: 1e-10,
            actuator: ActuatorParameters::default(),
            noise_std: 0.0,
            seed: 1,
        }
    }
}

/// One sample of a closed-loop run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlSample {
    /// Time (s).
    pub t: f64,
    /// True cabin CoG acceleration `[a_x, a_z]` (m/s², world).
    pub cabin_acceleration: [f64; 2],
    /// True lateral cabin CoG acceleration `a_y` (m/s², world; 0 on the planar model).
    pub lateral_acceleration: f64,
    /// The travel's planned vertical acceleration `a_ref` (m/s²; 0 in the chapter-5 runs).
    pub planned_acceleration: f64,
    /// Measured acceleration `[a_x, a_z]` (m/s²).
    pub measured: [f64; 2],
    /// Planar actuator forces `[F_A1, F_A2]` (N; on the spatial model the sum over each pair).
    pub forces: [f64; 2],
    /// Planar force commands held from this sample on (N).
    pub commands: [f64; 2],
    /// Disturbance torque `T_d` (N m).
    pub disturbance_torque: f64,
    /// `max |c(y^b)|` of the loop closures (m).
    pub closing_residual: f64,
}

impl ControlSample {
    /// `|a|` (mg), the vertical component relative to the planned `a_ref`.
    pub fn abs_acc_mg(&self) -> f64 {
        let [x, z] = self.cabin_acceleration;
        let z = z - self.planned_acceleration;
        (x * x + self.lateral_acceleration * self.lateral_acceleration + z * z).sqrt()
            / crate::summary::MILLI_G
    }
}

/// A closed-loop run.
#[derive(Clone, Debug)]
pub struct ControlTrajectory {
    /// Samples at `t = k T`.
    pub samples: Vec<ControlSample>,
    /// Wall-clock time (s).
    pub wall_s: f64,
}

impl ControlTrajectory {
    /// The comfort figures of the run. The run restarts its integration at every controller
    /// sample (the command held between samples jumps there), so the samples are the ends of
    /// its integration intervals; `|a|` between two is taken as linear (the peak is the
    /// largest sample, the RMS the integral of the interpolant's square).
    pub fn comfort(&self) -> ComfortSummary {
        let abs: Vec<(f64, f64)> = self.samples.iter().map(|s| (s.t, s.abs_acc_mg())).collect();
        let (t0, a0) = abs.first().copied().unwrap_or((0.0, 0.0));
        let mut comfort = ComfortIntegrator::new(t0, a0);
        for pair in abs.windows(2) {
            let ((ta, aa), (tb, ab)) = (pair[0], pair[1]);
            let span = tb - ta;
            let linear = |t: f64| {
                Ok::<f64, std::convert::Infallible>(if span > 0.0 {
                    aa + (ab - aa) * (t - ta) / span
                } else {
                    ab
                })
            };
            // Infallible: the interpolation cannot fail.
            let _ = comfort.step(tb, linear);
        }
        comfort.finish(self.wall_s)
    }

    /// Smallest and largest actuator force over the run `[min, max]` (N).
    pub fn force_range_n(&self) -> [f64; 2] {
        self.samples
            .iter()
            .flat_map(|s| s.forces)
            .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], f| {
                [lo.min(f), hi.max(f)]
            })
    }

    /// Largest `|ΔF|/Δt` between consecutive samples over both actuators (N/s): the mean rate
    /// over a sample period, a lower bound of the largest instantaneous rate (which the
    /// actuator model clamps to its rate limit).
    pub fn max_force_rate_n_per_s(&self) -> f64 {
        self.samples
            .windows(2)
            .flat_map(|w| {
                let dt = w[1].t - w[0].t;
                (0..2).map(move |i| (w[1].forces[i] - w[0].forces[i]).abs() / dt)
            })
            .fold(0.0, f64::max)
    }
}

/// The planned vertical acceleration `a_ref(t)` (m/s²) of a travel, with `g` (m/s²).
pub struct PlannedTravel {
    /// `t [s] ↦ a_ref [m/s²]`.
    pub acceleration: Box<dyn Fn(f64) -> f64>,
    /// Gravity (m/s²).
    pub g: f64,
}

impl std::fmt::Debug for PlannedTravel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlannedTravel")
            .field("acceleration", &"<t ↦ a_ref>")
            .field("g", &self.g)
            .finish()
    }
}

/// What a closed-loop run needs besides the controller: the model's excitation without the
/// actuators, where its actuators and its accelerometer are, and where it starts.
#[derive(Debug)]
pub struct LoopSetup<E> {
    /// The excitation without the actuators (the chapter-5 rail disturbance, a ride's inputs).
    pub base: E,
    /// The inputs at rest, one per model input (N, N m): the actuators start at their values
    /// there (the static share).
    pub held: Vec<f64>,
    /// Start: minimal coordinates (m, rad) and their velocities (m/s, rad/s).
    pub start: (Vec<f64>, Vec<f64>),
    /// The planar actuators' parts in the model.
    pub layout: ActuatorLayout,
    /// Output indices of the cabin CoG acceleration `a_x`, `a_y` (`None`: the planar model
    /// has none) and `a_z`: the accelerometer reads `[a_x, a_z]`, the in-plane components the
    /// planar design model knows.
    pub acceleration_outputs: (usize, Option<usize>, usize),
    /// `Some`: a ride. The actuators' static share is scaled by `(g + a_ref)/g` (the cabin
    /// accelerates with the sledge, as `ride::inputs` does passively), and the controller sees
    /// `a_z − a_ref`: the planned acceleration is a signal the drive knows, not a vibration.
    pub travel: Option<PlannedTravel>,
}

impl LoopSetup<RailDisturbance> {
    /// The chapter-5 scenario on the planar model: from the Eq. 4 equilibrium, Eq. 4 held.
    pub fn chapter5_planar<M: Multibody + ?Sized>(model: &M) -> Result<Self, PtsError> {
        let start = eq4_equilibrium(model)?;
        let rail = RailDisturbance::paper(model)?;
        let acc = output_index(model, "cabin_acceleration")?;
        let rest = vec![0.0; start.minimal.len()];
        Ok(LoopSetup {
            held: rail.held_inputs().to_vec(),
            base: rail,
            start: (start.minimal, rest),
            layout: ActuatorLayout::planar(model)?,
            acceleration_outputs: (acc, None, acc + 1),
            travel: None,
        })
    }

    /// The chapter-5 scenario on the spatial model (`model3d::simulation`): the same
    /// disturbance `T_d`, `F_dx` on top of the inputs that hold the reference configuration
    /// (`model3d::statics`), from their equilibrium; the four actuators as two pairs.
    pub fn chapter5_spatial<M: Multibody + ?Sized>(model: &M) -> Result<Self, PtsError> {
        let held = holding_input_vector(model)?;
        let guess = reference_minimal(model)?;
        let rest = equilibrium(model, &held, &guess, StaticsOptions::default())?;
        let rail = RailDisturbance::new(
            model,
            held.clone(),
            paper::DISTURBANCE_TORQUE_AMPLITUDE,
            paper::DISTURBANCE_FORCE_AMPLITUDE,
            paper::EXCITATION_FREQUENCY_HZ,
        )?;
        let acc = output3(model, "cabin_acceleration")?;
        let velocity = vec![0.0; rest.minimal.len()];
        Ok(LoopSetup {
            base: rail,
            held,
            start: (rest.minimal, velocity),
            layout: ActuatorLayout::spatial(model)?,
            acceleration_outputs: (acc, Some(acc + 1), acc + 2),
            travel: None,
        })
    }
}

/// Run the chapter-5 scenario on the planar `model` with `controller` (`None`: passive).
pub fn simulate_controlled<M: Multibody + ?Sized>(
    model: &M,
    controller: Option<DiscreteLti>,
    options: &ControlOptions,
) -> Result<ControlTrajectory, PtsError> {
    let setup = LoopSetup::chapter5_planar(model)?;
    simulate_loop(model, setup, controller, options, |_, _| Ok(()))
}

/// Run the chapter-5 scenario on the spatial `model` with `controller` (`None`: passive),
/// the controller designed on the planar model: its commands go to the pairs, its
/// measurements are the spatial cabin's in-plane accelerations ([`LoopSetup::chapter5_spatial`]).
pub fn simulate_controlled_spatial<M: Multibody + ?Sized>(
    model: &M,
    controller: Option<DiscreteLti>,
    options: &ControlOptions,
) -> Result<ControlTrajectory, PtsError> {
    let setup = LoopSetup::chapter5_spatial(model)?;
    simulate_loop(model, setup, controller, options, |_, _| Ok(()))
}

/// Run `setup` on `model` with `controller` (`None`: passive, the commands stay at the
/// static share), calling `observe(t, outputs)` with the model's outputs at every sample.
pub fn simulate_loop<M: Multibody + ?Sized, E: Excitation>(
    model: &M,
    setup: LoopSetup<E>,
    mut controller: Option<DiscreteLti>,
    options: &ControlOptions,
    mut observe: impl FnMut(f64, &[f64]) -> Result<(), PtsError>,
) -> Result<ControlTrajectory, PtsError> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(options.t_end) || !positive(options.period_s) {
        return Err(PtsError::Usage(format!(
            "need a positive end time and controller period, got {} s and {} s",
            options.t_end, options.period_s
        )));
    }
    if options.t_end / options.period_s > 1e7 {
        return Err(PtsError::Usage(
            "at most 10^7 controller samples".to_owned(),
        ));
    }
    if !(options.noise_std.is_finite() && options.noise_std >= 0.0) {
        return Err(PtsError::Usage(format!(
            "the sensor noise must be ≥ 0, got {}",
            options.noise_std
        )));
    }
    if let Some(k) = &controller
        && (k.period_s - options.period_s).abs() > 1e-12 * options.period_s
    {
        return Err(PtsError::Usage(format!(
            "the controller was designed for {} s, the run samples at {} s",
            k.period_s, options.period_s
        )));
    }
    let started = Instant::now();
    let LoopSetup {
        base,
        held,
        start,
        layout,
        acceleration_outputs: (acc_x, acc_y, acc_z),
        travel,
    } = setup;
    let excitation = ActiveExcitation::new(base, &layout, options.actuator, &held)?;
    let commands = excitation.commands();
    let share = excitation.initial_forces();
    let forces_at = 2 * start.0.len() + excitation.force_offset();
    let parts = excitation.part_count();
    let torque = input_index(model, "T_d")?;
    let mut system = PartitionedSystem::new(model, excitation)?;
    let mut x = system.initial_state(&start.0, &start.1)?;
    let mut dopri = DormandPrince::new(
        system.dimension(),
        DormandPrinceOptions::with_tolerances(
            options.relative_tolerance,
            options.absolute_tolerance,
        ),
    );
    let mut sensor = Accelerometer::new(options.noise_std, options.seed);
    let mut outputs = vec![0.0; model.dimensions().outputs];
    let mut closing = vec![0.0; model.dimensions().constraints];
    let steps = (options.t_end / options.period_s + 1e-9).floor() as usize;
    let mut samples = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let t = k as f64 * options.period_s;
        system.outputs(t, &x, &mut outputs)?;
        model.closing_conditions(system.closure().open_coordinates(), &mut closing)?;
        observe(t, &outputs)?;
        let a = [outputs[acc_x], outputs[acc_z]];
        let (planned, factor) = match &travel {
            Some(p) => {
                let a_ref = (p.acceleration)(t);
                (a_ref, (p.g + a_ref) / p.g)
            }
            None => (0.0, 1.0),
        };
        let measured = sensor.measure(a);
        let feedforward = [share[0] * factor, share[1] * factor];
        let command = match controller.as_mut() {
            Some(law) => {
                // The offsets are clamped to what the actuators will follow (the pair's
                // limits around the feedforward), so that a law with a saturation gain
                // propagates the command the actuators really get.
                let lower = feedforward.map(|f| options.actuator.force_min_n - f);
                let upper = feedforward.map(|f| options.actuator.force_max_n - f);
                let offset =
                    law.update_limited(&[measured[0], measured[1] - planned], &lower, &upper);
                [feedforward[0] + offset[0], feedforward[1] + offset[1]]
            }
            None => feedforward,
        };
        if command.iter().any(|c| !c.is_finite()) {
            return Err(PtsError::Usage(format!(
                "the controller commanded {command:?} N at t = {t} s"
            )));
        }
        commands.set(command);
        let forces = system
            .excitation()
            .planar_forces(&x[forces_at..forces_at + parts]);
        samples.push(ControlSample {
            t,
            cabin_acceleration: a,
            lateral_acceleration: acc_y.map_or(0.0, |i| outputs[i]),
            planned_acceleration: planned,
            measured,
            forces,
            commands: command,
            disturbance_torque: system.inputs()[torque],
            closing_residual: closing.iter().fold(0.0, |m: f64, v| m.max(v.abs())),
        });
        if k == steps {
            break;
        }
        let t_next = (k + 1) as f64 * options.period_s;
        dopri.integrate(&mut system, t, &mut x, t_next, options.period_s, |_, _| {
            Ok(())
        })?;
    }
    Ok(ControlTrajectory {
        samples,
        wall_s: started.elapsed().as_secs_f64(),
    })
}
