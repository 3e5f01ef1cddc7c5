//! Runtime for multibody models: the [`Multibody`] trait the generated code implements, loop
//! closure in minimal coordinates, integration, statics, linearization and modes, and a generic
//! (non-generated) solver that reads a spec at run time.
//!
//! Units are SI throughout.
#![warn(missing_docs)]

pub mod generic;
pub mod model;

pub use model::{
    Dimensions, Evaluation, ModelError, ModelNames, Multibody, ResidualJacobians, check_len,
};
