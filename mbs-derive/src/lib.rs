//! `#[derive(Multibody)] #[mbs(spec = "specs/model.toml")]`: the thin proc-macro front end of
//! `mbs-codegen`.
//!
//! ```ignore
//! use mbs_derive::Multibody;
//!
//! #[derive(Multibody)]
//! #[mbs(spec = "specs/pts2d.toml")]
//! pub struct Pts2d;
//! // Now: Pts2d::mass_matrix(..), Pts2dParameters, Pts2dPreparedParameters (the parameters
//! // with their parameter-only subexpressions, what the functions take), Pts2dEvaluation,
//! // Pts2dModel: Multibody, …
//! ```
//!
//! `jacobians = "symbolic" | "tangents" | "none"` selects how the residual Jacobians (the
//! trait's `residual_jacobians`, used by linearization, modes and statics) are emitted:
//! `"tangents"` (the default) computes them column by column from the emitted residual
//! tangent, code the size of the residual, so compile time stays proportional to the model;
//! `"symbolic"` emits the matrices (fastest to evaluate, several times the code); `"none"`
//! emits neither, and `residual_jacobians` returns `ModelError::NotGenerated`.
//!
//! ```ignore
//! #[derive(Multibody)]
//! #[mbs(spec = "specs/pts2d.toml", jacobians = "symbolic")]
//! pub struct Pts2dLinearized;
//! ```
//!
//! The spec path is relative to the package's `CARGO_MANIFEST_DIR`. The expansion includes the
//! spec's bytes (`include_bytes!`) so that cargo rebuilds when the spec changes. Every spec
//! problem becomes a compile error on the `spec = "…"` literal that reads
//! `file:line:col: error: message`.

use proc_macro::TokenStream;
use syn::{DeriveInput, parse_macro_input};

mod attribute;
mod expand;

/// Generate the equations of motion of a spec for the annotated type. See the crate docs.
#[proc_macro_derive(Multibody, attributes(mbs))]
pub fn derive_multibody(input: TokenStream) -> TokenStream {
    let input = parse_macro_input!(input as DeriveInput);
    expand::expand(&input)
        .unwrap_or_else(syn::Error::into_compile_error)
        .into()
}
