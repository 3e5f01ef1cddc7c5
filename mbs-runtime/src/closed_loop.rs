//! Closed loops by coordinate partitioning: the motion in the minimal coordinates `y`.
//!
//! The open-loop coordinates `y^b` split into the minimal ones `y` (flagged by
//! [`Multibody::is_minimal`]) and the dependent ones `y_d`. Given `y`, Newton with
//! `C_d = ∂c/∂y_d` solves `c(y^b) = 0` for `y_d` (warm-started from the last solution); then
//! `ẏ^b = J ẏ` with `J = ∂y^b/∂y = [I; −C_d⁻¹ C_i]` (rows in `y^b` order), and
//! `ÿ^b = J ÿ + j̄` with `j̄_i = 0`, `C_d j̄_d = −γ`. Projecting the open-loop equations with
//! `Jᵀ` eliminates the constraint forces:
//!
//! `(Jᵀ M^b J) ÿ = Jᵀ (q^b − k^b − M^b j̄)`.
//!
//! [`Partitioning`] holds every buffer this needs, so a call allocates nothing.
//!
//! ```
//! # use mbs_runtime::{Multibody, Partitioning};
//! # fn demo(model: &dyn Multibody) -> Result<(), mbs_runtime::RuntimeError> {
//! let dims = model.dimensions();
//! let mut closure = Partitioning::new(model)?;
//! let (y, yd) = (vec![0.1; dims.minimal_coordinates], vec![0.0; dims.minimal_coordinates]);
//! let u = vec![0.0; dims.inputs];
//! let mut ydd = vec![0.0; dims.minimal_coordinates];
//! closure.accelerations(model, 0.0, &y, &yd, &u, &mut ydd)?;
//! let open_loop_configuration = closure.open_coordinates();
//! # let _ = open_loop_configuration; Ok(()) }
//! ```

use nalgebra::{DMatrix, DVector};

use crate::dense::Lu;
use crate::error::{RuntimeError, check_finite};
use crate::model::{Dimensions, Evaluation, Multibody, check_len};

/// Settings of the Newton iteration on the closing conditions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosureOptions {
    /// Converged when `max |c_i| ≤ tolerance` (m or rad). Default `1e-12`.
    pub tolerance: f64,
    /// Newton iterations before giving up. Default 30.
    pub max_iterations: usize,
}

impl Default for ClosureOptions {
    fn default() -> Self {
        ClosureOptions {
            tolerance: 1e-12,
            max_iterations: 30,
        }
    }
}

/// Which open-loop coordinates are minimal, checked against the model's dimensions.
pub(crate) fn split_coordinates<M: Multibody + ?Sized>(
    model: &M,
) -> Result<(Vec<usize>, Vec<usize>), RuntimeError> {
    let dims = model.dimensions();
    let (minimal, dependent): (Vec<usize>, Vec<usize>) =
        (0..dims.open_coordinates).partition(|&i| model.is_minimal(i));
    if minimal.len() != dims.minimal_coordinates
        || dependent.len() != dims.constraints
        || dims.minimal_coordinates + dims.constraints != dims.open_coordinates
    {
        return Err(RuntimeError::Partition {
            marked: minimal.len(),
            expected: dims.minimal_coordinates,
            open: dims.open_coordinates,
            constraints: dims.constraints,
        });
    }
    Ok((minimal, dependent))
}

/// Index and magnitude of the largest entry.
pub(crate) fn max_abs(values: &[f64]) -> (usize, f64) {
    values
        .iter()
        .enumerate()
        .fold((0, 0.0), |(bi, bv), (i, v)| {
            if v.abs() > bv || v.is_nan() {
                (i, v.abs())
            } else {
                (bi, bv)
            }
        })
}

/// Workspace for coordinate partitioning: loop closure and the reduced equations of motion.
#[derive(Clone, Debug)]
pub struct Partitioning {
    dims: Dimensions,
    minimal: Vec<usize>,
    dependent: Vec<usize>,
    options: ClosureOptions,
    yb: DVector<f64>,
    ydb: DVector<f64>,
    yddb: DVector<f64>,
    c: DVector<f64>,
    cj: DMatrix<f64>,
    cd: Lu,
    jac: DMatrix<f64>,
    jbar: DVector<f64>,
    eval: Evaluation,
    mj: DMatrix<f64>,
    m_red: DMatrix<f64>,
    rhs: DVector<f64>,
    work_fb: DVector<f64>,
    work_q: DVector<f64>,
    mr: Lu,
}

impl Partitioning {
    /// A workspace for `model`, warm-started at its reference configuration.
    pub fn new<M: Multibody + ?Sized>(model: &M) -> Result<Self, RuntimeError> {
        Self::with_options(model, ClosureOptions::default())
    }

    /// As [`Partitioning::new`] with explicit Newton settings.
    pub fn with_options<M: Multibody + ?Sized>(
        model: &M,
        options: ClosureOptions,
    ) -> Result<Self, RuntimeError> {
        let dims = model.dimensions();
        let (minimal, dependent) = split_coordinates(model)?;
        let (n, f, q) = (
            dims.open_coordinates,
            dims.minimal_coordinates,
            dims.constraints,
        );
        let mut yb = DVector::zeros(n);
        model.reference_coordinates(yb.as_mut_slice())?;
        Ok(Partitioning {
            dims,
            minimal,
            dependent,
            options,
            yb,
            ydb: DVector::zeros(n),
            yddb: DVector::zeros(n),
            c: DVector::zeros(q),
            cj: DMatrix::zeros(q, n),
            cd: Lu::new(q),
            jac: DMatrix::zeros(n, f),
            jbar: DVector::zeros(n),
            eval: Evaluation::new(dims),
            mj: DMatrix::zeros(n, f),
            m_red: DMatrix::zeros(f, f),
            rhs: DVector::zeros(f),
            work_fb: DVector::zeros(n),
            work_q: DVector::zeros(q),
            mr: Lu::new(f),
        })
    }

    /// The model's sizes.
    pub fn dimensions(&self) -> Dimensions {
        self.dims
    }

    /// Indices (into `y^b`) of the minimal coordinates, in the order of `y`.
    pub fn minimal_indices(&self) -> &[usize] {
        &self.minimal
    }

    /// Indices (into `y^b`) of the dependent coordinates.
    pub fn dependent_indices(&self) -> &[usize] {
        &self.dependent
    }

    /// Replace the warm start of the dependent coordinates by those of `yb` (all `f^b` given).
    pub fn set_warm_start(&mut self, yb: &[f64]) -> Result<(), RuntimeError> {
        check_len("yb", yb, self.dims.open_coordinates)?;
        for &d in &self.dependent {
            self.yb[d] = yb[d];
        }
        Ok(())
    }

    /// Solve `c(y^b) = 0` for the dependent coordinates at minimal coordinates `y`, and form `J`.
    pub fn close_positions<M: Multibody + ?Sized>(
        &mut self,
        model: &M,
        t: f64,
        y: &[f64],
    ) -> Result<(), RuntimeError> {
        check_len("y", y, self.dims.minimal_coordinates)?;
        check_finite("minimal coordinates", y, t)?;
        for (k, &i) in self.minimal.iter().enumerate() {
            self.yb[i] = y[k];
        }
        let mut iterations = 0;
        loop {
            model.closing_conditions(self.yb.as_slice(), self.c.as_mut_slice())?;
            let (worst, residual) = max_abs(self.c.as_slice());
            if residual <= self.options.tolerance {
                break;
            }
            if iterations >= self.options.max_iterations || !residual.is_finite() {
                return Err(RuntimeError::ClosureNotConverged {
                    time: t,
                    constraint: worst,
                    residual,
                    iterations,
                });
            }
            self.factor_dependent_jacobian(model, t)?;
            for k in 0..self.c.len() {
                self.work_q[k] = -self.c[k];
            }
            self.cd.solve_in_place(self.work_q.as_mut_slice());
            for (k, &d) in self.dependent.iter().enumerate() {
                self.yb[d] += self.work_q[k];
            }
            iterations += 1;
        }
        self.factor_dependent_jacobian(model, t)?;
        // J: identity rows for the minimal coordinates, −C_d⁻¹ C_i rows for the dependent ones.
        self.jac.fill(0.0);
        for (k, &i) in self.minimal.iter().enumerate() {
            self.jac[(i, k)] = 1.0;
            for r in 0..self.work_q.len() {
                self.work_q[r] = -self.cj[(r, i)];
            }
            self.cd.solve_in_place(self.work_q.as_mut_slice());
            for (r, &d) in self.dependent.iter().enumerate() {
                self.jac[(d, k)] = self.work_q[r];
            }
        }
        check_finite("velocity Jacobian J", self.jac.as_slice(), t)
    }

    fn factor_dependent_jacobian<M: Multibody + ?Sized>(
        &mut self,
        model: &M,
        t: f64,
    ) -> Result<(), RuntimeError> {
        model.closing_jacobian(self.yb.as_slice(), &mut self.cj)?;
        check_finite("closing Jacobian", self.cj.as_slice(), t)?;
        let cd = self.cd.matrix_mut();
        for (col, &d) in self.dependent.iter().enumerate() {
            for r in 0..self.cj.nrows() {
                cd[(r, col)] = self.cj[(r, d)];
            }
        }
        self.cd
            .factor()
            .map_err(|s| RuntimeError::SingularClosingJacobian {
                time: t,
                constraint: s.row,
                pivot: s.pivot,
                residual: max_abs(self.c.as_slice()).1,
            })
    }

    /// Dependent velocities from `C ẏ^b = 0`: `ẏ^b = J ẏ`. Call after
    /// [`Partitioning::close_positions`].
    pub fn close_velocities(&mut self, yd: &[f64]) -> Result<(), RuntimeError> {
        check_len("yd", yd, self.dims.minimal_coordinates)?;
        let yd = nalgebra::DVectorView::from_slice(yd, yd.len());
        self.ydb.gemv(1.0, &self.jac, &yd, 0.0);
        Ok(())
    }

    /// Evaluate the model at the closed state and form the reduced mass matrix and forces.
    pub fn evaluate_reduced<M: Multibody + ?Sized>(
        &mut self,
        model: &M,
        t: f64,
        u: &[f64],
    ) -> Result<(), RuntimeError> {
        model.evaluate(
            self.yb.as_slice(),
            self.ydb.as_slice(),
            u,
            t,
            &mut self.eval,
        )?;
        check_finite("mass matrix", self.eval.mass_matrix.as_slice(), t)?;
        check_finite("k", self.eval.k.as_slice(), t)?;
        check_finite("q", self.eval.q.as_slice(), t)?;
        check_finite("gamma", self.eval.gamma.as_slice(), t)?;
        // j̄: C_d j̄_d = −γ, j̄_i = 0.
        self.jbar.fill(0.0);
        for k in 0..self.work_q.len() {
            self.work_q[k] = -self.eval.gamma[k];
        }
        self.cd.solve_in_place(self.work_q.as_mut_slice());
        for (k, &d) in self.dependent.iter().enumerate() {
            self.jbar[d] = self.work_q[k];
        }
        // w = q − k − M j̄
        self.work_fb.copy_from(&self.eval.q);
        self.work_fb -= &self.eval.k;
        self.work_fb
            .gemv(-1.0, &self.eval.mass_matrix, &self.jbar, 1.0);
        self.mj.gemm(1.0, &self.eval.mass_matrix, &self.jac, 0.0);
        self.m_red.gemm_tr(1.0, &self.jac, &self.mj, 0.0);
        self.rhs.gemv_tr(1.0, &self.jac, &self.work_fb, 0.0);
        Ok(())
    }

    /// Solve the reduced equations for `ÿ` (and store `ÿ^b = J ÿ + j̄`). Call after
    /// [`Partitioning::evaluate_reduced`].
    pub fn solve_accelerations(&mut self, t: f64, ydd: &mut [f64]) -> Result<(), RuntimeError> {
        check_len("ydd", ydd, self.dims.minimal_coordinates)?;
        self.mr.matrix_mut().copy_from(&self.m_red);
        self.mr.factor().map_err(|s| RuntimeError::SingularMatrix {
            what: "reduced mass matrix",
            time: t,
            row: s.row,
            pivot: s.pivot,
        })?;
        ydd.copy_from_slice(self.rhs.as_slice());
        self.mr.solve_in_place(ydd);
        check_finite("minimal accelerations", ydd, t)?;
        let ydd = nalgebra::DVectorView::from_slice(ydd, ydd.len());
        self.yddb.copy_from(&self.jbar);
        self.yddb.gemv(1.0, &self.jac, &ydd, 1.0);
        Ok(())
    }

    /// Everything in one call: close positions and velocities at `(y, ẏ)`, evaluate at inputs
    /// `u` and time `t`, and write `ÿ`.
    pub fn accelerations<M: Multibody + ?Sized>(
        &mut self,
        model: &M,
        t: f64,
        y: &[f64],
        yd: &[f64],
        u: &[f64],
        ydd: &mut [f64],
    ) -> Result<(), RuntimeError> {
        self.close_positions(model, t, y)?;
        self.close_velocities(yd)?;
        self.evaluate_reduced(model, t, u)?;
        self.solve_accelerations(t, ydd)
    }

    /// Multipliers `λ` with `C_dᵀ λ = r_d` for an open-loop force vector `r` (`f^b`), written
    /// to `lambda` (`q`), so that `r − Cᵀ λ` vanishes on the dependent rows and
    /// `Jᵀ r = (r − Cᵀ λ)_minimal`. With `r` the open-loop residual, `Cᵀ λ` is the force the
    /// closures exert.
    pub(crate) fn dependent_multipliers(&self, r: &[f64], lambda: &mut [f64]) {
        for (k, &d) in self.dependent.iter().enumerate() {
            lambda[k] = r[d];
        }
        self.cd.solve_transpose_in_place(lambda);
    }

    /// `y^b` at the last closure (m, rad).
    pub fn open_coordinates(&self) -> &[f64] {
        self.yb.as_slice()
    }

    /// `ẏ^b` at the last closure (m/s, rad/s).
    pub fn open_velocities(&self) -> &[f64] {
        self.ydb.as_slice()
    }

    /// `ÿ^b` at the last solve (m/s², rad/s²).
    pub fn open_accelerations(&self) -> &[f64] {
        self.yddb.as_slice()
    }

    /// `J = ∂y^b/∂y` (f^b × f) at the last closure.
    pub fn velocity_jacobian(&self) -> &DMatrix<f64> {
        &self.jac
    }

    /// `j̄` (f^b): the velocity-dependent part of `ÿ^b = J ÿ + j̄`.
    pub fn acceleration_offset(&self) -> &DVector<f64> {
        &self.jbar
    }

    /// Reduced mass matrix `Jᵀ M^b J` (f × f).
    pub fn reduced_mass_matrix(&self) -> &DMatrix<f64> {
        &self.m_red
    }

    /// Reduced forces `Jᵀ (q^b − k^b − M^b j̄)` (f).
    pub fn reduced_forces(&self) -> &DVector<f64> {
        &self.rhs
    }

    /// The open-loop evaluation at the last closed state.
    pub fn evaluation(&self) -> &Evaluation {
        &self.eval
    }

    /// The closing residuals `c(y^b)` at the last closure.
    pub fn closing_residuals(&self) -> &[f64] {
        self.c.as_slice()
    }
}
