//! The fixed-size model interface: what a generated model offers besides [`Multibody`] when
//! its sizes are compile-time constants. [`FixedEvaluation`] is core-only; [`FixedMultibody`]
//! (a [`Multibody`]) needs the `std` feature.

#[cfg(feature = "std")]
use crate::model::Multibody;

/// The combined open-loop evaluation at one state in fixed-size arrays (`N = f^b`, `Q = q`);
/// the generated `…Evaluation` type is this struct.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedEvaluation<const N: usize, const Q: usize> {
    /// `M^b` (kg, kg m, kg m²), symmetric, row-major.
    pub mass_matrix: [[f64; N]; N],
    /// `k^b`: Coriolis, centrifugal, gyroscopic and coupling forces (N, N m).
    pub k: [f64; N],
    /// `q^b`: gravity and applied forces and torques (N, N m).
    pub q: [f64; N],
    /// `c`: closing-condition residuals (m, rad).
    pub c: [f64; Q],
    /// `C = ∂c/∂y^b`, row-major.
    pub closing_jacobian: [[f64; N]; Q],
    /// `γ` with `C ÿ^b + γ = 0` (m/s², rad/s²).
    pub gamma: [f64; Q],
}

impl<const N: usize, const Q: usize> FixedEvaluation<N, Q> {
    /// All zeros.
    pub const ZERO: Self = FixedEvaluation {
        mass_matrix: [[0.0; N]; N],
        k: [0.0; N],
        q: [0.0; N],
        c: [0.0; Q],
        closing_jacobian: [[0.0; N]; Q],
        gamma: [0.0; Q],
    };
}

impl<const N: usize, const Q: usize> Default for FixedEvaluation<N, Q> {
    fn default() -> Self {
        Self::ZERO
    }
}

#[cfg(feature = "std")]
/// A [`Multibody`] with `N = f^b` open-loop coordinates, `Q = q` closing conditions and `U`
/// inputs fixed at compile time, evaluated on arrays. The generated code implements it by
/// calling its fixed-size functions directly; the results equal those of the [`Multibody`]
/// methods. Infallible: arrays cannot have the wrong length.
pub trait FixedMultibody<const N: usize, const Q: usize, const U: usize>: Multibody {
    /// For each open-loop coordinate, whether it is minimal (independent).
    const MINIMAL: [bool; N];

    /// Whether the closing conditions depend on time (a closure on a frame a prescribed
    /// coordinate moves; see [`Multibody::closures_depend_on_time`]). Default `false`.
    const CLOSURES_DEPEND_ON_TIME: bool = false;

    /// `c(y^b)` (m, rad) into `c`. Where the closures depend on time, at `t = 0` (use
    /// [`FixedMultibody::closing_conditions_fixed_at`]).
    fn closing_conditions_fixed(&self, y: &[f64; N], c: &mut [f64; Q]);

    /// `C = ∂c/∂y^b` (row-major) into `cj`. Where the closures depend on time, at `t = 0`
    /// (use [`FixedMultibody::closing_jacobian_fixed_at`]).
    fn closing_jacobian_fixed(&self, y: &[f64; N], cj: &mut [[f64; N]; Q]);

    /// `c(y^b, t)` (m, rad) at time `t` (s) into `c`. Default:
    /// [`FixedMultibody::closing_conditions_fixed`].
    fn closing_conditions_fixed_at(&self, y: &[f64; N], t: f64, c: &mut [f64; Q]) {
        let _ = t;
        self.closing_conditions_fixed(y, c);
    }

    /// `C = ∂c/∂y^b` at `(y^b, t)` (row-major) into `cj`. Default:
    /// [`FixedMultibody::closing_jacobian_fixed`].
    fn closing_jacobian_fixed_at(&self, y: &[f64; N], t: f64, cj: &mut [[f64; N]; Q]) {
        let _ = t;
        self.closing_jacobian_fixed(y, cj);
    }

    /// `c_t = ∂c/∂t` (m/s, rad/s) at `(y^b, t)` into `c_t`: `C ẏ^b + c_t = 0`. Default: zeros.
    fn closing_rate_fixed(&self, y: &[f64; N], t: f64, c_t: &mut [f64; Q]) {
        let _ = (y, t);
        *c_t = [0.0; Q];
    }

    /// Whether the closing conditions depend on the inputs (a closure on a frame that a
    /// prescribed coordinate given by inputs moves; see
    /// [`Multibody::closures_depend_on_inputs`]). Then the `…_at` methods above evaluate them
    /// at `u = 0`: use the `…_with_inputs` ones. Default `false`.
    const CLOSURES_DEPEND_ON_INPUTS: bool = false;

    /// `c(y^b, u, t)` (m, rad) at inputs `u` and time `t` (s) into `c`. Default:
    /// [`FixedMultibody::closing_conditions_fixed_at`] (`u` not read).
    fn closing_conditions_fixed_with_inputs(
        &self,
        y: &[f64; N],
        u: &[f64; U],
        t: f64,
        c: &mut [f64; Q],
    ) {
        let _ = u;
        self.closing_conditions_fixed_at(y, t, c);
    }

    /// `C = ∂c/∂y^b` at `(y^b, u, t)` (row-major) into `cj`. Default:
    /// [`FixedMultibody::closing_jacobian_fixed_at`].
    fn closing_jacobian_fixed_with_inputs(
        &self,
        y: &[f64; N],
        u: &[f64; U],
        t: f64,
        cj: &mut [[f64; N]; Q],
    ) {
        let _ = u;
        self.closing_jacobian_fixed_at(y, t, cj);
    }

    /// `c_t` (m/s, rad/s) at `(y^b, u, t)` into `c_t`, with the prescribed velocities the
    /// inputs give. Default: [`FixedMultibody::closing_rate_fixed`].
    fn closing_rate_fixed_with_inputs(
        &self,
        y: &[f64; N],
        u: &[f64; U],
        t: f64,
        c_t: &mut [f64; Q],
    ) {
        let _ = u;
        self.closing_rate_fixed(y, t, c_t);
    }

    /// `M^b`, `k^b`, `q^b`, `c`, `C`, `γ` at `(y^b, ẏ^b)`, inputs `u` (N, N m) and time `t`
    /// (s), into `out`.
    fn evaluate_fixed(
        &self,
        y: &[f64; N],
        yd: &[f64; N],
        u: &[f64; U],
        t: f64,
        out: &mut FixedEvaluation<N, Q>,
    );
}
