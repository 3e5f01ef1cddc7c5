//! The emitted *source* (not the derive's tokens) compiled as ordinary code, so that rustc and
//! clippy lint it fully: the PTS model written by `mbs_codegen::Builder` from `build.rs`, and the
//! double-pendulum golden file. Checks the PTS statics of `MODEL.md` (Eq. 4) through it.

// The test uses part of the generated API; the rest is compiled and linted all the same.
#[allow(dead_code)]
mod pts {
    include!(concat!(env!("OUT_DIR"), "/pts2d.rs"));
}

#[allow(dead_code)]
mod double_pendulum {
    /// The golden file's model type.
    #[derive(Debug)]
    pub struct DoublePendulum;
    include!("../../mbs-codegen/tests/golden/double_pendulum.rs");
}

use mbs_runtime::nalgebra::{DMatrix, DVector};
use pts::{Pts2d, Pts2dEvaluation, Pts2dPreparedParameters};

/// At the reference configuration with the paper's Eq. 4 inputs (F_A1 = F_A2 = (m_c/2 + m_A) g,
/// F_bz = (m_c + m_b + 2 m_A) g, T_b = −g (m_b·0.165 + (m_c + 2 m_A)·0.915)), the open-loop
/// statics `q − k + Cᵀλ = 0` have an exact solution λ (the joint forces).
#[test]
fn pts_reference_is_in_equilibrium_with_the_papers_inputs() {
    let p = Pts2dPreparedParameters::default();
    let g = 9.81;
    let fa = (p.m_c / 2.0 + p.m_A) * g;
    let fbz = (p.m_c + p.m_b + 2.0 * p.m_A) * g;
    let tb = -g * (p.m_b * 0.165 + (p.m_c + 2.0 * p.m_A) * 0.915);
    let u = [fa, fa, 0.0, fbz, tb, 0.0, 0.0];
    let y = Pts2d::REFERENCE_COORDINATES;
    let mut e = Pts2dEvaluation::default();
    Pts2d::evaluate(&p, &y, &[0.0; 10], &u, 0.0, &mut e);
    assert!(
        e.c.iter().all(|c| c.abs() < 1e-15),
        "reference closes the loops: {:?}",
        e.c
    );

    // Least squares for λ in Cᵀλ = k − q, then the residual must vanish.
    let ct = DMatrix::from_fn(10, 4, |i, j| e.closing_jacobian[j][i]);
    let rhs = DVector::from_fn(10, |i, _| e.k[i] - e.q[i]);
    let lambda = ct
        .clone()
        .svd(true, true)
        .solve(&rhs, 1e-12)
        .expect("solvable");
    let residual = &ct * &lambda - &rhs;
    // Forces here are ~1e4 N; 1e-8 relative allows for the SVD's rounding.
    assert!(residual.amax() < 1e-8 * rhs.amax(), "residual {residual}");
    // The joints carry the cabin: the vertical joint forces sum to m_c g.
    let vertical: f64 = lambda[1] + lambda[3];
    assert!(
        (vertical.abs() - p.m_c * g).abs() < 1e-6 * p.m_c * g,
        "λ = {lambda}"
    );
}

#[test]
fn golden_double_pendulum_compiles_and_runs() {
    use double_pendulum::{DoublePendulum, DoublePendulumPreparedParameters};
    let p = DoublePendulumPreparedParameters::default();
    let mut m = [[0.0; 2]; 2];
    DoublePendulum::mass_matrix(&p, &[0.0, 0.0], &mut m);
    // Straight down: M = [[(m1+m2) l1² + m2 l2² + 2 m2 l1 l2, m2 l2² + m2 l1 l2], [.., m2 l2²]].
    assert_eq!(m, [[5.0, 2.0], [2.0, 1.0]]);
}
