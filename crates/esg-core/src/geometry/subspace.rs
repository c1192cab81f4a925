//! Range and null spaces by the singular value decomposition.

use nalgebra::DMatrix;

use super::RANK_TOLERANCE;

/// An orthonormal basis of the range of a D×n matrix A (singular values above
/// `RANK_TOLERANCE · σ_max`), and one of its orthogonal complement.
#[derive(Clone, Debug)]
pub struct Subspace {
    /// D×r, orthonormal columns spanning range(A).
    pub basis: DMatrix<f64>,
    /// D×(D−r), orthonormal columns spanning range(A)^⊥.
    pub complement: DMatrix<f64>,
    /// The r non-zero singular values, largest first.
    pub singular_values: Vec<f64>,
}

impl Subspace {
    /// The range of `a`, with singular values below `RANK_TOLERANCE · σ_max` counted as zero.
    pub fn range_of(a: &DMatrix<f64>) -> Self {
        Self::range_with_cutoff(a, |sigma_max| RANK_TOLERANCE * sigma_max)
    }

    /// The range of `a`, with singular values below the absolute `tolerance` counted as zero (for
    /// matrices whose scale is known, e.g. rows cut from an orthonormal matrix).
    pub fn range_of_absolute(a: &DMatrix<f64>, tolerance: f64) -> Self {
        Self::range_with_cutoff(a, |_| tolerance)
    }

    fn range_with_cutoff(a: &DMatrix<f64>, cutoff: impl Fn(f64) -> f64) -> Self {
        let (d, n) = a.shape();
        // Pad with zero columns so that U is square and also spans the complement.
        let mut padded = DMatrix::zeros(d, n + d);
        padded.columns_mut(0, n).copy_from(a);
        let svd = padded.svd(true, false);
        let u = svd.u.expect("SVD with U");
        let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
        order.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
        let sigma_max = order.first().map_or(0.0, |&i| svd.singular_values[i]);
        let threshold = cutoff(sigma_max);
        let rank = order.iter().take_while(|&&i| svd.singular_values[i] > threshold && sigma_max > 0.0).count();
        let pick_u = |cols: &[usize]| DMatrix::from_fn(d, cols.len(), |i, j| u[(i, cols[j])]);
        Self {
            basis: pick_u(&order[..rank]),
            complement: pick_u(&order[rank..d]),
            singular_values: order[..rank].iter().map(|&i| svd.singular_values[i]).collect(),
        }
    }

    /// The null space of `a` (n×k orthonormal columns), the complement of its row space.
    pub fn null_space_of(a: &DMatrix<f64>) -> DMatrix<f64> {
        Self::range_of(&a.transpose()).complement
    }

    /// Dimension r of the subspace.
    pub fn rank(&self) -> usize {
        self.basis.ncols()
    }

}
