//! The controller on a ride of the spatial model (`pts ride --model 3d --controller …`): the
//! jerk-limited travel of `ride::inputs` over wavy, jointed rails with motor ripple, the
//! actuators as lags driven by the sampled controller (designed on the planar model, as in
//! the chapter-5 runs), and the figures per axis for the passive and the active ride.
//!
//! What differs from the chapter-5 loop ([`super::simulation::LoopSetup::chapter5_spatial`]):
//! - the actuators' static share follows the travel, `F (g + a_ref)/g` (as the passive ride
//!   does), and the controller's command offsets come on top;
//! - the controller sees `[a_x, a_z − a_ref]`: the planned acceleration of the travel is a
//!   signal the drive knows, not a vibration to cancel;
//! - the excitation is the rails' waviness at `v/λ` (not 1 Hz), entering through the guides.
//!   What the controller does with it is the caller's choice of its internal model
//!   (`pts ride` tunes the LQG's resonators to the constant-speed frequency `v_max/λ`).
//!
//! Both rides (passive: no controller, the commands at the travel-scaled static share) run in
//! the same closed-loop simulation, so the controller is the only difference between them.

use mbs_runtime::{Excitation, Multibody, StaticsOptions, equilibrium};
use serde::Serialize;

use super::plant::ActuatorLayout;
use super::simulation::{
    ControlOptions, ControlTrajectory, LoopSetup, PlannedTravel, simulate_loop,
};
use super::state_space::DiscreteLti;
use crate::error::PtsError;
use crate::model3d::{output3, parameter};
use crate::ride::inputs::RideInputs;
use crate::ride::profile::TravelProfile;
use crate::ride::run::{AxisComfort, RideSample, axis_comfort};
use crate::ride_quality::peak_to_peak::peak_to_peak;
use crate::ride_quality::weighting::{DigitalWeighting, Weighting};
use crate::simulation::reference_minimal;
use crate::summary::MILLI_G;

/// ISO 18738-1 figures of one axis over the whole ride (mg): the acceleration weighted
/// (x, y horizontal: W_d; z vertical, relative to `a_ref`: W_k), then its peak-to-peak values.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AxisIso {
    /// `x`, `y` or `z`.
    pub axis: String,
    /// `W_d` or `W_k`.
    pub weighting: &'static str,
    /// Maximum peak-to-peak of the weighted acceleration (mg); `None`: no complete pair.
    pub max_peak_to_peak_mg: Option<f64>,
    /// A95 peak-to-peak of the weighted acceleration (mg).
    pub a95_peak_to_peak_mg: Option<f64>,
}

/// One ride in the closed-loop simulation.
#[derive(Clone, Debug)]
pub struct ControlledRide {
    /// The closed-loop samples.
    pub trajectory: ControlTrajectory,
    /// The same samples as ride samples (travel, set point, three acceleration components).
    pub samples: Vec<RideSample>,
}

impl ControlledRide {
    /// Peak and RMS per axis over the whole ride (mg), `z` relative to `a_ref`.
    pub fn axes(&self) -> Vec<AxisComfort> {
        axis_comfort(&self.samples, 0.0)
    }

    /// The ISO 18738-1 figures per axis over the whole ride.
    pub fn iso_18738_1(&self) -> Result<Vec<AxisIso>, PtsError> {
        let times: Vec<f64> = self.samples.iter().map(|s| s.t).collect();
        let (Some(&first), Some(&last)) = (times.first(), times.last()) else {
            return Ok(Vec::new());
        };
        let rate = (times.len() - 1) as f64 / (last - first);
        [
            ("x", Weighting::Wd),
            ("y", Weighting::Wd),
            ("z", Weighting::Wk),
        ]
        .iter()
        .enumerate()
        .map(|(k, &(axis, weighting))| {
            let values: Vec<f64> = self
                .samples
                .iter()
                .map(|s| s.cabin_acceleration[k] - if k == 2 { s.set_point.2 } else { 0.0 })
                .collect();
            let weighted = DigitalWeighting::filter(weighting, rate, &values)?;
            let pp = peak_to_peak(&times, &weighted, first..=last);
            Ok(AxisIso {
                axis: axis.to_owned(),
                weighting: weighting.name(),
                max_peak_to_peak_mg: pp.map(|p| p.maximum / MILLI_G),
                a95_peak_to_peak_mg: pp.map(|p| p.a95 / MILLI_G),
            })
        })
        .collect()
    }
}

/// Ride `model` (spatial, rail parameters set) along `profile` with `controller` (`None`:
/// passive) from rest at the start, for the profile's duration plus `settle_s` (s), sampled
/// at the controller period of `options` (its `t_end` is replaced).
pub fn ride_controlled<M: Multibody + ?Sized>(
    model: &M,
    profile: &TravelProfile,
    controller: Option<DiscreteLti>,
    settle_s: f64,
    options: &ControlOptions,
) -> Result<ControlledRide, PtsError> {
    if !(settle_s.is_finite() && settle_s >= 0.0) {
        return Err(PtsError::Usage(format!(
            "the settling time must be ≥ 0, got {settle_s} s"
        )));
    }
    let base = RideInputs::new(model, profile.clone())?;
    let dims = model.dimensions();
    let mut held = vec![0.0; dims.inputs];
    base.inputs(0.0, &[], &[], &[], &mut held);
    let guess = reference_minimal(model)?;
    let rest = equilibrium(model, &held, &guess, StaticsOptions::default())?;
    let acc = output3(model, "cabin_acceleration")?;
    let position = output3(model, "sledge_position")?;
    let speed = output3(model, "sledge_velocity")?;
    let planned = profile.clone();
    let velocity = vec![0.0; rest.minimal.len()];
    let setup = LoopSetup {
        base,
        held,
        start: (rest.minimal, velocity),
        layout: ActuatorLayout::spatial(model)?,
        acceleration_outputs: (acc, Some(acc + 1), acc + 2),
        travel: Some(PlannedTravel {
            acceleration: Box::new(move |t| planned.at(t).acceleration),
            g: parameter(model, "g")?,
        }),
    };
    let t_end = profile.duration() + settle_s;
    let mut travel = Vec::new();
    let trajectory = simulate_loop(
        model,
        setup,
        controller,
        &ControlOptions { t_end, ..*options },
        |_, outputs| {
            travel.push((
                (outputs[position + 2], outputs[speed + 2]),
                [outputs[speed], outputs[speed + 1]],
            ));
            Ok(())
        },
    )?;
    let samples = trajectory
        .samples
        .iter()
        .zip(&travel)
        .map(|(s, &(travel, sledge_lateral_velocity))| {
            let p = profile.at(s.t);
            RideSample {
                t: s.t,
                travel,
                set_point: (p.position, p.speed, p.acceleration),
                cabin_acceleration: [
                    s.cabin_acceleration[0],
                    s.lateral_acceleration,
                    s.cabin_acceleration[1],
                ],
                sledge_lateral_velocity,
                closing_residual: s.closing_residual,
            }
        })
        .collect();
    Ok(ControlledRide {
        trajectory,
        samples,
    })
}
