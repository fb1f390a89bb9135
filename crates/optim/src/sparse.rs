//! The one place the crate assembles Clarabel's constraint matrices: rows of (column, value)
//! entries turned into a CSC matrix by `CscMatrix::new_from_triplets`.

use clarabel::algebra::CscMatrix;

/// Triplets of an `m × n` matrix, added row by row.
#[derive(Debug, Clone, Default)]
pub(crate) struct Triplets {
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    m: usize,
}

impl Triplets {
    /// An empty matrix with room for `capacity` entries.
    pub(crate) fn with_capacity(capacity: usize) -> Self {
        Self {
            rows: Vec::with_capacity(capacity),
            cols: Vec::with_capacity(capacity),
            vals: Vec::with_capacity(capacity),
            m: 0,
        }
    }

    /// Appends a row of `(column, value)` entries (zeros are left out; repeated columns are
    /// summed); returns its index.
    pub(crate) fn push_row(&mut self, entries: impl IntoIterator<Item = (usize, f64)>) -> usize {
        let r = self.m;
        for (c, v) in entries {
            if v != 0.0 {
                self.rows.push(r);
                self.cols.push(c);
                self.vals.push(v);
            }
        }
        self.m += 1;
        r
    }

    /// The CSC matrix with `n` columns (every column index must be below `n`).
    pub(crate) fn csc(self, n: usize) -> CscMatrix<f64> {
        CscMatrix::new_from_triplets(self.m, n, self.rows, self.cols, self.vals)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triplets_match_a_dense_matrix() {
        // [[1, 0, 2], [0, 0, 0], [0, 3, 4]], the 3 entered as 1 + 2.
        let mut t = Triplets::with_capacity(5);
        t.push_row([(0, 1.0), (2, 2.0)]);
        t.push_row([(1, 0.0)]);
        t.push_row([(1, 1.0), (2, 4.0), (1, 2.0)]);
        let a = t.csc(3);
        assert_eq!((a.m, a.n), (3, 3));
        assert_eq!(a.colptr, vec![0, 1, 2, 4]);
        assert_eq!(a.rowval, vec![0, 2, 0, 2]);
        approx::assert_relative_eq!(a.nzval.as_slice(), [1.0, 3.0, 2.0, 4.0].as_slice());
    }
}
