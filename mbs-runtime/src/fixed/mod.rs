//! Closed loops for models whose sizes are known at compile time (the generated code).
//!
//! [`crate::Partitioning`] serves every [`crate::Multibody`], including the generic solver, so
//! its sizes are run-time values and its model calls go through `DMatrix` buffers. A generated
//! model also knows `f^b`, `q` and the input count as constants and implements
//! [`FixedMultibody`] on plain arrays; [`FixedPartitioning`] runs the same coordinate
//! partitioning on stack arrays with those constants, so the compiler unrolls the small loops
//! and nothing is copied between the model and the runtime. Same formulas, same Newton
//! settings, same errors; results agree with [`crate::Partitioning`] to rounding (tested in
//! `tests/fixed_partitioning.rs`).
//!
//! Without the `std` feature only [`FixedEvaluation`] and the core trait [`FixedDynamics`]
//! are here (the closure needs `std` for its errors).
//!
//! ```
//! # use mbs_runtime::fixed::{FixedMultibody, FixedPartitioning};
//! # fn demo<M: FixedMultibody<10, 4, 7>>(model: &M) -> Result<(), mbs_runtime::RuntimeError> {
//! // pts2d: f^b = 10, f = 6, q = 4, seven inputs.
//! let mut closure = FixedPartitioning::<10, 6, 4, 7>::new(model)?;
//! let (y, yd, u) = ([0.0; 6], [0.0; 6], [0.0; 7]);
//! let mut ydd = [0.0; 6];
//! closure.accelerations(model, 0.0, &y, &yd, &u, &mut ydd)?;
//! # Ok(()) }
//! ```

#[cfg(feature = "std")]
mod dense;
mod dynamics;
mod model;
#[cfg(feature = "std")]
mod partitioning;

pub use dynamics::FixedDynamics;
pub use model::FixedEvaluation;
#[cfg(feature = "std")]
pub use model::FixedMultibody;
#[cfg(feature = "std")]
pub use partitioning::FixedPartitioning;
