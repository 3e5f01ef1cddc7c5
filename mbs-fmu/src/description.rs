//! `modelDescription.xml` (FMI 3.0) from the variable table: both interfaces (model exchange
//! and co-simulation, one binary), the unit definitions (SI base-unit exponents for the units
//! this project writes), the default experiment (the scenario's end time, tolerance and sample
//! interval), every variable, and the model structure (outputs, state derivatives, initial
//! unknowns).
//!
//! Written here rather than by `fmi-export`'s tooling: that crate leaves the XML to its
//! `cargo fmi` subcommand, which loads the built library to ask it, and has no units (see
//! [`crate`] for why `fmi-export` is not used at all).

use std::fmt::Write;

use crate::variables::{Role, Variables};

/// What the XML says about the model besides its variables.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// `modelName` (the spec's model name).
    pub model_name: String,
    /// `modelIdentifier`: the shared library's file name without extension.
    pub model_identifier: String,
    /// `instantiationToken`, checked by `fmi3Instantiate…`.
    pub token: String,
    /// `description`.
    pub description: String,
    /// `generationTool`.
    pub generation_tool: String,
    /// The default experiment: stop time (s), tolerance, step size (s).
    pub experiment: Option<(f64, f64, f64)>,
}

/// XML attribute text with `&`, `<`, `>`, `"` escaped.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\n' | '\r' | '\t' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// A number as XML text that reads back to the same `f64` (Rust's shortest round-trip form).
fn number(value: f64) -> String {
    format!("{value:?}")
}

/// SI base-unit exponents `(kg, m, s, rad)` of the units this project writes; `None` for
/// free-text units it does not know (declared without a `BaseUnit`).
fn base_unit(unit: &str) -> Option<(i32, i32, i32, i32)> {
    Some(match unit {
        "s" => (0, 0, 1, 0),
        "kg" => (1, 0, 0, 0),
        "m" => (0, 1, 0, 0),
        "rad" => (0, 0, 0, 1),
        "m/s" => (0, 1, -1, 0),
        "m/s^2" => (0, 1, -2, 0),
        "rad/s" => (0, 0, -1, 1),
        "rad/s^2" => (0, 0, -2, 1),
        "N" => (1, 1, -2, 0),
        "N m" => (1, 2, -2, 0),
        "N/m" => (1, 0, -2, 0),
        "N s/m" => (1, 0, -1, 0),
        "N m/rad" => (1, 2, -2, -1),
        "N m s/rad" => (1, 2, -1, -1),
        "kg m^2" => (1, 2, 0, 0),
        _ => return None,
    })
}

/// The complete `modelDescription.xml`.
pub fn model_description(header: &Header, variables: &Variables) -> String {
    let mut xml = String::new();
    // Writing to a String cannot fail.
    let mut line = |text: String| {
        xml.push_str(&text);
        xml.push('\n');
    };
    line("<?xml version=\"1.0\" encoding=\"UTF-8\"?>".into());
    line(format!(
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{}\" instantiationToken=\"{}\" \
         description=\"{}\" generationTool=\"{}\" variableNamingConvention=\"flat\">",
        escape(&header.model_name),
        escape(&header.token),
        escape(&header.description),
        escape(&header.generation_tool)
    ));
    line(format!(
        "  <ModelExchange modelIdentifier=\"{}\" canGetAndSetFMUState=\"false\" \
         canSerializeFMUState=\"false\" needsCompletedIntegratorStep=\"false\"/>",
        escape(&header.model_identifier)
    ));
    line(format!(
        "  <CoSimulation modelIdentifier=\"{}\" canGetAndSetFMUState=\"false\" \
         canSerializeFMUState=\"false\" canHandleVariableCommunicationStepSize=\"true\" \
         hasEventMode=\"false\" providesIntermediateUpdate=\"false\" \
         canReturnEarlyAfterIntermediateUpdate=\"false\"/>",
        escape(&header.model_identifier)
    ));
    let mut units: Vec<&str> = variables
        .list
        .iter()
        .filter_map(|v| v.unit.as_deref())
        .collect();
    units.sort_unstable();
    units.dedup();
    line("  <UnitDefinitions>".into());
    for unit in units {
        match base_unit(unit) {
            Some((kg, m, s, rad)) => {
                let mut attributes = String::new();
                for (name, exponent) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
                    if exponent != 0 {
                        let _ = write!(attributes, " {name}=\"{exponent}\"");
                    }
                }
                line(format!(
                    "    <Unit name=\"{}\"><BaseUnit{attributes}/></Unit>",
                    escape(unit)
                ));
            }
            None => line(format!("    <Unit name=\"{}\"/>", escape(unit))),
        }
    }
    line("  </UnitDefinitions>".into());
    if let Some((stop, tolerance, step)) = header.experiment {
        line(format!(
            "  <DefaultExperiment startTime=\"0.0\" stopTime=\"{}\" tolerance=\"{}\" stepSize=\"{}\"/>",
            number(stop),
            number(tolerance),
            number(step)
        ));
    }
    line("  <ModelVariables>".into());
    for v in &variables.list {
        let (causality, variability, initial) = match v.role {
            Role::Time => ("independent", "continuous", None),
            Role::Parameter => ("parameter", "tunable", Some("exact")),
            Role::Input(_) => ("input", "continuous", None),
            Role::Output(_) => ("output", "continuous", None),
            Role::State(_) => ("local", "continuous", Some("exact")),
            Role::Derivative(_) => ("local", "continuous", None),
        };
        let mut attributes = format!(
            "name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{causality}\" \
             variability=\"{variability}\"",
            escape(&v.name),
            v.value_reference,
            escape(&v.description)
        );
        if let Some(initial) = initial {
            let _ = write!(attributes, " initial=\"{initial}\"");
        }
        if let Some(unit) = &v.unit {
            let _ = write!(attributes, " unit=\"{}\"", escape(unit));
        }
        if let Some(start) = v.start {
            let _ = write!(attributes, " start=\"{}\"", number(start));
        }
        if let Some(nominal) = v.nominal {
            let _ = write!(attributes, " nominal=\"{}\"", number(nominal));
        }
        if let Some(of) = v.derivative_of {
            let _ = write!(attributes, " derivative=\"{of}\"");
        }
        line(format!("    <Float64 {attributes}/>"));
    }
    line("  </ModelVariables>".into());
    line("  <ModelStructure>".into());
    for v in &variables.list {
        if matches!(v.role, Role::Output(_)) {
            line(format!(
                "    <Output valueReference=\"{}\"/>",
                v.value_reference
            ));
        }
    }
    for vr in &variables.derivatives {
        line(format!(
            "    <ContinuousStateDerivative valueReference=\"{vr}\"/>"
        ));
    }
    // Initial unknowns: the outputs and the derivatives that are not states themselves (the
    // velocities are states with exact start values).
    for v in &variables.list {
        if matches!(v.role, Role::Output(_) | Role::Derivative(_)) {
            line(format!(
                "    <InitialUnknown valueReference=\"{}\"/>",
                v.value_reference
            ));
        }
    }
    line("  </ModelStructure>".into());
    line("</fmiModelDescription>".into());
    xml
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attributes_are_escaped_and_numbers_round_trip() {
        assert_eq!(escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
        for x in [0.1, 1e-12, -9479.0, 5003.000000000001] {
            assert_eq!(number(x).parse::<f64>().unwrap(), x);
        }
        assert_eq!(base_unit("N m"), Some((1, 2, -2, 0)));
        assert_eq!(base_unit("furlong"), None);
    }
}
