//! The singular value decomposition by one-sided Jacobi rotations (Hestenes' method).
//!
//! Written here rather than taken from nalgebra: nalgebra 0.35's bidiagonal QR SVD occasionally returns
//! factors that do not reproduce their matrix (dimforge/nalgebra#1172, open). esg met it on a 5×10
//! zero-padded shape matrix of a strong energy ellipsoid (norm 170): ‖A − UΣVᵀ‖ = 1.07, two singular
//! values 0.1 % off, and a strong H1a speed 0.1 % low with exit 0. The transposed (tall) matrix
//! happened to decompose correctly, which is no guarantee.
//!
//! One-sided Jacobi orthogonalizes the columns of G by plane rotations, G V = W, until every pair of
//! columns is orthogonal to working precision: |w_pᵀ w_q| ≤ m ε ‖w_p‖ ‖w_q‖ (m the column length). Then
//! G = W Vᵀ with V orthogonal (a product of rotations, orthogonal to rounding whatever the data), the
//! singular values are σ_j = ‖w_j‖ and the left singular vectors w_j / σ_j. Its singular values carry
//! a relative error of O(m ε) times the condition number of G with its columns scaled to unit length,
//! not of G itself (Demmel & Veselić, *Jacobi's method is more accurate than QR*, SIAM J. Matrix Anal.
//! Appl. 13(4), 1992) — small singular values are as accurate as the data allows. The convergence test
//! is the stated orthogonality, checked on every pair in the final sweep; convergence is quadratic
//! (Golub & Van Loan, *Matrix Computations*, 4th ed., §8.6.4 and §8.5), a few sweeps for esg's sizes.

use nalgebra::DMatrix;

use super::nalgebra_sums::{dot, norm_squared};
use super::stack_or_heap::stack_or_heap;
use crate::error::{Error, NumericalMethod, Result, SolverStatus};

/// Sweeps over all column pairs allowed before the decomposition is reported as not converged (esg's
/// matrices need fewer than ten).
pub(super) const MAX_SWEEPS: usize = 60;

/// G V = W with V orthogonal and the columns of W mutually orthogonal.
pub(crate) struct OrthogonalColumns {
    /// m×k, orthogonal columns w_j = σ_j · (left singular vector j of G).
    pub w: DMatrix<f64>,
    /// k×k orthogonal, the right singular vectors of G.
    pub v: DMatrix<f64>,
}

impl OrthogonalColumns {
    /// The column norms σ_j = ‖w_j‖: the singular values of G, unsorted.
    pub fn singular_values(&self) -> Vec<f64> {
        self.w.column_iter().map(|c| c.norm()).collect()
    }
}

/// Orthogonalizes the columns of `g` (finite entries) by one-sided Jacobi rotations.
pub(crate) fn orthogonalize_columns(mut g: DMatrix<f64>) -> Result<OrthogonalColumns> {
    let (m, k) = g.shape();
    let mut v = DMatrix::identity(k, k);
    // Scaled by a power of two (exactly) so that the largest entry is in [1, 2): squared norms then
    // neither overflow nor underflow, except for columns below ~1e-154 of the largest, whose squared
    // norm is 0 — they are treated as zero columns (their σ is below any rank cut of esg).
    let scale = power_of_two_scale(g.as_slice());
    g *= scale;
    let tolerance = f64::EPSILON * m.max(1) as f64;
    // The squared column norms, kept current: recomputed for the two columns of each rotation (the
    // same numbers as computing them afresh at every pair).
    fn column(g: &DMatrix<f64>, j: usize) -> &[f64] {
        let m = g.nrows();
        &g.as_slice()[j * m..(j + 1) * m]
    }
    let (mut norms_stack, mut norms_heap) = ([0.0; 16], Vec::new());
    let norms = stack_or_heap(&mut norms_stack, &mut norms_heap, k, 0.0);
    for (j, norm) in norms.iter_mut().enumerate() {
        *norm = norm_squared(column(&g, j));
    }
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for p in 0..k {
            for q in p + 1..k {
                let (alpha, beta, gamma) = (norms[p], norms[q], dot(column(&g, p), column(&g, q)));
                if alpha == 0.0 || beta == 0.0 || gamma.abs() <= tolerance * alpha.sqrt() * beta.sqrt() {
                    continue;
                }
                rotated = true;
                let (c, s) = rotation(alpha, beta, gamma);
                let (np, nq) = rotate(&mut g, p, q, c, s);
                rotate(&mut v, p, q, c, s);
                // Short columns: the squared norms summed in order during the rotation are
                // nalgebra's; longer ones are summed in its blocks afterwards.
                (norms[p], norms[q]) = if m < 8 { (np, nq) } else { (norm_squared(column(&g, p)), norm_squared(column(&g, q))) };
            }
        }
        if !rotated {
            g /= scale;
            return Ok(OrthogonalColumns { w: g, v });
        }
    }
    Err(Error::NotConverged {
        method: NumericalMethod::SingularValueDecomposition,
        status: SolverStatus::IterationLimit { iterations: MAX_SWEEPS },
    })
}

/// The rotation (c, s) that diagonalizes the Gram block [[α, γ], [γ, β]] of two columns (γ ≠ 0)
/// (Golub & Van Loan Alg. 8.5.1), with t = s/c the smaller root of t² + 2ζt − 1 = 0, ζ = (β − α)/(2γ),
/// |t| ≤ 1.
#[inline]
pub(super) fn rotation(alpha: f64, beta: f64, gamma: f64) -> (f64, f64) {
    let zeta = (beta - alpha) / (2.0 * gamma);
    // √(1 + ζ²) without overflow: beyond 1e150, t = 1/(2ζ) to working precision.
    let t = if zeta.abs() < 1e150 { zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt()) } else { 0.5 / zeta };
    let c = 1.0 / (1.0 + t * t).sqrt();
    (c, c * t)
}

/// The power of two (exact to multiply by) that brings the largest |entry| of `values` into [1, 2), or
/// 1 for zero or non-finite data: squared norms of the scaled data neither overflow nor underflow,
/// except for columns below ~1e-154 of the largest.
pub(super) fn power_of_two_scale(values: &[f64]) -> f64 {
    let largest = values.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    // 2^−e for a normal largest = m·2^e (m ∈ [1, 2)), built from its biased exponent e + 1023 when
    // |e| ≤ 1020; otherwise (subnormal, or beyond the clamp) by log₂ as before.
    let biased = (largest.to_bits() >> 52) as i32;
    if largest.is_normal() && (3..=2043).contains(&biased) {
        f64::from_bits(((2046 - biased) as u64) << 52)
    } else if largest > 0.0 && largest.is_finite() {
        2.0_f64.powi((-largest.log2().floor()).clamp(-1020.0, 1020.0) as i32)
    } else {
        1.0
    }
}

/// [a_p a_q] ← [a_p a_q] [[c, s], [−s, c]] (p < q; columns are contiguous in nalgebra's storage),
/// with the squared norms of the two new columns summed in order from 0.
fn rotate(a: &mut DMatrix<f64>, p: usize, q: usize, c: f64, s: f64) -> (f64, f64) {
    let m = a.nrows();
    let (left, right) = a.as_mut_slice().split_at_mut(q * m);
    let (mut np, mut nq) = (0.0, 0.0);
    for (x, y) in left[p * m..(p + 1) * m].iter_mut().zip(&mut right[..m]) {
        (*x, *y) = (c * *x - s * *y, s * *x + c * *y);
        np += *x * *x;
        nq += *y * *y;
    }
    (np, nq)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scale is the power of two that brings the largest |entry| into [1, 2), clamped at
    /// 2^±1020, and 1 for zero or non-finite data.
    #[test]
    fn power_of_two_scale_normalizes_the_largest_entry() {
        for x in [1.0, 1.5, 2.0 - f64::EPSILON, 2.0, 3.0, 1e-300, 1e300, 7e-310, f64::MAX, f64::MIN_POSITIVE, 0.1] {
            let scale = power_of_two_scale(&[0.0, -x, x / 3.0]);
            let expected = 2.0_f64.powi(-(x.log2().floor() as i32).clamp(-1020, 1020));
            let scaled = x * scale;
            assert!(scale == expected || (1.0..2.0).contains(&scaled), "{x}: {scale} vs {expected}");
            assert_eq!(scale.log2().fract(), 0.0);
        }
        assert_eq!(power_of_two_scale(&[0.0]), 1.0);
        assert_eq!(power_of_two_scale(&[f64::NAN, 1.0]), 1.0);
    }

    /// Columns of lengths 1e-3…1e3 and a zero column: W Vᵀ reproduces G, V is orthogonal, and the
    /// singular values equal the square roots of the eigenvalues of GᵀG (nalgebra's symmetric
    /// eigensolver, an independent method).
    #[test]
    fn reproduces_the_matrix_and_its_singular_values() {
        let g = DMatrix::from_row_slice(3, 4, &[1e-3, 2.0, -1.0, 0.0, 4.0, 1e3, 0.5, 0.0, -2.0, 3.0, 7.0, 0.0]);
        let r = orthogonalize_columns(g.clone()).unwrap();
        assert!((&r.w * r.v.transpose() - &g).norm() <= 1e-14 * g.norm());
        assert!((r.v.transpose() * &r.v - DMatrix::identity(4, 4)).norm() <= 1e-14);
        let mut sigma = r.singular_values();
        sigma.sort_by(|a, b| b.total_cmp(a));
        let mut eig: Vec<f64> = (g.transpose() * &g).symmetric_eigen().eigenvalues.iter().map(|l| l.max(0.0).sqrt()).collect();
        eig.sort_by(|a, b| b.total_cmp(a));
        for (s, e) in sigma.iter().zip(&eig).take(3) {
            assert!((s - e).abs() <= 1e-12 * eig[0], "{s} vs {e}");
        }
        assert!(sigma[3] <= 1e-13 * sigma[0]);
    }

    /// A column of subnormal entries next to unit ones (met in a strong H2c set: the rotation
    /// could not change it, and the sweeps never ended), and matrices at 1e-300 and 1e300: all end,
    /// and reproduce their matrix.
    #[test]
    fn ends_on_subnormal_and_extreme_scales() {
        let tiny = DMatrix::from_row_slice(3, 2, &[0.73, -1.5e-317, 0.81, -1.9e-317, -1.28, 3.2e-317]);
        for g in [tiny, DMatrix::from_element(3, 3, 1e-300) + DMatrix::identity(3, 3) * 1e-301, DMatrix::from_element(2, 3, 1e300)] {
            let r = orthogonalize_columns(g.clone()).unwrap();
            assert!((&r.w * r.v.transpose() - &g).norm() <= 1e-14 * g.norm(), "{g}");
        }
    }
}
