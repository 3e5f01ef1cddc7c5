//! In-place dense LU with partial pivoting, and LDLᵀ (square-root-free Cholesky), over preallocated buffers.
//!
//! nalgebra's `LU::new` takes its matrix by value and allocates the permutation for dynamic
//! sizes, so it cannot run inside an allocation-free integration step. This small LU factors a
//! buffer owned by the workspace and solves with it (and with its transpose) in place.

use nalgebra::DMatrix;

/// Call `function(n, args…)` with `n` a literal for the small sizes of multibody models
/// (1 to 8), so that the `#[inline(always)]` kernels below are compiled once per size with
/// constant loop bounds (unrolled, no run-time overlap checks), and with the run-time `n`
/// otherwise.
macro_rules! specialise_small {
    ($n:expr, $function:ident ( $($arg:expr),* $(,)? )) => {
        match $n {
            1 => $function(1, $($arg),*),
            2 => $function(2, $($arg),*),
            3 => $function(3, $($arg),*),
            4 => $function(4, $($arg),*),
            5 => $function(5, $($arg),*),
            6 => $function(6, $($arg),*),
            7 => $function(7, $($arg),*),
            8 => $function(8, $($arg),*),
            other => $function(other, $($arg),*),
        }
    };
}

/// `y ← y + a x` over the common length, compiled once per length up to 16 (constant trip
/// counts, unrolled) since the partitioned equations do many of these on short columns.
pub(crate) fn axpy(y: &mut [f64], a: f64, x: &[f64]) {
    #[inline(always)]
    fn kernel(n: usize, y: &mut [f64], a: f64, x: &[f64]) {
        for (v, &xi) in y[..n].iter_mut().zip(&x[..n]) {
            *v += a * xi;
        }
    }
    let n = y.len().min(x.len());
    match n {
        1 => kernel(1, y, a, x),
        2 => kernel(2, y, a, x),
        3 => kernel(3, y, a, x),
        4 => kernel(4, y, a, x),
        5 => kernel(5, y, a, x),
        6 => kernel(6, y, a, x),
        7 => kernel(7, y, a, x),
        8 => kernel(8, y, a, x),
        9 => kernel(9, y, a, x),
        10 => kernel(10, y, a, x),
        11 => kernel(11, y, a, x),
        12 => kernel(12, y, a, x),
        13 => kernel(13, y, a, x),
        14 => kernel(14, y, a, x),
        15 => kernel(15, y, a, x),
        16 => kernel(16, y, a, x),
        other => kernel(other, y, a, x),
    }
}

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
    /// The pivot found (LU: its magnitude; LDLᵀ: signed, negative if the matrix is not
    /// positive definite).
    pub pivot: f64,
    /// The matrix scale the pivot was judged against (LU: `max |a_ij|`; LDLᵀ: `max a_kk`).
    pub scale: f64,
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
        let (a, swaps) = (self.lu.as_mut_slice(), &mut self.swaps[..]);
        specialise_small!(n, lu_factor(a, swaps))
    }

    /// `u_kk`, the pivot of elimination step `k`, after a successful [`Lu::factor`].
    pub fn pivot(&self, k: usize) -> f64 {
        self.lu[(k, k)]
    }

    /// The row of `A` that each elimination step chose: `(P A)_k = A_{rows[k]}`.
    pub fn pivot_rows(&self, rows: &mut [usize]) {
        for (i, r) in rows.iter_mut().enumerate() {
            *r = i;
        }
        for (k, &p) in self.swaps.iter().enumerate() {
            rows.swap(k, p);
        }
    }

    /// Solve `A x = b` in place (`b` becomes `x`).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.lu.nrows();
        specialise_small!(n, lu_solve(self.lu.as_slice(), &self.swaps, b))
    }

    /// Solve `A X = B` in place for `width` right-hand sides at once, with `B` (and `X`)
    /// stored row by row: row `i` is `b[i · width .. (i + 1) · width]`. The eliminations run
    /// along contiguous rows, so the right-hand sides are processed together.
    pub fn solve_rows_in_place(&self, b: &mut [f64], width: usize) {
        let n = self.lu.nrows();
        specialise_small!(n, lu_solve_rows(self.lu.as_slice(), &self.swaps, b, width))
    }

    /// Solve `Aᵀ x = b` in place.
    pub fn solve_transpose_in_place(&self, b: &mut [f64]) {
        let n = self.lu.nrows();
        let a = self.lu.as_slice();
        let b = &mut b[..n];
        // Uᵀ w = b (forward).
        for i in 0..n {
            let column = &a[i * n..(i + 1) * n];
            let mut s = b[i];
            for (&uki, &bk) in column[..i].iter().zip(&b[..i]) {
                s -= uki * bk;
            }
            b[i] = s / column[i];
        }
        // Lᵀ v = w (backward, unit diagonal).
        for i in (0..n).rev() {
            let column = &a[i * n..(i + 1) * n];
            let mut s = b[i];
            for (&lki, &bk) in column[i + 1..].iter().zip(&b[i + 1..]) {
                s -= lki * bk;
            }
            b[i] = s;
        }
        for k in (0..n).rev() {
            b.swap(k, self.swaps[k]);
        }
    }
}

#[inline(always)]
fn lu_factor(n: usize, a: &mut [f64], swaps: &mut [usize]) -> Result<(), Singular> {
    // Column-major slice arithmetic (`a[i + j n]`): no per-entry index checks of the
    // (row, column) form in the inner loops.
    let a = &mut a[..n * n];
    let swaps = &mut swaps[..n];
    let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if !scale.is_finite() {
        return Err(Singular {
            row: 0,
            pivot: f64::NAN,
            scale,
        });
    }
    let tiny = 1e-13 * scale.max(f64::MIN_POSITIVE);
    for k in 0..n {
        let mut p = k;
        let mut best = a[k + k * n].abs();
        for i in k + 1..n {
            let v = a[i + k * n].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if !(best > tiny) {
            return Err(Singular {
                row: k,
                pivot: best,
                scale,
            });
        }
        swaps[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(k + j * n, p + j * n);
            }
        }
        let (left, right) = a.split_at_mut((k + 1) * n);
        let column_k = &mut left[k * n..];
        let inverse_pivot = 1.0 / column_k[k];
        for v in &mut column_k[k + 1..n] {
            *v *= inverse_pivot;
        }
        let multipliers = &column_k[k + 1..n];
        for column_j in right.chunks_exact_mut(n) {
            let akj = column_j[k];
            if akj != 0.0 {
                for (v, &lik) in column_j[k + 1..].iter_mut().zip(multipliers) {
                    *v -= lik * akj;
                }
            }
        }
    }
    Ok(())
}

#[inline(always)]
fn lu_solve(n: usize, a: &[f64], swaps: &[usize], b: &mut [f64]) {
    let a = &a[..n * n];
    let b = &mut b[..n];
    for k in 0..n {
        b.swap(k, swaps[k]);
    }
    for j in 0..n {
        let bj = b[j];
        if bj != 0.0 {
            let column = &a[j * n..(j + 1) * n];
            for (bi, &lij) in b[j + 1..].iter_mut().zip(&column[j + 1..]) {
                *bi -= lij * bj;
            }
        }
    }
    for j in (0..n).rev() {
        let column = &a[j * n..(j + 1) * n];
        b[j] /= column[j];
        let bj = b[j];
        for (bi, &uij) in b[..j].iter_mut().zip(&column[..j]) {
            *bi -= uij * bj;
        }
    }
}

#[inline(always)]
fn lu_solve_rows(n: usize, a: &[f64], swaps: &[usize], b: &mut [f64], width: usize) {
    let a = &a[..n * n];
    let b = &mut b[..n * width];
    for k in 0..n {
        let p = swaps[k];
        if p != k {
            let (upper, lower) = b.split_at_mut(p * width);
            upper[k * width..(k + 1) * width].swap_with_slice(&mut lower[..width]);
        }
    }
    for j in 0..n {
        let (done, rest) = b.split_at_mut((j + 1) * width);
        let row_j = &done[j * width..];
        for (i, row_i) in (j + 1..n).zip(rest.chunks_exact_mut(width)) {
            let lij = a[i + j * n];
            if lij != 0.0 {
                for (v, &bj) in row_i.iter_mut().zip(row_j) {
                    *v -= lij * bj;
                }
            }
        }
    }
    for j in (0..n).rev() {
        let (before, rest) = b.split_at_mut(j * width);
        let row_j = &mut rest[..width];
        let ujj = a[j + j * n];
        for v in row_j.iter_mut() {
            *v /= ujj;
        }
        for (i, row_i) in before.chunks_exact_mut(width).enumerate() {
            let uij = a[i + j * n];
            if uij != 0.0 {
                for (v, &bj) in row_i.iter_mut().zip(row_j.iter()) {
                    *v -= uij * bj;
                }
            }
        }
    }
}

/// A reusable square-root-free Cholesky factorization `A = L D Lᵀ` (unit lower `L`,
/// diagonal `D`) of a symmetric positive definite `n × n` matrix (the reduced mass matrix),
/// in place over a column-major buffer.
///
/// Half the work of [`Lu`], no pivoting, no square roots, and one division per column (the
/// solves multiply by the stored `1/d_j`). nalgebra's `Cholesky::new` takes its matrix by
/// value, which would copy (and, for dynamic sizes, allocate) in every right-hand side.
#[derive(Clone, Debug)]
pub(crate) struct Ldlt {
    n: usize,
    l: Vec<f64>,
    inverse_diagonal: Vec<f64>,
}

impl Ldlt {
    /// Buffers for an `n × n` matrix.
    pub fn new(n: usize) -> Self {
        Ldlt {
            n,
            l: vec![0.0; n * n],
            inverse_diagonal: vec![0.0; n],
        }
    }

    /// The column-major buffer to fill before [`Ldlt::factor`]; only the lower triangle
    /// (`i ≥ j`) is read.
    pub fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.l
    }

    /// Factor in place (below the diagonal `L`, on it `D`). A pivot `d_j` not above
    /// `1e-13 · max_k a_kk` (not positive definite to working precision) or non-finite is
    /// reported as singular, with the pivot found.
    pub fn factor(&mut self) -> Result<(), Singular> {
        let n = self.n;
        specialise_small!(n, ldlt_factor(&mut self.l, &mut self.inverse_diagonal))
    }

    /// Solve `A x = b` in place (`b` becomes `x`).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.n;
        specialise_small!(n, ldlt_solve(&self.l, &self.inverse_diagonal, b))
    }
}

#[inline(always)]
fn ldlt_factor(n: usize, a: &mut [f64], inverse_diagonal: &mut [f64]) -> Result<(), Singular> {
    let a = &mut a[..n * n];
    let inverse_diagonal = &mut inverse_diagonal[..n];
    let scale = (0..n).fold(0.0_f64, |m, k| m.max(a[k + k * n].abs()));
    if !scale.is_finite() {
        return Err(Singular {
            row: 0,
            pivot: f64::NAN,
            scale,
        });
    }
    let tiny = 1e-13 * scale.max(f64::MIN_POSITIVE);
    // Left-looking, column by column: a_ij − Σ_{k<j} l_ik d_k l_jk for i ≥ j.
    for j in 0..n {
        let (done, rest) = a.split_at_mut(j * n);
        let column_j = &mut rest[..n];
        for k in 0..j {
            let column_k = &done[k * n..(k + 1) * n];
            let weight = column_k[j] * column_k[k];
            if weight != 0.0 {
                for (v, &lik) in column_j[j..].iter_mut().zip(&column_k[j..]) {
                    *v -= lik * weight;
                }
            }
        }
        let pivot = column_j[j];
        if !(pivot > tiny) {
            return Err(Singular {
                row: j,
                pivot,
                scale,
            });
        }
        let inverse = 1.0 / pivot;
        inverse_diagonal[j] = inverse;
        for v in &mut column_j[j + 1..] {
            *v *= inverse;
        }
    }
    Ok(())
}

#[inline(always)]
fn ldlt_solve(n: usize, l: &[f64], inverse_diagonal: &[f64], b: &mut [f64]) {
    let l = &l[..n * n];
    let inverse_diagonal = &inverse_diagonal[..n];
    let b = &mut b[..n];
    // L w = b (forward, unit diagonal, by columns).
    for j in 0..n {
        let column = &l[j * n..(j + 1) * n];
        let bj = b[j];
        for (bi, &lij) in b[j + 1..].iter_mut().zip(&column[j + 1..]) {
            *bi -= lij * bj;
        }
    }
    for (bi, &inverse) in b.iter_mut().zip(inverse_diagonal) {
        *bi *= inverse;
    }
    // Lᵀ x = D⁻¹ w (backward, unit diagonal, by columns of L = rows of Lᵀ).
    for i in (0..n).rev() {
        let column = &l[i * n..(i + 1) * n];
        let mut s = b[i];
        for (&lki, &bk) in column[i + 1..].iter().zip(&b[i + 1..]) {
            s -= lki * bk;
        }
        b[i] = s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> DMatrix<f64> {
        DMatrix::from_row_slice(3, 3, &[0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 4.0])
    }

    #[test]
    fn pivots_and_pivot_rows_give_nalgebras_determinant() {
        // det A = sgn(rows) Π u_kk, for seeded matrices of sizes 1–6 (most need row exchanges),
        // against nalgebra's determinant (its own LU).
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for n in 1..=6 {
            for _ in 0..20 {
                let a = DMatrix::from_fn(n, n, |_, _| next());
                let mut lu = Lu::new(n);
                lu.matrix_mut().copy_from(&a);
                lu.factor().unwrap();
                let mut rows = vec![0; n];
                lu.pivot_rows(&mut rows);
                let mut det: f64 = (0..n).map(|k| lu.pivot(k)).product();
                for i in 0..n {
                    for j in i + 1..n {
                        if rows[i] > rows[j] {
                            det = -det;
                        }
                    }
                }
                let expected = a.determinant();
                // Both are products of n pivots of the same magnitude range: a few ulps each.
                assert!(
                    (det - expected).abs() <= 1e-13 * expected.abs().max(1e-3),
                    "n = {n}: {det} vs {expected}"
                );
            }
        }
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

    #[test]
    fn ldlt_solves_against_nalgebra_inverse() {
        // A = Bᵀ B + I: symmetric positive definite.
        let b = DMatrix::from_row_slice(
            4,
            4,
            &[
                2.0, -1.0, 0.5, 0.0, 0.3, 1.0, -2.0, 1.0, 0.0, 0.7, 1.5, -0.4, 1.1, 0.0, 0.2, 0.9,
            ],
        );
        let a = b.transpose() * &b + DMatrix::identity(4, 4);
        let inv = a.clone().try_inverse().unwrap();
        let mut ldlt = Ldlt::new(4);
        ldlt.matrix_mut().copy_from_slice(a.as_slice());
        ldlt.factor().unwrap();
        let rhs = [1.0, -2.0, 0.5, 3.0];
        let mut x = rhs;
        ldlt.solve_in_place(&mut x);
        let expect = &inv * nalgebra::DVector::from_column_slice(&rhs);
        for i in 0..4 {
            assert!(
                (x[i] - expect[i]).abs() < 1e-13,
                "{i}: {} vs {}",
                x[i],
                expect[i]
            );
        }
    }

    #[test]
    fn ldlt_reports_indefinite_and_singular_matrices() {
        let mut ldlt = Ldlt::new(2);
        // Singular: rank one.
        ldlt.matrix_mut().copy_from_slice(&[1.0, 2.0, 2.0, 4.0]);
        assert_eq!(ldlt.factor().unwrap_err().row, 1);
        // Indefinite: eigenvalues 3 and −1.
        ldlt.matrix_mut().copy_from_slice(&[1.0, 2.0, 2.0, 1.0]);
        let err = ldlt.factor().unwrap_err();
        assert_eq!(err.row, 1);
        assert!(err.pivot < 0.0);
    }

    #[test]
    fn solves_many_right_hand_sides_by_rows_like_one_at_a_time() {
        let mut lu = Lu::new(3);
        lu.matrix_mut().copy_from(&sample());
        lu.factor().unwrap();
        let inv = sample().try_inverse().unwrap();
        // Two right-hand sides, stored row by row (3 rows of width 2).
        let columns = [[1.0, -2.0, 0.5], [0.25, 4.0, -1.0]];
        let mut rows = [0.0; 6];
        for (c, column) in columns.iter().enumerate() {
            for i in 0..3 {
                rows[i * 2 + c] = column[i];
            }
        }
        lu.solve_rows_in_place(&mut rows, 2);
        for (c, column) in columns.iter().enumerate() {
            let expect = &inv * nalgebra::DVector::from_column_slice(column);
            for i in 0..3 {
                assert!((rows[i * 2 + c] - expect[i]).abs() < 1e-14);
            }
        }
    }
}
