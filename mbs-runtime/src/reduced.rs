//! Exact Jacobians of the reduced residual at rest, shared by statics and linearization.
//!
//! At rest (`ẏ = 0`, `ÿ = 0`) the reduced residual is `R(y) = Jᵀ r(y^b(y))` with the open-loop
//! residual `r = k^b − q^b`. Choose `λ` with `C_dᵀ λ = r_d`; since `Jᵀ Cᵀ = 0`,
//! `R = Jᵀ (r − Cᵀ λ)`, and `r − Cᵀ λ` vanishes on the dependent rows while `∂J/∂y` vanishes on
//! the minimal rows, so `(∂J/∂y_j)ᵀ (r − Cᵀ λ) = 0` and, exactly, at any configuration,
//!
//! `∂R/∂y = Jᵀ (∂r/∂y^b − Σ_l λ_l ∇²c_l) J`.
//!
//! The constraint Hessians enter only as `Jᵀ ∇²c_l J`. The model gives `γ_l(v) = vᵀ ∇²c_l v`
//! at velocity `v` (its `γ` at `ẏ^b = v`), so polarization,
//! `a ᵀ H b = ½ (γ(a + b) − γ(a) − γ(b))`, with the columns of `J` gives them exactly from the
//! generated code: no second derivatives are needed in the trait. The velocity and input
//! Jacobians at rest are `Jᵀ (∂r/∂ẏ^b) J` and `Jᵀ ∂r/∂u` (the velocity-quadratic `j̄` and the
//! `y`-dependence of `ẏ^b = J ẏ` contribute nothing at `ẏ = 0`).

use nalgebra::{DMatrix, DVector};

use crate::closed_loop::Partitioning;
use crate::error::{RuntimeError, check_finite};
use crate::model::{Evaluation, Multibody, ResidualJacobians};

/// The reduced equations linearized at a configuration at rest.
#[derive(Clone, Debug)]
pub(crate) struct ReducedAtRest {
    /// `R(y) = Jᵀ (k^b − q^b)` (f), N or N m.
    pub residual: DVector<f64>,
    /// `Jᵀ M^b J` (f × f).
    pub mass: DMatrix<f64>,
    /// `∂R/∂y` (f × f).
    pub stiffness: DMatrix<f64>,
    /// `∂R/∂ẏ` (f × f).
    pub damping: DMatrix<f64>,
    /// `∂R/∂u` (f × inputs).
    pub input: DMatrix<f64>,
    /// Scale of the forces (max |q^b|, |k^b|, 1) for relative tolerances.
    pub force_scale: f64,
}

/// Close the loops at `y`, at rest with inputs `u`, and form [`ReducedAtRest`]. Closures that
/// inputs move are closed at `u` held constant, and must be at rest there.
pub(crate) fn reduced_at_rest<M: Multibody + ?Sized>(
    model: &M,
    closure: &mut Partitioning,
    y: &[f64],
    u: &[f64],
    t: f64,
) -> Result<ReducedAtRest, RuntimeError> {
    let by_inputs = model.closures_depend_on_inputs();
    if model.closures_depend_on_time() && !by_inputs {
        // At rest in y, a driven loop still moves its dependent coordinates (ẏ_d = x_t).
        return Err(RuntimeError::InvalidArgument {
            message: "the closures move with a prescribed coordinate (they depend on t): a \
                      driven loop has no state at rest, so it has no equilibrium and no \
                      linearization about one"
                .to_owned(),
        });
    }
    let dims = model.dimensions();
    let (n, f, m) = (
        dims.open_coordinates,
        dims.minimal_coordinates,
        dims.constraints,
    );
    // A loop that inputs move is closed at the inputs as held; it is at rest only where they
    // hold it still: no closing rate (the given prescribed velocities zero) and no γ at rest
    // (the given accelerations zero), checked below.
    closure.close_positions_with_inputs(model, t, u, y)?;
    closure.close_velocities(&vec![0.0; f])?;
    closure.evaluate_reduced(model, t, u)?;
    if by_inputs {
        let mut c_t = vec![0.0; m];
        model.closing_rate_with_inputs(closure.open_coordinates(), u, t, &mut c_t)?;
        let (i, rate) = crate::closed_loop::max_abs(&c_t);
        let (j, gamma) = crate::closed_loop::max_abs(closure.evaluation().gamma.as_slice());
        if rate != 0.0 || gamma != 0.0 {
            let (what, k, value) = if rate != 0.0 {
                ("closing rate c_t", i, rate)
            } else {
                ("γ at rest", j, gamma)
            };
            return Err(RuntimeError::InvalidArgument {
                message: format!(
                    "the held inputs move the loop ({what} of closing condition {k} is \
                     {value:e}): a prescribed coordinate given by inputs moves a closure, and \
                     its given velocity or acceleration is not zero; hold it still (zero \
                     `prescribed_velocity` and `prescribed_acceleration` inputs) for an \
                     equilibrium"
                ),
            });
        }
    }
    let residual = -closure.reduced_forces();
    let mass = closure.reduced_mass_matrix().clone();
    let eval = closure.evaluation();
    let r_open: DVector<f64> = &eval.k - &eval.q;
    let force_scale = eval.q.amax().max(eval.k.amax()).max(1.0);
    let mut lambda = vec![0.0; m];
    closure.dependent_multipliers(r_open.as_slice(), &mut lambda);
    let yb = closure.open_coordinates().to_vec();
    let jac = closure.velocity_jacobian().clone();

    let mut rj = ResidualJacobians::new(dims);
    let zeros = vec![0.0; n];
    model.residual_jacobians(&yb, &zeros, &zeros, u, t, &mut rj)?;
    check_finite("residual Jacobian dr/dy", rj.d_coordinates.as_slice(), t)?;
    check_finite("residual Jacobian dr/dyd", rj.d_velocities.as_slice(), t)?;
    check_finite("residual Jacobian dr/du", rj.d_inputs.as_slice(), t)?;

    let mut stiffness = jac.transpose() * &rj.d_coordinates * &jac;
    if m > 0 {
        // Geometric stiffness Σ λ_l Jᵀ ∇²c_l J by polarization of γ.
        let mut e = Evaluation::new(dims);
        let mut quad = |v: &DVector<f64>| -> Result<f64, RuntimeError> {
            model.evaluate(&yb, v.as_slice(), u, t, &mut e)?;
            check_finite("gamma", e.gamma.as_slice(), t)?;
            Ok(e.gamma.iter().zip(&lambda).map(|(g, l)| g * l).sum())
        };
        let mut diag = vec![0.0; f];
        for (j, d) in diag.iter_mut().enumerate() {
            *d = quad(&jac.column(j).into_owned())?;
        }
        for j in 0..f {
            stiffness[(j, j)] -= diag[j];
            for k in j + 1..f {
                let sum = jac.column(j) + jac.column(k);
                let g = 0.5 * (quad(&sum)? - diag[j] - diag[k]);
                stiffness[(j, k)] -= g;
                stiffness[(k, j)] -= g;
            }
        }
    }
    let damping = jac.transpose() * &rj.d_velocities * &jac;
    let input = jac.transpose() * &rj.d_inputs;
    Ok(ReducedAtRest {
        residual,
        mass,
        stiffness,
        damping,
        input,
        force_scale,
    })
}
