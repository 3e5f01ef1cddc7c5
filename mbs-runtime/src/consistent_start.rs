//! Consistent initial states of a closed-loop model, and the error for a start that violates
//! the closures.
//!
//! A start is given per open-loop coordinate (m or rad) and velocity (m/s or rad/s), any of
//! them optional. The minimal (independent) ones fix the state: the dependent coordinates
//! follow from the loop closure `c(y^b) = 0` (Newton from the given values, or the reference
//! configuration where none is given) and the dependent velocities from the velocity
//! constraint `C ẏ^b = 0`. A dependent value that the spec or scenario also gives must agree
//! with that consistent value within [`START_TOLERANCE`]; otherwise the start is rejected
//! with an error that names the coordinate, both values and the difference, never moved
//! silently. [`check_open_start`] is the same check for a complete open-loop state, which the
//! multiplier formulation starts from ([`crate::MultiplierSystem::consistent_initial_state`]).

use crate::closed_loop::{Partitioning, max_abs};
use crate::error::RuntimeError;
use crate::model::Multibody;

/// How far a given dependent coordinate (m or rad) or velocity (m/s or rad/s), or a closing
/// residual `c` / `C ẏ^b` of a complete start, may be off the consistent value. Loose enough
/// for starts written with eight or nine significant digits (the Andrews mechanism's start
/// in the Hairer test set has ten), tight enough that a start a tenth of a millimetre off is
/// refused.
pub const START_TOLERANCE: f64 = 1e-8;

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
/// Errors: a given dependent value off the consistent one by more than `tolerance`.
pub fn consistent_start<M: Multibody + ?Sized>(
    model: &M,
    reference: &[f64],
    coordinates: &[Option<f64>],
    velocities: &[Option<f64>],
    tolerance: f64,
) -> Result<ConsistentStart, RuntimeError> {
    let n = model.dimensions().open_coordinates;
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
    closure.close_positions(model, 0.0, &minimal)?;
    closure.close_velocities(&minimal_velocities)?;
    let open = closure.open_coordinates().to_vec();
    let open_velocities = closure.open_velocities().to_vec();
    for &d in closure.dependent_indices() {
        for (what, unit, given, consistent) in [
            ("coordinate", "m or rad", coordinates[d], open[d]),
            (
                "velocity of",
                "m/s or rad/s",
                velocities[d],
                open_velocities[d],
            ),
        ] {
            let Some(given) = given else { continue };
            let off = (given - consistent).abs();
            if !(off <= tolerance) {
                return Err(RuntimeError::InvalidArgument {
                    message: format!(
                        "the start violates the loop closure: dependent {what} `{}` is given as \
                         {given}, but the closure from the minimal coordinates gives \
                         {consistent} ({unit}; off by {off:e}, tolerance {tolerance:e}); give \
                         only the minimal coordinates (the dependent ones follow), or values \
                         on the closure",
                        model.coordinate_name(d)
                    ),
                });
            }
        }
    }
    Ok(ConsistentStart {
        minimal,
        minimal_velocities,
        open,
        open_velocities,
    })
}

/// Check a complete open-loop start `(y^b, ẏ^b)` at `t = 0` (where a scenario starts):
/// `max |c(y^b, 0)|` and `max |C ẏ^b + c_t|` within `tolerance`, else an error naming the
/// worst closing condition.
pub fn check_open_start<M: Multibody + ?Sized>(
    model: &M,
    yb: &[f64],
    ydb: &[f64],
    tolerance: f64,
) -> Result<(), RuntimeError> {
    let dims = model.dimensions();
    let (n, m) = (dims.open_coordinates, dims.constraints);
    crate::model::check_len("yb", yb, n)?;
    crate::model::check_len("ydb", ydb, n)?;
    let mut c = vec![0.0; m];
    model.closing_conditions_at(yb, 0.0, &mut c)?;
    let mut cj = nalgebra::DMatrix::zeros(m, n);
    model.closing_jacobian_at(yb, 0.0, &mut cj)?;
    let mut c_t = nalgebra::DVector::zeros(m);
    model.closing_rate(yb, 0.0, c_t.as_mut_slice())?;
    let rate = &cj * nalgebra::DVector::from_column_slice(ydb) + c_t;
    for (what, values) in [("position", c.as_slice()), ("velocity", rate.as_slice())] {
        if values.is_empty() {
            continue;
        }
        let (i, worst) = max_abs(values);
        if !(worst <= tolerance) {
            let name = match (model.constraint_name(i), model.constraint_component(i)) {
                ("", _) => format!("closing condition {i}"),
                (name, component) => format!("closure `{name}` ({component})"),
            };
            return Err(RuntimeError::InvalidArgument {
                message: format!(
                    "the start violates the loop closure in {what}: {name} is {:e} (tolerance \
                     {tolerance:e}); the multiplier formulation would project it onto another \
                     configuration, so it is refused: start from values on the closure (e.g. \
                     from the minimal coordinates, `consistent_start`)",
                    values[i]
                ),
            });
        }
    }
    Ok(())
}
