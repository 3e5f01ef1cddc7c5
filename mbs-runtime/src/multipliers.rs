//! The cross-check formulation: Lagrange multipliers in all open-loop coordinates.
//!
//! The augmented index-1 system
//!
//! `[M^b  Cᵀ] [ÿ^b]   [q^b − k^b]`
//! `[C    0 ] [λ  ] = [   −γ    ]`
//!
//! is solved for `ÿ^b` and the multipliers `λ` (the constraint forces are `−Cᵀ λ`). Drift off
//! the constraint manifold is removed by projection after each accepted step and on each output
//! sample ([`OdeSystem::project`]): Newton onto `c = 0` with the minimum-norm correction
//! `Δy = −Cᵀ (C Cᵀ)⁻¹ c`, then `ẏ ← ẏ − Cᵀ (C Cᵀ)⁻¹ C ẏ`.
//!
//! The state of a [`MultiplierSystem`] is `x = [y^b, ẏ^b, extra]`.

use nalgebra::{DMatrix, DVector};

use crate::closed_loop::{ClosureOptions, condition_scales, max_abs, newton_converged};
use crate::dense::Lu;
use crate::error::{RuntimeError, check_finite, conditioning, mass_matrix_error};
use crate::excitation::Excitation;
use crate::model::{Evaluation, Multibody, check_len};
use crate::names::ErrorNames;
use crate::system::{OdeSystem, kinetic_energy};

/// The open-loop model with Lagrange multipliers and its excitation: `x = [y^b, ẏ^b, extra]`.
#[derive(Debug)]
pub struct MultiplierSystem<'a, M: Multibody + ?Sized, E: Excitation> {
    model: &'a M,
    excitation: E,
    options: ClosureOptions,
    /// Per closing condition, the scale of its projection tolerance ([`ClosureOptions`]).
    scales: Vec<f64>,
    n: usize,
    m: usize,
    u: Vec<f64>,
    /// Whether the closures depend on the inputs ([`Multibody::closures_depend_on_inputs`]).
    input_driven: bool,
    /// The inputs the projection and the constraint checks evaluate the closures at: the
    /// excitation's at the state being projected (zeros, and not read, unless `input_driven`).
    u_closure: Vec<f64>,
    eval: Evaluation,
    augmented: Lu,
    rhs: DVector<f64>,
    c: DVector<f64>,
    cj: DMatrix<f64>,
    gram: Lu,
    work_q: DVector<f64>,
    work_n: DVector<f64>,
}

impl<'a, M: Multibody + ?Sized, E: Excitation> MultiplierSystem<'a, M, E> {
    /// Wrap `model` with `excitation`, projecting to `|c| ≤ 1e-12` (relative to the model's
    /// length scale for length conditions: [`ClosureOptions`]).
    pub fn new(model: &'a M, excitation: E) -> Result<Self, RuntimeError> {
        Self::with_options(model, excitation, ClosureOptions::default())
    }

    /// As [`MultiplierSystem::new`] with explicit projection settings.
    pub fn with_options(
        model: &'a M,
        excitation: E,
        options: ClosureOptions,
    ) -> Result<Self, RuntimeError> {
        let dims = model.dimensions();
        let (n, m) = (dims.open_coordinates, dims.constraints);
        Ok(MultiplierSystem {
            model,
            excitation,
            scales: condition_scales(model, &options),
            options,
            n,
            m,
            u: vec![0.0; dims.inputs],
            input_driven: model.closures_depend_on_inputs(),
            u_closure: vec![0.0; dims.inputs],
            eval: Evaluation::new(dims),
            augmented: Lu::new(n + m),
            rhs: DVector::zeros(n + m),
            c: DVector::zeros(m),
            cj: DMatrix::zeros(m, n),
            gram: Lu::new(m),
            work_q: DVector::zeros(m),
            work_n: DVector::zeros(n),
        })
    }

    /// The model.
    pub fn model(&self) -> &'a M {
        self.model
    }

    /// The inputs `u` of the last evaluation.
    pub fn inputs(&self) -> &[f64] {
        &self.u
    }

    /// The multipliers `λ` of the last derivative evaluation.
    pub fn multipliers(&self) -> &[f64] {
        &self.rhs.as_slice()[self.n..]
    }

    /// The open-loop evaluation of the last derivative call.
    pub fn evaluation(&self) -> &Evaluation {
        &self.eval
    }

    /// Initial state `[y^b, ẏ^b, extra]` (call [`OdeSystem::project`] on it if `y^b` is not
    /// consistent yet).
    pub fn initial_state(&self, yb: &[f64], ydb: &[f64]) -> Result<Vec<f64>, RuntimeError> {
        check_len("yb", yb, self.n)?;
        check_len("ydb", ydb, self.n)?;
        let mut x = vec![0.0; self.dimension()];
        x[..self.n].copy_from_slice(yb);
        x[self.n..2 * self.n].copy_from_slice(ydb);
        self.excitation.initial_extra_states(&mut x[2 * self.n..]);
        Ok(x)
    }

    /// [`MultiplierSystem::initial_state`] for a start that must already lie on the closure:
    /// an error naming the worst closing condition if `max |c(y^b)|` or `max |C ẏ^b|`
    /// exceeds `tolerance` (m or rad, m/s or rad/s; [`crate::START_TOLERANCE`] is the
    /// default of scenario runs), instead of the silent move a projection of it would be.
    pub fn consistent_initial_state(
        &self,
        yb: &[f64],
        ydb: &[f64],
        tolerance: f64,
    ) -> Result<Vec<f64>, RuntimeError> {
        let x = self.initial_state(yb, ydb)?;
        // The inputs at the start (t = 0), which closures driven by inputs are checked at.
        let mut u = vec![0.0; self.u.len()];
        let n = self.n;
        (self.excitation).inputs(0.0, yb, ydb, &x[2 * n..], &mut u);
        check_finite("inputs", &u, 0.0)?;
        crate::consistent_start::check_open_start_with_inputs(self.model, yb, ydb, &u, tolerance)
            .map_err(|e| e.named(self.model))?;
        Ok(x)
    }

    /// `(max |c(y^b)|, max |C ẏ^b|)` at state `x`: the constraint violation in position (m or
    /// rad) and velocity (m/s or rad/s). For closures that depend on time use
    /// [`MultiplierSystem::constraint_violation_at`] (here they are an error).
    pub fn constraint_violation(&mut self, x: &[f64]) -> Result<(f64, f64), RuntimeError> {
        if self.model.closures_depend_on_time() {
            return Err(RuntimeError::InvalidArgument {
                message: "the closures depend on time: use `constraint_violation_at(t, x)`"
                    .to_owned(),
            });
        }
        self.constraint_violation_at(0.0, x)
    }

    /// `(max |c(y^b, t)|, max |C ẏ^b + c_t|)` at state `x` and time `t` (s); closures driven by
    /// inputs at the excitation's inputs of `x`.
    pub fn constraint_violation_at(
        &mut self,
        t: f64,
        x: &[f64],
    ) -> Result<(f64, f64), RuntimeError> {
        check_len("x", x, self.dimension())?;
        self.closure_inputs(t, x)?;
        let (yb, ydb) = (&x[..self.n], &x[self.n..2 * self.n]);
        let u = &self.u_closure;
        self.model
            .closing_conditions_with_inputs(yb, u, t, self.c.as_mut_slice())?;
        (self.model).closing_jacobian_with_inputs(yb, u, t, &mut self.cj)?;
        (self.model).closing_rate_with_inputs(yb, u, t, self.work_q.as_mut_slice())?;
        let ydb = nalgebra::DVectorView::from_slice(ydb, self.n);
        self.work_q.gemv(1.0, &self.cj, &ydb, 1.0);
        Ok((
            max_abs(self.c.as_slice()).1,
            max_abs(self.work_q.as_slice()).1,
        ))
    }

    /// Total energy `½ ẏ^bᵀ M^b ẏ^b + V(y^b)` (J) at state `x`.
    pub fn energy(&mut self, t: f64, x: &[f64]) -> Result<f64, RuntimeError> {
        self.evaluate_at(t, x)?;
        let ydb = &x[self.n..2 * self.n];
        Ok(kinetic_energy(&self.eval.mass_matrix, ydb)
            + self.model.potential_energy(&x[..self.n])?)
    }

    /// The model outputs at state `x`.
    pub fn outputs(&mut self, t: f64, x: &[f64], out: &mut [f64]) -> Result<(), RuntimeError> {
        self.solve(t, x)?;
        let n = self.n;
        self.model.outputs_at(
            &x[..n],
            &x[n..2 * n],
            &self.rhs.as_slice()[..n],
            &self.u,
            t,
            out,
        )?;
        Ok(())
    }

    /// Evaluate the model at `x`; errors name the input, entry or closing condition by the
    /// model's spec names.
    fn evaluate_at(&mut self, t: f64, x: &[f64]) -> Result<(), RuntimeError> {
        self.evaluate_at_by_index(t, x)
            .map_err(|e| e.named(self.model))
    }

    fn evaluate_at_by_index(&mut self, t: f64, x: &[f64]) -> Result<(), RuntimeError> {
        check_len("x", x, self.dimension())?;
        let n = self.n;
        let (yb, ydb, extra) = (&x[..n], &x[n..2 * n], &x[2 * n..]);
        self.excitation.inputs(t, yb, ydb, extra, &mut self.u);
        check_finite("inputs", &self.u, t)?;
        self.model.evaluate(yb, ydb, &self.u, t, &mut self.eval)?;
        check_finite("mass matrix", self.eval.mass_matrix.as_slice(), t)?;
        check_finite("k", self.eval.k.as_slice(), t)?;
        check_finite("q", self.eval.q.as_slice(), t)?;
        check_finite("closing Jacobian", self.eval.closing_jacobian.as_slice(), t)?;
        check_finite("gamma", self.eval.gamma.as_slice(), t)
    }

    /// Solve the augmented system at `x`; `ÿ^b` and `λ` end up in `self.rhs`.
    fn solve(&mut self, t: f64, x: &[f64]) -> Result<(), RuntimeError> {
        self.evaluate_at(t, x)?;
        let (n, m) = (self.n, self.m);
        let a = self.augmented.matrix_mut();
        a.fill(0.0);
        a.view_mut((0, 0), (n, n)).copy_from(&self.eval.mass_matrix);
        for i in 0..m {
            for j in 0..n {
                let cij = self.eval.closing_jacobian[(i, j)];
                a[(n + i, j)] = cij;
                a[(j, n + i)] = cij;
            }
        }
        self.augmented.factor().map_err(|s| {
            let at = if s.row < n {
                format!("coordinate `{}`", self.model.coordinate_name(s.row))
            } else {
                ErrorNames::of(self.model).constraint(s.row - n)
            };
            mass_matrix_error("augmented system [M Cᵀ; C 0]", t, s, at)
        })?;
        for i in 0..n {
            self.rhs[i] = self.eval.q[i] - self.eval.k[i];
        }
        for i in 0..m {
            self.rhs[n + i] = -self.eval.gamma[i];
        }
        self.augmented.solve_in_place(self.rhs.as_mut_slice());
        check_finite("accelerations and multipliers", self.rhs.as_slice(), t)
            .map_err(|e| e.named(self.model))
    }

    /// The inputs closures driven by inputs are evaluated at, into `u_closure`: the
    /// excitation's at state `x` (nothing to do for other closures).
    fn closure_inputs(&mut self, t: f64, x: &[f64]) -> Result<(), RuntimeError> {
        if self.input_driven {
            let n = self.n;
            (self.excitation).inputs(t, &x[..n], &x[n..2 * n], &x[2 * n..], &mut self.u_closure);
            check_finite("inputs", &self.u_closure, t)?;
        }
        Ok(())
    }

    /// Factor `C Cᵀ` at `y^b`; errors name the time and the closing condition.
    fn factor_gram(&mut self, t: f64, yb: &[f64]) -> Result<(), RuntimeError> {
        (self.model).closing_jacobian_with_inputs(yb, &self.u_closure, t, &mut self.cj)?;
        check_finite("closing Jacobian", self.cj.as_slice(), t).map_err(|e| e.named(self.model))?;
        let g = self.gram.matrix_mut();
        let (m, n) = self.cj.shape();
        for i in 0..m {
            for j in 0..m {
                g[(i, j)] = (0..n).map(|k| self.cj[(i, k)] * self.cj[(j, k)]).sum();
            }
        }
        self.gram
            .factor()
            .map_err(|s| RuntimeError::SingularClosingJacobian {
                time: t,
                constraint: s.row,
                // Step k of the LU of the symmetric `C Cᵀ` fails on column k: closing
                // condition k depends on the earlier ones.
                at: ErrorNames::of(self.model).constraint(s.row),
                pivot: s.pivot,
                residual: max_abs(self.c.as_slice()).1,
                partition: None,
            })
    }
}

impl<M: Multibody + ?Sized, E: Excitation> OdeSystem for MultiplierSystem<'_, M, E> {
    fn dimension(&self) -> usize {
        2 * self.n + self.excitation.extra_states()
    }

    /// `[y^b, ẏ^b, extra]`: "coordinate `l_1`", "velocity of `l_1`", "excitation state k".
    fn state_name(&self, i: usize) -> String {
        let n = self.n;
        if i < n {
            format!("coordinate `{}`", self.model.coordinate_name(i))
        } else if i < 2 * n {
            format!("velocity of `{}`", self.model.coordinate_name(i - n))
        } else {
            format!("excitation (filter) state {}", i - 2 * n)
        }
    }

    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
        check_len("dx", dx, self.dimension())?;
        self.solve(t, x)?;
        let n = self.n;
        dx[..n].copy_from_slice(&x[n..2 * n]);
        dx[n..2 * n].copy_from_slice(&self.rhs.as_slice()[..n]);
        self.excitation.extra_derivatives(
            t,
            &x[..n],
            &x[n..2 * n],
            &x[2 * n..],
            &self.u,
            &mut dx[2 * n..],
        );
        check_finite("state derivative", dx, t)
            .map_err(|e| e.with_state_name(|i| self.state_name(i)))
    }

    fn project(&mut self, t: f64, x: &mut [f64]) -> Result<bool, RuntimeError> {
        check_len("x", x, self.dimension())?;
        if self.m == 0 {
            return Ok(false);
        }
        let n = self.n;
        // Closures driven by inputs are projected onto at the inputs of the state as given
        // (held through the projection, which moves the coordinates by the Newton tolerance).
        self.closure_inputs(t, x)?;
        let mut iterations = 0;
        loop {
            self.model.closing_conditions_with_inputs(
                &x[..n],
                &self.u_closure,
                t,
                self.c.as_mut_slice(),
            )?;
            let converged = newton_converged(
                self.c.as_slice(),
                &self.scales,
                &self.options,
                iterations,
                t,
            )
            .map_err(|e| {
                e.with_conditioning(|| {
                    let mut cj = self.cj.clone();
                    match (self.model).closing_jacobian_with_inputs(
                        &x[..n],
                        &self.u_closure,
                        t,
                        &mut cj,
                    ) {
                        Ok(()) => conditioning(cj),
                        Err(_) => f64::NAN,
                    }
                })
                .named(self.model)
            })?;
            if converged {
                break;
            }
            // Minimum-norm Newton step Δy = −Cᵀ (C Cᵀ)⁻¹ c.
            self.factor_gram(t, &x[..n])?;
            self.work_q.copy_from(&self.c);
            self.gram.solve_in_place(self.work_q.as_mut_slice());
            self.work_n.gemv_tr(1.0, &self.cj, &self.work_q, 0.0);
            for i in 0..n {
                x[i] -= self.work_n[i];
            }
            iterations += 1;
        }
        // Velocity projection ẏ ← ẏ − Cᵀ (C Cᵀ)⁻¹ (C ẏ + c_t) (C at the projected position;
        // `c_t = 0` unless the closures depend on time).
        self.factor_gram(t, &x[..n])?;
        self.model.closing_rate_with_inputs(
            &x[..n],
            &self.u_closure,
            t,
            self.work_q.as_mut_slice(),
        )?;
        let ydb = &mut x[n..2 * n];
        {
            let v = nalgebra::DVectorView::from_slice(ydb, n);
            self.work_q.gemv(1.0, &self.cj, &v, 1.0);
        }
        self.gram.solve_in_place(self.work_q.as_mut_slice());
        self.work_n.gemv_tr(1.0, &self.cj, &self.work_q, 0.0);
        for i in 0..n {
            ydb[i] -= self.work_n[i];
        }
        check_finite("projected state", x, t)
            .map_err(|e| e.with_state_name(|i| self.state_name(i)))?;
        Ok(true)
    }
}
