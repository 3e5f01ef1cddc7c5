//! Linearization about an equilibrium into state space `(A, B, C, D)`.
//!
//! With state `x = [δy, δẏ]` (minimal coordinates and velocities), chosen inputs `δu` and
//! chosen output components, the reduced equations at rest linearize to
//! `M δÿ + D δẏ + K δy + B_r δu = 0` with the exact matrices of the reduction at rest (see the
//! derivation in the `reduced` module: `K = Jᵀ (∂r/∂y^b − Σ λ_l ∇²c_l) J`, `D = Jᵀ (∂r/∂ẏ^b) J`,
//! `B_r = Jᵀ ∂r/∂u`, all from the model's `residual_jacobians`, `C` and `γ`), so
//!
//! `A = [[0, I], [−M⁻¹K, −M⁻¹D]]`, `B = [[0], [−M⁻¹ B_r]]`.
//!
//! The trait has no output Jacobians, so `C` and `D` come from central differences of
//! [`Multibody::outputs`] in `(y^b, ẏ^b, ÿ^b)` (steps `1e-6 · max(1, |·|)`, error ~1e-10
//! relative), chained with `δy^b = J δy`, `δẏ^b = J δẏ`, `δÿ^b = J δÿ` at rest.
//!
//! ```
//! # use mbs_runtime::{Multibody, linearize::linearize, modal::modes};
//! # fn demo(model: &dyn Multibody, y_eq: &[f64], u_eq: &[f64]) -> Result<(), mbs_runtime::RuntimeError> {
//! let lin = linearize(model, y_eq, u_eq, &[0], &[0, 1])?;
//! for mode in modes(&lin.a)? {
//!     println!("{:.3} Hz, ζ = {:.4}", mode.frequency_hz, mode.damping_ratio);
//! }
//! # Ok(()) }
//! ```

use nalgebra::DMatrix;

use crate::closed_loop::Partitioning;
use crate::dense::Ldlt;
use crate::error::{RuntimeError, mass_matrix_error};
use crate::model::{Multibody, check_len};
use crate::reduced::reduced_at_rest;

/// A linear time-invariant model `ẋ = A x + B u`, `y = C x + D u` about an equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearModel {
    /// `A` (2f × 2f), state `[δy, δẏ]`.
    pub a: DMatrix<f64>,
    /// `B` (2f × chosen inputs).
    pub b: DMatrix<f64>,
    /// `C` (chosen outputs × 2f).
    pub c: DMatrix<f64>,
    /// `D` (chosen outputs × chosen inputs).
    pub d: DMatrix<f64>,
    /// Reduced mass matrix `M = Jᵀ M^b J` (f × f).
    pub mass: DMatrix<f64>,
    /// Reduced stiffness `K = ∂R/∂y` (f × f), N/m or N m/rad.
    pub stiffness: DMatrix<f64>,
    /// Reduced damping `D = ∂R/∂ẏ` (f × f), N s/m or N m s/rad.
    pub damping: DMatrix<f64>,
    /// The equilibrium's minimal coordinates.
    pub equilibrium: Vec<f64>,
    /// Model input indices of the columns of `B`, `D`.
    pub inputs: Vec<usize>,
    /// Model output indices of the rows of `C`, `D`.
    pub outputs: Vec<usize>,
}

/// Linearize `model` about the equilibrium `y` (minimal coordinates, at rest) under inputs
/// `u`, for the model inputs `inputs` and output components `outputs`.
///
/// Fails with [`RuntimeError::NotAnEquilibrium`] unless `max |Jᵀ(k − q)| ≤ 1e-6 ·` force scale.
pub fn linearize<M: Multibody + ?Sized>(
    model: &M,
    y: &[f64],
    u: &[f64],
    inputs: &[usize],
    outputs: &[usize],
) -> Result<LinearModel, RuntimeError> {
    let dims = model.dimensions();
    check_len("y", y, dims.minimal_coordinates)?;
    check_len("u", u, dims.inputs)?;
    let bad = |what: &str, i: usize, n: usize| RuntimeError::InvalidArgument {
        message: format!("{what} index {i} out of range ({n} available)"),
    };
    if let Some(&i) = inputs.iter().find(|&&i| i >= dims.inputs) {
        return Err(bad("input", i, dims.inputs));
    }
    if let Some(&i) = outputs.iter().find(|&&i| i >= dims.outputs) {
        return Err(bad("output", i, dims.outputs));
    }
    if model.closures_depend_on_inputs() {
        // B = −M⁻¹ Jᵀ ∂r/∂u misses how the inputs move the loop's dependent coordinates.
        return Err(RuntimeError::InvalidArgument {
            message: "the closures move with a prescribed coordinate given by inputs (they \
                      depend on u): the linearization's input matrix would miss how the \
                      inputs move the loop, so it is not computed (the equilibrium is, with \
                      the inputs held)"
                .to_owned(),
        });
    }
    let (n, f) = (dims.open_coordinates, dims.minimal_coordinates);
    let mut closure = Partitioning::new(model)?;
    let at = reduced_at_rest(model, &mut closure, y, u, 0.0)?;
    let residual = at.residual.amax();
    if residual > 1e-6 * at.force_scale {
        return Err(RuntimeError::NotAnEquilibrium {
            reason: "the reduced residual at rest is not zero",
            residual,
        });
    }
    // The reduced mass matrix is symmetric positive definite for a model that can run: the
    // LDLᵀ test (the one the integrators' loop closure uses) judges it relative to its scale
    // and names the minimal coordinate whose pivot fails; the solves stay LU.
    let mut ldlt = Ldlt::new(f);
    ldlt.matrix_mut().copy_from_slice(at.mass.as_slice());
    ldlt.factor().map_err(|s| {
        mass_matrix_error("reduced mass matrix", 0.0, s, String::new()).named(model)
    })?;
    let m_lu = at.mass.clone().lu();
    let solve = |rhs: &DMatrix<f64>| -> Result<DMatrix<f64>, RuntimeError> {
        m_lu.solve(rhs).ok_or(RuntimeError::SingularMatrix {
            what: "reduced mass matrix",
            time: 0.0,
            row: 0,
            at: "the LU solve after a successful LDLᵀ test (no pivot reported)".to_owned(),
            pivot: 0.0,
        })
    };
    let a21 = -solve(&at.stiffness)?;
    let a22 = -solve(&at.damping)?;
    let b_sel = DMatrix::from_fn(f, inputs.len(), |i, j| at.input[(i, inputs[j])]);
    let b2 = -solve(&b_sel)?;
    let mut a = DMatrix::zeros(2 * f, 2 * f);
    a.view_mut((0, f), (f, f)).fill_with_identity();
    a.view_mut((f, 0), (f, f)).copy_from(&a21);
    a.view_mut((f, f), (f, f)).copy_from(&a22);
    let mut b = DMatrix::zeros(2 * f, inputs.len());
    b.view_mut((f, 0), (f, inputs.len())).copy_from(&b2);

    // Output Jacobians by central differences in (y^b, ẏ^b, ÿ^b) at (y^b, 0, 0).
    let yb = closure.open_coordinates().to_vec();
    let jac = closure.velocity_jacobian().clone();
    let no = dims.outputs;
    let mut state = [yb.clone(), vec![0.0; n], vec![0.0; n]];
    let mut plus = vec![0.0; no];
    let mut minus = vec![0.0; no];
    let mut o_d: [DMatrix<f64>; 3] = [
        DMatrix::zeros(no, n),
        DMatrix::zeros(no, n),
        DMatrix::zeros(no, n),
    ];
    for (which, od) in o_d.iter_mut().enumerate() {
        for j in 0..n {
            let x0 = state[which][j];
            let h = 1e-6 * x0.abs().max(1.0);
            state[which][j] = x0 + h;
            model.outputs_at(&state[0], &state[1], &state[2], u, 0.0, &mut plus)?;
            state[which][j] = x0 - h;
            model.outputs_at(&state[0], &state[1], &state[2], u, 0.0, &mut minus)?;
            state[which][j] = x0;
            for i in 0..no {
                od[(i, j)] = (plus[i] - minus[i]) / (2.0 * h);
            }
        }
    }
    let [o_y, o_v, o_a] = o_d;
    let oy = &o_y * &jac;
    let ov = &o_v * &jac;
    let oa = &o_a * &jac;
    let c_pos = &oy + &oa * &a21;
    let c_vel = &ov + &oa * &a22;
    let d_full = &oa * &b2;
    let c = DMatrix::from_fn(outputs.len(), 2 * f, |i, j| {
        if j < f {
            c_pos[(outputs[i], j)]
        } else {
            c_vel[(outputs[i], j - f)]
        }
    });
    let d = DMatrix::from_fn(outputs.len(), inputs.len(), |i, j| d_full[(outputs[i], j)]);
    Ok(LinearModel {
        a,
        b,
        c,
        d,
        mass: at.mass,
        stiffness: at.stiffness,
        damping: at.damping,
        equilibrium: y.to_vec(),
        inputs: inputs.to_vec(),
        outputs: outputs.to_vec(),
    })
}
