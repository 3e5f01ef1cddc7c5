//! The detailed spatial PTS model of `MODEL3D.md` (the paper's Fig. 3): sledge on roller
//! guides, mounting frame on a six-direction bushing, cabin on four actuators (two pairs)
//! closing four loops. Generated at compile time from `specs/pts3d.toml` by
//! `#[derive(Multibody)]` (`Pts3d`, `Pts3dParameters`, `Pts3dModel`); the generic solver runs
//! the same spec ([`generic_model`]).
//!
//! - [`statics`]: the equilibrium inputs of the reference configuration (Eq. 4 generalised)
//!   and the holding thrust;
//! - [`modes`]: the modes about the equilibrium, each named by its main direction;
//! - [`reduction`]: the parameter and input mapping under which the planar model `pts2d` is
//!   the special case of this one.

pub mod modes;
pub mod reduction;
pub mod simulation;
pub mod statics;

use mbs_runtime::Multibody;
use mbs_runtime::generic::GenericModel;

use crate::error::PtsError;

/// The detailed spatial PTS model (f^b = 30, q = 12, f = 18, 18 inputs).
#[derive(Clone, Copy, Debug, Default, Multibody)]
#[mbs(spec = "specs/pts3d.toml")]
pub struct Pts3d;

/// The spec, embedded so that the binary runs from any directory.
pub const SPEC_SOURCE: &str = include_str!("../../specs/pts3d.toml");

/// The chapter-5 scenario in the reduction (stiff guides and travel loop), for `mbs simulate`.
pub const CHAPTER5_SCENARIO_SOURCE: &str = include_str!("../../specs/pts3d_chapter5.toml");

/// The checked spec of the spatial model.
pub fn spec() -> Result<mbs_spec::Model, PtsError> {
    mbs_spec::parse_str(SPEC_SOURCE, "specs/pts3d.toml").map_err(|d| PtsError::Spec(d.to_string()))
}

/// The generic solver on the embedded spec.
pub fn generic_model() -> Result<GenericModel, PtsError> {
    let model = spec()?;
    GenericModel::new(&model).map_err(|e| PtsError::Spec(e.to_string()))
}

/// Index of the model input called `name`.
pub fn input<M: Multibody + ?Sized>(model: &M, name: &str) -> Result<usize, PtsError> {
    crate::scenario::input_index(model, name)
}

/// Index of the first component (`_x`) of the spatial output `name` (`_y`, `_z` follow).
pub fn output3<M: Multibody + ?Sized>(model: &M, name: &str) -> Result<usize, PtsError> {
    let dims = model.dimensions();
    let names = [
        format!("{name}_x"),
        format!("{name}_y"),
        format!("{name}_z"),
    ];
    (0..dims.outputs)
        .find(|&i| i + 2 < dims.outputs && (0..3).all(|k| model.output_name(i + k) == names[k]))
        .ok_or_else(|| PtsError::Missing(format!("outputs `{name}_x`, `_y`, `_z`")))
}

/// A parameter value of `model`.
pub fn parameter<M: Multibody + ?Sized>(model: &M, name: &str) -> Result<f64, PtsError> {
    model
        .parameter(name)
        .ok_or_else(|| PtsError::Missing(format!("a parameter named `{name}`")))
}
