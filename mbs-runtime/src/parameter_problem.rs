//! Why a parameter value was rejected, without allocation: what the generated
//! `…Parameters::validate` and `…Parameters::try_set` return, so that they work in a
//! `#![no_std]` crate. With `std`, `…Parameters::set` turns it into
//! [`crate::ModelError::InvalidParameter`] / [`crate::ModelError::UnknownParameter`], whose
//! text is this type's `Display`.

use core::fmt;

/// A parameter value the model cannot run with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParameterProblem<'a> {
    /// The value set is NaN or infinite.
    NotFinite,
    /// A derived parameter that follows the one set became NaN or infinite.
    DerivedNotFinite {
        /// The derived parameter.
        derived: &'static str,
        /// The parameter that was set.
        changed: &'a str,
        /// The value the derived parameter took.
        value: f64,
    },
    /// A quantity whose sign physics fixes has the wrong sign (a mass that is not positive, a
    /// negative stiffness, …).
    Sign {
        /// What, by spec names, e.g. "the mass of body `cabin`".
        quantity: &'static str,
        /// The rule, e.g. "must be positive".
        rule: &'static str,
        /// The value it took.
        value: f64,
        /// Its unit, e.g. "kg".
        unit: &'static str,
    },
}

impl fmt::Display for ParameterProblem<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParameterProblem::NotFinite => f.write_str("the value is not finite"),
            ParameterProblem::DerivedNotFinite {
                derived,
                changed,
                value,
            } => write!(f, "{derived}, derived from {changed}, became {value}"),
            ParameterProblem::Sign {
                quantity,
                rule,
                value,
                unit,
            } => write!(f, "{quantity} {rule}, found {value} {unit}"),
        }
    }
}

/// Why `…Parameters::try_set` failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParameterError<'a> {
    /// No parameter of that name exists.
    Unknown,
    /// The value was rejected; every parameter is as it was before the call.
    Invalid(ParameterProblem<'a>),
}

impl fmt::Display for ParameterError<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParameterError::Unknown => f.write_str("unknown parameter"),
            ParameterError::Invalid(problem) => problem.fmt(f),
        }
    }
}

#[cfg(feature = "std")]
impl ParameterError<'_> {
    /// The run-time error of setting `name` to `value`, with the same texts the generic
    /// solver's `set_parameter` writes.
    #[must_use]
    pub fn into_model_error(self, name: &str, value: f64) -> crate::ModelError {
        match self {
            ParameterError::Unknown => crate::ModelError::UnknownParameter {
                name: name.to_owned(),
            },
            ParameterError::Invalid(problem) => crate::ModelError::InvalidParameter {
                name: name.to_owned(),
                value,
                reason: problem.to_string(),
            },
        }
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_quantities_and_the_values() {
        let derived = ParameterProblem::DerivedNotFinite {
            derived: "d_A",
            changed: "k_A",
            value: f64::NAN,
        };
        assert_eq!(derived.to_string(), "d_A, derived from k_A, became NaN");
        let sign = ParameterProblem::Sign {
            quantity: "the mass of body `cabin`",
            rule: "must be positive",
            value: -1.0,
            unit: "kg",
        };
        assert_eq!(
            sign.to_string(),
            "the mass of body `cabin` must be positive, found -1 kg"
        );
        let error = ParameterError::Invalid(ParameterProblem::NotFinite)
            .into_model_error("m", f64::INFINITY);
        assert_eq!(
            error,
            crate::ModelError::InvalidParameter {
                name: "m".into(),
                value: f64::INFINITY,
                reason: "the value is not finite".into()
            }
        );
        assert_eq!(
            ParameterError::Unknown.into_model_error("x", 0.0),
            crate::ModelError::UnknownParameter { name: "x".into() }
        );
    }
}
