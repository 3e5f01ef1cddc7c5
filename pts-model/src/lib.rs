//! The rope-free lift (PTS) cabin model of Missler et al., simplified to the plane as
//! `../shared/MODEL.md` makes explicit: spec, scenario, figures, and the `pts` CLI.
//!
//! The library is generic over [`mbs_runtime::Multibody`]: the same simulation, statics and
//! modal analysis run on the generated model and on the generic solver.
#![warn(missing_docs)]

pub mod bench;
pub mod cli;
pub mod commands;
pub mod control;
pub mod csv;
pub mod error;
pub mod model;
pub mod model3d;
pub mod modes;
pub mod paper;
pub mod plot;
pub mod results;
pub mod ride;
pub mod ride_quality;
pub mod scenario;
pub mod simulation;
pub mod solver;
pub mod statics;
pub mod summary;
pub mod work_precision;

pub use error::PtsError;
