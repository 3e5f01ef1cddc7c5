//! The piecewise functions generated code calls for spec expressions with `sign`, `min`,
//! `max` and `smoothstep` (`mbs_codegen::symbolic::PIECEWISE_PATH` names this module).
//!
//! They are `mbs_spec::piecewise`, re-exported so that generated code, in-process symbolic
//! evaluation, the spec's own evaluation and the generic solver share one definition: every
//! one propagates NaN (unlike `f64::max`, which returns the other operand) and `sign(±0)` is 0
//! (unlike `f64::signum`). Their kinks and derivative conventions are documented there.

pub use mbs_spec::piecewise::{max, min, sign, smoothstep};
