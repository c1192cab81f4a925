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
    pub fn slice_leading(&self, d: usize) -> crate::error::Result<Self> {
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
        let equalities = super::Subspace::range_of_absolute(&eq.transpose(), super::RANK_TOLERANCE)?.basis.transpose();
        let normals = if rows.is_empty() { DMatrix::zeros(0, d) } else { DMatrix::from_rows(&rows) };
        Ok(Self { normals, offsets: DVector::from_vec(offsets), equalities }.deduplicated())
    }

    /// Removes repeated rows (normals within `tolerances::SAME_NORMAL`, offsets within the same
    /// relative tolerance), in O(m log m): rows sorted by the projection of their normal on a fixed
    /// generic direction, each compared only with the rows whose projections lie within the tolerance.
    pub fn deduplicated(self) -> Self {
        let (m, dim) = self.normals.shape();
        let tol = super::tolerances::SAME_NORMAL;
        let p: Vec<f64> = (0..dim).map(|i| ((i as f64 + 1.0) * 0.754_877_666_246_692_7).fract() + 0.1).collect();
        let key = |i: usize| (0..dim).map(|j| self.normals[(i, j)] * p[j]).sum::<f64>();
        let mut order: Vec<(f64, usize)> = (0..m).map(|i| (key(i), i)).collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut keep: Vec<(f64, usize)> = Vec::with_capacity(m);
        for (k, i) in order {
            let duplicate = keep.iter().rev().take_while(|(kj, _)| k - kj <= tol).any(|&(_, j)| {
                (self.normals.row(i) - self.normals.row(j)).norm() <= tol
                    && (self.offsets[i] - self.offsets[j]).abs() <= tol * self.offsets[j].abs()
            });
            if !duplicate {
                keep.push((k, i));
            }
        }
        // Back in the original order, so that output is reproducible and readable.
        let mut rows: Vec<usize> = keep.into_iter().map(|(_, i)| i).collect();
        rows.sort_unstable();
        Self { normals: self.normals.select_rows(&rows), offsets: self.offsets.select_rows(&rows), equalities: self.equalities }
    }
}
