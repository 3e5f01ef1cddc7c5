//! Radau IIA of order 5 (three stages, L-stable, stiffly accurate) with error control and
//! continuous output: the method of Hairer & Wanner's RADAU5 (*Solving ODEs II*, IV.8), for
//! stiff couplings where the explicit pairs' steps are limited by stability.
//!
//! One step solves the collocation equations for the stage increments `Z = (z₁, z₂, z₃)`,
//! `zᵢ = h Σⱼ aᵢⱼ f(t + cⱼh, x + zⱼ)`, by simplified Newton with `J ≈ ∂f/∂x` at the step start.
//! With `A⁻¹ = T Λ T⁻¹`, `Λ = diag(γ, [[α, −β], [β, α]])`, the `3n` Newton system splits into one
//! real `n × n` system with `γ/h − J` and one complex one with `(α + iβ)/h − J` (solved here as
//! its real `2n × 2n` form). The Jacobian is kept while Newton converges fast (`θ ≤ 0.001`),
//! the factorizations while the step size changes by less than 20 %.
//!
//! - Error estimate: Hairer's embedded estimate `(γ/h − J)⁻¹ (f(x) + (d₁z₁ + d₂z₂ + d₃z₃)/h)`
//!   (filtered through the real factorization so that it stays bounded on stiff components),
//!   recomputed with one more right-hand side after a rejection (IV.8, (8.19)–(8.20)).
//! - Step size: `h_new = h · fac · err^(−1/4)` with Gustafsson's predictive controller, the
//!   factor limited to `[0.2, 8]`.
//! - Dense output: the collocation polynomial of the last step (order 3, exact at the nodes).
//! - Tolerances are mapped as RADAU5 does: `rtol' = 0.1 rtol^(2/3)`, `atol' = rtol' atol/rtol`,
//!   so that the requested `rtol` is about the error obtained.
//!
//! The Jacobian is [`OdeSystem::jacobian`] if the system provides one, else forward differences
//! of the right-hand side (steps `√(ε max(1e-5, |x_j|))`, RADAU5's choice). For the closed-loop
//! system in minimal coordinates that is a difference of the reduced equations with the loops
//! closed at each perturbed state: the exact reduced Jacobian would need the derivative of the
//! closure (`∂J/∂y`, the dependent solve) on top of the residual Jacobians, and Newton only
//! needs an approximation (its accuracy changes the convergence rate, not the result). All
//! columns start the closure's Newton from one warm start, so that its stopping error cancels
//! in the differences (`forward_differences.rs`).
//!
//! # Why not the `differential-equations` crate
//! Its `Radau5` takes the state as a `State<T>: Copy` type and calls `ODE::diff` and
//! `ODE::jacobian` through its own trait with its own matrix type; our systems have run-time
//! dimensions (the generic solver reads a spec at run time), so the state is a slice, and the
//! closed-loop right-hand side is a `&mut self` method over preallocated buffers. The method is
//! short enough to write over buffers the integrator owns, with no allocation per step.

use nalgebra::DMatrix;

use super::dopri5::recoverable_in_a_trial;
use super::forward_differences::ForwardDifferences;
use super::{Observer, Statistics, check_state};
use crate::dense::Lu;
use crate::error::{CollapseCause, RuntimeError};
use crate::system::OdeSystem;

/// √6.
const SQ6: f64 = 2.449_489_742_783_178;
const C1: f64 = (4.0 - SQ6) / 10.0;
const C2: f64 = (4.0 + SQ6) / 10.0;
const C1M1: f64 = C1 - 1.0;
const C2M1: f64 = C2 - 1.0;
const C1MC2: f64 = C1 - C2;
/// Error-estimate weights `(d₁, d₂, d₃)` (RADAU5's `DD1`, `DD2`, `DD3`).
const DD1: f64 = -(13.0 + 7.0 * SQ6) / 3.0;
const DD2: f64 = (-13.0 + 7.0 * SQ6) / 3.0;
const DD3: f64 = -1.0 / 3.0;
/// The real eigenvalue `γ` of `A⁻¹`: `1/u₁` with `u₁ = (6 + 81^(1/3) − 9^(1/3))/30`.
const GAMMA: f64 = 3.637_834_252_744_496;
/// The complex pair `α ± iβ` of `A⁻¹`.
const ALPHA: f64 = 2.681_082_873_627_752;
const BETA: f64 = 3.050_430_199_247_411;
/// `T` with `T⁻¹ A⁻¹ T = Λ` (RADAU5's `T11 … T31`; `T32 = 1`, `T33 = 0`).
const T: [[f64; 3]; 3] = [
    [
        9.123_239_487_089_294_e-2,
        -0.141_255_295_020_954_2,
        -3.002_919_410_514_742_e-2,
    ],
    [
        0.241_717_932_707_107,
        0.204_129_352_293_8,
        0.382_942_112_757_261_9,
    ],
    [0.966_048_182_615_093, 1.0, 0.0],
];
/// `T⁻¹`.
const TI: [[f64; 3]; 3] = [
    [
        4.325_579_890_063_155,
        0.339_199_251_815_809_9,
        0.541_770_539_935_874_9,
    ],
    [
        -4.178_718_591_551_905,
        -0.327_682_820_761_062_4,
        0.476_623_554_500_550_5,
    ],
    [
        -0.502_872_634_945_786_9,
        2.571_926_949_855_605,
        -0.596_039_204_828_224_9,
    ],
];

/// Settings of [`Radau5`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radau5Options {
    /// Relative tolerance per component. Default `1e-8`.
    pub relative_tolerance: f64,
    /// Absolute tolerance per component (state units). Default `1e-10`.
    pub absolute_tolerance: f64,
    /// First step (s); `None` starts at `1e-6 s` and lets the controller grow it.
    pub initial_step: Option<f64>,
    /// Largest step (s). Default: unlimited.
    pub max_step: f64,
    /// Step budget per `integrate` call. Default 100 000.
    pub max_steps: usize,
    /// Newton iterations per step before the step is halved. Default 7.
    pub max_newton_iterations: usize,
}

impl Default for Radau5Options {
    fn default() -> Self {
        Radau5Options {
            relative_tolerance: 1e-8,
            absolute_tolerance: 1e-10,
            initial_step: None,
            max_step: f64::INFINITY,
            max_steps: 100_000,
            max_newton_iterations: 7,
        }
    }
}

impl Radau5Options {
    /// Options with both tolerances set.
    pub fn with_tolerances(relative: f64, absolute: f64) -> Self {
        Radau5Options {
            relative_tolerance: relative,
            absolute_tolerance: absolute,
            ..Self::default()
        }
    }
}

/// Adaptive Radau IIA (order 5) integrator with dense output; all buffers owned, so a step
/// allocates nothing.
#[derive(Clone, Debug)]
pub struct Radau5 {
    options: Radau5Options,
    /// Internal tolerances (RADAU5's mapping, see the module docs).
    rtol: f64,
    atol: f64,
    t: f64,
    h: f64,
    y: Vec<f64>,
    /// `f(t, y)` at the step start.
    f0: Vec<f64>,
    scale: Vec<f64>,
    z: [Vec<f64>; 3],
    w: [Vec<f64>; 3],
    /// Stage right-hand sides / scratch.
    work: Vec<f64>,
    /// `[y_new, c₁, c₂, c₃]`: the collocation polynomial of the last step.
    cont: [Vec<f64>; 4],
    jac: DMatrix<f64>,
    /// Buffers of the forward-difference Jacobian.
    differences: ForwardDifferences,
    real: Lu,
    complex: Lu,
    /// Right-hand side of the complex solve (`[re; im]`, length `2n`).
    complex_rhs: Vec<f64>,
    perturbed: Vec<f64>,
    sample: Vec<f64>,
    t_old: f64,
    h_old: f64,
    /// Error of the last accepted step (at least 1e-2), for the predictive controller.
    err_old: f64,
    /// Newton contraction rate of the last accepted step.
    theta_old: f64,
    /// Whether `jac` holds a Jacobian from an earlier point of this run.
    jac_valid: bool,
    /// Step size the iteration matrices are factored for (s); 0 when they are stale.
    factored_h: f64,
    /// What limited the last step (the error estimate's largest component, or why the trial
    /// was rejected), reported if the step size collapses.
    last_rejection: Option<Rejection>,
    stats: Statistics,
}

/// What limited Radau5's last step (accepted or rejected): what [`Radau5::advance`] reports
/// when the step size shrinks to nothing, so that the error says which state component
/// stopped the run and how.
#[derive(Clone, Debug)]
enum Rejection {
    /// The error estimate set the step; the component with the largest weighted error (of a
    /// rejected step, or of an accepted one whose controller shrank the next step).
    ErrorEstimate(usize),
    /// The simplified Newton iteration of the stages diverged or would not converge in the
    /// iterations left; the component with the largest weighted increment of its last
    /// iteration.
    Newton(usize),
    /// The model could not be evaluated at a stage (a loop not closable there, a non-finite
    /// value): that error itself.
    Evaluation(RuntimeError),
}

/// Index of the largest `|v_i / scale_i|` of one or more vectors of the state's length
/// (the first NaN, if any, names its component).
fn worst_weighted<'a>(vectors: impl IntoIterator<Item = &'a [f64]>, scale: &[f64]) -> usize {
    let (mut worst, mut largest) = (0, -1.0);
    for v in vectors {
        for (i, (v, s)) in v.iter().zip(scale).enumerate() {
            let weighted = (v / s).abs();
            if weighted.is_nan() {
                return i;
            }
            if weighted > largest {
                (worst, largest) = (i, weighted);
            }
        }
    }
    worst
}

/// Newton contraction below which the Jacobian is kept for the next step (RADAU5's `THET`).
const KEEP_JACOBIAN: f64 = 1e-3;

/// What the Newton iteration of one trial step ended with.
enum NewtonOutcome {
    /// Converged after this many iterations.
    Converged(usize),
    /// Retry with step `h` (s); `refresh_jacobian` when the Jacobian is stale.
    Retry { h: f64, refresh_jacobian: bool },
}

impl Radau5 {
    /// Buffers for a state of length `n`.
    pub fn new(n: usize, options: Radau5Options) -> Self {
        let v = || vec![0.0; n];
        Radau5 {
            options,
            rtol: 0.0,
            atol: 0.0,
            t: 0.0,
            h: 0.0,
            y: v(),
            f0: v(),
            scale: v(),
            z: [v(), v(), v()],
            w: [v(), v(), v()],
            work: v(),
            cont: [v(), v(), v(), v()],
            differences: ForwardDifferences::new(n),
            jac: DMatrix::zeros(n, n),
            real: Lu::new(n),
            complex: Lu::new(2 * n),
            complex_rhs: vec![0.0; 2 * n],
            perturbed: v(),
            sample: v(),
            t_old: 0.0,
            h_old: 0.0,
            err_old: 1e-2,
            theta_old: 1.0,
            jac_valid: false,
            factored_h: 0.0,
            last_rejection: None,
            stats: Statistics::default(),
        }
    }

    /// Current time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn state(&self) -> &[f64] {
        &self.y
    }

    /// Work counters since the last start.
    pub fn statistics(&self) -> Statistics {
        self.stats
    }

    fn update_scale(&mut self) {
        for (s, y) in self.scale.iter_mut().zip(&self.y) {
            *s = self.atol + self.rtol * y.abs();
        }
    }

    /// `∂f/∂x` at `(t, y)`: the system's own, or forward differences with increments
    /// `√(ε max(1e-5, |y_j|))` (RADAU5's), all from one warm start (see
    /// `forward_differences.rs`).
    fn jacobian<S: OdeSystem + ?Sized>(&mut self, system: &mut S) -> Result<(), RuntimeError> {
        self.stats.jacobians += 1;
        if system.jacobian(self.t, &self.y, &mut self.jac)? {
            return Ok(());
        }
        self.stats.evaluations += self.differences.jacobian(
            system,
            self.t,
            &self.y,
            |y| (f64::EPSILON * y.abs().max(1e-5)).sqrt(),
            &mut self.jac,
        )?;
        Ok(())
    }

    /// Factor `γ/h − J` and the real form of `(α + iβ)/h − J`.
    fn factor(&mut self, h: f64) -> Result<(), RuntimeError> {
        self.stats.factorizations += 1;
        let n = self.y.len();
        let (g, a, b) = (GAMMA / h, ALPHA / h, BETA / h);
        {
            let m = self.real.matrix_mut();
            for j in 0..n {
                for i in 0..n {
                    m[(i, j)] = -self.jac[(i, j)];
                }
                m[(j, j)] += g;
            }
        }
        let singular = |what, s: crate::dense::Singular, time| RuntimeError::SingularMatrix {
            what,
            time,
            row: s.row,
            // Named where the system is at hand (`with_state_name` below).
            at: String::new(),
            pivot: s.pivot,
        };
        self.real
            .factor()
            .map_err(|s| singular("Radau real iteration matrix γ/h − J", s, self.t))?;
        {
            let m = self.complex.matrix_mut();
            for j in 0..n {
                for i in 0..n {
                    let e = -self.jac[(i, j)];
                    m[(i, j)] = e;
                    m[(i + n, j + n)] = e;
                    m[(i, j + n)] = 0.0;
                    m[(i + n, j)] = 0.0;
                }
                m[(j, j)] += a;
                m[(j + n, j + n)] += a;
                m[(j, j + n)] = -b;
                m[(j + n, j)] = b;
            }
        }
        self.complex
            .factor()
            .map_err(|s| singular("Radau complex iteration matrix (α + iβ)/h − J", s, self.t))
    }

    /// Begin at `(t0, x0)`: project, evaluate `f`, set the tolerances and the first step.
    pub fn start<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        x0: &[f64],
    ) -> Result<(), RuntimeError> {
        check_state(x0, self.y.len())?;
        let o = self.options;
        if !(o.relative_tolerance > 0.0)
            || !(o.absolute_tolerance >= 0.0)
            || !(o.max_step > 0.0)
            || o.max_newton_iterations == 0
        {
            return Err(RuntimeError::InvalidArgument {
                message: "Radau5 needs relative_tolerance > 0, absolute_tolerance ≥ 0, \
                          max_step > 0 and max_newton_iterations ≥ 1"
                    .into(),
            });
        }
        self.rtol = 0.1 * o.relative_tolerance.powf(2.0 / 3.0);
        self.atol = self.rtol * o.absolute_tolerance / o.relative_tolerance;
        self.t = t0;
        self.y.copy_from_slice(x0);
        system.project(t0, &mut self.y)?;
        self.stats = Statistics::default();
        system.derivative(t0, &self.y, &mut self.f0)?;
        // As in Dormand–Prince: rejected trials return to the accepted state's warm start.
        system.checkpoint();
        self.stats.evaluations += 1;
        self.update_scale();
        self.h = match o.initial_step {
            Some(h) if h > 0.0 => h,
            _ => 1e-6,
        }
        .min(o.max_step);
        self.t_old = t0;
        self.h_old = 0.0;
        self.err_old = 1e-2;
        self.theta_old = 1.0;
        self.jac_valid = false;
        self.factored_h = 0.0;
        self.last_rejection = None;
        Ok(())
    }

    /// Starting values of the stage increments: the last collocation polynomial extrapolated
    /// (zero on the first step).
    fn starting_values(&mut self, h: f64) {
        let n = self.y.len();
        if self.h_old == 0.0 {
            for k in 0..3 {
                self.z[k].fill(0.0);
                self.w[k].fill(0.0);
            }
            return;
        }
        let c3q = h / self.h_old;
        let q = [C1 * c3q, C2 * c3q, c3q];
        for i in 0..n {
            let (a1, a2, a3) = (self.cont[1][i], self.cont[2][i], self.cont[3][i]);
            for k in 0..3 {
                self.z[k][i] = q[k] * (a1 + (q[k] - C2M1) * (a2 + (q[k] - C1M1) * a3));
            }
            let z = [self.z[0][i], self.z[1][i], self.z[2][i]];
            for k in 0..3 {
                self.w[k][i] = TI[k][0] * z[0] + TI[k][1] * z[1] + TI[k][2] * z[2];
            }
        }
    }

    fn weighted_norm(&self, v: &[f64]) -> f64 {
        let n = v.len().max(1) as f64;
        (v.iter()
            .zip(&self.scale)
            .map(|(v, s)| (v / s).powi(2))
            .sum::<f64>()
            / n)
            .sqrt()
    }

    /// Simplified Newton for the stage increments of a step of size `h`.
    fn newton<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        h: f64,
        theta: &mut f64,
        faccon: &mut f64,
    ) -> Result<NewtonOutcome, RuntimeError> {
        let n = self.y.len();
        let nit = self.options.max_newton_iterations;
        let fnewt = (10.0 * f64::EPSILON / self.rtol).max(0.03_f64.min(self.rtol.sqrt()));
        *faccon = faccon.max(f64::EPSILON).powf(0.8);
        let (g, a, b) = (GAMMA / h, ALPHA / h, BETA / h);
        let c = [C1, C2, 1.0];
        let mut dyno_old = 0.0;
        let mut thq_old = 0.0;
        for newt in 1..=nit {
            // Stage right-hand sides, into z.
            for k in 0..3 {
                for i in 0..n {
                    self.perturbed[i] = self.y[i] + self.z[k][i];
                }
                let evaluated =
                    system.derivative(self.t + c[k] * h, &self.perturbed, &mut self.work);
                self.stats.evaluations += 1;
                match evaluated {
                    Ok(()) => self.z[k].copy_from_slice(&self.work),
                    Err(e) if recoverable_in_a_trial(&e) => {
                        self.last_rejection = Some(Rejection::Evaluation(e));
                        return Ok(NewtonOutcome::Retry {
                            h: 0.5 * h,
                            refresh_jacobian: false,
                        });
                    }
                    Err(e) => return Err(e),
                }
            }
            // Transform, subtract the iterate's own terms, and solve.
            for i in 0..n {
                let f = [self.z[0][i], self.z[1][i], self.z[2][i]];
                let r1 = TI[0][0] * f[0] + TI[0][1] * f[1] + TI[0][2] * f[2];
                let r2 = TI[1][0] * f[0] + TI[1][1] * f[1] + TI[1][2] * f[2];
                let r3 = TI[2][0] * f[0] + TI[2][1] * f[1] + TI[2][2] * f[2];
                let (w1, w2, w3) = (self.w[0][i], self.w[1][i], self.w[2][i]);
                self.z[0][i] = r1 - g * w1;
                self.complex_rhs[i] = r2 - a * w2 + b * w3;
                self.complex_rhs[i + n] = r3 - b * w2 - a * w3;
            }
            self.real.solve_in_place(&mut self.z[0]);
            self.complex.solve_in_place(&mut self.complex_rhs);
            self.z[1].copy_from_slice(&self.complex_rhs[..n]);
            self.z[2].copy_from_slice(&self.complex_rhs[n..]);
            let sum: f64 = (0..3)
                .map(|k| {
                    self.z[k]
                        .iter()
                        .zip(&self.scale)
                        .map(|(v, s)| (v / s).powi(2))
                        .sum::<f64>()
                })
                .sum();
            let dyno = (sum / (3 * n.max(1)) as f64).sqrt();
            // Named if this step is rejected for Newton's sake and the step size collapses.
            let newton_worst = || {
                Some(Rejection::Newton(worst_weighted(
                    self.z.iter().map(Vec::as_slice),
                    &self.scale,
                )))
            };
            if !dyno.is_finite() {
                self.last_rejection = newton_worst();
                return Ok(NewtonOutcome::Retry {
                    h: 0.5 * h,
                    refresh_jacobian: false,
                });
            }
            if newt > 1 && newt < nit {
                let thq = dyno / dyno_old;
                *theta = if newt == 2 {
                    thq
                } else {
                    (thq * thq_old).sqrt()
                };
                thq_old = thq;
                if *theta < 0.99 {
                    *faccon = *theta / (1.0 - *theta);
                    let remaining = (nit - 1 - newt) as i32;
                    let dyth = *faccon * dyno * theta.powi(remaining) / fnewt;
                    if dyth >= 1.0 {
                        self.last_rejection = newton_worst();
                        // Will not converge in the iterations left: a smaller step.
                        let qnewt = dyth.clamp(1e-4, 20.0);
                        let hhfac = 0.8 * qnewt.powf(-1.0 / (4.0 + remaining as f64));
                        return Ok(NewtonOutcome::Retry {
                            h: hhfac * h,
                            refresh_jacobian: true,
                        });
                    }
                } else {
                    self.last_rejection = newton_worst();
                    return Ok(NewtonOutcome::Retry {
                        h: 0.5 * h,
                        refresh_jacobian: true,
                    });
                }
            }
            dyno_old = dyno.max(f64::EPSILON);
            if newt == nit {
                // The last iteration: if it does not converge, this increment is the one named.
                self.last_rejection = newton_worst();
            }
            for i in 0..n {
                self.w[0][i] += self.z[0][i];
                self.w[1][i] += self.z[1][i];
                self.w[2][i] += self.z[2][i];
                let w = [self.w[0][i], self.w[1][i], self.w[2][i]];
                self.z[0][i] = T[0][0] * w[0] + T[0][1] * w[1] + T[0][2] * w[2];
                self.z[1][i] = T[1][0] * w[0] + T[1][1] * w[1] + T[1][2] * w[2];
                self.z[2][i] = T[2][0] * w[0] + w[1];
            }
            if *faccon * dyno <= fnewt {
                return Ok(NewtonOutcome::Converged(newt));
            }
        }
        Ok(NewtonOutcome::Retry {
            h: 0.5 * h,
            refresh_jacobian: true,
        })
    }

    /// The scaled error estimate of the converged stages (RADAU5's `ESTRAD`).
    fn error_estimate<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        h: f64,
        refine: bool,
    ) -> Result<f64, RuntimeError> {
        let n = self.y.len();
        let (e1, e2, e3) = (DD1 / h, DD2 / h, DD3 / h);
        // `work` keeps (d·z)/h, `perturbed` the filtered estimate.
        for i in 0..n {
            self.work[i] = e1 * self.z[0][i] + e2 * self.z[1][i] + e3 * self.z[2][i];
            self.perturbed[i] = self.work[i] + self.f0[i];
        }
        self.real.solve_in_place(&mut self.perturbed);
        let err = self.weighted_norm(&self.perturbed).max(1e-10);
        if err < 1.0 || !refine {
            return Ok(err);
        }
        // After a rejection (or on the first step) the estimate can be too pessimistic on
        // stiff components: one more right-hand side at y + estimate, filtered again.
        for i in 0..n {
            self.complex_rhs[i] = self.y[i] + self.perturbed[i];
        }
        let (state, rest) = self.complex_rhs.split_at_mut(n);
        let evaluated = system.derivative(self.t, state, &mut rest[..n]);
        self.stats.evaluations += 1;
        match evaluated {
            Ok(()) => {}
            // The first estimate was ≥ 1 and its state is out of reach (a loop that cannot be
            // closed there): keep the unrefined estimate, the step is rejected.
            Err(e) if recoverable_in_a_trial(&e) => return Ok(err),
            Err(e) => return Err(e),
        }
        for i in 0..n {
            self.perturbed[i] = self.complex_rhs[n + i] + self.work[i];
        }
        self.real.solve_in_place(&mut self.perturbed);
        Ok(self.weighted_norm(&self.perturbed).max(1e-10))
    }

    /// Integrate from `t0` to `t_end`, calling `observer` at `t0 + i·sample_interval` (dense
    /// output, projected) for every such time up to `t_end`. `x` starts at `t0` and ends at
    /// `t_end`.
    pub fn integrate<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        x: &mut [f64],
        t_end: f64,
        sample_interval: f64,
        observer: impl Observer,
    ) -> Result<Statistics, RuntimeError> {
        self.integrate_on_grid(system, t0, x, t_end, t0, sample_interval, observer)
    }

    /// [`Radau5::integrate`] with the samples on the grid `origin + i·sample_interval`
    /// (`i ≥ 0`, `origin ≤ t0`) for a run that continues another one from `t0` (the automatic
    /// switch): with `origin < t0` the observer gets every grid time in `(t0, t_end]` (the
    /// earlier run wrote those up to `t0`), with `origin = t0` every one in `[t0, t_end]`.
    #[allow(clippy::too_many_arguments)]
    pub fn integrate_on_grid<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        x: &mut [f64],
        t_end: f64,
        origin: f64,
        sample_interval: f64,
        observer: impl Observer,
    ) -> Result<Statistics, RuntimeError> {
        let mut hook = super::no_step_hook::<S>;
        self.integrate_on_grid_with_steps(
            system,
            t0,
            x,
            t_end,
            origin,
            sample_interval,
            observer,
            &mut hook,
        )
    }

    /// [`Radau5::integrate_on_grid`], also calling `step_hook` after every accepted step with
    /// the step's dense output (see [`super::StepHook`]).
    #[allow(clippy::too_many_arguments)]
    pub fn integrate_on_grid_with_steps<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        x: &mut [f64],
        t_end: f64,
        origin: f64,
        sample_interval: f64,
        observer: impl Observer,
        step_hook: &mut super::StepHook<'_, S>,
    ) -> Result<Statistics, RuntimeError> {
        let write_start = origin == t0;
        self.continue_on_grid(
            system,
            t0,
            x,
            t_end,
            origin,
            sample_interval,
            write_start,
            observer,
            step_hook,
        )
    }

    /// [`Radau5::integrate_on_grid_with_steps`], writing the sample at `t0` only with
    /// `write_start` (the automatic switch continues a run that already wrote it, even when
    /// `t0` is the grid's origin).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn continue_on_grid<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        x: &mut [f64],
        t_end: f64,
        origin: f64,
        sample_interval: f64,
        write_start: bool,
        mut observer: impl Observer,
        step_hook: &mut super::StepHook<'_, S>,
    ) -> Result<Statistics, RuntimeError> {
        if !(sample_interval > 0.0) || !(t_end >= t0) || !t_end.is_finite() || !(origin <= t0) {
            return Err(RuntimeError::InvalidArgument {
                message: format!(
                    "need origin ≤ t0 ≤ t_end and sample_interval > 0 (got origin = {origin}, \
                     t0 = {t0}, t_end = {t_end}, interval = {sample_interval})"
                ),
            });
        }
        self.start(system, t0, x)?;
        let mut sample = std::mem::take(&mut self.sample);
        let result = super::integrate_on_grid(
            self,
            system,
            t0,
            t_end,
            origin,
            sample_interval,
            write_start,
            &mut sample,
            &mut observer,
            step_hook,
        );
        self.sample = sample;
        result?;
        x.copy_from_slice(&self.y);
        Ok(self.stats)
    }

    /// Take one accepted step, not beyond `t_limit`. Returns the new time.
    pub fn advance<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t_limit: f64,
    ) -> Result<f64, RuntimeError> {
        let n = self.y.len();
        let o = self.options;
        let nit = o.max_newton_iterations as f64;
        let safe: f64 = 0.9;
        let remaining = t_limit - self.t;
        // Land on t_limit rather than leave a sliver of a step (rounding of t + h).
        let mut h = self.h.min(o.max_step);
        if h >= remaining * (1.0 - 1e-9) {
            h = remaining;
        }
        // The Jacobian at this step's start, unless the last one still made Newton contract
        // fast.
        let mut jacobian_fresh = false;
        if !(self.jac_valid && self.theta_old <= KEEP_JACOBIAN) {
            self.jacobian(system)?;
            self.jac_valid = true;
            self.factored_h = 0.0;
            jacobian_fresh = true;
        }
        let mut rejected = false;
        let mut singular_retries = 0;
        let mut theta = 1.0;
        let mut faccon = 1.0;
        loop {
            let h_min = 1e-14 * self.t.abs().max(1.0);
            if !(h > h_min) {
                let (time, step) = (self.t, h);
                let collapsed = |component: usize, cause| RuntimeError::ImplicitStepCollapsed {
                    time,
                    step,
                    component: system.state_name(component),
                    cause,
                };
                return Err(match self.last_rejection.take() {
                    Some(Rejection::Evaluation(e)) => e,
                    Some(Rejection::ErrorEstimate(i)) => collapsed(i, CollapseCause::ErrorEstimate),
                    Some(Rejection::Newton(i)) => collapsed(i, CollapseCause::Newton),
                    None => RuntimeError::StepSizeTooSmall { time, step },
                });
            }
            if h != self.factored_h {
                self.factored_h = 0.0;
                if let Err(e) = self.factor(h) {
                    // A singular iteration matrix: a Jacobian from an earlier step may be out of
                    // date, and a smaller h shifts the spectrum (γ/h grows); give up only when
                    // neither helps (the step shrinking to nothing reports the time).
                    singular_retries += 1;
                    if singular_retries > 8 {
                        // Rows n..2n of the complex form are the imaginary parts of 0..n.
                        let n = self.y.len().max(1);
                        return Err(e.with_state_name(|i| system.state_name(i % n)));
                    }
                    rejected = true;
                    self.stats.rejected += 1;
                    system.restore_checkpoint();
                    if !jacobian_fresh {
                        self.jacobian(system)?;
                        jacobian_fresh = true;
                    } else {
                        h *= 0.5;
                    }
                    continue;
                }
                self.factored_h = h;
            }
            self.starting_values(h);
            let iterations = match self.newton(system, h, &mut theta, &mut faccon)? {
                NewtonOutcome::Retry {
                    h: smaller,
                    refresh_jacobian,
                } => {
                    system.restore_checkpoint();
                    self.stats.rejected += 1;
                    rejected = true;
                    h = smaller;
                    if refresh_jacobian && !jacobian_fresh {
                        self.jacobian(system)?;
                        self.factored_h = 0.0;
                        jacobian_fresh = true;
                    }
                    continue;
                }
                NewtonOutcome::Converged(iterations) => iterations as f64,
            };
            let err = self.error_estimate(system, h, self.stats.accepted == 0 || rejected)?;
            // The component that sets the next step, named if the step size collapses.
            self.last_rejection = Some(Rejection::ErrorEstimate(worst_weighted(
                [self.perturbed.as_slice()],
                &self.scale,
            )));
            // RADAU5's safety factor: smaller when Newton needed many iterations.
            let fac = safe.min(safe * (1.0 + 2.0 * nit) / (iterations + 2.0 * nit));
            let mut quot = (err.powf(0.25) / fac).clamp(0.125, 5.0);
            let mut h_new = h / quot;
            if err < 1.0 {
                // Gustafsson's predictive controller.
                if self.stats.accepted > 0 && self.h_old > 0.0 {
                    let gus = (self.h_old / h) * (err * err / self.err_old).powf(0.25) / safe;
                    quot = quot.max(gus.clamp(0.125, 5.0));
                    h_new = h / quot;
                }
                self.err_old = err.max(1e-2);
                self.theta_old = theta;
                let remaining = t_limit - self.t;
                self.t_old = self.t;
                self.h_old = h;
                self.t = if h >= remaining { t_limit } else { self.t + h };
                for i in 0..n {
                    let (z1, z2, z3) = (self.z[0][i], self.z[1][i], self.z[2][i]);
                    self.y[i] += z3;
                    self.cont[0][i] = self.y[i];
                    self.cont[1][i] = (z2 - z3) / C2M1;
                    let ak = (z1 - z2) / C1MC2;
                    let acont3 = (ak - z1 / C1) / C2;
                    self.cont[2][i] = (ak - self.cont[1][i]) / C1M1;
                    self.cont[3][i] = self.cont[2][i] - acont3;
                }
                system.project(self.t, &mut self.y)?;
                self.update_scale();
                system.derivative(self.t, &self.y, &mut self.f0)?;
                system.checkpoint();
                self.stats.evaluations += 1;
                self.stats.accepted += 1;
                h_new = h_new.min(o.max_step);
                if rejected {
                    h_new = h_new.min(h);
                }
                // Keep h (and the factorizations) when it would grow by less than 20 % and
                // Newton converged fast.
                let ratio = h_new / h;
                self.h = if theta <= KEEP_JACOBIAN && (1.0..=1.2).contains(&ratio) {
                    h
                } else {
                    h_new
                };
                return Ok(self.t);
            }
            system.restore_checkpoint();
            self.stats.rejected += 1;
            h = if self.stats.accepted == 0 && !rejected {
                0.1 * h
            } else {
                h_new
            };
            rejected = true;
            if !jacobian_fresh {
                self.jacobian(system)?;
                self.factored_h = 0.0;
                jacobian_fresh = true;
            }
        }
    }

    /// The dense-output state at `t` within the last accepted step (`t_old ≤ t ≤ t_new`).
    pub fn dense_output(&self, t: f64, out: &mut [f64]) {
        if self.h_old == 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let s = (t - self.t) / self.h_old;
        let c = &self.cont;
        for (i, o) in out.iter_mut().enumerate() {
            *o = c[0][i] + s * (c[1][i] + (s - C2M1) * (c[2][i] + (s - C1M1) * c[3][i]));
        }
    }
}

impl super::Stepper for Radau5 {
    fn time(&self) -> f64 {
        self.t
    }

    fn state(&self) -> &[f64] {
        &self.y
    }

    fn dense_output(&self, t: f64, out: &mut [f64]) {
        Radau5::dense_output(self, t, out);
    }

    fn accepted_steps(&self) -> usize {
        self.stats.accepted
    }

    fn max_steps(&self) -> usize {
        self.options.max_steps
    }

    fn advance<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t_limit: f64,
    ) -> Result<(), RuntimeError> {
        Radau5::advance(self, system, t_limit).map(|_| ())
    }
}
