//! Decoupling of the linearized elastic robot M q̈ = K (θ − q) by the generalized eigenproblem
//! M Q = K Q M_Q (paper 001 (31)).

use nalgebra::DMatrix;

use crate::error::{Error, Result};

/// The K-orthonormal modal matrix Q of M (symmetric positive definite) and K = diag(K_i), K_i > 0:
///
/// ```text
/// QᵀKQ = I,   QᵀMQ = M_Q = diag(m_1, …, m_n),   Q⁻¹ = QᵀK.
/// ```
///
/// Computed through the Cholesky factor of K, which is K^{1/2} = diag(√K_i) as K is diagonal: the
/// symmetric matrix K^{-1/2} M K^{-1/2} = V Λ Vᵀ (V orthogonal, by cyclic Jacobi rotations) gives
/// Q = K^{-1/2} V and m_i = Λ_ii. Then M Q = K Q Λ, which is (31) with M_Q = Λ.
///
/// In modal coordinates x = Q x_Q (x any of q, q̇, θ, θ̇, φ), so x_Q = Q⁻¹ x = QᵀK x, the linearized
/// robot is n decoupled joints of paper 001 (32): m_i q̈_Q,i = θ_Q,i − q_Q,i (modal stiffness 1). With
/// a diagonal joint damping D the modal damping QᵀDQ is not diagonal in general; the controller keeps
/// its diagonal d_i = Σ_k Q_ki² D_k (exact for D ∝ K) and neglects the rest.
///
/// [`Decoupling::compute`] makes no heap allocation: all storage is sized in [`Decoupling::new`]. It
/// starts warm from the previous call's V (a controller's consecutive M(q) differ little): the Jacobi
/// rotations then diagonalize Vᵀ (K^{-1/2} M K^{-1/2}) V, which is nearly diagonal already, and
/// accumulate onto V (every 1000 calls it starts from V = I). [`Decoupling::reset`] forces a cold start.
#[derive(Clone, Debug)]
pub struct Decoupling {
    /// Scratch for K^{-1/2} M K^{-1/2}, diagonalized in place.
    work: DMatrix<f64>,
    /// The orthogonal eigenvectors V.
    v: DMatrix<f64>,
    /// Q = K^{-1/2} V.
    q: DMatrix<f64>,
    /// m_i, the modal inertias.
    modal_inertia: Vec<f64>,
    /// K_i, the diagonal of K (for Q⁻¹ = QᵀK).
    stiffness: Vec<f64>,
    /// Scratch for the warm start.
    tmp: DMatrix<f64>,
    /// Warm starts since the last cold start (`None`: no valid V yet).
    warm_starts: Option<usize>,
}

/// After this many warm starts the next [`Decoupling::compute`] starts cold (V = I), so that rounding
/// in the product of rotations cannot accumulate.
const COLD_START_EVERY: usize = 1000;

/// Jacobi sweeps before giving up (a symmetric 7×7 matrix needs 6–10).
const MAX_SWEEPS: usize = 60;

impl Decoupling {
    /// Storage for n joints.
    pub fn new(n: usize) -> Self {
        Self {
            work: DMatrix::zeros(n, n),
            v: DMatrix::identity(n, n),
            q: DMatrix::identity(n, n),
            modal_inertia: vec![1.0; n],
            stiffness: vec![1.0; n],
            tmp: DMatrix::zeros(n, n),
            warm_starts: None,
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.modal_inertia.len()
    }

    /// Decouples M (n×n, symmetric positive definite) and K = diag(`stiffness`), every K_i > 0.
    ///
    /// Errors: [`Error::WrongLength`] for sizes other than n; [`Error::OutOfRange`] for a K_i that is not
    /// positive and finite, or an M that is not positive definite (a modal inertia ≤ 0);
    /// [`Error::NotFinite`] for a non-finite entry of M.
    pub fn compute(&mut self, mass_matrix: &DMatrix<f64>, stiffness: &[f64]) -> Result<()> {
        let n = self.dof();
        crate::error::ensure_len("joint stiffness K", stiffness, n)?;
        if mass_matrix.nrows() != n || mass_matrix.ncols() != n {
            return Err(Error::WrongLength { what: "mass matrix rows and columns".into(), expected: n, got: mass_matrix.nrows() });
        }
        crate::error::ensure_finite("mass matrix M", mass_matrix.as_slice())?;
        for &k in stiffness {
            if !(k > 0.0 && k.is_finite()) {
                return Err(Error::OutOfRange { what: "joint stiffness K".into(), requirement: "positive and finite".into(), value: k });
            }
        }
        self.stiffness.copy_from_slice(stiffness);
        // A = K^{-1/2} M K^{-1/2}, symmetrized.
        for i in 0..n {
            for j in 0..n {
                let mij = 0.5 * (mass_matrix[(i, j)] + mass_matrix[(j, i)]);
                self.work[(i, j)] = mij / (stiffness[i] * stiffness[j]).sqrt();
            }
        }
        let previous = self.warm_starts.take();
        let warm = matches!(previous, Some(w) if w < COLD_START_EVERY);
        if warm {
            // work ← Vᵀ work V
            // (explicit loops: nalgebra's gemm_tr allocates on dynamic matrices)
            for i in 0..n {
                for j in 0..n {
                    self.tmp[(i, j)] = (0..n).map(|k| self.work[(i, k)] * self.v[(k, j)]).sum();
                }
            }
            for i in 0..n {
                for j in 0..n {
                    self.work[(i, j)] = (0..n).map(|k| self.v[(k, i)] * self.tmp[(k, j)]).sum();
                }
            }
        } else {
            self.v.fill_with_identity();
        }
        if !jacobi_eigen(&mut self.work, &mut self.v) {
            return Err(Error::Internal { what: format!("Jacobi eigenvalue iteration did not converge in {MAX_SWEEPS} sweeps") });
        }
        for j in 0..n {
            let m = self.work[(j, j)];
            if m.is_nan() || m <= 0.0 {
                return Err(Error::OutOfRange {
                    what: "modal inertia of the mass matrix".into(),
                    requirement: "positive".into(),
                    value: m,
                });
            }
            self.modal_inertia[j] = m;
            for (i, k) in stiffness.iter().enumerate() {
                self.q[(i, j)] = self.v[(i, j)] / k.sqrt();
            }
        }
        self.warm_starts = Some(if warm { previous.map_or(0, |w| w + 1) } else { 0 });
        Ok(())
    }

    /// Forgets the previous eigenvectors: the next [`Decoupling::compute`] starts from V = I.
    pub fn reset(&mut self) {
        self.warm_starts = None;
    }

    /// The modal matrix Q (column j is mode j), QᵀKQ = I.
    pub fn q(&self) -> &DMatrix<f64> {
        &self.q
    }

    /// The modal inertias m_i = (QᵀMQ)_ii (the modal stiffnesses are 1).
    pub fn modal_inertia(&self) -> &[f64] {
        &self.modal_inertia
    }

    /// x_Q = Q⁻¹ x = QᵀK x into `out` (both of length n; no check in release builds beyond slicing).
    pub fn to_modal(&self, x: &[f64], out: &mut [f64]) {
        for (j, o) in out.iter_mut().enumerate() {
            *o = x.iter().zip(&self.stiffness).enumerate().map(|(i, (xi, ki))| self.q[(i, j)] * ki * xi).sum();
        }
    }

    /// x = Q x_Q into `out`.
    pub fn from_modal(&self, x_modal: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = x_modal.iter().enumerate().map(|(j, xj)| self.q[(i, j)] * xj).sum();
        }
    }

    /// The diagonal of the modal damping QᵀDQ for D = diag(`damping`): d_j = Σ_k Q_kj² D_k.
    pub fn modal_damping(&self, damping: &[f64], j: usize) -> f64 {
        damping.iter().enumerate().map(|(k, d)| self.q[(k, j)] * self.q[(k, j)] * d).sum()
    }
}

/// Cyclic Jacobi eigenvalue iteration: diagonalizes the symmetric `a` in place (its diagonal becomes
/// the eigenvalues) and multiplies `v` from the right by every rotation (start with v = I for the
/// eigenvectors of `a`). Returns whether the off-diagonal part fell below 1e-15 of the matrix's norm.
/// No allocation.
fn jacobi_eigen(a: &mut DMatrix<f64>, v: &mut DMatrix<f64>) -> bool {
    let n = a.nrows();
    let norm2: f64 = a.iter().map(|x| x * x).sum();
    for _ in 0..MAX_SWEEPS {
        let mut off = 0.0;
        for p in 0..n {
            for q in p + 1..n {
                off += a[(p, q)] * a[(p, q)];
            }
        }
        if off <= 1e-30 * norm2 {
            return true;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                // The rotation that zeroes a_pq (Numerical Recipes §11.1): θ = (a_qq − a_pp) / (2 a_pq),
                // t = tan φ = sgn θ / (|θ| + √(θ² + 1)).
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = if theta.is_finite() { theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt()) } else { 0.0 };
                if t == 0.0 {
                    a[(p, q)] = 0.0;
                    a[(q, p)] = 0.0;
                    continue;
                }
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[(k, p)], a[(k, q)]);
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[(p, k)], a[(q, k)]);
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[(k, p)], v[(k, q)]);
                    v[(k, p)] = c * vkp - s * vkq;
                    v[(k, q)] = s * vkp + c * vkq;
                }
            }
        }
    }
    false
}
