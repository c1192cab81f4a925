//! A QP subproblem solved on a predicted active set, checked, before an interior-point solve.
//!
//! Consecutive SQP iterations near a solution solve QPs whose active sets are nearly the same, but
//! Clarabel's interior-point method cannot start from the last one's answer (it computes its own
//! starting point; docs/verify-performance.md, "Where a QP's time goes, counted"), so it spends its 15–20 iterations on
//! every QP. This module tries the previous active set W first. In Clarabel's form
//! (min ½xᵀPx + qᵀx s.t. Ax + s = b, s in the zero cone for the first rows and in the nonnegative
//! cone for the others) it solves the equality-constrained QP on W, one factorization of
//!
//! ```text
//!   K = ⎡ P      A_Wᵀ ⎤ ,   K ⎡ x   ⎤ = ⎡ −q  ⎤       (the rows outside W enter K as −1 on its
//!       ⎣ A_W    0    ⎦       ⎣ z_W ⎦   ⎣ b_W ⎦        diagonal, so that z = 0 on them)
//! ```
//!
//! by [`KktSystem`] (QDLDL in a fixed fill-reducing order, after Ruiz's equilibration). As Clarabel
//! does, the factored matrix is K + δ diag(I, −I) with δ = 10⁻⁸ (quasi-definite, so the unpivoted
//! factorization exists; without it, dependent rows of W — common in a shooting QP's predicted
//! set — gave zero pivots in most tries), and every solve is refined iteratively against K itself.
//! (x, z) is accepted only if it satisfies the QP's own optimality conditions (Nocedal & Wright,
//! *Numerical Optimization*, 2nd ed., Theorem 16.4 and §16.5):
//!
//! - the factored matrix has n positive pivots (its inertia (n, rows, 0)), so P is positive
//!   definite on the null space of A_W;
//! - stationarity: ‖Px + q + Aᵀz‖∞ ≤ ε_d;
//! - primal feasibility: |bᵢ − Aᵢx| ≤ ε_p on W, bᵢ − Aᵢx ≥ −ε_p on the nonnegative rows outside it;
//! - dual feasibility: zᵢ ≥ −ε_d on the nonnegative rows of W (then clipped to 0);
//!
//! complementarity (z = 0 off W, s = 0 on it) holds by construction. For a convex QP (P ⪰ 0, as the
//! SQP's positive definite model makes it) these are sufficient for the global minimum, so an
//! accepted answer is the one Clarabel would return, to the tolerances ε_p = tol · max(1, ‖b‖∞),
//! ε_d = tol · max(1, ‖q‖∞) with Clarabel's own `tol`. When a test of the signs fails, W is repaired
//! for the next try — the violated rows added, the rows with negative multipliers dropped: the
//! primal-dual active-set step of Hintermüller, Ito & Kunisch (SIAM J. Optim. 13, 2003) — and after
//! the last try, or a failed factorization, the caller falls back to Clarabel, whose answer gives
//! the next prediction (the rows with zᵢ > sᵢ). Nothing here changes what a QP's answer is, only
//! how often an interior-point method has to find it.

use super::kkt_system::{inf_norm, KktSystem};
use super::sparse::SparseMatrix;
use crate::error::Result;

/// The equality-constrained QP on a predicted active set, with its pattern fixed at construction.
#[derive(Debug)]
pub(crate) struct ActiveSetGuess {
    nvar: usize,
    zero_rows: usize,
    kkt: KktSystem,
    /// Whether each row of A is in W (the zero-cone rows always are).
    active: Vec<bool>,
    /// Whether `active` holds a prediction yet.
    predicted: bool,
    diag_x: Vec<f64>,
    diag_c: Vec<f64>,
    var_free: Vec<bool>,
    solution: Vec<f64>,
    ax: Vec<f64>,
    dual_residual: Vec<f64>,
    factorizations: u64,
    accepted: u64,
}

impl ActiveSetGuess {
    /// The pattern of Clarabel's data: P (upper triangle, `nvar` square), A (rows × `nvar`), the first
    /// `zero_rows` rows in the zero cone and the others in the nonnegative cone.
    pub(crate) fn new(p: &SparseMatrix, a: &SparseMatrix, zero_rows: usize) -> Result<Self> {
        let (nvar, rows) = (a.ncols(), a.nrows());
        Ok(Self {
            nvar,
            zero_rows,
            kkt: KktSystem::for_working_sets(p, a)?,
            active: (0..rows).map(|r| r < zero_rows).collect(),
            predicted: false,
            diag_x: vec![0.0; nvar],
            diag_c: vec![1.0; rows],
            var_free: vec![true; nvar],
            solution: vec![0.0; nvar + rows],
            ax: vec![0.0; rows],
            dual_residual: vec![0.0; nvar],
            factorizations: 0,
            accepted: 0,
        })
    }

    /// Predicts W from an interior-point answer: the nonnegative rows whose multiplier exceeds their
    /// slack (at a strictly complementary solution one of the two is of the solver's tolerance).
    pub(crate) fn predict(&mut self, z: &[f64], s: &[f64]) {
        predict_from_interior_point(&mut self.active, self.zero_rows, z, s);
        self.predicted = true;
    }

    /// Tries the QP with data (`p`, `q`, `a`, `b`) — the patterns of construction — on W, repairing
    /// W up to `tries − 1` times. `Ok(Some((x, z)))` for an answer that passed every test of the
    /// [module documentation](self) at tolerance `tol`; `Ok(None)` when none did or there is no
    /// prediction. `x` has `nvar` entries, `z` one per row of A.
    pub(crate) fn solve(
        &mut self,
        p: &SparseMatrix,
        q: &[f64],
        a: &SparseMatrix,
        b: &[f64],
        tol: f64,
        tries: u32,
    ) -> Result<Option<(&[f64], &[f64])>> {
        if !self.predicted {
            return Ok(None);
        }
        let nvar = self.nvar;
        let eps_p = tol * inf_norm(b).max(1.0);
        let eps_d = tol * inf_norm(q).max(1.0);
        for _ in 0..tries {
            for (d, &active) in self.diag_c.iter_mut().zip(&self.active) {
                *d = if active { 0.0 } else { 1.0 };
            }
            self.kkt.write(p.values(), &self.diag_x, a.values(), &self.diag_c, &self.var_free, &self.active)?;
            self.factorizations += 1;
            if self.kkt.factor() != Some(nvar) {
                // A zero pivot, or P not positive definite on the face: not this method's case.
                self.predicted = false;
                return Ok(None);
            }
            for (v, &qj) in self.solution[..nvar].iter_mut().zip(q) {
                *v = -qj;
            }
            for ((v, &br), &active) in self.solution[nvar..].iter_mut().zip(b).zip(&self.active) {
                *v = if active { br } else { 0.0 };
            }
            if !self.kkt.solve(&mut self.solution) {
                self.predicted = false;
                return Ok(None);
            }
            self.ax.fill(0.0);
            a.mul_add(&self.solution[..nvar], &mut self.ax);
            let mut changed = false;
            let mut unusable = false;
            let rows = self.active.iter_mut().zip(b.iter().zip(&self.ax)).zip(&self.solution[nvar..]);
            for (r, ((active, (&br, &axr)), &z)) in rows.enumerate() {
                let slack = br - axr;
                if *active {
                    if slack.abs() > eps_p {
                        // Rows of W that the factorization could not meet (e.g. dependent ones).
                        unusable = true;
                    } else if r >= self.zero_rows && z < -eps_d {
                        *active = false;
                        changed = true;
                    }
                } else if slack < -eps_p {
                    *active = true;
                    changed = true;
                }
            }
            // Px + q + Aᵀz, with the multipliers as solved.
            let (x, z) = self.solution.split_at(nvar);
            self.dual_residual.copy_from_slice(q);
            p.symmetric_upper_mul_add(x, &mut self.dual_residual);
            a.mul_transpose_add(z, &mut self.dual_residual);
            if unusable || inf_norm(&self.dual_residual) > eps_d || !self.solution.iter().all(|v| v.is_finite()) {
                self.predicted = false;
                return Ok(None);
            }
            if !changed {
                // The zero-cone multipliers are free; the nonnegative ones are clipped at 0.
                for (z, &active) in self.solution[nvar + self.zero_rows..].iter_mut().zip(&self.active[self.zero_rows..]) {
                    *z = if active { z.max(0.0) } else { 0.0 };
                }
                self.accepted += 1;
                let (x, z) = self.solution.split_at(nvar);
                return Ok(Some((x, z)));
            }
        }
        Ok(None)
    }

    /// Factorizations made (one per try).
    pub(crate) fn factorizations(&self) -> u64 {
        self.factorizations
    }

    /// QPs answered.
    pub(crate) fn accepted(&self) -> u64 {
        self.accepted
    }
}

/// W from an interior-point answer (z, s): the nonnegative rows (those after the first `zero_rows`)
/// whose multiplier exceeds their slack; the zero-cone rows are left as they are.
pub(crate) fn predict_from_interior_point(active: &mut [bool], zero_rows: usize, z: &[f64], s: &[f64]) {
    for (r, active) in active.iter_mut().enumerate().skip(zero_rows) {
        *active = z[r] > s[r];
    }
}
