//! Polyhedral sets in H-representation, relative to their affine hull.

use nalgebra::{DMatrix, DVector};

/// The convex set { x : A x ≤ b, E x = 0 } in R^D: unit-norm facet normals in the rows of A, offsets b
/// (all positive: the origin lies in the relative interior), and orthonormal rows E spanning the
/// directions in which the set is flat (empty for a full-dimensional set).
#[derive(Clone, Debug, PartialEq)]
pub struct Halfspaces {
    /// m×D facet normals (unit rows).
    pub normals: DMatrix<f64>,
    /// m offsets.
    pub offsets: DVector<f64>,
    /// k×D orthonormal rows: E x = 0 on the set.
    pub equalities: DMatrix<f64>,
}

impl Halfspaces {
    /// Ambient dimension D.
    pub fn dim(&self) -> usize {
        self.normals.ncols()
    }

    /// The slice { x ∈ R^d : (x, 0) ∈ self } through the first `d` coordinates — the strong-sense set
    /// when the trailing coordinates are the angular velocity.
    pub fn slice_leading(&self, d: usize) -> Self {
        let mut rows = Vec::new();
        let mut offsets = Vec::new();
        for (row, &b) in self.normals.row_iter().zip(self.offsets.iter()) {
            let a = row.columns(0, d).into_owned();
            let norm = a.norm();
            // A row that vanishes on the slice reads 0 ≤ b, always true.
            if norm > super::RANK_TOLERANCE {
                rows.push(a / norm);
                offsets.push(b / norm);
            }
        }
        let eq = self.equalities.columns(0, d).into_owned();
        // The rows of E were orthonormal, so the scale of what remains of them is known.
        let equalities = super::Subspace::range_of_absolute(&eq.transpose(), super::RANK_TOLERANCE).basis.transpose();
        let normals = if rows.is_empty() { DMatrix::zeros(0, d) } else { DMatrix::from_rows(&rows) };
        Self { normals, offsets: DVector::from_vec(offsets), equalities }.deduplicated()
    }

    /// Removes repeated rows (same normal and offset to 1e-12).
    pub fn deduplicated(self) -> Self {
        let mut keep: Vec<usize> = Vec::new();
        for i in 0..self.normals.nrows() {
            let duplicate = keep.iter().any(|&j| {
                (self.normals.row(i) - self.normals.row(j)).norm() < 1e-12
                    && (self.offsets[i] - self.offsets[j]).abs() <= 1e-12 * self.offsets[j].abs().max(1.0)
            });
            if !duplicate {
                keep.push(i);
            }
        }
        Self { normals: self.normals.select_rows(&keep), offsets: self.offsets.select_rows(&keep), equalities: self.equalities }
    }
}
