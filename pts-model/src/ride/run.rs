//! The integration of a ride and of a constant-speed run, their samples and the comfort
//! figures per axis.
//!
//! The figures are taken over every accepted integrator step ([`StepFigures`]), not from the
//! output samples, so they do not depend on `rate_hz`: per world axis the peak and the RMS of
//! the cabin CoG's acceleration, the vertical one with the travel profile's acceleration
//! `a_ref` taken out (what the passengers feel as vibration rather than as the planned
//! acceleration). The samples carry the CSV, the figures' curves, the harmonic amplitudes of
//! the sweep and the closing residual.

use mbs_runtime::{
    Excitation, Method, Multibody, OdeSystem, PartitionedSystem, RuntimeError, StaticsOptions,
    equilibrium, integrate_sampled_with_steps,
};
use serde::Serialize;

use crate::error::PtsError;
use crate::model3d::{input, output3};
use crate::simulation::reference_minimal;
use crate::summary::MILLI_G;

use super::inputs::RideInputs;
use super::profile::TravelProfile;
use super::step_figures::StepFigures;

/// One sample of a ride.
#[derive(Clone, Debug, PartialEq)]
pub struct RideSample {
    /// Time (s).
    pub t: f64,
    /// Travel: the sledge seat's height `z` (m) and speed (m/s).
    pub travel: (f64, f64),
    /// The profile's set point: height (m), speed (m/s), acceleration (m/s²).
    pub set_point: (f64, f64, f64),
    /// Cabin CoG acceleration `[a_x, a_y, a_z]` (m/s², world).
    pub cabin_acceleration: [f64; 3],
    /// The sledge seat's velocity across the travel `[v_x, v_y]` (m/s, world): what the guide
    /// shoes feel of the rails.
    pub sledge_lateral_velocity: [f64; 2],
    /// `max |c(y^b)|` (m).
    pub closing_residual: f64,
}

/// Comfort figures of one axis (mg).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AxisComfort {
    /// `x`, `y` or `z` (z: with the profile's acceleration taken out).
    pub axis: String,
    /// Peak `|a|` (mg).
    pub peak_mg: f64,
    /// RMS (mg).
    pub rms_mg: f64,
}

/// The summary of a ride.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RideSummary {
    /// Ride height (m), reached height (m), duration (s), peak speed of the profile (m/s).
    pub height_m: f64,
    /// Where the sledge ends (m).
    pub final_height_m: f64,
    /// Duration of the profile (s).
    pub duration_s: f64,
    /// Peak speed of the profile (m/s).
    pub peak_speed_m_s: f64,
    /// Comfort figures per axis, over every accepted integrator step.
    pub axes: Vec<AxisComfort>,
    /// Largest closing residual over the samples (m).
    pub max_closing_residual_m: f64,
}

/// Integration settings of a ride.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RideOptions {
    /// Output rate (Hz) of the samples (the comfort figures do not depend on it).
    pub rate_hz: f64,
    /// Relative and absolute tolerances.
    pub tolerances: (f64, f64),
    /// Time after the profile's end that is simulated too (s).
    pub settle_s: f64,
}

impl Default for RideOptions {
    /// 1 kHz, rtol 1e-8, atol 1e-10, 1 s of settling.
    fn default() -> Self {
        RideOptions {
            rate_hz: 1000.0,
            tolerances: (1e-8, 1e-10),
            settle_s: 1.0,
        }
    }
}

/// Simulate `model` along `profile`: from the equilibrium at the start, `t = 0 …
/// duration + settle`. Returns the samples and the summary.
pub fn ride<M: Multibody + ?Sized>(
    model: &M,
    profile: TravelProfile,
    options: &RideOptions,
) -> Result<(Vec<RideSample>, RideSummary), PtsError> {
    let excitation = RideInputs::new(model, profile.clone())?;
    let t_end = profile.duration() + options.settle_s;
    let (samples, axes) = integrate(model, excitation, None, t_end, 0.0, options, |t| {
        let s = profile.at(t);
        (s.position, s.speed, s.acceleration)
    })?;
    let summary = RideSummary {
        height_m: profile.at(t_end).position,
        final_height_m: samples.last().map_or(0.0, |s| s.travel.0),
        duration_s: profile.duration(),
        peak_speed_m_s: profile.peak_speed(),
        axes,
        max_closing_residual_m: samples
            .iter()
            .fold(0.0, |m: f64, s| m.max(s.closing_residual)),
    };
    Ok((samples, summary))
}

/// The figures of a constant-speed run over its window.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConstantSpeedResponse {
    /// Peak and RMS per axis (mg), over every accepted step of the window.
    pub axes: Vec<AxisComfort>,
    /// Amplitude of the cabin's `[a_x, a_y, a_z]` at the excitation frequency (mg), by a
    /// Hann-windowed Fourier coefficient: the forced response, with the start transient's free
    /// oscillations at the modes' own frequencies suppressed (they leak by less than 1 % once
    /// they lie three frequency bins `1/window` away).
    pub harmonic_mg: [f64; 3],
}

/// Amplitude (same unit as the values) of the component at `frequency_hz` of the samples
/// `(t, value)`, Hann-windowed: `|Σ w v e^{−jωt}| · 2 / Σ w`.
pub fn harmonic_amplitude(samples: &[(f64, f64)], frequency_hz: f64) -> f64 {
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
        return 0.0;
    };
    let span = last.0 - first.0;
    if span <= 0.0 {
        return 0.0;
    }
    let omega = 2.0 * std::f64::consts::PI * frequency_hz;
    let (mut re, mut im, mut weight) = (0.0, 0.0, 0.0);
    for &(t, v) in samples {
        let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * (t - first.0) / span).cos();
        re += w * v * (omega * t).cos();
        im += w * v * (omega * t).sin();
        weight += w;
    }
    2.0 * re.hypot(im) / weight
}

/// A run at constant speed `speed` (m/s) for `duration` (s): the sledge and the cabin start
/// at that speed in the rest equilibrium, the set point moves with it. Its figures are taken
/// over `t ≥ from` (s), after the start transient; the harmonic amplitude at
/// `excitation_hz` (the rail's `v/λ`).
pub fn constant_speed<M: Multibody + ?Sized>(
    model: &M,
    speed: f64,
    excitation_hz: f64,
    duration: f64,
    from: f64,
    options: &RideOptions,
) -> Result<ConstantSpeedResponse, PtsError> {
    let (samples, axes) = constant_speed_run(model, speed, duration, from, options)?;
    let after: Vec<RideSample> = samples.into_iter().filter(|s| s.t >= from).collect();
    let harmonic = |k: usize| {
        let series: Vec<(f64, f64)> = after
            .iter()
            .map(|s| (s.t, s.cabin_acceleration[k] / MILLI_G))
            .collect();
        harmonic_amplitude(&series, excitation_hz)
    };
    Ok(ConstantSpeedResponse {
        axes,
        harmonic_mg: [harmonic(0), harmonic(1), harmonic(2)],
    })
}

/// The samples of a run at constant speed `speed` (m/s) for `duration` (s), as
/// [`constant_speed`] integrates it, and its comfort figures over `t ≥ from` (s).
pub fn constant_speed_run<M: Multibody + ?Sized>(
    model: &M,
    speed: f64,
    duration: f64,
    from: f64,
    options: &RideOptions,
) -> Result<(Vec<RideSample>, Vec<AxisComfort>), PtsError> {
    if !(speed.is_finite() && speed > 0.0) {
        return Err(PtsError::Usage(format!(
            "the speed must be positive, got {speed} m/s"
        )));
    }
    // A profile that is never used beyond its first instant: the inputs are overridden below.
    let profile = TravelProfile::new(1.0, 1.0, 1.0, 1.0)?;
    let mut excitation = RideInputs::new(model, profile)?;
    excitation.set_constant_speed(speed);
    integrate(
        model,
        excitation,
        Some(speed),
        duration,
        from,
        options,
        |t| (speed * t, speed, 0.0),
    )
}

/// Integrate from the rest equilibrium (moving at `moving` m/s if given) to `t_end` (s): the
/// samples at `rate_hz`, and the comfort figures over every accepted step at `t ≥ from` (s).
fn integrate<M: Multibody + ?Sized>(
    model: &M,
    excitation: RideInputs,
    moving: Option<f64>,
    t_end: f64,
    from: f64,
    options: &RideOptions,
    set_point: impl Fn(f64) -> (f64, f64, f64),
) -> Result<(Vec<RideSample>, Vec<AxisComfort>), PtsError> {
    let dims = model.dimensions();
    let mut u0 = vec![0.0; dims.inputs];
    excitation.inputs(0.0, &[], &[], &[], &mut u0);
    let guess = reference_minimal(model)?;
    let rest = equilibrium(model, &u0, &guess, StaticsOptions::default())?;
    let mut v0 = vec![0.0; rest.minimal.len()];
    if let Some(speed) = moving {
        // Everything moves up at `speed`: the absolute z of sledge and cabin; the frame's
        // coordinates are relative to the sledge.
        let minimal: Vec<usize> = (0..dims.open_coordinates)
            .filter(|&i| model.is_minimal(i))
            .collect();
        for (k, &i) in minimal.iter().enumerate() {
            if matches!(model.coordinate_name(i), "z_s" | "z_c") {
                v0[k] = speed;
            }
        }
    }
    let acceleration = output3(model, "cabin_acceleration")?;
    let travel = output3(model, "sledge_position")?;
    let travel_speed = output3(model, "sledge_velocity")?;
    let _ = input(model, "F_m")?;
    let mut system = PartitionedSystem::new(model, excitation)?;
    let mut x = system.initial_state(&rest.minimal, &v0)?;
    let n = x.len();
    let mut outputs = vec![0.0; dims.outputs];
    // The comfort channels at a state of the run: the cabin's a_x, a_y, a_z − a_ref (m/s²);
    // the system's outputs close the loops there.
    let channels = |system: &mut PartitionedSystem<'_, M, RideInputs>,
                    t: f64,
                    state: &[f64],
                    outputs: &mut [f64]|
     -> Result<[f64; 3], RuntimeError> {
        system.outputs(t, state, outputs)?;
        Ok([
            outputs[acceleration],
            outputs[acceleration + 1],
            outputs[acceleration + 2] - set_point(t).2,
        ])
    };
    let a0 = channels(&mut system, 0.0, &x, &mut outputs)?;
    let mut figures = StepFigures::new(0.0, a0, from);
    // Every accepted step: the channels on its dense output, projected onto the loops.
    let mut point = vec![0.0; n];
    let mut step_outputs = vec![0.0; dims.outputs];
    let mut figures_hook = |system: &mut PartitionedSystem<'_, M, RideInputs>,
                            t_new: f64,
                            dense: &dyn Fn(f64, &mut [f64])|
     -> Result<(), RuntimeError> {
        figures.step(t_new, |t| {
            dense(t, &mut point);
            system.project(t, &mut point)?;
            channels(system, t, &point, &mut step_outputs)
        })
    };
    let mut times = Vec::new();
    let mut states = Vec::new();
    integrate_sampled_with_steps(
        Method::Auto,
        &mut system,
        0.0,
        &mut x,
        t_end,
        1.0 / options.rate_hz,
        options.tolerances.0,
        options.tolerances.1,
        |t, state: &[f64]| {
            times.push(t);
            states.extend_from_slice(state);
            Ok(())
        },
        &mut figures_hook,
    )?;
    let mut c = vec![0.0; dims.constraints];
    let mut samples = Vec::with_capacity(times.len());
    for (&t, state) in times.iter().zip(states.chunks_exact(n)) {
        system.outputs(t, state, &mut outputs)?;
        let open = system.closure().open_coordinates().to_vec();
        model.closing_conditions(&open, &mut c)?;
        samples.push(RideSample {
            t,
            travel: (outputs[travel + 2], outputs[travel_speed + 2]),
            set_point: set_point(t),
            cabin_acceleration: [
                outputs[acceleration],
                outputs[acceleration + 1],
                outputs[acceleration + 2],
            ],
            sledge_lateral_velocity: [outputs[travel_speed], outputs[travel_speed + 1]],
            closing_residual: c.iter().fold(0.0, |m: f64, v| m.max(v.abs())),
        });
    }
    Ok((samples, figures.figures()))
}

/// Peak and RMS per axis over `samples` (mg), the vertical one relative to the set point's
/// acceleration; `offset` is subtracted from every horizontal value (0 for a ride). From the
/// samples alone: the controlled ride's samples are its 1 kHz controller ticks, while an
/// uncontrolled ride takes its figures over every step ([`StepFigures`]).
pub fn axis_comfort(samples: &[RideSample], offset: f64) -> Vec<AxisComfort> {
    ["x", "y", "z"]
        .iter()
        .enumerate()
        .map(|(k, axis)| {
            let values: Vec<f64> = samples
                .iter()
                .map(|s| {
                    if k == 2 {
                        s.cabin_acceleration[2] - s.set_point.2
                    } else {
                        s.cabin_acceleration[k] - offset
                    }
                })
                .collect();
            let peak = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let rms =
                (values.iter().map(|v| v * v).sum::<f64>() / values.len().max(1) as f64).sqrt();
            AxisComfort {
                axis: (*axis).to_owned(),
                peak_mg: peak / MILLI_G,
                rms_mg: rms / MILLI_G,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::harmonic_amplitude;

    #[test]
    fn harmonic_amplitude_finds_a_sine_and_ignores_one_three_bins_away() {
        let f = 2.0;
        let samples: Vec<(f64, f64)> = (0..4001)
            .map(|i| {
                let t = 1.0 + i as f64 * 1e-3;
                let w = 2.0 * std::f64::consts::PI;
                (
                    t,
                    3.0 * (w * f * t + 0.4).sin() + 5.0 * (w * (f + 0.75) * t).sin(),
                )
            })
            .collect();
        // 4 s window: 0.75 Hz is three bins; Hann leakage there is below 1e-2 of 5.
        let a = harmonic_amplitude(&samples, f);
        assert!((a - 3.0).abs() < 0.05, "{a}");
    }
}
