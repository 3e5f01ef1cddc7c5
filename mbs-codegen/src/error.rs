//! Errors of the derivation and the emission.

/// Why code could not be generated for a (checked) model.
#[derive(Debug, thiserror::Error)]
pub enum CodegenError {
    /// The model uses something the derivation does not support.
    #[error("`{element}`: {reason}")]
    Unsupported {
        /// The spec element.
        element: String,
        /// What is not supported.
        reason: String,
    },
    /// A number that cannot be emitted (NaN or infinite).
    #[error("{what} is {value}, which cannot be emitted as a Rust literal")]
    NonFinite {
        /// Which number.
        what: String,
        /// Its value.
        value: f64,
    },
    /// The requested type name is not a Rust identifier.
    #[error("`{0}` is not a valid Rust type name")]
    InvalidTypeName(String),
    /// The emitted tokens did not parse as Rust (a bug in the generator).
    #[error("generated code does not parse: {0}")]
    Syntax(#[from] syn::Error),
    /// An internal inconsistency (a bug in the generator).
    #[error("internal error: {0}")]
    Internal(String),
}
