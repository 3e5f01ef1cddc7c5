//! Runtime for multibody models: the [`Multibody`] trait the generated code implements, loop
//! closure in minimal coordinates, integration, statics, linearization and modes, and a generic
//! (non-generated) solver that reads a spec at run time.
//!
//! Units are SI throughout.
#![warn(missing_docs)]

pub mod model;

pub use model::{
    Dimensions, Evaluation, ModelError, ModelNames, Multibody, ResidualJacobians, check_len,
};

/// `#[derive(Multibody)] #[mbs(spec = "specs/model.toml")]`: generate a model's equations of
/// motion at compile time (from `mbs-derive`; the trait and the derive share the name, as in
/// serde).
#[cfg(feature = "derive")]
pub use mbs_derive::Multibody;

/// The linear-algebra crate of the trait's buffers, re-exported so that generated code can
/// name `DMatrix` without its own dependency.
pub use nalgebra;
