//! Looking a model's coordinates, inputs and outputs up by name, the reference minimal
//! coordinates, and the units of every column a run records (from the spec).
//!
//! ```
//! # fn demo(model: &dyn mbs_runtime::Multibody) -> Result<(), mbs_runtime::RuntimeError> {
//! use mbs_runtime::names::{input_index, minimal_index, reference_minimal};
//! let y0 = reference_minimal(model)?; // the spec's reference configuration, minimal part
//! let z = minimal_index(model, "z")?; // position of `z` among the minimal coordinates
//! let f = input_index(model, "F")?;   // position of `F` in `u`
//! # let _ = (y0, z, f); Ok(()) }
//! ```

use mbs_spec::{CoordinateKind, Dimension, Load, Model, Quantity, Symbol};

use crate::error::RuntimeError;
use crate::model::Multibody;

fn unknown(kind: &str, name: &str, names: Vec<&str>) -> RuntimeError {
    RuntimeError::InvalidArgument {
        message: if names.is_empty() {
            format!("unknown {kind} `{name}`: the model has none")
        } else {
            format!(
                "unknown {kind} `{name}`; the {kind}s are {}",
                names.join(", ")
            )
        },
    }
}

/// Index of the open-loop coordinate `name` in `y^b`.
pub fn coordinate_index<M: Multibody + ?Sized>(
    model: &M,
    name: &str,
) -> Result<usize, RuntimeError> {
    let n = model.dimensions().open_coordinates;
    (0..n)
        .find(|&i| model.coordinate_name(i) == name)
        .ok_or_else(|| {
            unknown(
                "coordinate",
                name,
                (0..n).map(|i| model.coordinate_name(i)).collect(),
            )
        })
}

/// Names of the minimal coordinates, in the order of the minimal state `y`.
pub fn minimal_names<M: Multibody + ?Sized>(model: &M) -> Vec<&str> {
    (0..model.dimensions().open_coordinates)
        .filter(|&i| model.is_minimal(i))
        .map(|i| model.coordinate_name(i))
        .collect()
}

/// Position of the minimal coordinate `name` in the minimal state `y`.
pub fn minimal_index<M: Multibody + ?Sized>(model: &M, name: &str) -> Result<usize, RuntimeError> {
    let names = minimal_names(model);
    names
        .iter()
        .position(|n| *n == name)
        .ok_or_else(|| unknown("minimal coordinate", name, names.clone()))
}

/// Index of the input `name` in `u`.
pub fn input_index<M: Multibody + ?Sized>(model: &M, name: &str) -> Result<usize, RuntimeError> {
    let n = model.dimensions().inputs;
    (0..n)
        .find(|&i| model.input_name(i) == name)
        .ok_or_else(|| unknown("input", name, (0..n).map(|i| model.input_name(i)).collect()))
}

/// Index of the scalar output component `name` (e.g. `mass_position_z`).
pub fn output_index<M: Multibody + ?Sized>(model: &M, name: &str) -> Result<usize, RuntimeError> {
    let n = model.dimensions().outputs;
    (0..n)
        .find(|&i| model.output_name(i) == name)
        .ok_or_else(|| {
            unknown(
                "output component",
                name,
                (0..n).map(|i| model.output_name(i)).collect(),
            )
        })
}

/// The minimal coordinates of the reference configuration (m, rad).
pub fn reference_minimal<M: Multibody + ?Sized>(model: &M) -> Result<Vec<f64>, RuntimeError> {
    let n = model.dimensions().open_coordinates;
    let mut reference = vec![0.0; n];
    model.reference_coordinates(&mut reference)?;
    Ok((0..n)
        .filter(|&i| model.is_minimal(i))
        .map(|i| reference[i])
        .collect())
}

/// The SI units of a model's quantities, read from its spec: one per open-loop coordinate
/// (`m`, `rad`), per input (`N` or `N m`, from the load it drives; `-` if none or both) and per
/// scalar output component (`m`, `m/s`, `m/s^2`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Units {
    /// Per open-loop coordinate.
    pub coordinates: Vec<&'static str>,
    /// Per input.
    pub inputs: Vec<&'static str>,
    /// Per scalar output component.
    pub outputs: Vec<&'static str>,
}

impl Units {
    /// The units of `model`'s coordinates, inputs and outputs.
    pub fn of(model: &Model) -> Units {
        let coordinates = model
            .coordinates
            .iter()
            .map(|c| match c.kind {
                CoordinateKind::Translational => "m",
                CoordinateKind::Rotational => "rad",
            })
            .collect();
        let mut inputs = vec!["-"; model.inputs.len()];
        for load in &model.loads {
            let (components, unit) = match load {
                Load::Force { components, .. } => (components, "N"),
                Load::Torque { components, .. } => (components, "N m"),
            };
            for c in components {
                c.for_each_symbol(&mut |s| {
                    if let Symbol::Input(id) = s
                        && let Some(slot) = inputs.get_mut(id.0)
                    {
                        *slot = if *slot == "-" || *slot == unit {
                            unit
                        } else {
                            "-"
                        };
                    }
                });
            }
        }
        let per_output = match model.dimension {
            Dimension::Planar => 2,
            Dimension::Spatial => 3,
        };
        let outputs = model
            .outputs
            .iter()
            .flat_map(|o| {
                let unit = match o.quantity {
                    Quantity::Position => "m",
                    Quantity::Velocity => "m/s",
                    Quantity::Acceleration => "m/s^2",
                };
                std::iter::repeat_n(unit, per_output)
            })
            .collect();
        Units {
            coordinates,
            inputs,
            outputs,
        }
    }

    /// The velocity unit of a coordinate unit (`m` → `m/s`, `rad` → `rad/s`).
    pub fn velocity(coordinate_unit: &str) -> &'static str {
        if coordinate_unit == "rad" {
            "rad/s"
        } else {
            "m/s"
        }
    }
}
