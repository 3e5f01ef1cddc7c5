//! Build-time code generation for multibody systems: a hand-written symbolic engine
//! (hash-consed expression DAG, simplification, differentiation, common-subexpression
//! elimination), the derivation of the equations of motion from a checked
//! [`mbs_spec::Model`], and emission of flat, allocation-free Rust.
#![warn(missing_docs)]
pub mod symbolic;
