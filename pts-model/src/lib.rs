//! The rope-free lift (PTS) cabin model of Missler et al., simplified to the plane as
//! `../shared/MODEL.md` makes explicit: spec, generated equations of motion, scenario,
//! figures, and the `pts` CLI.
#![warn(missing_docs)]

pub mod bench;
pub mod model;
pub mod plot;
pub mod summary;
