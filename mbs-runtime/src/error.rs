//! The runtime's error type: everything that can go wrong while closing loops, integrating,
//! solving statics or linearizing, with the time and the constraint involved where there is one.

use crate::model::ModelError;

/// An error from the simulation runtime.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RuntimeError {
    /// The model rejected an evaluation (wrong buffer length, unknown parameter).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The model's `is_minimal` flags do not match its dimensions.
    #[error(
        "the model marks {marked} coordinates as minimal but its dimensions say {expected} \
         (f^b = {open}, q = {constraints})"
    )]
    Partition {
        /// Coordinates flagged minimal.
        marked: usize,
        /// `f` from the dimensions.
        expected: usize,
        /// `f^b`.
        open: usize,
        /// `q`.
        constraints: usize,
    },
    /// A caller-supplied argument is inconsistent (wrong state length, bad filter, ...).
    #[error("invalid argument: {message}")]
    InvalidArgument {
        /// What is wrong.
        message: String,
    },
    /// Newton on the closing conditions did not reach the tolerance.
    #[error(
        "loop closure did not converge at t = {time} s: closing condition {constraint} has \
         residual {residual:e} after {iterations} Newton iterations"
    )]
    ClosureNotConverged {
        /// Simulation time (s).
        time: f64,
        /// Index of the closing condition with the largest residual.
        constraint: usize,
        /// Its residual (m or rad).
        residual: f64,
        /// Newton iterations spent.
        iterations: usize,
    },
    /// `C_d = ∂c/∂y_d` (or `C Cᵀ`) is singular: the loop is at a singular configuration or the
    /// minimal coordinates were chosen badly.
    #[error(
        "closing Jacobian is singular at t = {time} s (pivot {pivot:e} at closing condition \
         {constraint}); largest closing residual {residual:e}"
    )]
    SingularClosingJacobian {
        /// Simulation time (s).
        time: f64,
        /// Index of the closing condition whose pivot vanished.
        constraint: usize,
        /// The vanishing pivot.
        pivot: f64,
        /// Largest |c| at that moment (m or rad).
        residual: f64,
    },
    /// The (reduced or augmented) mass matrix is singular.
    #[error("{what} is singular at t = {time} s (pivot {pivot:e} in row {row})")]
    SingularMatrix {
        /// Which matrix.
        what: &'static str,
        /// Simulation time (s).
        time: f64,
        /// Row of the vanishing pivot.
        row: usize,
        /// The pivot.
        pivot: f64,
    },
    /// A model evaluation or a solve produced NaN or infinity.
    #[error("{quantity}[{index}] is not finite at t = {time} s")]
    NonFinite {
        /// Which quantity (e.g. `mass matrix`, `k`, `state derivative`).
        quantity: &'static str,
        /// First offending index.
        index: usize,
        /// Simulation time (s).
        time: f64,
    },
    /// The adaptive step size fell below its floor.
    #[error("step size {step:e} s fell below the minimum at t = {time} s")]
    StepSizeTooSmall {
        /// Simulation time (s).
        time: f64,
        /// The rejected step (s).
        step: f64,
    },
    /// The integrator hit its step budget.
    #[error("more than {steps} steps needed; stopped at t = {time} s")]
    TooManySteps {
        /// Simulation time reached (s).
        time: f64,
        /// The step budget.
        steps: usize,
    },
    /// Newton in an implicit stage did not converge.
    #[error("implicit stage Newton did not converge at t = {time} s with step {step:e} s")]
    ImplicitNotConverged {
        /// Simulation time (s).
        time: f64,
        /// Step size (s).
        step: f64,
    },
    /// A static (equilibrium or holding-input) solve did not converge.
    #[error("{what} did not converge: residual {residual:e} after {iterations} iterations")]
    StaticsNotConverged {
        /// Which problem.
        what: &'static str,
        /// Residual norm (N or N m).
        residual: f64,
        /// Iterations spent.
        iterations: usize,
    },
    /// Linearization was asked for at a state that is not an equilibrium.
    #[error(
        "not an equilibrium: {reason} (reduced residual {residual:e}); linearize at rest with \
         the reduced residual zero"
    )]
    NotAnEquilibrium {
        /// What is violated.
        reason: &'static str,
        /// The reduced residual norm (N or N m) or velocity norm.
        residual: f64,
    },
    /// The linearization has eigenvalues with a positive real part: the equilibrium is
    /// unstable, and its eigenvalues are not modes.
    #[error(
        "the equilibrium is unstable: {count} eigenvalue(s) with a positive real part: {details}"
    )]
    UnstableEquilibrium {
        /// Number of growing eigenvalues (one per conjugate pair).
        count: usize,
        /// Each one, with the coordinates it moves (by name, with their shares).
        details: String,
    },
    /// An eigenvalue problem could not be solved.
    #[error("eigen-analysis failed: {message}")]
    Eigen {
        /// What failed.
        message: String,
    },
}

/// Return the first index of a non-finite entry, if any.
pub(crate) fn first_non_finite(values: &[f64]) -> Option<usize> {
    values.iter().position(|v| !v.is_finite())
}

/// Error unless every entry is finite.
pub(crate) fn check_finite(
    quantity: &'static str,
    values: &[f64],
    time: f64,
) -> Result<(), RuntimeError> {
    match first_non_finite(values) {
        None => Ok(()),
        Some(index) => Err(RuntimeError::NonFinite {
            quantity,
            index,
            time,
        }),
    }
}
