//! The PTS cabin model, generated at compile time from `specs/pts2d.toml` by
//! `#[derive(Multibody)]`: `Pts2d::mass_matrix`, `Pts2d::evaluate`, … (fixed-size arrays),
//! `Pts2dParameters` (Table 2 as `Default`), and `Pts2dModel`, which implements
//! `mbs_runtime::Multibody` for the simulation, statics and linearization.

use mbs_runtime::Multibody;

/// The simplified planar PTS model of `MODEL.md` (f^b = 10, q = 4, f = 6).
#[derive(Clone, Copy, Debug, Default, Multibody)]
#[mbs(spec = "specs/pts2d.toml")]
pub struct Pts2d;

/// The fixed-size loop closure of the generated model (`f^b = 10`, `f = 6`, `q = 4`, seven
/// inputs): what `pts simulate` and `pts bench` close the loops with on the generated solver.
pub type FixedClosure = mbs_runtime::FixedPartitioning<
    { Pts2d::OPEN_COORDINATES },
    { Pts2d::MINIMAL_COORDINATES },
    { Pts2d::CONSTRAINTS },
    { Pts2d::INPUTS },
>;
