//! `pts equilibrium`: the inputs that hold the reference configuration (`MODEL.md`'s check of
//! Eq. 4), beside the paper's rounded values, and where the paper's rounded inputs let the
//! model come to rest.

use mbs_runtime::{Multibody, StaticsOptions, holding_inputs};
use serde::Serialize;

use crate::error::PtsError;
use crate::scenario::{eq4_inputs, input_index};
use crate::simulation::{eq4_equilibrium, reference_minimal};

/// The inputs solved for by `pts equilibrium`, in the order of the report.
pub const HELD_INPUTS: [&str; 5] = ["F_A1", "F_A2", "F_bx", "F_bz", "T_b"];

/// The equilibrium report; its JSON is the output of `pts equilibrium --json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct EquilibriumReport {
    /// Exact holding input `F_A1` (N).
    pub F_A1: f64,
    /// Exact holding input `F_A2` (N).
    pub F_A2: f64,
    /// Exact holding input `F_bx` (N).
    pub F_bx: f64,
    /// Exact holding input `F_bz` (N).
    pub F_bz: f64,
    /// Exact holding input `T_b` (N m).
    pub T_b: f64,
    /// Static offset of the minimal coordinates from the reference under the paper's rounded
    /// inputs (m, rad), in the order of `coordinates`.
    pub offset: Vec<f64>,
    /// Names of the minimal coordinates.
    pub coordinates: Vec<String>,
    /// The paper's Eq. 4 values of `F_A1, F_A2, F_bx, F_bz, T_b` (N, N m).
    pub paper: [f64; 5],
    /// Residual of the holding inputs, `max |Jᵀ(k − q)|` (N or N m).
    pub holding_residual: f64,
    /// Residual of the equilibrium under the paper's inputs (N or N m).
    pub equilibrium_residual: f64,
}

impl EquilibriumReport {
    /// The exact holding inputs in the order of [`HELD_INPUTS`].
    pub fn holding(&self) -> [f64; 5] {
        [self.F_A1, self.F_A2, self.F_bx, self.F_bz, self.T_b]
    }
}

/// Solve both statics problems on `model`.
pub fn equilibrium_report<M: Multibody + ?Sized>(model: &M) -> Result<EquilibriumReport, PtsError> {
    let paper_inputs = eq4_inputs(model)?;
    let free: Vec<usize> = HELD_INPUTS
        .iter()
        .map(|name| input_index(model, name))
        .collect::<Result<_, _>>()?;
    let reference = reference_minimal(model)?;
    let held = holding_inputs(
        model,
        &reference,
        &paper_inputs,
        &free,
        StaticsOptions::default(),
    )?;
    let at_rest = eq4_equilibrium(model)?;
    let value = |k: usize| held.inputs[free[k]];
    let coordinates = (0..model.dimensions().open_coordinates)
        .filter(|&i| model.is_minimal(i))
        .map(|i| model.coordinate_name(i).to_string())
        .collect();
    Ok(EquilibriumReport {
        F_A1: value(0),
        F_A2: value(1),
        F_bx: value(2),
        F_bz: value(3),
        T_b: value(4),
        offset: at_rest
            .minimal
            .iter()
            .zip(&reference)
            .map(|(y, r)| y - r)
            .collect(),
        coordinates,
        paper: [0, 1, 2, 3, 4].map(|k| paper_inputs[free[k]]),
        holding_residual: held.residual,
        equilibrium_residual: at_rest.residual,
    })
}

/// The report as text: a table of the inputs and a list of the offsets.
pub fn render(report: &EquilibriumReport) -> String {
    let mut text = String::from(
        "Inputs that hold the reference configuration (MODEL.md: Eq. 4 from statics)\n\
         input    exact            paper (Eq. 4)    unit\n",
    );
    for ((name, exact), paper) in HELD_INPUTS.iter().zip(report.holding()).zip(report.paper) {
        let unit = if name.starts_with('T') { "N m" } else { "N" };
        text += &format!("{name:<8} {exact:<16.4} {paper:<16} {unit}\n");
    }
    text += &format!(
        "(holding residual {:.1e})\n\nStatic offset from the reference under the paper's inputs\n",
        report.holding_residual
    );
    for (name, offset) in report.coordinates.iter().zip(&report.offset) {
        let unit = if name.starts_with("beta") { "rad" } else { "m" };
        text += &format!("{name:<8} {offset:+.6e} {unit}\n");
    }
    text += &format!(
        "(equilibrium residual {:.1e})\n",
        report.equilibrium_residual
    );
    text
}
