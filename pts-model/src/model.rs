//! The PTS cabin model, generated at compile time from `specs/pts2d.toml` by
//! `#[derive(Multibody)]`: `Pts2d::mass_matrix`, `Pts2d::evaluate`, … (fixed-size arrays),
//! `Pts2dParameters` (Table 2 as `Default`), and `Pts2dModel`, which implements
//! `mbs_runtime::Multibody` for the simulation, statics and linearization.

use mbs_runtime::Multibody;

/// The simplified planar PTS model of `MODEL.md` (f^b = 10, q = 4, f = 6).
#[derive(Clone, Copy, Debug, Default, Multibody)]
#[mbs(spec = "specs/pts2d.toml")]
pub struct Pts2d;
