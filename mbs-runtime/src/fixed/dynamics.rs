//! The core-only model interface: what a generated model offers without `std` (no
//! allocation, no `nalgebra` buffers, no errors: arrays cannot have the wrong length), for an
//! observer or a controller on a microcontroller. With `std`, the same model also implements
//! [`crate::Multibody`] and [`crate::FixedMultibody`], whose results are these.

use super::model::FixedEvaluation;

/// A model with `N = f^b` open-loop coordinates, `Q = q` closing conditions, `U` inputs and
/// `O` scalar output components, evaluated on arrays. The generated `…Model` implements it in
/// every build, `#![no_std]` included.
///
/// Method names differ from [`crate::Multibody`]'s so that both traits can be in scope.
pub trait FixedDynamics<const N: usize, const Q: usize, const U: usize, const O: usize> {
    /// For each open-loop coordinate, whether it is minimal (independent).
    const IS_MINIMAL: [bool; N];

    /// `M^b`, `k^b`, `q^b`, `c`, `C`, `γ` at `(y^b, ẏ^b)` (m, rad; m/s, rad/s), inputs `u`
    /// (N, N m) and time `t` (s), into `out`.
    fn dynamics(
        &self,
        y: &[f64; N],
        yd: &[f64; N],
        u: &[f64; U],
        t: f64,
        out: &mut FixedEvaluation<N, Q>,
    );

    /// `c(y^b)` (m, rad) into `c`. Where the closures depend on time (a closure a prescribed
    /// coordinate moves), at `t = 0` (and `u = 0`): use [`FixedDynamics::constraints_at`]
    /// (or [`FixedDynamics::constraints_with_inputs`]).
    fn constraints(&self, y: &[f64; N], c: &mut [f64; Q]);

    /// `C = ∂c/∂y^b` (row-major) into `cj`. Where the closures depend on time, at `t = 0`:
    /// use [`FixedDynamics::constraint_jacobian_at`].
    fn constraint_jacobian(&self, y: &[f64; N], cj: &mut [[f64; N]; Q]);

    /// The outputs (world components of point positions, velocities, accelerations: m, m/s,
    /// m/s²) given `ÿ^b` (m/s², rad/s²), into `out`. Where a prescribed coordinate moves an
    /// output's point, at `t = 0`, `u = 0`: use [`FixedDynamics::output_values_at`].
    fn output_values(&self, y: &[f64; N], yd: &[f64; N], ydd: &[f64; N], out: &mut [f64; O]);

    /// `c(y^b, t)` (m, rad) at time `t` (s) into `c`. Default: [`FixedDynamics::constraints`].
    fn constraints_at(&self, y: &[f64; N], t: f64, c: &mut [f64; Q]) {
        let _ = t;
        self.constraints(y, c);
    }

    /// `C = ∂c/∂y^b` at `(y^b, t)` (row-major) into `cj`. Default:
    /// [`FixedDynamics::constraint_jacobian`].
    fn constraint_jacobian_at(&self, y: &[f64; N], t: f64, cj: &mut [[f64; N]; Q]) {
        let _ = t;
        self.constraint_jacobian(y, cj);
    }

    /// `c_t = ∂c/∂t` (m/s, rad/s) at `(y^b, t)` into `c_t`, so that `C ẏ^b + c_t = 0`.
    /// Default: zeros.
    fn constraint_rate(&self, y: &[f64; N], t: f64, c_t: &mut [f64; Q]) {
        let _ = (y, t);
        *c_t = [0.0; Q];
    }

    /// `c(y^b, u, t)` (m, rad) at inputs `u` and time `t` (s) into `c`: where a prescribed
    /// coordinate given by inputs moves a closure, [`FixedDynamics::constraints_at`] takes
    /// `u = 0` and this is the one to call. Default: [`FixedDynamics::constraints_at`].
    fn constraints_with_inputs(&self, y: &[f64; N], u: &[f64; U], t: f64, c: &mut [f64; Q]) {
        let _ = u;
        self.constraints_at(y, t, c);
    }

    /// `C = ∂c/∂y^b` at `(y^b, u, t)` (row-major) into `cj`. Default:
    /// [`FixedDynamics::constraint_jacobian_at`].
    fn constraint_jacobian_with_inputs(
        &self,
        y: &[f64; N],
        u: &[f64; U],
        t: f64,
        cj: &mut [[f64; N]; Q],
    ) {
        let _ = u;
        self.constraint_jacobian_at(y, t, cj);
    }

    /// `c_t` (m/s, rad/s) at `(y^b, u, t)` into `c_t`, with the prescribed velocities the
    /// inputs give. Default: [`FixedDynamics::constraint_rate`].
    fn constraint_rate_with_inputs(&self, y: &[f64; N], u: &[f64; U], t: f64, c_t: &mut [f64; Q]) {
        let _ = u;
        self.constraint_rate(y, t, c_t);
    }

    /// The outputs at inputs `u` and time `t` (s). Default: [`FixedDynamics::output_values`].
    fn output_values_at(
        &self,
        y: &[f64; N],
        yd: &[f64; N],
        ydd: &[f64; N],
        u: &[f64; U],
        t: f64,
        out: &mut [f64; O],
    ) {
        let _ = (u, t);
        self.output_values(y, yd, ydd, out);
    }
}
