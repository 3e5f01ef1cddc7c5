//! The FMU's variables: one table, built from the spec, the model and the start state, that both
//! the `modelDescription.xml` writer ([`crate::description`]) and the running instance
//! ([`crate::instance`]) read, so that value references, names and roles cannot disagree.
//!
//! Value reference 0 is `time`; then, in this order:
//! - the spec's literal parameters (`causality="parameter"`, `variability="tunable"`, start the
//!   spec value, unit from the spec's `unit = "…"` annotation, description from its
//!   `description = "…"` or the comment at the end of its line);
//! - the inputs (`causality="input"`, start 0; with a scenario, added to the scenario's signal
//!   for that input; N or N m);
//! - the outputs, one per scalar component (`causality="output"`, m, m/s, m/s²);
//! - the continuous states in minimal coordinates: each minimal coordinate `y` (m, rad), its
//!   velocity `der(y)` (the derivative of `y`, itself a state) and its acceleration
//!   `der(der(y))`; then the scenario's filter states `excitation_state_k` and their
//!   derivatives `der(excitation_state_k)`.
//!
//! The state vector of the instance is `x = [y, ẏ, filter states]` in that order, as in
//! [`mbs_runtime::PartitionedSystem`].

use mbs_runtime::{Multibody, Units};
use mbs_spec::{Model, ParameterDefinition};

/// What a variable is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The independent variable `time` (s).
    Time,
    /// A literal spec parameter (its name is the model's parameter name).
    Parameter,
    /// Input `i` of the model (`u[i]`).
    Input(usize),
    /// Scalar output component `k`.
    Output(usize),
    /// State component `x[i]` (`[y, ẏ, filter states]`).
    State(usize),
    /// Derivative `ẋ[i]` of a state that is not itself a state (an acceleration, the
    /// derivative of a filter state).
    Derivative(usize),
}

/// One FMI variable (all are `Float64`).
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Its name (the spec's names; `der(…)` for derivatives).
    pub name: String,
    /// Its value reference.
    pub value_reference: u32,
    /// What it is.
    pub role: Role,
    /// Its unit, if known (`m`, `N m`, `kg m^2`, …).
    pub unit: Option<String>,
    /// Free text.
    pub description: String,
    /// Start value (parameters, inputs, states).
    pub start: Option<f64>,
    /// Value reference of the variable it is the derivative of.
    pub derivative_of: Option<u32>,
    /// Nominal value (states): the magnitude below which an importer's error control should
    /// be absolute.
    pub nominal: Option<f64>,
}

/// The variable table of one FMU.
#[derive(Clone, Debug, PartialEq)]
pub struct Variables {
    /// Every variable, ordered by value reference (`list[vr]` has value reference `vr`).
    pub list: Vec<Variable>,
    /// Number of continuous states (`2 f + filter states`).
    pub states: usize,
    /// Value reference of each state derivative `ẋ[i]`, in state order.
    pub derivatives: Vec<u32>,
}

impl Variables {
    /// The variables of `model` (built from `spec`, whose source text `spec_source` gives the
    /// parameter descriptions), with the start state `x0 = [y, ẏ, filter states]` and the
    /// states' nominal value `nominal` (see [`Variable::nominal`]).
    pub fn new(
        spec: &Model,
        spec_source: &str,
        model: &dyn Multibody,
        x0: &[f64],
        nominal: f64,
    ) -> Variables {
        let units = Units::of(spec);
        let descriptions = parameter_descriptions(spec_source);
        let mut list = vec![Variable {
            name: "time".into(),
            value_reference: 0,
            role: Role::Time,
            unit: Some("s".into()),
            description: "simulation time".into(),
            start: None,
            derivative_of: None,
            nominal: None,
        }];
        let push = |list: &mut Vec<Variable>,
                    name: String,
                    role: Role,
                    unit: Option<String>,
                    description: String,
                    start: Option<f64>,
                    derivative_of: Option<u32>| {
            let value_reference = list.len() as u32;
            list.push(Variable {
                name,
                value_reference,
                role,
                unit,
                description,
                start,
                derivative_of,
                nominal: matches!(role, Role::State(_)).then_some(nominal),
            });
            value_reference
        };
        for p in &spec.parameters {
            if !matches!(p.definition, ParameterDefinition::Literal(_)) {
                continue;
            }
            let description = descriptions
                .iter()
                .find(|(name, _)| *name == p.name)
                .map(|(_, d)| d.clone())
                .unwrap_or_else(|| format!("parameter `{}` of the spec", p.name));
            push(
                &mut list,
                p.name.clone(),
                Role::Parameter,
                p.range.unit.clone(),
                description,
                Some(model.parameter(&p.name).unwrap_or(p.value)),
                None,
            );
        }
        let dims = model.dimensions();
        for i in 0..dims.inputs {
            push(
                &mut list,
                model.input_name(i).to_owned(),
                Role::Input(i),
                si(units.inputs.get(i).copied()),
                format!(
                    "input `{}` of the spec (added to the scenario's signal for it, if any)",
                    model.input_name(i)
                ),
                Some(0.0),
                None,
            );
        }
        for k in 0..dims.outputs {
            push(
                &mut list,
                model.output_name(k).to_owned(),
                Role::Output(k),
                si(units.outputs.get(k).copied()),
                format!("output component `{}` of the spec", model.output_name(k)),
                None,
                None,
            );
        }
        let minimal: Vec<usize> = (0..dims.open_coordinates)
            .filter(|&j| model.is_minimal(j))
            .collect();
        let f = minimal.len();
        let mut derivatives = vec![0; x0.len()];
        for (i, &j) in minimal.iter().enumerate() {
            let name = model.coordinate_name(j);
            let unit = units.coordinates.get(j).copied().unwrap_or("m");
            let position = push(
                &mut list,
                name.to_owned(),
                Role::State(i),
                Some(unit.to_owned()),
                format!("minimal coordinate `{name}` (continuous state)"),
                Some(x0[i]),
                None,
            );
            let velocity = push(
                &mut list,
                format!("der({name})"),
                Role::State(f + i),
                Some(format!("{unit}/s")),
                format!("velocity of `{name}` (continuous state)"),
                Some(x0[f + i]),
                Some(position),
            );
            derivatives[i] = velocity;
            derivatives[f + i] = push(
                &mut list,
                format!("der(der({name}))"),
                Role::Derivative(f + i),
                Some(format!("{unit}/s^2")),
                format!("acceleration of `{name}`"),
                None,
                Some(velocity),
            );
        }
        for k in 0..x0.len() - 2 * f {
            let i = 2 * f + k;
            let name = format!("excitation_state_{}", k + 1);
            let state = push(
                &mut list,
                name.clone(),
                Role::State(i),
                None,
                format!("state {} of the scenario's input filters", k + 1),
                Some(x0[i]),
                None,
            );
            derivatives[i] = push(
                &mut list,
                format!("der({name})"),
                Role::Derivative(i),
                None,
                format!("derivative of `{name}`"),
                None,
                Some(state),
            );
        }
        Variables {
            list,
            states: x0.len(),
            derivatives,
        }
    }

    /// The variable with value reference `vr`.
    pub fn get(&self, vr: u32) -> Option<&Variable> {
        self.list.get(vr as usize)
    }

    /// The variable called `name`.
    pub fn named(&self, name: &str) -> Option<&Variable> {
        self.list.iter().find(|v| v.name == name)
    }
}

/// `Units` writes `-` for an input without a (single) unit: no unit then.
fn si(unit: Option<&str>) -> Option<String> {
    unit.filter(|u| *u != "-").map(str::to_owned)
}

/// `(name, description)` of the spec's parameters: the `description = "…"` of an annotated
/// parameter, else the comment at the end of its line in `[parameters]` (`m_s = 400.0 # kg,
/// sprung mass`). The spec reader ignores both, so they are read from the text here.
pub fn parameter_descriptions(source: &str) -> Vec<(String, String)> {
    let mut found = Vec::new();
    let table: Option<toml::Table> = source.parse().ok();
    let annotated = table
        .as_ref()
        .and_then(|t| t.get("parameters"))
        .and_then(|p| p.as_table());
    let mut in_parameters = false;
    for line in source.lines() {
        let trimmed = line.trim();
        if trimmed.starts_with('[') {
            in_parameters = trimmed == "[parameters]";
            continue;
        }
        if !in_parameters {
            continue;
        }
        let Some((name, rest)) = trimmed.split_once('=') else {
            continue;
        };
        let name = name.trim();
        if name.is_empty() || name.starts_with('#') {
            continue;
        }
        let from_table = annotated
            .and_then(|p| p.get(name))
            .and_then(|v| v.as_table())
            .and_then(|t| t.get("description"))
            .and_then(|d| d.as_str())
            .map(str::to_owned);
        let from_comment = trailing_comment(rest);
        if let Some(text) = from_table.or(from_comment) {
            found.push((name.to_owned(), text));
        }
    }
    found
}

/// The comment after a TOML value on one line (`#` outside strings), trimmed; `None` if empty.
fn trailing_comment(rest: &str) -> Option<String> {
    let mut quote: Option<char> = None;
    for (i, c) in rest.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), _) if c == q => quote = None,
            (None, '#') => {
                let text = rest[i + 1..].trim();
                return (!text.is_empty()).then(|| text.to_owned());
            }
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn descriptions_come_from_the_annotation_or_the_line_comment() {
        let source = "[model]\nname = \"x\" # not a parameter\n[parameters]\n\
                      g = 9.81 # m/s², gravity\n\
                      k = { value = 1.0, unit = \"N/m\", description = \"spring\" } # other\n\
                      s = { value = 2.0, unit = \"a#b\" }\n\
                      plain = 3.0\n[[coordinates]]\nname = \"z\" # no\n";
        assert_eq!(
            parameter_descriptions(source),
            [
                ("g".to_owned(), "m/s², gravity".to_owned()),
                ("k".to_owned(), "spring".to_owned()),
            ]
        );
    }
}
