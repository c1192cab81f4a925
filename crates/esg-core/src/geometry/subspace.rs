//! Range and null spaces by the singular value decomposition.

use nalgebra::{DMatrix, SVD};

use super::RANK_TOLERANCE;
use crate::error::{Error, NumericalMethod, Result, SolverStatus};

/// Implicit-QR sweeps allowed to the SVD of one small matrix (it needs a few dozen); beyond, it is
/// reported as not converged instead of looping (nalgebra's default is no limit).
const MAX_SVD_SWEEPS: usize = 10_000;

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
    pub fn range_of(a: &DMatrix<f64>) -> Result<Self> {
        Self::range_with_cutoff(a, |sigma_max| RANK_TOLERANCE * sigma_max)
    }

    /// The range of `a`, with singular values at most `relative · σ_max` counted as zero.
    pub fn range_of_relative(a: &DMatrix<f64>, relative: f64) -> Result<Self> {
        Self::range_with_cutoff(a, |sigma_max| relative * sigma_max)
    }

    /// The range of `a`, with singular values below the absolute `tolerance` counted as zero (for
    /// matrices whose scale is known, e.g. rows cut from an orthonormal matrix).
    pub fn range_of_absolute(a: &DMatrix<f64>, tolerance: f64) -> Result<Self> {
        Self::range_with_cutoff(a, |_| tolerance)
    }

    fn range_with_cutoff(a: &DMatrix<f64>, cutoff: impl Fn(f64) -> f64) -> Result<Self> {
        let (d, n) = a.shape();
        crate::error::ensure_finite("matrix entry in a range computation", a.as_slice())?;
        // Pad with zero columns so that U is square and also spans the complement.
        let mut padded = DMatrix::zeros(d, n + d);
        padded.columns_mut(0, n).copy_from(a);
        let svd = SVD::try_new(padded, true, false, f64::EPSILON * 5.0, MAX_SVD_SWEEPS).ok_or(Error::NotConverged {
            method: NumericalMethod::SingularValueDecomposition,
            status: SolverStatus::IterationLimit { iterations: MAX_SVD_SWEEPS },
        })?;
        let Some(u) = svd.u else { return Err(Error::Internal { what: "the SVD returned no U although asked for it".into() }) };
        let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
        order.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
        let sigma_max = order.first().map_or(0.0, |&i| svd.singular_values[i]);
        let threshold = cutoff(sigma_max);
        let rank = order.iter().take_while(|&&i| svd.singular_values[i] > threshold && sigma_max > 0.0).count();
        let pick_u = |cols: &[usize]| DMatrix::from_fn(d, cols.len(), |i, j| u[(i, cols[j])]);
        Ok(Self {
            basis: pick_u(&order[..rank]),
            complement: pick_u(&order[rank..d]),
            singular_values: order[..rank].iter().map(|&i| svd.singular_values[i]).collect(),
        })
    }

    /// The null space of `a` (n×k orthonormal columns), the complement of its row space.
    pub fn null_space_of(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
        Ok(Self::range_of(&a.transpose())?.complement)
    }

    /// Dimension r of the subspace.
    pub fn rank(&self) -> usize {
        self.basis.ncols()
    }
}
