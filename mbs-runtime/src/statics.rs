//! Statics: the equilibrium configuration for given inputs, and the inputs that hold a given
//! configuration.
//!
//! Both work on the reduced residual at rest `R(y, u) = Jᵀ (k^b − q^b)` (see
//! [`module@crate::linearize`] for its exact Jacobians): Newton in `y` with `∂R/∂y` for the
//! equilibrium, Gauss–Newton in the free inputs with `∂R/∂u` for the holding inputs, each
//! linear step solved in the least-squares, minimum-norm sense by SVD (so redundant inputs
//! share the load in the smallest-norm way).
//!
//! ```
//! # use mbs_runtime::{Multibody, statics::{equilibrium, StaticsOptions}};
//! # fn demo(model: &dyn Multibody, u: &[f64]) -> Result<(), mbs_runtime::RuntimeError> {
//! let guess = vec![0.0; model.dimensions().minimal_coordinates];
//! let eq = equilibrium(model, u, &guess, StaticsOptions::default())?;
//! println!("rests at y = {:?} (residual {:e} N)", eq.minimal, eq.residual);
//! # Ok(()) }
//! ```

use nalgebra::{DMatrix, DVector};

use crate::closed_loop::Partitioning;
use crate::error::RuntimeError;
use crate::model::{Multibody, check_len};
use crate::reduced::reduced_at_rest;

/// Settings of the static solvers.
///
/// # Convergence
/// A Newton iterate is converged when either
/// - the reduced residual is small against the forces in play:
///   `max |R| ≤ relative_tolerance · F`, with `F` the largest |q^b|, |k^b| (at least 1 N); or
/// - the configuration is resolved and the residual is down to rounding: the full Newton step
///   `max |Δy| ≤ step_tolerance · L` with `L` the largest |y^b| (at least 1 m), and
///   `max |R| ≤ ROUNDING_FLOOR · ε · (‖∂R/∂y‖ · L + F)`.
///
/// The second criterion is what a stiff coupling needs: with `k_A = 1e9 N/m` an elastic force
/// `k (l − l₀)` cannot be evaluated better than `k · ε · l ≈ 1e-6 N`, which is above
/// `1e-10 · 1e4 N`; the configuration is then known to far below a nanometre, and further
/// Newton steps only move it by rounding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticsOptions {
    /// Residual tolerance relative to the largest force `F` (see above). Default `1e-10`.
    pub relative_tolerance: f64,
    /// Newton-step tolerance relative to the largest coordinate `L` (see above). Default
    /// `1e-12`: a picometre on a 1 m structure.
    pub step_tolerance: f64,
    /// Iterations before giving up. Default 50.
    pub max_iterations: usize,
}

/// How many rounding errors of the largest term the residual may carry when the Newton step
/// says the configuration is resolved: the residual sums a few dozen products per row (body
/// forces projected by `Jᵀ`), each with its own rounding.
const ROUNDING_FLOOR: f64 = 64.0;

impl Default for StaticsOptions {
    fn default() -> Self {
        StaticsOptions {
            relative_tolerance: 1e-10,
            step_tolerance: 1e-12,
            max_iterations: 50,
        }
    }
}

/// A static equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium {
    /// Minimal coordinates `y` (m, rad).
    pub minimal: Vec<f64>,
    /// All open-loop coordinates `y^b` (m, rad), loops closed.
    pub open: Vec<f64>,
    /// `max |R|` at the solution (N or N m).
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

/// Inputs that hold a configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct HoldingInputs {
    /// All inputs (the free ones solved, the others as given).
    pub inputs: Vec<f64>,
    /// `max |R|` left over (N or N m): zero if the free inputs can hold the configuration,
    /// otherwise the least-squares remainder.
    pub residual: f64,
}

fn min_norm_solve(a: &DMatrix<f64>, b: &DVector<f64>) -> Result<DVector<f64>, RuntimeError> {
    let svd = a.clone().svd(true, true);
    let eps = 1e-12 * svd.singular_values.max().max(f64::MIN_POSITIVE);
    svd.solve(b, eps).map_err(|m| RuntimeError::Eigen {
        message: format!("SVD solve failed: {m}"),
    })
}

/// The equilibrium for inputs `u`, by Newton from the minimal coordinates `guess` (with
/// step halving when the residual grows); converged as [`StaticsOptions`] describes. The
/// inputs are held constant; where they move a closed loop (a prescribed coordinate given by
/// inputs, e.g. a crank held at a commanded angle) the loop is closed at them, and their
/// given velocity and acceleration must be zero (else an error: the loop is not at rest).
pub fn equilibrium<M: Multibody + ?Sized>(
    model: &M,
    u: &[f64],
    guess: &[f64],
    options: StaticsOptions,
) -> Result<Equilibrium, RuntimeError> {
    let dims = model.dimensions();
    check_len("u", u, dims.inputs)?;
    check_len("guess", guess, dims.minimal_coordinates)?;
    let mut closure = Partitioning::new(model)?;
    let mut y = DVector::from_column_slice(guess);
    let mut at = reduced_at_rest(model, &mut closure, y.as_slice(), u, 0.0)?;
    let mut last_step = f64::INFINITY;
    let mut step_tolerance = f64::INFINITY;
    for iterations in 0..=options.max_iterations {
        let residual = at.residual.amax();
        let tolerance = options.relative_tolerance * at.force_scale;
        let length_scale = closure
            .open_coordinates()
            .iter()
            .fold(1.0, |m: f64, v| m.max(v.abs()));
        step_tolerance = options.step_tolerance * length_scale;
        let step = min_norm_solve(&at.stiffness, &(-&at.residual))?;
        last_step = step.amax();
        let floor =
            ROUNDING_FLOOR * f64::EPSILON * (at.stiffness.amax() * length_scale + at.force_scale);
        let resolved = last_step <= step_tolerance && residual <= floor;
        if residual <= tolerance || resolved {
            // One polishing Newton step: a small residual can still mean a visible error in y
            // where the stiffness is small; keep it if the residual stays within tolerance.
            let accept = tolerance.max(if resolved { floor } else { 0.0 });
            let trial = &y + step;
            if let Ok(next) = reduced_at_rest(model, &mut closure, trial.as_slice(), u, 0.0) {
                if next.residual.amax() <= accept {
                    y = trial;
                    at = next;
                } else {
                    closure.close_positions_with_inputs(model, 0.0, u, y.as_slice())?;
                }
            } else {
                closure.close_positions_with_inputs(model, 0.0, u, y.as_slice())?;
            }
            let residual = at.residual.amax();
            return Ok(Equilibrium {
                minimal: y.as_slice().to_vec(),
                open: closure.open_coordinates().to_vec(),
                residual,
                iterations,
            });
        }
        if iterations == options.max_iterations {
            break;
        }
        let mut scale = 1.0;
        let mut accepted = false;
        for _ in 0..20 {
            let trial = &y + &step * scale;
            if let Ok(next) = reduced_at_rest(model, &mut closure, trial.as_slice(), u, 0.0)
                && (next.residual.amax() < residual || scale < 1e-5)
            {
                y = trial;
                at = next;
                accepted = true;
                break;
            }
            scale *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    Err(RuntimeError::StaticsNotConverged {
        worst: largest_residual(model, at.residual.as_slice()),
        what: "equilibrium (Newton in the minimal coordinates)",
        residual: at.residual.amax(),
        iterations: options.max_iterations,
        tolerance: options.relative_tolerance * at.force_scale,
        force_scale: at.force_scale,
        step: last_step,
        step_tolerance,
        step_unit: "m (or rad)",
    })
}

/// The inputs that hold minimal configuration `y` at rest: the inputs listed in `free` are
/// solved (least squares, minimum norm where redundant), the others kept at `u`.
pub fn holding_inputs<M: Multibody + ?Sized>(
    model: &M,
    y: &[f64],
    u: &[f64],
    free: &[usize],
    options: StaticsOptions,
) -> Result<HoldingInputs, RuntimeError> {
    let dims = model.dimensions();
    check_len("y", y, dims.minimal_coordinates)?;
    check_len("u", u, dims.inputs)?;
    if let Some(&bad) = free.iter().find(|&&i| i >= dims.inputs) {
        return Err(RuntimeError::InvalidArgument {
            message: format!("free input {bad} out of range ({} inputs)", dims.inputs),
        });
    }
    if model.closures_depend_on_inputs() {
        // The Gauss–Newton step uses Jᵀ ∂r/∂u, which misses how the inputs move the loop.
        return Err(RuntimeError::InvalidArgument {
            message: "the closures move with a prescribed coordinate given by inputs (they \
                      depend on u): holding inputs are not computed for such a model (the \
                      equilibrium under given inputs is)"
                .to_owned(),
        });
    }
    let mut closure = Partitioning::new(model)?;
    let mut inputs = u.to_vec();
    let mut last = f64::INFINITY;
    let mut last_delta = f64::INFINITY;
    for _ in 0..options.max_iterations {
        let at = reduced_at_rest(model, &mut closure, y, &inputs, 0.0)?;
        let residual = at.residual.amax();
        let b = DMatrix::from_fn(dims.minimal_coordinates, free.len(), |i, j| {
            at.input[(i, free[j])]
        });
        let delta = min_norm_solve(&b, &(-&at.residual))?;
        last_delta = delta.amax();
        let small =
            delta.amax() <= 1e-14 * (1.0 + inputs.iter().fold(0.0_f64, |m, v| m.max(v.abs())));
        if residual <= options.relative_tolerance * at.force_scale || small || residual >= last {
            return Ok(HoldingInputs { inputs, residual });
        }
        last = residual;
        for (k, &i) in free.iter().enumerate() {
            inputs[i] += delta[k];
        }
    }
    let at = reduced_at_rest(model, &mut closure, y, &inputs, 0.0)?;
    Err(RuntimeError::StaticsNotConverged {
        worst: largest_residual(model, at.residual.as_slice()),
        what: "holding inputs (Gauss–Newton in the free inputs)",
        residual: at.residual.amax(),
        iterations: options.max_iterations,
        tolerance: options.relative_tolerance * at.force_scale,
        force_scale: at.force_scale,
        step: last_delta,
        step_tolerance: 1e-14 * (1.0 + inputs.iter().fold(0.0_f64, |m, v| m.max(v.abs()))),
        step_unit: "N (or N m)",
    })
}

/// The minimal coordinate with the largest reduced residual, quoted, for
/// [`RuntimeError::StaticsNotConverged`].
fn largest_residual<M: Multibody + ?Sized>(model: &M, residual: &[f64]) -> String {
    let (worst, _) = crate::closed_loop::max_abs(residual);
    crate::names::minimal_names(model).get(worst).map_or_else(
        || format!("minimal coordinate {worst}"),
        |n| format!("`{n}`"),
    )
}
