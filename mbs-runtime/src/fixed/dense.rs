//! LU and LDLᵀ on fixed-size row-major arrays, with the same pivoting and singularity rules as
//! the run-time-sized kernels in `crate::dense` (a pivot not above `1e-13` of the matrix scale,
//! or a non-finite entry, is singular). With the sizes constant the compiler unrolls them; for
//! the 4 × 4 and 6 × 6 systems of a closed-loop right-hand side that is the point, and
//! nalgebra's fixed-size `LU`/`Cholesky` take their matrix by value and report no pivot.

use crate::dense::Singular;

/// Up to this size [`Ldlt`] loops over full constant ranges with the triangle as a condition,
/// which the compiler unrolls completely (the 4 × 4 and 6 × 6 systems of a closed-loop
/// right-hand side, whose results stay as they were); above it, over the triangle itself with
/// four partial sums per dot product ([`Ldlt::factor_large`], [`Ldlt::solve_large`]).
const UNROLLED: usize = 8;

/// `Σ a_k b_k` in four partial sums (then `(s₀ + s₁) + (s₂ + s₃)` and the remainder): four
/// independent chains of multiply–adds instead of one, which is what bounds a long dot product.
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut s = [0.0; 4];
    let (a4, a_rest) = a.split_at(a.len() - a.len() % 4);
    let (b4, b_rest) = b.split_at(a4.len().min(b.len()));
    for (x, y) in a4.chunks_exact(4).zip(b4.chunks_exact(4)) {
        s[0] += x[0] * y[0];
        s[1] += x[1] * y[1];
        s[2] += x[2] * y[2];
        s[3] += x[3] * y[3];
    }
    let mut rest = 0.0;
    for (x, y) in a_rest.iter().zip(b_rest) {
        rest += x * y;
    }
    (s[0] + s[1]) + (s[2] + s[3]) + rest
}

/// `max |a_ij|`, one running maximum per row (independent chains, which the compiler
/// interleaves) instead of one chain through all `K²` entries; NaN entries are ignored here
/// (as by `f64::max`) and caught by the pivot test or the callers' finiteness checks.
#[inline(always)]
fn max_abs_entry<const K: usize>(a: &[[f64; K]; K]) -> f64 {
    let row_max: [f64; K] =
        std::array::from_fn(|i| a[i].iter().fold(0.0_f64, |m, v| m.max(v.abs())));
    row_max.iter().fold(0.0_f64, |m, &v| m.max(v))
}

/// `P A = L U` of a `K × K` matrix: `L` (unit diagonal) below, `U` on and above the diagonal.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lu<const K: usize> {
    lu: [[f64; K]; K],
    /// The row exchanges in order (step `k` swapped rows `k` and `swaps[k]`): `solve_rows`
    /// applies them in place, which measured ~4 % faster per pts2d right-hand side than
    /// gathering the `W`-wide rows through `permutation`.
    swaps: [usize; K],
    /// Row `i` of `P A` is row `permutation[i]` of `A`.
    permutation: [usize; K],
    /// `1 / u_ii`: the back substitution multiplies (a division per row would serialise).
    inverse_diagonal: [f64; K],
}

impl<const K: usize> Lu<K> {
    /// An identity factorization (before the first `factor`).
    pub fn new() -> Self {
        let mut lu = [[0.0; K]; K];
        for (i, row) in lu.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        Lu {
            lu,
            swaps: std::array::from_fn(|i| i),
            permutation: std::array::from_fn(|i| i),
            inverse_diagonal: [1.0; K],
        }
    }

    /// Whether `u_kk`, the pivot of elimination step `k`, is negative (after a successful
    /// [`Lu::factor`]).
    pub fn pivot_is_negative(&self, k: usize) -> bool {
        self.inverse_diagonal[k] < 0.0
    }

    /// The row of `A` that each elimination step chose: `(P A)_k = A_{rows[k]}`.
    pub fn pivot_rows(&self) -> &[usize; K] {
        &self.permutation
    }

    /// Factor `a` with partial pivoting.
    #[inline(always)]
    pub fn factor(&mut self, a: &[[f64; K]; K]) -> Result<(), Singular> {
        // On a local copy, rows read in place (no row copies): keeps the small matrix in
        // registers instead of bouncing partial rows through memory.
        let mut lu = *a;
        let scale = max_abs_entry(&lu);
        if !scale.is_finite() {
            return Err(Singular {
                row: 0,
                pivot: f64::NAN,
                scale,
            });
        }
        let tiny = 1e-13 * scale.max(f64::MIN_POSITIVE);
        let mut permutation: [usize; K] = std::array::from_fn(|i| i);
        // Every loop runs over the full constant range with the triangle as a condition, so
        // that the compiler unrolls them completely for small `K`.
        for k in 0..K {
            let mut p = k;
            let mut best = lu[k][k].abs();
            for i in 0..K {
                let v = lu[i][k].abs();
                if i > k && v > best {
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
            self.swaps[k] = p;
            if p != k {
                lu.swap(k, p);
                permutation.swap(k, p);
            }
            let pivot_row = lu[k];
            let inverse_pivot = 1.0 / pivot_row[k];
            self.inverse_diagonal[k] = inverse_pivot;
            for i in 0..K {
                if i > k {
                    let l = lu[i][k] * inverse_pivot;
                    lu[i][k] = l;
                    for j in 0..K {
                        if j > k {
                            lu[i][j] -= l * pivot_row[j];
                        }
                    }
                }
            }
        }
        self.lu = lu;
        self.permutation = permutation;
        Ok(())
    }

    /// Solve `A X = B` in place for `W` right-hand sides stored as the columns of `b`
    /// (`b[i]` is row `i`).
    #[inline(always)]
    pub fn solve_rows<const W: usize>(&self, b: &mut [[f64; W]; K]) {
        for k in 0..K {
            b.swap(k, self.swaps[k]);
        }
        for i in 0..K {
            for j in 0..i {
                let l = self.lu[i][j];
                let row_j = b[j];
                for (v, bj) in b[i].iter_mut().zip(row_j) {
                    *v -= l * bj;
                }
            }
        }
        for i in (0..K).rev() {
            for j in i + 1..K {
                let u = self.lu[i][j];
                let row_j = b[j];
                for (v, bj) in b[i].iter_mut().zip(row_j) {
                    *v -= u * bj;
                }
            }
            let inverse = self.inverse_diagonal[i];
            for v in &mut b[i] {
                *v *= inverse;
            }
        }
    }

    /// Solve `A x = b` in place.
    #[inline(always)]
    pub fn solve(&self, b: &mut [f64; K]) {
        // Gather `P b` entry by entry (the row exchanges as one permutation).
        let mut x: [f64; K] = std::array::from_fn(|i| b[self.permutation[i]]);
        for i in 0..K {
            let mut s = x[i];
            for j in 0..i {
                s -= self.lu[i][j] * x[j];
            }
            x[i] = s;
        }
        for i in (0..K).rev() {
            let mut s = x[i];
            for j in i + 1..K {
                s -= self.lu[i][j] * x[j];
            }
            x[i] = s * self.inverse_diagonal[i];
        }
        *b = x;
    }
}

/// Pivot `d_j` of either LDLᵀ path: singular unless above `tiny` (`NaN` too); else kept in
/// `d` and as `1/d_j` in `inverse_diagonal`, which is returned.
#[inline(always)]
fn keep_pivot<const K: usize>(
    j: usize,
    pivot: f64,
    tiny: f64,
    scale: f64,
    d: &mut [f64; K],
    inverse_diagonal: &mut [f64; K],
) -> Result<f64, Singular> {
    if !(pivot > tiny) {
        return Err(Singular {
            row: j,
            pivot,
            scale,
        });
    }
    d[j] = pivot;
    let inverse = 1.0 / pivot;
    inverse_diagonal[j] = inverse;
    Ok(inverse)
}

/// `A = L D Lᵀ` of a symmetric positive definite `K × K` matrix (unit lower `L`, stored below
/// the diagonal; `1/d_j` kept for the solves).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ldlt<const K: usize> {
    l: [[f64; K]; K],
    inverse_diagonal: [f64; K],
}

impl<const K: usize> Ldlt<K> {
    /// An identity factorization.
    pub fn new() -> Self {
        Ldlt {
            l: [[0.0; K]; K],
            inverse_diagonal: [1.0; K],
        }
    }

    /// Factor `a` (its lower triangle is read). A pivot `d_j` not above `1e-13 · max_k a_kk`
    /// (not positive definite to working precision) or non-finite is singular.
    #[inline(always)]
    pub fn factor(&mut self, a: &[[f64; K]; K]) -> Result<(), Singular> {
        let scale = (0..K).fold(0.0_f64, |m, k| m.max(a[k][k].abs()));
        if !scale.is_finite() {
            return Err(Singular {
                row: 0,
                pivot: f64::NAN,
                scale,
            });
        }
        let tiny = 1e-13 * scale.max(f64::MIN_POSITIVE);
        if K > UNROLLED {
            return self.factor_large(a, tiny, scale);
        }
        // Left-looking by columns on a local copy: v_i = a_ij − Σ_{k<j} l_ik d_k l_jk for
        // i ≥ j. Full constant ranges with the triangle as a condition let the compiler unroll
        // for small `K`.
        let mut l = [[0.0; K]; K];
        let mut d = [0.0; K];
        for j in 0..K {
            let mut weighted = [0.0; K];
            for k in 0..K {
                if k < j {
                    weighted[k] = l[j][k] * d[k];
                }
            }
            let mut pivot = a[j][j];
            for k in 0..K {
                if k < j {
                    pivot -= l[j][k] * weighted[k];
                }
            }
            let inverse = keep_pivot(j, pivot, tiny, scale, &mut d, &mut self.inverse_diagonal)?;
            for i in 0..K {
                if i > j {
                    let mut v = a[i][j];
                    for k in 0..K {
                        if k < j {
                            v -= l[i][k] * weighted[k];
                        }
                    }
                    l[i][j] = v * inverse;
                }
            }
        }
        self.l = l;
        Ok(())
    }

    /// [`Ldlt::factor`] above [`UNROLLED`]: the same left-looking columns over the triangle
    /// itself, in place, each sum as four partial sums ([`dot`]). At `K = 21` (the 20-link
    /// pendulum on a cart) the factorization and solve are chains of dependent multiply–adds,
    /// which their latency bounds, not their count. After an error the factors are partly
    /// overwritten (the callers factor again before the next solve).
    fn factor_large(&mut self, a: &[[f64; K]; K], tiny: f64, scale: f64) -> Result<(), Singular> {
        let mut d = [0.0; K];
        let mut weighted = [0.0; K];
        for j in 0..K {
            let (_, rest) = self.l.split_at_mut(j);
            let (row_j, below) = rest.split_at_mut(1);
            let row_j = &row_j[0];
            for ((w, &ljk), &dk) in weighted[..j].iter_mut().zip(&row_j[..j]).zip(&d[..j]) {
                *w = ljk * dk;
            }
            let pivot = a[j][j] - dot(&row_j[..j], &weighted[..j]);
            let inverse = keep_pivot(j, pivot, tiny, scale, &mut d, &mut self.inverse_diagonal)?;
            for (row_i, a_i) in below.iter_mut().zip(&a[j + 1..]) {
                row_i[j] = (a_i[j] - dot(&row_i[..j], &weighted[..j])) * inverse;
            }
        }
        Ok(())
    }

    /// [`Ldlt::solve`] above [`UNROLLED`]: forward substitution by rows with [`dot`], the back
    /// substitution by rows of `L` as updates of the entries above (no chain through them).
    fn solve_large(&self, b: &mut [f64; K]) {
        for i in 0..K {
            let (done, rest) = b.split_at_mut(i);
            rest[0] -= dot(&self.l[i][..i], done);
        }
        for (v, inverse) in b.iter_mut().zip(self.inverse_diagonal) {
            *v *= inverse;
        }
        for i in (0..K).rev() {
            let (above, rest) = b.split_at_mut(i);
            let x = rest[0];
            for (v, &l) in above.iter_mut().zip(&self.l[i][..i]) {
                *v -= l * x;
            }
        }
    }

    /// Solve `A x = b` in place.
    #[inline(always)]
    pub fn solve(&self, b: &mut [f64; K]) {
        if K > UNROLLED {
            self.solve_large(b);
            return;
        }
        for i in 0..K {
            let mut s = b[i];
            for k in 0..i {
                s -= self.l[i][k] * b[k];
            }
            b[i] = s;
        }
        for (v, inverse) in b.iter_mut().zip(self.inverse_diagonal) {
            *v *= inverse;
        }
        for i in (0..K).rev() {
            let mut s = b[i];
            for k in i + 1..K {
                s -= self.l[k][i] * b[k];
            }
            b[i] = s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix4, Vector4};

    /// Seeded uniform numbers in `[−1, 1)` (xorshift64).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    #[test]
    fn pivot_signs_and_rows_give_the_sign_of_nalgebras_determinant() {
        let mut next = uniform(0x9e37_79b9_7f4a_7c15);
        for _ in 0..50 {
            let a: [[f64; 4]; 4] = core::array::from_fn(|_| core::array::from_fn(|_| next()));
            let mut lu = Lu::<4>::new();
            lu.factor(&a).expect("regular");
            let rows = lu.pivot_rows();
            let mut negative = (0..4).filter(|&k| lu.pivot_is_negative(k)).count() % 2 == 1;
            for i in 0..4 {
                for j in i + 1..4 {
                    if rows[i] > rows[j] {
                        negative = !negative;
                    }
                }
            }
            let det = Matrix4::from_fn(|i, j| a[i][j]).determinant();
            assert!(det.abs() > 1e-12, "a regular sample");
            assert_eq!(negative, det < 0.0, "det = {det}");
        }
    }

    #[test]
    fn lu_solves_like_nalgebra_and_reports_singular_pivots() {
        // Needs pivoting: a zero leading entry.
        let a = [
            [0.0, 2.0, 1.0, 0.5],
            [1.0, 1.0, 0.0, -1.0],
            [3.0, 0.0, 4.0, 2.0],
            [0.5, -2.0, 1.0, 3.0],
        ];
        let mut lu = Lu::<4>::new();
        lu.factor(&a).expect("regular");
        let b = [1.0, -2.0, 0.5, 3.0];
        let mut x = b;
        lu.solve(&mut x);
        let reference = Matrix4::from_fn(|i, j| a[i][j])
            .lu()
            .solve(&Vector4::from_column_slice(&b))
            .expect("regular");
        for i in 0..4 {
            assert!((x[i] - reference[i]).abs() < 1e-14, "{x:?} vs {reference}");
        }
        let mut rows = [[1.0, 0.0], [-2.0, 1.0], [0.5, 0.0], [3.0, 2.0]];
        lu.solve_rows(&mut rows);
        for i in 0..4 {
            assert!((rows[i][0] - x[i]).abs() < 1e-15);
        }
        let mut second = [0.0, 1.0, 0.0, 2.0];
        lu.solve(&mut second);
        for i in 0..4 {
            assert!((rows[i][1] - second[i]).abs() < 1e-15);
        }
        let mut singular = a;
        singular[3] = [1.0, 1.0, 0.0, -1.0];
        assert!(lu.factor(&singular).is_err());
    }

    #[test]
    fn ldlt_solves_a_spd_system_and_rejects_an_indefinite_one() {
        let a = [[4.0, 1.0, 0.5], [1.0, 3.0, -0.2], [0.5, -0.2, 2.0]];
        let mut ldlt = Ldlt::<3>::new();
        ldlt.factor(&a).expect("positive definite");
        let mut x = [1.0, 2.0, 3.0];
        ldlt.solve(&mut x);
        for i in 0..3 {
            let ax: f64 = (0..3).map(|j| a[i][j] * x[j]).sum();
            assert!((ax - [1.0, 2.0, 3.0][i]).abs() < 1e-14);
        }
        let indefinite = [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(ldlt.factor(&indefinite).map_err(|s| s.row), Err(1));
    }

    /// Above `UNROLLED` (partial sums, in place): a 12 × 12 SPD system solved to rounding,
    /// three times over the earlier factors, and the first non-positive pivot reported.
    #[test]
    fn ldlt_above_the_unrolled_size_solves_and_reports_the_failing_pivot() {
        let mut next = uniform(0x2545_f491_4f6c_dd1d);
        let mut ldlt = Ldlt::<12>::new();
        for _ in 0..3 {
            // B Bᵀ + I: symmetric positive definite.
            let b: [[f64; 12]; 12] = core::array::from_fn(|_| core::array::from_fn(|_| next()));
            let a: [[f64; 12]; 12] = core::array::from_fn(|i| {
                core::array::from_fn(|j| {
                    (0..12).map(|k| b[i][k] * b[j][k]).sum::<f64>() + f64::from(u8::from(i == j))
                })
            });
            let rhs: [f64; 12] = core::array::from_fn(|_| next());
            ldlt.factor(&a).expect("positive definite");
            let mut x = rhs;
            ldlt.solve(&mut x);
            for i in 0..12 {
                let ax: f64 = (0..12).map(|j| a[i][j] * x[j]).sum();
                assert!((ax - rhs[i]).abs() < 1e-12, "row {i}: {ax} vs {}", rhs[i]);
            }
            let mut indefinite = a;
            indefinite[7][7] = -1.0;
            assert_eq!(ldlt.factor(&indefinite).map_err(|s| s.row), Err(7));
        }
    }

    #[test]
    fn dot_in_partial_sums_is_the_dot_product() {
        for n in 0..11 {
            let a: Vec<f64> = (0..n).map(|i| f64::from(i) + 0.5).collect();
            let b: Vec<f64> = (0..n).map(|i| 2.0 - f64::from(i)).collect();
            let want: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert_eq!(dot(&a, &b), want, "n = {n}");
        }
    }
}
