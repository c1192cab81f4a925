//! A QP subproblem solved by a dual active-set method over one sparse factorization and a dense
//! Schur complement, warm-started from the previous QP's active set, before an interior-point solve.
//!
//! The QP is Clarabel's form: min ½xᵀPx + qᵀx s.t. Aᵢx = bᵢ on the first `zero_rows` rows,
//! Aᵢx ≤ bᵢ on the others, multipliers z with Px + q + Aᵀz = 0 and zᵢ ≥ 0 on the inequality rows.
//! The SQP's model makes P positive definite ([`super::hessian`]), so the QP is strictly convex and
//! the **dual method of Goldfarb & Idnani** (*A numerically stable dual method for solving strictly
//! convex quadratic programs*, Math. Program. 27, 1983) applies: every iterate is the minimizer of
//! the QP on a working set W of rows held as equalities, with zᵢ ≥ 0 on W's inequality rows (dual
//! feasible); the most violated row r outside W is then made to hold by raising its multiplier t
//! from 0 along
//!
//! ```text
//!   K_W ⎡ dx   ⎤ = ⎡ −A_rᵀ ⎤ ,   K_W = ⎡ P     A_Wᵀ ⎤ ,   x ← x + t dx, z_W ← z_W + t dz_W, z_r ← z_r + t,
//!       ⎣ dz_W ⎦   ⎣  0    ⎦         ⎣ A_W   0    ⎦
//! ```
//!
//! until r's slack reaches 0 (the full step t = −s_r/ρ, ρ = −A_r dx = A_r Z(ZᵀPZ)⁻¹ZᵀA_rᵀ ≥ 0, and r
//! joins W) or a multiplier of W reaches 0 first (the partial step; that row leaves W and the
//! direction is recomputed). A row r that depends on W (ρ = 0) gets the partial step alone, a pure
//! dual step; without one the QP is infeasible. The dual objective rises at every step, so no W
//! repeats, and W stays linearly independent — which the primal-dual repairs of
//! `optim::active_set_guess` (all violated rows in, all negative multipliers out) do not keep: on
//! the shooting QPs their W often holds nearly dependent rows (two sub-step check points of one
//! deflection, with multipliers of alternating sign) and the try is unusable
//! (docs/verify-performance.md, "Where the QPs left to Clarabel come from").
//!
//! **The Schur complement** (Gill, Murray, Saunders & Wright, *Sparse matrix methods in
//! optimization*, SIAM J. Sci. Stat. Comput. 5, 1984; Bartlett & Biegler, *QPSchur: a dual,
//! active-set, Schur-complement method for large-scale and structured convex quadratic
//! programming*, Optim. Eng. 7, 2006): K₀ = K_{W₀} of the predicted set W₀ is factored once, by
//! [`KktSystem`] (QDLDL after Ruiz's equilibration, δ = 10⁻⁸ static regularization; the solves
//! inside the iteration by its factors alone, unrefined — their error is the regularization's, about
//! 10⁻⁸ relative, and the answer is refined below), and each change of W since is a bordering column
//! u of
//!
//! ```text
//!   ⎡ K₀   U ⎤ ⎡ y ⎤ = ⎡ f ⎤ ,   C = −UᵀK₀⁻¹U:   C w = g − UᵀK₀⁻¹f,   y = K₀⁻¹f − (K₀⁻¹U) w,
//!   ⎣ Uᵀ   0 ⎦ ⎣ w ⎦   ⎣ g ⎦
//! ```
//!
//! u = (A_rᵀ, 0) for a row r added to W (w is its multiplier, the bordering equation A_r x = g),
//! u = e_{n+j} for a row j of W₀ dropped from it (the equation z_j = 0, w the row's slack). A
//! solve with K_W is one solve with K₀, k inner products and a dense LU solve of the k × k matrix C;
//! a change costs at most one solve with K₀ (for K₀⁻¹u; an added row's is the direction's). When
//! k reaches [`MAX_SCHUR_COLUMNS`], K₀ is refactored on the current W.
//!
//! **The start.** K₀ is factored on W₀; rows of W₀ that its solution does not meet (dependent or
//! inconsistent ones, met only in the least-squares sense of the regularization) leave W₀ and K₀
//! is refactored once. Then the rows of W with negative multipliers are dropped until none is
//! (each drop a Schur column; W only shrinks), which makes the iterate dual feasible. The
//! prediction is the previous answer's W (this method's or Clarabel's rows with zᵢ > sᵢ), or for a
//! warm-started SQP solve's first QP the rows whose starting multipliers are not negligible
//! (`QpSubproblem::predict_from_multipliers`). With no prediction the method does not run and the
//! caller asks the interior-point solver: a cold start from the equalities alone answered those
//! QPs on the 3R sweep of the README, at about 1300 dual steps each, 2.6× the solves' seconds.
//!
//! **The answer** is the working set's QP solution recomputed from the data and refined against
//! K_W itself (up to [`EQP_CORRECTIONS`] corrections, to a thousandth of the tolerances), accepted
//! only if it meets the QP's optimality conditions at the caller's tolerance — the tests of
//! `optim::active_set_guess`: n positive pivots of K₀ (P positive definite on its null space, as on
//! every other, P being positive definite), stationarity, primal feasibility of every row,
//! nonnegative multipliers. Anything else — an
//! infeasible QP, the change or factorization budget spent, a failed solve — returns no answer,
//! and the caller falls back to Clarabel. Nothing here changes what a QP's answer is.

use nalgebra::{DMatrix, Dyn, LU};

use super::active_set_guess::predict_from_interior_point;
use super::kkt_system::{inf_norm, KktSystem};
use super::sparse::SparseMatrix;
use crate::error::Result;

/// Changes of W held in the Schur complement before K₀ is refactored on the current W.
pub(crate) const MAX_SCHUR_COLUMNS: usize = 32;

/// A row r is taken as dependent on W when ρ = −A_r dx ≤ this × ‖A_r‖₂ ‖dx‖₂ (the component of
/// A_r in the null space of A_W, relative to A_r).
const DEPENDENCY_TOLERANCE: f64 = 1e-10;

/// Corrections at most of the answer's refinement against K_W.
const EQP_CORRECTIONS: usize = 3;

/// A change of W since K₀: the row and whether it was added or dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Change {
    /// A row outside W₀ now in W: the column (A_rᵀ, 0).
    Added(usize),
    /// A row of W₀ now outside W: the column e_{n+j}.
    Dropped(usize),
}

/// The dual active-set method of the [module documentation](self), its pattern fixed at construction.
#[derive(Debug)]
pub(crate) struct DualActiveSet {
    nvar: usize,
    zero_rows: usize,
    kkt: KktSystem,
    /// A's rows: for row r, `row_start[r]..row_start[r + 1]` into `row_entries` (column, value index).
    row_start: Vec<usize>,
    row_entries: Vec<(usize, usize)>,
    /// W₀, the rows of the factored K₀ (the zero-cone rows always are).
    base: Vec<bool>,
    /// W, the working set.
    active: Vec<bool>,
    /// Whether `active` holds a prediction.
    predicted: bool,
    changes: Vec<Change>,
    /// K₀⁻¹u of each change, `nvar + rows` entries each, one after the other.
    columns: Vec<f64>,
    /// The LU factorization of C = −UᵀK₀⁻¹U (`None` without changes), and a right-hand side.
    schur_lu: Option<LU<f64, Dyn, Dyn>>,
    schur_rhs: Vec<f64>,
    /// The acceptance tolerances of the solve under way.
    eps_p: f64,
    eps_d: f64,
    x: Vec<f64>,
    /// The multipliers of all rows (0 outside W).
    z: Vec<f64>,
    dx: Vec<f64>,
    dz: Vec<f64>,
    /// A work vector of `nvar + rows` entries (a right-hand side, then the solution of K₀).
    work: Vec<f64>,
    /// K₀⁻¹(−A_rᵀ, 0) of the last direction (the column of r if it joins W).
    direction_base: Vec<f64>,
    row_norms: Vec<f64>,
    ax: Vec<f64>,
    dual_residual: Vec<f64>,
    diag_x: Vec<f64>,
    diag_c: Vec<f64>,
    var_free: Vec<bool>,
    factorizations: u64,
    accepted: u64,
}

/// How the attempt ended, when not with an answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Outcome {
    /// Solved: (x, z) is the QP's solution on W.
    Solved,
    /// No answer from this method (the caller asks Clarabel).
    GaveUp,
}

impl DualActiveSet {
    /// The pattern of Clarabel's data: P (upper triangle, `nvar` square), A (rows × `nvar`), the first
    /// `zero_rows` rows in the zero cone and the others in the nonnegative cone.
    pub(crate) fn new(p: &SparseMatrix, a: &SparseMatrix, zero_rows: usize) -> Result<Self> {
        let (nvar, rows) = (a.ncols(), a.nrows());
        let kkt = KktSystem::for_working_sets(p, a)?;
        let mut row_start = vec![0; rows + 1];
        for (r, _, _) in a.iter_nonzeros() {
            row_start[r + 1] += 1;
        }
        for r in 0..rows {
            row_start[r + 1] += row_start[r];
        }
        let mut next = row_start.clone();
        let mut row_entries = vec![(0, 0); a.nnz()];
        for (r, c, k) in a.iter_nonzeros() {
            row_entries[next[r]] = (c, k);
            next[r] += 1;
        }
        let dim = nvar + rows;
        Ok(Self {
            nvar,
            zero_rows,
            kkt,
            row_start,
            row_entries,
            base: (0..rows).map(|r| r < zero_rows).collect(),
            active: (0..rows).map(|r| r < zero_rows).collect(),
            predicted: false,
            changes: Vec::with_capacity(MAX_SCHUR_COLUMNS),
            columns: vec![0.0; MAX_SCHUR_COLUMNS * dim],
            schur_lu: None,
            schur_rhs: Vec::with_capacity(MAX_SCHUR_COLUMNS),
            eps_p: 0.0,
            eps_d: 0.0,
            x: vec![0.0; nvar],
            z: vec![0.0; rows],
            dx: vec![0.0; nvar],
            dz: vec![0.0; rows],
            work: vec![0.0; dim],
            direction_base: vec![0.0; dim],
            row_norms: vec![0.0; rows],
            ax: vec![0.0; rows],
            dual_residual: vec![0.0; nvar],
            diag_x: vec![0.0; nvar],
            diag_c: vec![1.0; rows],
            var_free: vec![true; nvar],
            factorizations: 0,
            accepted: 0,
        })
    }

    /// Predicts W from an interior-point answer: the inequality rows whose multiplier exceeds their
    /// slack (at a strictly complementary solution one of the two is of the solver's tolerance).
    pub(crate) fn predict(&mut self, z: &[f64], s: &[f64]) {
        predict_from_interior_point(&mut self.active, self.zero_rows, z, s);
        self.predicted = true;
    }

    /// Predicts W as the rows marked in `active` (the zero-cone rows are in W whatever it says).
    pub(crate) fn predict_rows(&mut self, active: &[bool]) {
        for (r, (w, &a)) in self.active.iter_mut().zip(active).enumerate() {
            *w = a || r < self.zero_rows;
        }
        self.predicted = true;
    }

    /// Solves the QP with data (`p`, `q`, `a`, `b`) — the patterns of construction — from the
    /// predicted W, with at most `factorizations` factorizations of K₀. `Ok(Some((x, z)))` for an
    /// answer that passed every test of the [module documentation](self) at tolerance `tol`;
    /// `Ok(None)` otherwise. `x` has `nvar` entries, `z` one per row of A.
    pub(crate) fn solve(
        &mut self,
        p: &SparseMatrix,
        q: &[f64],
        a: &SparseMatrix,
        b: &[f64],
        tol: f64,
        factorizations: u32,
    ) -> Result<Option<(&[f64], &[f64])>> {
        if !self.predicted || factorizations == 0 {
            return Ok(None);
        }
        self.eps_p = tol * inf_norm(b).max(1.0);
        self.eps_d = tol * inf_norm(q).max(1.0);
        for (r, norm) in self.row_norms.iter_mut().enumerate() {
            let row = &self.row_entries[self.row_start[r]..self.row_start[r + 1]];
            *norm = row.iter().map(|&(_, k)| a.values()[k].powi(2)).sum::<f64>().sqrt();
        }
        let outcome = self.run(p, q, a, b, factorizations)?;
        if outcome != Outcome::Solved || !self.accept(p, q, a, b) {
            self.predicted = false;
            return Ok(None);
        }
        self.accepted += 1;
        Ok(Some((&self.x, &self.z)))
    }

    /// The dual active-set iteration from the predicted W, with at most `budget` factorizations.
    fn run(&mut self, p: &SparseMatrix, q: &[f64], a: &SparseMatrix, b: &[f64], mut budget: u32) -> Result<Outcome> {
        // K₀ on the prediction; rows of it that its solution cannot meet leave it once.
        if !self.refactor(p, a, &mut budget)? || !self.equality_qp(p, q, a, b) {
            return Ok(Outcome::GaveUp);
        }
        match self.unmet_rows(a, b) {
            Some(0) => {}
            Some(_) => {
                if !self.refactor(p, a, &mut budget)? || !self.equality_qp(p, q, a, b) || self.unmet_rows(a, b) != Some(0) {
                    return Ok(Outcome::GaveUp);
                }
            }
            None => return Ok(Outcome::GaveUp),
        }
        // Dual feasibility: drop the rows of W with negative multipliers until there are none.
        loop {
            let negative: Vec<usize> = (self.zero_rows..self.z.len()).filter(|&r| self.active[r] && self.z[r] < 0.0).collect();
            if negative.is_empty() {
                break;
            }
            for r in negative {
                if !self.change_row(Change::Dropped(r), p, a, &mut budget)? {
                    return Ok(Outcome::GaveUp);
                }
            }
            if !self.equality_qp(p, q, a, b) {
                return Ok(Outcome::GaveUp);
            }
        }
        let max_steps = (budget as usize + 1) * MAX_SCHUR_COLUMNS * 2;
        // Whether (x, z) is `equality_qp`'s answer on the current W, no step taken since (then the
        // answer need not be recomputed: the common case of a prediction that was right).
        let mut fresh = true;
        for _ in 0..max_steps {
            // The most violated row outside W, its slack relative to its norm.
            self.ax.fill(0.0);
            a.mul_add(&self.x, &mut self.ax);
            let mut violated = None;
            let mut worst = 0.0;
            let rows = b.iter().zip(&self.ax).zip(self.active.iter().zip(&self.row_norms)).enumerate().skip(self.zero_rows);
            for (r, ((&br, &axr), (&active, &norm))) in rows {
                let slack = br - axr;
                if !active && slack < -self.eps_p && norm > 0.0 {
                    let measure = slack / norm;
                    if measure < worst {
                        worst = measure;
                        violated = Some(r);
                    }
                }
            }
            let Some(r) = violated else {
                // Primal feasible: the answer on W from the data.
                return Ok(if fresh || self.equality_qp(p, q, a, b) { Outcome::Solved } else { Outcome::GaveUp });
            };
            fresh = false;
            let mut multiplier = 0.0;
            loop {
                if !self.direction(r, a) {
                    return Ok(Outcome::GaveUp);
                }
                let row = &self.row_entries[self.row_start[r]..self.row_start[r + 1]];
                let rho = -row.iter().map(|&(c, k)| a.values()[k] * self.dx[c]).sum::<f64>();
                let slack = b[r] - row.iter().map(|&(c, k)| a.values()[k] * self.x[c]).sum::<f64>();
                let mut partial = f64::INFINITY;
                let mut blocking = None;
                for i in self.zero_rows..self.z.len() {
                    if self.active[i] && self.dz[i] < 0.0 {
                        let t = self.z[i].max(0.0) / -self.dz[i];
                        if t < partial {
                            partial = t;
                            blocking = Some(i);
                        }
                    }
                }
                let dx_norm = self.dx.iter().map(|v| v * v).sum::<f64>().sqrt();
                let dependent = rho <= DEPENDENCY_TOLERANCE * self.row_norms[r] * dx_norm || rho <= 0.0;
                // The step that closes r's slack (0 if rounding closed it already).
                let full = if dependent { f64::INFINITY } else { (-slack).max(0.0) / rho };
                if dependent && blocking.is_none() {
                    // r depends on W and no multiplier limits the dual step: the QP is infeasible.
                    return Ok(Outcome::GaveUp);
                }
                let t = full.min(partial);
                if !dependent {
                    for (x, d) in self.x.iter_mut().zip(&self.dx) {
                        *x += t * d;
                    }
                }
                for i in self.zero_rows..self.z.len() {
                    if self.active[i] {
                        self.z[i] = (self.z[i] + t * self.dz[i]).max(0.0);
                    }
                }
                // The zero-cone multipliers are free.
                for i in 0..self.zero_rows {
                    self.z[i] += t * self.dz[i];
                }
                multiplier += t;
                if full <= partial {
                    self.z[r] = multiplier;
                    if !self.change_row(Change::Added(r), p, a, &mut budget)? {
                        return Ok(Outcome::GaveUp);
                    }
                    break;
                }
                let Some(i) = blocking else { return Ok(Outcome::GaveUp) };
                self.z[i] = 0.0;
                if !self.change_row(Change::Dropped(i), p, a, &mut budget)? {
                    return Ok(Outcome::GaveUp);
                }
            }
        }
        Ok(Outcome::GaveUp)
    }

    /// Factors K₀ on the current W (W₀ ← W, no changes), if the budget allows: `false` when it is
    /// spent, the factorization fails, or P is not positive definite on the null space of A_W.
    fn refactor(&mut self, p: &SparseMatrix, a: &SparseMatrix, budget: &mut u32) -> Result<bool> {
        if *budget == 0 {
            return Ok(false);
        }
        *budget -= 1;
        self.base.copy_from_slice(&self.active);
        self.changes.clear();
        self.schur_lu = None;
        for (d, &active) in self.diag_c.iter_mut().zip(&self.base) {
            *d = if active { 0.0 } else { 1.0 };
        }
        self.kkt.write(p.values(), &self.diag_x, a.values(), &self.diag_c, &self.var_free, &self.base)?;
        self.factorizations += 1;
        Ok(self.kkt.factor() == Some(self.nvar))
    }

    /// Removes from W the inequality rows of W whose slack the current x does not meet: their
    /// number, or `None` when an equality is not met (not this method's case).
    fn unmet_rows(&mut self, a: &SparseMatrix, b: &[f64]) -> Option<usize> {
        let eps_p = self.eps_p;
        self.ax.fill(0.0);
        a.mul_add(&self.x, &mut self.ax);
        let mut unmet = 0;
        let rows = b.iter().zip(&self.ax).zip(self.active.iter_mut().zip(&mut self.z)).skip(self.zero_rows);
        for ((&br, &axr), (active, z)) in rows {
            if *active && (br - axr).abs() > eps_p {
                *active = false;
                *z = 0.0;
                unmet += 1;
            }
        }
        // An equality the factorization cannot meet is not this method's case.
        let equalities_met = (0..self.zero_rows).all(|r| (b[r] - self.ax[r]).abs() <= eps_p);
        equalities_met.then_some(unmet)
    }

    /// The minimizer on W and its multipliers, into (x, z): K_W (x, z_W) = (−q, b_W), refined
    /// against K_W itself (the inner solves are unrefined) until its residual is a
    /// thousandth of the acceptance tolerances, three corrections at most.
    fn equality_qp(&mut self, p: &SparseMatrix, q: &[f64], a: &SparseMatrix, b: &[f64]) -> bool {
        let n = self.nvar;
        for (v, &qj) in self.work[..n].iter_mut().zip(q) {
            *v = -qj;
        }
        self.work[n..].copy_from_slice(b);
        if !self.working_set_solve(a, false) {
            return false;
        }
        self.x.copy_from_slice(&self.work[..n]);
        self.z.copy_from_slice(&self.work[n..]);
        for _ in 0..=EQP_CORRECTIONS {
            // r_x = −q − Px − Aᵀz, r_c = b − Ax on W.
            self.dual_residual.iter_mut().zip(q).for_each(|(r, &qj)| *r = -qj);
            self.work[..n].fill(0.0);
            p.symmetric_upper_mul_add(&self.x, &mut self.work[..n]);
            a.mul_transpose_add(&self.z, &mut self.work[..n]);
            let mut error_x: f64 = 0.0;
            for (r, &v) in self.dual_residual.iter_mut().zip(&self.work[..n]) {
                *r -= v;
                error_x = error_x.max(r.abs());
            }
            self.ax.fill(0.0);
            a.mul_add(&self.x, &mut self.ax);
            let mut error_c: f64 = 0.0;
            for (r, (&br, &axr)) in b.iter().zip(&self.ax).enumerate() {
                let residual = if self.active[r] { br - axr } else { 0.0 };
                self.work[n + r] = residual;
                error_c = error_c.max(residual.abs());
            }
            if !(error_x.is_finite() && error_c.is_finite()) {
                return false;
            }
            if error_x <= 1e-3 * self.eps_d && error_c <= 1e-3 * self.eps_p {
                return true;
            }
            self.work[..n].copy_from_slice(&self.dual_residual);
            if !self.working_set_solve(a, false) {
                return false;
            }
            for (x, d) in self.x.iter_mut().zip(&self.work[..n]) {
                *x += d;
            }
            for (z, d) in self.z.iter_mut().zip(&self.work[n..]) {
                *z += d;
            }
        }
        // Refinement did not reach the thousandth: `accept` judges the answer as it is.
        self.x.iter().chain(&self.z).all(|v| v.is_finite())
    }

    /// The direction (dx, dz) of raising row r's multiplier: K_W (dx, dz_W) = (−A_rᵀ, 0). Keeps
    /// K₀⁻¹(−A_rᵀ, 0) for r's column.
    fn direction(&mut self, r: usize, a: &SparseMatrix) -> bool {
        let n = self.nvar;
        self.work.fill(0.0);
        for &(c, k) in &self.row_entries[self.row_start[r]..self.row_start[r + 1]] {
            self.work[c] -= a.values()[k];
        }
        if !self.working_set_solve(a, true) {
            return false;
        }
        self.dx.copy_from_slice(&self.work[..n]);
        self.dz.copy_from_slice(&self.work[n..]);
        self.dx.iter().chain(&self.dz).all(|v| v.is_finite())
    }

    /// Solves K_W (x, z_W) = (f_x, f_c on W) with `work` = (f_x, f_c for every row) on entry and
    /// (x, z for every row, 0 off W) on return: the bordered system with f = (f_x, f_c on W₀'s rows
    /// in W, 0 on the others) and g = f_c on the added rows, 0 on the dropped ones. With `keep`,
    /// K₀⁻¹f stays in `direction_base`.
    fn working_set_solve(&mut self, a: &SparseMatrix, keep: bool) -> bool {
        let n = self.nvar;
        self.schur_rhs.clear();
        for &change in &self.changes {
            self.schur_rhs.push(if let Change::Added(r) = change { self.work[n + r] } else { 0.0 });
        }
        for ((v, &base), &active) in self.work[n..].iter_mut().zip(&self.base).zip(&self.active) {
            if !(base && active) {
                *v = 0.0;
            }
        }
        if !self.inner_solve() {
            return false;
        }
        if keep {
            self.direction_base.copy_from_slice(&self.work);
        }
        let k = self.changes.len();
        if k > 0 {
            // w = C⁻¹(g − Uᵀy₀), y = y₀ − (K₀⁻¹U) w.
            for i in 0..k {
                self.schur_rhs[i] -= self.border_dot(self.changes[i], &self.work, a);
            }
            let Some(lu) = self.schur_lu.as_ref() else { return false };
            let mut w = nalgebra::DVector::from_column_slice(&self.schur_rhs);
            if !lu.solve_mut(&mut w) {
                return false;
            }
            let dim = self.work.len();
            for (i, &wi) in w.iter().enumerate() {
                let column = &self.columns[i * dim..(i + 1) * dim];
                for (y, c) in self.work.iter_mut().zip(column) {
                    *y -= wi * c;
                }
            }
            // The multipliers of the added rows are their w; the dropped rows' are 0 (their w is
            // their slack).
            for (change, &wi) in self.changes.iter().zip(w.iter()) {
                match *change {
                    Change::Added(r) => self.work[n + r] = wi,
                    Change::Dropped(j) => self.work[n + j] = 0.0,
                }
            }
        }
        true
    }

    /// `work` ← K₀⁻¹ `work` by the factors alone, unrefined (module documentation).
    fn inner_solve(&mut self) -> bool {
        self.kkt.solve_factored(&mut self.work)
    }

    /// uᵀv for the column u of `change`.
    fn border_dot(&self, change: Change, v: &[f64], a: &SparseMatrix) -> f64 {
        match change {
            Change::Added(r) => self.row_entries[self.row_start[r]..self.row_start[r + 1]].iter().map(|&(c, k)| a.values()[k] * v[c]).sum(),
            Change::Dropped(j) => v[self.nvar + j],
        }
    }

    /// Adds row r to W (with `Change::Added`) or drops it (`Change::Dropped`): cancels the opposite
    /// change if there is one (r back to its W₀ status), else borders K₀ with the column K₀⁻¹u —
    /// for an added row −K₀⁻¹(−A_rᵀ, 0) from the last direction, for a dropped one a solve of
    /// e_{n+r} —, or refactors K₀ on the new W when the Schur complement is full. `false` if a solve
    /// or the refactorization fails.
    fn change_row(&mut self, change: Change, p: &SparseMatrix, a: &SparseMatrix, budget: &mut u32) -> Result<bool> {
        let (r, opposite) = match change {
            Change::Added(r) => (r, Change::Dropped(r)),
            Change::Dropped(r) => (r, Change::Added(r)),
        };
        self.active[r] = matches!(change, Change::Added(_));
        if !self.active[r] {
            self.z[r] = 0.0;
        }
        if let Some(k) = self.changes.iter().position(|&c| c == opposite) {
            self.remove_change(k, a);
            return Ok(true);
        }
        if self.changes.len() == MAX_SCHUR_COLUMNS {
            // (x, z) stay W's minimizer; only its representation changes.
            return self.refactor(p, a, budget);
        }
        let dim = self.work.len();
        let k = self.changes.len();
        match change {
            Change::Added(_) => {
                for (c, &d) in self.columns[k * dim..(k + 1) * dim].iter_mut().zip(&self.direction_base) {
                    *c = -d;
                }
            }
            Change::Dropped(_) => {
                self.work.fill(0.0);
                self.work[self.nvar + r] = 1.0;
                if !self.inner_solve() {
                    return Ok(false);
                }
                self.columns[k * dim..(k + 1) * dim].copy_from_slice(&self.work);
            }
        }
        self.changes.push(change);
        self.rebuild_schur(a);
        Ok(true)
    }

    /// Removes change k (the last column moves into its place).
    fn remove_change(&mut self, k: usize, a: &SparseMatrix) {
        let dim = self.work.len();
        let last = self.changes.len() - 1;
        if k != last {
            self.columns.copy_within(last * dim..(last + 1) * dim, k * dim);
        }
        self.changes.swap_remove(k);
        self.rebuild_schur(a);
    }

    /// C = −UᵀK₀⁻¹U from the stored columns.
    fn rebuild_schur(&mut self, a: &SparseMatrix) {
        let (k, dim) = (self.changes.len(), self.work.len());
        let mut schur = DMatrix::zeros(k, k);
        for j in 0..k {
            let column = &self.columns[j * dim..(j + 1) * dim];
            for i in 0..k {
                schur[(i, j)] = -self.border_dot(self.changes[i], column, a);
            }
        }
        // C is symmetric in exact arithmetic; average away the rounding.
        for j in 0..k {
            for i in 0..j {
                let mean = 0.5 * (schur[(i, j)] + schur[(j, i)]);
                schur[(i, j)] = mean;
                schur[(j, i)] = mean;
            }
        }
        self.schur_lu = Some(schur.lu());
    }

    /// The QP's optimality conditions at (x, z) on W (module documentation); clips the inequality
    /// multipliers at 0.
    fn accept(&mut self, p: &SparseMatrix, q: &[f64], a: &SparseMatrix, b: &[f64]) -> bool {
        let (eps_p, eps_d) = (self.eps_p, self.eps_d);
        self.ax.fill(0.0);
        a.mul_add(&self.x, &mut self.ax);
        for (r, ((&br, &axr), (&active, &z))) in b.iter().zip(&self.ax).zip(self.active.iter().zip(&self.z)).enumerate() {
            let slack = br - axr;
            let ok = if active { slack.abs() <= eps_p && (r < self.zero_rows || z >= -eps_d) } else { slack >= -eps_p && z == 0.0 };
            if !ok {
                return false;
            }
        }
        self.dual_residual.copy_from_slice(q);
        p.symmetric_upper_mul_add(&self.x, &mut self.dual_residual);
        a.mul_transpose_add(&self.z, &mut self.dual_residual);
        if inf_norm(&self.dual_residual) > eps_d || !self.x.iter().chain(&self.z).all(|v| v.is_finite()) {
            return false;
        }
        for (z, &active) in self.z[self.zero_rows..].iter_mut().zip(&self.active[self.zero_rows..]) {
            *z = if active { z.max(0.0) } else { 0.0 };
        }
        true
    }

    /// Factorizations of K₀ made.
    pub(crate) fn factorizations(&self) -> u64 {
        self.factorizations
    }

    /// QPs answered.
    pub(crate) fn accepted(&self) -> u64 {
        self.accepted
    }
}
