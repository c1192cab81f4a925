//! The quadratic term of the QP subproblem: a block-diagonal, positive definite model B of the
//! Hessian of the Lagrangian.
//!
//! The variables are partitioned into blocks (one per shooting node in direct multiple shooting);
//! B is dense within a block and zero between blocks (plus, in the exact mode, the sparse term
//! ρJ_EᵀJ_E, block-banded for shooting), and it is positive definite, so that the QP is
//! strictly convex on the whole space — more than the SQP theory needs (positive definiteness on the
//! null space of the active constraints, Nocedal & Wright, 2nd ed., §18.1, (18.8)), but the only
//! condition that can be enforced without knowing the active set in advance, and the one Clarabel
//! requires (P ⪰ 0). Two sources:
//!
//! - **Exact** (or Gauss–Newton) Hessian H from the problem: used as it is if positive definite;
//!   else H + ρJ_EᵀJ_E with ρ large enough (J_E the Jacobian's equality rows), which has the same QP
//!   solution and is positive definite exactly when H is on the null space of J_E — keeping the
//!   exact reduced Hessian, so Newton's local convergence, on multiple-shooting problems whose
//!   Lagrangian has negative curvature in the states; else each block made positive definite by
//!   raising its eigenvalues below δ to δ (eigenvalue modification, Nocedal & Wright §3.4, the
//!   discussion after (3.41)), B = Q max(Λ, δ) Qᵀ, one symmetric eigendecomposition per modified
//!   block — cheap for blocks of tens of variables, but it changes the reduced Hessian (a linear rate:
//!   on the pendulum swing-up of the tests 110 iterations where the ρ term gives 22). See
//!   `HessianModel::set_exact`. Inertia correction on the full KKT matrix (IPOPT's) would modify
//!   less in the inequality-active case but needs the inertia of a KKT factorization Clarabel does
//!   not report; here the inertia of P itself is read from QDLDL's pivots.
//! - **Damped BFGS** (Powell 1978; Nocedal & Wright, Procedure 18.2), block by block (partitioned
//!   quasi-Newton, Griewank & Toint 1982): with s and y the block's parts of the step and of the
//!   change of the Lagrangian's gradient,
//!   θ = 1 if sᵀy ≥ 0.2 sᵀBs, else 0.8 sᵀBs / (sᵀBs − sᵀy);   r = θy + (1 − θ)Bs;
//!   B ← B − B s sᵀB / (sᵀBs) + r rᵀ / (sᵀr),
//!   which keeps B positive definite (sᵀr ≥ 0.2 sᵀBs > 0) even where the Lagrangian has negative
//!   curvature, as it can on constrained problems. B starts as the identity and is scaled by
//!   yᵀy / sᵀy before its first update (Nocedal & Wright, (6.20)). Blocks of up to 64 variables
//!   are kept at a condition number ≤ 10⁸ after each update (see `bfgs_update`). Partitioned damped
//!   BFGS is the fallback for problems without second derivatives, not the method for shooting
//!   problems with negative state curvature: on the pendulum swing-up of the tests it had not
//!   converged after 400 iterations where the exact Hessian takes 22.

use std::ops::Range;

use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};
use nalgebra::{DMatrix, SymmetricEigen};

use super::sparse::SparseMatrix;
use crate::error::{Error, Result};

/// The term ρ J_Eᵀ J_E (upper triangle) over the equality rows E of the Jacobian, and the sparse
/// LDLᵀ factorization (Clarabel's QDLDL) that tests whether a candidate P is positive definite.
struct Augmentation {
    /// For each product J_a J_b (stored nonzeros a, b of one equality row, column of a ≤ column of
    /// b): the stored nonzero of P it adds to.
    products: Vec<(usize, usize, usize)>,
    /// The factorization of P (its symbolic analysis kept), made at the first test.
    ldl: Option<QDLDLFactorisation<f64>>,
    all: Vec<usize>,
}

impl Clone for Augmentation {
    fn clone(&self) -> Self {
        Self { products: self.products.clone(), ldl: None, all: self.all.clone() }
    }
}

impl std::fmt::Debug for Augmentation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Augmentation").field("products", &self.products.len()).finish_non_exhaustive()
    }
}

/// Equality rows with more stored entries than this are not part of the term ρ J_Eᵀ J_E (each
/// row adds the square of its entry count to P's pattern).
const MAX_AUGMENTED_ROW: usize = 256;

/// BFGS blocks up to this size have their condition number bounded after each update (one small
/// symmetric eigendecomposition each); larger blocks are not checked.
const CONDITION_CHECK_MAX: usize = 64;

/// A block-diagonal positive definite Hessian model and its QP pattern.
#[derive(Clone, Debug)]
pub(crate) struct HessianModel {
    blocks: Vec<Vec<usize>>,
    matrices: Vec<DMatrix<f64>>,
    /// Whether each block's BFGS matrix has had its initial scaling.
    scaled: Vec<bool>,
    /// The upper triangle of B in the QP's pattern (dense per block).
    pattern: SparseMatrix,
    /// For each block, the index in `pattern`'s values of its entry (a, b), a ≤ b, row by row.
    slots: Vec<Vec<usize>>,
    /// The problem's exact Hessian entries, if it has them: the entry and its place (block, a, b).
    exact: Option<Vec<(usize, usize, usize)>>,
    /// The problem's Hessian blocks as given (before convexification).
    raw: Vec<DMatrix<f64>>,
    /// The augmented-Lagrangian term ρ J_Eᵀ J_E of the exact mode, if there are equality rows.
    augmentation: Option<Augmentation>,
    /// The ρ of the values last written (0 without the term).
    rho: f64,
    work_s: Vec<f64>,
    work_y: Vec<f64>,
    work_bs: Vec<f64>,
    work_r: Vec<f64>,
    work_chol: Vec<f64>,
}

impl HessianModel {
    /// The model for n variables with the problem's Hessian entries `structure` (if the exact
    /// Hessian is to be used, `exact`), and the blocks `blocks` (else the connected components of
    /// `structure`, else one block).
    /// With `augment` = (J's pattern, which rows are equalities), the exact mode may add ρ J_Eᵀ J_E
    /// (see [`Self::set_exact`]); the pattern then holds J_Eᵀ J_E too.
    pub(crate) fn new(
        n: usize,
        structure: Option<&[(usize, usize)]>,
        blocks: Option<&[Range<usize>]>,
        exact: bool,
        augment: Option<(&SparseMatrix, &[bool])>,
    ) -> Result<Self> {
        if let Some(&(i, j)) = structure.and_then(|s| s.iter().find(|&&(i, j)| i >= n || j >= n)) {
            return Err(Error::OutOfRange {
                what: format!("Hessian entry ({i}, {j})"),
                requirement: format!("inside the {n}×{n} matrix"),
                value: i.max(j) as f64,
            });
        }
        let blocks: Vec<Vec<usize>> = match (blocks, structure) {
            (Some(ranges), _) => {
                let mut next = 0;
                for r in ranges {
                    if r.start != next || r.end <= r.start || r.end > n {
                        return Err(Error::OutOfRange {
                            what: format!("Hessian block {}..{}", r.start, r.end),
                            requirement: format!(
                                "a non-empty range starting where the previous block ends ({next}) and ending at most at {n}"
                            ),
                            value: r.start as f64,
                        });
                    }
                    next = r.end;
                }
                if next != n {
                    return Err(Error::OutOfRange {
                        what: "the Hessian blocks' end".to_owned(),
                        requirement: format!("the number of variables {n}"),
                        value: next as f64,
                    });
                }
                ranges.iter().map(|r| r.clone().collect()).collect()
            }
            (None, Some(structure)) => components(n, structure),
            (None, None) => vec![(0..n).collect()],
        };
        let mut position = vec![(0, 0); n];
        for (b, block) in blocks.iter().enumerate() {
            for (a, &j) in block.iter().enumerate() {
                position[j] = (b, a);
            }
        }
        let exact = match (exact, structure) {
            (true, Some(structure)) => {
                let mut places = Vec::with_capacity(structure.len());
                for &(i, j) in structure {
                    let ((bi, ai), (bj, aj)) = (position[i], position[j]);
                    if bi != bj {
                        return Err(Error::OutOfRange {
                            what: format!("Hessian entry ({i}, {j})"),
                            requirement: "inside one of the Hessian blocks".to_owned(),
                            value: j as f64,
                        });
                    }
                    places.push((bi, ai, aj));
                }
                Some(places)
            }
            (true, None) => return Err(Error::Internal { what: "exact Hessian requested without a Hessian structure".to_owned() }),
            (false, _) => None,
        };
        let mut entries = Vec::new();
        for block in &blocks {
            for (a, &i) in block.iter().enumerate() {
                for &j in &block[a..] {
                    entries.push((i, j));
                }
            }
        }
        let block_entries = entries.len();
        // J_Eᵀ J_E: every pair of stored nonzeros of one equality row.
        let mut pairs = Vec::new();
        if let (Some(_), Some((jac, equality))) = (&exact, augment) {
            let mut rows: Vec<Vec<(usize, usize)>> = vec![Vec::new(); jac.nrows()];
            for (r, c, k) in jac.iter_nonzeros() {
                if equality.get(r).copied().unwrap_or(false) {
                    rows[r].push((c, k));
                }
            }
            // A dense equality row (one that couples all variables, such as a sum) would make the
            // term, and P, dense: rows of more than MAX_AUGMENTED_ROW entries are left out of J_E.
            for row in rows.iter().filter(|r| r.len() <= MAX_AUGMENTED_ROW) {
                for &(ca, a) in row {
                    for &(cb, b) in row {
                        if ca <= cb {
                            entries.push((ca, cb));
                            pairs.push((a, b));
                        }
                    }
                }
            }
        }
        let pattern = SparseMatrix::symmetric_upper_from_entries("Hessian model", n, &entries)?;
        let augmentation = (!pairs.is_empty()).then(|| Augmentation {
            products: pairs
                .iter()
                .enumerate()
                .map(|(i, &(a, b))| (pattern.nonzero_of_entry(block_entries + i).unwrap_or(0), a, b))
                .collect(),
            ldl: None,
            all: (0..pattern.nnz()).collect(),
        });
        let mut slots = Vec::with_capacity(blocks.len());
        let mut k = 0;
        for block in &blocks {
            let mut s = Vec::with_capacity(block.len() * (block.len() + 1) / 2);
            for _ in 0..block.len() * (block.len() + 1) / 2 {
                s.push(pattern.nonzero_of_entry(k).unwrap_or(0));
                k += 1;
            }
            slots.push(s);
        }
        let matrices: Vec<DMatrix<f64>> = blocks.iter().map(|b| DMatrix::identity(b.len(), b.len())).collect();
        let largest = blocks.iter().map(Vec::len).max().unwrap_or(0);
        let mut model = Self {
            scaled: vec![false; blocks.len()],
            blocks,
            raw: matrices.clone(),
            matrices,
            pattern,
            slots,
            exact,
            augmentation,
            rho: 0.0,
            work_s: Vec::with_capacity(largest),
            work_y: Vec::with_capacity(largest),
            work_bs: Vec::with_capacity(largest),
            work_r: Vec::with_capacity(largest),
            work_chol: Vec::with_capacity(largest * largest),
        };
        model.write(0.0, None);
        Ok(model)
    }

    /// The problem's Hessian blocks as last given to [`Self::set_exact`] (before convexification),
    /// and the variables of each block.
    pub(crate) fn raw_blocks(&self) -> (&[DMatrix<f64>], &[Vec<usize>]) {
        (&self.raw, &self.blocks)
    }

    /// Whether the model uses the problem's Hessian.
    pub(crate) fn is_exact(&self) -> bool {
        self.exact.is_some()
    }

    /// The QP's quadratic term: the upper triangle of B (+ the shift of the last [`Self::write`]).
    pub(crate) fn matrix(&self) -> &SparseMatrix {
        &self.pattern
    }

    /// Sets the QP's quadratic term from the problem's Hessian `values` (in the order of its
    /// structure) at a point where the Jacobian is `jac`; returns the ρ used (see below), by which
    /// the equality multipliers of the QP must be corrected.
    ///
    /// In order, the first candidate that is positive definite (tested by a sparse LDLᵀ
    /// factorization, Clarabel's QDLDL without regularization, whose pivots give the inertia):
    ///
    /// 1. H, the exact Hessian itself.
    /// 2. H + ρ J_Eᵀ J_E for ρ = s·10⁻², s, s·10², s·10⁴, s·10⁶ (s = max|H| / max|J_E|², J_E the
    ///    rows of the equality constraints; the largest values were needed at N = 200 shooting
    ///    intervals, where J_E's smallest singular values are small). On the equality-feasible set J_E p = r the added term is
    ///    the constant ½ρ‖r‖², so **the QP's solution is that of the exact Hessian**, and for ρ large
    ///    enough the matrix is positive definite exactly when H is positive definite on the null
    ///    space of J_E (Finsler's lemma; the augmented Lagrangian, Nocedal & Wright §17.3, Theorem
    ///    17.5). This keeps the exact reduced Hessian — Newton's local quadratic convergence — where
    ///    direct multiple shooting needs it: the Lagrangian's curvature in the states can be
    ///    negative while the reduced Hessian over the controls is positive definite. The QP's
    ///    equality multipliers are λ' = λ̂ − ρ (J p)_E, corrected by the caller.
    /// 3. Otherwise each block's eigenvalues below δ = `min_curvature` are raised to δ (eigenvalue
    ///    modification, §3.4),
    ///    which is always positive definite but changes the reduced Hessian (linear convergence).
    ///
    /// Without equality rows only 1 and 3 are tried, block by block.
    pub(crate) fn set_exact(&mut self, values: &[f64], jac: &SparseMatrix, min_curvature: f64) -> f64 {
        let Some(places) = &self.exact else { return 0.0 };
        for m in &mut self.raw {
            m.fill(0.0);
        }
        for (&(b, i, j), &v) in places.iter().zip(values) {
            let m = &mut self.raw[b];
            m[(i, j)] += v;
            if i != j {
                m[(j, i)] += v;
            }
        }
        for (m, raw) in self.matrices.iter_mut().zip(&self.raw) {
            m.copy_from(raw);
        }
        let finite = self.raw.iter().all(|m| m.iter().all(|v| v.is_finite()));
        if finite && self.augmentation.is_some() {
            let h_max = self.raw.iter().flat_map(|m| m.iter()).fold(0.0f64, |a, v| a.max(v.abs()));
            let j_max = self.augmentation.as_ref().map_or(0.0, |aug| {
                aug.products.iter().filter(|(_, a, b)| a == b).fold(0.0f64, |acc, &(_, a, _)| acc.max(jac.values()[a].powi(2)))
            });
            let s = if j_max > 0.0 { h_max.max(min_curvature) / j_max } else { 0.0 };
            for rho in [0.0, 1e-2 * s, s, 1e2 * s, 1e4 * s, 1e6 * s] {
                if rho == 0.0 && self.rho_tried_zero(jac) {
                    return 0.0;
                }
                if rho > 0.0 && rho.is_finite() {
                    self.rho = rho;
                    self.write(0.0, Some(jac));
                    if self.is_positive_definite() {
                        return rho;
                    }
                }
            }
        }
        self.rho = 0.0;
        self.clip(min_curvature);
        self.write(0.0, None);
        0.0
    }

    /// Candidate 1 of [`Self::set_exact`]: writes H and tests it.
    fn rho_tried_zero(&mut self, jac: &SparseMatrix) -> bool {
        self.rho = 0.0;
        self.write(0.0, Some(jac));
        self.is_positive_definite()
    }

    /// Whether the values last written are positive definite (an LDLᵀ factorization without
    /// regularization, all pivots positive).
    fn is_positive_definite(&mut self) -> bool {
        let n = self.pattern.nrows();
        let Some(aug) = self.augmentation.as_mut() else { return false };
        if aug.ldl.is_none() {
            let settings = QDLDLSettingsBuilder::default().regularize_enable(false).build().ok();
            match QDLDLFactorisation::new(self.pattern.csc(), settings) {
                Ok(ldl) => aug.ldl = Some(ldl),
                Err(_) => return false,
            }
            return aug.ldl.as_ref().is_some_and(|l| l.positive_inertia() == n && l.D.iter().all(|d| *d > 0.0));
        }
        let Some(ldl) = aug.ldl.as_mut() else { return false };
        ldl.update_values(&aug.all, self.pattern.values());
        ldl.refactor().is_ok() && ldl.positive_inertia() == n
    }

    /// The blocks made positive definite by eigenvalue modification (from the raw blocks).
    fn clip(&mut self, min_curvature: f64) {
        for (m, raw) in self.matrices.iter_mut().zip(&self.raw) {
            m.copy_from(raw);
            if m.iter().any(|v| !v.is_finite()) {
                m.fill_with_identity();
                continue;
            }
            if m.nrows() == 1 {
                m[(0, 0)] = m[(0, 0)].max(min_curvature);
                continue;
            }
            // A Cholesky factorization that succeeds with the diagonal lowered by δ proves
            // λ_min ≥ δ cheaply; only the other blocks are decomposed.
            if shifted_cholesky_succeeds(m, min_curvature, &mut self.work_chol) {
                continue;
            }
            let eigen = SymmetricEigen::new(m.clone());
            let clipped = eigen.eigenvalues.map(|l| l.max(min_curvature));
            *m = &eigen.eigenvectors * DMatrix::from_diagonal(&clipped) * eigen.eigenvectors.transpose();
            // Exact symmetry for the QP (only the upper triangle is passed on, but keep B coherent).
            let t = m.transpose();
            *m = (&*m + t) * 0.5;
        }
    }

    /// Drops the augmented-Lagrangian term and makes B positive definite by itself (for the
    /// elastic QP, where J_E p = r does not hold and the term would change the solution).
    pub(crate) fn without_augmentation(&mut self, min_curvature: f64) {
        if self.rho != 0.0 {
            self.rho = 0.0;
            self.clip(min_curvature);
            self.write(0.0, None);
        }
    }

    /// Resets B to the identity (the BFGS scaling of (6.20) to be redone at the next update).
    pub(crate) fn reset(&mut self) {
        for m in &mut self.matrices {
            m.fill_with_identity();
        }
        self.scaled.fill(false);
    }

    /// The damped BFGS update of every block with the step `s` and the gradient change `y`.
    pub(crate) fn bfgs_update(&mut self, s: &[f64], y: &[f64]) {
        for (b, block) in self.blocks.iter().enumerate() {
            let k = block.len();
            // Work vectors: s_b, y_b, B s_b, r (no allocation after the first call).
            self.work_s.clear();
            self.work_s.extend(block.iter().map(|&j| s[j]));
            self.work_y.clear();
            self.work_y.extend(block.iter().map(|&j| y[j]));
            let (sb, yb) = (&self.work_s, &self.work_y);
            let ss = dot(sb, sb);
            if ss == 0.0 || !ss.is_finite() || yb.iter().any(|v| !v.is_finite()) {
                continue;
            }
            let sy = dot(sb, yb);
            let m = &mut self.matrices[b];
            if !self.scaled[b] && sy > 0.0 {
                // Nocedal & Wright (6.20): B₀ = (yᵀy / sᵀy) I.
                let scale = dot(yb, yb) / sy;
                if scale.is_finite() && scale > 0.0 {
                    m.fill_with_identity();
                    *m *= scale;
                }
                self.scaled[b] = true;
            }
            self.work_bs.clear();
            self.work_bs.extend((0..k).map(|a| (0..k).map(|c| m[(a, c)] * sb[c]).sum::<f64>()));
            let bs = &self.work_bs;
            let sbs = dot(sb, bs);
            if sbs <= 0.0 || !sbs.is_finite() {
                continue;
            }
            let theta = if sy >= 0.2 * sbs { 1.0 } else { 0.8 * sbs / (sbs - sy) };
            self.work_r.clear();
            self.work_r.extend(yb.iter().zip(bs).map(|(y, b)| theta * y + (1.0 - theta) * b));
            let r = &self.work_r;
            let sr = dot(sb, r);
            if sr <= 0.0 || !sr.is_finite() {
                continue;
            }
            for c in 0..k {
                for a in 0..k {
                    m[(a, c)] += r[a] * r[c] / sr - bs[a] * bs[c] / sbs;
                }
            }
            // Powell's damping bounds the curvature along s from below but not the growth
            // r rᵀ / sᵀr across s when sᵀBs is tiny (negative curvature along a direction B already
            // thinks flat, as in a pendulum's state blocks): there the blocks' condition numbers
            // grew to 10¹⁶ within 20 iterations and Clarabel failed. Small blocks are therefore
            // kept at a condition number of at most about 10⁸: if B − 10⁻⁸·tr(B)·I is not positive
            // definite (tr(B) ≥ λ_max), the eigenvalues below 10⁻⁸ λ_max are raised to it.
            if k <= CONDITION_CHECK_MAX && !shifted_cholesky_succeeds(m, 1e-8 * m.trace(), &mut self.work_chol) {
                let eigen = SymmetricEigen::new(m.clone());
                let floor = eigen.eigenvalues.max() * 1e-8;
                let clipped = eigen.eigenvalues.map(|l| l.max(floor));
                *m = &eigen.eigenvectors * DMatrix::from_diagonal(&clipped) * eigen.eigenvectors.transpose();
                let t = m.transpose();
                *m = (&*m + t) * 0.5;
            }
        }
    }

    /// Writes B + shift·I (+ ρ J_Eᵀ J_E with the values of `jac`, if ρ > 0) into the QP pattern.
    pub(crate) fn write(&mut self, shift: f64, jac: Option<&SparseMatrix>) {
        let values = self.pattern.values_mut();
        values.fill(0.0);
        for ((m, slots), block) in self.matrices.iter().zip(&self.slots).zip(&self.blocks) {
            let k = block.len();
            let mut s = 0;
            for a in 0..k {
                for b in a..k {
                    values[slots[s]] = m[(a, b)] + if a == b { shift } else { 0.0 };
                    s += 1;
                }
            }
        }
        if let (Some(aug), Some(jac), true) = (&self.augmentation, jac, self.rho > 0.0) {
            let jv = jac.values();
            for &(k, a, b) in &aug.products {
                values[k] += self.rho * jv[a] * jv[b];
            }
        }
    }

    /// pᵀ(B + shift I)p with the values last written.
    pub(crate) fn quadratic_form(&self, p: &[f64], work: &mut [f64]) -> f64 {
        work.fill(0.0);
        self.pattern.symmetric_upper_mul_add(p, work);
        p.iter().zip(work.iter()).map(|(a, b)| a * b).sum()
    }
}

/// The connected components of the graph whose edges are the entries, each sorted, ordered by their
/// smallest variable; variables in no entry are components of their own.
fn components(n: usize, entries: &[(usize, usize)]) -> Vec<Vec<usize>> {
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for &(i, j) in entries {
        let (a, b) = (root(&mut parent, i), root(&mut parent, j));
        if a != b {
            parent[a.max(b)] = a.min(b);
        }
    }
    let mut index_of_root = vec![usize::MAX; n];
    let mut out: Vec<Vec<usize>> = Vec::new();
    for j in 0..n {
        let r = root(&mut parent, j);
        if index_of_root[r] == usize::MAX {
            index_of_root[r] = out.len();
            out.push(Vec::new());
        }
        out[index_of_root[r]].push(j);
    }
    out
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Whether m − shift·I has a Cholesky factorization (is positive definite), computed in `work`
/// (the lower triangle, column by column) without allocating once `work` has grown to k².
fn shifted_cholesky_succeeds(m: &DMatrix<f64>, shift: f64, work: &mut Vec<f64>) -> bool {
    let k = m.nrows();
    work.clear();
    work.resize(k * k, 0.0);
    for j in 0..k {
        let mut d = m[(j, j)] - shift;
        for p in 0..j {
            d -= work[j * k + p] * work[j * k + p];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        work[j * k + j] = d;
        for i in j + 1..k {
            let mut v = m[(i, j)];
            for p in 0..j {
                v -= work[i * k + p] * work[j * k + p];
            }
            work[i * k + j] = v / d;
        }
    }
    true
}
