//! Modes of the spatial model about an equilibrium, each named by its main direction (the
//! minimal coordinate with the largest share of the mode's kinetic energy: x, y, z, roll,
//! pitch, yaw of the sledge, the frame or the cabin).
//!
//! # Conditioning
//! The state matrix `A = [[0, I], [−M⁻¹K, −M⁻¹D]]` of a model with practically rigid guides has
//! `‖A‖ ≈ ω_max²` (≈ 4e12 s⁻² at `k_G = 1e14 N/m`), and a Schur decomposition perturbs every
//! eigenvalue by about `ε ‖A‖` ≈ 1e-3 1/s: 1e-5 relative on a 20 Hz mode. The similarity
//! `S⁻¹ A S`, `S = diag(I, s I)` with `s = √‖M⁻¹K‖`, has the same eigenvalues and position
//! shapes but `‖S⁻¹ A S‖ ≈ ω_max` (≈ 2e6 1/s), so the error drops to ≈ 1e-10 relative
//! (`mbs_runtime::modes` does no balancing of its own).

use mbs_runtime::{Mode, Multibody, StaticsOptions, equilibrium, linearize, modes};
use nalgebra::DMatrix;
use serde::Serialize;

use crate::error::PtsError;

/// One mode of the spatial model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NamedMode {
    /// The eigenvalue `[Re λ, Im λ]` (1/s), `Im λ ≥ 0`.
    pub eigenvalue: [f64; 2],
    /// Undamped natural frequency `|λ|/2π` (Hz).
    pub frequency_hz: f64,
    /// Damping ratio `−Re λ/|λ|`.
    pub damping_ratio: f64,
    /// Main direction, e.g. `pitch of cabin`.
    pub direction: String,
    /// Share of the kinetic energy in the main direction's coordinate (0…1).
    pub share: f64,
    /// Share of the kinetic energy in the in-plane coordinates (x, z, pitch of every body).
    pub in_plane_share: f64,
}

/// Human name of a minimal coordinate of `pts3d`: `x_c` → `x of cabin`, `alpha_b` → `roll of
/// frame`.
pub fn direction_name(coordinate: &str) -> String {
    let (axis, body) = coordinate.split_once('_').unwrap_or((coordinate, ""));
    let axis = match axis {
        "alpha" => "roll",
        "beta" => "pitch",
        "gamma" => "yaw",
        other => other,
    };
    let body = match body {
        "s" => "sledge",
        "b" => "frame",
        "c" => "cabin",
        other => other,
    };
    format!("{axis} of {body}")
}

/// Whether a minimal coordinate moves in the x–z plane (x, z, pitch).
pub fn is_in_plane(coordinate: &str) -> bool {
    coordinate.starts_with("x_") || coordinate.starts_with("z_") || coordinate.starts_with("beta_")
}

/// The modes of `model` linearized about its equilibrium under inputs `u` (the reference
/// configuration as the Newton guess), computed on the scaled state matrix (module docs).
pub fn modes_about<M: Multibody + ?Sized>(
    model: &M,
    u: &[f64],
) -> Result<(Vec<Mode>, DMatrix<f64>), PtsError> {
    let guess = crate::simulation::reference_minimal(model)?;
    let rest = equilibrium(model, u, &guess, StaticsOptions::default())?;
    let linear = linearize(model, &rest.minimal, u, &[], &[])?;
    let a = &linear.a;
    let f = a.nrows() / 2;
    let stiffness_block = a.view((f, 0), (f, f)).amax();
    let s = stiffness_block.sqrt().max(1.0);
    let scaled = DMatrix::from_fn(2 * f, 2 * f, |i, j| {
        let v = a[(i, j)];
        match (i < f, j < f) {
            (true, false) => v * s,
            (false, true) => v / s,
            _ => v,
        }
    });
    Ok((modes(&scaled)?, linear.mass))
}

/// [`modes_about`] with each mode named by its main direction.
pub fn named_modes<M: Multibody + ?Sized>(
    model: &M,
    u: &[f64],
) -> Result<Vec<NamedMode>, PtsError> {
    let (all, mass) = modes_about(model, u)?;
    let names: Vec<String> = (0..model.dimensions().open_coordinates)
        .filter(|&i| model.is_minimal(i))
        .map(|i| model.coordinate_name(i).to_owned())
        .collect();
    Ok(all
        .iter()
        .map(|mode| {
            let shares = energy_shares(&mode.shape, &mass);
            let (best, share) =
                shares
                    .iter()
                    .copied()
                    .enumerate()
                    .fold(
                        (0, f64::NEG_INFINITY),
                        |b, (i, v)| if v > b.1 { (i, v) } else { b },
                    );
            let in_plane_share = shares
                .iter()
                .zip(&names)
                .filter(|(_, n)| is_in_plane(n))
                .map(|(v, _)| v)
                .sum();
            NamedMode {
                eigenvalue: [mode.eigenvalue.re, mode.eigenvalue.im],
                frequency_hz: mode.frequency_hz,
                damping_ratio: mode.damping_ratio,
                direction: direction_name(&names[best]),
                share,
                in_plane_share,
            }
        })
        .collect())
}

/// Kinetic-energy shares `Re(v̄_i (M v)_i) / (v^H M v)` of a mode shape `v` (they add up to 1).
pub fn energy_shares(
    shape: &nalgebra::DVector<nalgebra::Complex<f64>>,
    mass: &DMatrix<f64>,
) -> Vec<f64> {
    let n = shape.len();
    let mv: Vec<nalgebra::Complex<f64>> = (0..n)
        .map(|i| (0..n).map(|j| shape[j] * mass[(i, j)]).sum())
        .collect();
    let parts: Vec<f64> = (0..n).map(|i| (shape[i].conj() * mv[i]).re).collect();
    let total: f64 = parts.iter().sum();
    parts.iter().map(|p| p / total).collect()
}

/// The modes as text.
pub fn render(modes: &[NamedMode]) -> String {
    let mut text = String::from(
        "Modes of pts3d about the equilibrium\n\
         mode  f_n [Hz]       zeta      main direction (share of kinetic energy)\n",
    );
    for (i, m) in modes.iter().enumerate() {
        text += &format!(
            "{:<5} {:<14.6} {:<9.5} {} ({:.1} %)\n",
            i + 1,
            m.frequency_hz,
            m.damping_ratio,
            m.direction,
            100.0 * m.share
        );
    }
    text
}
