//! Runtime for multibody models: the [`Multibody`] trait the generated code implements, loop
//! closure in minimal coordinates, integration, statics, linearization and modes, and a generic
//! (non-generated) solver that reads a spec at run time. Generated models also implement
//! [`FixedMultibody`] (arrays, sizes known at compile time), for the fixed-size loop closure
//! [`FixedPartitioning`] (module [`fixed`]).
//!
//! Units are SI throughout.
//!
//! # Features and `no_std`
//! - `std` (default): everything above. Without it the crate is `#![no_std]` and holds only
//!   what a generated model needs on a microcontroller, without allocation: [`math`] (the
//!   elementary functions of the generated code, from `libm`, the same in both builds, so the
//!   numbers agree bit for bit), [`FixedEvaluation`], the core trait [`FixedDynamics`],
//!   [`ParameterProblem`] / [`ParameterError`] and [`nalgebra`] (fixed sizes only). The
//!   generated items that need `std` (the [`Multibody`] impl, `…Parameters::set`) are wrapped in
//!   [`std_only!`] and vanish.
//! - `derive` (default): re-export `#[derive(Multibody)]`.
//!
//! ```toml
//! # a firmware crate
//! mbs-runtime = { version = "0.1", default-features = false, features = ["derive"] }
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]
// Numerical kernels index several buffers with one loop variable, as the formulas do.
#![allow(clippy::needless_range_loop)]
// `!(x > 0.0)` is deliberate: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

#[cfg(feature = "std")]
mod assembly_branch;
#[cfg(feature = "std")]
pub mod closed_loop;
#[cfg(feature = "std")]
pub mod consistent_start;
#[cfg(feature = "std")]
pub mod csv;
#[cfg(feature = "std")]
mod dense;
#[cfg(feature = "std")]
pub mod error;
#[cfg(feature = "std")]
pub mod excitation;
pub mod fixed;
#[cfg(feature = "std")]
pub mod generic;
#[cfg(feature = "std")]
pub mod integrate;
#[cfg(feature = "std")]
pub mod linearize;
#[cfg(feature = "std")]
pub mod loop_closure;
pub mod math;
#[cfg(feature = "std")]
pub mod modal;
#[cfg(feature = "std")]
pub mod model;
#[cfg(feature = "std")]
pub mod multipliers;
#[cfg(feature = "std")]
pub mod names;
mod parameter_problem;
#[cfg(feature = "std")]
pub mod partition_choice;
pub mod piecewise;
#[cfg(feature = "std")]
mod reduced;
#[cfg(feature = "std")]
pub mod repartition;
#[cfg(feature = "std")]
pub mod run;
#[cfg(feature = "std")]
pub mod signals;
#[cfg(feature = "std")]
pub mod statics;
#[cfg(feature = "std")]
pub mod system;

#[cfg(feature = "std")]
pub use closed_loop::{ClosureOptions, Partitioning, figure_length, figure_scales, length_scale};
#[cfg(feature = "std")]
pub use consistent_start::{
    ConsistentStart, START_TOLERANCE, check_open_start, check_open_start_with_inputs,
    consistent_start, consistent_start_with_inputs,
};
#[cfg(feature = "std")]
pub use csv::{csv_header, write_csv};
#[cfg(feature = "std")]
pub use error::{ClosureKind, CollapseCause, DegeneratePartition, MatrixProblem, RuntimeError};
#[cfg(feature = "std")]
pub use excitation::{ConstantInputs, Excitation, Feedback, LinearFilter, Scenario, Signal};
pub use fixed::{FixedDynamics, FixedEvaluation};
#[cfg(feature = "std")]
pub use fixed::{FixedMultibody, FixedPartitioning};
#[cfg(feature = "std")]
pub use generic::{GenericError, GenericModel};
#[cfg(feature = "std")]
pub use integrate::{
    AUTO_DOP853_STABILITY, AUTO_DOP853_UP_TO_RTOL, Dop853, Dop853Options, DormandPrince,
    DormandPrinceOptions, IntegrationReport, IntegratorRun, Method, Observer, Radau5,
    Radau5Options, Rk4, Sdirk3, SdirkOptions, Statistics, StepHook, auto_explicit_method,
    integrate_sampled, integrate_sampled_with_steps,
};
#[cfg(feature = "std")]
pub use linearize::{LinearModel, linearize};
#[cfg(feature = "std")]
pub use loop_closure::LoopClosure;
#[cfg(feature = "std")]
pub use modal::{
    Mode, ModeKind, NormalMode, describe_shape, eigenvalue_scale, mode_kind, modes, require_stable,
    shape_shares, undamped_modes,
};
#[cfg(feature = "std")]
pub use model::{
    Dimensions, Evaluation, ModelError, ModelNames, Multibody, ResidualJacobians, check_len,
    check_matrix,
};
#[cfg(feature = "std")]
pub use multipliers::MultiplierSystem;
#[cfg(feature = "std")]
pub use names::{
    ErrorNames, Units, coordinate_index, input_index, minimal_index, output_index,
    reference_minimal,
};
pub use parameter_problem::{ParameterError, ParameterProblem};
#[cfg(feature = "std")]
pub use partition_choice::{PartitionChoice, choose_partition, choose_partition_for};
#[cfg(feature = "std")]
pub use repartition::{
    REPARTITION_THRESHOLD, Repartition, RepartitionOptions, RepartitionedRun, Stretch,
    integrate_repartitioned,
};
#[cfg(feature = "std")]
pub use run::{
    FinalState, Integration, Run, Sample, apply_parameters, integrator_name, observe_scenario,
    simulate_scenario, simulate_scenario_to_end, start_state,
};
#[cfg(feature = "std")]
pub use signals::{SignalExcitation, signal_value};
#[cfg(feature = "std")]
pub use statics::{Equilibrium, HoldingInputs, StaticsOptions, equilibrium, holding_inputs};
#[cfg(feature = "std")]
pub use system::{
    INPUT_FIXED_POINT_ITERATIONS, INPUT_FIXED_POINT_TOLERANCE, OdeSystem, PartitionedSystem,
};

/// `#[derive(Multibody)] #[mbs(spec = "specs/model.toml")]`: generate a model's equations of
/// motion at compile time (from `mbs-derive`; the trait and the derive share the name, as in
/// serde).
#[cfg(feature = "derive")]
pub use mbs_derive::Multibody;

/// The linear-algebra crate of the trait's buffers, re-exported so that generated code can
/// name `DMatrix` without its own dependency.
pub use nalgebra;

/// The items of generated code that need `std` (the `Multibody` impl, `…Parameters::set`),
/// kept as they are when this crate is built with its `std` feature and dropped without it, so
/// the same generated source builds in a `#![no_std]` crate. (A `cfg` in the generated code
/// would test the *user's* features, not this crate's.)
#[cfg(feature = "std")]
#[macro_export]
macro_rules! std_only {
    ($($item:item)*) => {
        $($item)*
    };
}

/// The items of generated code that need `std` (the `Multibody` impl, `…Parameters::set`),
/// kept as they are when this crate is built with its `std` feature and dropped without it, so
/// the same generated source builds in a `#![no_std]` crate. (A `cfg` in the generated code
/// would test the *user's* features, not this crate's.)
#[cfg(not(feature = "std"))]
#[macro_export]
macro_rules! std_only {
    ($($item:item)*) => {};
}
