//! The result of an SQP solve: its status, its statistics, and the point it stopped at.

use super::status::SqpStatus;
use crate::error::{NumericalMethod, Result};

/// The first-order optimality measures of a point and multiplier estimate (the convergence test of
/// IPOPT, Wächter & Biegler, Math. Program. 106, 2006, eqs. (5)–(6)):
///
/// ```text
///   stationarity    = ‖∇f + Jᵀλ + z‖∞ / s_d
///   feasibility     = maxᵢ max(c_L,i − cᵢ, cᵢ − c_U,i, 0)       (bounds hold at every iterate)
///   complementarity = maxᵢ |λᵢ⁺ (c_U,i − cᵢ)|, |λᵢ⁻ (cᵢ − c_L,i)| and the same for z with x / s_d
///   s_d = max(s_max, (‖λ‖₁ + ‖z‖₁)/(m + n)) / s_max,   s_max = 100
/// ```
///
/// where λ⁺ = max(λ, 0), λ⁻ = max(−λ, 0); a multiplier of the wrong sign for the bounds present
/// (e.g. λᵢ > 0 with c_U,i = ∞) counts in full as complementarity.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct KktResiduals {
    /// Scaled stationarity of the Lagrangian (dual residual).
    #[serde(with = "crate::lossless_json::scalar")]
    pub stationarity: f64,
    /// Largest constraint violation (primal residual).
    #[serde(with = "crate::lossless_json::scalar")]
    pub feasibility: f64,
    /// Scaled complementarity.
    #[serde(with = "crate::lossless_json::scalar")]
    pub complementarity: f64,
}

/// Counts of the work an SQP solve did.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct SqpCounts {
    /// QP subproblems solved (all kinds: regular, regularized retries, elastic, corrections).
    pub qp_solves: u64,
    /// KKT factorizations over all QP solves: one per Clarabel interior-point iteration and one per
    /// factorization from a predicted active set ([`crate::optim::QpSettings::active_set_tries`]:
    /// per try of the repair method; per QP, and per 32 changes of the working set, of the dual
    /// active-set method).
    pub qp_iterations: u64,
    /// QP solves answered on a predicted active set, without Clarabel (counted in `qp_solves` too).
    #[serde(default)]
    pub qp_active_set_solves: u64,
    /// Objective evaluations (constraints are evaluated as often).
    pub function_evaluations: u64,
    /// Gradient evaluations (Jacobians and Hessians as often).
    pub derivative_evaluations: u64,
    /// Iterations whose QP was solved in elastic mode.
    pub elastic_iterations: u64,
    /// Full steps accepted through a second-order correction.
    pub second_order_corrections: u64,
    /// Iterations whose step is Newton's on the QP's active set ([`crate::optim::eqp`]).
    pub eqp_steps: u64,
    /// Iterations whose step is the QP's moved along negative curvature ([`crate::optim::eqp`]).
    pub curvature_steps: u64,
    /// Quasi-Newton resets (after a failed line search).
    pub hessian_resets: u64,
    /// Iterations that projected a nearly optimal iterate onto its linearized constraints
    /// ([`crate::optim::SqpSettingsBuilder::feasibility_projection`]).
    #[serde(default)]
    pub feasibility_projections: u64,
}

impl std::ops::AddAssign for SqpCounts {
    /// Adds the counts of another solve (the work of several solves of one problem, as the
    /// optimal-control verifier's check-point rounds and refinements).
    fn add_assign(&mut self, other: Self) {
        // Destructured, so that a new count cannot be left out of the sum.
        let Self {
            qp_solves,
            qp_iterations,
            qp_active_set_solves,
            function_evaluations,
            derivative_evaluations,
            elastic_iterations,
            second_order_corrections,
            eqp_steps,
            curvature_steps,
            hessian_resets,
            feasibility_projections,
        } = other;
        self.qp_solves += qp_solves;
        self.qp_iterations += qp_iterations;
        self.qp_active_set_solves += qp_active_set_solves;
        self.function_evaluations += function_evaluations;
        self.derivative_evaluations += derivative_evaluations;
        self.elastic_iterations += elastic_iterations;
        self.second_order_corrections += second_order_corrections;
        self.eqp_steps += eqp_steps;
        self.curvature_steps += curvature_steps;
        self.hessian_resets += hessian_resets;
        self.feasibility_projections += feasibility_projections;
    }
}

/// A point of the solve: variables, multipliers, objective.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point<'a> {
    /// The variables x.
    pub x: &'a [f64],
    /// The constraint multipliers λ (signs as in [`crate::optim::Nlp`]).
    pub constraint_multipliers: &'a [f64],
    /// The bound multipliers z.
    pub bound_multipliers: &'a [f64],
    /// The objective f(x).
    pub objective: f64,
}

/// The result of [`SqpSolver::solve`](crate::optim::SqpSolver::solve) and of
/// [`InteriorPointSolver::solve`](crate::optim::InteriorPointSolver::solve). The point is reachable only
/// through [`SqpSolution::optimal`], which fails unless the solve converged, or through
/// [`SqpSolution::last_iterate`], whose name says what it is.
#[derive(Clone, Debug, PartialEq)]
pub struct SqpSolution {
    /// How the solve ended.
    pub status: SqpStatus,
    /// SQP iterations (QP steps taken).
    pub iterations: usize,
    /// The objective at the last iterate.
    pub objective: f64,
    /// The KKT residuals at the last iterate.
    pub residuals: KktResiduals,
    /// The ℓ1 penalty parameter at the end.
    pub penalty: f64,
    /// Wall-clock seconds of the solve.
    pub seconds: f64,
    /// Work counts.
    pub counts: SqpCounts,
    /// The method that produced it ([`NumericalMethod::Sqp`] or [`NumericalMethod::InteriorPoint`]).
    pub method: NumericalMethod,
    pub(crate) x: Vec<f64>,
    pub(crate) lambda: Vec<f64>,
    pub(crate) z: Vec<f64>,
}

impl SqpSolution {
    /// The KKT point, if the solve converged; otherwise the [`crate::Error::NotConverged`] of
    /// [`SqpStatus::error`].
    pub fn optimal(&self) -> Result<Point<'_>> {
        match self.status.error_of(self.method, self.iterations) {
            None => Ok(self.last_iterate()),
            Some(error) => Err(error),
        }
    }

    /// The point the solve stopped at, whatever its status: for diagnostics and for warm starts,
    /// not an answer unless [`SqpSolution::status`] is [`SqpStatus::Converged`].
    pub fn last_iterate(&self) -> Point<'_> {
        Point { x: &self.x, constraint_multipliers: &self.lambda, bound_multipliers: &self.z, objective: self.objective }
    }
}
