//! The inputs of a ride: the travel set points from the profile, the feedforward thrust
//! `F_m = m_total (g + a_ref)`, and the actuator forces that hold the cabin scaled by
//! `(g + a_ref)/g` (the cabin accelerates with the sledge). The virtual inputs `F_b`, `T_b` and
//! the disturbances `F_d`, `T_d` are zero: the rails excite the sledge through the guides.

use mbs_runtime::{Excitation, Multibody};

use crate::error::PtsError;
use crate::model3d::statics::{holding_inputs, total_weight};
use crate::model3d::{input, parameter};

use super::profile::TravelProfile;

/// The actuator inputs, in spec order.
const ACTUATORS: [&str; 4] = ["F_A1a", "F_A1b", "F_A2a", "F_A2b"];

/// The ride's excitation (no extra states).
#[derive(Clone, Debug)]
pub struct RideInputs {
    profile: TravelProfile,
    base: Vec<f64>,
    actuators: [usize; 4],
    thrust: usize,
    z_ref: usize,
    v_ref: usize,
    total_mass: f64,
    g: f64,
    /// `Some(v)`: the set point moves at constant speed `v` (m/s) from 0, the thrust holds
    /// the weight; the profile is not used.
    constant_speed: Option<f64>,
}

impl RideInputs {
    /// The ride of `model` along `profile`.
    pub fn new<M: Multibody + ?Sized>(model: &M, profile: TravelProfile) -> Result<Self, PtsError> {
        let held = holding_inputs(model)?;
        let mut base = vec![0.0; model.dimensions().inputs];
        let mut actuators = [0; 4];
        for (k, name) in ACTUATORS.iter().enumerate() {
            actuators[k] = input(model, name)?;
            base[actuators[k]] = held
                .get(name)
                .ok_or_else(|| PtsError::Missing(format!("a holding value of `{name}`")))?;
        }
        let g = parameter(model, "g")?;
        Ok(RideInputs {
            profile,
            base,
            actuators,
            thrust: input(model, "F_m")?,
            z_ref: input(model, "z_ref")?,
            v_ref: input(model, "v_ref")?,
            total_mass: total_weight(model)? / g,
            g,
            constant_speed: None,
        })
    }

    /// Follow a set point moving at constant `speed` (m/s) instead of the profile.
    pub fn set_constant_speed(&mut self, speed: f64) {
        self.constant_speed = Some(speed);
    }

    /// The travel profile.
    pub fn profile(&self) -> &TravelProfile {
        &self.profile
    }
}

impl Excitation for RideInputs {
    fn extra_states(&self) -> usize {
        0
    }

    fn inputs(&self, t: f64, _y: &[f64], _yd: &[f64], _extra: &[f64], u: &mut [f64]) {
        let s = match self.constant_speed {
            Some(v) => super::profile::TravelState {
                position: v * t,
                speed: v,
                acceleration: 0.0,
                jerk: 0.0,
            },
            None => self.profile.at(t),
        };
        u.copy_from_slice(&self.base);
        let factor = (self.g + s.acceleration) / self.g;
        for &i in &self.actuators {
            u[i] = self.base[i] * factor;
        }
        u[self.thrust] = self.total_mass * (self.g + s.acceleration);
        u[self.z_ref] = s.position;
        u[self.v_ref] = s.speed;
    }

    fn extra_derivatives(
        &self,
        _t: f64,
        _y: &[f64],
        _yd: &[f64],
        _extra: &[f64],
        _u: &[f64],
        _dx: &mut [f64],
    ) {
    }
}
