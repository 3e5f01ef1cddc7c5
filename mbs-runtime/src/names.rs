//! Looking a model's coordinates, inputs and outputs up by name, the reference minimal
//! coordinates, the units of every column a run records (from the spec), and the spec names
//! runtime errors use ([`ErrorNames`]: "closure `joint_1` (x)", "generalized force of `l_1`",
//! "coordinate `theta`", never "row 2" or "`k[6]`").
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

use crate::error::{DegeneratePartition, RuntimeError};
use crate::model::{ModelNames, Multibody};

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

/// The spec names of a model's coordinates, closing conditions and inputs, taken once (when a
/// loop closure or a system is built) so that an error found deep in a solve can name what
/// it is about: [`ErrorNames::name`] fills the `at` of an error that only knows an index.
///
/// ```
/// # fn demo(model: &dyn mbs_runtime::Multibody) {
/// use mbs_runtime::names::ErrorNames;
/// let names = ErrorNames::of(model);
/// let _ = names.constraint(0); // "closure `joint_1` (x)"
/// let _ = names.generalized_force(2); // "generalized force of `l_1`"
/// # }
/// ```
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ErrorNames {
    coordinates: Vec<String>,
    /// Indices into `y^b` of the minimal coordinates.
    minimal: Vec<usize>,
    /// Per closing condition: closure name and component.
    constraints: Vec<(String, String)>,
    inputs: Vec<String>,
}

/// `` `name` `` with a fallback of `what i` for an empty name.
fn quoted(name: Option<&String>, what: &str, i: usize) -> String {
    match name {
        Some(n) if !n.is_empty() => format!("`{n}`"),
        _ => format!("{what} {i}"),
    }
}

impl ErrorNames {
    /// The names of `model` (its [`ModelNames`]).
    pub fn of<M: Multibody + ?Sized>(model: &M) -> Self {
        let dims = model.dimensions();
        ErrorNames {
            coordinates: (0..dims.open_coordinates)
                .map(|i| model.coordinate_name(i).to_owned())
                .collect(),
            minimal: (0..dims.open_coordinates)
                .filter(|&i| model.is_minimal(i))
                .collect(),
            constraints: (0..dims.constraints)
                .map(|i| {
                    (
                        ModelNames::constraint_name(model, i).to_owned(),
                        model.constraint_component(i).to_owned(),
                    )
                })
                .collect(),
            inputs: (0..dims.inputs)
                .map(|i| model.input_name(i).to_owned())
                .collect(),
        }
    }

    /// These names for a closure whose minimal coordinates are `minimal` (indices into
    /// `y^b`, ascending) instead of the model's flags: a partition chosen at run time
    /// ([`crate::Partitioning::with_minimal`]).
    pub fn with_minimal(mut self, minimal: &[usize]) -> Self {
        self.minimal = minimal.to_vec();
        self
    }

    /// The dependent coordinates, quoted and comma-separated (`` `t1`, `t2` ``).
    pub fn dependent_coordinates(&self) -> String {
        (0..self.coordinates.len())
            .filter(|i| !self.minimal.contains(i))
            .map(|i| self.coordinate_name(i))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Open-loop coordinate `i` as `` `theta` `` (or `coordinate i` when unnamed).
    fn coordinate_name(&self, i: usize) -> String {
        quoted(self.coordinates.get(i), "coordinate", i)
    }

    /// Open-loop coordinate `i`: "coordinate `theta`".
    pub fn coordinate(&self, i: usize) -> String {
        match self.coordinates.get(i) {
            Some(n) if !n.is_empty() => format!("coordinate `{n}`"),
            _ => format!("coordinate {i}"),
        }
    }

    /// Minimal coordinate `k` (position in `y`): "coordinate `theta`".
    pub fn minimal_coordinate(&self, k: usize) -> String {
        match self.minimal.get(k) {
            Some(&i) => self.coordinate(i),
            None => format!("minimal coordinate {k}"),
        }
    }

    /// Dependent coordinate `k` (position among the dependent ones): "dependent coordinate
    /// `phi_2`".
    pub fn dependent_coordinate(&self, k: usize) -> String {
        let mut dependent = (0..self.coordinates.len()).filter(|i| !self.minimal.contains(i));
        match dependent.nth(k) {
            Some(i) => format!("dependent coordinate {}", self.coordinate_name(i)),
            None => format!("dependent coordinate {k}"),
        }
    }

    /// Entry `i` of `k^b` or `q^b` (N or N m): "generalized force of `l_1`".
    pub fn generalized_force(&self, i: usize) -> String {
        format!("generalized force of {}", self.coordinate_name(i))
    }

    /// Closing condition `i`: "closure `joint_1` (x)" (or "closing condition i" when unnamed).
    pub fn constraint(&self, i: usize) -> String {
        match self.constraints.get(i) {
            Some((name, component)) if !name.is_empty() && !component.is_empty() => {
                format!("closure `{name}` ({component})")
            }
            Some((name, _)) if !name.is_empty() => format!("closure `{name}`"),
            _ => format!("closing condition {i}"),
        }
    }

    /// Input `j`: "input `F`".
    pub fn input(&self, j: usize) -> String {
        match self.inputs.get(j) {
            Some(n) if !n.is_empty() => format!("input `{n}`"),
            _ => format!("input {j}"),
        }
    }

    /// The entry `index` of the runtime quantity `quantity` (the names the runtime's finiteness
    /// checks use; matrices column-major), by spec name; `None` for a quantity it does not
    /// know (a system's state, which [`crate::OdeSystem::state_name`] names).
    pub fn entry(&self, quantity: &str, index: usize) -> Option<String> {
        let n = self.coordinates.len();
        let (q, f) = (self.constraints.len(), self.minimal.len());
        let coordinate = |i| self.coordinate_name(i);
        let minimal = |k: usize| {
            self.minimal
                .get(k)
                .map_or_else(|| format!("minimal coordinate {k}"), |&i| coordinate(i))
        };
        Some(match quantity {
            "k" | "q" => self.generalized_force(index),
            "gamma" | "closing conditions" => self.constraint(index),
            "minimal coordinates" | "minimal velocities" | "minimal accelerations" => {
                self.minimal_coordinate(index)
            }
            "inputs" => self.input(index),
            "mass matrix" | "residual Jacobian dr/dy" | "residual Jacobian dr/dyd" if n > 0 => {
                format!(
                    "entry (row {}, column {})",
                    coordinate(index % n),
                    coordinate(index / n)
                )
            }
            "residual Jacobian dr/du" if n > 0 => format!(
                "entry ({}, {})",
                self.generalized_force(index % n),
                self.input(index / n)
            ),
            "closing Jacobian" if q > 0 => format!(
                "∂c/∂y^b of {} with respect to {}",
                self.constraint(index % q),
                coordinate(index / q)
            ),
            "velocity Jacobian J" if n > 0 && f > 0 => format!(
                "∂{}/∂{} (dependent on minimal velocity)",
                coordinate(index % n),
                minimal(index / n)
            ),
            "accelerations and multipliers" if index < n => {
                format!("acceleration of {}", coordinate(index))
            }
            "accelerations and multipliers" => {
                format!("multiplier of {}", self.constraint(index - n))
            }
            _ => return None,
        })
    }

    /// `error` with its index-only parts named: the worst closing condition of a loop closure
    /// that did not converge, the dependent coordinate of a singular `C_d` (coordinate
    /// partitioning), the entry of a non-finite quantity, the row of a reduced mass matrix. Errors that are already named, or not about an index, pass unchanged.
    pub fn name(&self, error: RuntimeError) -> RuntimeError {
        let partition = |p: Option<DegeneratePartition>| {
            p.map(|p| DegeneratePartition {
                dependent: if p.dependent.is_empty() {
                    self.dependent_coordinates()
                } else {
                    p.dependent
                },
                ..p
            })
        };
        match error {
            RuntimeError::ClosureNotConverged {
                jacobian_conditioning,
                time,
                constraint,
                at,
                residual,
                iterations,
                partition: p,
            } if at.is_empty() || p.as_ref().is_some_and(|p| p.dependent.is_empty()) => {
                RuntimeError::ClosureNotConverged {
                    jacobian_conditioning,
                    time,
                    constraint,
                    at: if at.is_empty() {
                        self.constraint(constraint)
                    } else {
                        at
                    },
                    residual,
                    iterations,
                    partition: partition(p),
                }
            }
            RuntimeError::NonFinite {
                quantity,
                index,
                at,
                time,
            } if at.is_empty() => RuntimeError::NonFinite {
                quantity,
                index,
                at: self.entry(quantity, index).unwrap_or_default(),
                time,
            },
            RuntimeError::SingularClosingJacobian {
                time,
                constraint,
                at,
                pivot,
                residual,
                partition: p,
            } if at.is_empty() || p.as_ref().is_some_and(|p| p.dependent.is_empty()) => {
                RuntimeError::SingularClosingJacobian {
                    time,
                    constraint,
                    at: if at.is_empty() {
                        self.dependent_coordinate(constraint)
                    } else {
                        at
                    },
                    pivot,
                    residual,
                    partition: partition(p),
                }
            }
            RuntimeError::MassMatrix {
                what,
                problem,
                time,
                row,
                at,
                pivot,
                scale,
            } if at.is_empty() && what == "reduced mass matrix" => RuntimeError::MassMatrix {
                what,
                problem,
                time,
                row,
                at: self.minimal_coordinate(row),
                pivot,
                scale,
            },
            other => other,
        }
    }
}
