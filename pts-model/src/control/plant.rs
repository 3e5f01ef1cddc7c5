//! The chapter-5 rail disturbance with the two actuator forces as extra states, as one
//! [`Excitation`]: extra states `[rail filter (3), F_A1, F_A2]` (filter units, N).
//!
//! The force commands are held (zero-order hold) in a shared cell that the sampled controller
//! writes between integration segments: the `Excitation` trait is evaluated through `&self`
//! inside the integrator, and the command is piecewise constant in time, so the integrator
//! never sees it change inside a step.

use std::cell::Cell;
use std::rc::Rc;

use mbs_runtime::{Excitation, Multibody};

use super::actuator::ActuatorParameters;
use crate::error::PtsError;
use crate::scenario::{RailDisturbance, input_index};

/// The held force commands `[F_c1, F_c2]` (N).
pub type Commands = Rc<Cell<[f64; 2]>>;

/// Rail disturbance + actuator lags.
#[derive(Clone, Debug)]
pub struct ActiveExcitation {
    rail: RailDisturbance,
    actuator: ActuatorParameters,
    inputs: [usize; 2],
    rail_states: usize,
    commands: Commands,
    initial_forces: [f64; 2],
}

impl ActiveExcitation {
    /// `rail` on `model`, the actuators on the inputs `F_A1`, `F_A2`, starting at the held
    /// values of those inputs (the static share) with the command there too.
    pub fn new<M: Multibody + ?Sized>(
        model: &M,
        rail: RailDisturbance,
        actuator: ActuatorParameters,
    ) -> Result<Self, PtsError> {
        actuator.check()?;
        let inputs = [input_index(model, "F_A1")?, input_index(model, "F_A2")?];
        let held = rail.held_inputs();
        let initial_forces = [held[inputs[0]], held[inputs[1]]];
        let rail_states = rail.extra_states();
        Ok(ActiveExcitation {
            rail,
            actuator,
            inputs,
            rail_states,
            commands: Rc::new(Cell::new(initial_forces)),
            initial_forces,
        })
    }

    /// The shared command cell.
    pub fn commands(&self) -> Commands {
        Rc::clone(&self.commands)
    }

    /// The static share the actuators start at (N).
    pub fn initial_forces(&self) -> [f64; 2] {
        self.initial_forces
    }

    /// Offset of the actuator forces in the extra states.
    pub fn force_offset(&self) -> usize {
        self.rail_states
    }

    /// The rail disturbance.
    pub fn rail(&self) -> &RailDisturbance {
        &self.rail
    }
}

impl Excitation for ActiveExcitation {
    fn extra_states(&self) -> usize {
        self.rail_states + 2
    }

    fn initial_extra_states(&self, extra: &mut [f64]) {
        self.rail
            .initial_extra_states(&mut extra[..self.rail_states]);
        extra[self.rail_states..].copy_from_slice(&self.initial_forces);
    }

    fn inputs(&self, t: f64, y: &[f64], yd: &[f64], extra: &[f64], u: &mut [f64]) {
        self.rail.inputs(t, y, yd, &extra[..self.rail_states], u);
        u[self.inputs[0]] = extra[self.rail_states];
        u[self.inputs[1]] = extra[self.rail_states + 1];
    }

    fn extra_derivatives(
        &self,
        t: f64,
        y: &[f64],
        yd: &[f64],
        extra: &[f64],
        u: &[f64],
        dx: &mut [f64],
    ) {
        let r = self.rail_states;
        self.rail
            .extra_derivatives(t, y, yd, &extra[..r], u, &mut dx[..r]);
        let commands = self.commands.get();
        for i in 0..2 {
            dx[r + i] = self.actuator.force_rate(extra[r + i], commands[i]);
        }
    }
}
