//! `pts modes`: natural frequencies and damping ratios of the closed-loop model linearized
//! about its equilibrium under the Eq. 4 inputs, and `MODEL.md`'s rigid-rotation check of the
//! paper's "10 Hz".

use std::f64::consts::PI;

use mbs_runtime::{Mode, Multibody, linearize, modes};
use serde::Serialize;

use crate::error::PtsError;
use crate::scenario::eq4_inputs;
use crate::simulation::{eq4_equilibrium, output_index};

/// The modal report; its JSON is the output of `pts modes --json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModesReport {
    /// Undamped natural frequencies `|λ|/2π` (Hz), lowest first (one per conjugate pair or
    /// real eigenvalue).
    pub frequencies_hz: Vec<f64>,
    /// Damping ratios `−Re λ / |λ|`, in the same order.
    pub damping_ratios: Vec<f64>,
    /// Damped frequencies `Im λ / 2π` (Hz), in the same order (zero for real eigenvalues).
    pub damped_frequencies_hz: Vec<f64>,
    /// Cabin and frame as one rigid body rotating about `B_s` on `k_βB`:
    /// `√(k_βB / I_O) / 2π` (Hz).
    pub rigid_rotation_hz: f64,
    /// `I_O = I_c + m_c |C_c|² + I_b + m_b |C_b|²` (kg m²).
    pub rigid_rotation_inertia: f64,
}

/// A model parameter that the rigid-rotation check needs.
fn parameter<M: Multibody + ?Sized>(model: &M, name: &str) -> Result<f64, PtsError> {
    model
        .parameter(name)
        .ok_or_else(|| PtsError::Missing(format!("a parameter named `{name}`")))
}

/// `(I_O, f)` of the rigid rotation about `B_s` = `O`: the cabin CoG `C_c` taken from the
/// model's `cabin_position` output at the reference configuration, `C_b` from the frame's
/// parameters `x_Cb`, `z_Cb` (its position relative to `B_s`).
pub fn rigid_rotation<M: Multibody + ?Sized>(model: &M) -> Result<(f64, f64), PtsError> {
    let dims = model.dimensions();
    let mut y = vec![0.0; dims.open_coordinates];
    model.reference_coordinates(&mut y)?;
    let zero = vec![0.0; dims.open_coordinates];
    let mut out = vec![0.0; dims.outputs];
    model.outputs(&y, &zero, &zero, &mut out)?;
    let p = output_index(model, "cabin_position")?;
    let cabin = out[p].powi(2) + out[p + 1].powi(2);
    let frame = parameter(model, "x_Cb")?.powi(2) + parameter(model, "z_Cb")?.powi(2);
    let inertia = parameter(model, "I_c")?
        + parameter(model, "m_c")? * cabin
        + parameter(model, "I_b")?
        + parameter(model, "m_b")? * frame;
    let frequency = (parameter(model, "k_betaB")? / inertia).sqrt() / (2.0 * PI);
    Ok((inertia, frequency))
}

/// The modes of `model` about the Eq. 4 equilibrium (with the full mode data).
pub fn closed_loop_modes<M: Multibody + ?Sized>(model: &M) -> Result<Vec<Mode>, PtsError> {
    let u = eq4_inputs(model)?;
    let at_rest = eq4_equilibrium(model)?;
    let linear = linearize(model, &at_rest.minimal, &u, &[], &[])?;
    Ok(modes(&linear.a)?)
}

/// The report for `model`.
pub fn modes_report<M: Multibody + ?Sized>(model: &M) -> Result<ModesReport, PtsError> {
    let all = closed_loop_modes(model)?;
    let (rigid_rotation_inertia, rigid_rotation_hz) = rigid_rotation(model)?;
    Ok(ModesReport {
        frequencies_hz: all.iter().map(|m| m.frequency_hz).collect(),
        damping_ratios: all.iter().map(|m| m.damping_ratio).collect(),
        damped_frequencies_hz: all.iter().map(|m| m.damped_frequency_hz).collect(),
        rigid_rotation_hz,
        rigid_rotation_inertia,
    })
}

/// The report as text.
pub fn render(report: &ModesReport) -> String {
    let mut text = String::from(
        "Closed-loop modes about the Eq. 4 equilibrium\n\
         mode  f_n [Hz]     zeta       f_d [Hz]\n",
    );
    for (i, ((f, z), d)) in report
        .frequencies_hz
        .iter()
        .zip(&report.damping_ratios)
        .zip(&report.damped_frequencies_hz)
        .enumerate()
    {
        text += &format!("{:<5} {f:<12.4} {z:<10.4} {d:.4}\n", i + 1);
    }
    text += &format!(
        "\nRigid rotation about B_s (MODEL.md): I_O = {:.1} kg m², sqrt(k_betaB / I_O) / 2π = {:.3} Hz\n",
        report.rigid_rotation_inertia, report.rigid_rotation_hz
    );
    text
}
