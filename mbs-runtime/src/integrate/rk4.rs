//! Classical fixed-step fourth-order Runge–Kutta: the real-time integrator.

use super::{Observer, check_state, fixed_steps};
use crate::error::RuntimeError;
use crate::system::OdeSystem;

/// Fixed-step RK4 with its stage buffers; [`Rk4::step`] allocates nothing.
#[derive(Clone, Debug)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
}

impl Rk4 {
    /// Buffers for a state of length `n`.
    pub fn new(n: usize) -> Self {
        Rk4 {
            k1: vec![0.0; n],
            k2: vec![0.0; n],
            k3: vec![0.0; n],
            k4: vec![0.0; n],
            stage: vec![0.0; n],
        }
    }

    /// Advance `x` from `t` by `h` (s), then project it.
    pub fn step<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        x: &mut [f64],
        h: f64,
    ) -> Result<(), RuntimeError> {
        let n = self.k1.len();
        check_state(x, n)?;
        system.derivative(t, x, &mut self.k1)?;
        for i in 0..n {
            self.stage[i] = x[i] + 0.5 * h * self.k1[i];
        }
        system.derivative(t + 0.5 * h, &self.stage, &mut self.k2)?;
        for i in 0..n {
            self.stage[i] = x[i] + 0.5 * h * self.k2[i];
        }
        system.derivative(t + 0.5 * h, &self.stage, &mut self.k3)?;
        for i in 0..n {
            self.stage[i] = x[i] + h * self.k3[i];
        }
        system.derivative(t + h, &self.stage, &mut self.k4)?;
        for i in 0..n {
            x[i] += h / 6.0 * (self.k1[i] + 2.0 * self.k2[i] + 2.0 * self.k3[i] + self.k4[i]);
        }
        system.project(t + h, x)?;
        Ok(())
    }

    /// Integrate from `t0` to `t_end` in equal steps of about `h`, calling `observer` at `t0`
    /// and after every step; `x` ends at `t_end`.
    pub fn integrate<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        x: &mut [f64],
        t_end: f64,
        h: f64,
        mut observer: impl Observer,
    ) -> Result<(), RuntimeError> {
        let (steps, h) = fixed_steps(t0, t_end, h)?;
        system.project(t0, x)?;
        observer(t0, x)?;
        for i in 0..steps {
            let t = t0 + i as f64 * h;
            self.step(system, t, x, h)?;
            observer(t0 + (i + 1) as f64 * h, x)?;
        }
        Ok(())
    }
}
