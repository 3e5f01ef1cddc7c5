//! Statics of the spatial model: the inputs that hold the reference configuration of the frame
//! and the cabin (Eq. 4 generalised to the four actuators and the six bushing directions) and
//! the linear motor's holding thrust.
//!
//! The sledge's own five guided directions are not held by any input: its guides carry the
//! moments of the hanging frame and cabin by deflecting, so the reference configuration is not
//! an equilibrium of the sledge. The equilibrium inputs are therefore defined by the reduced
//! equations of the frame, the cabin and the sledge's travel `z_s` only: with `y^b` at the
//! reference, at rest, `R = Jᵀ (q^b(u) − k^b) = 0` on those 13 rows, where `J` maps the
//! minimal velocities to the open-loop ones (`C J = 0`). `R` is affine in `u`; the 11 inputs
//! `F_A1a…F_A2b`, `F_b`, `T_b`, `F_m` solve it by least squares with minimum norm (the four
//! actuators hold the cabin's three vertical equations, so their split is the minimum-norm one).

use mbs_runtime::{Evaluation, Multibody};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::error::PtsError;

use super::input;

/// The inputs solved for, in this order.
pub const HOLDING_INPUTS: [&str; 11] = [
    "F_A1a", "F_A1b", "F_A2a", "F_A2b", "F_bx", "F_by", "F_bz", "T_bx", "T_b", "T_bz", "F_m",
];

/// The minimal coordinates whose equations the holding inputs satisfy.
pub const HELD_COORDINATES: [&str; 13] = [
    "z_s", "x_b", "y_b", "z_b", "alpha_b", "beta_b", "gamma_b", "x_c", "y_c", "z_c", "alpha_c",
    "beta_c", "gamma_c",
];

/// The equilibrium inputs of the reference configuration.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HoldingInputs3d {
    /// `(name, value)` per input of [`HOLDING_INPUTS`] (N or N m).
    pub inputs: Vec<(String, f64)>,
    /// `max |R|` left on the held rows (N or N m): zero to rounding when the inputs hold the
    /// configuration.
    pub residual: f64,
}

impl HoldingInputs3d {
    /// The value of input `name` (N or N m), if it is one of [`HOLDING_INPUTS`].
    pub fn get(&self, name: &str) -> Option<f64> {
        self.inputs.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }
}

/// The reduced generalised forces `Jᵀ (q^b − k^b)` at rest at open-loop `y`, inputs `u`.
fn reduced_forces<M: Multibody + ?Sized>(
    model: &M,
    y: &[f64],
    u: &[f64],
    minimal: &[usize],
    dependent: &[usize],
) -> Result<DVector<f64>, PtsError> {
    let dims = model.dimensions();
    let mut out = Evaluation::new(dims);
    let zero = vec![0.0; dims.open_coordinates];
    model.evaluate(y, &zero, u, 0.0, &mut out)?;
    let generalised = &out.q - &out.k;
    let c = &out.closing_jacobian;
    let cd = DMatrix::from_fn(dims.constraints, dependent.len(), |i, j| {
        c[(i, dependent[j])]
    });
    let cm = DMatrix::from_fn(dims.constraints, minimal.len(), |i, j| c[(i, minimal[j])]);
    let lu = cd.lu();
    let dependent_map = lu
        .solve(&(-cm))
        .ok_or_else(|| PtsError::Missing("a regular closing Jacobian at the reference".into()))?;
    // Jᵀ R^b = R_minimal + (∂y_d/∂y_m)ᵀ R_dependent
    let rm = DVector::from_fn(minimal.len(), |i, _| generalised[minimal[i]]);
    let rd = DVector::from_fn(dependent.len(), |i, _| generalised[dependent[i]]);
    Ok(rm + dependent_map.transpose() * rd)
}

/// The inputs of [`HOLDING_INPUTS`] that hold the reference configuration (the others zero).
pub fn holding_inputs<M: Multibody + ?Sized>(model: &M) -> Result<HoldingInputs3d, PtsError> {
    let dims = model.dimensions();
    let mut y = vec![0.0; dims.open_coordinates];
    model.reference_coordinates(&mut y)?;
    let minimal: Vec<usize> = (0..dims.open_coordinates)
        .filter(|&i| model.is_minimal(i))
        .collect();
    let dependent: Vec<usize> = (0..dims.open_coordinates)
        .filter(|&i| !model.is_minimal(i))
        .collect();
    let rows: Vec<usize> = HELD_COORDINATES
        .iter()
        .map(|name| {
            minimal
                .iter()
                .position(|&i| model.coordinate_name(i) == *name)
                .ok_or_else(|| PtsError::Missing(format!("a minimal coordinate `{name}`")))
        })
        .collect::<Result<_, _>>()?;
    let columns: Vec<usize> = HOLDING_INPUTS
        .iter()
        .map(|name| input(model, name))
        .collect::<Result<_, _>>()?;
    let zero_u = vec![0.0; dims.inputs];
    let r0 = reduced_forces(model, &y, &zero_u, &minimal, &dependent)?;
    // R is affine in u (every load is linear in its inputs): column j of ∂R/∂u is R(e_j) − R(0).
    let mut b = DMatrix::zeros(rows.len(), columns.len());
    for (j, &col) in columns.iter().enumerate() {
        let mut u = zero_u.clone();
        u[col] = 1.0;
        let r = reduced_forces(model, &y, &u, &minimal, &dependent)?;
        for (i, &row) in rows.iter().enumerate() {
            b[(i, j)] = r[row] - r0[row];
        }
    }
    let rhs = DVector::from_fn(rows.len(), |i, _| -r0[rows[i]]);
    let svd = b.clone().svd(true, true);
    let eps = 1e-12 * svd.singular_values.max();
    let solution = svd
        .solve(&rhs, eps)
        .map_err(|m| PtsError::Missing(format!("a least-squares solution ({m})")))?;
    let mut u = zero_u;
    for (j, &col) in columns.iter().enumerate() {
        u[col] = solution[j];
    }
    let r = reduced_forces(model, &y, &u, &minimal, &dependent)?;
    let residual = rows.iter().fold(0.0_f64, |m, &i| m.max(r[i].abs()));
    Ok(HoldingInputs3d {
        inputs: HOLDING_INPUTS
            .iter()
            .zip(solution.iter())
            .map(|(n, v)| ((*n).to_owned(), *v))
            .collect(),
        residual,
    })
}

/// The total weight `(m_s + m_b + m_c + 2 m_A) g` (N): what the motor must hold at rest.
pub fn total_weight<M: Multibody + ?Sized>(model: &M) -> Result<f64, PtsError> {
    let p = |n: &str| super::parameter(model, n);
    Ok((p("m_s")? + p("m_b")? + p("m_c")? + 2.0 * p("m_A")?) * p("g")?)
}

/// The report as text.
pub fn render(report: &HoldingInputs3d) -> String {
    let mut text =
        String::from("Inputs holding the reference configuration of frame and cabin (pts3d)\n");
    for (name, value) in &report.inputs {
        text += &format!("{name:<6} = {value:>14.4}\n");
    }
    text += &format!("residual max |R| = {:.3e} (N or N m)\n", report.residual);
    text
}

/// All inputs of `model` with the [`holding_inputs`] set and the others zero (N, N m, m, m/s).
pub fn holding_input_vector<M: Multibody + ?Sized>(model: &M) -> Result<Vec<f64>, PtsError> {
    let held = holding_inputs(model)?;
    let mut u = vec![0.0; model.dimensions().inputs];
    for (name, value) in &held.inputs {
        u[input(model, name)?] = *value;
    }
    Ok(u)
}
