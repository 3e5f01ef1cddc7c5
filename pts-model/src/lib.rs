//! The rope-free lift (PTS) cabin model of Missler et al.: its spec, generated equations of
//! motion, and scenario.
#![warn(missing_docs)]

pub mod model;
