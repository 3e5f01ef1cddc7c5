//! Loading a spec for the analysis commands and choosing its scenarios: `--scenario FILE`
//! (every scenario of a scenario file), `--scenario NAME` (one of the spec's `[[scenarios]]`),
//! or none (every scenario of the spec), and `--set NAME=VALUE` parameter overrides.

use std::io::IsTerminal;
use std::path::Path;

use mbs_runtime::{GenericModel, Multibody};
use mbs_spec::Model;
use mbs_spec::scenario::{Scenario, load_scenarios, load_spec_scenarios};

use crate::output::CliError;

/// Rendered diagnostics as an error.
pub fn rendered(diagnostics: &mbs_spec::Diagnostics) -> CliError {
    let mut text = diagnostics.render(std::io::stderr().is_terminal());
    let count = diagnostics.len();
    text.push_str(&format!(
        "error: {} has {count} error{}\n",
        diagnostics.file(),
        if count == 1 { "" } else { "s" }
    ));
    CliError::Rendered(text)
}

/// The checked spec and its generic model.
pub fn load_model(spec: &Path) -> Result<(Model, GenericModel), CliError> {
    let model = mbs_spec::load(spec).map_err(|d| rendered(&d))?;
    let generic = GenericModel::new(&model)
        .map_err(|e| CliError::Failed(format!("{}: {e}", spec.display())))?;
    Ok((model, generic))
}

/// The scenarios `choice` selects (see the module docs).
pub fn select(spec: &Path, model: &Model, choice: Option<&str>) -> Result<Vec<Scenario>, CliError> {
    match choice {
        Some(file) if Path::new(file).is_file() => {
            load_scenarios(Path::new(file), model).map_err(|d| rendered(&d))
        }
        Some(name) => {
            let all = load_spec_scenarios(spec, model).map_err(|d| rendered(&d))?;
            let names: Vec<String> = all.iter().map(|s| format!("`{}`", s.name)).collect();
            all.into_iter()
                .find(|s| s.name == name)
                .map(|s| vec![s])
                .ok_or_else(|| {
                    CliError::Usage(format!(
                        "--scenario `{name}` is neither a file nor a scenario of {} (its scenarios: {})",
                        spec.display(),
                        if names.is_empty() { "none".to_owned() } else { names.join(", ") }
                    ))
                })
        }
        None => {
            let all = load_spec_scenarios(spec, model).map_err(|d| rendered(&d))?;
            if all.is_empty() {
                return Err(CliError::Usage(format!(
                    "{} has no `[[scenarios]]`; give one with --scenario FILE",
                    spec.display()
                )));
            }
            Ok(all)
        }
    }
}

/// Parse `NAME=VALUE` (a finite number).
pub fn parse_assignment(text: &str) -> Result<(String, f64), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, got `{text}`"))?;
    let number: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("`{value}` in `{text}` is not a number"))?;
    if !number.is_finite() {
        return Err(format!("`{text}`: the value must be finite"));
    }
    Ok((name.trim().to_owned(), number))
}

/// Apply `--set` overrides to `model`, naming the parameters on an unknown one.
pub fn apply_sets<M: Multibody + ?Sized>(
    model: &mut M,
    sets: &[(String, f64)],
) -> Result<(), CliError> {
    for (name, value) in sets {
        if model.set_parameter(name, *value).is_err() {
            let names: Vec<&str> = (0..model.parameter_count())
                .map(|i| model.parameter_name(i))
                .collect();
            return Err(CliError::Usage(format!(
                "--set: unknown parameter `{name}`; the parameters are {}",
                names.join(", ")
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assignments_parse_or_say_why_not() {
        assert_eq!(parse_assignment("k=2e3"), Ok(("k".into(), 2000.0)));
        assert!(parse_assignment("k").unwrap_err().contains("NAME=VALUE"));
        assert!(
            parse_assignment("k=abc")
                .unwrap_err()
                .contains("not a number")
        );
        assert!(parse_assignment("k=inf").unwrap_err().contains("finite"));
    }
}
