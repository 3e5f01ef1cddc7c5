//! A base excitation (the chapter-5 rail disturbance, or a ride's inputs) with the actuator
//! forces as extra states, as one [`Excitation`]: extra states `[base states, actuator part
//! forces]` (base units, N).
//!
//! # Planar actuators and their parts
//! The controller is designed on the planar model, whose two actuators `F_A1` (rear) and
//! `F_A2` (front) it commands. In a simulation model each planar actuator is one or more
//! *parts* ([`ActuatorLayout`]): on the planar model the actuator itself, on the spatial model
//! (`MODEL3D.md`, "Why four actuators") the pair `F_A1a`, `F_A1b` (resp. `F_A2a`, `F_A2b`)
//! side by side at `y = ±a_y`. A planar command `F_ci` is split evenly over the `n` parts of
//! its pair (`F_ci/n` each, the split of `model3d::reduction::inputs_from_planar`), and each
//! part is a device of its own: its own force lag, with the force and rate limits divided by
//! `n` ([`ActuatorParameters::split`]), so that the pair as a whole has the planar actuator's
//! limits. The planar force the controller's design model knows is the sum over the pair.
//!
//! The planar force commands are held (zero-order hold) in a shared cell that the sampled
//! controller writes between integration segments: the `Excitation` trait is evaluated through
//! `&self` inside the integrator, and the command is piecewise constant in time, so the
//! integrator never sees it change inside a step.

use std::cell::Cell;
use std::rc::Rc;

use mbs_runtime::{Excitation, Multibody};

use super::actuator::ActuatorParameters;
use crate::error::PtsError;
use crate::scenario::input_index;

/// The held planar force commands `[F_c1, F_c2]` (N).
pub type Commands = Rc<Cell<[f64; 2]>>;

/// Per planar actuator (`F_A1`, `F_A2`), the model inputs of its parts.
#[derive(Clone, Debug, PartialEq)]
pub struct ActuatorLayout {
    parts: [Vec<usize>; 2],
}

impl ActuatorLayout {
    /// The planar model: `F_A1`, `F_A2` are the actuators themselves.
    pub fn planar<M: Multibody + ?Sized>(model: &M) -> Result<Self, PtsError> {
        Ok(ActuatorLayout {
            parts: [
                vec![input_index(model, "F_A1")?],
                vec![input_index(model, "F_A2")?],
            ],
        })
    }

    /// The spatial model: `F_A1` is the rear pair `F_A1a`, `F_A1b`, `F_A2` the front pair
    /// `F_A2a`, `F_A2b`.
    pub fn spatial<M: Multibody + ?Sized>(model: &M) -> Result<Self, PtsError> {
        let pair = |i: usize| -> Result<Vec<usize>, PtsError> {
            Ok(vec![
                input_index(model, &format!("F_A{i}a"))?,
                input_index(model, &format!("F_A{i}b"))?,
            ])
        };
        Ok(ActuatorLayout {
            parts: [pair(1)?, pair(2)?],
        })
    }

    /// The model inputs of planar actuator `i` (0: `F_A1`, 1: `F_A2`).
    pub fn parts(&self, i: usize) -> &[usize] {
        &self.parts[i]
    }

    /// Number of parts over both planar actuators.
    pub fn count(&self) -> usize {
        self.parts[0].len() + self.parts[1].len()
    }
}

/// One actuator part: its model input, the planar actuator it belongs to, its share of the
/// planar command, its own limits.
#[derive(Clone, Copy, Debug)]
struct Part {
    input: usize,
    planar: usize,
    share: f64,
    actuator: ActuatorParameters,
}

/// A base excitation + the actuator lags.
#[derive(Clone, Debug)]
pub struct ActiveExcitation<E> {
    base: E,
    parts: Vec<Part>,
    base_states: usize,
    commands: Commands,
    initial_part_forces: Vec<f64>,
}

impl<E: Excitation> ActiveExcitation<E> {
    /// `base` with the actuators of `layout` (each planar actuator with `actuator`'s limits,
    /// split over its parts), the parts starting at their values in `held` (one per model
    /// input: the static share) and the planar commands at the sum over each pair.
    pub fn new(
        base: E,
        layout: &ActuatorLayout,
        actuator: ActuatorParameters,
        held: &[f64],
    ) -> Result<Self, PtsError> {
        actuator.check()?;
        let mut parts = Vec::with_capacity(layout.count());
        for planar in 0..2 {
            let inputs = layout.parts(planar);
            let n = inputs.len();
            for &input in inputs {
                if input >= held.len() {
                    return Err(PtsError::Usage(format!(
                        "actuator input {input} outside the {} held inputs",
                        held.len()
                    )));
                }
                parts.push(Part {
                    input,
                    planar,
                    share: 1.0 / n as f64,
                    actuator: actuator.split(n),
                });
            }
        }
        let initial_part_forces: Vec<f64> = parts.iter().map(|p| held[p.input]).collect();
        let base_states = base.extra_states();
        let excitation = ActiveExcitation {
            base,
            parts,
            base_states,
            commands: Rc::new(Cell::new([0.0; 2])),
            initial_part_forces,
        };
        excitation.commands.set(excitation.initial_forces());
        Ok(excitation)
    }

    /// The shared command cell.
    pub fn commands(&self) -> Commands {
        Rc::clone(&self.commands)
    }

    /// The planar forces the actuators start at (N): the static share, summed over each pair.
    pub fn initial_forces(&self) -> [f64; 2] {
        self.planar_forces(&self.initial_part_forces)
    }

    /// The planar forces `[F_A1, F_A2]` (N) of the part forces `part_forces` (N, in the order
    /// of the extra states): the sum over each pair.
    pub fn planar_forces(&self, part_forces: &[f64]) -> [f64; 2] {
        let mut f = [0.0; 2];
        for (p, v) in self.parts.iter().zip(part_forces) {
            f[p.planar] += v;
        }
        f
    }

    /// Offset of the actuator part forces in the extra states.
    pub fn force_offset(&self) -> usize {
        self.base_states
    }

    /// Number of actuator parts (force states).
    pub fn part_count(&self) -> usize {
        self.parts.len()
    }

    /// The base excitation.
    pub fn base(&self) -> &E {
        &self.base
    }
}

impl<E: Excitation> Excitation for ActiveExcitation<E> {
    fn extra_states(&self) -> usize {
        self.base_states + self.parts.len()
    }

    fn initial_extra_states(&self, extra: &mut [f64]) {
        self.base
            .initial_extra_states(&mut extra[..self.base_states]);
        extra[self.base_states..].copy_from_slice(&self.initial_part_forces);
    }

    fn inputs(&self, t: f64, y: &[f64], yd: &[f64], extra: &[f64], u: &mut [f64]) {
        let r = self.base_states;
        self.base.inputs(t, y, yd, &extra[..r], u);
        for (k, p) in self.parts.iter().enumerate() {
            u[p.input] = extra[r + k];
        }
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
        let r = self.base_states;
        self.base
            .extra_derivatives(t, y, yd, &extra[..r], u, &mut dx[..r]);
        let commands = self.commands.get();
        for (k, p) in self.parts.iter().enumerate() {
            dx[r + k] = p
                .actuator
                .force_rate(extra[r + k], commands[p.planar] * p.share);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model3d::Pts3dModel;
    use crate::scenario::RailDisturbance;

    #[test]
    fn a_spatial_pair_splits_the_command_and_sums_to_the_planar_force() {
        let model = Pts3dModel::new();
        let layout = ActuatorLayout::spatial(&model).unwrap();
        assert_eq!(layout.count(), 4);
        let mut held = vec![0.0; model.dimensions().inputs];
        for (k, &i) in layout.parts(0).iter().chain(layout.parts(1)).enumerate() {
            held[i] = 2500.0 + k as f64;
        }
        let rail = RailDisturbance::new(&model, held.clone(), 0.0, 0.0, 1.0).unwrap();
        let e = ActiveExcitation::new(rail, &layout, ActuatorParameters::default(), &held).unwrap();
        assert_eq!(e.initial_forces(), [5001.0, 5005.0]);
        assert_eq!(e.commands().get(), [5001.0, 5005.0]);
        // Command 6000 N on the rear pair: each half aims at 3000 N through the 20 Hz lag
        // (τ = 1/(40π) s), with a half's rate limit of 125 kN/s.
        e.commands().set([6000.0, 5005.0]);
        let r = e.force_offset();
        let mut extra = vec![0.0; e.extra_states()];
        e.initial_extra_states(&mut extra);
        assert_eq!(&extra[r..], &[2500.0, 2501.0, 2502.0, 2503.0]);
        let mut dx = vec![0.0; extra.len()];
        let u = vec![0.0; held.len()];
        e.extra_derivatives(0.0, &[], &[], &extra, &u, &mut dx);
        let tau = 1.0 / (40.0 * std::f64::consts::PI);
        assert!((dx[r] - 500.0 / tau).abs() < 1e-9, "{}", dx[r]);
        assert!((dx[r + 1] - 499.0 / tau).abs() < 1e-9);
        assert!((dx[r + 2] - 0.5 / tau).abs() < 1e-9);
        e.commands().set([1e6, 0.0]);
        e.extra_derivatives(0.0, &[], &[], &extra, &u, &mut dx);
        // Each half saturates at 6 kN, the rate at 125 kN/s.
        assert_eq!(dx[r], 125_000.0);
        assert_eq!(e.planar_forces(&extra[r..]), [5001.0, 5005.0]);
        let mut inputs = vec![0.0; held.len()];
        e.inputs(0.0, &[], &[], &extra, &mut inputs);
        assert_eq!(inputs[layout.parts(1)[1]], 2503.0);
    }
}
