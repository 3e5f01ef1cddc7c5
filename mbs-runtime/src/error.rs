//! The runtime's error type: everything that can go wrong while closing loops, integrating,
//! solving statics or linearizing, with the time and the constraint involved where there is one.

use crate::dense::Singular;
use crate::model::ModelError;
use crate::names::ErrorNames;

/// Why a mass matrix could not be factored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MatrixProblem {
    /// A pivot vanished relative to the matrix scale.
    Singular,
    /// A pivot of the LDLᵀ factorization came out clearly negative: the matrix is indefinite.
    NotPositiveDefinite,
}

impl MatrixProblem {
    /// The likely cause, for the message.
    pub fn hint(self) -> &'static str {
        match self {
            MatrixProblem::Singular => {
                "a coordinate that moves no mass or inertia, or minimal coordinates that do not \
                 determine the configuration (a dead centre)"
            }
            MatrixProblem::NotPositiveDefinite => "a negative mass or moment of inertia",
        }
    }
}

impl std::fmt::Display for MatrixProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            MatrixProblem::Singular => "singular",
            MatrixProblem::NotPositiveDefinite => "not positive definite",
        })
    }
}

/// What made an implicit integrator (Radau5) shrink its step to nothing: the reason its last
/// trial steps were rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CollapseCause {
    /// The error estimate stayed above the tolerance.
    ErrorEstimate,
    /// The simplified Newton iteration of the stages diverged or would not converge.
    Newton,
}

impl CollapseCause {
    /// What stopped the steps, naming the state component.
    pub fn describe(self, component: &str) -> String {
        match self {
            CollapseCause::ErrorEstimate => {
                format!("the error estimate of {component} forced it down")
            }
            CollapseCause::Newton => format!(
                "the stages' Newton iteration did not converge, with its largest increment in \
                 {component}"
            ),
        }
    }

    /// What the cause points to, for the message. An L-stable method is not limited by
    /// stiffness, so the causes are the model's: something not smooth, or a singularity.
    pub fn hint(self) -> &'static str {
        match self {
            CollapseCause::ErrorEstimate => {
                "an implicit method's step is not limited by stiffness, so likely a jump in the                  inputs or a force law (a discontinuity the steps cannot cross), a singularity                  of the model (a dead centre of a closed loop, a solution that blows up), or a                  tolerance below the model's rounding (a very stiff coupling at rtol < 1e-12)"
            }
            CollapseCause::Newton => {
                "likely a Jacobian that changes within the step (a kink of a force law, a                  contact, a jump in the inputs), a dead centre of a closed loop, or a                  right-hand side that is not smooth at the level of its rounding"
            }
        }
    }
}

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
        "loop closure did not converge at t = {time} s: {at} has residual {residual:e} after \
         {iterations} Newton iterations{note}{partition}",
        at = or_index(.at, "closing condition", *.constraint),
        note = conditioning_note(.jacobian_conditioning),
        partition = partition_note(.partition)
    )]
    ClosureNotConverged {
        /// `σ_min / σ_max` of the closing Jacobian Newton solves with (its dependent columns,
        /// or `C` itself for the multiplier projection) at the last iterate, where computed.
        /// Near zero, the loop is at or near a dead centre.
        jacobian_conditioning: Option<f64>,
        /// Simulation time (s).
        time: f64,
        /// Index of the closing condition with the largest residual.
        constraint: usize,
        /// That condition by spec name ("closure `joint_1` (x)"); empty where the names were
        /// not at hand (the message then says "closing condition 2").
        at: String,
        /// Its residual (m or rad).
        residual: f64,
        /// Newton iterations spent.
        iterations: usize,
        /// Set by a coordinate-partitioning closure whose dependent block `C_d` is (nearly)
        /// singular at the last iterate: its partition degenerated there.
        partition: Option<DegeneratePartition>,
    },
    /// Newton closed the loops, but on another assembly of them than the last closed state:
    /// the determinant of the dependent closing Jacobian `C_d` changed sign, so the solution
    /// lies across a singular configuration from the last one (a mechanism flipped to its
    /// mirror branch). A trial state of a too-large step causes it; an integrator rejects the
    /// step and retries with a smaller one.
    #[error(
        "loop closure jumped to another assembly branch at t = {time} s: the determinant of \
         the dependent closing Jacobian changed sign from the last closed state, so the loops \
         were closed across a singular configuration; the step between the two states was too \
         large for the closure to follow"
    )]
    ClosureBranchChanged {
        /// Simulation time (s).
        time: f64,
    },
    /// `C_d = ∂c/∂y_d` (or `C Cᵀ`) is singular: the loop is at a singular configuration or the
    /// minimal coordinates were chosen badly.
    #[error(
        "closing Jacobian is singular at t = {time} s (pivot {pivot:e} at {at}); largest \
         closing residual {residual:e}{partition}",
        at = or_index(.at, "elimination step", *.constraint),
        partition = partition_note(.partition)
    )]
    SingularClosingJacobian {
        /// Simulation time (s).
        time: f64,
        /// Elimination step whose pivot vanished: the dependent coordinate (column of
        /// `C_d`) the closing conditions no longer determine, or for the multiplier projection
        /// the closing condition (row of `C Cᵀ`) that is redundant.
        constraint: usize,
        /// That step by spec name ("dependent coordinate `phi_2`", "closure `joint_1` (x)");
        /// empty where the names were not at hand.
        at: String,
        /// The vanishing pivot.
        pivot: f64,
        /// Largest |c| at that moment (m or rad).
        residual: f64,
        /// Set by a coordinate-partitioning closure (its `C_d` is the singular block): which
        /// partition degenerated; `None` for the multiplier projection (redundant closures) and
        /// the choice of a partition.
        partition: Option<DegeneratePartition>,
    },
    /// A mass matrix (the reduced `Jᵀ M^b J`, or the augmented `[M Cᵀ; C 0]`) cannot be
    /// factored: singular relative to its scale, or not positive definite.
    #[error(
        "{what} is {problem} at t = {time} s: pivot {pivot:.4e} at {at}, against {scale:.4e}, \
         the largest entry of the matrix; likely cause: {hint}",
        at = or_index(.at, "row", *.row),
        hint = .problem.hint()
    )]
    MassMatrix {
        /// Which matrix.
        what: &'static str,
        /// Singular or indefinite.
        problem: MatrixProblem,
        /// Simulation time (s).
        time: f64,
        /// Row of the failing pivot.
        row: usize,
        /// What that row is, by name ("coordinate `x_c`", "closure `joint_1` (x)"); empty
        /// where the names were not at hand (the message then says "row 2").
        at: String,
        /// The pivot (kg, kg m, kg m²; signed for the reduced matrix).
        pivot: f64,
        /// The matrix scale it was judged against (same units).
        scale: f64,
    },
    /// A matrix other than a mass matrix (a Newton or linearization matrix) is singular.
    #[error(
        "{what} is singular at t = {time} s (pivot {pivot:e} at {at})",
        at = or_index(.at, "row", *.row)
    )]
    SingularMatrix {
        /// Which matrix.
        what: &'static str,
        /// Simulation time (s).
        time: f64,
        /// Row of the vanishing pivot.
        row: usize,
        /// What that row is, by name ("velocity of `x_c`", "coordinate `theta`"); empty
        /// where the names were not at hand.
        at: String,
        /// The pivot.
        pivot: f64,
    },
    /// A model evaluation or a solve produced NaN or infinity.
    #[error(
        "{quantity} is not finite at t = {time} s: {at}",
        at = or_index(.at, "entry", *.index)
    )]
    NonFinite {
        /// Which quantity (e.g. `mass matrix`, `k`, `state derivative`).
        quantity: &'static str,
        /// First offending index (column-major for matrices).
        index: usize,
        /// That entry by spec name ("generalized force of `l_1`", "entry (`x_c`, `phi`)",
        /// "closure `joint_1` (x)"); empty where the names were not at hand.
        at: String,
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
    /// The adaptive step size of an error-controlled integrator collapsed: the error estimate
    /// of one state component kept rejecting steps.
    #[error(
        "step size {step:e} s fell below the minimum at t = {time} s: the error estimate of \
         {component} forced it down. Likely causes: a stiffness or damping too high for an \
         explicit method at this tolerance (loosen --rtol/--atol or use an implicit \
         integrator), a dead centre of a closed loop where the dependent coordinates run off, \
         or a jump in the inputs"
    )]
    StepSizeCollapsed {
        /// Simulation time (s).
        time: f64,
        /// The rejected step (s).
        step: f64,
        /// The state component with the largest weighted error in the last rejected step,
        /// by name (`OdeSystem::state_name`).
        component: String,
    },
    /// The step size of the implicit integrator (Radau5) collapsed, and why: its last trial
    /// steps were rejected by the error estimate or by the stages' Newton iteration, and this
    /// state component was the largest there.
    #[error(
        "step size {step:e} s fell below the minimum at t = {time} s: {what}; {hint}",
        what = .cause.describe(.component),
        hint = .cause.hint()
    )]
    ImplicitStepCollapsed {
        /// Simulation time (s).
        time: f64,
        /// The rejected step (s).
        step: f64,
        /// The state component with the largest weighted error (or Newton increment) in the
        /// last rejected step, by name (`OdeSystem::state_name`).
        component: String,
        /// Which test rejected the last steps.
        cause: CollapseCause,
    },
    /// An integration stalled (its step size collapsed, its step budget ran out) while the
    /// loop closure's dependent block was ill-conditioned: the partition degenerated on the
    /// way ([`crate::OdeSystem::explain_failure`]).
    #[error("{error}{note}", note = partition_note(&Some(.partition.clone())))]
    StalledAtDegeneratePartition {
        /// What the integrator reported.
        error: Box<RuntimeError>,
        /// The partition, at the last closure before the integrator gave up.
        partition: DegeneratePartition,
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
    #[error(
        "{what} did not converge after {iterations} iterations: reduced residual {residual:e} N \
         (N m on rotations), largest in the generalized force of {worst}, against the tolerance {tolerance:e} N (relative to the largest force \
         {force_scale:e} N), last Newton step {step:e} {step_unit} against {step_tolerance:e} \
         {step_unit}"
    )]
    StaticsNotConverged {
        /// Which problem, and in which unknowns.
        what: &'static str,
        /// Residual norm (N or N m).
        residual: f64,
        /// The minimal coordinate whose reduced generalized force has the largest residual,
        /// quoted (`` `l_1` ``).
        worst: String,
        /// Iterations spent.
        iterations: usize,
        /// The residual tolerance (N or N m).
        tolerance: f64,
        /// The largest force in play (N), which the residual tolerance is relative to.
        force_scale: f64,
        /// Largest component of the last Newton step (`step_unit`).
        step: f64,
        /// The step tolerance (`step_unit`).
        step_tolerance: f64,
        /// Unit of the unknowns (`m or rad`, `N or N m`).
        step_unit: &'static str,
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

/// Below this `σ_min / σ_max` a closing Jacobian counts as nearly singular in messages: a
/// Newton step then amplifies the residual's rounding and the coordinates' sensitivity by more
/// than 1e4, and at a dead centre the ratio goes to zero like the distance to it.
pub const NEARLY_SINGULAR_CONDITIONING: f64 = 1e-4;

/// Which loop closure's partition degenerated: the one kind can re-partition during a run,
/// the other cannot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClosureKind {
    /// The run-time-sized [`crate::Partitioning`].
    RunTimeSized,
    /// The fixed-size [`crate::FixedPartitioning`] of a generated model, whose partition is
    /// fixed at compile time.
    FixedSize,
}

/// A coordinate partition that degenerated: the dependent block `C_d = ∂c/∂y_d` of the
/// closing Jacobian became (nearly) singular, so the minimal coordinates no longer determine
/// the dependent ones (a four-bar whose driving link reaches a dead centre). Part of
/// [`RuntimeError::SingularClosingJacobian`] and [`RuntimeError::ClosureNotConverged`].
#[derive(Clone, Debug, PartialEq)]
pub struct DegeneratePartition {
    /// The closure that failed.
    pub closure: ClosureKind,
    /// The dependent coordinates by spec name (`` `t1`, `t2` ``); empty until named
    /// ([`ErrorNames::name`]).
    pub dependent: String,
    /// `min |u_kk| / max |u_kk|` of the LU factorization (partial pivoting) of `C_d` scaled
    /// to be dimensionless ([`crate::closed_loop::figure_scales`]) there.
    pub pivot_ratio: f64,
}

fn partition_note(partition: &Option<DegeneratePartition>) -> String {
    let Some(p) = partition else {
        return String::new();
    };
    let dependent = if p.dependent.is_empty() {
        String::new()
    } else {
        format!(" ({})", p.dependent)
    };
    let advice = match p.closure {
        ClosureKind::FixedSize => {
            "the fixed-size closure keeps its compile-time partition and cannot continue: run \
             the model with the run-time-sized closure `Partitioning` through \
             `integrate_repartitioned` (it switches the independent coordinates when the \
             dependent block becomes ill-conditioned), or with the multiplier formulation"
        }
        ClosureKind::RunTimeSized => {
            "integrate with `integrate_repartitioned` (it switches the independent coordinates \
             before the block becomes singular), choose other minimal coordinates, or use the \
             multiplier formulation"
        }
    };
    format!(
        "; the partition degenerated: the dependent block of the closing Jacobian{dependent} is \
         (nearly) singular, scaled LU pivot ratio min|u_kk|/max|u_kk| = {:.2e} (lengths in \
         units of the model's length, angles in rad), so the minimal coordinates no longer determine the dependent ones; {advice}",
        p.pivot_ratio
    )
}

/// `at`, or where it is empty (no names at hand) "`what` `index`".
fn or_index(at: &str, what: &str, index: usize) -> String {
    if at.is_empty() {
        format!("{what} {index}")
    } else {
        at.to_owned()
    }
}

fn conditioning_note(conditioning: &Option<f64>) -> String {
    match *conditioning {
        Some(r) if !(r >= NEARLY_SINGULAR_CONDITIONING) => format!(
            "; the closing Jacobian is (nearly) singular there (σ_min/σ_max = {r:.2e}): the loop \
             is at or near a dead centre (toggle position), where the minimal coordinates no \
             longer determine the dependent ones"
        ),
        Some(r) => format!(
            "; the closing Jacobian is regular there (σ_min/σ_max = {r:.2e}): the minimal \
             coordinates are probably outside the range in which the loop can be closed, or \
             the warm start is too far from the solution"
        ),
        None => String::new(),
    }
}

/// `σ_min / σ_max` of a matrix (0 for a zero matrix), for [`RuntimeError::ClosureNotConverged`].
pub(crate) fn conditioning(matrix: nalgebra::DMatrix<f64>) -> f64 {
    if matrix.iter().any(|v| !v.is_finite()) {
        return f64::NAN;
    }
    let sigma = matrix.singular_values();
    let (lo, hi) = sigma.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &s| {
        (lo.min(s), hi.max(s))
    });
    if hi > 0.0 { lo / hi } else { 0.0 }
}

impl RuntimeError {
    /// The degenerated partition this error reports, if any (a coordinate-partitioning
    /// closure's dependent block (nearly) singular): callers that know how the run was set up
    /// can add their own way out (`mbs simulate`: the scenario's `repartition`).
    pub fn degenerate_partition(&self) -> Option<&DegeneratePartition> {
        match self {
            RuntimeError::ClosureNotConverged { partition, .. }
            | RuntimeError::SingularClosingJacobian { partition, .. } => partition.as_ref(),
            RuntimeError::StalledAtDegeneratePartition { partition, .. } => Some(partition),
            _ => None,
        }
    }

    /// Attach the conditioning `ratio()` of the closing Jacobian to a
    /// [`RuntimeError::ClosureNotConverged`]; other errors pass unchanged.
    pub(crate) fn with_conditioning(self, ratio: impl FnOnce() -> f64) -> Self {
        match self {
            RuntimeError::ClosureNotConverged {
                time,
                constraint,
                at,
                residual,
                iterations,
                partition,
                ..
            } => RuntimeError::ClosureNotConverged {
                jacobian_conditioning: Some(ratio()),
                time,
                constraint,
                at,
                residual,
                iterations,
                partition,
            },
            other => other,
        }
    }
}

impl RuntimeError {
    /// Mark a [`RuntimeError::ClosureNotConverged`] or [`RuntimeError::SingularClosingJacobian`]
    /// of a partitioning `closure` as a degenerated partition when the LU pivot ratio of its
    /// dependent block, `pivot_ratio()`, or the `σ_min/σ_max` already attached
    /// ([`RuntimeError::with_conditioning`]) is below [`NEARLY_SINGULAR_CONDITIONING`] (always
    /// for a singular block); other errors pass unchanged.
    pub(crate) fn with_partition(
        self,
        closure: ClosureKind,
        pivot_ratio: impl FnOnce() -> f64,
    ) -> Self {
        let note = |ratio: f64| DegeneratePartition {
            closure,
            dependent: String::new(),
            pivot_ratio: ratio,
        };
        match self {
            RuntimeError::ClosureNotConverged {
                jacobian_conditioning,
                time,
                constraint,
                at,
                residual,
                iterations,
                partition: None,
            } => {
                let ratio = pivot_ratio();
                // Either figure (they differ by the columns' units, m against rad).
                let nearly_singular = !(ratio >= NEARLY_SINGULAR_CONDITIONING)
                    || jacobian_conditioning.is_some_and(|c| !(c >= NEARLY_SINGULAR_CONDITIONING));
                RuntimeError::ClosureNotConverged {
                    jacobian_conditioning,
                    time,
                    constraint,
                    at,
                    residual,
                    iterations,
                    partition: nearly_singular.then(|| note(ratio)),
                }
            }
            RuntimeError::SingularClosingJacobian {
                time,
                constraint,
                at,
                pivot,
                residual,
                partition: None,
            } => RuntimeError::SingularClosingJacobian {
                time,
                constraint,
                at,
                pivot,
                residual,
                partition: Some(note(pivot_ratio())),
            },
            other => other,
        }
    }
}

/// The error for a mass matrix whose factorization failed with `s`; `at` names row `s.row`.
/// A negative pivot beyond the singularity threshold (`1e-13` of the scale) means the matrix
/// is indefinite, anything else that it is singular.
pub(crate) fn mass_matrix_error(
    what: &'static str,
    time: f64,
    s: Singular,
    at: String,
) -> RuntimeError {
    let problem = if s.pivot < -1e-13 * s.scale {
        MatrixProblem::NotPositiveDefinite
    } else {
        MatrixProblem::Singular
    };
    RuntimeError::MassMatrix {
        what,
        problem,
        time,
        row: s.row,
        at,
        pivot: s.pivot,
        scale: s.scale,
    }
}

impl RuntimeError {
    /// This error with what it reports by index named by `model`'s spec names (see
    /// [`ErrorNames::name`]): "closure `joint_1` (x)", "generalized force of `l_1`",
    /// "coordinate `theta`". Allocates; meant for the error path.
    pub fn named<M: crate::model::Multibody + ?Sized>(self, model: &M) -> Self {
        ErrorNames::of(model).name(self)
    }

    /// A [`RuntimeError::NonFinite`] or [`RuntimeError::SingularMatrix`] without a name gets
    /// `name(index)` (a system's state component, which only the system can name); other
    /// errors pass unchanged.
    pub(crate) fn with_state_name(self, name: impl Fn(usize) -> String) -> Self {
        match self {
            RuntimeError::NonFinite {
                quantity,
                index,
                at,
                time,
            } if at.is_empty() => RuntimeError::NonFinite {
                quantity,
                index,
                at: name(index),
                time,
            },
            RuntimeError::SingularMatrix {
                what,
                time,
                row,
                at,
                pivot,
            } if at.is_empty() => RuntimeError::SingularMatrix {
                what,
                time,
                row,
                at: name(row),
                pivot,
            },
            other => other,
        }
    }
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
            at: String::new(),
            time,
        }),
    }
}
