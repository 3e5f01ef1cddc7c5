//! Which implementation of the PTS equations of motion to run, and the `--set` overrides.
//!
//! Everything downstream (simulation, statics, modes) is generic over
//! [`mbs_runtime::Multibody`]; this file only constructs the model.

use mbs_runtime::Multibody;
use mbs_runtime::generic::GenericModel;

use crate::model::Pts2dModel;

use crate::error::PtsError;

/// The spec the model is built from, embedded so that the binary runs from any directory.
pub const SPEC_SOURCE: &str = include_str!("../specs/pts2d.toml");

/// The implementation of the equations of motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solver {
    /// Generated at compile time from the spec by `#[derive(Multibody)]`.
    Generated,
    /// Evaluated numerically from the spec at run time (`mbs_runtime::generic`).
    Generic,
}

/// The checked spec of the planar PTS model.
pub fn spec() -> Result<mbs_spec::Model, PtsError> {
    mbs_spec::parse_str(SPEC_SOURCE, "specs/pts2d.toml").map_err(|d| PtsError::Spec(d.to_string()))
}

/// The generic solver on the embedded spec.
pub fn generic_model() -> Result<GenericModel, PtsError> {
    let model = spec()?;
    GenericModel::new(&model).map_err(|e| PtsError::Spec(e.to_string()))
}

/// The generated model (`#[derive(Multibody)]` on `specs/pts2d.toml`) with the spec's values.
pub fn generated_model() -> Pts2dModel {
    Pts2dModel::new()
}

/// Parse `NAME=VALUE` (the `--set` syntax): a non-empty name and a finite number.
pub fn parse_setting(text: &str) -> Result<(String, f64), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, got `{text}`"))?;
    let name = name.trim();
    if name.is_empty() {
        return Err(format!("expected NAME=VALUE, got `{text}` (empty name)"));
    }
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("`{}` is not a number (in `{text}`)", value.trim()))?;
    if !value.is_finite() {
        return Err(format!("`{text}`: the value must be finite"));
    }
    Ok((name.to_string(), value))
}

/// The parameters of the spec, in spec order. All can be set; a derived one that is set stops
/// following its definition.
pub fn settable_parameters() -> Result<Vec<String>, PtsError> {
    Ok(spec()?.parameters.iter().map(|p| p.name.clone()).collect())
}

/// Apply `--set` overrides in order; an unknown name is a usage error that lists the
/// parameters that can be set.
pub fn apply_settings<M: Multibody + ?Sized>(
    model: &mut M,
    settings: &[(String, f64)],
) -> Result<(), PtsError> {
    for (name, value) in settings {
        if let Err(e) = model.set_parameter(name, *value) {
            // The list of names helps only when the name was wrong, not the value.
            let list = match e {
                mbs_runtime::ModelError::UnknownParameter { .. } => {
                    format!(
                        "; settable parameters: {}",
                        settable_parameters()?.join(", ")
                    )
                }
                _ => String::new(),
            };
            return Err(PtsError::Usage(format!("--set {name}={value}: {e}{list}")));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_parse_and_reject() {
        assert_eq!(parse_setting("m_c=1200"), Ok(("m_c".into(), 1200.0)));
        assert_eq!(parse_setting(" k_A = 2e6 "), Ok(("k_A".into(), 2e6)));
        assert!(parse_setting("m_c").unwrap_err().contains("NAME=VALUE"));
        assert!(parse_setting("=3").unwrap_err().contains("empty name"));
        assert!(
            parse_setting("m_c=heavy")
                .unwrap_err()
                .contains("not a number")
        );
        assert!(parse_setting("m_c=inf").unwrap_err().contains("finite"));
    }

    #[test]
    fn unknown_parameters_are_usage_errors_and_derived_ones_can_be_overridden() {
        check_settings(&mut generic_model().unwrap());
        check_settings(&mut generated_model());
    }

    fn check_settings<M: Multibody>(model: &mut M) {
        let model = &mut *model;
        let err = apply_settings(model, &[("m_x".into(), 1.0)]).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains("unknown parameter `m_x`"), "{err}");
        assert!(err.to_string().contains("settable parameters: "), "{err}");
        // A wrong value of a known name: the range annotation of pts2d.toml (L_A > 0 m) names
        // the parameter, and the list of settable names (no help here) is left out.
        let err = apply_settings(model, &[("L_A".into(), -0.3)]).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        let text = err.to_string();
        assert!(
            text.contains("parameter `L_A` must be positive, found -0.3 m"),
            "{text}"
        );
        assert!(!text.contains("settable parameters"), "{text}");
        assert_eq!(
            model.parameter("L_A"),
            Some(0.3),
            "a rejected value is not kept"
        );
        // `d_A = sqrt(k_A)` is derived: setting it overrides the definition, and it then stays
        // put when `k_A` changes.
        apply_settings(model, &[("d_A".into(), 0.0), ("k_A".into(), 4e6)]).unwrap();
        assert_eq!(model.parameter("d_A"), Some(0.0));
        assert_eq!(model.parameter("k_A"), Some(4e6));
        // A derived parameter that was not set follows its literal: d_zB = sqrt(k_zB).
        apply_settings(model, &[("k_zB".into(), 4e6)]).unwrap();
        assert_eq!(model.parameter("d_zB"), Some(2e3));
        apply_settings(model, &[("m_c".into(), 1200.0)]).unwrap();
        assert_eq!(model.parameter("m_c"), Some(1200.0));
    }
}
