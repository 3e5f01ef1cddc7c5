//! One FMU instance, in safe Rust: the FMI 3.0 state machine of model exchange and
//! co-simulation over a [`Multibody`] model (the generated one inside an FMU; any model, the
//! generic solver's included, in the tests), with the loops closed in minimal coordinates by
//! the project's coordinate partitioning.
//!
//! - **Model exchange**: the continuous states are `x = [y, ẏ, filter states]` (the minimal
//!   coordinates, their velocities, the scenario's filter states); the importer sets `t` and
//!   `x`, the instance closes the loops for the dependent coordinates (Newton, warm-started at
//!   the last solution) and returns `ẋ`.
//! - **Co-simulation**: `fmi3DoStep` advances with the project's Dormand–Prince 5(4) at the
//!   scenario's tolerances (or the importer's, scaled alike). The integrator keeps its step
//!   sequence across communication points and returns the dense-output state at each one,
//!   exactly as a scenario run samples its output grid, so a run through the FMU reproduces
//!   `mbs simulate` / `pts simulate` to the integrator's tolerance. Setting an input, a
//!   parameter or a state between steps restarts it from the current state.
//!
//! With a scenario, its signals (and filters) drive the inputs inside the FMU, and each FMU
//! input is added to its signal (zero by default): the scenario runs in any importer without
//! wiring, and a controller can still act through the inputs.
//!
//! The [`crate::ffi`] layer only converts pointers and calls these methods.

use mbs_runtime::{
    DormandPrince, DormandPrinceOptions, Excitation, LoopClosure, Multibody, OdeSystem,
    PartitionedSystem, Partitioning, RuntimeError, SignalExcitation, apply_parameters, start_state,
};
use mbs_spec::scenario::{Integrator, Scenario};

use crate::variables::{Role, Variables};

/// Which FMI interface an instance was created for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    /// `fmi3InstantiateModelExchange`.
    ModelExchange,
    /// `fmi3InstantiateCoSimulation`.
    CoSimulation,
}

/// The FMI 3.0 states an instance goes through (the subset these interfaces use).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// After instantiation or reset.
    Instantiated,
    /// Between `fmi3EnterInitializationMode` and `fmi3ExitInitializationMode`.
    Initialization,
    /// Model exchange: event mode.
    Event,
    /// Model exchange: continuous-time mode.
    ContinuousTime,
    /// Co-simulation: step mode.
    Step,
    /// After `fmi3Terminate`, or after an error.
    Terminated,
}

/// What an instance is built from: the spec's text, the scenario's text (optional) and the
/// model.
#[derive(Debug)]
pub struct Definition {
    /// The spec (TOML text).
    pub spec: &'static str,
    /// The spec's file name, for diagnostics.
    pub spec_file: &'static str,
    /// A scenario file (TOML text, one `[[scenarios]]` entry) whose start, signals,
    /// tolerances and parameter overrides the FMU takes; `None`: from the reference
    /// configuration, inputs only from the FMU's input variables.
    pub scenario: Option<&'static str>,
    /// Which scenario of that file (needed when it has several).
    pub scenario_name: Option<&'static str>,
    /// The `instantiationToken` of the FMU's `modelDescription.xml`.
    pub token: &'static str,
    /// The generated model with the spec's parameter values.
    pub model: fn() -> Box<dyn Multibody>,
}

/// The scenario called `name` (or the only one) of the scenario file text `scenario`, or
/// without one the default: reference start, no signals, rtol 1e-8, atol 1e-10
/// (`mbs_spec::scenario::Scenario::new`).
pub fn scenario_of(
    spec: &mbs_spec::Model,
    scenario: Option<&str>,
    name: Option<&str>,
) -> Result<Scenario, String> {
    let Some(text) = scenario else {
        return Ok(Scenario::new("fmu", 1.0));
    };
    let mut scenarios = mbs_spec::scenario::parse_scenarios(
        text,
        "scenario.toml",
        std::path::Path::new("."),
        spec,
        true,
    )
    .map_err(|d| d.to_string())?;
    let names = || {
        scenarios
            .iter()
            .map(|s| format!("`{}`", s.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let scenario = match name {
        Some(name) => match scenarios.iter().position(|s| s.name == name) {
            Some(i) => scenarios.remove(i),
            None => return Err(format!("no scenario `{name}`; the file has {}", names())),
        },
        None if scenarios.len() == 1 => scenarios.remove(0),
        None => {
            return Err(format!(
                "the file has {} scenarios ({}); choose one by name",
                scenarios.len(),
                names()
            ));
        }
    };
    if matches!(
        scenario.integrator,
        Integrator::Dop853 | Integrator::Radau5 | Integrator::Rk4 | Integrator::Sdirk3
    ) {
        return Err(format!(
            "scenario `{}`: the FMU's co-simulation integrates with Dormand–Prince (integrator \
             \"dopri5\" or \"auto\"), not the scenario's integrator",
            scenario.name
        ));
    }
    if scenario.formulation != mbs_spec::scenario::Formulation::Partitioned {
        return Err(format!(
            "scenario `{}`: the FMU works in minimal coordinates (formulation \"partitioned\")",
            scenario.name
        ));
    }
    Ok(scenario)
}

/// The scenario's start state `x0 = [y, ẏ, filter states (zero)]` on `model` (parameters
/// as set) and the excitation of its signals.
pub fn start_of(
    model: &dyn Multibody,
    scenario: &Scenario,
) -> Result<(Vec<f64>, SignalExcitation), RuntimeError> {
    let excitation = SignalExcitation::new(model, &scenario.inputs)?;
    let (y, yd) = start_state(model, scenario, &excitation)?;
    let mut x = y;
    x.extend_from_slice(&yd);
    x.extend(std::iter::repeat_n(0.0, excitation.extra_states()));
    Ok((x, excitation))
}

/// The inputs the model sees: the scenario's signals plus the FMU's input variables.
#[derive(Debug)]
struct Drive<'a> {
    signals: &'a SignalExcitation,
    external: &'a [f64],
}

impl Excitation for Drive<'_> {
    fn extra_states(&self) -> usize {
        self.signals.extra_states()
    }

    fn inputs(&self, t: f64, y: &[f64], yd: &[f64], extra: &[f64], u: &mut [f64]) {
        self.signals.inputs(t, y, yd, extra, u);
        for (u, e) in u.iter_mut().zip(self.external) {
            *u += e;
        }
    }

    fn extra_derivatives(
        &self,
        t: f64,
        y: &[f64],
        yd: &[f64],
        extra: &[f64],
        u: &[f64],
        dx: &mut [f64],
    ) {
        self.signals.extra_derivatives(t, y, yd, extra, u, dx);
    }
}

/// The instance's own [`Partitioning`], lent to one short-lived [`PartitionedSystem`] per
/// call: the partitioning (and its warm start, the last dependent coordinates) persists while
/// the system, which borrows the model, does not outlive the call.
#[derive(Debug)]
struct Lent<'a>(&'a mut Partitioning);

impl<M: Multibody + ?Sized> LoopClosure<M> for Lent<'_> {
    fn minimal_coordinates(&self) -> usize {
        <Partitioning as LoopClosure<M>>::minimal_coordinates(self.0)
    }
    fn close_positions(
        &mut self,
        model: &M,
        t: f64,
        u: &[f64],
        y: &[f64],
    ) -> Result<(), RuntimeError> {
        self.0.close_positions_with_inputs(model, t, u, y)
    }
    fn close_velocities(&mut self, yd: &[f64]) -> Result<(), RuntimeError> {
        <Partitioning as LoopClosure<M>>::close_velocities(self.0, yd)
    }
    fn evaluate_reduced(&mut self, model: &M, t: f64, u: &[f64]) -> Result<(), RuntimeError> {
        self.0.evaluate_reduced(model, t, u)
    }
    fn solve_accelerations(&mut self, t: f64, ydd: &mut [f64]) -> Result<(), RuntimeError> {
        <Partitioning as LoopClosure<M>>::solve_accelerations(self.0, t, ydd)
    }
    fn open_coordinates(&self) -> &[f64] {
        <Partitioning as LoopClosure<M>>::open_coordinates(self.0)
    }
    fn open_velocities(&self) -> &[f64] {
        <Partitioning as LoopClosure<M>>::open_velocities(self.0)
    }
    fn open_accelerations(&self) -> &[f64] {
        <Partitioning as LoopClosure<M>>::open_accelerations(self.0)
    }
    fn kinetic_energy(&self) -> f64 {
        <Partitioning as LoopClosure<M>>::kinetic_energy(self.0)
    }
    fn set_warm_start(&mut self, yb: &[f64]) -> Result<(), RuntimeError> {
        <Partitioning as LoopClosure<M>>::set_warm_start(self.0, yb)
    }
    fn hold_branch(&mut self) {
        self.0.hold_branch();
    }
}

/// The states' nominal value: the scenario's `atol / rtol`. An importer that scales its
/// absolute tolerance by the nominals (FMPy's CVODE: `atol = rtol · nominal`) then integrates
/// at the scenario's absolute tolerance; with nominal 1 the PTS cabin's micrometre
/// deflections would be resolved only to `rtol` metres.
pub fn state_nominal(scenario: &Scenario) -> f64 {
    scenario.absolute_tolerance / scenario.relative_tolerance
}

/// Most integrator steps one `fmi3DoStep` may take.
const MAX_STEPS_PER_COMMUNICATION_STEP: usize = 1_000_000;

/// One FMU instance.
pub struct Instance {
    interface: Interface,
    mode: Mode,
    model: Box<dyn Multibody>,
    closure: Partitioning,
    /// A second partitioning for the values the importer reads (as a scenario run records
    /// its samples with a second system), so that reading them never moves the warm start of
    /// the integrator's.
    recorder: Partitioning,
    signals: SignalExcitation,
    /// The FMU's input variables (added to the signals).
    external: Vec<f64>,
    variables: Variables,
    /// Time (s) and state `[y, ẏ, filter states]`.
    t: f64,
    x: Vec<f64>,
    /// `ẋ` and the outputs at `(t, x)`, valid unless `stale`.
    dx: Vec<f64>,
    outputs: Vec<f64>,
    stale: bool,
    /// Co-simulation: the running integrator, `None` when it must (re)start.
    integrator: Option<DormandPrince>,
    relative_tolerance: f64,
    absolute_tolerance: f64,
    /// The scenario's tolerances, scaled by the importer's tolerance if it gives one.
    scenario_tolerances: (f64, f64),
    stop_time: Option<f64>,
    /// Start values, for `fmi3Reset`.
    initial: (Vec<f64>, Vec<(String, f64)>),
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("interface", &self.interface)
            .field("mode", &self.mode)
            .field("t", &self.t)
            .field("x", &self.x)
            .finish_non_exhaustive()
    }
}

fn message(e: RuntimeError) -> String {
    e.to_string()
}

impl Instance {
    /// A new instance of `definition`'s model for `interface`, after checking `token`
    /// against the definition's.
    pub fn new(definition: &Definition, interface: Interface, token: &str) -> Result<Self, String> {
        if token != definition.token {
            return Err(format!(
                "instantiation token `{token}` is not this FMU's (`{}`)",
                definition.token
            ));
        }
        let spec = mbs_spec::parse_str(definition.spec, definition.spec_file)
            .map_err(|d| d.to_string())?;
        let scenario = scenario_of(&spec, definition.scenario, definition.scenario_name)?;
        Self::with_model(
            &spec,
            definition.spec,
            &scenario,
            (definition.model)(),
            interface,
        )
    }

    /// An instance of `model` (built from `spec`, with source text `spec_source`) running
    /// `scenario`'s start, signals and tolerances.
    pub fn with_model(
        spec: &mbs_spec::Model,
        spec_source: &str,
        scenario: &Scenario,
        mut model: Box<dyn Multibody>,
        interface: Interface,
    ) -> Result<Self, String> {
        apply_parameters(model.as_mut(), scenario).map_err(message)?;
        let (x, signals) = start_of(model.as_ref(), scenario).map_err(message)?;
        let closure = Partitioning::new(model.as_ref()).map_err(message)?;
        let recorder = closure.clone();
        let nominal = state_nominal(scenario);
        let variables = Variables::new(spec, spec_source, model.as_ref(), &x, nominal);
        let dims = model.dimensions();
        let parameters = variables
            .list
            .iter()
            .filter(|v| v.role == Role::Parameter)
            .map(|v| (v.name.clone(), v.start.unwrap_or(0.0)))
            .collect();
        Ok(Instance {
            interface,
            mode: Mode::Instantiated,
            closure,
            recorder,
            signals,
            external: vec![0.0; dims.inputs],
            dx: vec![0.0; x.len()],
            outputs: vec![0.0; dims.outputs],
            initial: (x.clone(), parameters),
            x,
            variables,
            model,
            t: 0.0,
            stale: true,
            integrator: None,
            relative_tolerance: scenario.relative_tolerance,
            absolute_tolerance: scenario.absolute_tolerance,
            scenario_tolerances: (scenario.relative_tolerance, scenario.absolute_tolerance),
            stop_time: None,
        })
    }

    /// The variable table.
    pub fn variables(&self) -> &Variables {
        &self.variables
    }

    /// The interface it was instantiated for.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The state `[y, ẏ, filter states]`.
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    fn require(&self, allowed: &[Mode], what: &str) -> Result<(), String> {
        if allowed.contains(&self.mode) {
            Ok(())
        } else {
            Err(format!("{what} is not allowed in mode {:?}", self.mode))
        }
    }

    fn require_interface(&self, interface: Interface, what: &str) -> Result<(), String> {
        if self.interface == interface {
            Ok(())
        } else {
            Err(format!(
                "{what} needs an instance for {interface:?}, this one is for {:?}",
                self.interface
            ))
        }
    }

    /// `fmi3EnterInitializationMode`.
    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), String> {
        self.require(&[Mode::Instantiated], "fmi3EnterInitializationMode")?;
        if !start_time.is_finite() {
            return Err(format!("start time {start_time} is not finite"));
        }
        let (rtol, atol) = self.scenario_tolerances;
        match tolerance {
            Some(tol) if tol.is_finite() && tol > 0.0 => {
                // The importer's relative tolerance, with the absolute one in the scenario's
                // proportion to it.
                self.relative_tolerance = tol;
                self.absolute_tolerance = atol * (tol / rtol);
            }
            Some(tol) => return Err(format!("tolerance {tol} is not positive and finite")),
            None => {
                self.relative_tolerance = rtol;
                self.absolute_tolerance = atol;
            }
        }
        self.t = start_time;
        self.stop_time = stop_time;
        self.stale = true;
        self.mode = Mode::Initialization;
        Ok(())
    }

    /// `fmi3ExitInitializationMode`: evaluates the model once (an error here is reported here).
    pub fn exit_initialization_mode(&mut self) -> Result<(), String> {
        self.require(&[Mode::Initialization], "fmi3ExitInitializationMode")?;
        self.refresh()?;
        self.mode = match self.interface {
            Interface::ModelExchange => Mode::Event,
            Interface::CoSimulation => Mode::Step,
        };
        Ok(())
    }

    /// `fmi3EnterEventMode` (model exchange; no events of its own).
    pub fn enter_event_mode(&mut self) -> Result<(), String> {
        self.require(&[Mode::ContinuousTime, Mode::Event], "fmi3EnterEventMode")?;
        self.mode = Mode::Event;
        Ok(())
    }

    /// `fmi3EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), String> {
        self.require_interface(Interface::ModelExchange, "fmi3EnterContinuousTimeMode")?;
        self.require(&[Mode::Event], "fmi3EnterContinuousTimeMode")?;
        self.mode = Mode::ContinuousTime;
        Ok(())
    }

    /// `fmi3Terminate`.
    pub fn terminate(&mut self) -> Result<(), String> {
        self.mode = Mode::Terminated;
        Ok(())
    }

    /// `fmi3Reset`: back to the start values.
    pub fn reset(&mut self) -> Result<(), String> {
        let (x, parameters) = self.initial.clone();
        for (name, value) in &parameters {
            self.model
                .set_parameter(name, *value)
                .map_err(|e| message(e.into()))?;
        }
        self.x = x;
        self.external.fill(0.0);
        self.t = 0.0;
        self.stale = true;
        self.integrator = None;
        self.mode = Mode::Instantiated;
        Ok(())
    }

    /// `fmi3SetTime` (model exchange).
    pub fn set_time(&mut self, t: f64) -> Result<(), String> {
        self.require_interface(Interface::ModelExchange, "fmi3SetTime")?;
        if !t.is_finite() {
            return Err(format!("time {t} is not finite"));
        }
        self.t = t;
        self.stale = true;
        Ok(())
    }

    /// `fmi3SetContinuousStates` (model exchange).
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        self.require_interface(Interface::ModelExchange, "fmi3SetContinuousStates")?;
        if x.len() != self.x.len() {
            return Err(format!(
                "{} continuous states given, the model has {}",
                x.len(),
                self.x.len()
            ));
        }
        self.x.copy_from_slice(x);
        self.stale = true;
        Ok(())
    }

    /// `fmi3GetContinuousStates`.
    pub fn continuous_states(&self, x: &mut [f64]) -> Result<(), String> {
        if x.len() != self.x.len() {
            return Err(format!(
                "room for {} continuous states, the model has {}",
                x.len(),
                self.x.len()
            ));
        }
        x.copy_from_slice(&self.x);
        Ok(())
    }

    /// `fmi3GetContinuousStateDerivatives`.
    pub fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        if dx.len() != self.x.len() {
            return Err(format!(
                "room for {} derivatives, the model has {}",
                dx.len(),
                self.x.len()
            ));
        }
        self.refresh()?;
        dx.copy_from_slice(&self.dx);
        Ok(())
    }

    /// `fmi3GetNominalsOfContinuousStates`: [`state_nominal`] for every state.
    pub fn nominals(&self, nominals: &mut [f64]) -> Result<(), String> {
        if nominals.len() != self.x.len() {
            return Err(format!(
                "room for {} nominals, the model has {} states",
                nominals.len(),
                self.x.len()
            ));
        }
        let (rtol, atol) = self.scenario_tolerances;
        nominals.fill(atol / rtol);
        Ok(())
    }

    /// Number of continuous states.
    pub fn state_count(&self) -> usize {
        self.x.len()
    }

    /// Evaluate `ẋ` and the outputs at `(t, x)` if anything changed since the last time.
    fn refresh(&mut self) -> Result<(), String> {
        if !self.stale {
            return Ok(());
        }
        let drive = Drive {
            signals: &self.signals,
            external: &self.external,
        };
        let mut system =
            PartitionedSystem::with_closure(self.model.as_ref(), drive, Lent(&mut self.recorder))
                .map_err(message)?;
        system
            .derivative(self.t, &self.x, &mut self.dx)
            .map_err(message)?;
        let closure = system.closure();
        let model = self.model.as_ref();
        // At the inputs and time of the derivative: outputs a prescribed coordinate moves
        // depend on them.
        model
            .outputs_at(
                LoopClosure::<dyn Multibody>::open_coordinates(closure),
                LoopClosure::<dyn Multibody>::open_velocities(closure),
                LoopClosure::<dyn Multibody>::open_accelerations(closure),
                system.inputs(),
                self.t,
                &mut self.outputs,
            )
            .map_err(|e| message(e.into()))?;
        self.stale = false;
        Ok(())
    }

    /// `fmi3GetFloat64` of one variable.
    pub fn get(&mut self, vr: u32) -> Result<f64, String> {
        let role = self
            .variables
            .get(vr)
            .map(|v| v.role)
            .ok_or_else(|| format!("no variable has value reference {vr}"))?;
        Ok(match role {
            Role::Time => self.t,
            Role::Parameter => {
                let name = &self.variables.list[vr as usize].name;
                self.model
                    .parameter(name)
                    .ok_or_else(|| format!("the model has no parameter `{name}`"))?
            }
            Role::Input(i) => self.external[i],
            Role::State(i) => self.x[i],
            Role::Output(k) => {
                self.refresh()?;
                self.outputs[k]
            }
            Role::Derivative(i) => {
                self.refresh()?;
                self.dx[i]
            }
        })
    }

    /// `fmi3SetFloat64` of one variable: parameters (tunable: any time before termination),
    /// inputs, and the states' start values (before the end of initialization).
    pub fn set(&mut self, vr: u32, value: f64) -> Result<(), String> {
        let variable = self
            .variables
            .get(vr)
            .ok_or_else(|| format!("no variable has value reference {vr}"))?;
        if self.mode == Mode::Terminated {
            return Err(format!(
                "`{}` cannot be set after termination",
                variable.name
            ));
        }
        match variable.role {
            Role::Parameter => {
                let name = variable.name.clone();
                self.model
                    .set_parameter(&name, value)
                    .map_err(|e| format!("parameter `{name}` = {value} rejected: {e}"))?;
            }
            Role::Input(i) => {
                if !value.is_finite() {
                    return Err(format!("input `{}` = {value} is not finite", variable.name));
                }
                self.external[i] = value;
            }
            Role::State(i) if matches!(self.mode, Mode::Instantiated | Mode::Initialization) => {
                self.x[i] = value;
            }
            _ => {
                return Err(format!(
                    "`{}` cannot be set (in mode {:?})",
                    variable.name, self.mode
                ));
            }
        }
        self.stale = true;
        self.integrator = None;
        Ok(())
    }

    /// `fmi3DoStep`: advance from `t` (the instance's time) by `h` (s); returns the new time.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<f64, String> {
        self.require_interface(Interface::CoSimulation, "fmi3DoStep")?;
        self.require(&[Mode::Step], "fmi3DoStep")?;
        if !h.is_finite() || h <= 0.0 {
            return Err(format!("communication step {h} s is not positive"));
        }
        // The importer's communication point is the FMU's time, up to the rounding of its
        // own time accumulation.
        if (t - self.t).abs() > 1e-9 * (1.0 + t.abs()) {
            return Err(format!(
                "communication point {t} s is not the FMU's time {} s",
                self.t
            ));
        }
        let target = t + h;
        let limit = match self.stop_time {
            Some(stop) if stop >= target => stop,
            _ => target,
        };
        let drive = Drive {
            signals: &self.signals,
            external: &self.external,
        };
        let mut system =
            PartitionedSystem::with_closure(self.model.as_ref(), drive, Lent(&mut self.closure))
                .map_err(message)?;
        if self.integrator.is_none() {
            let mut integrator = DormandPrince::new(
                self.x.len(),
                DormandPrinceOptions::with_tolerances(
                    self.relative_tolerance,
                    self.absolute_tolerance,
                ),
            );
            integrator
                .start(&mut system, self.t, &self.x)
                .map_err(message)?;
            self.integrator = Some(integrator);
        }
        let Some(integrator) = self.integrator.as_mut() else {
            return Err("the integrator did not start".into());
        };
        let mut steps = 0;
        while integrator.time() < target {
            integrator.step(&mut system, limit).map_err(message)?;
            steps += 1;
            if steps > MAX_STEPS_PER_COMMUNICATION_STEP {
                return Err(format!(
                    "more than {MAX_STEPS_PER_COMMUNICATION_STEP} integrator steps from {t} s \
                     to {target} s"
                ));
            }
        }
        if integrator.time() == target {
            self.x.copy_from_slice(integrator.state());
        } else {
            integrator.dense_output(target, &mut self.x);
        }
        self.t = target;
        self.stale = true;
        Ok(target)
    }
}
