//! The quadratic subproblem of the SQP method, solved by Clarabel with sparse matrices.
//!
//! **Regular form** (Nocedal & Wright, *Numerical Optimization*, 2nd ed., §18.1, eq. (18.11)):
//!
//! ```text
//!   minimize    ½ pᵀHp + gᵀp
//!   subject to  r_L ≤ J p ≤ r_U      (r = c_L − c(x), c_U − c(x): the linearized constraints)
//!               p_L ≤ p ≤ p_U        (p = x_L − x, x_U − x: the bounds)
//! ```
//!
//! **Elastic form**, for when the linearization is inconsistent (§18.3, "Handling inconsistent
//! linearizations", the ℓ1 penalty problem (18.12); the elastic mode of SNOPT, Gill, Murray & Saunders,
//! SIAM Review 47, 2005): one violation tᵢ ≥ 0 per constraint, priced by the penalty μ,
//!
//! ```text
//!   minimize    ½ pᵀHp + gᵀp + μ Σᵢ tᵢ
//!   subject to  J p − t ≤ r_U,   J p + t ≥ r_L,   t ≥ 0,   p_L ≤ p ≤ p_U
//! ```
//!
//! which is always feasible (the bounds alone are, since the iterate lies inside them) and whose
//! μ Σ tᵢ is μ times the ℓ1 violation of the linearized constraints.
//!
//! Clarabel's standard form is min ½xᵀPx + qᵀx s.t. Ax + s = b, s ∈ K. Equalities (r_L = r_U, and
//! fixed variables) go to the zero cone, every finite one-sided bound to the nonnegative cone as a row
//! of A (J_i or −J_i, eᵢ or −eᵢ); infinite bounds get no row. Which rows exist depends only on which
//! bounds are finite or equal, fixed for a nonlinear program, so **the pattern of P and A is the same
//! at every SQP iteration** and the Clarabel solver is built once and then refilled through its
//! data-updating API (`update_P`, `update_A`, `update_q`, `update_b`), which keeps the symbolic
//! factorization of its KKT matrix and all its memory. Clarabel's equilibration (its diagonal
//! scaling of the data) is computed from the first data and kept for the updates; if the data change
//! by orders of magnitude between iterations that scaling can become poor, which
//! [`QpSettings::reuse_solver`] = false (rebuild at every solve) avoids at the cost of a fresh symbolic
//! analysis. Clarabel's presolve (which drops rows with infinite bounds, and with it the update API)
//! is off: this type never writes such rows.
//!
//! Clarabel's duals z satisfy Px + q + Aᵀz = 0; they are mapped back to the signed multipliers of
//! [`crate::optim::Nlp`] (λᵢ = z(upper row) − z(lower row)), so that Hp + g + Jᵀλ + z_b = 0.
//!
//! With [`QpSettings::active_set_tries`] > 0 (the regular form only), a solve first tries the same
//! data, in the same form, from the active set of the previous solve — by Goldfarb & Idnani's dual
//! active-set method over a Schur complement (module `optim::dual_active_set`, the default) or by
//! equality-constrained QPs on a repaired set (module `optim::active_set_guess`), as
//! [`QpSettings::active_set_method`] says — and calls Clarabel only if that answer does not meet the
//! QP's optimality conditions at [`QpSettings::tolerance`].

use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus as Clarabel, SupportedConeT};

use super::active_set_guess::ActiveSetGuess;
use super::dual_active_set::DualActiveSet;
use super::sparse::SparseMatrix;
use crate::error::{Error, Result, SolverStatus};

/// Which bounds of a constraint row or variable are present.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BoundKind {
    /// Neither bound is finite.
    Free,
    /// Only the lower bound is finite.
    Lower,
    /// Only the upper bound is finite.
    Upper,
    /// Both bounds are finite and different.
    Both,
    /// Both bounds are finite and equal.
    Equality,
}

impl BoundKind {
    /// The kind of the bounds `lower ≤ · ≤ upper` (±∞ for none).
    pub fn of(lower: f64, upper: f64) -> Self {
        match (lower.is_finite(), upper.is_finite()) {
            (true, true) if lower == upper => Self::Equality,
            (true, true) => Self::Both,
            (true, false) => Self::Lower,
            (false, true) => Self::Upper,
            (false, false) => Self::Free,
        }
    }

    fn has_lower(self) -> bool {
        matches!(self, Self::Lower | Self::Both | Self::Equality)
    }

    fn has_upper(self) -> bool {
        matches!(self, Self::Upper | Self::Both | Self::Equality)
    }
}

/// How a QP solve ended: Clarabel's status, one to one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum QpStatus {
    /// Solved to Clarabel's tolerances.
    Solved,
    /// Solved to Clarabel's reduced tolerances only.
    AlmostSolved,
    /// The constraints are inconsistent.
    PrimalInfeasible,
    /// The objective is unbounded below on the feasible set (H not positive definite there).
    DualInfeasible,
    /// Inconsistent to reduced accuracy.
    AlmostPrimalInfeasible,
    /// Unbounded to reduced accuracy.
    AlmostDualInfeasible,
    /// Clarabel's iteration limit.
    MaxIterations,
    /// Clarabel's time limit.
    MaxTime,
    /// A numerical error (e.g. in the KKT factorization).
    NumericalError,
    /// No sufficient progress.
    InsufficientProgress,
    /// Stopped by a callback.
    CallbackTerminated,
    /// The solver did not run.
    Unsolved,
}

impl QpStatus {
    fn from_clarabel(status: Clarabel) -> Self {
        match status {
            Clarabel::Solved => Self::Solved,
            Clarabel::AlmostSolved => Self::AlmostSolved,
            Clarabel::PrimalInfeasible => Self::PrimalInfeasible,
            Clarabel::DualInfeasible => Self::DualInfeasible,
            Clarabel::AlmostPrimalInfeasible => Self::AlmostPrimalInfeasible,
            Clarabel::AlmostDualInfeasible => Self::AlmostDualInfeasible,
            Clarabel::MaxIterations => Self::MaxIterations,
            Clarabel::MaxTime => Self::MaxTime,
            Clarabel::NumericalError => Self::NumericalError,
            Clarabel::InsufficientProgress => Self::InsufficientProgress,
            Clarabel::CallbackTerminated => Self::CallbackTerminated,
            Clarabel::Unsolved => Self::Unsolved,
        }
    }

    /// Whether the step can be used: [`QpStatus::Solved`] or [`QpStatus::AlmostSolved`] (an SQP step
    /// need not be exact; the line search checks it).
    pub fn is_usable(self) -> bool {
        matches!(self, Self::Solved | Self::AlmostSolved)
    }

    /// Whether Clarabel found the constraints inconsistent (to full or reduced accuracy).
    pub fn is_primal_infeasible(self) -> bool {
        matches!(self, Self::PrimalInfeasible | Self::AlmostPrimalInfeasible)
    }

    /// The status of [`crate::Error::NotConverged`] for a solve that did not succeed (`None` for
    /// [`QpStatus::Solved`]).
    pub fn as_solver_status(self) -> Option<SolverStatus> {
        Some(match self {
            Self::Solved => return None,
            Self::AlmostSolved => SolverStatus::AlmostSolved,
            Self::PrimalInfeasible => SolverStatus::PrimalInfeasible,
            Self::DualInfeasible => SolverStatus::DualInfeasible,
            Self::AlmostPrimalInfeasible => SolverStatus::AlmostPrimalInfeasible,
            Self::AlmostDualInfeasible => SolverStatus::AlmostDualInfeasible,
            Self::MaxIterations => SolverStatus::MaxIterations,
            Self::MaxTime => SolverStatus::MaxTime,
            Self::NumericalError => SolverStatus::NumericalError,
            Self::InsufficientProgress => SolverStatus::InsufficientProgress,
            Self::CallbackTerminated => SolverStatus::CallbackTerminated,
            Self::Unsolved => SolverStatus::Unsolved,
        })
    }
}

/// How a QP is tried on the previous QP's active set before Clarabel
/// ([`QpSettings::active_set_tries`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ActiveSetMethod {
    /// The equality-constrained QP on the predicted set, its violated rows added and its negative
    /// multipliers dropped between factorizations (Hintermüller, Ito & Kunisch's primal-dual
    /// active-set step; module `optim::active_set_guess`). `active_set_tries` factorizations at most.
    Repair,
    /// Goldfarb & Idnani's dual active-set method from the predicted set, one row at a time, its
    /// changes held in a Schur complement of one factorization (module `optim::dual_active_set`).
    /// `active_set_tries` factorizations at most (one, and one per 32 changes).
    #[default]
    Dual,
}

/// Settings of the QP subproblem's Clarabel solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QpSettings {
    /// Clarabel's `tol_feas`, `tol_gap_abs` and `tol_gap_rel`.
    pub tolerance: f64,
    /// Clarabel's iteration limit.
    pub max_iterations: u32,
    /// Refill one Clarabel solver through its update API (true) or build a new one at every solve.
    pub reuse_solver: bool,
    /// Clarabel's iterative refinement of every KKT solve (its `iterative_refinement_enable`).
    /// Without it each Clarabel iteration saves a residual of the KKT system per solve and the
    /// refinement step, and its directions carry the error of Clarabel's static regularization
    /// (10⁻⁸ on the KKT diagonal): enough for the optimal-control verifier's SQP tolerances
    /// (10⁻⁶, 10⁻⁴), which turn it off ([`crate::ocp::OcpSettings`]), not for tolerances near 10⁻¹⁰.
    pub iterative_refinement: bool,
    /// Factorizations at most on the predicted active set before Clarabel is called (0: never try;
    /// the regular form only). Each QP is first solved from the previous QP's active set by
    /// [`QpSettings::active_set_method`] and the answer is kept only if it meets the QP's optimality
    /// conditions at [`QpSettings::tolerance`]. For QPs whose Hessian is positive definite, as the
    /// SQP's model makes it.
    pub active_set_tries: u32,
    /// How the tries on the predicted active set are made.
    pub active_set_method: ActiveSetMethod,
}

impl Default for QpSettings {
    /// Tolerance 10⁻⁹, 200 iterations, one reused solver, iterative refinement on, no active-set
    /// tries.
    fn default() -> Self {
        Self {
            tolerance: 1e-9,
            max_iterations: 200,
            reuse_solver: true,
            iterative_refinement: true,
            active_set_tries: 0,
            active_set_method: ActiveSetMethod::Dual,
        }
    }
}

/// Where an entry of Clarabel's A comes from.
#[derive(Clone, Copy, Debug)]
enum Source {
    /// `sign` times stored nonzero `nz` of J.
    Jacobian { nz: usize, sign: f64 },
    /// A constant (identity rows of the bounds and the elastic violations).
    Constant(f64),
}

/// The rows of Clarabel's A that belong to one constraint row or variable.
#[derive(Clone, Copy, Debug, Default)]
struct Rows {
    /// Zero-cone row (equality).
    equal: Option<usize>,
    /// Nonnegative row of the upper bound (A row = +J_i or +eᵢ, b = upper).
    upper: Option<usize>,
    /// Nonnegative row of the lower bound (A row = −J_i or −eᵢ, b = −lower).
    lower: Option<usize>,
}

/// The QP subproblem with a fixed pattern, and the Clarabel solver that is reused for it (see the
/// [module documentation](self)).
pub struct QpSubproblem {
    n: usize,
    m: usize,
    jacobian_nnz: usize,
    elastic: bool,
    row_rows: Vec<Rows>,
    var_rows: Vec<Rows>,
    /// Nonnegative rows tᵢ ≥ 0 of the elastic form.
    violation_rows: Vec<usize>,
    a: SparseMatrix,
    a_sources: Vec<Source>,
    a_entry_values: Vec<f64>,
    p: SparseMatrix,
    q: Vec<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    settings: QpSettings,
    solver: Option<DefaultSolver<f64>>,
    guess: Option<WarmStart>,
    answer: QpAnswer,
    iterations: u64,
    solves: u64,
}

impl std::fmt::Debug for QpSubproblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QpSubproblem")
            .field("n", &self.n)
            .field("m", &self.m)
            .field("elastic", &self.elastic)
            .field("rows", &self.b.len())
            .field("settings", &self.settings)
            .finish_non_exhaustive()
    }
}

impl QpSubproblem {
    /// The subproblem for a Hessian with the pattern of `hessian` (its upper triangle, n × n) and a
    /// Jacobian with the pattern of `jacobian` (m × n), constraint rows whose bounds are of the kinds
    /// `row_kinds` (length m) and variables whose bounds are of the kinds `var_kinds` (length n);
    /// `elastic` chooses the elastic form. Only the patterns are read here; the values come with
    /// every [`QpSubproblem::solve`].
    pub fn new(
        hessian: &SparseMatrix,
        jacobian: &SparseMatrix,
        row_kinds: &[BoundKind],
        var_kinds: &[BoundKind],
        elastic: bool,
        settings: QpSettings,
    ) -> Result<Self> {
        let n = hessian.ncols();
        let m = jacobian.nrows();
        crate::error::ensure_count("QP Hessian rows", hessian.nrows(), n)?;
        crate::error::ensure_count("QP Jacobian columns", jacobian.ncols(), n)?;
        crate::error::ensure_count("QP constraint bound kinds", row_kinds.len(), m)?;
        crate::error::ensure_count("QP variable bound kinds", var_kinds.len(), n)?;
        let nvar = if elastic { n + m } else { n };

        // Row numbering: the zero cone first, then the nonnegative cone.
        let mut row_rows = vec![Rows::default(); m];
        let mut var_rows = vec![Rows::default(); n];
        let mut next = 0;
        if !elastic {
            for (i, kind) in row_kinds.iter().enumerate() {
                if *kind == BoundKind::Equality {
                    row_rows[i].equal = Some(next);
                    next += 1;
                }
            }
        }
        for (j, kind) in var_kinds.iter().enumerate() {
            if *kind == BoundKind::Equality {
                var_rows[j].equal = Some(next);
                next += 1;
            }
        }
        let zero_rows = next;
        for (i, kind) in row_kinds.iter().enumerate() {
            if kind.has_upper() && row_rows[i].equal.is_none() {
                row_rows[i].upper = Some(next);
                next += 1;
            }
            if kind.has_lower() && row_rows[i].equal.is_none() {
                row_rows[i].lower = Some(next);
                next += 1;
            }
        }
        let mut violation_rows = Vec::new();
        if elastic {
            for _ in 0..m {
                violation_rows.push(next);
                next += 1;
            }
        }
        for (j, kind) in var_kinds.iter().enumerate() {
            if *kind != BoundKind::Equality {
                if kind.has_upper() {
                    var_rows[j].upper = Some(next);
                    next += 1;
                }
                if kind.has_lower() {
                    var_rows[j].lower = Some(next);
                    next += 1;
                }
            }
        }
        let rows = next;

        // The entries of A and where their values come from.
        let mut entries = Vec::new();
        let mut a_sources = Vec::new();
        for (r, c, nz) in jacobian.iter_nonzeros() {
            let target = row_rows[r];
            for (row, sign) in [(target.equal, 1.0), (target.upper, 1.0), (target.lower, -1.0)] {
                if let Some(row) = row {
                    entries.push((row, c));
                    a_sources.push(Source::Jacobian { nz, sign });
                }
            }
        }
        if elastic {
            for (i, target) in row_rows.iter().enumerate() {
                for row in [target.upper, target.lower].into_iter().flatten() {
                    entries.push((row, n + i));
                    a_sources.push(Source::Constant(-1.0));
                }
                entries.push((violation_rows[i], n + i));
                a_sources.push(Source::Constant(-1.0));
            }
        }
        for (j, target) in var_rows.iter().enumerate() {
            for (row, sign) in [(target.equal, 1.0), (target.upper, 1.0), (target.lower, -1.0)] {
                if let Some(row) = row {
                    entries.push((row, j));
                    a_sources.push(Source::Constant(sign));
                }
            }
        }
        let a = SparseMatrix::from_entries("QP constraint matrix", rows, nvar, &entries)?;
        let p_entries: Vec<(usize, usize)> = hessian.iter_nonzeros().map(|(r, c, _)| (r, c)).collect();
        let p = SparseMatrix::symmetric_upper_from_entries("QP Hessian", nvar, &p_entries)?;
        let mut cones = Vec::new();
        if zero_rows > 0 {
            cones.push(SupportedConeT::ZeroConeT(zero_rows));
        }
        if rows > zero_rows {
            cones.push(SupportedConeT::NonnegativeConeT(rows - zero_rows));
        }
        let guess = if settings.active_set_tries > 0 && !elastic {
            Some(match settings.active_set_method {
                ActiveSetMethod::Repair => WarmStart::Repair(Box::new(ActiveSetGuess::new(&p, &a, zero_rows)?)),
                ActiveSetMethod::Dual => WarmStart::Dual(Box::new(DualActiveSet::new(&p, &a, zero_rows)?)),
            })
        } else {
            None
        };
        Ok(Self {
            n,
            m,
            jacobian_nnz: jacobian.nnz(),
            elastic,
            row_rows,
            var_rows,
            violation_rows,
            a_entry_values: vec![0.0; a_sources.len()],
            a,
            a_sources,
            p,
            q: vec![0.0; nvar],
            b: vec![0.0; rows],
            cones,
            settings,
            solver: None,
            guess,
            answer: QpAnswer {
                step: vec![0.0; n],
                violations: vec![0.0; if elastic { m } else { 0 }],
                row_multipliers: vec![0.0; m],
                bound_multipliers: vec![0.0; n],
            },
            iterations: 0,
            solves: 0,
        })
    }

    /// Whether this is the elastic form.
    pub fn is_elastic(&self) -> bool {
        self.elastic
    }

    /// Solves the subproblem with the values of `hessian` (same pattern as at [`QpSubproblem::new`];
    /// only the upper triangle is read), gradient `g`, `jacobian` (same pattern), the bounds of J p
    /// (`row_lower`, `row_upper`) and of p (`var_lower`, `var_upper`), and for the elastic form the
    /// penalty `penalty` = μ > 0 (ignored by the regular form). Bounds of kinds other than those given at
    /// construction are read as the constructed kinds (an infinite bound where a finite one was
    /// declared is an error).
    ///
    /// Returns the status; the step and the multipliers are those of the last solve whose status
    /// [is usable](QpStatus::is_usable). An [`Error`] only for data that do not fit the pattern, and
    /// [`Error::Internal`] if Clarabel refuses data that do.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        hessian: &SparseMatrix,
        g: &[f64],
        jacobian: &SparseMatrix,
        row_lower: &[f64],
        row_upper: &[f64],
        var_lower: &[f64],
        var_upper: &[f64],
        penalty: f64,
    ) -> Result<QpStatus> {
        let (n, m) = (self.n, self.m);
        crate::error::ensure_count("QP Hessian nonzeros", hessian.nnz(), self.p.entries())?;
        crate::error::ensure_len("QP gradient", g, n)?;
        crate::error::ensure_count("QP Jacobian nonzeros", jacobian.nnz(), self.jacobian_nnz)?;
        crate::error::ensure_len("QP constraint lower bounds", row_lower, m)?;
        crate::error::ensure_len("QP constraint upper bounds", row_upper, m)?;
        crate::error::ensure_len("QP variable lower bounds", var_lower, n)?;
        crate::error::ensure_len("QP variable upper bounds", var_upper, n)?;

        // P, q. The elastic form is solved as (½pᵀHp + gᵀp)/μ + Σ t, the same minimizer with data
        // of moderate size for any μ (Clarabel's equilibration, computed once, stays adequate), and
        // its duals are scaled back by μ.
        let scale = if self.elastic && penalty.is_finite() && penalty > 0.0 { 1.0 / penalty } else { 1.0 };
        self.p.set_values(hessian.values())?;
        if scale != 1.0 {
            self.p.values_mut().iter_mut().for_each(|v| *v *= scale);
        }
        for (q, &gj) in self.q.iter_mut().zip(g) {
            *q = scale * gj;
        }
        self.q[n..].fill(1.0);
        // A.
        let jv = jacobian.values();
        for (value, source) in self.a_entry_values.iter_mut().zip(&self.a_sources) {
            *value = match *source {
                Source::Jacobian { nz, sign } => sign * jv[nz],
                Source::Constant(v) => v,
            };
        }
        self.a.set_values(&self.a_entry_values)?;
        // b.
        let mut bad = None;
        for (rows, (&lo, &up)) in
            self.row_rows.iter().chain(&self.var_rows).zip(row_lower.iter().chain(var_lower).zip(row_upper.iter().chain(var_upper)))
        {
            if let Some(r) = rows.equal {
                self.b[r] = up;
            }
            if let Some(r) = rows.upper {
                self.b[r] = up;
            }
            if let Some(r) = rows.lower {
                self.b[r] = -lo;
            }
            for r in [rows.equal, rows.upper, rows.lower].into_iter().flatten() {
                if !self.b[r].is_finite() {
                    bad = Some(self.b[r]);
                }
            }
        }
        for &r in &self.violation_rows {
            self.b[r] = 0.0;
        }
        if let Some(value) = bad {
            return Err(Error::NotFinite { what: "a QP bound declared finite".to_owned(), value });
        }

        if let Some(guess) = self.guess.as_mut() {
            if let Some((x, z)) =
                guess.solve(&self.p, &self.q, &self.a, &self.b, self.settings.tolerance, self.settings.active_set_tries)?
            {
                self.answer.store(&self.row_rows, &self.var_rows, x, z, scale);
                self.solves += 1;
                return Ok(QpStatus::Solved);
            }
        }
        let status = self.run_clarabel()?;
        if status.is_usable() {
            if let Some(solver) = &self.solver {
                self.answer.store(&self.row_rows, &self.var_rows, &solver.solution.x, &solver.solution.z, scale);
                if let Some(guess) = self.guess.as_mut() {
                    guess.predict(&solver.solution.z, &solver.solution.s);
                }
            }
        }
        Ok(status)
    }

    fn run_clarabel(&mut self) -> Result<QpStatus> {
        let internal = |what: &str, e: &dyn std::fmt::Display| Error::Internal { what: format!("{what}: {e}") };
        let reuse = self.settings.reuse_solver && self.solver.as_ref().is_some_and(|s| s.is_data_update_allowed());
        if reuse {
            if let Some(solver) = self.solver.as_mut() {
                let updated = solver
                    .update_P(&self.p.csc().nzval)
                    .and_then(|()| solver.update_A(&self.a.csc().nzval))
                    .and_then(|()| solver.update_q(&self.q))
                    .and_then(|()| solver.update_b(&self.b));
                updated.map_err(|e| internal("Clarabel refused the QP data update", &e))?;
            }
        } else {
            let tol = self.settings.tolerance;
            let settings = DefaultSettingsBuilder::default()
                .verbose(false)
                .presolve_enable(false)
                .input_sparse_dropzeros(false)
                .tol_feas(tol)
                .tol_gap_abs(tol)
                .tol_gap_rel(tol)
                .max_iter(self.settings.max_iterations)
                .iterative_refinement_enable(self.settings.iterative_refinement)
                .build()
                .map_err(|e| internal("the Clarabel settings are invalid", &e))?;
            let solver = DefaultSolver::new(self.p.csc(), &self.q, self.a.csc(), &self.b, &self.cones, settings)
                .map_err(|e| internal("the QP subproblem is malformed", &e))?;
            self.solver = Some(solver);
        }
        let Some(solver) = self.solver.as_mut() else {
            return Err(Error::Internal { what: "the QP solver was not set up".to_owned() });
        };
        solver.solve();
        self.iterations += u64::from(solver.solution.iterations);
        self.solves += 1;
        Ok(QpStatus::from_clarabel(solver.solution.status))
    }

    /// Predicts the active set of the next solve from multipliers of the [`crate::optim::Nlp`]'s
    /// constraints (`row_multipliers`, λ) and bounds (`bound_multipliers`, z) — a warm start's: the
    /// upper side of a row or bound with a positive multiplier, the lower side of one with a
    /// negative multiplier, where |multiplier| > 10⁻⁸ × the largest (an interior-point answer's
    /// multipliers of inactive rows are small, not zero). Only the [`ActiveSetMethod::Dual`] method
    /// takes it (it corrects a wrong prediction on its own; the repair method's tries, measured on
    /// the 3R sweep, answered 16 of 121 such QPs, a net loss); a no-op otherwise.
    pub fn predict_from_multipliers(&mut self, row_multipliers: &[f64], bound_multipliers: &[f64]) {
        let Some(WarmStart::Dual(dual)) = self.guess.as_mut() else { return };
        let largest = row_multipliers.iter().chain(bound_multipliers).fold(0.0_f64, |a, b| a.max(b.abs()));
        let threshold = 1e-8 * largest;
        let mut active = vec![false; self.b.len()];
        let sides = self.row_rows.iter().zip(row_multipliers).chain(self.var_rows.iter().zip(bound_multipliers));
        for (rows, &multiplier) in sides {
            if let Some(r) = rows.equal {
                active[r] = true;
            }
            if let (Some(r), true) = (rows.upper, multiplier > threshold) {
                active[r] = true;
            }
            if let (Some(r), true) = (rows.lower, multiplier < -threshold) {
                active[r] = true;
            }
        }
        dual.predict_rows(&active);
    }

    /// The step p of the last usable solve.
    pub fn step(&self) -> &[f64] {
        &self.answer.step
    }

    /// The violations t of the last usable elastic solve (empty for the regular form).
    pub fn violations(&self) -> &[f64] {
        &self.answer.violations
    }

    /// The constraint multipliers λ of the last usable solve (signs as in [`crate::optim::Nlp`]).
    pub fn row_multipliers(&self) -> &[f64] {
        &self.answer.row_multipliers
    }

    /// The bound multipliers z of the last usable solve.
    pub fn bound_multipliers(&self) -> &[f64] {
        &self.answer.bound_multipliers
    }

    /// Clarabel iterations summed over all solves.
    pub fn clarabel_iterations(&self) -> u64 {
        self.iterations
    }

    /// Solves so far (by Clarabel or on a predicted active set).
    pub fn solves(&self) -> u64 {
        self.solves
    }

    /// The work of all solves so far ([`QpSettings::active_set_tries`] for the active-set part).
    pub fn work(&self) -> QpWork {
        let (tries, answered) = self.guess.as_ref().map_or((0, 0), |g| (g.factorizations(), g.accepted()));
        QpWork { solves: self.solves, factorizations: self.iterations + tries, active_set_solves: answered }
    }
}

/// The work of a [`QpSubproblem`]'s solves, summed; differences of two give the work between them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct QpWork {
    /// Solves (by Clarabel or on a predicted active set).
    pub solves: u64,
    /// KKT factorizations: one per Clarabel iteration and one per factorization from a predicted
    /// active set.
    pub factorizations: u64,
    /// Solves answered on a predicted active set.
    pub active_set_solves: u64,
}

impl std::ops::Sub for QpWork {
    type Output = Self;

    fn sub(self, before: Self) -> Self {
        Self {
            solves: self.solves - before.solves,
            factorizations: self.factorizations - before.factorizations,
            active_set_solves: self.active_set_solves - before.active_set_solves,
        }
    }
}

impl std::ops::Add for QpWork {
    type Output = Self;

    fn add(self, other: Self) -> Self {
        Self {
            solves: self.solves + other.solves,
            factorizations: self.factorizations + other.factorizations,
            active_set_solves: self.active_set_solves + other.active_set_solves,
        }
    }
}

/// The step and multipliers of the last usable solve, in the [`crate::optim::Nlp`]'s terms.
#[derive(Debug)]
struct QpAnswer {
    step: Vec<f64>,
    violations: Vec<f64>,
    row_multipliers: Vec<f64>,
    bound_multipliers: Vec<f64>,
}

impl QpAnswer {
    /// Reads Clarabel's primal `x` and dual `z` (of the problem scaled by `scale`) back through the
    /// rows of the constraints (`row_rows`) and variables (`var_rows`).
    fn store(&mut self, row_rows: &[Rows], var_rows: &[Rows], x: &[f64], z: &[f64], scale: f64) {
        let (n, m) = (self.step.len(), self.row_multipliers.len());
        self.step.copy_from_slice(&x[..n]);
        if !self.violations.is_empty() {
            self.violations.copy_from_slice(&x[n..n + m]);
        }
        let multiplier =
            |rows: &Rows| (rows.equal.map_or(0.0, |r| z[r]) + rows.upper.map_or(0.0, |r| z[r]) - rows.lower.map_or(0.0, |r| z[r])) / scale;
        for (lambda, rows) in self.row_multipliers.iter_mut().zip(row_rows) {
            *lambda = multiplier(rows);
        }
        for (zb, rows) in self.bound_multipliers.iter_mut().zip(var_rows) {
            *zb = multiplier(rows);
        }
    }
}

/// The method that tries a QP on the previous one's active set.
#[derive(Debug)]
enum WarmStart {
    Repair(Box<ActiveSetGuess>),
    Dual(Box<DualActiveSet>),
}

impl WarmStart {
    fn solve(
        &mut self,
        p: &SparseMatrix,
        q: &[f64],
        a: &SparseMatrix,
        b: &[f64],
        tol: f64,
        tries: u32,
    ) -> Result<Option<(&[f64], &[f64])>> {
        match self {
            Self::Repair(guess) => guess.solve(p, q, a, b, tol, tries),
            Self::Dual(dual) => dual.solve(p, q, a, b, tol, tries),
        }
    }

    fn predict(&mut self, z: &[f64], s: &[f64]) {
        match self {
            Self::Repair(guess) => guess.predict(z, s),
            Self::Dual(dual) => dual.predict(z, s),
        }
    }

    fn factorizations(&self) -> u64 {
        match self {
            Self::Repair(guess) => guess.factorizations(),
            Self::Dual(dual) => dual.factorizations(),
        }
    }

    fn accepted(&self) -> u64 {
        match self {
            Self::Repair(guess) => guess.accepted(),
            Self::Dual(dual) => dual.accepted(),
        }
    }
}
