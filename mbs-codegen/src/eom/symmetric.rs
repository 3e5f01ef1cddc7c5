//! [`SymmetricEntries`]: a symmetric `n × n` matrix of expressions (the derivation's `M^b`)
//! stored by the entries that are not the zero expression, row by row. A tree's `M^b` is
//! mostly zero: a diagonal one of 10 000 bodies holds 10⁴ entries here, not the 10⁸ of a dense
//! table, and every pass over it (the prescribed motions' substitution, the residual
//! `M ÿ + k − q`, the emission plans) costs its entries rather than `n²`.

use std::collections::BTreeMap;

use crate::symbolic::ExprId;

/// A symmetric matrix of expressions: `get(i, j) == get(j, i)`, the zero expression where
/// nothing was set.
#[derive(Clone, Debug)]
pub struct SymmetricEntries {
    /// The zero expression of the arena the entries live in.
    zero: ExprId,
    /// Row `i`: its entries `j → M[i][j]` of both triangles that are not `zero`, by column.
    rows: Vec<BTreeMap<usize, ExprId>>,
}

impl SymmetricEntries {
    /// An `n × n` matrix of `zero` (the arena's zero expression).
    pub fn new(n: usize, zero: ExprId) -> Self {
        SymmetricEntries {
            zero,
            rows: vec![BTreeMap::new(); n],
        }
    }

    /// `n`.
    pub fn dimension(&self) -> usize {
        self.rows.len()
    }

    /// `M[i][j]` (the zero expression where nothing was set). Panics if `i` or `j` is not
    /// below `n`.
    pub fn get(&self, i: usize, j: usize) -> ExprId {
        assert!(
            j < self.rows.len(),
            "column {j} of a {0} × {0} matrix",
            self.rows.len()
        );
        self.rows[i].get(&j).copied().unwrap_or(self.zero)
    }

    /// Set `M[i][j]` and `M[j][i]` to `entry` (the zero expression removes the entry).
    pub fn set(&mut self, i: usize, j: usize, entry: ExprId) {
        assert!(
            i < self.rows.len() && j < self.rows.len(),
            "entry ({i}, {j}) of a {0} × {0} matrix",
            self.rows.len()
        );
        if entry == self.zero {
            self.rows[i].remove(&j);
            self.rows[j].remove(&i);
        } else {
            self.rows[i].insert(j, entry);
            self.rows[j].insert(i, entry);
        }
    }

    /// The stored entries `(j, M[i][j])` of row `i` (both triangles), by column.
    pub fn row(&self, i: usize) -> impl Iterator<Item = (usize, ExprId)> + '_ {
        self.rows[i].iter().map(|(&j, &e)| (j, e))
    }

    /// The stored entries `(i, j, M[i][j])` of the upper triangle (`i ≤ j`), row by row.
    pub fn upper(&self) -> impl Iterator<Item = (usize, usize, ExprId)> + '_ {
        self.rows
            .iter()
            .enumerate()
            .flat_map(|(i, row)| row.range(i..).map(move |(&j, &e)| (i, j, e)))
    }

    /// Apply `f` to every stored entry of the upper triangle, row by row (and mirror it); an
    /// entry `f` makes the zero expression is removed.
    pub fn update(&mut self, mut f: impl FnMut(ExprId) -> ExprId) {
        let upper: Vec<(usize, usize, ExprId)> = self.upper().collect();
        for (i, j, e) in upper {
            let new = f(e);
            self.set(i, j, new);
        }
    }

    /// The dense rows `M[i][j]` (`n²` entries: for small models, tests and inspection).
    pub fn to_rows(&self) -> Vec<Vec<ExprId>> {
        let n = self.rows.len();
        (0..n)
            .map(|i| (0..n).map(|j| self.get(i, j)).collect())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::SymmetricEntries;
    use crate::symbolic::Arena;

    #[test]
    fn entries_are_symmetric_sparse_and_ordered() {
        let mut arena = Arena::new();
        let zero = arena.zero();
        let (a, b, c) = (arena.num(1.5), arena.num(2.5), arena.num(3.5));
        let mut m = SymmetricEntries::new(4, zero);
        m.set(2, 1, a);
        m.set(0, 0, b);
        m.set(3, 2, c);
        assert_eq!(m.get(1, 2), a);
        assert_eq!(m.get(2, 1), a);
        assert_eq!(m.get(3, 3), zero);
        assert_eq!(
            m.upper().collect::<Vec<_>>(),
            [(0, 0, b), (1, 2, a), (2, 3, c)]
        );
        assert_eq!(m.row(2).collect::<Vec<_>>(), [(1, a), (3, c)]);
        m.set(1, 2, zero);
        assert_eq!(m.get(2, 1), zero);
        assert_eq!(m.row(1).count(), 0);
        let dense = m.to_rows();
        assert_eq!(dense[0][0], b);
        assert_eq!(dense[3][2], c);
        assert_eq!(dense.iter().flatten().filter(|&&e| e != zero).count(), 3);
        // Every stored entry updated once, the zero ones dropped.
        let mut calls = 0;
        m.update(|e| {
            calls += 1;
            if e == b { zero } else { e }
        });
        assert_eq!(calls, 2);
        assert_eq!(m.get(0, 0), zero);
        assert_eq!(m.get(2, 3), c);
    }
}
