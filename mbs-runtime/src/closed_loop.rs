//! Closed loops by coordinate partitioning: the motion in the minimal coordinates `y`.
//!
//! The open-loop coordinates `y^b` split into the minimal ones `y` (flagged by
//! [`Multibody::is_minimal`]) and the dependent ones `y_d`. Given `y`, Newton with
//! `C_d = ∂c/∂y_d` solves `c(y^b) = 0` for `y_d` (warm-started from the last solution); then
//! `ẏ^b = J ẏ` with `J = ∂y^b/∂y = [I; −C_d⁻¹ C_i]` (rows in `y^b` order), and
//! `ÿ^b = J ÿ + j̄` with `j̄_i = 0`, `C_d j̄_d = −γ`. Closures that depend on time (a crank a
//! prescribed coordinate drives: `c(y^b, t)`) add `ẏ^b = J ẏ + x_t` with `C_d x_t = −c_t`
//! (`c_t = ∂c/∂t`, zero rows on the minimal entries); their `γ` holds the time terms.
//! Projecting the open-loop equations with `Jᵀ` eliminates the constraint forces:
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

use crate::dense::{Ldlt, Lu, axpy};
use crate::error::{ClosureKind, RuntimeError, check_finite, conditioning, mass_matrix_error};
use crate::model::{Dimensions, Evaluation, Multibody, check_len};
use crate::names::ErrorNames;

/// Settings of the Newton iteration on the closing conditions.
///
/// The tolerance is scaled to the model's size: a length condition (a point, a distance) has
/// converged when `|c_i| ≤ tolerance · ℓ`, an angle condition (a rotation closure) when
/// `|c_i| ≤ tolerance` (rad). `ℓ` (m) is [`ClosureOptions::length_scale`], by default the
/// model's [`Multibody::characteristic_length`] capped at 1 m: a metre-scale model keeps the
/// absolute `1e-12 m`, a millimetre-scale mechanism (ℓ = 1e-3 m) closes to `1e-15 m`, the same
/// relative accuracy, instead of stopping a thousand times earlier relative to its size.
///
/// ```
/// # use mbs_runtime::ClosureOptions;
/// // The absolute 1e-12 m of a fixed scale, whatever the model's size:
/// let absolute = ClosureOptions { length_scale: Some(1.0), ..ClosureOptions::default() };
/// # let _ = absolute;
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosureOptions {
    /// Relative to `ℓ` for length conditions (m per m), absolute for angles (rad). Default
    /// `1e-12`.
    pub tolerance: f64,
    /// Newton iterations before giving up. Default 30.
    pub max_iterations: usize,
    /// `ℓ` (m), the length the length conditions' tolerance is scaled by; `None` (default):
    /// `min(characteristic length, 1 m)` of the model ([`length_scale`]).
    pub length_scale: Option<f64>,
}

impl Default for ClosureOptions {
    fn default() -> Self {
        ClosureOptions {
            tolerance: 1e-12,
            max_iterations: 30,
            length_scale: None,
        }
    }
}

/// The default `ℓ` (m) of [`ClosureOptions`]: the model's
/// [`Multibody::characteristic_length`] capped at 1 m (never a looser tolerance than the
/// metre-scale `1e-12 m` the shipped models were tuned with), and 1 m where the model reports
/// no positive finite length (every point at the origin).
pub fn length_scale<M: Multibody + ?Sized>(model: &M) -> f64 {
    let l = model.characteristic_length();
    if l.is_finite() && l > 0.0 {
        l.min(1.0)
    } else {
        1.0
    }
}

/// Per closing condition, the scale of its tolerance: `ℓ` (m) for a length condition, 1 for an
/// angle (a component named `rotation about …`, [`crate::ModelNames::constraint_component`]).
pub(crate) fn condition_scales<M: Multibody + ?Sized>(
    model: &M,
    options: &ClosureOptions,
) -> Vec<f64> {
    let l = options.length_scale.unwrap_or_else(|| length_scale(model));
    (0..model.dimensions().constraints)
        .map(|i| {
            if model.constraint_component(i).starts_with("rotation") {
                1.0
            } else {
                l
            }
        })
        .collect()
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

/// The closing condition with the largest scaled residual `|c_i| / scales_i` and that
/// residual (the first NaN one, if any is NaN; `(0, 0)` for none).
pub(crate) fn worst_scaled_residual(c: &[f64], scales: &[f64]) -> (usize, f64) {
    c.iter()
        .zip(scales)
        .enumerate()
        .fold((0, 0.0), |(bi, bv), (i, (v, s))| {
            let r = v.abs() / s;
            if r > bv || r.is_nan() {
                (i, r)
            } else {
                (bi, bv)
            }
        })
}

/// The Newton decision on closing residuals `c` after `iterations` steps: `Ok(true)` when
/// every `|c_i| ≤ tolerance · scales_i` ([`condition_scales`]), `Ok(false)` to take another
/// step, and [`RuntimeError::ClosureNotConverged`] (naming the worst condition relative to
/// its scale) when the step budget is spent or the residual is not finite. Shared by every
/// loop-closing Newton iteration.
pub(crate) fn newton_converged(
    c: &[f64],
    scales: &[f64],
    options: &ClosureOptions,
    iterations: usize,
    time: f64,
) -> Result<bool, RuntimeError> {
    let (worst, relative) = worst_scaled_residual(c, scales);
    let residual = c.get(worst).map_or(0.0, |v| v.abs());
    if relative <= options.tolerance {
        return Ok(true);
    }
    if iterations >= options.max_iterations || !relative.is_finite() {
        return Err(RuntimeError::ClosureNotConverged {
            jacobian_conditioning: None,
            time,
            constraint: worst,
            at: String::new(),
            residual,
            iterations,
            partition: None,
        });
    }
    Ok(false)
}

/// [`check_finite`] with a branch-free fast path: `v · 0` is `±0` for finite `v` and NaN
/// otherwise, so the bitwise OR of those products has no exponent bit set exactly when every
/// entry is finite; only then is the slower scan (which names the index) skipped.
pub(crate) fn ensure_finite(
    quantity: &'static str,
    values: &[f64],
    time: f64,
) -> Result<(), RuntimeError> {
    if all_finite(values) {
        Ok(())
    } else {
        check_finite(quantity, values, time)
    }
}

/// Whether every entry is finite, branch-free (see [`ensure_finite`]).
#[inline]
pub(crate) fn all_finite(values: &[f64]) -> bool {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    let bits = values
        .iter()
        .fold(0_u64, |acc, &v| acc | (v * 0.0).to_bits());
    bits & EXPONENT == 0
}

/// The LU pivot ratio `min |u_kk| / max |u_kk|` (1 for `q = 0`; 0 if the largest pivot is 0
/// or any is not finite) of the `q × q` matrix `entry(row, column)`, factored
/// with partial pivoting and no singularity threshold (a singular block gives 0). Allocates:
/// for error messages and re-partitioning decisions, not for every step.
pub(crate) fn block_pivot_ratio(q: usize, entry: impl Fn(usize, usize) -> f64) -> f64 {
    let mut a: Vec<f64> = (0..q * q).map(|i| entry(i / q, i % q)).collect();
    pivot_ratio_in_place(&mut a, q)
}

/// The LU pivot ratio of the row-major `q × q` matrix `a` (overwritten by the elimination),
/// partial pivoting, no singularity threshold. No allocation (the fixed-size closure's figure).
pub(crate) fn pivot_ratio_in_place(a: &mut [f64], q: usize) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for k in 0..q {
        let (p, _) = (k..q).fold((k, -1.0), |(bi, bv), i| {
            let v = a[i * q + k].abs();
            if v > bv || v.is_nan() {
                (i, v)
            } else {
                (bi, bv)
            }
        });
        if p != k {
            for j in 0..q {
                a.swap(k * q + j, p * q + j);
            }
        }
        let pivot = a[k * q + k];
        if !pivot.is_finite() {
            return 0.0;
        }
        lo = lo.min(pivot.abs());
        hi = hi.max(pivot.abs());
        if pivot == 0.0 {
            continue;
        }
        for i in k + 1..q {
            let l = a[i * q + k] / pivot;
            for j in k + 1..q {
                a[i * q + j] -= l * a[k * q + j];
            }
        }
    }
    if q == 0 {
        1.0
    } else if hi > 0.0 {
        lo / hi
    } else {
        0.0
    }
}

/// The length `ℓ_f` (m) of the pivot figure ([`figure_scales`]): the model's
/// [`Multibody::characteristic_length`], 1 m where it reports no positive finite length. Not
/// capped at 1 m as the Newton tolerance's `ℓ` ([`length_scale`]) is: the figure of a
/// mechanism must not change when it is written in millimetres.
pub fn figure_length<M: Multibody + ?Sized>(model: &M) -> f64 {
    let l = model.characteristic_length();
    if l.is_finite() && l > 0.0 { l } else { 1.0 }
}

/// The scales of the pivot figure of the loop closures: `(rows, columns)`, per closing
/// condition (`q`) `ℓ_f` (m) for a length condition and 1 rad for an angle (a component named
/// `rotation about …`), per open-loop coordinate (`f^b`) `ℓ_f` for a translational one
/// ([`crate::ModelNames::coordinate_unit`] `"m"`) and 1 rad otherwise; `ℓ_f` is
/// [`figure_length`].
///
/// The figure is the LU pivot ratio `min |u_kk| / max |u_kk|` of the scaled dependent block
/// `D_r⁻¹ C_d D_c`: each entry `∂c_i/∂y_j · s_j / s_i` is dimensionless (how far condition
/// `i` moves, in its scale, when `y_j` moves by its scale), so the figure is the same in any
/// units and for a geometrically similar mechanism of any size, and a threshold on it means
/// the same for every model. Unscaled, a block mixing metres and radians gives a figure that
/// changes with the units (a slider-crank's differ by the rod length, m/rad, between its two
/// partitions).
pub fn figure_scales<M: Multibody + ?Sized>(model: &M) -> (Vec<f64>, Vec<f64>) {
    let l = figure_length(model);
    let dims = model.dimensions();
    let rows = (0..dims.constraints)
        .map(|i| {
            if model.constraint_component(i).starts_with("rotation") {
                1.0
            } else {
                l
            }
        })
        .collect();
    let columns = (0..dims.open_coordinates)
        .map(|j| {
            if model.coordinate_unit(j) == "m" {
                l
            } else {
                1.0
            }
        })
        .collect();
    (rows, columns)
}

/// The pivot figure of the `q × q` block `entry(row, column)` scaled by `rows` (`q`) and the
/// block's `columns` (`q`, [`figure_scales`]): `entry · columns[k] / rows[r]`. Allocates.
pub(crate) fn scaled_block_pivot_ratio(
    rows: &[f64],
    columns: &[f64],
    entry: impl Fn(usize, usize) -> f64,
) -> f64 {
    block_pivot_ratio(rows.len(), |r, k| entry(r, k) * columns[k] / rows[r])
}

/// The error of a closure method without inputs on a model whose closures read them (a
/// prescribed coordinate given by inputs moves a closure): a value at some fixed `u` would be
/// silently wrong.
pub(crate) fn inputs_needed(function: &str, instead: &str) -> RuntimeError {
    RuntimeError::InvalidArgument {
        message: format!(
            "`{function}`: the closures move with a prescribed coordinate given by inputs (they \
             depend on u): call `{instead}` with the inputs"
        ),
    }
}

/// `Σ a_k b_k` over the common length.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Workspace for coordinate partitioning: loop closure and the reduced equations of motion.
///
/// Internally everything runs on the partition blocks with plain loops over preallocated
/// buffers laid out so that the inner loops are contiguous: `X = −C_d⁻¹ C_i` (`q × f`, the
/// dependent rows of `J`) is stored row by row and solved for all `f` columns at once;
/// `T = M^b J` is `M^b_{:,i} + Σ_r X_{r,·} M^b_{:,d_r}` (column updates), and
/// `Jᵀ M^b J = T_i + Xᵀ T_d` (row updates). The identity rows of `J` are never multiplied.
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
    /// `X = −C_d⁻¹ C_i` (q × f), row-major: `X_{r,k}` at `r · f + k`.
    dependent_jacobian: Vec<f64>,
    /// `J`: its minimal rows are the identity from construction on; only the dependent rows
    /// are rewritten.
    jac: DMatrix<f64>,
    jbar: DVector<f64>,
    eval: Evaluation,
    /// `T = M^b J` (f^b × f, column-major).
    mass_times_jacobian: Vec<f64>,
    m_red: DMatrix<f64>,
    rhs: DVector<f64>,
    work_fb: Vec<f64>,
    work_q: Vec<f64>,
    mr: Ldlt,
    /// The dependent coordinates of the last successful closure, restored as the warm start
    /// when Newton fails (a trial state out of reach must not spoil the next start).
    dependent_saved: Vec<f64>,
    /// The minimal coordinates of the last successful closure, from which the next warm start
    /// is predicted to first order, `y_d ≈ y_d,last + X (y − y_last)`.
    minimal_saved: Vec<f64>,
    /// Whether `minimal_saved` and `dependent_jacobian` belong to the current warm start.
    predict: bool,
    /// Whether the closures depend on time ([`Multibody::closures_depend_on_time`]).
    time_dependent: bool,
    /// Whether the closures depend on the inputs ([`Multibody::closures_depend_on_inputs`]).
    input_dependent: bool,
    /// The inputs `u` the last closure solved at (zeros until the first; not read by
    /// closures that do not depend on them).
    inputs: Vec<f64>,
    /// Per closing condition, the scale of its Newton tolerance ([`ClosureOptions`]).
    scales: Vec<f64>,
    /// `c_t = ∂c/∂t` at the last closure (zero, and never evaluated, for closures that do not
    /// depend on time).
    closing_rate: Vec<f64>,
    /// `x_t = −C_d⁻¹ c_t` (q): the dependent velocities' part that the motion of the
    /// prescribed coordinates drives, `ẏ_d = X ẏ + x_t`.
    velocity_offset: Vec<f64>,
    /// The time of the last successful closure (s), the predictor's origin in `t`.
    time_saved: f64,
    /// The loop block of each dependent column ([`crate::assembly_branch`]).
    blocks: Vec<usize>,
    /// Work: the rows the LU of `C_d` chose.
    pivot_rows: Vec<usize>,
    /// The signs of the blocks' `det` at the last successful closure.
    last_branch: Option<u64>,
    /// The branch to follow ([`Partitioning::hold_branch`]; `None`: no guard).
    branch: Option<u64>,
    /// The model's spec names, for errors.
    names: ErrorNames,
    /// The pivot figure's row scales (`q`, [`figure_scales`]).
    figure_rows: Vec<f64>,
    /// The pivot figure's scales of the dependent columns (`q`, in dependent order).
    figure_columns: Vec<f64>,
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
        let (minimal, dependent) = split_coordinates(model)?;
        Self::with_partition(model, minimal, dependent, options)
    }

    /// As [`Partitioning::with_options`], with the minimal coordinates chosen from the closing
    /// Jacobian at the reference configuration instead of the model's flags
    /// ([`crate::choose_partition`]: QR with column pivoting). The choice is reported by
    /// [`Partitioning::minimal_indices`]; `y` and `ẏ` of every later call are those
    /// coordinates, in ascending `y^b` order.
    pub fn automatic<M: Multibody + ?Sized>(
        model: &M,
        options: ClosureOptions,
    ) -> Result<Self, RuntimeError> {
        let dims = model.dimensions();
        let mut yb = vec![0.0; dims.open_coordinates];
        model.reference_coordinates(&mut yb)?;
        let mut cj = DMatrix::zeros(dims.constraints, dims.open_coordinates);
        // The reference configuration is that of t = 0 and u = 0.
        let u = vec![0.0; dims.inputs];
        model.closing_jacobian_with_inputs(&yb, &u, 0.0, &mut cj)?;
        let choice = crate::partition_choice::choose_partition_for(model, &cj)?;
        Self::with_partition(model, choice.minimal, choice.dependent, options)
    }

    /// As [`Partitioning::with_options`], with the minimal coordinates given as indices into
    /// `y^b` (`minimal`, any order; `y` and `ẏ` of later calls are in ascending `y^b` order) in
    /// place of the model's flags: what a re-partition during a run builds
    /// ([`crate::repartition`]). An error unless there are exactly `f` distinct indices below
    /// `f^b`.
    pub fn with_minimal<M: Multibody + ?Sized>(
        model: &M,
        minimal: &[usize],
        options: ClosureOptions,
    ) -> Result<Self, RuntimeError> {
        let dims = model.dimensions();
        let mut sorted = minimal.to_vec();
        sorted.sort_unstable();
        sorted.dedup();
        if sorted.len() != minimal.len() || sorted.iter().any(|&i| i >= dims.open_coordinates) {
            return Err(RuntimeError::InvalidArgument {
                message: format!(
                    "minimal coordinates {minimal:?}: need distinct indices below f^b = {}",
                    dims.open_coordinates
                ),
            });
        }
        let dependent: Vec<usize> = (0..dims.open_coordinates)
            .filter(|i| sorted.binary_search(i).is_err())
            .collect();
        Self::with_partition(model, sorted, dependent, options)
    }

    fn with_partition<M: Multibody + ?Sized>(
        model: &M,
        minimal: Vec<usize>,
        dependent: Vec<usize>,
        options: ClosureOptions,
    ) -> Result<Self, RuntimeError> {
        let dims = model.dimensions();
        if minimal.len() != dims.minimal_coordinates || dependent.len() != dims.constraints {
            return Err(RuntimeError::Partition {
                marked: minimal.len(),
                expected: dims.minimal_coordinates,
                open: dims.open_coordinates,
                constraints: dims.constraints,
            });
        }
        let (n, f, q) = (
            dims.open_coordinates,
            dims.minimal_coordinates,
            dims.constraints,
        );
        let mut yb = DVector::zeros(n);
        model.reference_coordinates(yb.as_mut_slice())?;
        let names = ErrorNames::of(model).with_minimal(&minimal);
        let mut jac = DMatrix::zeros(n, f);
        for (k, &i) in minimal.iter().enumerate() {
            jac[(i, k)] = 1.0;
        }
        // The loops' block structure from `C_d` at a generic configuration; where the
        // Jacobian cannot be evaluated there, one block (the whole determinant) is followed.
        let mut blocks: Vec<usize> = vec![0; q];
        let mut generic = vec![0.0; n];
        crate::assembly_branch::generic_configuration(yb.as_slice(), &mut generic);
        let mut cj = DMatrix::zeros(q, n);
        let u = vec![0.0; dims.inputs];
        if (model.closing_jacobian_with_inputs(&generic, &u, 0.0, &mut cj)).is_ok() {
            crate::assembly_branch::column_blocks(q, |r, k| cj[(r, dependent[k])], &mut blocks);
        }
        let (figure_rows, columns) = figure_scales(model);
        let figure_columns = dependent.iter().map(|&d| columns[d]).collect();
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
            dependent_jacobian: vec![0.0; q * f],
            jac,
            jbar: DVector::zeros(n),
            eval: Evaluation::new(dims),
            mass_times_jacobian: vec![0.0; n * f],
            m_red: DMatrix::zeros(f, f),
            rhs: DVector::zeros(f),
            work_fb: vec![0.0; n],
            work_q: vec![0.0; q],
            mr: Ldlt::new(f),
            dependent_saved: vec![0.0; q],
            minimal_saved: vec![0.0; f],
            predict: false,
            time_dependent: model.closures_depend_on_time(),
            input_dependent: model.closures_depend_on_inputs(),
            inputs: vec![0.0; dims.inputs],
            scales: condition_scales(model, &options),
            closing_rate: vec![0.0; q],
            velocity_offset: vec![0.0; q],
            time_saved: 0.0,
            blocks,
            pivot_rows: vec![0; q],
            last_branch: None,
            branch: None,
            names,
            figure_rows,
            figure_columns,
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

    /// The condition figure of the dependent block `C_d` at the last closure (its Jacobian at
    /// the last factorization): the smallest pivot of the LU factorization (partial pivoting)
    /// of the scaled block `D_r⁻¹ C_d D_c` relative to the largest, `min |u_kk| / max |u_kk|`
    /// (1 for a well-scaled orthogonal block, 0 singular; 1 with no closing conditions; the
    /// scales and why: [`figure_scales`]). It is independent of the units and the model's
    /// size, and like `σ_min/σ_max` it goes to zero like the distance to a configuration
    /// where the minimal coordinates stop determining the dependent ones. Costs one `q × q`
    /// LU (and its allocation): for a check per accepted step, not per evaluation.
    pub fn dependent_pivot_ratio(&self) -> f64 {
        let q = self.dims.constraints;
        let (cj, dependent) = (self.cj.as_slice(), &self.dependent);
        scaled_block_pivot_ratio(&self.figure_rows, &self.figure_columns, |r, k| {
            cj[dependent[k] * q + r]
        })
    }

    /// Replace the warm start of the dependent coordinates by those of `yb` (all `f^b` given).
    /// The next closure starts from them as given (no prediction from an earlier state); a
    /// held assembly branch ([`Partitioning::hold_branch`]) stays held.
    pub fn set_warm_start(&mut self, yb: &[f64]) -> Result<(), RuntimeError> {
        check_len("yb", yb, self.dims.open_coordinates)?;
        for &d in &self.dependent {
            self.yb[d] = yb[d];
        }
        self.predict = false;
        Ok(())
    }

    /// From now on, follow the assembly branch of the last successful closure: a closure whose
    /// loop blocks' `det C_d` signs differ from it is [`RuntimeError::ClosureBranchChanged`]
    /// (and leaves the warm start as it was). The integrators hold the branch of every accepted
    /// state (through [`crate::system::PartitionedSystem`]); before the first call any branch
    /// is accepted.
    pub fn hold_branch(&mut self) {
        if self.last_branch.is_some() {
            self.branch = self.last_branch;
        }
    }

    /// Solve `c(y^b) = 0` for the dependent coordinates at minimal coordinates `y`, and form `J`.
    /// Errors name the closing condition, coordinate or entry by its spec name. A model whose
    /// closures depend on the inputs ([`Multibody::closures_depend_on_inputs`]) is refused
    /// with an error naming [`Partitioning::close_positions_with_inputs`].
    pub fn close_positions<M: Multibody + ?Sized>(
        &mut self,
        model: &M,
        t: f64,
        y: &[f64],
    ) -> Result<(), RuntimeError> {
        if self.input_dependent {
            return Err(inputs_needed(
                "close_positions",
                "close_positions_with_inputs",
            ));
        }
        // The closures do not read the inputs: the stored ones stand.
        self.close_positions_by_index(model, t, None, y)
            .map_err(|e| self.names.name(e))
    }

    /// [`Partitioning::close_positions`] at inputs `u` (N, N m, …; the model's `u`): the
    /// closures are solved as `c(y^b, u, t) = 0` and `x_t = −C_d⁻¹ c_t(y^b, u, t)`, with the
    /// prescribed coordinates that inputs give at these inputs. For closures that do not read
    /// the inputs it is [`Partitioning::close_positions`].
    pub fn close_positions_with_inputs<M: Multibody + ?Sized>(
        &mut self,
        model: &M,
        t: f64,
        u: &[f64],
        y: &[f64],
    ) -> Result<(), RuntimeError> {
        self.close_positions_by_index(model, t, Some(u), y)
            .map_err(|e| self.names.name(e))
    }

    /// The closure at inputs `u` (`None`: those of the last closure, for closures that do not
    /// read them).
    fn close_positions_by_index<M: Multibody + ?Sized>(
        &mut self,
        model: &M,
        t: f64,
        u: Option<&[f64]>,
        y: &[f64],
    ) -> Result<(), RuntimeError> {
        check_len("y", y, self.dims.minimal_coordinates)?;
        check_finite("minimal coordinates", y, t)?;
        if let Some(u) = u {
            check_len("u", u, self.dims.inputs)?;
            check_finite("inputs", u, t)?;
            self.inputs.copy_from_slice(u);
        }
        for (k, &i) in self.minimal.iter().enumerate() {
            self.yb[i] = y[k];
        }
        for (s, &d) in self.dependent_saved.iter_mut().zip(&self.dependent) {
            *s = self.yb[d];
        }
        let mut predicted_closure = false;
        if self.predict {
            // The first-order predictor from the last closed state: Newton then starts an
            // O(|Δy|²) distance from the solution instead of O(|Δy|), which saves iterations
            // and keeps a large trial step from converging onto another assembly branch.
            let f = self.dims.minimal_coordinates;
            // With time-dependent closures also `+ x_t (t − t_last)`.
            let dt = t - self.time_saved;
            for ((row, &d), &xt) in self
                .dependent_jacobian
                .chunks_exact(f.max(1))
                .zip(&self.dependent)
                .zip(&self.velocity_offset)
            {
                let mut shift = xt * dt;
                for ((&xrk, &yk), &yk_last) in row.iter().zip(y).zip(&self.minimal_saved) {
                    shift += xrk * (yk - yk_last);
                }
                self.yb[d] += shift;
            }
            predicted_closure = self
                .newton(model, t)
                .and_then(|()| self.factor_dependent_jacobian(model, t))
                .is_ok();
            if !predicted_closure {
                // Far outside the predictor's range (a large trial step on a curved loop)
                // the last solution itself can be the better start: try it once.
                for (s, &d) in self.dependent_saved.iter().zip(&self.dependent) {
                    self.yb[d] = *s;
                }
            }
        }
        let closed = if predicted_closure {
            Ok(())
        } else {
            self.newton(model, t)
                .and_then(|()| self.factor_dependent_jacobian(model, t))
        };
        // The assembly branch: each loop block's `det` keeps its sign along any path of
        // regular configurations, so a change means Newton closed a loop on another assembly
        // (a mirrored dyad) than the held state ([`crate::assembly_branch`]).
        let closed = closed.and_then(|()| {
            self.cd.pivot_rows(&mut self.pivot_rows);
            let rows = &self.pivot_rows;
            let cd = &self.cd;
            let pattern = crate::assembly_branch::block_signs(
                &self.blocks,
                |k| rows[k],
                |k| cd.pivot(k) < 0.0,
            );
            self.last_branch = Some(crate::assembly_branch::follow(self.branch, pattern, t)?);
            Ok(())
        });
        if let Err(e) = closed {
            for (s, &d) in self.dependent_saved.iter().zip(&self.dependent) {
                self.yb[d] = *s;
            }
            return Err(e);
        }
        // One more Newton correction with the factorization J needs anyway: within tolerance
        // the iterate still carries the warm start's error (up to the tolerance, 1e-12 m);
        // after it only rounding (Newton's quadratic convergence), so the dependent
        // coordinates are a smooth function of `y`. A stiff coupling on a dependent coordinate
        // would otherwise turn the left-over 1e-12 m into force noise (1 N at k = 1e12 N/m),
        // which error control and difference Jacobians cannot tell from dynamics.
        for (w, c) in self.work_q.iter_mut().zip(self.c.iter()) {
            *w = -c;
        }
        self.cd.solve_in_place(&mut self.work_q);
        for (k, &d) in self.dependent.iter().enumerate() {
            self.yb[d] += self.work_q[k];
        }
        // X = −C_d⁻¹ C_i, all columns in one solve, and the dependent rows of J.
        let (n, f, q) = (
            self.dims.open_coordinates,
            self.dims.minimal_coordinates,
            self.dims.constraints,
        );
        let cj = self.cj.as_slice();
        let x = &mut self.dependent_jacobian;
        for (k, &i) in self.minimal.iter().enumerate() {
            for (r, &cji) in cj[i * q..(i + 1) * q].iter().enumerate() {
                x[r * f + k] = -cji;
            }
        }
        self.cd.solve_rows_in_place(x, f);
        let jac = self.jac.as_mut_slice();
        for (row, &d) in x.chunks_exact(f.max(1)).zip(&self.dependent) {
            for (k, &xrk) in row.iter().enumerate() {
                jac[d + k * n] = xrk;
            }
        }
        // x_t = −C_d⁻¹ c_t, at the corrected configuration.
        if self.time_dependent {
            model.closing_rate_with_inputs(
                self.yb.as_slice(),
                &self.inputs,
                t,
                &mut self.closing_rate,
            )?;
            ensure_finite("closing rate c_t", &self.closing_rate, t)?;
            for (w, c) in self.velocity_offset.iter_mut().zip(&self.closing_rate) {
                *w = -c;
            }
            self.cd.solve_in_place(&mut self.velocity_offset);
        }
        // Only the dependent rows of J change; the whole of J is scanned to name a bad entry.
        if all_finite(x) && all_finite(&self.velocity_offset) {
            self.minimal_saved.copy_from_slice(y);
            self.time_saved = t;
            self.predict = true;
            Ok(())
        } else {
            check_finite("velocity Jacobian J", self.jac.as_slice(), t)?;
            check_finite("velocity offset x_t", &self.velocity_offset, t)
        }
    }

    /// Newton on the dependent coordinates from the current `y^b` until `max |c_i|` is within
    /// the tolerance.
    fn newton<M: Multibody + ?Sized>(&mut self, model: &M, t: f64) -> Result<(), RuntimeError> {
        let mut iterations = 0;
        loop {
            model.closing_conditions_with_inputs(
                self.yb.as_slice(),
                &self.inputs,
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
                let q = self.dims.constraints;
                let mut cj = DMatrix::zeros(q, self.dims.open_coordinates);
                let block = match model.closing_jacobian_with_inputs(
                    self.yb.as_slice(),
                    &self.inputs,
                    t,
                    &mut cj,
                ) {
                    Ok(()) => cj.select_columns(&self.dependent),
                    Err(_) => DMatrix::from_element(q, q, f64::NAN),
                };
                e.with_conditioning(|| conditioning(block.clone()))
                    .with_partition(ClosureKind::RunTimeSized, || {
                        scaled_block_pivot_ratio(&self.figure_rows, &self.figure_columns, |r, k| {
                            block[(r, k)]
                        })
                    })
            })?;
            if converged {
                return Ok(());
            }
            self.factor_dependent_jacobian(model, t)?;
            for (w, c) in self.work_q.iter_mut().zip(self.c.iter()) {
                *w = -c;
            }
            self.cd.solve_in_place(&mut self.work_q);
            for (k, &d) in self.dependent.iter().enumerate() {
                self.yb[d] += self.work_q[k];
            }
            iterations += 1;
        }
    }

    fn factor_dependent_jacobian<M: Multibody + ?Sized>(
        &mut self,
        model: &M,
        t: f64,
    ) -> Result<(), RuntimeError> {
        model.closing_jacobian_with_inputs(self.yb.as_slice(), &self.inputs, t, &mut self.cj)?;
        ensure_finite("closing Jacobian", self.cj.as_slice(), t)?;
        let q = self.dims.constraints;
        let cj = self.cj.as_slice();
        let cd = self.cd.matrix_mut().as_mut_slice();
        for (col, &d) in self.dependent.iter().enumerate() {
            cd[col * q..(col + 1) * q].copy_from_slice(&cj[d * q..(d + 1) * q]);
        }
        self.cd
            .factor()
            .map_err(|s| RuntimeError::SingularClosingJacobian {
                time: t,
                constraint: s.row,
                at: self.names.dependent_coordinate(s.row),
                pivot: s.pivot,
                residual: max_abs(self.c.as_slice()).1,
                partition: None,
            })
            .map_err(|e| {
                let dependent = &self.dependent;
                e.with_partition(ClosureKind::RunTimeSized, || {
                    scaled_block_pivot_ratio(&self.figure_rows, &self.figure_columns, |r, k| {
                        cj[dependent[k] * q + r]
                    })
                })
            })
    }

    /// Dependent velocities from `C ẏ^b + c_t = 0`: `ẏ^b = J ẏ + x_t` (`x_t = 0` for
    /// closures that do not depend on time). Call after [`Partitioning::close_positions`]
    /// (which evaluates `c_t` at its time).
    pub fn close_velocities(&mut self, yd: &[f64]) -> Result<(), RuntimeError> {
        check_len("yd", yd, self.dims.minimal_coordinates)?;
        let f = self.dims.minimal_coordinates;
        for (k, &i) in self.minimal.iter().enumerate() {
            self.ydb[i] = yd[k];
        }
        for ((row, &d), &xt) in self
            .dependent_jacobian
            .chunks_exact(f.max(1))
            .zip(&self.dependent)
            .zip(&self.velocity_offset)
        {
            self.ydb[d] = dot(row, yd) + xt;
        }
        Ok(())
    }

    /// Evaluate the model at the closed state and form the reduced mass matrix and forces.
    /// Non-finite inputs `u` are rejected by name before the model sees them (the generated
    /// code's simplifications assume finite symbols); a non-finite model output is named by
    /// its spec name ("generalized force of `l_1`").
    pub fn evaluate_reduced<M: Multibody + ?Sized>(
        &mut self,
        model: &M,
        t: f64,
        u: &[f64],
    ) -> Result<(), RuntimeError> {
        self.evaluate_reduced_by_index(model, t, u)
            .map_err(|e| self.names.name(e))
    }

    fn evaluate_reduced_by_index<M: Multibody + ?Sized>(
        &mut self,
        model: &M,
        t: f64,
        u: &[f64],
    ) -> Result<(), RuntimeError> {
        ensure_finite("inputs", u, t)?;
        model.evaluate(
            self.yb.as_slice(),
            self.ydb.as_slice(),
            u,
            t,
            &mut self.eval,
        )?;
        let (n, f) = (self.dims.open_coordinates, self.dims.minimal_coordinates);
        // j̄: C_d j̄_d = −γ, j̄_i = 0 (the minimal entries stay zero from construction on).
        for (w, g) in self.work_q.iter_mut().zip(self.eval.gamma.iter()) {
            *w = -g;
        }
        self.cd.solve_in_place(&mut self.work_q);
        for (&d, &w) in self.dependent.iter().zip(&self.work_q) {
            self.jbar[d] = w;
        }
        // w = q − k − M j̄ = q − k − M_{:,d} j̄_d
        let mass = self.eval.mass_matrix.as_slice();
        for ((w, &qi), &ki) in self
            .work_fb
            .iter_mut()
            .zip(self.eval.q.iter())
            .zip(self.eval.k.iter())
        {
            *w = qi - ki;
        }
        for (&d, &jd) in self.dependent.iter().zip(&self.work_q) {
            axpy(&mut self.work_fb, -jd, &mass[d * n..(d + 1) * n]);
        }
        // T = M J: column b is M_{:,i_b} + Σ_r X_{r,b} M_{:,d_r}. The loop over the columns b
        // is innermost so that consecutive updates are independent (no chain through memory).
        let x = &self.dependent_jacobian;
        let t_all = &mut self.mass_times_jacobian;
        for (t_b, &ib) in t_all.chunks_exact_mut(n.max(1)).zip(&self.minimal) {
            t_b.copy_from_slice(&mass[ib * n..(ib + 1) * n]);
        }
        for (x_r, &dr) in x.chunks_exact(f.max(1)).zip(&self.dependent) {
            let mass_r = &mass[dr * n..(dr + 1) * n];
            for (t_b, &xrb) in t_all.chunks_exact_mut(n.max(1)).zip(x_r) {
                axpy(t_b, xrb, mass_r);
            }
        }
        // Jᵀ M J = T_i + Xᵀ T_d: column b is T_{i,b} + Σ_r T_{d_r,b} X_{r,·}ᵀ.
        let m_red = self.m_red.as_mut_slice();
        for (m_b, t_b) in m_red
            .chunks_exact_mut(f.max(1))
            .zip(t_all.chunks_exact(n.max(1)))
        {
            for (v, &ia) in m_b.iter_mut().zip(&self.minimal) {
                *v = t_b[ia];
            }
        }
        for (x_r, &dr) in x.chunks_exact(f.max(1)).zip(&self.dependent) {
            for (m_b, t_b) in m_red
                .chunks_exact_mut(f.max(1))
                .zip(t_all.chunks_exact(n.max(1)))
            {
                axpy(m_b, t_b[dr], x_r);
            }
        }
        // Jᵀ w = w_i + Xᵀ w_d.
        let rhs = self.rhs.as_mut_slice();
        for (v, &ia) in rhs.iter_mut().zip(&self.minimal) {
            *v = self.work_fb[ia];
        }
        for (row, &dr) in x.chunks_exact(f.max(1)).zip(&self.dependent) {
            axpy(rhs, self.work_fb[dr], row);
        }
        // Every entry of M^b, k^b, q^b and γ reaches Jᵀ M J, Jᵀ w or j̄ through products
        // with finite factors, and NaN or infinity survive those (∞ · 0 is NaN), so checking
        // the (fewer) results finds any non-finite model output; the inputs are then checked
        // in order to name it. (With f = 0 there are no reduced equations to check.)
        if f == 0
            || !all_finite(self.m_red.as_slice())
            || !all_finite(self.rhs.as_slice())
            || !all_finite(self.jbar.as_slice())
        {
            ensure_finite("mass matrix", self.eval.mass_matrix.as_slice(), t)?;
            ensure_finite("k", self.eval.k.as_slice(), t)?;
            ensure_finite("q", self.eval.q.as_slice(), t)?;
            ensure_finite("gamma", self.eval.gamma.as_slice(), t)?;
        }
        Ok(())
    }

    /// Solve the reduced equations for `ÿ` (and store `ÿ^b = J ÿ + j̄`). Call after
    /// [`Partitioning::evaluate_reduced`].
    pub fn solve_accelerations(&mut self, t: f64, ydd: &mut [f64]) -> Result<(), RuntimeError> {
        check_len("ydd", ydd, self.dims.minimal_coordinates)?;
        // Jᵀ M^b J is symmetric positive definite (M^b is, J has full column rank): LDLᵀ.
        self.mr.matrix_mut().copy_from_slice(self.m_red.as_slice());
        self.mr.factor().map_err(|s| {
            let at = self.names.minimal_coordinate(s.row);
            mass_matrix_error("reduced mass matrix", t, s, at)
        })?;
        ydd.copy_from_slice(self.rhs.as_slice());
        self.mr.solve_in_place(ydd);
        ensure_finite("minimal accelerations", ydd, t).map_err(|e| self.names.name(e))?;
        let f = self.dims.minimal_coordinates;
        for (k, &i) in self.minimal.iter().enumerate() {
            self.yddb[i] = ydd[k];
        }
        for (row, &d) in self
            .dependent_jacobian
            .chunks_exact(f.max(1))
            .zip(&self.dependent)
        {
            self.yddb[d] = self.jbar[d] + dot(row, ydd);
        }
        Ok(())
    }

    /// Everything in one call: close positions and velocities at `(y, ẏ)`, evaluate at inputs
    /// `u` and time `t`, and write `ÿ` (closures that read the inputs are closed at `u`).
    pub fn accelerations<M: Multibody + ?Sized>(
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

    /// `x_t` (q, dependent order): the part of the dependent velocities the closures' own
    /// motion drives, `ẏ_d = X ẏ + x_t` (zero where the closures do not depend on time).
    pub fn velocity_offset(&self) -> &[f64] {
        &self.velocity_offset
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
