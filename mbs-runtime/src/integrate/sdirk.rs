//! Alexander's three-stage, third-order, L-stable, stiffly accurate SDIRK method, fixed step,
//! with simplified Newton iterations on `(I − h γ J)` (`J` from [`OdeSystem::jacobian`] or
//! forward differences), for stiff couplings where explicit steps would have to be tiny.
//!
//! Butcher tableau (R. Alexander, SIAM J. Numer. Anal. 14 (1977) 1006):
//! `γ = 0.4358665215…` (root of `x³ − 3x² + 3x/2 − 1/6` in (1/6, 1/2)), `τ = (1 + γ)/2`,
//! `b₁ = −(6γ² − 16γ + 1)/4`, `b₂ = (6γ² − 20γ + 5)/4`, `b₃ = γ`;
//! `A = [[γ, 0, 0], [τ − γ, γ, 0], [b₁, b₂, γ]]`, `c = [γ, τ, 1]`.

use nalgebra::DMatrix;

use super::forward_differences::ForwardDifferences;
use super::{Observer, check_state, fixed_steps};
use crate::dense::Lu;
use crate::error::RuntimeError;
use crate::system::OdeSystem;

const GAMMA: f64 = 0.435_866_521_508_459;

/// Settings of [`Sdirk3`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SdirkOptions {
    /// Newton converged when every `|Δz_i| ≤ newton_tolerance · (1 + |z_i|)`. Default `1e-10`.
    pub newton_tolerance: f64,
    /// Newton iterations per stage before giving up. Default 10.
    pub max_newton_iterations: usize,
}

impl Default for SdirkOptions {
    fn default() -> Self {
        SdirkOptions {
            newton_tolerance: 1e-10,
            max_newton_iterations: 10,
        }
    }
}

/// Fixed-step implicit SDIRK3 integrator with preallocated Newton buffers.
#[derive(Clone, Debug)]
pub struct Sdirk3 {
    options: SdirkOptions,
    jac: DMatrix<f64>,
    newton: Lu,
    k: [Vec<f64>; 3],
    base: Vec<f64>,
    z: Vec<f64>,
    fz: Vec<f64>,
    dz: Vec<f64>,
    /// Buffers of the forward-difference Jacobian.
    differences: ForwardDifferences,
}

impl Sdirk3 {
    /// Buffers for a state of length `n`.
    pub fn new(n: usize, options: SdirkOptions) -> Self {
        let v = || vec![0.0; n];
        Sdirk3 {
            options,
            jac: DMatrix::zeros(n, n),
            newton: Lu::new(n),
            k: [v(), v(), v()],
            base: v(),
            z: v(),
            fz: v(),
            dz: v(),
            differences: ForwardDifferences::new(n),
        }
    }

    fn tableau() -> ([[f64; 3]; 3], [f64; 3]) {
        let g = GAMMA;
        let tau = 0.5 * (1.0 + g);
        let b1 = -(6.0 * g * g - 16.0 * g + 1.0) / 4.0;
        let b2 = (6.0 * g * g - 20.0 * g + 5.0) / 4.0;
        (
            [[g, 0.0, 0.0], [tau - g, g, 0.0], [b1, b2, g]],
            [g, tau, 1.0],
        )
    }

    /// `∂f/∂x` at `(t, x)` into `self.jac`: the system's own, or forward differences with
    /// steps `√ε · max(1, |x_j|)` from one warm start (`forward_differences.rs`).
    fn jacobian<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        x: &[f64],
    ) -> Result<(), RuntimeError> {
        if system.jacobian(t, x, &mut self.jac)? {
            return Ok(());
        }
        self.differences.jacobian(
            system,
            t,
            x,
            |x| f64::EPSILON.sqrt() * x.abs().max(1.0),
            &mut self.jac,
        )?;
        Ok(())
    }

    /// Advance `x` from `t` by `h` (s), then project it.
    pub fn step<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        x: &mut [f64],
        h: f64,
    ) -> Result<(), RuntimeError> {
        let n = self.z.len();
        check_state(x, n)?;
        let (a, c) = Self::tableau();
        self.jacobian(system, t, x)?;
        let hg = h * GAMMA;
        {
            let m = self.newton.matrix_mut();
            for j in 0..n {
                for i in 0..n {
                    m[(i, j)] = if i == j { 1.0 } else { 0.0 } - hg * self.jac[(i, j)];
                }
            }
        }
        self.newton
            .factor()
            .map_err(|s| RuntimeError::SingularMatrix {
                what: "SDIRK iteration matrix I − hγJ",
                time: t,
                row: s.row,
                at: system.state_name(s.row),
                pivot: s.pivot,
            })?;
        for stage in 0..3 {
            for i in 0..n {
                let mut s = 0.0;
                for j in 0..stage {
                    s += a[stage][j] * self.k[j][i];
                }
                self.base[i] = x[i] + h * s;
                // Start from the explicit prediction with the previous slope.
                let slope = if stage == 0 {
                    0.0
                } else {
                    self.k[stage - 1][i]
                };
                self.z[i] = self.base[i] + hg * slope;
            }
            let ts = t + c[stage] * h;
            let mut converged = false;
            for _ in 0..self.options.max_newton_iterations {
                system.derivative(ts, &self.z, &mut self.fz)?;
                for i in 0..n {
                    self.dz[i] = -(self.z[i] - self.base[i] - hg * self.fz[i]);
                }
                self.newton.solve_in_place(&mut self.dz);
                let mut small = true;
                for i in 0..n {
                    self.z[i] += self.dz[i];
                    small &=
                        self.dz[i].abs() <= self.options.newton_tolerance * (1.0 + self.z[i].abs());
                }
                if self.dz.iter().any(|v| !v.is_finite()) {
                    break;
                }
                if small {
                    converged = true;
                    break;
                }
            }
            if !converged {
                return Err(RuntimeError::ImplicitNotConverged { time: t, step: h });
            }
            for i in 0..n {
                self.k[stage][i] = (self.z[i] - self.base[i]) / hg;
            }
        }
        // Stiffly accurate: the last stage value is the new state.
        x.copy_from_slice(&self.z);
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
            self.step(system, t0 + i as f64 * h, x, h)?;
            observer(t0 + (i + 1) as f64 * h, x)?;
        }
        Ok(())
    }
}
