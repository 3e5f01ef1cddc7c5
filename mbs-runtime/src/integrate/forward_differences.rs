//! Forward-difference Jacobians `∂f/∂x` of an [`OdeSystem`], shared by the implicit
//! integrators ([`super::Radau5`], [`super::Sdirk3`]) and the stiffness test of
//! [`super::Method::Auto`].
//!
//! # Why the base value is evaluated again
//! A system with an inner iteration, such as a loop closure's Newton solve for the dependent
//! coordinates, returns `f(x)` only to within where that iteration stops. Between two
//! checkpoints [`crate::PartitionedSystem`] starts every iteration from the same anchor, so
//! `f` is one function of `(t, x)` there; but the integrator's stored `f(t, x)` may come from
//! before the anchor was set. So the base value is evaluated here, from the same anchor as the
//! columns: a column whose perturbation leaves the positions unchanged (a velocity) then
//! repeats the base's closure exactly and its difference holds only the perturbation's effect.
//! On the PTS with `k_A = 1e12` N/m one ulp of a dependent stroke is 1.1e-4 N, and a velocity
//! column (increment ~5e-11 m/s near rest) differenced against a base closed from elsewhere
//! had relative errors up to 90.

use nalgebra::DMatrix;

use crate::error::RuntimeError;
use crate::system::OdeSystem;

/// The buffers of one forward-difference Jacobian, allocated once.
#[derive(Clone, Debug)]
pub(crate) struct ForwardDifferences {
    base: Vec<f64>,
    value: Vec<f64>,
    perturbed: Vec<f64>,
}

impl ForwardDifferences {
    pub(crate) fn new(n: usize) -> Self {
        ForwardDifferences {
            base: vec![0.0; n],
            value: vec![0.0; n],
            perturbed: vec![0.0; n],
        }
    }

    /// Write `∂f/∂x` at `(t, x)` into `jac` with the increment `increment(x_j)` for column
    /// `j`, and return the right-hand sides spent (`n + 1`: the base value and one per column).
    ///
    /// # Errors
    /// The first error of an evaluation.
    pub(crate) fn jacobian<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        x: &[f64],
        increment: impl Fn(f64) -> f64,
        jac: &mut DMatrix<f64>,
    ) -> Result<usize, RuntimeError> {
        let n = x.len();
        system.derivative(t, x, &mut self.base)?;
        self.perturbed.copy_from_slice(x);
        for j in 0..n {
            let delta = increment(x[j]);
            self.perturbed[j] = x[j] + delta;
            let evaluated = system.derivative(t, &self.perturbed, &mut self.value);
            self.perturbed[j] = x[j];
            evaluated?;
            for i in 0..n {
                jac[(i, j)] = (self.value[i] - self.base[i]) / delta;
            }
        }
        Ok(n + 1)
    }
}
