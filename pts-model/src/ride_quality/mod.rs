//! Ride quality as lift engineers report it (ISO 18738-1): the cabin acceleration
//! frequency-weighted per axis with the ISO 2631-1 / ISO 8041 weightings (W_d horizontal,
//! W_k vertical), then the maximum and the A95 peak-to-peak value of each weighted signal.
//!
//! It lives in `pts-model`, not `mbs-runtime`: it is a comfort evaluation of sampled cabin
//! accelerations for a lift, not part of simulating a multibody system.
//!
//! - [`weighting`]: the filters (transfer functions and their digital form),
//! - [`peak_to_peak`]: half-cycle peaks, peak-to-peak values, maximum and A95,
//! - [`iso18738`]: the per-axis figures of a scenario run.

pub mod iso18738;
pub mod peak_to_peak;
pub mod weighting;

pub use iso18738::{AxisRideQuality, RideQuality};
pub use peak_to_peak::{PeakToPeak, peak_to_peak};
pub use weighting::{DigitalWeighting, Weighting};
