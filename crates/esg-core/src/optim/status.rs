//! How an SQP solve ended.

use std::fmt;

use super::qp::QpStatus;
use crate::error::{Error, NumericalMethod, SolverStatus};

/// How [`SqpSolver::solve`](crate::optim::SqpSolver::solve) — or
/// [`InteriorPointSolver::solve`](crate::optim::InteriorPointSolver::solve), which shares it —
/// ended. Only [`SqpStatus::Converged`] comes with an answer
/// ([`SqpSolution::optimal`](crate::optim::SqpSolution::optimal)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum SqpStatus {
    /// The KKT residuals are below the tolerances: a first-order (KKT) point, local minimum if the
    /// second-order conditions hold there (which the method does not check).
    Converged,
    /// The iteration limit was reached first.
    IterationLimit,
    /// The wall-clock limit was reached first.
    TimeLimit,
    /// The constraint violation is not zero and no step reduces it to first order: a stationary
    /// point of the ℓ1 violation, so the nonlinear program is (at least locally) infeasible.
    LocallyInfeasible,
    /// No step length gave sufficient decrease of the merit function.
    LineSearchFailed,
    /// A QP subproblem failed with this status even after regularization.
    QpFailed(QpStatus),
    /// An iterate or its function values became non-finite (or larger than 1e20): the iteration
    /// diverged (seen with [`Globalization::FullStep`](crate::optim::Globalization::FullStep));
    /// for the interior-point method also a KKT matrix whose inertia no correction up to 10⁴⁰
    /// repaired.
    Diverged,
}

impl SqpStatus {
    /// Whether the solve converged.
    pub fn is_converged(self) -> bool {
        self == Self::Converged
    }

    /// The error of a solve that ended this way after `iterations` iterations (`None` if it
    /// converged): [`Error::NotConverged`] with [`NumericalMethod::Sqp`], or with
    /// [`NumericalMethod::SqpSubproblem`] and Clarabel's status if a QP failed.
    pub fn error(self, iterations: usize) -> Option<Error> {
        self.error_of(NumericalMethod::Sqp, iterations)
    }

    /// [`SqpStatus::error`] of a solve by `method` ([`NumericalMethod::Sqp`] or
    /// [`NumericalMethod::InteriorPoint`], which share this status).
    pub fn error_of(self, method: NumericalMethod, iterations: usize) -> Option<Error> {
        let (method, status) = match self {
            Self::Converged => return None,
            Self::IterationLimit => (method, SolverStatus::IterationLimit { iterations }),
            Self::TimeLimit => (method, SolverStatus::TimeLimit),
            Self::LocallyInfeasible => (method, SolverStatus::LocallyInfeasible),
            Self::LineSearchFailed => (method, SolverStatus::LineSearchFailed),
            Self::Diverged => (method, SolverStatus::Diverged),
            Self::QpFailed(qp) => (NumericalMethod::SqpSubproblem, qp.as_solver_status().unwrap_or(SolverStatus::Unsolved)),
        };
        Some(Error::NotConverged { method, status })
    }
}

impl fmt::Display for SqpStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Converged => f.write_str("converged"),
            Self::IterationLimit => f.write_str("iteration limit"),
            Self::TimeLimit => f.write_str("time limit"),
            Self::LocallyInfeasible => f.write_str("locally infeasible"),
            Self::LineSearchFailed => f.write_str("line search failed"),
            Self::QpFailed(qp) => write!(f, "QP subproblem failed ({qp:?})"),
            Self::Diverged => f.write_str("diverged"),
        }
    }
}
