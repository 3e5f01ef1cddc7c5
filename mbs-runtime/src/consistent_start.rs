//! Consistent initial states of a closed-loop model, and the error for a start that violates
//! the closures.
//!
//! A start is given per open-loop coordinate (m or rad) and velocity (m/s or rad/s), any of
//! them optional. The minimal (independent) ones fix the state: the dependent coordinates
//! follow from the loop closure `c(y^b) = 0` (Newton from the given values, or the reference
//! configuration where none is given) and the dependent velocities from the velocity
//! constraint `C ẏ^b + c_t = 0`. Dependent values that the spec or scenario also gives must
//! keep the closures within the tolerance ([`START_TOLERANCE`], scaled like the closures'
//! Newton tolerance): with them in place of the consistent values, every closing condition
//! `|c_i| ≤ tolerance · s_i` and `|(C ẏ^b + c_t)_i| ≤ tolerance · s_i`, where `s_i` is the
//! model's length `ℓ` (m; [`crate::length_scale`], at most 1 m) for a length condition and 1
//! for an angle condition. Otherwise the start is rejected with an error that names the
//! coordinate, both values, the difference and the closing condition it breaks, never moved
//! silently. [`check_open_start`] is the same check for a complete open-loop state, which the
//! multiplier formulation starts from ([`crate::MultiplierSystem::consistent_initial_state`]).
//!
//! ```
//! # use mbs_runtime::{Multibody, START_TOLERANCE, consistent_start};
//! # fn demo(model: &dyn Multibody, reference: &[f64]) -> Result<(), mbs_runtime::RuntimeError> {
//! // Crank angle and rate given; the dependent coordinates and velocities follow.
//! let start = consistent_start(model, reference, &[Some(0.7), None, None],
//!     &[Some(2.0), None, None], START_TOLERANCE)?;
//! # let _ = start; Ok(()) }
//! ```

use crate::closed_loop::{ClosureOptions, Partitioning, condition_scales};
use crate::error::RuntimeError;
use crate::model::Multibody;

/// How far a given start may violate the closures, relative to the model's size: a closing
/// condition on lengths may be off by `START_TOLERANCE · ℓ` (m, and m/s in the velocity
/// constraint), one on angles by `START_TOLERANCE` (rad, rad/s), with `ℓ` the model's length
/// capped at 1 m ([`crate::length_scale`], as for the closures' Newton tolerance). On a
/// metre-scale model that is the absolute 1e-8 m of before, which is loose enough for starts
/// written with eight or nine significant digits (the Andrews mechanism's start in the Hairer
/// test set has ten) and tight enough that a start a tenth of a millimetre off is refused; a
/// millimetre-scale mechanism (ℓ = 1e-3 m) is held to 1e-11 m, the same relative accuracy.
pub const START_TOLERANCE: f64 = 1e-8;

/// `|v_i| ≤ tolerance · scales_i` for all `i`, or the worst `i` and its allowed size.
fn worst_violation(values: &[f64], scales: &[f64], tolerance: f64) -> Option<(usize, f64)> {
    let mut worst: Option<(usize, f64, f64)> = None;
    for (i, (v, s)) in values.iter().zip(scales).enumerate() {
        let relative = v.abs() / s;
        if !(relative <= tolerance)
            && worst.is_none_or(|(_, r, _)| relative > r || relative.is_nan())
        {
            worst = Some((i, relative, tolerance * s));
        }
    }
    worst.map(|(i, _, allowed)| (i, allowed))
}

/// "closure `joint_c` (x)" for closing condition `i`.
fn condition_name<M: Multibody + ?Sized>(model: &M, i: usize) -> String {
    match (model.constraint_name(i), model.constraint_component(i)) {
        ("", _) => format!("closing condition {i}"),
        (name, component) => format!("closure `{name}` ({component})"),
    }
}

/// A consistent start: minimal and open-loop coordinates and velocities.
#[derive(Clone, Debug, PartialEq)]
pub struct ConsistentStart {
    /// Minimal coordinates `y` (m, rad), in the model's minimal order.
    pub minimal: Vec<f64>,
    /// Minimal velocities `ẏ` (m/s, rad/s).
    pub minimal_velocities: Vec<f64>,
    /// All open-loop coordinates `y^b` on the closure (m, rad).
    pub open: Vec<f64>,
    /// All open-loop velocities `ẏ^b` on the velocity constraint (m/s, rad/s).
    pub open_velocities: Vec<f64>,
}

/// The consistent start from the given open-loop values (`None`: not given). Positions not
/// given start from `reference` (the Newton guess for dependent ones, the value for minimal
/// ones), velocities not given from zero (minimal) or the velocity constraint (dependent).
/// Errors: a given dependent value off the consistent one by more than `tolerance`. The start
/// is at `t = 0`; a model whose closures depend on the inputs is refused here (use
/// [`consistent_start_with_inputs`] with the inputs at the start).
pub fn consistent_start<M: Multibody + ?Sized>(
    model: &M,
    reference: &[f64],
    coordinates: &[Option<f64>],
    velocities: &[Option<f64>],
    tolerance: f64,
) -> Result<ConsistentStart, RuntimeError> {
    if model.closures_depend_on_inputs() {
        return Err(crate::closed_loop::inputs_needed(
            "consistent_start",
            "consistent_start_with_inputs",
        ));
    }
    let u = vec![0.0; model.dimensions().inputs];
    consistent_start_with_inputs(model, reference, coordinates, velocities, &u, tolerance)
}

/// [`consistent_start`] at inputs `u` (the model's inputs at `t = 0`): where a prescribed
/// coordinate given by inputs moves a closure, the dependent coordinates solve
/// `c(y^b, u, 0) = 0` and the dependent velocities `C ẏ^b + c_t(y^b, u, 0) = 0` (a crank
/// commanded to `u_phi` at the start, turning at `u_phid`). For other models `u` is not read.
pub fn consistent_start_with_inputs<M: Multibody + ?Sized>(
    model: &M,
    reference: &[f64],
    coordinates: &[Option<f64>],
    velocities: &[Option<f64>],
    u: &[f64],
    tolerance: f64,
) -> Result<ConsistentStart, RuntimeError> {
    let n = model.dimensions().open_coordinates;
    crate::model::check_len("u", u, model.dimensions().inputs)?;
    for (what, len) in [
        ("reference", reference.len()),
        ("coordinates", coordinates.len()),
        ("velocities", velocities.len()),
    ] {
        if len != n {
            return Err(RuntimeError::InvalidArgument {
                message: format!("start: `{what}` has {len} entries, the model has f^b = {n}"),
            });
        }
    }
    let mut closure = Partitioning::new(model)?;
    let guess: Vec<f64> = (reference.iter().zip(coordinates))
        .map(|(r, given)| given.unwrap_or(*r))
        .collect();
    closure.set_warm_start(&guess)?;
    let minimal: Vec<f64> = closure
        .minimal_indices()
        .iter()
        .map(|&i| guess[i])
        .collect();
    let minimal_velocities: Vec<f64> = (closure.minimal_indices().iter())
        .map(|&i| velocities[i].unwrap_or(0.0))
        .collect();
    closure.close_positions_with_inputs(model, 0.0, u, &minimal)?;
    closure.close_velocities(&minimal_velocities)?;
    let open = closure.open_coordinates().to_vec();
    let open_velocities = closure.open_velocities().to_vec();
    let scales = condition_scales(model, &ClosureOptions::default());
    let m = model.dimensions().constraints;
    // The given dependent values in place of the consistent ones.
    let (mut given_yb, mut given_ydb) = (open.clone(), open_velocities.clone());
    for &d in closure.dependent_indices() {
        given_yb[d] = coordinates[d].unwrap_or(open[d]);
        given_ydb[d] = velocities[d].unwrap_or(open_velocities[d]);
    }
    let mut c = vec![0.0; m];
    model.closing_conditions_with_inputs(&given_yb, u, 0.0, &mut c)?;
    // C ẏ^b + c_t at the consistent configuration, where C ẏ_consistent + c_t = 0: the rate
    // the given velocities' difference alone leaves.
    let mut cj = nalgebra::DMatrix::zeros(m, n);
    model.closing_jacobian_with_inputs(&open, u, 0.0, &mut cj)?;
    let difference: Vec<f64> = given_ydb
        .iter()
        .zip(&open_velocities)
        .map(|(g, o)| g - o)
        .collect();
    let rate = &cj * nalgebra::DVector::from_column_slice(&difference);
    for (what, unit, given, consistent, residuals) in [
        ("coordinate", "m or rad", coordinates, &open, c.as_slice()),
        (
            "velocity of",
            "m/s or rad/s",
            velocities,
            &open_velocities,
            rate.as_slice(),
        ),
    ] {
        let Some((i, allowed)) = worst_violation(residuals, &scales, tolerance) else {
            continue;
        };
        // The given dependent value furthest from its consistent one.
        let (d, given_value, off) = closure
            .dependent_indices()
            .iter()
            .filter_map(|&d| given[d].map(|g| (d, g, (g - consistent[d]).abs())))
            .fold((usize::MAX, 0.0, -1.0), |best, x| {
                if !(x.2 <= best.2) { x } else { best }
            });
        let coordinate = model.coordinate_name(d.min(n.saturating_sub(1)));
        return Err(RuntimeError::InvalidArgument {
            message: format!(
                "the start violates the loop closure: dependent {what} `{coordinate}` is given \
                 as {given_value}, but the closure from the minimal coordinates gives {} ({unit}; \
                 off by {off:e}), which leaves {} at {:e} against the tolerance {allowed:e} \
                 (START_TOLERANCE {tolerance:e} relative to the model's length for lengths); give \
                 only the minimal coordinates (the dependent ones follow), or values on the \
                 closure",
                consistent[d.min(n.saturating_sub(1))],
                condition_name(model, i),
                residuals[i]
            ),
        });
    }
    Ok(ConsistentStart {
        minimal,
        minimal_velocities,
        open,
        open_velocities,
    })
}

/// Check a complete open-loop start `(y^b, ẏ^b)` at `t = 0` (where a scenario starts): every
/// `|c_i(y^b, 0)|` and `|(C ẏ^b + c_t)_i|` within `tolerance` times the condition's scale (ℓ
/// for lengths, 1 for angles; see [`START_TOLERANCE`]), else an error naming the worst closing
/// condition. A model whose closures depend on the inputs is refused here (use
/// [`check_open_start_with_inputs`]).
pub fn check_open_start<M: Multibody + ?Sized>(
    model: &M,
    yb: &[f64],
    ydb: &[f64],
    tolerance: f64,
) -> Result<(), RuntimeError> {
    if model.closures_depend_on_inputs() {
        return Err(crate::closed_loop::inputs_needed(
            "check_open_start",
            "check_open_start_with_inputs",
        ));
    }
    let u = vec![0.0; model.dimensions().inputs];
    check_open_start_with_inputs(model, yb, ydb, &u, tolerance)
}

/// [`check_open_start`] at inputs `u` (the model's inputs at `t = 0`): `c(y^b, u, 0)` and
/// `C ẏ^b + c_t(y^b, u, 0)` where the closures depend on the inputs.
pub fn check_open_start_with_inputs<M: Multibody + ?Sized>(
    model: &M,
    yb: &[f64],
    ydb: &[f64],
    u: &[f64],
    tolerance: f64,
) -> Result<(), RuntimeError> {
    let dims = model.dimensions();
    crate::model::check_len("u", u, dims.inputs)?;
    let (n, m) = (dims.open_coordinates, dims.constraints);
    crate::model::check_len("yb", yb, n)?;
    crate::model::check_len("ydb", ydb, n)?;
    let mut c = vec![0.0; m];
    model.closing_conditions_with_inputs(yb, u, 0.0, &mut c)?;
    let mut cj = nalgebra::DMatrix::zeros(m, n);
    model.closing_jacobian_with_inputs(yb, u, 0.0, &mut cj)?;
    let mut c_t = nalgebra::DVector::zeros(m);
    model.closing_rate_with_inputs(yb, u, 0.0, c_t.as_mut_slice())?;
    let rate = &cj * nalgebra::DVector::from_column_slice(ydb) + c_t;
    let scales = condition_scales(model, &ClosureOptions::default());
    for (what, values) in [("position", c.as_slice()), ("velocity", rate.as_slice())] {
        if let Some((i, allowed)) = worst_violation(values, &scales, tolerance) {
            return Err(RuntimeError::InvalidArgument {
                message: format!(
                    "the start violates the loop closure in {what}: {} is {:e} (tolerance \
                     {allowed:e}: {tolerance:e} relative to the model's length for lengths); the \
                     multiplier formulation would project it onto another configuration, so it \
                     is refused: start from values on the closure (e.g. from the minimal \
                     coordinates, `consistent_start`)",
                    condition_name(model, i),
                    values[i]
                ),
            });
        }
    }
    Ok(())
}
