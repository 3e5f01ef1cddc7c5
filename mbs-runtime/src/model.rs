//! The trait every multibody model implements: the generated code (one `impl` per spec, from
//! `mbs-codegen`) and the generic solver ([`crate::generic`]) alike, so that simulation,
//! statics and linearization run on either.
//!
//! A model describes the *open loop*: `f^b` coordinates `y^b` with
//! `M^b(y^b) ÿ^b + k^b(y^b, ẏ^b) = q^b(y^b, ẏ^b, u, t)` and `q` closing conditions
//! `c(y^b) = 0`, with `C = ∂c/∂y^b` and `γ` such that `C ÿ^b + γ = 0` on the constraint
//! manifold. Closures on a frame that a prescribed coordinate moves depend on time as well:
//! `c(y^b, t) = 0`, `C ẏ^b + c_t = 0` ([`Multibody::closures_depend_on_time`]), and on the
//! inputs where that coordinate is given by inputs: `c(y^b, u, t) = 0`
//! ([`Multibody::closures_depend_on_inputs`]). Reducing it to the minimal coordinates is the
//! runtime's job (`crate::closed_loop`).
//!
//! # Layout
//! Matrices are written column-major into [`nalgebra::DMatrix`] buffers that the caller allocates
//! once with [`Evaluation::new`] and friends; no method allocates.

use nalgebra::{DMatrix, DVector};

/// The sizes of a model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Dimensions {
    /// `f^b`: open-loop generalized coordinates `y^b`.
    pub open_coordinates: usize,
    /// `f`: minimal coordinates after loop closure (`f = f^b − q`).
    pub minimal_coordinates: usize,
    /// `q`: scalar closing conditions.
    pub constraints: usize,
    /// Inputs `u`.
    pub inputs: usize,
    /// Scalar output components (2 per output in the plane, 3 in space).
    pub outputs: usize,
}

/// An error from evaluating a model.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A slice or buffer had the wrong length.
    #[error("`{argument}` has length {actual}, the model needs {expected}")]
    Dimension {
        /// Which argument.
        argument: &'static str,
        /// What the model needs.
        expected: usize,
        /// What it got.
        actual: usize,
    },
    /// No parameter of that name exists.
    #[error("unknown parameter `{name}`")]
    UnknownParameter {
        /// The name asked for.
        name: String,
    },
    /// The model was generated without this function (e.g. its residual Jacobians with
    /// `jacobians = "none"`).
    #[error("`{function}` was not generated for this model: {reason}")]
    NotGenerated {
        /// The trait method called.
        function: &'static str,
        /// Why, and how to generate it.
        reason: &'static str,
    },
    /// A parameter value the model cannot run with, rejected by
    /// [`Multibody::set_parameter`] (which then leaves every parameter as it was): not finite,
    /// or making a value the physics constrains invalid (a mass or an inertia that is not
    /// positive), directly or through a derived parameter that follows it.
    #[error("parameter `{name}` = {value} rejected: {reason}")]
    InvalidParameter {
        /// The parameter that was set.
        name: String,
        /// The value it was given.
        value: f64,
        /// What became invalid, by spec name (e.g. "d_A, derived from k_A, became NaN").
        reason: String,
    },
}

/// The combined open-loop evaluation at one state: everything the dynamics need.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// `M^b` (f^b × f^b), symmetric, kg / kg m / kg m².
    pub mass_matrix: DMatrix<f64>,
    /// `k^b` (f^b): Coriolis, centrifugal and gyroscopic forces plus coupling (spring and damper)
    /// forces, N or N m per coordinate.
    pub k: DVector<f64>,
    /// `q^b` (f^b): gravity and applied forces and torques, N or N m per coordinate.
    pub q: DVector<f64>,
    /// `c(y^b)` (q): closing-condition residuals (m or rad).
    pub c: DVector<f64>,
    /// `C = ∂c/∂y^b` (q × f^b).
    pub closing_jacobian: DMatrix<f64>,
    /// `γ` (q): `C ÿ^b + γ = 0`, i.e. `γ = (∂(C ẏ^b)/∂y^b) ẏ^b` (with the time derivatives of
    /// `C ẏ^b + c_t` where the closures depend on time).
    pub gamma: DVector<f64>,
}

impl Evaluation {
    /// Buffers sized for `dims`, filled with zeros.
    pub fn new(dims: Dimensions) -> Self {
        let (n, m) = (dims.open_coordinates, dims.constraints);
        Evaluation {
            mass_matrix: DMatrix::zeros(n, n),
            k: DVector::zeros(n),
            q: DVector::zeros(n),
            c: DVector::zeros(m),
            closing_jacobian: DMatrix::zeros(m, n),
            gamma: DVector::zeros(m),
        }
    }
}

/// Exact Jacobians of the open-loop residual `r = M^b ÿ^b + k^b − q^b` at a state and a given
/// `ÿ^b`, for linearization.
#[derive(Clone, Debug, PartialEq)]
pub struct ResidualJacobians {
    /// `∂r/∂y^b` (f^b × f^b).
    pub d_coordinates: DMatrix<f64>,
    /// `∂r/∂ẏ^b` (f^b × f^b).
    pub d_velocities: DMatrix<f64>,
    /// `∂r/∂u` (f^b × inputs).
    pub d_inputs: DMatrix<f64>,
}

impl ResidualJacobians {
    /// Buffers sized for `dims`, filled with zeros.
    pub fn new(dims: Dimensions) -> Self {
        let n = dims.open_coordinates;
        ResidualJacobians {
            d_coordinates: DMatrix::zeros(n, n),
            d_velocities: DMatrix::zeros(n, n),
            d_inputs: DMatrix::zeros(n, dims.inputs),
        }
    }
}

/// Names of a model's coordinates, inputs, outputs and parameters.
pub trait ModelNames {
    /// Name of open-loop coordinate `i` (`0 ≤ i < f^b`).
    fn coordinate_name(&self, i: usize) -> &str;
    /// Name of input `i`.
    fn input_name(&self, i: usize) -> &str;
    /// Name of scalar output component `i`, e.g. `a_cabin_x`.
    fn output_name(&self, i: usize) -> &str;
    /// Number of parameters.
    fn parameter_count(&self) -> usize;
    /// Name of parameter `i`.
    fn parameter_name(&self, i: usize) -> &str;
    /// Name of the closure (`[[closures]]` entry) that scalar closing condition `i`
    /// (`0 ≤ i < q`) belongs to, e.g. `joint_1`. Default: `""` (unnamed; errors then say
    /// "closing condition i").
    fn constraint_name(&self, _i: usize) -> &str {
        ""
    }
    /// Which component of its closure closing condition `i` is: `x`, `y`, `z` (a point
    /// closure, world components) or `rotation about y` (a rotation closure, axis in frame
    /// `a`). Default: `""`.
    fn constraint_component(&self, _i: usize) -> &str {
        ""
    }
    /// The unit of open-loop coordinate `i`: `"m"` (translational) or `"rad"` (rotational).
    /// The loop closures' pivot figure scales a translational column by the model's length
    /// and leaves a rotational one ([`crate::closed_loop::figure_scales`]). Default: `""`
    /// (unknown; the column is left unscaled, as a rotational one).
    fn coordinate_unit(&self, _i: usize) -> &str {
        ""
    }
}

/// An open-loop multibody model with closing conditions.
///
/// All slices are checked against [`Dimensions`]; a wrong length is a
/// [`ModelError::Dimension`], never a panic.
pub trait Multibody: ModelNames {
    /// The model's sizes.
    fn dimensions(&self) -> Dimensions;

    /// For each open-loop coordinate, whether it is minimal (independent).
    fn is_minimal(&self, i: usize) -> bool;

    /// The reference configuration `y^b` (m, rad), the starting guess for loop closure.
    fn reference_coordinates(&self, y: &mut [f64]) -> Result<(), ModelError>;

    /// Current value of a parameter (literal or derived).
    fn parameter(&self, name: &str) -> Option<f64>;

    /// Set a parameter. Derived parameters that depend on it follow their definitions; setting
    /// a derived parameter overrides its definition from then on (so `d = sqrt(k)` can be set
    /// to zero to switch a damper off).
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), ModelError>;

    /// Evaluate `M^b`, `k^b`, `q^b`, `c`, `C` and `γ` at `(y^b, ẏ^b, u, t)` in one pass.
    fn evaluate(
        &self,
        y: &[f64],
        yd: &[f64],
        u: &[f64],
        t: f64,
        out: &mut Evaluation,
    ) -> Result<(), ModelError>;

    /// Closing conditions `c(y^b)` alone (for Newton iterations on the dependent coordinates).
    ///
    /// A model whose closures move with time ([`Multibody::closures_depend_on_time`]) answers
    /// [`ModelError::NotGenerated`] here: call [`Multibody::closing_conditions_at`].
    fn closing_conditions(&self, y: &[f64], c: &mut [f64]) -> Result<(), ModelError>;

    /// Closing Jacobian `C(y^b)` alone, column-major into `cj` (q × f^b).
    ///
    /// A model whose closures move with time answers [`ModelError::NotGenerated`] here: call
    /// [`Multibody::closing_jacobian_at`].
    fn closing_jacobian(&self, y: &[f64], cj: &mut DMatrix<f64>) -> Result<(), ModelError>;

    /// Outputs (world components of point positions, velocities, accelerations), given `ÿ^b`.
    ///
    /// A model whose outputs move with time or inputs ([`Multibody::outputs_depend_on_time`])
    /// answers [`ModelError::NotGenerated`] here: call [`Multibody::outputs_at`].
    fn outputs(
        &self,
        y: &[f64],
        yd: &[f64],
        ydd: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError>;

    /// The model's size `ℓ` (m): the largest distance of a point or a frame origin from the
    /// world origin at the reference configuration (prescribed motions at `t = 0`). The loop
    /// closures scale their Newton tolerance on length conditions by it
    /// ([`crate::ClosureOptions`]). Default 1 m.
    fn characteristic_length(&self) -> f64 {
        1.0
    }

    /// Whether the closing conditions depend on time `t` (s): a closure on a frame that a
    /// prescribed coordinate moves (a driven crank in a closed loop). Then `c(y^b, t)`,
    /// `C ẏ^b + c_t = 0` on the velocity level ([`Multibody::closing_rate`]) and `γ` holds the
    /// time derivatives (`C ÿ^b + γ = 0` with `γ = d(C ẏ^b + c_t)/dt` at `ÿ^b = 0`). Default
    /// `false` (scleronomic closures).
    fn closures_depend_on_time(&self) -> bool {
        false
    }

    /// Whether the closing conditions depend on the inputs `u`: a closure on a frame that a
    /// prescribed coordinate given by inputs moves (a crank turned by a motor's commanded
    /// angle, `prescribed = "u_phi"` with `prescribed_velocity`/`prescribed_acceleration`).
    /// Then `c(y^b, u, t)`, `c_t` holds the given velocity and `γ` the given acceleration, and
    /// only the input-taking methods ([`Multibody::closing_conditions_with_inputs`],
    /// [`Multibody::closing_jacobian_with_inputs`], [`Multibody::closing_rate_with_inputs`])
    /// evaluate them; the time-only ones answer [`ModelError::NotGenerated`] naming them. Such
    /// closures depend on time as well ([`Multibody::closures_depend_on_time`]). Default
    /// `false`.
    fn closures_depend_on_inputs(&self) -> bool {
        false
    }

    /// Closing conditions `c(y^b, u, t)` (m, rad) at inputs `u` and time `t` (s). Default:
    /// [`Multibody::closing_conditions_at`] (closures that do not depend on the inputs; `u` is
    /// not read).
    fn closing_conditions_with_inputs(
        &self,
        y: &[f64],
        u: &[f64],
        t: f64,
        c: &mut [f64],
    ) -> Result<(), ModelError> {
        let _ = u;
        self.closing_conditions_at(y, t, c)
    }

    /// Closing Jacobian `C = ∂c/∂y^b` at `(y^b, u, t)`, column-major into `cj` (q × f^b).
    /// Default: [`Multibody::closing_jacobian_at`].
    fn closing_jacobian_with_inputs(
        &self,
        y: &[f64],
        u: &[f64],
        t: f64,
        cj: &mut DMatrix<f64>,
    ) -> Result<(), ModelError> {
        let _ = u;
        self.closing_jacobian_at(y, t, cj)
    }

    /// `c_t = ∂c/∂t` (m/s, rad/s) at `(y^b, u, t)` into `c_t` (q), with the prescribed
    /// velocities the inputs give: `C ẏ^b + c_t = 0`. Default: [`Multibody::closing_rate`].
    fn closing_rate_with_inputs(
        &self,
        y: &[f64],
        u: &[f64],
        t: f64,
        c_t: &mut [f64],
    ) -> Result<(), ModelError> {
        let _ = u;
        self.closing_rate(y, t, c_t)
    }

    /// Whether the outputs depend on `t` or the inputs `u` (a point a prescribed coordinate
    /// moves). Default `false`.
    fn outputs_depend_on_time(&self) -> bool {
        false
    }

    /// Closing conditions `c(y^b, t)` (m, rad) at time `t` (s). Default:
    /// [`Multibody::closing_conditions`] (closures that do not depend on time). A model whose
    /// closures depend on the inputs ([`Multibody::closures_depend_on_inputs`]) answers
    /// [`ModelError::NotGenerated`] here: call [`Multibody::closing_conditions_with_inputs`].
    fn closing_conditions_at(&self, y: &[f64], t: f64, c: &mut [f64]) -> Result<(), ModelError> {
        let _ = t;
        self.closing_conditions(y, c)
    }

    /// Closing Jacobian `C = ∂c/∂y^b` at `(y^b, t)`, column-major into `cj` (q × f^b).
    /// Default: [`Multibody::closing_jacobian`]. Refused where the closures depend on the
    /// inputs: call [`Multibody::closing_jacobian_with_inputs`].
    fn closing_jacobian_at(
        &self,
        y: &[f64],
        t: f64,
        cj: &mut DMatrix<f64>,
    ) -> Result<(), ModelError> {
        let _ = t;
        self.closing_jacobian(y, cj)
    }

    /// `c_t = ∂c/∂t` (m/s, rad/s) at `(y^b, t)` into `c_t` (q): the velocity constraint is
    /// `C ẏ^b + c_t = 0`. Default: zeros (closures that do not depend on time). Refused where
    /// the closures depend on the inputs: call [`Multibody::closing_rate_with_inputs`].
    fn closing_rate(&self, y: &[f64], t: f64, c_t: &mut [f64]) -> Result<(), ModelError> {
        let _ = t;
        check_len("y", y, self.dimensions().open_coordinates)?;
        check_len("c_t", c_t, self.dimensions().constraints)?;
        c_t.fill(0.0);
        Ok(())
    }

    /// Outputs at inputs `u` and time `t` (s), given `ÿ^b`: as [`Multibody::outputs`], for
    /// points that prescribed coordinates move too. Default: [`Multibody::outputs`].
    fn outputs_at(
        &self,
        y: &[f64],
        yd: &[f64],
        ydd: &[f64],
        u: &[f64],
        t: f64,
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        let _ = (u, t);
        self.outputs(y, yd, ydd, out)
    }

    /// Potential energy (J) of gravity and of the springs of the couplings at `y^b`:
    /// `V = −Σ m_i gᵀ r_Ci + Σ ½ k_j δ_j²`. With dampers and loads off, `½ ẏᵀ M ẏ + V` is
    /// conserved, which the energy tests use.
    fn potential_energy(&self, y: &[f64]) -> Result<f64, ModelError>;

    /// Jacobians of `M^b ÿ^b + k^b − q^b` with respect to `y^b`, `ẏ^b` and `u`.
    fn residual_jacobians(
        &self,
        y: &[f64],
        yd: &[f64],
        ydd: &[f64],
        u: &[f64],
        t: f64,
        out: &mut ResidualJacobians,
    ) -> Result<(), ModelError>;
}

/// Check a slice's length: the helper every implementation uses.
pub fn check_len(argument: &'static str, slice: &[f64], expected: usize) -> Result<(), ModelError> {
    if slice.len() == expected {
        Ok(())
    } else {
        Err(ModelError::Dimension {
            argument,
            expected,
            actual: slice.len(),
        })
    }
}

/// Check that a matrix is `rows × cols`; the error counts entries, as [`check_len`] does.
#[inline]
pub fn check_matrix(
    argument: &'static str,
    matrix: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), ModelError> {
    if matrix.nrows() == rows && matrix.ncols() == cols {
        Ok(())
    } else {
        Err(ModelError::Dimension {
            argument,
            expected: rows * cols,
            actual: matrix.nrows() * matrix.ncols(),
        })
    }
}
