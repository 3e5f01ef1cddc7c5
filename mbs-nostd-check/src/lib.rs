//! The pts2d model in a `#![no_std]` crate without `alloc`, as a controller board would use it:
//! `#[derive(Multibody)]` from mbs-runtime built without its `std` feature, evaluated through
//! the core trait [`FixedDynamics`] and the generated fixed-size functions.
//!
//! `cargo build -p mbs-nostd-check` builds this crate with mbs-runtime's core only (`.ci/run`
//! does, before the workspace tests); there the generated `Multibody` impl and
//! `Pts2dParameters::set` vanish (`mbs_runtime::std_only!`), and any use of `std` in the
//! generated code or in mbs-runtime's core would be a compile error. `tests/bit_for_bit.rs`
//! checks that these functions compute exactly the bits of the std build in `pts-model`.
#![no_std]

use mbs_runtime::{FixedDynamics, ParameterError};

/// The simplified planar PTS model of `MODEL.md` (f^b = 10, q = 4, f = 6, seven inputs, six
/// output components), generated from the same spec as `pts_model::Pts2d`.
#[derive(Clone, Copy, Debug, Default, mbs_runtime::Multibody)]
#[mbs(spec = "../pts-model/specs/pts2d.toml")]
pub struct Pts2d;

/// `M^b`, `k^b`, `q^b`, `c`, `C`, `γ` of the open loop at `(y^b, ẏ^b)` (m, rad; m/s, rad/s),
/// inputs `u` (N, N m) and time `t` (s), through the core trait.
#[must_use]
pub fn open_loop(
    model: &Pts2dModel,
    y: &[f64; 10],
    yd: &[f64; 10],
    u: &[f64; 7],
    t: f64,
) -> Pts2dEvaluation {
    let mut out = Pts2dEvaluation::ZERO;
    model.dynamics(y, yd, u, t, &mut out);
    out
}

/// The cabin's position (m), velocity (m/s) and acceleration (m/s²), world x and z, given the
/// accelerations `ÿ^b` (m/s², rad/s²).
#[must_use]
pub fn cabin_outputs(
    model: &Pts2dModel,
    y: &[f64; 10],
    yd: &[f64; 10],
    ydd: &[f64; 10],
) -> [f64; 6] {
    let mut out = [0.0; 6];
    model.output_values(y, yd, ydd, &mut out);
    out
}

/// The residual Jacobians (for an observer's linearization) and the potential energy (J).
#[must_use]
pub fn jacobians_and_energy(
    model: &Pts2dModel,
    y: &[f64; 10],
    yd: &[f64; 10],
    ydd: &[f64; 10],
    u: &[f64; 7],
) -> (Pts2dResidualJacobians, f64) {
    let mut jacobians = Pts2dResidualJacobians::ZERO;
    Pts2d::residual_jacobians(model.prepared(), y, yd, ydd, u, 0.0, &mut jacobians);
    (jacobians, Pts2d::potential_energy(model.prepared(), y))
}

/// Set a parameter with the core-only error (`try_set`; no `String`, no allocation).
///
/// # Errors
/// [`ParameterError::Unknown`] for a name the spec does not have,
/// [`ParameterError::Invalid`] for a value the model cannot run with (the parameters are then
/// unchanged).
pub fn set_parameter<'a>(
    model: &mut Pts2dModel,
    name: &'a str,
    value: f64,
) -> Result<(), ParameterError<'a>> {
    model.update_parameters(|p| p.try_set(name, value))
}
