//! The discrete-time algebraic Riccati equation (DARE), solved by the structured doubling
//! algorithm (SDA), and the LQR gain it gives.
//!
//! The equation, for `x_{k+1} = A x_k + B u_k` with cost `Σ x'Qx + u'Ru`:
//! `X = A'XA − A'XB (R + B'XB)⁻¹ B'XA + Q`, whose stabilizing solution `X ⪰ 0` gives the gain
//! `K = (R + B'XB)⁻¹ B'XA` of `u = −K x` (the Kalman filter solves the dual equation with
//! `A'`, `C'`). Written as `X = A'X (I + G X)⁻¹ A + H` with `G = B R⁻¹ B'`, `H = Q`, the SDA
//! (Chu, Fan, Lin, Wang: *Structure-preserving algorithms for periodic discrete-time algebraic
//! Riccati equations*, Int. J. Control 77, 2004; Huang, Li, Lin: *Structure-Preserving
//! Doubling Algorithms for Nonlinear Matrix Equations*, SIAM 2018, Alg. 3.1) iterates
//!
//! ```text
//! W_k     = I + G_k H_k
//! A_{k+1} = A_k W_k⁻¹ A_k
//! G_{k+1} = G_k + A_k W_k⁻¹ G_k A_k'
//! H_{k+1} = H_k + A_k' H_k W_k⁻¹ A_k
//! ```
//!
//! and `H_k → X` quadratically when the closed loop has no pole on the unit circle (after `k`
//! steps `H_k` sums the cost over a horizon of `2^k` samples). Convergence test:
//! `‖H_{k+1} − H_k‖_F ≤ 1e-13 ‖H_{k+1}‖_F`, at most 80 doublings (a horizon of 2^80 samples;
//! slow closed-loop poles at 1 kHz converge well before). The result is then checked, not
//! trusted: the relative residual of the DARE must be below 1e-8 and the closed loop
//! `A − B K` must have every eigenvalue inside the unit circle; otherwise an error says which.
//!
//! Why ours and not a crate: no maintained Rust crate solves the DARE on nalgebra matrices
//! (see DEPENDENCIES.md); the doubling needs only products and LU solves, which nalgebra does
//! well. Checked against `scipy.linalg.solve_discrete_are` (tests/riccati.rs) and closed forms
//! (the tests below).

use nalgebra::DMatrix;

use super::eigen::spectral_radius;
use crate::error::PtsError;

/// Largest number of doublings.
pub const MAX_DOUBLINGS: usize = 80;
/// Relative step size below which the doubling has converged.
pub const CONVERGENCE_TOLERANCE: f64 = 1e-13;
/// Largest accepted relative residual of the solution.
pub const RESIDUAL_TOLERANCE: f64 = 1e-8;

/// A DARE solution with its gain and diagnostics.
#[derive(Clone, Debug)]
pub struct DareSolution {
    /// The stabilizing solution `X` (symmetric, positive semi-definite).
    pub x: DMatrix<f64>,
    /// `K = (R + B'XB)⁻¹ B'XA`.
    pub gain: DMatrix<f64>,
    /// Doublings taken.
    pub doublings: usize,
    /// `‖A'XA − X − A'XB(R + B'XB)⁻¹B'XA + Q‖_F / (‖Q‖_F + ‖X‖_F)`.
    pub relative_residual: f64,
    /// Spectral radius of `A − B K`.
    pub closed_loop_radius: f64,
}

fn symmetrize(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

fn fail(what: &str) -> PtsError {
    PtsError::Usage(format!("discrete Riccati equation: {what}"))
}

/// The relative residual of `x` in the DARE of `(a, b, q, r)` and the gain it implies.
pub fn dare_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Result<(f64, DMatrix<f64>), PtsError> {
    let btx = b.transpose() * x;
    let s = r + &btx * b;
    let gain = s
        .clone()
        .lu()
        .solve(&(&btx * a))
        .ok_or_else(|| fail("R + B'XB is singular"))?;
    let atx = a.transpose() * x;
    let res = &atx * a - x - &atx * b * &gain + q;
    let scale = q.norm() + x.norm();
    let rel = if scale > 0.0 {
        res.norm() / scale
    } else {
        res.norm()
    };
    Ok((rel, gain))
}

/// Solve `X = A'XA − A'XB (R + B'XB)⁻¹ B'XA + Q` for its stabilizing solution (see the
/// module docs). `q` must be symmetric positive semi-definite, `r` symmetric positive definite;
/// `(A, B)` stabilizable and `(Q, A)` detectable (the doubling starts from `H_0 = Q`: an
/// unstable mode that `Q` does not see is an error, never a non-stabilizing `X`).
///
/// ```
/// # use nalgebra::DMatrix;
/// # use pts_model::control::riccati::solve_dare;
/// // A = B = Q = R = 1: X = X − X²/(1 + X) + 1, so X² = X + 1, X = (1 + √5)/2.
/// let one = DMatrix::from_element(1, 1, 1.0);
/// let s = solve_dare(&one, &one, &one, &one).unwrap();
/// assert!((s.x[(0, 0)] - (1.0 + 5f64.sqrt()) / 2.0).abs() < 1e-12);
/// ```
pub fn solve_dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DareSolution, PtsError> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) {
        return Err(fail(&format!(
            "shapes A {:?}, B {:?}, Q {:?}, R {:?} do not fit",
            a.shape(),
            b.shape(),
            q.shape(),
            r.shape()
        )));
    }
    let finite = |m: &DMatrix<f64>| m.iter().all(|v| v.is_finite());
    if !(finite(a) && finite(b) && finite(q) && finite(r)) {
        return Err(fail("a matrix has a non-finite entry"));
    }
    let r_chol = symmetrize(r)
        .cholesky()
        .ok_or_else(|| fail("R is not positive definite"))?;
    let eye = DMatrix::<f64>::identity(n, n);
    let mut ak = a.clone();
    let mut gk = symmetrize(&(b * r_chol.solve(&b.transpose())));
    let mut hk = symmetrize(q);
    let mut doublings = 0;
    loop {
        if doublings == MAX_DOUBLINGS {
            return Err(fail(&format!(
                "the doubling did not converge in {MAX_DOUBLINGS} steps (a closed-loop pole on the unit circle?)"
            )));
        }
        let w = (&eye + &gk * &hk).lu();
        // W⁻¹ A and W⁻¹ G.
        let wa = w.solve(&ak).ok_or_else(|| fail("I + G H is singular"))?;
        let wg = w.solve(&gk).ok_or_else(|| fail("I + G H is singular"))?;
        let h_next = symmetrize(&(&hk + ak.transpose() * &hk * &wa));
        let g_next = symmetrize(&(&gk + &ak * &wg * ak.transpose()));
        ak = &ak * &wa;
        doublings += 1;
        let step = (&h_next - &hk).norm();
        let size = h_next.norm();
        hk = h_next;
        gk = g_next;
        if !finite(&hk) {
            return Err(fail("the doubling diverged (is (A, B) stabilizable?)"));
        }
        if step <= CONVERGENCE_TOLERANCE * size {
            break;
        }
    }
    let (relative_residual, gain) = dare_residual(a, b, q, r, &hk)?;
    if relative_residual > RESIDUAL_TOLERANCE {
        return Err(fail(&format!(
            "the solution's relative residual is {relative_residual:e} (> {RESIDUAL_TOLERANCE:e})"
        )));
    }
    let closed = a - b * &gain;
    let closed_loop_radius = spectral_radius(&closed)?;
    if closed_loop_radius >= 1.0 {
        return Err(fail(&format!(
            "the solution does not stabilize: closed-loop spectral radius {closed_loop_radius}"
        )));
    }
    Ok(DareSolution {
        x: hk,
        gain,
        doublings,
        relative_residual,
        closed_loop_radius,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stabilizing root of the scalar DARE `b²x² + (r(1 − a²) − q b²) x − q r = 0`.
    fn scalar(a: f64, b: f64, q: f64, r: f64) -> f64 {
        let p = r * (1.0 - a * a) - q * b * b;
        (-p + (p * p + 4.0 * b * b * q * r).sqrt()) / (2.0 * b * b)
    }

    #[test]
    fn scalar_cases_match_the_closed_form() {
        // Stable, unstable and nearly marginal a.
        for &(a, b, q, r) in &[
            (0.5, 1.0, 1.0, 1.0),
            (2.0, 0.5, 3.0, 0.1),
            (0.999, 1e-3, 1.0, 1e-6),
        ] {
            let m = |v: f64| DMatrix::from_element(1, 1, v);
            let s = solve_dare(&m(a), &m(b), &m(q), &m(r)).unwrap();
            let expected = scalar(a, b, q, r);
            // The closed form itself loses ~1e-14 relative to cancellation.
            assert!(
                (s.x[(0, 0)] - expected).abs() <= 1e-11 * expected.abs().max(1e-300),
                "a = {a}: {} vs {expected}",
                s.x[(0, 0)]
            );
            assert!(s.closed_loop_radius < 1.0);
        }
        // q = 0 with unstable a: the stabilizing solution x = r(a² − 1)/b² = 2.5 exists, but
        // (Q, A) is not detectable and the doubling from H_0 = Q = 0 stays at the
        // non-stabilizing X = 0; the check reports that instead of returning it.
        assert!((scalar(1.5, 1.0, 0.0, 2.0) - 2.5).abs() < 1e-14);
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let err = solve_dare(&m(1.5), &m(1.0), &m(0.0), &m(2.0)).unwrap_err();
        assert!(err.to_string().contains("does not stabilize"), "{err}");
    }

    #[test]
    fn rotated_decoupled_system_matches_the_closed_form() {
        // A = U diag(a) U', B = U, Q = I, R = I: X = U diag(x_i) U', x_i the scalar roots.
        let (c, s) = (0.6f64, 0.8f64);
        let u = DMatrix::from_row_slice(2, 2, &[c, -s, s, c]);
        let diag = |v: [f64; 2]| DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&v));
        let a = &u * diag([0.9, 1.7]) * u.transpose();
        let eye = DMatrix::identity(2, 2);
        let sol = solve_dare(&a, &u, &eye, &eye).unwrap();
        let expected =
            &u * diag([scalar(0.9, 1.0, 1.0, 1.0), scalar(1.7, 1.0, 1.0, 1.0)]) * u.transpose();
        assert!(
            (&sol.x - &expected).norm() < 1e-12 * expected.norm(),
            "{} vs {expected}",
            sol.x
        );
    }

    #[test]
    fn bad_problems_are_errors_not_numbers() {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        // Unstable and uncontrollable.
        assert!(solve_dare(&m(2.0), &m(0.0), &m(1.0), &m(1.0)).is_err());
        // R not positive definite, shapes, non-finite.
        assert!(solve_dare(&m(0.5), &m(1.0), &m(1.0), &m(0.0)).is_err());
        assert!(solve_dare(&m(0.5), &DMatrix::zeros(2, 1), &m(1.0), &m(1.0)).is_err());
        assert!(solve_dare(&m(f64::NAN), &m(1.0), &m(1.0), &m(1.0)).is_err());
    }
}
