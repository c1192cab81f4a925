//! Range and null spaces by the singular value decomposition (one-sided Jacobi, `jacobi_svd.rs`, after
//! a Householder QR for tall matrices, `householder_jacobi.rs`).

use nalgebra::DMatrix;

use super::householder_jacobi::right_singular_of_tall;
use super::jacobi_svd::orthogonalize_columns;
use super::stack_or_heap::stack_or_heap;
use super::RANK_TOLERANCE;
use crate::error::Result;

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

    /// [`Subspace::range_of_relative`] of A given as its transpose `at` = Aᵀ (taken, not copied).
    pub(crate) fn range_of_transpose_relative(at: DMatrix<f64>, relative: f64) -> Result<Self> {
        Self::range_of_transpose_with_cutoff(at, |sigma_max| relative * sigma_max)
    }

    fn range_with_cutoff(a: &DMatrix<f64>, cutoff: impl Fn(f64) -> f64) -> Result<Self> {
        Self::range_of_transpose_with_cutoff(a.transpose(), cutoff)
    }

    fn range_of_transpose_with_cutoff(at: DMatrix<f64>, cutoff: impl Fn(f64) -> f64) -> Result<Self> {
        crate::error::ensure_finite("matrix entry in a range computation", at.as_slice())?;
        // Aᵀ V = W with orthogonal columns: A = V Wᵀ = Σ_j σ_j v_j (w_j/σ_j)ᵀ, so the columns of the
        // orthogonal D×D matrix V are the left singular vectors of A — with σ_j = ‖w_j‖ — and the
        // ones of zero σ_j span the complement. A tall Aᵀ (n > D, more joints than task dimensions)
        // is first reduced to its D×D triangular factor (`householder_jacobi.rs`: the same accuracy,
        // rotations of D-vectors instead of n-vectors).
        fn tall<const K: usize>(mut at: DMatrix<f64>, cutoff: impl Fn(f64) -> f64) -> Result<Subspace> {
            let r = right_singular_of_tall::<K>(&mut at)?;
            Ok(Subspace::from_decomposition(&r.sigma, |i, j| r.v[(i, j)], cutoff))
        }
        let (n, d) = at.shape();
        match d {
            1 if n > 1 => tall::<1>(at, cutoff),
            2 if n > 2 => tall::<2>(at, cutoff),
            3 if n > 3 => tall::<3>(at, cutoff),
            4 if n > 4 => tall::<4>(at, cutoff),
            5 if n > 5 => tall::<5>(at, cutoff),
            6 if n > 6 => tall::<6>(at, cutoff),
            _ => {
                let columns = orthogonalize_columns(at)?;
                Ok(Self::from_decomposition(&columns.singular_values(), |i, j| columns.v[(i, j)], cutoff))
            }
        }
    }

    /// The subspace from the singular values `sigma` (unsorted) and the orthogonal D×D matrix `v`
    /// of their singular vectors (as its entries (i, j)).
    fn from_decomposition(sigma: &[f64], v: impl Fn(usize, usize) -> f64, cutoff: impl Fn(f64) -> f64) -> Self {
        let d = sigma.len();
        let (mut order_stack, mut order_heap) = ([0; 8], Vec::new());
        let order = stack_or_heap(&mut order_stack, &mut order_heap, d, 0);
        for (j, o) in order.iter_mut().enumerate() {
            *o = j;
        }
        order.sort_by(|&i, &j| sigma[j].total_cmp(&sigma[i]));
        let sigma_max = order.first().map_or(0.0, |&i| sigma[i]);
        let threshold = cutoff(sigma_max);
        let rank = order.iter().take_while(|&&i| sigma[i] > threshold && sigma_max > 0.0).count();
        let pick = |cols: &[usize]| DMatrix::from_fn(d, cols.len(), |i, j| v(i, cols[j]));
        Self {
            basis: pick(&order[..rank]),
            complement: pick(&order[rank..]),
            singular_values: order[..rank].iter().map(|&i| sigma[i]).collect(),
        }
    }

    /// The same range with singular values at most `relative · σ_max` also counted as zero (a
    /// coarser cut of the same decomposition: its basis vectors move to the complement).
    pub fn truncated(&self, relative: f64) -> Self {
        let sigma_max = self.singular_values.first().copied().unwrap_or(0.0);
        let rank = self.singular_values.iter().take_while(|&&s| s > relative * sigma_max).count();
        let d = self.basis.nrows();
        let mut complement = DMatrix::zeros(d, d - rank);
        complement.columns_mut(0, self.rank() - rank).copy_from(&self.basis.columns(rank, self.rank() - rank));
        complement.columns_mut(self.rank() - rank, self.complement.ncols()).copy_from(&self.complement);
        Self { basis: self.basis.columns(0, rank).into_owned(), complement, singular_values: self.singular_values[..rank].to_vec() }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The shape matrix of the strong H1a set of a random 5-joint robot (yz axes + ω rows), to the
    /// last bit: nalgebra 0.35's SVD of it padded with zeros to 5×10 (the previous range computation)
    /// returns factors with ‖A − UΣVᵀ‖ = 1.07 and two singular values 0.1 % off. The
    /// range must reproduce B Bᵀ = U diag(σ²) Uᵀ, with U orthonormal and σ² the eigenvalues of B Bᵀ
    /// (nalgebra's symmetric eigensolver, an independent method; B is well conditioned, κ ≈ 42).
    #[test]
    fn range_of_a_strong_ellipsoid_shape_matrix() {
        #[rustfmt::skip]
        let b = DMatrix::from_row_slice(5, 5, &[
            -1.543914628913895, 7.762218359346766, -5.643652955033568, 13.260550010954535, 1.7380412396623377,
            -2.0595238390187864, 2.886783614866589, -3.3389708299519443, -8.401059593836408, -21.08815539553761,
            0.8351700319827912, -16.675782850719393, -8.152897877837141, -10.120183169523683, -84.03951025227937,
            15.088146551860623, -9.066942844712578, 3.5782999540422225, 8.753198885117065, 24.66345991426552,
            -8.395678444697172, -0.6041641029640505, -4.9080303297087475, 23.922933159505902, 137.08068658847665,
        ]);
        let s = Subspace::range_of_relative(&b, 1e-13).unwrap();
        assert_eq!(s.rank(), 5);
        let gram = &b * b.transpose();
        let u = &s.basis;
        assert!((u.transpose() * u - DMatrix::identity(5, 5)).norm() <= 1e-14);
        let sigma2 = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(5, s.singular_values.iter().map(|x| x * x)));
        assert!((u * sigma2 * u.transpose() - &gram).norm() <= 1e-13 * gram.norm());
        let mut eigen: Vec<f64> = gram.symmetric_eigen().eigenvalues.iter().map(|l| l.sqrt()).collect();
        eigen.sort_by(|a, b| b.total_cmp(a));
        for (sigma, e) in s.singular_values.iter().zip(&eigen) {
            assert!((sigma - e).abs() <= 1e-12 * e, "σ = {sigma} vs √λ = {e}");
        }
    }

    /// A coarser cut of a decomposition equals the decomposition cut there directly.
    #[test]
    fn truncated_equals_a_direct_cut() {
        let a = DMatrix::from_row_slice(3, 4, &[1.0, 0.0, 0.0, 2.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1e-8, 3.0]);
        let fine = Subspace::range_of_relative(&a, 1e-14).unwrap();
        let coarse = fine.truncated(1e-6);
        let direct = Subspace::range_of_relative(&a, 1e-6).unwrap();
        assert_eq!((fine.rank(), coarse.rank(), direct.rank()), (3, 2, 2));
        // Same subspaces: the projectors agree.
        let projector = |m: &DMatrix<f64>| m * m.transpose();
        assert!((projector(&coarse.basis) - projector(&direct.basis)).norm() <= 1e-12);
        assert!((projector(&coarse.complement) - projector(&direct.complement)).norm() <= 1e-12);
        assert_eq!(coarse.singular_values, direct.singular_values);
    }
}
