//! Runtime for multibody models: the [`Multibody`] trait the generated code implements, loop
//! closure in minimal coordinates, integration, statics, linearization and modes, and a generic
//! (non-generated) solver that reads a spec at run time. Generated models also implement
//! [`FixedMultibody`] (arrays, sizes known at compile time), for the fixed-size loop closure
//! [`FixedPartitioning`] (module [`fixed`]).
//!
//! Units are SI throughout.
#![warn(missing_docs)]
// Numerical kernels index several buffers with one loop variable, as the formulas do.
#![allow(clippy::needless_range_loop)]
// `!(x > 0.0)` is deliberate: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod closed_loop;
pub mod csv;
mod dense;
pub mod error;
pub mod excitation;
pub mod fixed;
pub mod generic;
pub mod integrate;
pub mod linearize;
pub mod loop_closure;
pub mod math;
pub mod modal;
pub mod model;
pub mod multipliers;
pub mod names;
mod reduced;
pub mod run;
pub mod signals;
pub mod statics;
pub mod system;

pub use closed_loop::{ClosureOptions, Partitioning};
pub use csv::{csv_header, write_csv};
pub use error::{MatrixProblem, RuntimeError};
pub use excitation::{ConstantInputs, Excitation, Feedback, LinearFilter, Scenario, Signal};
pub use fixed::{FixedEvaluation, FixedMultibody, FixedPartitioning};
pub use generic::{GenericError, GenericModel};
pub use integrate::{
    DormandPrince, DormandPrinceOptions, IntegrationReport, IntegratorRun, Method, Observer,
    Radau5, Radau5Options, Rk4, Sdirk3, SdirkOptions, Statistics, StepHook, integrate_sampled,
    integrate_sampled_with_steps,
};
pub use linearize::{LinearModel, linearize};
pub use loop_closure::LoopClosure;
pub use modal::{
    Mode, ModeKind, NormalMode, describe_shape, eigenvalue_scale, mode_kind, modes, require_stable,
    shape_shares, undamped_modes,
};
pub use model::{
    Dimensions, Evaluation, ModelError, ModelNames, Multibody, ResidualJacobians, check_len,
    check_matrix,
};
pub use multipliers::MultiplierSystem;
pub use names::{
    ErrorNames, Units, coordinate_index, input_index, minimal_index, output_index,
    reference_minimal,
};
pub use run::{Run, apply_parameters, simulate_scenario, start_state};
pub use signals::{SignalExcitation, signal_value};
pub use statics::{Equilibrium, HoldingInputs, StaticsOptions, equilibrium, holding_inputs};
pub use system::{OdeSystem, PartitionedSystem};

/// `#[derive(Multibody)] #[mbs(spec = "specs/model.toml")]`: generate a model's equations of
/// motion at compile time (from `mbs-derive`; the trait and the derive share the name, as in
/// serde).
#[cfg(feature = "derive")]
pub use mbs_derive::Multibody;

/// The linear-algebra crate of the trait's buffers, re-exported so that generated code can
/// name `DMatrix` without its own dependency.
pub use nalgebra;
