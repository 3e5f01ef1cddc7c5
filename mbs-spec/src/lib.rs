//! The declarative multibody-system spec: TOML in, a checked [`Model`] out, or diagnostics that
//! point at file:line:col.
//!
//! Units are SI throughout: metres, radians, kilograms, seconds, newtons.
#![warn(missing_docs)]

pub mod expr;
pub mod model;

pub use expr::{BinaryOp, CoordinateId, Expr, Function, InputId, ParameterId, Symbol};
pub use model::*;
