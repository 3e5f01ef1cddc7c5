//! In-place dense LU with partial pivoting over preallocated buffers.
//!
//! nalgebra's `LU::new` takes its matrix by value and allocates the permutation for dynamic
//! sizes, so it cannot run inside an allocation-free integration step. This small LU factors a
//! buffer owned by the workspace and solves with it (and with its transpose) in place.

use nalgebra::DMatrix;

/// A reusable LU factorization `P A = L U` of an `n × n` matrix.
#[derive(Clone, Debug)]
pub(crate) struct Lu {
    lu: DMatrix<f64>,
    swaps: Vec<usize>,
}

/// A failed factorization: the matrix is singular to working precision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Singular {
    /// Elimination step (row/column) at which the pivot vanished.
    pub row: usize,
    /// The pivot magnitude found.
    pub pivot: f64,
}

impl Lu {
    /// Buffers for an `n × n` matrix.
    pub fn new(n: usize) -> Self {
        Lu {
            lu: DMatrix::zeros(n, n),
            swaps: vec![0; n],
        }
    }

    /// The matrix buffer to fill before [`Lu::factor`].
    pub fn matrix_mut(&mut self) -> &mut DMatrix<f64> {
        &mut self.lu
    }

    /// Factor the matrix in the buffer in place. A pivot below `1e-13 · max|a|` (or a
    /// non-finite entry) is reported as singular.
    pub fn factor(&mut self) -> Result<(), Singular> {
        let n = self.lu.nrows();
        let scale = self.lu.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if !scale.is_finite() {
            return Err(Singular {
                row: 0,
                pivot: f64::NAN,
            });
        }
        let tiny = 1e-13 * scale.max(f64::MIN_POSITIVE);
        let a = &mut self.lu;
        for k in 0..n {
            let mut p = k;
            let mut best = a[(k, k)].abs();
            for i in k + 1..n {
                let v = a[(i, k)].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if !(best > tiny) {
                return Err(Singular {
                    row: k,
                    pivot: best,
                });
            }
            self.swaps[k] = p;
            if p != k {
                a.swap_rows(k, p);
            }
            let pivot = a[(k, k)];
            for i in k + 1..n {
                a[(i, k)] /= pivot;
            }
            for j in k + 1..n {
                let akj = a[(k, j)];
                if akj != 0.0 {
                    for i in k + 1..n {
                        let lik = a[(i, k)];
                        a[(i, j)] -= lik * akj;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solve `A x = b` in place (`b` becomes `x`).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.lu.nrows();
        let a = &self.lu;
        for k in 0..n {
            b.swap(k, self.swaps[k]);
        }
        for j in 0..n {
            let bj = b[j];
            if bj != 0.0 {
                for i in j + 1..n {
                    b[i] -= a[(i, j)] * bj;
                }
            }
        }
        for j in (0..n).rev() {
            b[j] /= a[(j, j)];
            let bj = b[j];
            for i in 0..j {
                b[i] -= a[(i, j)] * bj;
            }
        }
    }

    /// Solve `Aᵀ x = b` in place.
    pub fn solve_transpose_in_place(&self, b: &mut [f64]) {
        let n = self.lu.nrows();
        let a = &self.lu;
        // Uᵀ w = b (forward).
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= a[(k, i)] * b[k];
            }
            b[i] = s / a[(i, i)];
        }
        // Lᵀ v = w (backward, unit diagonal).
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in i + 1..n {
                s -= a[(k, i)] * b[k];
            }
            b[i] = s;
        }
        for k in (0..n).rev() {
            b.swap(k, self.swaps[k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> DMatrix<f64> {
        DMatrix::from_row_slice(3, 3, &[0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 4.0])
    }

    #[test]
    fn solves_and_transpose_solves_against_nalgebra_inverse() {
        let a = sample();
        let inv = a.clone().try_inverse().unwrap();
        let mut lu = Lu::new(3);
        lu.matrix_mut().copy_from(&a);
        lu.factor().unwrap();
        let b = [1.0, -2.0, 0.5];
        let mut x = b;
        lu.solve_in_place(&mut x);
        let expect = &inv * nalgebra::DVector::from_column_slice(&b);
        let mut xt = b;
        lu.solve_transpose_in_place(&mut xt);
        let expect_t = inv.transpose() * nalgebra::DVector::from_column_slice(&b);
        for i in 0..3 {
            assert!((x[i] - expect[i]).abs() < 1e-14);
            assert!((xt[i] - expect_t[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn reports_singular_matrix() {
        let mut lu = Lu::new(2);
        lu.matrix_mut()
            .copy_from(&DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]));
        let err = lu.factor().unwrap_err();
        assert_eq!(err.row, 1);
    }
}
