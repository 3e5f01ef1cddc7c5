//! Active cabin damping of the PTS (issue 18): actuator dynamics as extra simulation states,
//! sampled cabin accelerometers, a discrete-time controller with zero-order hold run inside
//! the simulation, its design and analysis on the planar model linearized about Eq. 4, and
//! its runs on the nonlinear planar and spatial models.
//!
//! - [`actuator`]: force lag, saturation and rate limit of the two linear actuators,
//! - [`sensor`]: the accelerometers at the cabin CoG (sampling, optional seeded noise),
//! - [`state_space`]: discrete-time linear systems (the controllers' form),
//! - [`plant`]: an excitation plus the actuator states as one [`mbs_runtime::Excitation`], and
//!   where the planar actuators sit in a model (a pair each on the spatial model),
//! - [`cancellation`]: the 1 Hz force amplitudes the complete cancellation needs,
//! - [`design`]: the linearized design model (plant + actuators, ZOH) and the skyhook design,
//! - [`eigen`]: eigenvalues of badly scaled matrices (balancing, real Schur form),
//! - [`riccati`]: the discrete algebraic Riccati equation (structured doubling) and the LQR gain,
//! - [`headroom`]: the leak of the internal model near the actuator limits,
//! - [`lqg`]: the LQG controller with an internal model of the 1 Hz excitation,
//! - [`analysis`]: closed-loop poles and the loop-at-a-time margins at each actuator input,
//! - [`robustness`]: the run on a grid of masses and stiffnesses off their nominal values,
//! - [`simulation`]: the closed loop on the nonlinear planar or spatial model (chapter 5),
//! - [`ride`]: the closed loop on a ride of the spatial model, figures per axis,
//! - [`figure`]: the passive-vs-active figure.

pub mod actuator;
pub mod analysis;
pub mod cancellation;
pub mod design;
pub mod eigen;
pub mod figure;
pub mod headroom;
pub mod lqg;
pub mod plant;
pub mod riccati;
pub mod ride;
pub mod robustness;
pub mod sensor;
pub mod simulation;
pub mod state_space;
