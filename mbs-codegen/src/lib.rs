//! Build-time code generation for multibody systems: a hand-written symbolic engine
//! (hash-consed expression DAG, simplification, differentiation, common-subexpression
//! elimination), the derivation of the equations of motion from a checked
//! [`mbs_spec::Model`], and emission of flat, allocation-free Rust.
//!
//! Pipeline: [`eom`] (kinematics → equations of motion → closures, outputs, Jacobians) →
//! [`mod@generate`] (CSE programs → formatted source; tokens lexed from it) → [`Builder`]
//! (build scripts), `mbs` (CLI) or `mbs-derive` (`#[derive(Multibody)]`).
#![warn(missing_docs)]

mod builder;
pub mod eom;
mod error;
pub mod generate;
pub mod symbolic;

pub use builder::{BuildError, Builder, upper_camel_case};
pub use eom::JacobianMode;
pub use error::CodegenError;
pub use generate::{FunctionStats, GeneratedCode, generate};
