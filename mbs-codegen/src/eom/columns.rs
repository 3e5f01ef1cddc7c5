//! Sparse Jacobian columns of one frame or point: one optional 3-vector per coordinate of the
//! model, stored only where the column is not exactly zero. A frame moves with the
//! coordinates of its own joint and its ancestors' only, so dense columns were `O(N)` per
//! frame and `O(N²)` for a model (3.2 GB for 10 000 independent bodies); these are the size
//! of the frame's ancestry.

use std::ops::{Index, IndexMut};

use super::vector::Vec3;

/// `columns[i]` is `None` where the column of coordinate `i` is exactly zero. Indexing reads
/// like the dense `Vec<Option<Vec3>>` it replaces; [`Columns::entries`] visits the non-zero
/// columns only, in coordinate order.
#[derive(Clone, Debug, Default)]
pub struct Columns {
    /// Number of coordinates of the model (the dense length).
    len: usize,
    /// `(coordinate, column)`, sorted by coordinate, no duplicates; a `None` here is a column
    /// written as zero.
    entries: Vec<(usize, Option<Vec3>)>,
}

/// What an absent column reads as.
static ZERO_COLUMN: Option<Vec3> = None;

impl Columns {
    /// All-zero columns for a model with `len` coordinates.
    #[must_use]
    pub fn new(len: usize) -> Self {
        Columns {
            len,
            entries: Vec::new(),
        }
    }

    /// The number of coordinates (the dense length), not the number of non-zero columns.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the model has no coordinates.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// How many columns are stored (the non-zero ones, and any written as zero).
    #[must_use]
    pub fn stored(&self) -> usize {
        self.entries.len()
    }

    /// The non-zero columns, in coordinate order.
    pub fn entries(&self) -> impl Iterator<Item = (usize, &Vec3)> + '_ {
        (self.entries.iter()).filter_map(|(i, c)| c.as_ref().map(|c| (*i, c)))
    }

    /// The coordinates with a non-zero column, in order.
    pub fn coordinates(&self) -> impl Iterator<Item = usize> + '_ {
        self.entries().map(|(i, _)| i)
    }

    /// Every column, zero or not, in coordinate order (`len` items, as the dense form).
    pub fn iter(&self) -> impl Iterator<Item = &Option<Vec3>> + '_ {
        (0..self.len).map(move |i| &self[i])
    }

    fn position(&self, i: usize) -> Result<usize, usize> {
        self.entries.binary_search_by_key(&i, |(j, _)| *j)
    }
}

impl Index<usize> for Columns {
    type Output = Option<Vec3>;

    fn index(&self, i: usize) -> &Option<Vec3> {
        assert!(i < self.len, "column {i} of {}", self.len);
        match self.position(i) {
            Ok(k) => &self.entries[k].1,
            Err(_) => &ZERO_COLUMN,
        }
    }
}

impl IndexMut<usize> for Columns {
    /// The column of coordinate `i`, stored (as zero) if it was not.
    fn index_mut(&mut self, i: usize) -> &mut Option<Vec3> {
        assert!(i < self.len, "column {i} of {}", self.len);
        let k = match self.position(i) {
            Ok(k) => k,
            Err(k) => {
                self.entries.insert(k, (i, None));
                k
            }
        };
        &mut self.entries[k].1
    }
}

impl FromIterator<Option<Vec3>> for Columns {
    /// From dense columns (one item per coordinate).
    fn from_iter<T: IntoIterator<Item = Option<Vec3>>>(items: T) -> Self {
        let mut len = 0;
        let mut entries = Vec::new();
        for (i, column) in items.into_iter().enumerate() {
            len = i + 1;
            if column.is_some() {
                entries.push((i, column));
            }
        }
        Columns { len, entries }
    }
}

/// The sorted union of the coordinates with a non-zero column in any of `columns`.
pub fn union_of_coordinates(columns: &[&Columns]) -> Vec<usize> {
    let mut all: Vec<usize> = columns.iter().flat_map(|c| c.coordinates()).collect();
    all.sort_unstable();
    all.dedup();
    all
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::Arena;

    #[test]
    fn reads_like_the_dense_form() {
        let mut arena = Arena::new();
        let one = arena.one();
        let column = [one, one, one];
        let dense = vec![None, Some(column), None, Some(column)];
        let sparse: Columns = dense.iter().copied().collect();
        assert_eq!(sparse.len(), 4);
        for (i, expected) in dense.iter().enumerate() {
            assert_eq!(&sparse[i], expected, "column {i}");
        }
        assert_eq!(sparse.iter().cloned().collect::<Vec<_>>(), dense);
        assert_eq!(sparse.coordinates().collect::<Vec<_>>(), vec![1, 3]);
        let mut written = Columns::new(4);
        written[3] = Some(column);
        written[1] = Some(column);
        written[2] = None;
        assert_eq!(written.iter().cloned().collect::<Vec<_>>(), dense);
        assert_eq!(written.coordinates().collect::<Vec<_>>(), vec![1, 3]);
        assert_eq!(
            union_of_coordinates(&[&written, &Columns::new(4)]),
            vec![1, 3]
        );
    }
}
