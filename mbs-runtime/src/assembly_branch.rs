//! The assembly branch a coordinate-partitioning loop closure follows.
//!
//! A closed loop has several assemblies for the same minimal coordinates (a dyad's elbow up or
//! down, an actuator of length `l` at angle `β` or of length `−l` at `β + π`). Newton from a
//! poor warm start can converge onto another one without any error: the loops are closed, the
//! motion is wrong. Along any path of regular configurations `det C_d` keeps its sign, and two
//! assemblies of one loop are separated by singular ones, so a sign change of `det C_d` between
//! two closures means a jump.
//!
//! One determinant is not enough: with two independent loops (the PTS's two actuators) both
//! flipping at once leaves `det C_d` unchanged. So the sign is kept per *block*: the dependent
//! columns that closing conditions couple (union–find over the structural nonzeros of `C_d`).
//! For a matrix block-diagonal up to permutations, LU with partial pivoting never mixes blocks
//! (a column of block `b` has nonzeros only in rows of `b`, and elimination fills only within
//! `b`), so block `b`'s determinant is `sgn(π_b) Π_{k ∈ b} u_kk`, where `π_b` orders the rows
//! its pivot steps chose. The structure is read from `C_d` at a generic configuration (the
//! reference one, perturbed), where a zero entry is a structural zero.

/// Union–find of the dependent columns over the nonzeros of a `q × q` matrix `entry(row,
/// column)`: `block[k]` is the smallest column index of column `k`'s block.
pub(crate) fn column_blocks(q: usize, entry: impl Fn(usize, usize) -> f64, block: &mut [usize]) {
    for (k, b) in block.iter_mut().enumerate().take(q) {
        *b = k;
    }
    let root = |block: &[usize], mut k: usize| {
        while block[k] != k {
            k = block[k];
        }
        k
    };
    for row in 0..q {
        let mut first: Option<usize> = None;
        for column in 0..q {
            if entry(row, column) == 0.0 {
                continue;
            }
            match first {
                None => first = Some(column),
                Some(f) => {
                    let (a, b) = (root(block, f), root(block, column));
                    let (low, high) = if a < b { (a, b) } else { (b, a) };
                    block[high] = low;
                }
            }
        }
    }
    for k in 0..q {
        block[k] = root(block, k);
    }
}

/// The determinant signs of the blocks as a bit pattern (bit `b mod 64` flipped for each
/// negative block whose root column is `b`), from an LU factorization `P A = L U`:
/// `row_at(k)` is the row of `A` that pivot step `k` chose (`(P A)_k = A_{row_at(k)}`), and
/// `negative_pivot(k)` whether `u_kk < 0`.
pub(crate) fn block_signs(
    block: &[usize],
    row_at: impl Fn(usize) -> usize,
    negative_pivot: impl Fn(usize) -> bool,
) -> u64 {
    let q = block.len();
    let mut pattern = 0_u64;
    for k in 0..q {
        let b = block[k];
        let mut negative = negative_pivot(k);
        // Inversions of the chosen rows within the block: pairs j < k of the block whose
        // rows come in decreasing order.
        for j in 0..k {
            if block[j] == b && row_at(j) > row_at(k) {
                negative = !negative;
            }
        }
        if negative {
            pattern ^= 1 << (b % 64);
        }
    }
    pattern
}

/// The branch check of both loop closures: `pattern` (from [`block_signs`]) against the
/// `held` branch, if any. Returns the pattern to record as the last closure's branch.
pub(crate) fn follow(
    held: Option<u64>,
    pattern: u64,
    time: f64,
) -> Result<u64, crate::RuntimeError> {
    match held {
        Some(branch) if branch != pattern => {
            Err(crate::RuntimeError::ClosureBranchChanged { time })
        }
        _ => Ok(pattern),
    }
}

/// A generic configuration near `reference` for reading `C_d`'s structure: every coordinate
/// moved by a seeded, irrational-looking amount (so that no trigonometric or product term
/// vanishes by coincidence, as at the symmetric reference of many models).
pub(crate) fn generic_configuration(reference: &[f64], out: &mut [f64]) {
    let mut state = 0x5851_f42d_4c95_7f2d_u64;
    for (o, &r) in out.iter_mut().zip(reference) {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let unit = (state >> 11) as f64 / (1u64 << 53) as f64;
        *o = r + (0.013 + 0.021 * unit) * (1.0 + r.abs());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// Signs of the blocks' determinants computed directly (nalgebra), as the same bit pattern.
    fn direct(a: &DMatrix<f64>, block: &[usize]) -> u64 {
        let q = a.nrows();
        let mut pattern = 0;
        for b in 0..q {
            let columns: Vec<usize> = (0..q).filter(|&k| block[k] == b).collect();
            if columns.is_empty() {
                continue;
            }
            let rows: Vec<usize> = (0..q)
                .filter(|&i| columns.iter().any(|&k| a[(i, k)] != 0.0))
                .collect();
            assert_eq!(rows.len(), columns.len());
            let sub = DMatrix::from_fn(rows.len(), columns.len(), |i, j| a[(rows[i], columns[j])]);
            if sub.determinant() < 0.0 {
                pattern ^= 1 << b;
            }
        }
        pattern
    }

    #[test]
    fn block_signs_from_lu_equal_the_blocks_determinants() {
        // Two 2 × 2 loops and a 1 × 1 one, rows and columns interleaved; the signs of each block
        // flipped in turn (a mirrored assembly of that loop).
        let base = [
            (0, 0, 1.0),
            (0, 3, -2.0),
            (2, 0, 0.5),
            (2, 3, 3.0),
            (1, 1, -1.5),
            (1, 4, 2.5),
            (4, 1, 1.0),
            (4, 4, 0.25),
            (3, 2, -4.0),
        ];
        for flip in 0..8_u32 {
            let mut a = DMatrix::zeros(5, 5);
            for &(i, j, v) in &base {
                // Negating a column negates its block's determinant.
                let negate = (j == 0 && flip & 1 != 0)
                    || (j == 1 && flip & 2 != 0)
                    || (j == 2 && flip & 4 != 0);
                a[(i, j)] = if negate { -v } else { v };
            }
            let mut block = [0; 5];
            column_blocks(5, |i, j| a[(i, j)], &mut block);
            assert_eq!(block, [0, 1, 2, 0, 1]);
            let mut lu = crate::dense::Lu::new(5);
            lu.matrix_mut().copy_from(&a);
            lu.factor().unwrap();
            let mut rows = [0; 5];
            lu.pivot_rows(&mut rows);
            let pattern = block_signs(&block, |k| rows[k], |k| lu.pivot(k) < 0.0);
            assert_eq!(pattern, direct(&a, &block), "flip {flip:03b}");
        }
    }

    #[test]
    fn one_coupled_block_is_the_whole_determinant() {
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 4.0]);
        let mut block = [0; 3];
        column_blocks(3, |i, j| a[(i, j)], &mut block);
        assert_eq!(block, [0, 0, 0]);
        let mut lu = crate::dense::Lu::new(3);
        lu.matrix_mut().copy_from(&a);
        lu.factor().unwrap();
        let mut rows = [0; 3];
        lu.pivot_rows(&mut rows);
        let pattern = block_signs(&block, |k| rows[k], |k| lu.pivot(k) < 0.0);
        assert_eq!(pattern == 1, a.determinant() < 0.0);
    }
}
