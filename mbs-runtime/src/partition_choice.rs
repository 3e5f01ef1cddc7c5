//! Choosing the independent (minimal) coordinates of a closed loop from its closing Jacobian
//! `C = ∂c/∂y^b` (q × f^b): QR with column pivoting (Businger–Golub) picks the `q` columns that
//! span `C`'s range best — at each step the column with the largest part orthogonal to those
//! already picked — and makes them the dependent coordinates; the others are the minimal ones.
//! The dependent block `C_d` is then as well conditioned as a greedy choice can make it, which
//! is what Newton on `c(y^b) = 0` and the solves with `C_d` need.
//!
//! Written here rather than with `nalgebra::ColPivQR`: only the pivot order is needed, and
//! that is a dozen lines of modified Gram–Schmidt over the columns, while `ColPivQR` hands the
//! order out only as a sequence of transpositions to be replayed.

use nalgebra::DMatrix;

use crate::closed_loop::figure_scales;
use crate::error::RuntimeError;
use crate::model::Multibody;

/// A partition of `y^b` into minimal and dependent coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct PartitionChoice {
    /// Indices into `y^b` of the minimal coordinates, ascending.
    pub minimal: Vec<usize>,
    /// Indices into `y^b` of the dependent coordinates, ascending.
    pub dependent: Vec<usize>,
    /// `σ_min / σ_max` of the dependent block `C_d` (1 is perfect, 0 singular).
    pub conditioning: f64,
}

/// [`choose_partition`] on the closing Jacobian `cj` of `model` scaled as the pivot figure
/// scales it ([`crate::closed_loop::figure_scales`]: rows by the closing conditions' scales,
/// columns by the coordinates'): what the closures use, at the start
/// ([`crate::Partitioning::automatic`]) and at a re-partition. Column-pivoted QR compares
/// column norms, which in the raw `C` mix m/m with m/rad; scaled, the choice is the same in
/// any units. The `conditioning` is that of the scaled block.
pub fn choose_partition_for<M: Multibody + ?Sized>(
    model: &M,
    cj: &DMatrix<f64>,
) -> Result<PartitionChoice, RuntimeError> {
    let (rows, columns) = figure_scales(model);
    if rows.len() != cj.nrows() || columns.len() != cj.ncols() {
        return Err(RuntimeError::InvalidArgument {
            message: format!(
                "closing Jacobian of {} × {} for a model with q = {}, f^b = {}",
                cj.nrows(),
                cj.ncols(),
                rows.len(),
                columns.len()
            ),
        });
    }
    let scaled = DMatrix::from_fn(cj.nrows(), cj.ncols(), |r, j| {
        cj[(r, j)] * columns[j] / rows[r]
    });
    choose_partition(&scaled)
}

/// Choose the dependent coordinates as the pivot columns of a column-pivoted QR of `cj`
/// (`q × f^b`). An error if `C` has rank below `q` (relative to its largest column) at this
/// configuration: no partition can close the loops there.
pub fn choose_partition(cj: &DMatrix<f64>) -> Result<PartitionChoice, RuntimeError> {
    let (q, n) = cj.shape();
    if cj.iter().any(|v| !v.is_finite()) {
        return Err(RuntimeError::InvalidArgument {
            message: "the closing Jacobian is not finite; no partition can be chosen".into(),
        });
    }
    let mut columns: Vec<Vec<f64>> = (0..n)
        .map(|j| cj.column(j).iter().copied().collect())
        .collect();
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let largest = columns.iter().map(|c| norm(c)).fold(0.0, f64::max);
    let mut picked = Vec::with_capacity(q);
    for step in 0..q {
        let (best, size) = (0..n)
            .filter(|j| !picked.contains(j))
            .map(|j| (j, norm(&columns[j])))
            .fold((usize::MAX, -1.0), |b, c| if c.1 > b.1 { c } else { b });
        // A remaining part below √ε of the largest column is rounding, not rank.
        if best == usize::MAX || !(size > f64::EPSILON.sqrt() * largest) {
            return Err(RuntimeError::SingularClosingJacobian {
                time: 0.0,
                constraint: step,
                at: format!("column-pivoting step {step} (of {q} closing conditions)"),
                pivot: size.max(0.0),
                residual: f64::NAN,
                partition: None,
            });
        }
        picked.push(best);
        let unit: Vec<f64> = columns[best].iter().map(|x| x / size).collect();
        for j in 0..n {
            if !picked.contains(&j) {
                let projection: f64 = unit.iter().zip(&columns[j]).map(|(a, b)| a * b).sum();
                for (x, u) in columns[j].iter_mut().zip(&unit) {
                    *x -= projection * u;
                }
            }
        }
    }
    let mut dependent = picked;
    dependent.sort_unstable();
    let minimal: Vec<usize> = (0..n).filter(|j| !dependent.contains(j)).collect();
    let block = DMatrix::from_fn(q, q, |r, k| cj[(r, dependent[k])]);
    Ok(PartitionChoice {
        minimal,
        dependent,
        conditioning: crate::error::conditioning(block),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_the_columns_that_span_the_range() {
        // c = [y0 − y2, y1]: y1 must be dependent (the only column with a second-row entry),
        // then y0 or y2 (equal size), the first of the two wins; y3 moves nothing.
        let cj = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, -1.0, 0.0, 0.0, 2.0, 0.0, 0.0]);
        let choice = choose_partition(&cj).unwrap();
        assert_eq!(choice.dependent, [0, 1]);
        assert_eq!(choice.minimal, [2, 3]);
        // C_d = diag(1, 2): σ_min / σ_max = 1/2.
        assert!((choice.conditioning - 0.5).abs() < 1e-15);
    }

    #[test]
    fn a_rank_deficient_jacobian_is_an_error() {
        // Two equal rows: rank 1 < q = 2.
        let cj = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 0.5, 1.0, 2.0, 0.5]);
        assert!(matches!(
            choose_partition(&cj),
            Err(RuntimeError::SingularClosingJacobian { constraint: 1, .. })
        ));
    }
}
