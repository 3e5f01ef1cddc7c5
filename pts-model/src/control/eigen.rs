//! Eigenvalues of badly scaled real matrices (closed loops whose states mix m, rad, N and
//! controller states): balance, real Schur form, then read the eigenvalues off the
//! quasi-triangular factor with a relative test for its 2×2 blocks.
//!
//! Why not `nalgebra::Matrix::complex_eigenvalues` alone: it decides whether a subdiagonal
//! entry of the Schur factor closes a 2×2 block by an exact comparison with zero, so a
//! converged but not exactly zero entry pairs two real eigenvalues into a wrong complex pair;
//! on the unbalanced LQG closed loop of the PTS cabin (entries from 1e-9 to 1e7) that reported
//! poles with `|z| > 1` where `numpy.linalg.eigvals` and the simulation show a stable loop.
//! Balancing (Parlett–Reinsch, nalgebra's) is a diagonal similarity: the eigenvalues are
//! unchanged, the rounding of the Schur iteration becomes relative to the balanced norm.

use nalgebra::linalg::balancing::balance_parlett_reinsch;
use nalgebra::{Complex, DMatrix, Schur};

use crate::error::PtsError;

/// The eigenvalues of the square matrix `a`, in the order of the Schur factor's diagonal.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, PtsError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(PtsError::Usage(format!(
            "eigenvalues of a non-square {:?} matrix",
            a.shape()
        )));
    }
    if a.iter().any(|v| !v.is_finite()) {
        return Err(PtsError::Usage(
            "eigenvalues of a matrix with a non-finite entry".to_owned(),
        ));
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut balanced = a.clone();
    balance_parlett_reinsch(&mut balanced);
    let schur = Schur::try_new(balanced, f64::EPSILON, 100 * n.max(10))
        .ok_or_else(|| PtsError::Usage("the Schur iteration did not converge".to_owned()))?;
    let (_, t) = schur.unpack();
    let mut out = Vec::with_capacity(n);
    let mut m = 0;
    while m < n {
        let closes = m + 1 < n && {
            let sub = t[(m + 1, m)].abs();
            sub > 8.0 * f64::EPSILON * (t[(m, m)].abs() + t[(m + 1, m + 1)].abs())
        };
        if !closes {
            out.push(Complex::new(t[(m, m)], 0.0));
            m += 1;
            continue;
        }
        // The 2×2 block [[p, q], [r, s]]: λ = (p + s)/2 ± √(((p − s)/2)² + q r).
        let (p, q, r, s) = (t[(m, m)], t[(m, m + 1)], t[(m + 1, m)], t[(m + 1, m + 1)]);
        let mean = 0.5 * (p + s);
        let disc = (0.5 * (p - s)).powi(2) + q * r;
        if disc >= 0.0 {
            let root = disc.sqrt();
            // The larger root without cancellation, the smaller from the determinant.
            let big = mean + root.copysign(mean);
            let det = p * s - q * r;
            let small = if big != 0.0 { det / big } else { 0.0 };
            out.push(Complex::new(big, 0.0));
            out.push(Complex::new(small, 0.0));
        } else {
            let im = (-disc).sqrt();
            out.push(Complex::new(mean, im));
            out.push(Complex::new(mean, -im));
        }
        m += 2;
    }
    Ok(out)
}

/// The largest `|λ|` of `a`.
pub fn spectral_radius(a: &DMatrix<f64>) -> Result<f64, PtsError> {
    Ok(eigenvalues(a)?.iter().map(|z| z.norm()).fold(0.0, f64::max))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn badly_scaled_matrix_keeps_its_known_eigenvalues() {
        // Block diagonal with eigenvalues 0.5, −0.25 (real) and 0.9 ± 0.1j, then a diagonal
        // similarity with scales from 1e-6 to 1e6 and a rotation mixing the real pair: the
        // eigenvalues are unchanged, and must come back to ~1e-12 (balancing undoes the
        // scaling exactly in powers of two; the Schur iteration is backward stable).
        let mut a = DMatrix::zeros(4, 4);
        a[(0, 0)] = 0.5;
        a[(1, 1)] = -0.25;
        a[(0, 1)] = 3.0;
        a[(2, 2)] = 0.9;
        a[(2, 3)] = 0.1;
        a[(3, 2)] = -0.1;
        a[(3, 3)] = 0.9;
        a[(1, 2)] = 7.0;
        let s = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&[1e-6, 1e3, 1.0, 1e6]));
        let s_inv = s.clone().try_inverse().unwrap();
        let b = &s * &a * &s_inv;
        let mut ev = eigenvalues(&b).unwrap();
        ev.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
        let expected = [
            Complex::new(-0.25, 0.0),
            Complex::new(0.5, 0.0),
            Complex::new(0.9, -0.1),
            Complex::new(0.9, 0.1),
        ];
        for (e, x) in ev.iter().zip(&expected) {
            assert!((e - x).norm() < 1e-12, "{ev:?}");
        }
        assert!((spectral_radius(&b).unwrap() - 0.82f64.sqrt()).abs() < 1e-12);
        assert!(eigenvalues(&DMatrix::zeros(2, 3)).is_err());
    }
}
