//! The generic solver: any checked [`Model`] evaluated numerically at run time, without code
//! generation. It is the baseline the generated code is benchmarked against, and the
//! independent oracle it is tested against: it shares no derivation code with `mbs-codegen`
//! (only the `mbs-spec` types), so agreement between the two means something.
//!
//! # How it works
//! [`GenericModel::new`] compiles the model once into an evaluation plan (`plan.rs`): every
//! expression is lowered into flat tapes (`tape.rs`), with everything that depends only on
//! parameters folded into constants (re-folded on [`Multibody::set_parameter`], derived
//! parameters following their literals unless set explicitly). Each call then
//! 1. evaluates the kinematic tape with second-order forward jets along `ẏ` (`jet.rs`): values,
//!    gradients over `y^b`, and `ẏᵀ ∂²(·) ẏ`;
//! 2. runs the frame-tree recursion (`kinematics.rs`): positions, rotation matrices, Jacobian
//!    columns `J_T`, `J_R` and velocity-product terms `J̇ ẏ` of every frame and point;
//! 3. assembles `M^b`, `k^b`, `q^b`, `c`, `C`, `γ`, outputs and the potential energy
//!    (`assemble.rs`).
//!
//! # Fairness
//! It is a baseline, not a strawman: nothing is parsed, looked up by name or allocated per
//! call. All buffers live in a workspace allocated in [`GenericModel::new`] (behind a mutex, so
//! the model is `Sync`; the lock is uncontended in single-threaded use). The
//! `generic_allocations` test proves that [`Multibody::evaluate`] allocates nothing. What it
//! does pay for is generality: dense `f^b`-long gradients on every tape slot and dense Jacobian
//! columns on every frame, where generated code exploits the model's sparsity symbolically.
//!
//! # Residual Jacobians
//! [`Multibody::residual_jacobians`] is exact (no finite differences): it reruns the same
//! evaluation with forward-mode dual numbers (`real.rs`), one pass per column of
//! `∂r/∂y^b`, `∂r/∂ẏ^b` and `∂r/∂u` (2 f^b + inputs passes), in a second preallocated
//! workspace.

mod assemble;
mod jet;
mod kinematics;
mod plan;
mod real;
mod spatial;
mod tape;

use std::sync::{Mutex, MutexGuard, PoisonError};

use mbs_spec::{Dimension, Model, ParameterDefinition, ParameterId, SignConstraint, Symbol};
use nalgebra::DMatrix;

use crate::model::{
    Dimensions, Evaluation, ModelError, ModelNames, Multibody, ResidualJacobians, check_len,
    check_matrix,
};
use assemble::Workspace;
use plan::Plan;
use real::Dual;

/// Why a [`Model`] cannot be compiled into a [`GenericModel`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum GenericError {
    /// An expression mentions a symbol its field does not allow (or an id out of range).
    #[error("`{element}`: {symbol} is not allowed (or does not exist) here")]
    UnexpectedSymbol {
        /// The spec element.
        element: String,
        /// The offending symbol.
        symbol: String,
    },
    /// A function call with the wrong number of arguments.
    #[error("`{element}`: `{function}` called with the wrong number of arguments")]
    Arity {
        /// The spec element.
        element: String,
        /// The function.
        function: &'static str,
    },
    /// A reference to a frame, point or coordinate that does not exist.
    #[error("`{element}` refers to {what} #{index}, which does not exist")]
    Reference {
        /// The spec element.
        element: String,
        /// What kind of object.
        what: &'static str,
        /// The index.
        index: usize,
    },
    /// The frame tree is not rooted at the world with parents first.
    #[error("frame `{frame}`: {reason}")]
    FrameTree {
        /// The frame.
        frame: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// A rotation about x or z in a planar model.
    #[error("`{element}`: a planar model rotates about y only")]
    PlanarRotation {
        /// The spec element.
        element: String,
    },
}

impl GenericError {
    fn frame(frame: &str, reason: &'static str) -> Self {
        GenericError::FrameTree {
            frame: frame.to_string(),
            reason,
        }
    }
}

/// A multibody model evaluated numerically from its compiled plan (see the module docs).
#[derive(Debug)]
pub struct GenericModel {
    name: String,
    plan: Plan,
    dims: Dimensions,
    minimal: Vec<bool>,
    reference: Vec<f64>,
    coordinate_names: Vec<String>,
    /// Per open-loop coordinate, `"m"` or `"rad"` (its kind in the spec).
    coordinate_units: Vec<&'static str>,
    input_names: Vec<String>,
    output_names: Vec<String>,
    parameter_names: Vec<String>,
    /// Per closing condition: its closure's name and the component it constrains.
    constraint_names: Vec<(String, &'static str)>,
    /// Whether each parameter was set explicitly (always true for literal ones; a derived one
    /// that was set no longer follows its definition).
    overridden: Vec<bool>,
    /// Parameter values as set, by parameter index (meaningful where `overridden`).
    literals: Vec<f64>,
    /// The parameter tape's values: the folded constants.
    folded: Vec<f64>,
    /// The quantities whose sign physics fixes (masses, inertias, stiffness, damping), checked
    /// on every `set_parameter`.
    sign_constraints: Vec<SignConstraint>,
    /// Whether a closure is on a frame a prescribed coordinate moves (`c(y^b, t)`).
    closures_move: bool,
    /// Whether a motion given by inputs moves a closure (`c(y^b, u, t)`).
    closures_by_inputs: bool,
    /// Whether an output measures a point a prescribed coordinate moves.
    outputs_move: bool,
    workspace: Mutex<Workspace<f64>>,
    dual_workspace: Mutex<Workspace<Dual>>,
}

/// A copy with the same plan, parameter values and names, and buffers of its own: far cheaper
/// than [`GenericModel::new`], which compiles the plan again (a parameter sweep clones one
/// model per point).
impl Clone for GenericModel {
    fn clone(&self) -> GenericModel {
        let d = self.dims;
        let (n, m, inputs) = (d.open_coordinates, d.constraints, d.inputs);
        GenericModel {
            name: self.name.clone(),
            plan: self.plan.clone(),
            dims: self.dims,
            minimal: self.minimal.clone(),
            reference: self.reference.clone(),
            coordinate_names: self.coordinate_names.clone(),
            coordinate_units: self.coordinate_units.clone(),
            input_names: self.input_names.clone(),
            output_names: self.output_names.clone(),
            parameter_names: self.parameter_names.clone(),
            constraint_names: self.constraint_names.clone(),
            overridden: self.overridden.clone(),
            literals: self.literals.clone(),
            folded: self.folded.clone(),
            sign_constraints: self.sign_constraints.clone(),
            closures_move: self.closures_move,
            closures_by_inputs: self.closures_by_inputs,
            outputs_move: self.outputs_move,
            // Fresh buffers: they hold nothing between calls (every call overwrites what it
            // reads), and copies made on several threads at once then never wait for the lock.
            workspace: Mutex::new(Workspace::new(&self.plan, n, m, inputs)),
            dual_workspace: Mutex::new(Workspace::new(&self.plan, n, m, inputs)),
        }
    }
}

/// The error of a function without `t` on a model whose result depends on time.
fn time_dependent(function: &'static str, instead: &'static str) -> ModelError {
    let reason = match instead {
        "closing_conditions_at" => {
            "the closures move with a prescribed coordinate (they depend on t): call \
             closing_conditions_at"
        }
        "closing_jacobian_at" => {
            "the closures move with a prescribed coordinate (they depend on t): call \
             closing_jacobian_at"
        }
        _ => {
            "an output's point moves with a prescribed coordinate (it depends on t and u): \
             call outputs_at"
        }
    };
    ModelError::NotGenerated { function, reason }
}

/// The error of a time-only closure function on a model whose closures read the inputs.
fn input_dependent(function: &'static str, instead: &'static str) -> ModelError {
    let reason = match instead {
        "closing_conditions_with_inputs" => {
            "the closures move with a prescribed coordinate given by inputs (they depend on u \
             and t): call closing_conditions_with_inputs"
        }
        "closing_jacobian_with_inputs" => {
            "the closures move with a prescribed coordinate given by inputs (they depend on u \
             and t): call closing_jacobian_with_inputs"
        }
        _ => {
            "the closures move with a prescribed coordinate given by inputs (they depend on u \
             and t): call closing_rate_with_inputs"
        }
    };
    ModelError::NotGenerated { function, reason }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic while holding the lock cannot leave the buffers inconsistent in a way that
    // matters: every call overwrites what it reads.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

impl GenericModel {
    /// Compile `model` into an evaluation plan and allocate its buffers.
    pub fn new(model: &Model) -> Result<GenericModel, GenericError> {
        let plan = Plan::compile(model)?;
        let dims = Dimensions {
            open_coordinates: model.open_dofs(),
            minimal_coordinates: model.minimal_dofs(),
            constraints: model.constraint_count(),
            inputs: model.inputs.len(),
            outputs: model.output_components(),
        };
        let suffixes: &[&str] = match model.dimension {
            Dimension::Planar => &["x", "z"],
            Dimension::Spatial => &["x", "y", "z"],
        };
        let output_names = model
            .outputs
            .iter()
            .flat_map(|o| suffixes.iter().map(move |s| format!("{}_{s}", o.name)))
            .collect();
        let literals = model
            .parameters
            .iter()
            .map(|p| match p.definition {
                ParameterDefinition::Literal(v) => v,
                ParameterDefinition::Derived(_) => p.value,
            })
            .collect();
        let (n, m, inputs) = (dims.open_coordinates, dims.constraints, dims.inputs);
        let workspace = Mutex::new(Workspace::new(&plan, n, m, inputs));
        let dual_workspace = Mutex::new(Workspace::new(&plan, n, m, inputs));
        let mut generic = GenericModel {
            name: model.name.clone(),
            folded: vec![0.0; plan.tapes.parameters.len()],
            plan,
            dims,
            minimal: model.coordinates.iter().map(|c| c.minimal).collect(),
            reference: model.coordinates.iter().map(|c| c.reference).collect(),
            coordinate_names: model.coordinates.iter().map(|c| c.name.clone()).collect(),
            coordinate_units: model
                .coordinates
                .iter()
                .map(|c| match c.kind {
                    mbs_spec::CoordinateKind::Translational => "m",
                    mbs_spec::CoordinateKind::Rotational => "rad",
                })
                .collect(),
            input_names: model.inputs.iter().map(|i| i.name.clone()).collect(),
            output_names,
            parameter_names: model.parameters.iter().map(|p| p.name.clone()).collect(),
            constraint_names: model
                .constraint_names()
                .into_iter()
                .map(|(name, component)| (name.to_owned(), component))
                .collect(),
            overridden: model
                .parameters
                .iter()
                .map(|p| matches!(p.definition, ParameterDefinition::Literal(_)))
                .collect(),
            literals,
            sign_constraints: model.sign_constraints(),
            closures_move: model.closures_depend_on_time(),
            closures_by_inputs: model.closures_depend_on_inputs(),
            outputs_move: model.outputs_depend_on_time(),
            workspace,
            dual_workspace,
        };
        generic.refold();
        Ok(generic)
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Recompute the folded constants from the literal parameters.
    fn refold(&mut self) {
        self.plan.tapes.parameters.fold_parameters(
            &self.literals,
            &self.overridden,
            &mut self.folded,
        );
    }

    /// The folded value of parameter `i`.
    fn parameter_value(&self, i: usize) -> f64 {
        self.folded[self.plan.tapes.parameter_slots[i]]
    }

    /// Check the parameters after `changed` was set: every value finite, every sign-constrained
    /// quantity right (the same rules, and messages, as the generated `validate`).
    fn validate(&self, changed: &str) -> Result<(), String> {
        for (i, name) in self.parameter_names.iter().enumerate() {
            let value = self.parameter_value(i);
            if !value.is_finite() {
                return Err(if name == changed {
                    "the value is not finite".to_owned()
                } else {
                    format!("{name}, derived from {changed}, became {value}")
                });
            }
        }
        for constraint in &self.sign_constraints {
            let value = constraint.expr.eval(&|s| match s {
                Symbol::Parameter(ParameterId(i)) => self.parameter_value(i),
                _ => f64::NAN,
            });
            if constraint.is_violated_by(value) {
                let unit = if constraint.unit.is_empty() {
                    String::new()
                } else {
                    format!(" {}", constraint.unit)
                };
                return Err(format!(
                    "{} {}, found {value}{unit}",
                    constraint.quantity,
                    constraint.rule(),
                ));
            }
        }
        Ok(())
    }

    /// The outputs with the prescribed motions at `t` and `u` (`None`: zero).
    fn outputs_impl(
        &self,
        y: &[f64],
        yd: &[f64],
        ydd: &[f64],
        u: Option<&[f64]>,
        t: f64,
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        self.check_state(y, yd)?;
        check_len("ydd", ydd, self.dims.open_coordinates)?;
        check_len("out", out, self.dims.outputs)?;
        let ws = self.kinematics_at(y, Some(yd), t, u);
        ws.outputs(&self.plan, ydd, out);
        Ok(())
    }

    fn check_state(&self, y: &[f64], yd: &[f64]) -> Result<(), ModelError> {
        check_len("y", y, self.dims.open_coordinates)?;
        check_len("yd", yd, self.dims.open_coordinates)
    }

    /// The closing conditions into `c` (unless empty), `C` into `cj` or `c_t` into `c_t` at
    /// `(y^b, u, t)`; `u = None` evaluates the motions at `u = 0` (closures that do not read
    /// the inputs).
    fn closures_impl(
        &self,
        y: &[f64],
        u: Option<&[f64]>,
        t: f64,
        c: &mut [f64],
        cj: Option<&mut DMatrix<f64>>,
        c_t: Option<&mut [f64]>,
    ) -> Result<(), ModelError> {
        let (n, m) = (self.dims.open_coordinates, self.dims.constraints);
        check_len("y", y, n)?;
        if let Some(c_t) = c_t {
            check_len("c_t", c_t, m)?;
            if !self.closures_move {
                c_t.fill(0.0);
                return Ok(());
            }
            // At ẏ^b = 0 the velocities are those of the prescribed motions alone.
            let ws = self.kinematics_at(y, None, t, u);
            ws.constraint_rates(&self.plan, &self.folded, c_t);
            return Ok(());
        }
        match &cj {
            Some(cj) => check_matrix("cj", cj, m, n)?,
            None => check_len("c", c, m)?,
        }
        let mut ws = self.kinematics_at(y, None, t, u);
        ws.constraints(&self.plan, &self.folded);
        match cj {
            Some(cj) => cj.as_mut_slice().copy_from_slice(&ws.cj),
            None => c.copy_from_slice(&ws.c),
        }
        Ok(())
    }

    /// Lock the `f64` workspace, load `(y, ẏ)` and compute the kinematics with the prescribed
    /// motions at time `t` and inputs `u` (`None`: zero; the potential energy takes them at
    /// `t = 0`, `u = 0` and documents it).
    fn kinematics_at(
        &self,
        y: &[f64],
        yd: Option<&[f64]>,
        t: f64,
        u: Option<&[f64]>,
    ) -> MutexGuard<'_, Workspace<f64>> {
        let mut ws = lock(&self.workspace);
        ws.t = t;
        match u {
            Some(u) => ws.u.copy_from_slice(u),
            None => ws.u.fill(0.0),
        }
        ws.y.copy_from_slice(y);
        match yd {
            Some(yd) => ws.yd.copy_from_slice(yd),
            None => ws.yd.fill(0.0),
        }
        ws.kinematics(&self.plan, &self.folded);
        ws
    }
}

impl ModelNames for GenericModel {
    fn coordinate_name(&self, i: usize) -> &str {
        self.coordinate_names.get(i).map_or("", String::as_str)
    }

    fn input_name(&self, i: usize) -> &str {
        self.input_names.get(i).map_or("", String::as_str)
    }

    fn output_name(&self, i: usize) -> &str {
        self.output_names.get(i).map_or("", String::as_str)
    }

    fn parameter_count(&self) -> usize {
        self.parameter_names.len()
    }

    fn parameter_name(&self, i: usize) -> &str {
        self.parameter_names.get(i).map_or("", String::as_str)
    }

    fn constraint_name(&self, i: usize) -> &str {
        self.constraint_names.get(i).map_or("", |(name, _)| name)
    }

    fn constraint_component(&self, i: usize) -> &str {
        self.constraint_names.get(i).map_or("", |&(_, c)| c)
    }

    fn coordinate_unit(&self, i: usize) -> &str {
        self.coordinate_units.get(i).copied().unwrap_or("")
    }
}

impl Multibody for GenericModel {
    fn dimensions(&self) -> Dimensions {
        self.dims
    }

    fn is_minimal(&self, i: usize) -> bool {
        self.minimal.get(i).copied().unwrap_or(false)
    }

    fn reference_coordinates(&self, y: &mut [f64]) -> Result<(), ModelError> {
        check_len("y", y, self.dims.open_coordinates)?;
        y.copy_from_slice(&self.reference);
        Ok(())
    }

    fn parameter(&self, name: &str) -> Option<f64> {
        let i = self.parameter_names.iter().position(|p| p == name)?;
        Some(self.parameter_value(i))
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        let Some(i) = self.parameter_names.iter().position(|p| p == name) else {
            return Err(ModelError::UnknownParameter {
                name: name.to_string(),
            });
        };
        // Setting a derived parameter overrides its definition from then on.
        let before = (self.literals[i], self.overridden[i]);
        self.overridden[i] = true;
        self.literals[i] = value;
        self.refold();
        if let Err(reason) = self.validate(name) {
            (self.literals[i], self.overridden[i]) = before;
            self.refold();
            return Err(ModelError::InvalidParameter {
                name: name.to_string(),
                value,
                reason,
            });
        }
        Ok(())
    }

    fn evaluate(
        &self,
        y: &[f64],
        yd: &[f64],
        u: &[f64],
        t: f64,
        out: &mut Evaluation,
    ) -> Result<(), ModelError> {
        self.check_state(y, yd)?;
        check_len("u", u, self.dims.inputs)?;
        let (n, m) = (self.dims.open_coordinates, self.dims.constraints);
        check_matrix("out.mass_matrix", &out.mass_matrix, n, n)?;
        check_len("out.k", out.k.as_slice(), n)?;
        check_len("out.q", out.q.as_slice(), n)?;
        check_len("out.c", out.c.as_slice(), m)?;
        check_matrix("out.closing_jacobian", &out.closing_jacobian, m, n)?;
        check_len("out.gamma", out.gamma.as_slice(), m)?;
        let mut ws = lock(&self.workspace);
        ws.y.copy_from_slice(y);
        ws.yd.copy_from_slice(yd);
        ws.u.copy_from_slice(u);
        ws.t = t;
        ws.kinematics(&self.plan, &self.folded);
        ws.dynamics(&self.plan, &self.folded, t);
        ws.constraints(&self.plan, &self.folded);
        out.mass_matrix.as_mut_slice().copy_from_slice(&ws.mass);
        out.k.as_mut_slice().copy_from_slice(&ws.k);
        out.q.as_mut_slice().copy_from_slice(&ws.q);
        out.c.as_mut_slice().copy_from_slice(&ws.c);
        out.closing_jacobian.as_mut_slice().copy_from_slice(&ws.cj);
        out.gamma.as_mut_slice().copy_from_slice(&ws.gamma);
        Ok(())
    }

    fn closing_conditions(&self, y: &[f64], c: &mut [f64]) -> Result<(), ModelError> {
        if self.closures_by_inputs {
            return Err(input_dependent(
                "closing_conditions",
                "closing_conditions_with_inputs",
            ));
        }
        if self.closures_move {
            return Err(time_dependent(
                "closing_conditions",
                "closing_conditions_at",
            ));
        }
        self.closing_conditions_at(y, 0.0, c)
    }

    fn closing_jacobian(&self, y: &[f64], cj: &mut DMatrix<f64>) -> Result<(), ModelError> {
        if self.closures_by_inputs {
            return Err(input_dependent(
                "closing_jacobian",
                "closing_jacobian_with_inputs",
            ));
        }
        if self.closures_move {
            return Err(time_dependent("closing_jacobian", "closing_jacobian_at"));
        }
        self.closing_jacobian_at(y, 0.0, cj)
    }

    fn outputs(
        &self,
        y: &[f64],
        yd: &[f64],
        ydd: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        if self.outputs_move {
            return Err(time_dependent("outputs", "outputs_at"));
        }
        self.outputs_impl(y, yd, ydd, None, 0.0, out)
    }

    fn closures_depend_on_time(&self) -> bool {
        self.closures_move
    }

    /// The largest distance of a point or a frame origin from the world origin at the
    /// reference configuration, with the current parameters (prescribed motions at `t = 0`).
    fn characteristic_length(&self) -> f64 {
        let ws = self.kinematics_at(&self.reference, None, 0.0, None);
        let norm = |r: &[f64; 3]| (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        (ws.kin.position.iter())
            .chain(ws.kin.points.iter().map(|p| &p.position))
            .map(norm)
            .fold(0.0, f64::max)
    }

    fn outputs_depend_on_time(&self) -> bool {
        self.outputs_move
    }

    fn closing_conditions_at(&self, y: &[f64], t: f64, c: &mut [f64]) -> Result<(), ModelError> {
        if self.closures_by_inputs {
            return Err(input_dependent(
                "closing_conditions_at",
                "closing_conditions_with_inputs",
            ));
        }
        self.closures_impl(y, None, t, c, None, None)
    }

    fn closing_jacobian_at(
        &self,
        y: &[f64],
        t: f64,
        cj: &mut DMatrix<f64>,
    ) -> Result<(), ModelError> {
        if self.closures_by_inputs {
            return Err(input_dependent(
                "closing_jacobian_at",
                "closing_jacobian_with_inputs",
            ));
        }
        self.closures_impl(y, None, t, &mut [], Some(cj), None)
    }

    fn closing_rate(&self, y: &[f64], t: f64, c_t: &mut [f64]) -> Result<(), ModelError> {
        if self.closures_by_inputs {
            return Err(input_dependent("closing_rate", "closing_rate_with_inputs"));
        }
        self.closures_impl(y, None, t, &mut [], None, Some(c_t))
    }

    fn closures_depend_on_inputs(&self) -> bool {
        self.closures_by_inputs
    }

    fn closing_conditions_with_inputs(
        &self,
        y: &[f64],
        u: &[f64],
        t: f64,
        c: &mut [f64],
    ) -> Result<(), ModelError> {
        check_len("u", u, self.dims.inputs)?;
        self.closures_impl(y, Some(u), t, c, None, None)
    }

    fn closing_jacobian_with_inputs(
        &self,
        y: &[f64],
        u: &[f64],
        t: f64,
        cj: &mut DMatrix<f64>,
    ) -> Result<(), ModelError> {
        check_len("u", u, self.dims.inputs)?;
        self.closures_impl(y, Some(u), t, &mut [], Some(cj), None)
    }

    fn closing_rate_with_inputs(
        &self,
        y: &[f64],
        u: &[f64],
        t: f64,
        c_t: &mut [f64],
    ) -> Result<(), ModelError> {
        check_len("u", u, self.dims.inputs)?;
        self.closures_impl(y, Some(u), t, &mut [], None, Some(c_t))
    }

    fn outputs_at(
        &self,
        y: &[f64],
        yd: &[f64],
        ydd: &[f64],
        u: &[f64],
        t: f64,
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        check_len("u", u, self.dims.inputs)?;
        self.outputs_impl(y, yd, ydd, Some(u), t, out)
    }

    fn potential_energy(&self, y: &[f64]) -> Result<f64, ModelError> {
        check_len("y", y, self.dims.open_coordinates)?;
        let mut ws = self.kinematics_at(y, None, 0.0, None);
        Ok(ws.potential_energy(&self.plan, &self.folded))
    }

    fn residual_jacobians(
        &self,
        y: &[f64],
        yd: &[f64],
        ydd: &[f64],
        u: &[f64],
        t: f64,
        out: &mut ResidualJacobians,
    ) -> Result<(), ModelError> {
        self.check_state(y, yd)?;
        check_len("ydd", ydd, self.dims.open_coordinates)?;
        check_len("u", u, self.dims.inputs)?;
        let (n, inputs) = (self.dims.open_coordinates, self.dims.inputs);
        check_matrix("out.d_coordinates", &out.d_coordinates, n, n)?;
        check_matrix("out.d_velocities", &out.d_velocities, n, n)?;
        check_matrix("out.d_inputs", &out.d_inputs, n, inputs)?;
        let mut ws = lock(&self.dual_workspace);
        let constant = |x: &f64| Dual::new(*x, 0.0);
        ws.t = constant(&t);
        // Direction `d`: 0..n seeds y_d, n..2n seeds ẏ_(d−n), 2n.. seeds u_(d−2n).
        for d in 0..(2 * n + inputs) {
            for (i, (w, x)) in ws.y.iter_mut().zip(y).enumerate() {
                *w = Dual::new(*x, if i == d { 1.0 } else { 0.0 });
            }
            for (i, (w, x)) in ws.yd.iter_mut().zip(yd).enumerate() {
                *w = Dual::new(*x, if i + n == d { 1.0 } else { 0.0 });
            }
            for (i, (w, x)) in ws.u.iter_mut().zip(u).enumerate() {
                *w = Dual::new(*x, if i + 2 * n == d { 1.0 } else { 0.0 });
            }
            ws.kinematics(&self.plan, &self.folded);
            ws.dynamics(&self.plan, &self.folded, constant(&t));
            let column = match d {
                d if d < n => out.d_coordinates.column_mut(d),
                d if d < 2 * n => out.d_velocities.column_mut(d - n),
                d => out.d_inputs.column_mut(d - 2 * n),
            };
            for (i, r) in column.into_iter().enumerate() {
                let mut tangent = ws.k[i].e - ws.q[i].e;
                for (j, &a) in ydd.iter().enumerate() {
                    tangent += ws.mass[j * n + i].e * a;
                }
                *r = tangent;
            }
        }
        Ok(())
    }
}
