//! The closed loop on the nonlinear planar model: the chapter-5 run with the actuator lags as
//! extra states and a sampled controller.
//!
//! At each sample `t_k = k T`: the accelerometer reads the cabin CoG acceleration of the
//! current state (it depends on the actuator forces, which are states), the controller turns
//! it into command offsets (computation time neglected), the commands (static share + offset)
//! are held over `[t_k, t_{k+1})`, and DoPri5 integrates that segment. Integration restarts at
//! every sample because the held command jumps there. Without a controller the commands stay
//! at the static share and the run is the passive scenario.

use std::time::Instant;

use mbs_runtime::{
    DormandPrince, DormandPrinceOptions, Multibody, OdeSystem, PartitionedSystem, Partitioning,
};

use super::actuator::ActuatorParameters;
use super::plant::ActiveExcitation;
use super::sensor::Accelerometer;
use super::state_space::DiscreteLti;
use crate::error::PtsError;
use crate::scenario::{RailDisturbance, input_index};
use crate::simulation::{eq4_equilibrium, output_index};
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
    /// True cabin CoG acceleration `[a_x, a_z]` (m/s²).
    pub cabin_acceleration: [f64; 2],
    /// Measured acceleration (m/s²).
    pub measured: [f64; 2],
    /// Actuator forces `[F_A1, F_A2]` (N).
    pub forces: [f64; 2],
    /// Force commands held from this sample on (N).
    pub commands: [f64; 2],
    /// Disturbance torque `T_d` (N m).
    pub disturbance_torque: f64,
}

impl ControlSample {
    /// `|a|` (mg).
    pub fn abs_acc_mg(&self) -> f64 {
        self.cabin_acceleration[0].hypot(self.cabin_acceleration[1]) / crate::summary::MILLI_G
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

/// Run the chapter-5 scenario on `model` with `controller` (`None`: passive).
pub fn simulate_controlled<M: Multibody + ?Sized>(
    model: &M,
    mut controller: Option<DiscreteLti>,
    options: &ControlOptions,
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
    let start = eq4_equilibrium(model)?;
    let excitation =
        ActiveExcitation::new(model, RailDisturbance::paper(model)?, options.actuator)?;
    let commands = excitation.commands();
    let share = excitation.initial_forces();
    let forces_at = 2 * start.minimal.len() + excitation.force_offset();
    let torque = input_index(model, "T_d")?;
    let acc = output_index(model, "cabin_acceleration")?;
    let mut system = PartitionedSystem::with_closure(model, excitation, Partitioning::new(model)?)?;
    let rest = vec![0.0; start.minimal.len()];
    let mut x = system.initial_state(&start.minimal, &rest)?;
    let mut dopri = DormandPrince::new(
        system.dimension(),
        DormandPrinceOptions::with_tolerances(
            options.relative_tolerance,
            options.absolute_tolerance,
        ),
    );
    let mut sensor = Accelerometer::new(options.noise_std, options.seed);
    let mut outputs = vec![0.0; model.dimensions().outputs];
    let steps = (options.t_end / options.period_s + 1e-9).floor() as usize;
    let mut samples = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let t = k as f64 * options.period_s;
        system.outputs(t, &x, &mut outputs)?;
        let a = [outputs[acc], outputs[acc + 1]];
        let measured = sensor.measure(a);
        let command = match controller.as_mut() {
            Some(law) => {
                let offset = law.update(&measured);
                [share[0] + offset[0], share[1] + offset[1]]
            }
            None => share,
        };
        if command.iter().any(|c| !c.is_finite()) {
            return Err(PtsError::Usage(format!(
                "the controller commanded {command:?} N at t = {t} s"
            )));
        }
        commands.set(command);
        samples.push(ControlSample {
            t,
            cabin_acceleration: a,
            measured,
            forces: [x[forces_at], x[forces_at + 1]],
            commands: command,
            disturbance_torque: system.inputs()[torque],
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
