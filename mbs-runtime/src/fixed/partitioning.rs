//! [`FixedPartitioning`]: coordinate partitioning (see [`crate::closed_loop`] for the formulas)
//! on compile-time sizes `N = f^b`, `F = f`, `Q = q` and `U` inputs.
//!
//! # Newton policy of one closure
//! A closure of the positions starts from a first-order predictor `y_d ≈ y_d⁰ + X⁰ (y − y⁰) +
//! x_t⁰ (t − t⁰)` about an origin `⁰` that holds `X⁰ = −C_d⁻¹ C_i` and the LU factors of
//! `C_d` there: the accepted state of the integrator ([`FixedPartitioning::anchor`], taken at
//! every checkpoint of [`crate::PartitionedSystem`]; then the closure is a function of
//! `(t, y)` and the anchor only, whatever was evaluated before), or else the last successful
//! closure. Where the predicted move is small (within [`SIMPLIFIED_REACH`] of the pivot
//! figure's scales; farther, full Newton runs from the predictor, as in
//! [`crate::Partitioning`]) it runs a *simplified* Newton iteration with the origin's
//! factors (no `C` and no LU per iteration): at most [`SIMPLIFIED_ITERATIONS`] steps, each of
//! which must shrink the largest scaled residual `max |c_i| / s_i` by at least
//! [`SIMPLIFIED_CONTRACTION`]; if one does not, it is undone and the iteration continues with
//! full Newton (a fresh `C_d` and LU per step) from before it, and if that fails too, from the
//! warm start (the rule of [`crate::Partitioning`]). It has converged at the same tolerance as
//! full Newton (`|c_i| ≤ tolerance · s_i`, [`crate::ClosureOptions`]), and while its steps
//! still contract it goes on to [`SIMPLIFIED_FLOOR`] times that (one more `c` and triangular
//! solve per step), so that what is taken at the point reached is not off by the tolerance
//! (full Newton's last, quadratic step lands far below it). At the converged configuration `C`
//! is evaluated and `C_d` factored once: those factors give one last exact Newton correction
//! (the dependent coordinates to rounding), `X` and `x_t`, and where the iteration stopped
//! above [`SIMPLIFIED_FLOOR`] times the tolerance, `C` and its LU once more at the corrected
//! point for `X` and `x_t`. A predictor that already satisfies
//! the tolerance costs one `c`, one `C` and one LU; one simplified step adds one `c` and one
//! triangular solve. The closing residual after the closure is that of the final exact
//! correction from a point within the tolerance: quadratically below it (the chapter-5 run of
//! pts2d keeps `|c| ≤ 1e-10` m at every sample, `pts-model/tests/closure_policy.rs`).

use crate::closed_loop::{
    ClosureOptions, all_finite, condition_scales, ensure_finite, figure_scales, max_abs,
    newton_converged, pivot_ratio_in_place, scaled_block_pivot_ratio,
};
use crate::error::{ClosureKind, RuntimeError, check_finite, conditioning, mass_matrix_error};
use crate::model::check_len;

use super::dense::{Ldlt, Lu};
use super::model::{FixedEvaluation, FixedMultibody};

/// Simplified Newton steps (with the predictor origin's LU of `C_d`) before full Newton takes
/// over.
pub const SIMPLIFIED_ITERATIONS: usize = 4;

/// The factor by which each simplified Newton step must shrink the largest scaled closing
/// residual; a slower step hands over to full Newton. Near the origin the contraction factor
/// is `‖C_d⁰⁻¹ (C_d − C_d⁰)‖`, of the order of the relative change of `C_d` since the origin
/// (~1e-6 between the steps of the chapter-5 run).
pub const SIMPLIFIED_CONTRACTION: f64 = 0.25;

/// Simplified Newton goes on below the tolerance to `SIMPLIFIED_FLOOR` times it (rounding, for
/// the 1e-12 default) while its steps contract: the closure's `X`, `x_t` and final correction
/// are taken at the point it reached, and from a point just within the tolerance they would
/// carry its error (measured 2.5e-12 relative in the pts2d velocities against full Newton,
/// whose last quadratic step lands far below the tolerance).
pub const SIMPLIFIED_FLOOR: f64 = 1e-3;

/// The largest move of a dependent coordinate the predictor may make, in the pivot figure's
/// scales (the model's length for lengths, 1 rad for angles), for simplified Newton to run
/// from it: beyond, full Newton does (an integrator's steps move the dependent coordinates by
/// far less).
pub const SIMPLIFIED_REACH: f64 = 0.1;

/// The predictor origin of a closure: an accepted, successful closure (see the module docs).
#[derive(Clone, Copy, Debug)]
struct Anchor<const N: usize, const F: usize, const Q: usize> {
    /// `y^b` there (m, rad).
    yb: [f64; N],
    /// Its minimal coordinates.
    minimal: [f64; F],
    /// `X` there.
    x: [[f64; F]; Q],
    /// `x_t` there.
    velocity_offset: [f64; Q],
    /// Its time (s).
    time: f64,
    /// The LU factors of `C_d` there.
    cd: Lu<Q>,
}

/// The largest scaled residual `max |c_i| / s_i` (NaN if any is NaN).
fn scaled_residual<const Q: usize>(c: &[f64; Q], scales: &[f64; Q]) -> f64 {
    crate::closed_loop::worst_scaled_residual(c, scales).1
}

/// The minimal and the dependent indices of `minimal` (flags of `N` coordinates), computed at
/// compile time in the closure steps that know the model type, so that after unrolling every
/// gather and scatter has a constant index. Entries beyond `F` (or `Q`) are dropped; the
/// constructor rejects such a model before any step runs.
const fn partition<const N: usize, const F: usize, const Q: usize>(
    minimal: [bool; N],
) -> ([usize; F], [usize; Q]) {
    let (mut indices, mut dependent) = ([0; F], [0; Q]);
    let (mut i, mut k, mut r) = (0, 0, 0);
    while i < N {
        if minimal[i] {
            if k < F {
                indices[k] = i;
            }
            k += 1;
        } else {
            if r < Q {
                dependent[r] = i;
            }
            r += 1;
        }
        i += 1;
    }
    (indices, dependent)
}

/// Workspace for coordinate partitioning of a [`FixedMultibody`], all in arrays (no heap):
/// Newton on the dependent coordinates with `C_d` (warm-started), `X = −C_d⁻¹ C_i` (the
/// dependent rows of `J`), `j̄`, `Jᵀ M^b J` and `Jᵀ (q^b − k^b − M^b j̄)`, then LDLᵀ.
///
/// Sized for small and medium models: the struct holds a few `N × N` arrays by value.
#[derive(Clone, Debug)]
pub struct FixedPartitioning<const N: usize, const F: usize, const Q: usize, const U: usize> {
    minimal: [usize; F],
    dependent: [usize; Q],
    options: ClosureOptions,
    yb: [f64; N],
    ydb: [f64; N],
    yddb: [f64; N],
    c: [f64; Q],
    cj: [[f64; N]; Q],
    cd: Lu<Q>,
    /// `X = −C_d⁻¹ C_i` (q × f), `x[r][k]`.
    x: [[f64; F]; Q],
    jbar: [f64; N],
    eval: FixedEvaluation<N, Q>,
    m_red: [[f64; F]; F],
    rhs: [f64; F],
    mr: Ldlt<F>,
    /// The minimal coordinates of the last successful closure (the predictor's origin).
    minimal_saved: [f64; F],
    /// Whether `minimal_saved` and `x` belong to the current warm start.
    predict: bool,
    /// `x_t = −C_d⁻¹ c_t`: the dependent velocities the closures' own motion drives
    /// (stays zero unless [`FixedMultibody::CLOSURES_DEPEND_ON_TIME`]).
    velocity_offset: [f64; Q],
    /// The time of the last successful closure (s), the predictor's origin in `t`.
    time_saved: f64,
    /// The inputs the last closure solved at (read only where
    /// [`FixedMultibody::CLOSURES_DEPEND_ON_INPUTS`]).
    inputs: [f64; U],
    /// Per closing condition, the scale of its Newton tolerance ([`ClosureOptions`]).
    scales: [f64; Q],
    /// The loop block of each dependent column ([`crate::assembly_branch`]).
    blocks: [usize; Q],
    /// The signs of the blocks' `det` at the last successful closure.
    last_branch: Option<u64>,
    /// The branch to follow ([`FixedPartitioning::hold_branch`]; `None`: no guard).
    branch: Option<u64>,
    /// The accepted closure the next closures start from ([`FixedPartitioning::anchor`]).
    anchor: Option<Anchor<N, F, Q>>,
    /// Whether the next closure starts from `anchor` ([`FixedPartitioning::start_from_anchor`]).
    from_anchor: bool,
    /// Whether `y^b`, `X`, the factors and `x_t` are those of a successful closure.
    closed: bool,
    /// The pivot figure's row scales ([`crate::closed_loop::figure_scales`]).
    figure_rows: [f64; Q],
    /// The pivot figure's scales of the dependent columns, in dependent order.
    figure_columns: [f64; Q],
}

impl<const N: usize, const F: usize, const Q: usize, const U: usize> FixedPartitioning<N, F, Q, U> {
    /// A workspace for `model`, warm-started at its reference configuration.
    ///
    /// # Errors
    /// [`RuntimeError::Partition`] if the sizes or the model's minimal flags disagree.
    pub fn new<M: FixedMultibody<N, Q, U>>(model: &M) -> Result<Self, RuntimeError> {
        Self::with_options(model, ClosureOptions::default())
    }

    /// As [`FixedPartitioning::new`] with explicit Newton settings.
    ///
    /// # Errors
    /// [`RuntimeError::Partition`] if the sizes or the model's minimal flags disagree.
    pub fn with_options<M: FixedMultibody<N, Q, U>>(
        model: &M,
        options: ClosureOptions,
    ) -> Result<Self, RuntimeError> {
        let dims = model.dimensions();
        let marked = M::MINIMAL.iter().filter(|&&m| m).count();
        if marked != F
            || F + Q != N
            || dims.open_coordinates != N
            || dims.constraints != Q
            || dims.minimal_coordinates != F
            || dims.inputs != U
        {
            return Err(RuntimeError::Partition {
                marked,
                expected: F,
                open: dims.open_coordinates,
                constraints: dims.constraints,
            });
        }
        let (minimal, dependent) = partition::<N, F, Q>(M::MINIMAL);
        let mut yb = [0.0; N];
        model.reference_coordinates(&mut yb)?;
        let mut generic = [0.0; N];
        crate::assembly_branch::generic_configuration(&yb, &mut generic);
        let mut cj = [[0.0; N]; Q];
        model.closing_jacobian_fixed_with_inputs(&generic, &[0.0; U], 0.0, &mut cj);
        let mut scales = [1.0; Q];
        for (s, v) in scales.iter_mut().zip(condition_scales(model, &options)) {
            *s = v;
        }
        let mut blocks = [0; Q];
        crate::assembly_branch::column_blocks(Q, |r, k| cj[r][dependent[k]], &mut blocks);
        let (rows, columns) = figure_scales(model);
        let (mut figure_rows, mut figure_columns) = ([1.0; Q], [1.0; Q]);
        for (s, v) in figure_rows.iter_mut().zip(rows) {
            *s = v;
        }
        for (s, &d) in figure_columns.iter_mut().zip(&dependent) {
            *s = columns[d];
        }
        Ok(FixedPartitioning {
            minimal,
            dependent,
            options,
            yb,
            ydb: [0.0; N],
            yddb: [0.0; N],
            c: [0.0; Q],
            cj: [[0.0; N]; Q],
            cd: Lu::new(),
            x: [[0.0; F]; Q],
            jbar: [0.0; N],
            eval: FixedEvaluation::ZERO,
            m_red: [[0.0; F]; F],
            rhs: [0.0; F],
            mr: Ldlt::new(),
            minimal_saved: [0.0; F],
            predict: false,
            velocity_offset: [0.0; Q],
            time_saved: 0.0,
            inputs: [0.0; U],
            scales,
            blocks,
            last_branch: None,
            branch: None,
            anchor: None,
            from_anchor: false,
            closed: false,
            figure_rows,
            figure_columns,
        })
    }

    /// Indices (into `y^b`) of the minimal coordinates, in the order of `y`.
    pub fn minimal_indices(&self) -> &[usize; F] {
        &self.minimal
    }

    /// Indices (into `y^b`) of the dependent coordinates.
    pub fn dependent_indices(&self) -> &[usize; Q] {
        &self.dependent
    }

    /// As [`crate::Partitioning::dependent_pivot_ratio`]: `min |u_kk| / max |u_kk|` of the
    /// LU factorization of the scaled `D_r⁻¹ C_d D_c` ([`crate::closed_loop::figure_scales`])
    /// at the last closure's Jacobian. On the stack: no allocation.
    pub fn dependent_pivot_ratio(&self) -> f64 {
        let mut block = [[0.0; Q]; Q];
        for ((row, cj), &s) in block.iter_mut().zip(&self.cj).zip(&self.figure_rows) {
            for ((v, &d), &c) in row
                .iter_mut()
                .zip(&self.dependent)
                .zip(&self.figure_columns)
            {
                *v = cj[d] * c / s;
            }
        }
        pivot_ratio_in_place(block.as_flattened_mut(), Q)
    }

    /// Replace the warm start of the dependent coordinates by those of `yb`. The next closure
    /// starts from them as given; a held assembly branch stays held.
    pub fn set_warm_start(&mut self, yb: &[f64; N]) {
        for &d in &self.dependent {
            self.yb[d] = yb[d];
        }
        self.predict = false;
        self.from_anchor = false;
        self.closed = false;
    }

    /// Take the last closure, if it succeeded, as the origin of the predictor and of the
    /// simplified Newton iteration of later closures ([`FixedPartitioning::start_from_anchor`];
    /// the module docs). [`crate::PartitionedSystem`] calls it at every accepted state.
    pub fn anchor(&mut self) {
        self.anchor = self.closed.then_some(Anchor {
            yb: self.yb,
            minimal: self.minimal_saved,
            x: self.x,
            velocity_offset: self.velocity_offset,
            time: self.time_saved,
            cd: self.cd,
        });
    }

    /// Start the next closure from the anchor ([`FixedPartitioning::anchor`]) instead of the
    /// last closure; `false` (and nothing changes) if there is none.
    pub fn start_from_anchor(&mut self) -> bool {
        self.from_anchor = self.anchor.is_some();
        self.from_anchor
    }

    /// As [`crate::Partitioning::hold_branch`]: follow the assembly branch of the last
    /// successful closure from now on.
    pub fn hold_branch(&mut self) {
        if self.last_branch.is_some() {
            self.branch = self.last_branch;
        }
    }

    /// Solve `c(y^b) = 0` for the dependent coordinates at minimal coordinates `y`, and form
    /// the dependent rows `X` of `J`.
    ///
    /// # Errors
    /// As [`crate::Partitioning::close_positions`]: wrong length, non-finite input or
    /// Jacobian, [`RuntimeError::ClosureNotConverged`], [`RuntimeError::SingularClosingJacobian`].
    /// A model whose closures depend on the inputs
    /// ([`FixedMultibody::CLOSURES_DEPEND_ON_INPUTS`]) is refused with an error naming
    /// [`FixedPartitioning::close_positions_with_inputs`].
    pub fn close_positions<M: FixedMultibody<N, Q, U>>(
        &mut self,
        model: &M,
        t: f64,
        y: &[f64],
    ) -> Result<(), RuntimeError> {
        if M::CLOSURES_DEPEND_ON_INPUTS {
            return Err(crate::closed_loop::inputs_needed(
                "close_positions",
                "close_positions_with_inputs",
            ));
        }
        let u = self.inputs;
        self.close_positions_with_inputs(model, t, &u, y)
    }

    /// [`FixedPartitioning::close_positions`] at inputs `u`: `c(y^b, u, t) = 0` and
    /// `x_t = −C_d⁻¹ c_t(y^b, u, t)` where a prescribed coordinate given by inputs moves a
    /// closure (as [`crate::Partitioning::close_positions_with_inputs`]).
    ///
    /// # Errors
    /// As [`FixedPartitioning::close_positions`], and a wrong length or non-finite `u`.
    pub fn close_positions_with_inputs<M: FixedMultibody<N, Q, U>>(
        &mut self,
        model: &M,
        t: f64,
        u: &[f64],
        y: &[f64],
    ) -> Result<(), RuntimeError> {
        let minimal = const { partition::<N, F, Q>(M::MINIMAL).0 };
        check_len("y", y, F)?;
        check_finite("minimal coordinates", y, t)?;
        check_len("u", u, U)?;
        check_finite("inputs", u, t)?;
        self.inputs.copy_from_slice(u);
        for (&i, &v) in minimal.iter().zip(y) {
            self.yb[i] = v;
        }
        // The predictor's origin: the anchor (an accepted closure), else the last closure
        // (its `X`, factors and configuration are still in place).
        let use_anchor = self.from_anchor && self.anchor.is_some();
        let has_origin = use_anchor || self.predict;
        self.from_anchor = false;
        self.closed = false;
        // The warm start to restore if Newton fails (a trial state out of reach must not spoil
        // the next start): the anchor's dependent coordinates, else the current ones.
        let mut saved = self.yb;
        if let (true, Some(anchor)) = (use_anchor, &self.anchor) {
            for &d in &self.dependent {
                saved[d] = anchor.yb[d];
            }
        }
        // The first-order predictor and the branch guard of `Partitioning::close_positions`,
        // then simplified Newton with the origin's factors (module docs).
        let mut predicted_closure = false;
        if has_origin {
            let (x, minimal_origin, offset, time) = match (use_anchor, &self.anchor) {
                (true, Some(a)) => (&a.x, &a.minimal, &a.velocity_offset, a.time),
                _ => (
                    &self.x,
                    &self.minimal_saved,
                    &self.velocity_offset,
                    self.time_saved,
                ),
            };
            let dt = t - time;
            let mut shifts = [0.0; Q];
            for ((shift, row), &xt) in shifts.iter_mut().zip(x).zip(offset) {
                *shift = xt * dt;
                for ((&xrk, &yk), &yk_last) in row.iter().zip(y).zip(minimal_origin) {
                    *shift += xrk * (yk - yk_last);
                }
            }
            // Simplified Newton with the origin's factors only near the origin: farther (a
            // state far from the last closure, not an integrator's step) its stale factors may
            // walk to another solution (an angle 2π away) that the branch guard cannot tell
            // apart, so full Newton runs from the predictor there, as in the run-time-sized
            // closure.
            let near = (shifts.iter().zip(&self.figure_columns))
                .fold(0.0_f64, |m, (s, scale)| m.max(s.abs() / scale))
                <= SIMPLIFIED_REACH;
            for (&d, shift) in self.dependent.iter().zip(shifts) {
                self.yb[d] = saved[d] + shift;
            }
            let simplified = if near {
                self.simplified_newton(model, t, use_anchor)
            } else {
                Ok(false)
            };
            predicted_closure = simplified
                .and_then(|converged| {
                    if converged {
                        Ok(())
                    } else {
                        self.newton(model, t)
                    }
                })
                .and_then(|()| self.factor_dependent_jacobian(model, t))
                .is_ok();
            if !predicted_closure {
                for &d in &self.dependent {
                    self.yb[d] = saved[d];
                }
            }
        }
        let closed = if predicted_closure {
            Ok(())
        } else {
            self.newton(model, t)
                .and_then(|()| self.factor_dependent_jacobian(model, t))
        };
        let closed = closed.and_then(|()| {
            let rows = self.cd.pivot_rows();
            let cd = &self.cd;
            let pattern = crate::assembly_branch::block_signs(
                &self.blocks,
                |k| rows[k],
                |k| cd.pivot_is_negative(k),
            );
            self.last_branch = Some(crate::assembly_branch::follow(self.branch, pattern, t)?);
            Ok(())
        });
        if let Err(e) = closed {
            for &d in &self.dependent {
                self.yb[d] = saved[d];
            }
            return Err(e);
        }
        // One more Newton correction with the factorization J needs anyway, as in
        // `Partitioning::close_positions`: the dependent coordinates down to rounding.
        let refine =
            !(scaled_residual(&self.c, &self.scales) <= SIMPLIFIED_FLOOR * self.options.tolerance);
        let mut step = self.c.map(|c| -c);
        self.cd.solve(&mut step);
        for (&d, s) in self.dependent.iter().zip(step) {
            self.yb[d] += s;
        }
        if refine {
            // The point was only within the tolerance (simplified Newton stopped by its step
            // cap, far from its origin): `C`, its LU, `X` and `x_t` at the corrected point, so
            // that they are not off by the tolerance.
            if let Err(e) = self.factor_dependent_jacobian(model, t) {
                for &d in &self.dependent {
                    self.yb[d] = saved[d];
                }
                return Err(e);
            }
        }
        for (row, cj) in self.x.iter_mut().zip(&self.cj) {
            for (v, &i) in row.iter_mut().zip(&minimal) {
                *v = -cj[i];
            }
        }
        self.cd.solve_rows(&mut self.x);
        if M::CLOSURES_DEPEND_ON_TIME {
            // x_t = −C_d⁻¹ c_t at the corrected configuration.
            let mut c_t = [0.0; Q];
            model.closing_rate_fixed_with_inputs(&self.yb, &self.inputs, t, &mut c_t);
            ensure_finite("closing rate c_t", &c_t, t)?;
            self.velocity_offset = c_t.map(|c| -c);
            self.cd.solve(&mut self.velocity_offset);
        }
        if all_finite(self.x.as_flattened()) && all_finite(&self.velocity_offset) {
            self.minimal_saved.copy_from_slice(y);
            self.time_saved = t;
            self.predict = true;
            self.closed = true;
            Ok(())
        } else {
            check_finite(
                "velocity Jacobian J",
                &self.velocity_jacobian_column_major(),
                t,
            )?;
            check_finite("velocity offset x_t", &self.velocity_offset, t)
        }
    }

    /// `J` (f^b × f) column-major, as [`crate::Partitioning::velocity_jacobian`] stores it; for
    /// error reports only.
    fn velocity_jacobian_column_major(&self) -> Vec<f64> {
        let mut jac = vec![0.0; N * F];
        for (k, &i) in self.minimal.iter().enumerate() {
            jac[i + k * N] = 1.0;
        }
        for (row, &d) in self.x.iter().zip(&self.dependent) {
            for (k, &v) in row.iter().enumerate() {
                jac[d + k * N] = v;
            }
        }
        jac
    }

    /// Simplified Newton from the current `y^b` with the factors of an earlier `C_d` (the
    /// anchor's if `use_anchor`, else the last closure's; module docs): `Ok(true)` when `c` is
    /// within the tolerance, `Ok(false)` when a step does not contract by
    /// [`SIMPLIFIED_CONTRACTION`] within [`SIMPLIFIED_ITERATIONS`] steps (full Newton continues
    /// from the current point), `Err` on a non-finite residual.
    fn simplified_newton<M: FixedMultibody<N, Q, U>>(
        &mut self,
        model: &M,
        t: f64,
        use_anchor: bool,
    ) -> Result<bool, RuntimeError> {
        let dependent = const { partition::<N, F, Q>(M::MINIMAL).1 };
        let stale = match (use_anchor, &self.anchor) {
            (true, Some(anchor)) => &anchor.cd,
            _ => &self.cd,
        };
        let mut previous = f64::INFINITY;
        let mut previous_c = self.c;
        let mut last_step = [0.0; Q];
        for iteration in 0..=SIMPLIFIED_ITERATIONS {
            // At the step's inputs: closures that inputs move read them (`_at` would take u = 0).
            model.closing_conditions_fixed_with_inputs(&self.yb, &self.inputs, t, &mut self.c);
            let residual = scaled_residual(&self.c, &self.scales);
            if !residual.is_finite() {
                ensure_finite("closing conditions", &self.c, t)?;
            }
            // Linear convergence stops just below the tolerance where quadratic (full Newton)
            // lands far below it; `X` and `x_t` are taken at the point reached, so it goes on
            // towards rounding (SIMPLIFIED_FLOOR) while the steps still contract.
            if residual <= SIMPLIFIED_FLOOR * self.options.tolerance {
                return Ok(true);
            }
            let within = previous <= self.options.tolerance;
            if !(residual <= SIMPLIFIED_CONTRACTION * previous) {
                // The last step did not contract: undone. From a point within the tolerance
                // that is the closure; else full Newton continues from there (and evaluates
                // `c` there first).
                for (&d, s) in dependent.iter().zip(last_step) {
                    self.yb[d] -= s;
                }
                self.c = previous_c;
                return Ok(within);
            }
            if iteration == SIMPLIFIED_ITERATIONS {
                return Ok(residual <= self.options.tolerance);
            }
            previous = residual;
            previous_c = self.c;
            last_step = self.c.map(|c| -c);
            stale.solve(&mut last_step);
            for (&d, s) in dependent.iter().zip(last_step) {
                self.yb[d] += s;
            }
        }
        Ok(false)
    }

    fn newton<M: FixedMultibody<N, Q, U>>(
        &mut self,
        model: &M,
        t: f64,
    ) -> Result<(), RuntimeError> {
        let dependent = const { partition::<N, F, Q>(M::MINIMAL).1 };
        let mut iterations = 0;
        loop {
            model.closing_conditions_fixed_with_inputs(&self.yb, &self.inputs, t, &mut self.c);
            let converged = newton_converged(&self.c, &self.scales, &self.options, iterations, t)
                .map_err(|e| {
                let mut cj = [[0.0; N]; Q];
                model.closing_jacobian_fixed_with_inputs(&self.yb, &self.inputs, t, &mut cj);
                e.with_conditioning(|| {
                    conditioning(nalgebra::DMatrix::from_fn(Q, Q, |r, k| cj[r][dependent[k]]))
                })
                .with_partition(ClosureKind::FixedSize, || {
                    scaled_block_pivot_ratio(&self.figure_rows, &self.figure_columns, |r, k| {
                        cj[r][dependent[k]]
                    })
                })
            })?;
            if converged {
                return Ok(());
            }
            self.factor_dependent_jacobian(model, t)?;
            let mut step = self.c.map(|c| -c);
            self.cd.solve(&mut step);
            for (&d, s) in dependent.iter().zip(step) {
                self.yb[d] += s;
            }
            iterations += 1;
        }
    }

    fn factor_dependent_jacobian<M: FixedMultibody<N, Q, U>>(
        &mut self,
        model: &M,
        t: f64,
    ) -> Result<(), RuntimeError> {
        let dependent = const { partition::<N, F, Q>(M::MINIMAL).1 };
        model.closing_jacobian_fixed_with_inputs(&self.yb, &self.inputs, t, &mut self.cj);
        if !all_finite(self.cj.as_flattened()) {
            // Name the entry as the run-time-sized closure does (column-major index).
            let column_major: Vec<f64> = (0..N * Q).map(|k| self.cj[k % Q][k / Q]).collect();
            check_finite("closing Jacobian", &column_major, t)?;
        }
        let mut cd = [[0.0; Q]; Q];
        for (row, cj) in cd.iter_mut().zip(&self.cj) {
            for (v, &d) in row.iter_mut().zip(&dependent) {
                *v = cj[d];
            }
        }
        self.cd
            .factor(&cd)
            .map_err(|s| RuntimeError::SingularClosingJacobian {
                time: t,
                constraint: s.row,
                // Named by the caller that has the model's names (`PartitionedSystem`,
                // `ErrorNames::name`): no allocation in this closure.
                at: String::new(),
                pivot: s.pivot,
                residual: max_abs(&self.c).1,
                partition: None,
            })
            .map_err(|e| {
                e.with_partition(ClosureKind::FixedSize, || {
                    scaled_block_pivot_ratio(&self.figure_rows, &self.figure_columns, |r, k| {
                        cd[r][k]
                    })
                })
            })
    }

    /// Dependent velocities from `C ẏ^b + c_t = 0`: `ẏ^b = J ẏ + x_t` (`x_t = 0` unless the
    /// closures depend on time). Call after [`FixedPartitioning::close_positions`].
    ///
    /// # Errors
    /// A wrong length of `yd`.
    pub fn close_velocities(&mut self, yd: &[f64]) -> Result<(), RuntimeError> {
        check_len("yd", yd, F)?;
        for (&i, &v) in self.minimal.iter().zip(yd) {
            self.ydb[i] = v;
        }
        for ((row, &d), &xt) in self
            .x
            .iter()
            .zip(&self.dependent)
            .zip(&self.velocity_offset)
        {
            self.ydb[d] = row.iter().zip(yd).map(|(a, b)| a * b).sum::<f64>() + xt;
        }
        Ok(())
    }

    /// Evaluate the model at the closed state and form the reduced mass matrix and forces.
    ///
    /// # Errors
    /// A wrong length of `u`; a non-finite input; non-finite model output (by index:
    /// [`crate::PartitionedSystem`] and [`crate::RuntimeError::named`] name it).
    pub fn evaluate_reduced<M: FixedMultibody<N, Q, U>>(
        &mut self,
        model: &M,
        t: f64,
        u: &[f64],
    ) -> Result<(), RuntimeError> {
        let (minimal, dependent) = const { partition::<N, F, Q>(M::MINIMAL) };
        check_len("u", u, U)?;
        // The generated code's simplifications assume finite symbols: a non-finite input is
        // rejected here (by index; `PartitionedSystem` names it), not evaluated.
        ensure_finite("inputs", u, t)?;
        let mut inputs = [0.0; U];
        inputs.copy_from_slice(u);
        model.evaluate_fixed(&self.yb, &self.ydb, &inputs, t, &mut self.eval);
        let eval = &self.eval;
        // j̄: C_d j̄_d = −γ, j̄_i = 0 (the minimal entries stay zero from construction on).
        let mut jbar_d = eval.gamma.map(|g| -g);
        self.cd.solve(&mut jbar_d);
        for (&d, &v) in dependent.iter().zip(&jbar_d) {
            self.jbar[d] = v;
        }
        // w = q − k − M j̄ = q − k − M_{:,d} j̄_d (M symmetric: column d is row d).
        let mut w = [0.0; N];
        for ((w, q), k) in w.iter_mut().zip(eval.q).zip(eval.k) {
            *w = q - k;
        }
        for (&d, &jd) in dependent.iter().zip(&jbar_d) {
            for (w, m) in w.iter_mut().zip(eval.mass_matrix[d]) {
                *w -= jd * m;
            }
        }
        // In partitioned blocks (i minimal, d dependent; J = [I; X]):
        // Jᵀ M J = M_ii + M_id X + Xᵀ G with G = M_di + M_dd X. The blocks are gathered once
        // so that the products run over contiguous constant-size rows.
        let mass = &eval.mass_matrix;
        let m_ii: [[f64; F]; F] =
            std::array::from_fn(|a| std::array::from_fn(|b| mass[minimal[a]][minimal[b]]));
        let m_di: [[f64; F]; Q] =
            std::array::from_fn(|r| std::array::from_fn(|b| mass[dependent[r]][minimal[b]]));
        let m_dd: [[f64; Q]; Q] =
            std::array::from_fn(|r| std::array::from_fn(|s| mass[dependent[r]][dependent[s]]));
        let mut g = m_di;
        for (g_r, m_dd_r) in g.iter_mut().zip(&m_dd) {
            for (x_s, &m) in self.x.iter().zip(m_dd_r) {
                for (v, &x) in g_r.iter_mut().zip(x_s) {
                    *v += m * x;
                }
            }
        }
        // The lower triangle (what the LDLᵀ of `solve_accelerations` reads), mirrored: half
        // the products of the full matrix, and `Jᵀ M J` exactly symmetric.
        self.m_red = m_ii;
        for (a, m_red_a) in self.m_red.iter_mut().enumerate() {
            for r in 0..Q {
                // (M_id X)_{a,·} = Σ_r M_di[r][a] X_{r,·} (M symmetric), (Xᵀ G)_{a,·} = Σ_r X_{r,a} G_{r,·}.
                let (m_ra, x_ra) = (m_di[r][a], self.x[r][a]);
                for ((v, &x), &gv) in m_red_a[..=a].iter_mut().zip(&self.x[r]).zip(&g[r]) {
                    *v += m_ra * x + x_ra * gv;
                }
            }
        }
        for a in 0..F {
            for b in 0..F {
                if b > a {
                    self.m_red[a][b] = self.m_red[b][a];
                }
            }
        }
        for (a, &ia) in minimal.iter().enumerate() {
            let mut v = w[ia];
            for (x_r, &dr) in self.x.iter().zip(&dependent) {
                v += x_r[a] * w[dr];
            }
            self.rhs[a] = v;
        }
        // As in the run-time-sized closure: non-finite model output reaches these results.
        if F == 0
            || !all_finite(self.m_red.as_flattened())
            || !all_finite(&self.rhs)
            || !all_finite(&self.jbar)
        {
            ensure_finite("mass matrix", eval.mass_matrix.as_flattened(), t)?;
            ensure_finite("k", &eval.k, t)?;
            ensure_finite("q", &eval.q, t)?;
            ensure_finite("gamma", &eval.gamma, t)?;
        }
        Ok(())
    }

    /// Solve the reduced equations for `ÿ` (and store `ÿ^b = J ÿ + j̄`). Call after
    /// [`FixedPartitioning::evaluate_reduced`].
    ///
    /// # Errors
    /// A wrong length of `ydd`; [`RuntimeError::MassMatrix`] (the row by index:
    /// [`crate::PartitionedSystem`] names it); non-finite accelerations.
    pub fn solve_accelerations(&mut self, t: f64, ydd: &mut [f64]) -> Result<(), RuntimeError> {
        check_len("ydd", ydd, F)?;
        self.mr
            .factor(&self.m_red)
            .map_err(|s| mass_matrix_error("reduced mass matrix", t, s, String::new()))?;
        let mut solution = self.rhs;
        self.mr.solve(&mut solution);
        ensure_finite("minimal accelerations", &solution, t)?;
        ydd.copy_from_slice(&solution);
        for (&i, &v) in self.minimal.iter().zip(&solution) {
            self.yddb[i] = v;
        }
        for (row, &d) in self.x.iter().zip(&self.dependent) {
            self.yddb[d] =
                self.jbar[d] + row.iter().zip(&solution).map(|(a, b)| a * b).sum::<f64>();
        }
        Ok(())
    }

    /// Everything in one call: close positions and velocities at `(y, ẏ)`, evaluate at inputs
    /// `u` and time `t`, and write `ÿ`.
    ///
    /// # Errors
    /// As the four steps.
    pub fn accelerations<M: FixedMultibody<N, Q, U>>(
        &mut self,
        model: &M,
        t: f64,
        y: &[f64],
        yd: &[f64],
        u: &[f64],
        ydd: &mut [f64],
    ) -> Result<(), RuntimeError> {
        self.close_positions_with_inputs(model, t, u, y)?;
        self.close_velocities(yd)?;
        self.evaluate_reduced(model, t, u)?;
        self.solve_accelerations(t, ydd)
    }

    /// `y^b` at the last closure (m, rad).
    pub fn open_coordinates(&self) -> &[f64; N] {
        &self.yb
    }

    /// `ẏ^b` at the last closure (m/s, rad/s).
    pub fn open_velocities(&self) -> &[f64; N] {
        &self.ydb
    }

    /// `ÿ^b` at the last solve (m/s², rad/s²).
    pub fn open_accelerations(&self) -> &[f64; N] {
        &self.yddb
    }

    /// `X = −C_d⁻¹ C_i` (q × f): the dependent rows of `J = ∂y^b/∂y`.
    pub fn dependent_jacobian(&self) -> &[[f64; F]; Q] {
        &self.x
    }

    /// `j̄` (f^b): the velocity-dependent part of `ÿ^b = J ÿ + j̄`.
    pub fn acceleration_offset(&self) -> &[f64; N] {
        &self.jbar
    }

    /// Reduced mass matrix `Jᵀ M^b J` (f × f), row-major.
    pub fn reduced_mass_matrix(&self) -> &[[f64; F]; F] {
        &self.m_red
    }

    /// Reduced forces `Jᵀ (q^b − k^b − M^b j̄)` (f).
    pub fn reduced_forces(&self) -> &[f64; F] {
        &self.rhs
    }

    /// The open-loop evaluation at the last closed state.
    pub fn evaluation(&self) -> &FixedEvaluation<N, Q> {
        &self.eval
    }

    /// The closing residuals `c(y^b)` at the last closure.
    pub fn closing_residuals(&self) -> &[f64; Q] {
        &self.c
    }
}
