//! The mapping under which the planar model `pts2d` is the special case of `pts3d`
//! (`MODEL3D.md`, "The planar model as a special case"):
//!
//! - parameters symmetric about the x–z plane (the spec's defaults are);
//! - the sledge held: guides and travel loop practically rigid ([`hold_sledge`]), so that the
//!   sledge seat `S_b` stays at the world origin `O`, where the planar bushing is anchored;
//! - each planar actuator input split evenly over its pair, the virtual inputs and the
//!   disturbances passed on unchanged, the motor thrust at the holding value
//!   ([`inputs_from_planar`]).
//!
//! # The stiffness bound
//! A guide of stiffness `k_G` in series with a bushing direction of stiffness `k_B` gives the
//! frame the stiffness `k_B k_G/(k_B + k_G)`: relative error `≈ k_B/k_G` in the stiffness and
//! `≈ k_B/(2 k_G)` in a frequency. The worst case is the pitch: `k_βB = 7.74e6 N m/rad` in
//! series with the guides' `4 k_Gx h_G² = 3.24 k_Gx` m² — at `k_G = 1e14 N/m` the bound is
//! 2.4e-8, and 1e6/(4e14) = 2.5e-9 for the x direction and the travel loop: far below the
//! 1e-6 the checks ask for. Stiffer is not better: the sledge's modes (≈ 1e5 Hz here) make the
//! state matrix ill-conditioned (see `modes`) and the integration stiff.

use mbs_runtime::Multibody;

use crate::error::PtsError;

use super::{input, statics::total_weight};

/// Guide and travel-loop stiffness of the reduction (N/m).
pub const RIGID_GUIDE_STIFFNESS: f64 = 1e14;

/// Make the sledge's guides and travel loop practically rigid ([`RIGID_GUIDE_STIFFNESS`]; the
/// dampers keep the project's `d = √k`).
pub fn hold_sledge<M: Multibody + ?Sized>(model: &mut M) -> Result<(), PtsError> {
    let k = RIGID_GUIDE_STIFFNESS;
    for (name, value) in [
        ("k_Gx", k),
        ("k_Gy", k),
        ("d_Gx", k.sqrt()),
        ("d_Gy", k.sqrt()),
        ("k_m", k),
        ("d_m", k.sqrt()),
    ] {
        model.set_parameter(name, value)?;
    }
    Ok(())
}

/// The spatial inputs for planar inputs `planar` (by name: `F_A1`, `F_A2`, `F_bx`, `F_bz`,
/// `T_b`, `F_dx`, `T_d`): `F_Aia = F_Aib = F_Ai/2`, the others unchanged, the out-of-plane ones
/// zero, `F_m` the total weight (what holds the sledge at rest), `z_ref = v_ref = 0`.
pub fn inputs_from_planar<M: Multibody + ?Sized>(
    model: &M,
    planar: &[(&str, f64)],
) -> Result<Vec<f64>, PtsError> {
    let mut u = vec![0.0; model.dimensions().inputs];
    for &(name, value) in planar {
        match name {
            "F_A1" | "F_A2" => {
                u[input(model, &format!("{name}a"))?] = value / 2.0;
                u[input(model, &format!("{name}b"))?] = value / 2.0;
            }
            "F_bx" | "F_bz" | "T_b" | "F_dx" | "T_d" => u[input(model, name)?] = value,
            other => {
                return Err(PtsError::Usage(format!(
                    "`{other}` is not an input of the planar model"
                )));
            }
        }
    }
    u[input(model, "F_m")?] = total_weight(model)?;
    Ok(u)
}
