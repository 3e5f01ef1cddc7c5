//! Whole rides of the spatial model (`pts ride --model 3d`): the sledge driven by the linear
//! motor along a jerk-limited travel profile ([`profile`]) by feedforward thrust and the travel
//! position loop of `pts3d.toml`, over rails with waviness and joints (the spec's rail
//! parameters, functions of the travel position), with the motor's force ripple.
//!
//! - [`profile`]: the seven-segment jerk-limited profile;
//! - [`inputs`]: the ride's inputs as an `Excitation`;
//! - [`run`]: the integration, the samples and the comfort figures per axis;
//! - [`step_figures`]: those figures from every accepted integrator step.

pub mod inputs;
pub mod profile;
pub mod run;
pub mod step_figures;
