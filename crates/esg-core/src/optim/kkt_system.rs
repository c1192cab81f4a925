//! The primal-dual Newton system of the interior-point method, factored with its inertia.
//!
//! ```text
//!   K = ⎡ W + Σ_x + δ_w I     Jᵀ  ⎤      n + m square, symmetric, indefinite
//!       ⎣ J                  −D_c ⎦
//! ```
//!
//! W is the Hessian of the Lagrangian, Σ_x the barrier's diagonal of the variable bounds, J the
//! constraint Jacobian and D_c the diagonal of the rows (δ_c on an equality, (Σ_s + δ_w)⁻¹ + δ_c on
//! an inequality whose slack was eliminated) — Wächter & Biegler, Math. Program. 106 (2006), eq. (13)
//! with the slacks condensed out. The step is a descent direction of the barrier problem, and the
//! solve of the barrier problem a Newton method, when K has **inertia (n, m, 0)**: then W + Σ_x + δ_w I
//! is positive definite on the null space of J (Nocedal & Wright, 2nd ed., Theorem 16.3). The
//! interior-point iteration raises δ_w until it has (IPOPT's inertia correction).
//!
//! The factorization is Clarabel's QDLDL, an LDLᵀ with 1×1 pivots in a fill-reducing (AMD) order
//! fixed once per pattern, without its static regularization so that the signs of D are the
//! inertia of K (Sylvester's law of inertia). It does not pivot for stability as MA27/MA57 do in
//! IPOPT, so K is first equilibrated (Ruiz's symmetric scaling, which keeps the inertia: near a
//! solution the barrier's diagonal spans 10⁻⁸ … 10⁸), every solve is refined iteratively against K
//! itself, and a solve whose residual stays above 10⁻⁶ of its right-hand side is reported as failed
//! — the caller then treats K as singular and regularizes it. Measured on the 3R's shooting problems
//! (design notes §4): without the equilibration, refinement diverged near solutions (residual
//! 6·10⁻⁴ against a constraint violation of 3·10⁻⁵) and half the solves ended in a failed line
//! search; with it, no refinement of the 90° solves (both senses) needed a second step, and 6 of
//! the 8 solves of the README's comparison converge instead of 4. A sparse LDLᵀ with Bunch–Kaufman pivoting
//! (faer has one, inside supernodes) would be the robust choice; QDLDL is already a dependency.

use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};

use super::sparse::SparseMatrix;
use crate::error::Result;

/// Iterative-refinement steps at most per solve.
const REFINEMENT_STEPS: usize = 5;
/// A solve is accepted when ‖K d − r‖∞ ≤ this × (‖r‖∞ + ‖K‖∞ ‖d‖∞).
const REFINEMENT_TOLERANCE: f64 = 1e-12;
/// A solve is failed when, after refinement, ‖K d − r‖∞ is above this × ‖r‖∞: relative to the
/// right-hand side alone, whose row part is the constraint residual the step must remove.
const FAILED_RESIDUAL: f64 = 1e-6;
/// The static regularization δ of the active-set methods' factorizations (Clarabel's default
/// `static_regularization_constant`; [`KktSystem::for_working_sets`]).
const WORKING_SET_REGULARIZATION: f64 = 1e-8;

/// Passes of Ruiz's equilibration per factorization after the first in the active-set methods,
/// started from the last one's scaling: the tries of one QP differ only in W, consecutive QPs by
/// one SQP step. On the 3R sweep of the README (4 directions × 2 senses) two passes instead of five
/// from I gave the same SQP iterations and speeds, and `KktSystem::factor` (mostly the
/// equilibration) fell from 7.7 % to 4.1 % of a profile (perf, one thread).
const WORKING_SET_WARM_PASSES: usize = 2;

/// Passes of the equilibration.
const EQUILIBRATION_PASSES: usize = 5;

/// The sparse KKT matrix K of the module documentation, its pattern fixed at construction.
#[derive(Debug)]
pub(crate) struct KktSystem {
    n: usize,
    hessian: Vec<(usize, usize)>,
    jacobian: Vec<(usize, usize)>,
    matrix: SparseMatrix,
    /// The values in the order of the matrix's entry list: Hessian, x diagonal, Jacobian, row diagonal.
    values: Vec<f64>,
    all: Vec<usize>,
    ldl: Option<QDLDLFactorisation<f64>>,
    /// The (row, column) of every stored nonzero, in the order of the matrix's values (read by the
    /// equilibration and the residuals, which run over them several times per factorization).
    nonzeros: Vec<(usize, usize)>,
    /// The stored nonzeros on the diagonal, and whether each belongs to a variable (x) row.
    diagonal: Vec<(usize, bool)>,
    /// δ added to the factored matrix only (+δ on the x diagonal, −δ on the rows'), 0 by default.
    static_regularization: f64,
    /// The symmetric equilibration S of the factored S K S, and its values.
    scale: Vec<f64>,
    /// Passes of the equilibration that start from the last factorization's S instead of I
    /// (0: every factorization equilibrates from I).
    warm_passes: usize,
    /// Whether `scale` holds an equilibration yet.
    equilibrated: bool,
    scaled: Vec<f64>,
    norm: f64,
    residual: Vec<f64>,
    correction: Vec<f64>,
    rhs: Vec<f64>,
}

impl KktSystem {
    /// The pattern for `n` variables, `m` rows, the Hessian entries `hessian` (either triangle) and
    /// the Jacobian entries `jacobian` (row, column).
    pub(crate) fn new(n: usize, m: usize, hessian: &[(usize, usize)], jacobian: &[(usize, usize)]) -> Result<Self> {
        let mut entries: Vec<(usize, usize)> = hessian.iter().map(|&(i, j)| (i.min(j), i.max(j))).collect();
        entries.extend((0..n).map(|i| (i, i)));
        entries.extend(jacobian.iter().map(|&(r, j)| (j, n + r)));
        entries.extend((0..m).map(|r| (n + r, n + r)));
        let matrix = SparseMatrix::from_entries("KKT matrix", n + m, n + m, &entries)?;
        let nnz = matrix.nnz();
        let nonzeros: Vec<(usize, usize)> = matrix.iter_nonzeros().map(|(i, j, _)| (i, j)).collect();
        let diagonal = nonzeros.iter().enumerate().filter(|(_, (i, j))| i == j).map(|(k, &(i, _))| (k, i < n)).collect();
        Ok(Self {
            n,
            hessian: hessian.to_vec(),
            jacobian: jacobian.to_vec(),
            values: vec![0.0; entries.len()],
            all: (0..nnz).collect(),
            matrix,
            ldl: None,
            nonzeros,
            diagonal,
            static_regularization: 0.0,
            scale: vec![1.0; n + m],
            warm_passes: 0,
            equilibrated: false,
            scaled: vec![0.0; nnz],
            norm: 0.0,
            residual: vec![0.0; n + m],
            correction: vec![0.0; n + m],
            rhs: vec![0.0; n + m],
        })
    }

    /// The KKT matrix of a QP in Clarabel's form on its working sets — P (upper triangle) and A of
    /// `p`, `a`, the rows outside a working set written as −1 on the diagonal — as the active-set
    /// methods factor it (modules `optim::active_set_guess`, `optim::dual_active_set`): with
    /// Clarabel's static regularization ([`WORKING_SET_REGULARIZATION`]; a predicted working set
    /// can hold dependent rows) and a warm equilibration of [`WORKING_SET_WARM_PASSES`] passes.
    pub(crate) fn for_working_sets(p: &SparseMatrix, a: &SparseMatrix) -> Result<Self> {
        let hessian: Vec<(usize, usize)> = p.iter_nonzeros().map(|(r, c, _)| (r, c)).collect();
        let jacobian: Vec<(usize, usize)> = a.iter_nonzeros().map(|(r, c, _)| (r, c)).collect();
        let mut kkt = Self::new(a.ncols(), a.nrows(), &hessian, &jacobian)?;
        kkt.set_static_regularization(WORKING_SET_REGULARIZATION);
        kkt.set_warm_equilibration(WORKING_SET_WARM_PASSES);
        Ok(kkt)
    }

    /// Factors K + δ diag(I, −I) instead of K from now on, while every solve is still refined
    /// against K itself (Clarabel's static regularization with iterative refinement): K may then be
    /// singular on dependent rows of a consistent system. δ applies to the equilibrated matrix.
    pub(crate) fn set_static_regularization(&mut self, delta: f64) {
        self.static_regularization = delta;
    }

    /// Equilibrates every factorization after the first with `passes` passes of Ruiz's iteration
    /// started from the previous factorization's S, instead of [`EQUILIBRATION_PASSES`] from I
    /// (0, the default, restores the latter). For a sequence of matrices of one pattern whose
    /// values change little between factorizations, as a QP's tries and an SQP's consecutive QPs:
    /// S is only a scaling of the factored matrix — any positive S keeps the inertia, and every
    /// solve is refined against K — so a nearly equilibrated start needs fewer passes.
    pub(crate) fn set_warm_equilibration(&mut self, passes: usize) {
        self.warm_passes = passes;
    }

    /// Writes K from the Hessian values `hessian` (in the order of the pattern), the x diagonal
    /// `diag_x` (Σ_x + δ_w), the Jacobian values `jacobian` and the row diagonal `diag_c` (D_c, entered
    /// as −D_c). Entries touching a variable with `!var_free[j]` or a row with `!row_used[r]` are
    /// left out (their diagonals are whatever the caller writes, e.g. 1 and −1).
    pub(crate) fn write(
        &mut self,
        hessian: &[f64],
        diag_x: &[f64],
        jacobian: &[f64],
        diag_c: &[f64],
        var_free: &[bool],
        row_used: &[bool],
    ) -> Result<()> {
        let (h, n, j) = (self.hessian.len(), self.n, self.jacobian.len());
        for (k, &(a, b)) in self.hessian.iter().enumerate() {
            self.values[k] = if var_free[a] && var_free[b] { hessian[k] } else { 0.0 };
        }
        self.values[h..h + n].copy_from_slice(diag_x);
        for (k, &(r, c)) in self.jacobian.iter().enumerate() {
            self.values[h + n + k] = if row_used[r] && var_free[c] { jacobian[k] } else { 0.0 };
        }
        for (v, d) in self.values[h + n + j..].iter_mut().zip(diag_c) {
            *v = -d;
        }
        self.matrix.set_values(&self.values)?;
        self.norm = self.row_sum_norm();
        Ok(())
    }

    /// ‖K‖∞ of the values last written (the row sums in the residual buffer).
    fn row_sum_norm(&mut self) -> f64 {
        let sums = &mut self.residual;
        sums.fill(0.0);
        for (&(i, j), v) in self.nonzeros.iter().zip(self.matrix.values()) {
            let v = v.abs();
            sums[i] += v;
            if i != j {
                sums[j] += v;
            }
        }
        sums.iter().fold(0.0, |a, &b| a.max(b))
    }

    /// Factors the values last written: `Some(p)` with p the number of positive pivots (the
    /// positive inertia of K), `None` for a zero pivot or a non-finite matrix.
    pub(crate) fn factor(&mut self) -> Option<usize> {
        if !self.norm.is_finite() {
            return None;
        }
        if self.ldl.is_none() {
            let settings = QDLDLSettingsBuilder::default().regularize_enable(false).logical(true).build().ok();
            self.ldl = Some(QDLDLFactorisation::new(self.matrix.csc(), settings).ok()?);
        }
        self.equilibrate();
        if self.static_regularization > 0.0 {
            for &(k, is_x) in &self.diagonal {
                self.scaled[k] += if is_x { self.static_regularization } else { -self.static_regularization };
            }
        }
        let ldl = self.ldl.as_mut()?;
        ldl.update_values(&self.all, &self.scaled);
        ldl.refactor().ok()?;
        ldl.D.iter().all(|d| d.is_finite()).then(|| ldl.positive_inertia())
    }

    /// Ruiz's symmetric equilibration (Ruiz, *A scaling algorithm to equilibrate both rows and
    /// columns norms in matrices*, RAL-TR-2001-034; as Clarabel and OSQP scale their KKT systems):
    /// S = diag(s) with every row of S K S of largest entry about 1, by EQUILIBRATION_PASSES passes
    /// of sᵢ ← sᵢ / √(maxⱼ |sᵢ Kᵢⱼ sⱼ|). The barrier's diagonal spans 10⁻⁸ … 10⁸ near a solution;
    /// without it the pivots of the unpivoted LDLᵀ lose the accuracy the Newton step needs.
    /// S is positive, so S K S has the inertia of K. With a warm equilibration
    /// ([`KktSystem::set_warm_equilibration`]) the passes start from the last S.
    fn equilibrate(&mut self) {
        let passes = if self.warm_passes > 0 && self.equilibrated {
            self.warm_passes
        } else {
            self.scale.fill(1.0);
            EQUILIBRATION_PASSES
        };
        self.equilibrated = true;
        let values = self.matrix.values();
        for _ in 0..passes {
            self.residual.fill(0.0);
            for (&(i, j), value) in self.nonzeros.iter().zip(values) {
                let v = (self.scale[i] * value * self.scale[j]).abs();
                self.residual[i] = self.residual[i].max(v);
                self.residual[j] = self.residual[j].max(v);
            }
            for (s, &largest) in self.scale.iter_mut().zip(&self.residual) {
                if largest > 0.0 && largest.is_finite() {
                    *s /= largest.sqrt();
                }
            }
        }
        for ((&(i, j), value), scaled) in self.nonzeros.iter().zip(values).zip(&mut self.scaled) {
            *scaled = self.scale[i] * value * self.scale[j];
        }
    }

    /// d ← S (S K S)⁻¹ S d with the last factorization.
    fn scaled_solve(ldl: &mut QDLDLFactorisation<f64>, scale: &[f64], d: &mut [f64]) {
        for (v, s) in d.iter_mut().zip(scale) {
            *v *= s;
        }
        ldl.solve(d);
        for (v, s) in d.iter_mut().zip(scale) {
            *v *= s;
        }
    }

    /// Solves K d = `rhs` in place with the last factorization, without refinement: the solution of
    /// the factored matrix (K + δ diag(I, −I) with a static regularization), for callers that refine
    /// their final answer themselves against the matrix they mean (the dual active-set method).
    /// `false` if an entry is not finite.
    pub(crate) fn solve_factored(&mut self, rhs: &mut [f64]) -> bool {
        let Some(ldl) = self.ldl.as_mut() else { return false };
        Self::scaled_solve(ldl, &self.scale, rhs);
        rhs.iter().all(|v| v.is_finite())
    }

    /// Solves K d = `rhs` in place with the last factorization, refined iteratively against K.
    /// `false` if the relative residual stays above 10⁻⁶ (the factors are too inaccurate to use).
    pub(crate) fn solve(&mut self, rhs: &mut [f64]) -> bool {
        let Some(ldl) = self.ldl.as_mut() else { return false };
        self.rhs.copy_from_slice(rhs);
        Self::scaled_solve(ldl, &self.scale, rhs);
        let scale_r = inf_norm(&self.rhs);
        for step in 0..=REFINEMENT_STEPS {
            // r = rhs − K d
            self.residual.copy_from_slice(&self.rhs);
            for (&(i, j), &v) in self.nonzeros.iter().zip(self.matrix.values()) {
                self.residual[i] -= v * rhs[j];
                if i != j {
                    self.residual[j] -= v * rhs[i];
                }
            }
            let scale = scale_r + self.norm * inf_norm(rhs);
            let error = inf_norm(&self.residual);
            if !error.is_finite() {
                return false;
            }
            if error <= REFINEMENT_TOLERANCE * scale || scale == 0.0 {
                return true;
            }
            if step == REFINEMENT_STEPS {
                return error <= FAILED_RESIDUAL * scale_r;
            }
            self.correction.copy_from_slice(&self.residual);
            Self::scaled_solve(ldl, &self.scale, &mut self.correction);
            for (d, c) in rhs.iter_mut().zip(&self.correction) {
                *d += c;
            }
        }
        true
    }
}

/// ‖v‖∞ (0 for an empty v).
pub(crate) fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, b| a.max(b.abs()))
}

#[cfg(test)]
mod tests {
    //! The factorization's inertia against the eigenvalues of the dense K (nalgebra's symmetric
    //! eigendecomposition, which knows nothing of LDLᵀ or pivots), and its solve against K itself,
    //! on seeded random systems with an indefinite Hessian: with δ_w = 0 the inertia is wrong, with
    //! δ_w above the most negative eigenvalue of H it is (n, m, 0).

    use nalgebra::{DMatrix, DVector, SymmetricEigen};
    use rand_chacha::rand_core::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::KktSystem;

    /// Uniform on [lo, hi).
    fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }

    #[test]
    fn inertia_and_solve_agree_with_the_dense_matrix() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut wrong_inertia_seen = 0;
        for case in 0..20 {
            let (n, m) = (6 + case % 4, 2 + case % 3);
            // Sparse-ish patterns: a tridiagonal H, J with two entries per row (columns r and n − 1 − r).
            let hessian: Vec<(usize, usize)> = (0..n).flat_map(|i| [(i, i), (i, (i + 1).min(n - 1))]).filter(|(i, j)| i <= j).collect();
            let hessian: Vec<(usize, usize)> = hessian.into_iter().fold(Vec::new(), |mut v, e| {
                if !v.contains(&e) {
                    v.push(e);
                }
                v
            });
            let jacobian: Vec<(usize, usize)> = (0..m).flat_map(|r| [(r, r), (r, n - 1 - r)]).collect();
            let h_values: Vec<f64> =
                hessian.iter().map(|(i, j)| if i == j { uniform(&mut rng, -2.0, 2.0) } else { uniform(&mut rng, -1.0, 1.0) }).collect();
            let j_values: Vec<f64> =
                jacobian.iter().map(|_| uniform(&mut rng, 0.5, 1.5) * if uniform(&mut rng, 0.0, 1.0) < 0.5 { 1.0 } else { -1.0 }).collect();
            let diag_c = vec![1e-9; m];
            let (free, used) = (vec![true; n], vec![true; m]);
            let mut system = KktSystem::new(n, m, &hessian, &jacobian).unwrap();
            let mut h_dense: DMatrix<f64> = DMatrix::zeros(n, n);
            for (&(i, j), v) in hessian.iter().zip(&h_values) {
                h_dense[(i, j)] += v;
                if i != j {
                    h_dense[(j, i)] += v;
                }
            }
            let most_negative = SymmetricEigen::new(h_dense.clone()).eigenvalues.min();
            for delta_w in [0.0, (-most_negative).max(0.0) + 0.5] {
                let diag_x = vec![delta_w; n];
                system.write(&h_values, &diag_x, &j_values, &diag_c, &free, &used).unwrap();
                let Some(positive) = system.factor() else { continue };
                let mut k: DMatrix<f64> = DMatrix::zeros(n + m, n + m);
                k.view_mut((0, 0), (n, n)).copy_from(&(&h_dense + DMatrix::identity(n, n) * delta_w));
                for (&(r, c), v) in jacobian.iter().zip(&j_values) {
                    k[(n + r, c)] += v;
                    k[(c, n + r)] += v;
                }
                for r in 0..m {
                    k[(n + r, n + r)] = -diag_c[r];
                }
                let eigen = SymmetricEigen::new(k.clone()).eigenvalues;
                let dense_positive = eigen.iter().filter(|&&l| l > 0.0).count();
                assert_eq!(positive, dense_positive, "case {case}, δ_w = {delta_w}: eigenvalues {eigen}");
                if delta_w > 0.0 {
                    assert_eq!(positive, n, "case {case}: H + δ_w I is positive definite, the inertia must be (n, m, 0)");
                } else if positive != n {
                    wrong_inertia_seen += 1;
                }
                let rhs: Vec<f64> = (0..n + m).map(|_| uniform(&mut rng, -1.0, 1.0)).collect();
                let mut d = rhs.clone();
                assert!(system.solve(&mut d), "case {case}: the refined solve failed");
                let residual = &k * DVector::from_vec(d) - DVector::from_vec(rhs);
                assert!(residual.amax() < 1e-9, "case {case}, δ_w = {delta_w}: ‖K d − r‖∞ = {}", residual.amax());
            }
        }
        assert!(wrong_inertia_seen >= 5, "only {wrong_inertia_seen} systems of wrong inertia: the test does not exercise the correction");
    }

    /// A warm equilibration (two passes from the last S) against the default (five from I), on a
    /// sequence of one pattern whose values drift and whose rows are switched off and on (as a QP's
    /// tries do) over row scales of 10⁻³ … 10³: the same inertia (n, m, 0) from both, and both
    /// solves of K d = r backward stable against the dense K (‖K d − r‖∞ ≤ 10⁻¹¹ (1 + ‖K‖∞ ‖d‖∞);
    /// K's condition number reaches about 10¹², so the forward errors are not compared).
    #[test]
    fn a_warm_equilibration_factors_and_solves_as_a_cold_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (n, m) = (8, 5);
        let hessian: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).chain((0..n - 1).map(|i| (i, i + 1))).collect();
        let jacobian: Vec<(usize, usize)> = (0..m).flat_map(|r| [(r, r), (r, r + 1), (r, n - 1 - r)]).collect();
        let row_scale: Vec<f64> = (0..m).map(|r| 10f64.powi(r as i32 * 3 / 2 - 3)).collect();
        let mut h_values: Vec<f64> =
            hessian.iter().map(|(i, j)| if i == j { uniform(&mut rng, 2.0, 4.0) } else { uniform(&mut rng, -0.5, 0.5) }).collect();
        let mut j_values: Vec<f64> = jacobian.iter().map(|&(r, _)| row_scale[r] * uniform(&mut rng, -1.5, 1.5)).collect();
        let (mut warm, mut cold) = (KktSystem::new(n, m, &hessian, &jacobian).unwrap(), KktSystem::new(n, m, &hessian, &jacobian).unwrap());
        warm.set_warm_equilibration(2);
        for system in [&mut warm, &mut cold] {
            system.set_static_regularization(1e-8);
        }
        let (free, diag_x) = (vec![true; n], vec![0.0; n]);
        for step in 0..12 {
            for v in h_values.iter_mut().chain(j_values.iter_mut()) {
                *v *= 1.0 + uniform(&mut rng, -0.2, 0.2);
            }
            let used: Vec<bool> = (0..m).map(|r| (r + step) % 3 != 0).collect();
            let diag_c: Vec<f64> = used.iter().map(|&u| if u { 0.0 } else { 1.0 }).collect();
            let mut k: DMatrix<f64> = DMatrix::zeros(n + m, n + m);
            for (&(i, j), v) in hessian.iter().zip(&h_values) {
                k[(i, j)] += v;
                if i != j {
                    k[(j, i)] += v;
                }
            }
            for (&(r, c), v) in jacobian.iter().zip(&j_values) {
                if used[r] {
                    k[(n + r, c)] += v;
                    k[(c, n + r)] += v;
                }
            }
            for r in 0..m {
                k[(n + r, n + r)] = -diag_c[r];
            }
            let rhs: Vec<f64> = (0..n + m).map(|_| uniform(&mut rng, -1.0, 1.0)).collect();
            let k_norm = k.row_iter().map(|row| row.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
            for (name, system) in [("warm", &mut warm), ("cold", &mut cold)] {
                system.write(&h_values, &diag_x, &j_values, &diag_c, &free, &used).unwrap();
                assert_eq!(system.factor(), Some(n), "step {step}, {name}: the inertia is not (n, m, 0)");
                let mut d = rhs.clone();
                assert!(system.solve(&mut d), "step {step}, {name}: the refined solve failed");
                let d = DVector::from_vec(d);
                let residual = (&k * &d - DVector::from_vec(rhs.clone())).amax() / (1.0 + k_norm * d.amax());
                assert!(residual < 1e-11, "step {step}, {name}: backward error ‖K d − r‖∞ / (1 + ‖K‖∞ ‖d‖∞) = {residual:e}");
            }
        }
    }
}
