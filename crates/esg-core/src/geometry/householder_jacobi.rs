//! Singular values and right singular vectors of a tall m×K matrix (K ≤ 6, m > K) by a Householder
//! QR followed by one-sided Jacobi on the K×K triangular factor.
//!
//! G = Q R with Q orthonormal (m×K) and R upper triangular, so G and R share their singular values
//! and right singular vectors: R V = W with orthogonal columns gives σ_j = ‖w_j‖ and the right
//! singular vectors v_j (Golub & Van Loan, *Matrix Computations*, 4th ed., §8.6.3, QR as a
//! preconditioner of one-sided Jacobi). Q is not formed: esg's ranges need only V and σ.
//!
//! Accuracy: Householder QR is column-wise backward stable, R = Qᵀ(G + δG) with ‖δg_j‖ ≤ O(mKε)‖g_j‖
//! for every column j (Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed., Thm. 19.4),
//! and Jacobi on R is accurate in the same sense, so the σ_j keep the relative accuracy of one-sided
//! Jacobi on G itself — O(ε) times the condition number of G with its columns scaled to unit length
//! (Demmel & Veselić, SIAM J. Matrix Anal. Appl. 13(4), 1992, §4; Drmač, SIAM J. Sci. Comput. 18(4),
//! 1997). Forming the Gram matrix GᵀG instead would square the condition number of G, and small
//! singular values near singular configurations would lose all their digits.
//!
//! Written by hand rather than with nalgebra's `QR` and `SVD`: the rotations run on K×K fixed-size
//! matrices on the stack (unrolled, no allocation in the per-waypoint path), the reflections in place
//! on the storage of the owned dynamic input; nalgebra's `QR::new` of a dynamic matrix allocates its
//! diagonal and its `r()`, and its SVD is not used for the reason given in `jacobi_svd.rs`.

use nalgebra::{DMatrix, SMatrix};

use super::jacobi_svd::{power_of_two_scale, rotation, MAX_SWEEPS};
use crate::error::{Error, NumericalMethod, Result, SolverStatus};

/// σ and V of a tall matrix G: G V = Q W, the columns of W orthogonal with norms σ_j (unsorted).
pub(crate) struct RightSingular<const K: usize> {
    /// The singular values σ_j, in the order of the columns of V.
    pub sigma: [f64; K],
    /// K×K orthogonal (a product of rotations), the right singular vectors of G.
    pub v: SMatrix<f64, K, K>,
}

/// The singular values and right singular vectors of `g` (m×K, m > K, finite entries), which is
/// overwritten by its scaled Householder reflections (its storage can be reused).
pub(crate) fn right_singular_of_tall<const K: usize>(g: &mut DMatrix<f64>) -> Result<RightSingular<K>> {
    let m = g.nrows();
    if g.ncols() != K || m <= K {
        return Err(Error::Internal { what: format!("QR–Jacobi SVD of a {m}×{} matrix, expected m > K = {K} columns", g.ncols()) });
    }
    // Scaled exactly (as in `jacobi_svd.rs`) so that no square overflows or underflows.
    let scale = power_of_two_scale(g.as_slice());
    *g *= scale;
    let r = householder_r::<K>(g.as_mut_slice(), m);
    let (norms, v) = orthogonalize_fixed(r)?;
    Ok(RightSingular { sigma: norms.map(|n| n.sqrt() / scale), v })
}

/// The triangular factor R of the column-major m×K matrix `a` (m > K), by Householder reflections
/// H_j = I − 2 v vᵀ / vᵀv applied in place (Golub & Van Loan Alg. 5.2.1). Column j's reflection
/// maps x = a[j.., j] to α e₁ with α = −sign(x₀)‖x‖ (no cancellation in v₀ = x₀ − α), and
/// vᵀv = −2αv₀, so H_j c = c + v (vᵀc) / (α v₀). A zero x is left as it is (R_jj = 0).
fn householder_r<const K: usize>(a: &mut [f64], m: usize) -> SMatrix<f64, K, K> {
    let mut r = SMatrix::<f64, K, K>::zeros();
    for j in 0..K {
        let (left, right) = a.split_at_mut((j + 1) * m);
        let x = &mut left[j * m + j..];
        let norm = x.iter().map(|e| e * e).sum::<f64>().sqrt();
        if norm > 0.0 {
            let alpha = -norm.copysign(x[0]);
            x[0] -= alpha;
            let factor = 1.0 / (alpha * x[0]);
            for c in right.chunks_exact_mut(m).take(K - j - 1) {
                let c = &mut c[j..];
                let projection = factor * x.iter().zip(c.iter()).map(|(v, e)| v * e).sum::<f64>();
                for (e, v) in c.iter_mut().zip(x.iter()) {
                    *e += projection * v;
                }
            }
            r[(j, j)] = alpha;
        }
        for i in 0..j {
            r[(i, j)] = left[j * m + i];
        }
    }
    r
}

/// One-sided Jacobi on a K×K matrix: R V = W with V orthogonal and the columns of W orthogonal to
/// working precision, |w_pᵀ w_q| ≤ K ε ‖w_p‖ ‖w_q‖ for every pair — the algorithm and convergence
/// test of `jacobi_svd::orthogonalize_columns`, on fixed-size columns. Returns the squared column
/// norms ‖w_j‖² (summed in order from 0 during the last rotation of each column) and V.
fn orthogonalize_fixed<const K: usize>(mut w: SMatrix<f64, K, K>) -> Result<([f64; K], SMatrix<f64, K, K>)> {
    let mut v = SMatrix::<f64, K, K>::identity();
    let tolerance = f64::EPSILON * K as f64;
    let mut norms = [0.0; K];
    for (j, norm) in norms.iter_mut().enumerate() {
        *norm = w.column(j).norm_squared();
    }
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for p in 0..K {
            for q in p + 1..K {
                let (alpha, beta, gamma) = (norms[p], norms[q], w.column(p).dot(&w.column(q)));
                // Zero (or underflowing) columns are left alone, as in `orthogonalize_columns`.
                if alpha == 0.0 || beta == 0.0 || gamma.abs() <= tolerance * alpha.sqrt() * beta.sqrt() {
                    continue;
                }
                rotated = true;
                let (c, s) = rotation(alpha, beta, gamma);
                (norms[p], norms[q]) = rotate(&mut w, p, q, c, s);
                rotate(&mut v, p, q, c, s);
            }
        }
        if !rotated {
            return Ok((norms, v));
        }
    }
    Err(Error::NotConverged {
        method: NumericalMethod::SingularValueDecomposition,
        status: SolverStatus::IterationLimit { iterations: MAX_SWEEPS },
    })
}

/// [a_p a_q] ← [a_p a_q] [[c, s], [−s, c]], with the squared norms of the two new columns.
#[inline]
fn rotate<const K: usize>(a: &mut SMatrix<f64, K, K>, p: usize, q: usize, c: f64, s: f64) -> (f64, f64) {
    let (mut np, mut nq) = (0.0, 0.0);
    for i in 0..K {
        let (x, y) = (a[(i, p)], a[(i, q)]);
        let (x, y) = (c * x - s * y, s * x + c * y);
        (a[(i, p)], a[(i, q)]) = (x, y);
        np += x * x;
        nq += y * y;
    }
    (np, nq)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    /// Reference: σ and V of one-sided Jacobi on G itself (`orthogonalize_columns`).
    fn reference(g: &DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
        let r = super::super::jacobi_svd::orthogonalize_columns(g.clone()).unwrap();
        (r.singular_values(), r.v)
    }

    /// A 7×3 matrix with columns of lengths 1e-3…1e3: the σ equal those of Jacobi on G to 1e-13
    /// relative each, V is orthogonal, and G V has orthogonal columns of norms σ.
    #[test]
    fn equals_jacobi_on_the_tall_matrix() {
        let g = DMatrix::from_fn(7, 3, |i, j| (((i * 3 + j) * (i + 1)) as f64 * 0.77).sin() * 10f64.powi(3 * j as i32 - 3));
        let r = right_singular_of_tall::<3>(&mut g.clone()).unwrap();
        let v = DMatrix::from_column_slice(3, 3, r.v.as_slice());
        assert!((v.transpose() * &v - DMatrix::identity(3, 3)).norm() <= 1e-15);
        // G V in floating point carries errors ~ε σ_max: checked relative to σ_max.
        let gv = &g * &v;
        let gram = gv.transpose() * &gv;
        let sigma_max = r.sigma.iter().fold(0.0_f64, |a, &s| a.max(s));
        for i in 0..3 {
            assert!((gram[(i, i)].sqrt() - r.sigma[i]).abs() <= 1e-14 * sigma_max);
            for j in 0..i {
                assert!(gram[(i, j)].abs() <= 1e-14 * sigma_max * sigma_max);
            }
        }
        let (mut sigma, _) = reference(&g);
        let mut ours = r.sigma.to_vec();
        sigma.sort_by(f64::total_cmp);
        ours.sort_by(f64::total_cmp);
        for (a, b) in ours.iter().zip(&sigma) {
            assert!((a - b).abs() <= 1e-13 * b, "{a} vs {b}");
        }
    }

    /// A graded 6×3 matrix with σ_min/σ_max ≈ 1e-12 whose columns are well conditioned once
    /// scaled (G = B D, B well conditioned, D = diag(1, 1e-6, 1e-12)): the small σ keeps its
    /// relative accuracy (to 1e-13, as Jacobi on G), which the Gram matrix GᵀG would lose entirely.
    #[test]
    fn small_singular_values_of_graded_matrices_keep_their_digits() {
        let b = DMatrix::from_fn(6, 3, |i, j| ((i * 5 + j * 2) as f64 * 1.31).cos() + if i == j { 2.0 } else { 0.0 });
        let g = &b * DMatrix::from_diagonal(&DVector::from_column_slice(&[1.0, 1e-6, 1e-12]));
        let r = right_singular_of_tall::<3>(&mut g.clone()).unwrap();
        let (mut sigma, _) = reference(&g);
        let mut ours = r.sigma.to_vec();
        sigma.sort_by(f64::total_cmp);
        ours.sort_by(f64::total_cmp);
        assert!(ours[0] < 1e-11 * ours[2]);
        for (a, b) in ours.iter().zip(&sigma) {
            assert!((a - b).abs() <= 1e-13 * b, "{a} vs {b}");
        }
    }

    /// Rank-deficient, zero, subnormal and extreme-scale matrices: all end, with the rank visible
    /// in σ and the σ at 1e±300 exact to 1e-13 relative; wrong shapes are errors, not panics.
    #[test]
    fn ends_on_degenerate_and_extreme_inputs() {
        let mut rank_two = DMatrix::from_fn(5, 3, |i, j| [1.0, 2.0, 3.0][j] * (i as f64 + 1.0) + if j == 1 { (i * i) as f64 } else { 0.0 });
        let r = right_singular_of_tall::<3>(&mut rank_two).unwrap();
        let (max, min) = (r.sigma.iter().fold(0.0_f64, |a, &s| a.max(s)), r.sigma.iter().fold(f64::INFINITY, |a, &s| a.min(s)));
        assert!(min <= 1e-14 * max);
        assert_eq!(right_singular_of_tall::<3>(&mut DMatrix::zeros(4, 3)).unwrap().sigma, [0.0; 3]);
        let mut tiny = DMatrix::from_row_slice(3, 2, &[0.73, -1.5e-317, 0.81, -1.9e-317, -1.28, 3.2e-317]);
        let r = right_singular_of_tall::<2>(&mut tiny).unwrap();
        assert!((r.sigma[0].max(r.sigma[1]) - (0.73f64.powi(2) + 0.81f64.powi(2) + 1.28f64.powi(2)).sqrt()).abs() <= 1e-15);
        for scale in [1e-300, 1e300] {
            let g = DMatrix::from_fn(4, 2, |i, j| scale * (1.0 + (i + 2 * j) as f64));
            // The reference at unit scale (its σ are norms of the unscaled columns, whose squares
            // underflow at 1e-300), scaled back.
            let (mut sigma, _) = reference(&(&g / scale));
            sigma.iter_mut().for_each(|s| *s *= scale);
            let mut ours = right_singular_of_tall::<2>(&mut g.clone()).unwrap().sigma.to_vec();
            sigma.sort_by(f64::total_cmp);
            ours.sort_by(f64::total_cmp);
            for (a, b) in ours.iter().zip(&sigma) {
                assert!((a - b).abs() <= 1e-13 * b, "{a} vs {b}");
            }
        }
        assert!(right_singular_of_tall::<3>(&mut DMatrix::zeros(3, 3)).is_err());
        assert!(right_singular_of_tall::<2>(&mut DMatrix::zeros(5, 3)).is_err());
    }
}
