//! The result of one optimal-control solve.

use super::check_points::CheckPoints;
use crate::error::{NumericalMethod, Result};
use crate::optim::{KktResiduals, SqpCounts, SqpStatus};
use crate::sets::Sense;

/// The trajectory at the shooting nodes: node k at t_k = k t_f / N (N + 1 nodes), the motor
/// velocity w_k constant on [t_k, t_{k+1}) (N intervals). Re-simulating it from `w` with
/// `substeps` RK4 steps per interval gives back the node states (to the SQP's feasibility
/// tolerance); a finer integrator gives them to its own accuracy.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trajectory {
    /// Node times t_k (s) (N + 1).
    #[serde(with = "crate::lossless_json::vector")]
    pub t: Vec<f64>,
    /// Motor positions θ(t_k) (N + 1 rows of n).
    #[serde(with = "crate::lossless_json::rows")]
    pub theta: Vec<Vec<f64>>,
    /// Link positions q(t_k).
    #[serde(with = "crate::lossless_json::rows")]
    pub q: Vec<Vec<f64>>,
    /// Link velocities q̇(t_k).
    #[serde(with = "crate::lossless_json::rows")]
    pub qd: Vec<Vec<f64>>,
    /// Motor velocities w on each interval (N rows of n).
    #[serde(with = "crate::lossless_json::rows")]
    pub w: Vec<Vec<f64>>,
    /// RK4 sub-steps per interval of the transcription.
    pub substeps: usize,
}

/// The result of [`crate::ocp::verify_direction`]: how the SQP ended, its statistics, the last
/// iterate's trajectory, and — only if it converged — the speed ([`OcpSolution::speed`]).
///
/// It serializes (serde) with every `f64` exact ([`crate::ocp::VerificationJournal`] stores solves
/// so), the warm-start data included.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OcpSolution {
    /// How the SQP ended; only [`SqpStatus::Converged`] gives a speed.
    pub status: SqpStatus,
    /// SQP iterations.
    pub iterations: usize,
    /// Wall-clock seconds of the solve (the SQP and the evaluations it made).
    #[serde(with = "crate::lossless_json::scalar")]
    pub seconds: f64,
    /// Seconds of `seconds` spent evaluating the shooting NLP (integration, sensitivities,
    /// Hessians); the rest is the SQP's own work, mostly its QP subproblems.
    #[serde(with = "crate::lossless_json::scalar")]
    pub evaluation_seconds: f64,
    /// The SQP's work counts (QP solves and their interior-point iterations, evaluations), summed
    /// over every solve of the direction (check-point rounds, refinements, polish).
    pub counts: SqpCounts,
    /// The objective −uᵀJ_v q̇(t_f) + ε t_f + ∫ ½ wᵀRw dt at the last iterate.
    #[serde(with = "crate::lossless_json::scalar")]
    pub objective: f64,
    /// KKT residuals at the last iterate: `feasibility` is the primal residual (largest constraint
    /// violation), `stationarity` the (scaled) dual residual.
    pub residuals: KktResiduals,
    /// t_f of the last iterate (s).
    #[serde(with = "crate::lossless_json::scalar")]
    pub final_time: f64,
    /// The transcription's integration error estimate: |x_N^(S) − x_N^(2S)|∞, the terminal states
    /// re-simulated from the controls with S and 2S RK4 sub-steps (NaN when not converged).
    #[serde(with = "crate::lossless_json::scalar")]
    pub discretization_error: f64,
    /// The largest deflection |θᵢ − qᵢ| / φmax,ᵢ over the nodes and interior sub-steps of the
    /// transcription (1 = at the bound).
    #[serde(with = "crate::lossless_json::scalar")]
    pub max_deflection_ratio: f64,
    /// The largest deflection |θᵢ − qᵢ| (rad or m) over the same points.
    #[serde(with = "crate::lossless_json::scalar")]
    pub max_deflection: f64,
    /// The trajectory of the last iterate.
    pub trajectory: Trajectory,
    /// The unit task direction u.
    #[serde(with = "crate::lossless_json::vector")]
    pub direction: Vec<f64>,
    /// The sense of the terminal condition.
    pub sense: Sense,
    /// The rigid robot's TMP speed along the same direction in the same sense (m/s), set by
    /// [`crate::ocp::verify_directions`] where it is not zero up to rounding (`None` from
    /// [`crate::ocp::solve`]). The elastic robot can
    /// move its links as the rigid one does (motors at a TMP vertex, the links following), so a
    /// converged speed below it by more than [`BELOW_RIGID_SLACK`] is not a maximum speed but the
    /// optimum of a problem whose weights (ε t_f, R, in SI units) outweigh this robot's speeds, or
    /// whose horizon is short against its slowest vibration: [`OcpSolution::speed`] withholds it.
    #[serde(with = "crate::lossless_json::optional")]
    pub rigid_speed: Option<f64>,
    /// The NLP method of the last solve ([`crate::ocp::NlpMethod`]), named in the error of a
    /// solve that did not converge.
    pub(crate) method: NumericalMethod,
    /// uᵀ J_v(q_d) q̇(t_f) at the last iterate, converged or not.
    #[serde(rename = "speed_at_last_iterate", with = "crate::lossless_json::scalar")]
    pub(crate) last_speed: f64,
    /// The problem's speed unit Σ_j |J_v(q_d) e_j| θ̇max,j (m/s, [`crate::ocp::OcpProblem::speed_scale`]),
    /// against which an OC speed is zero up to the solve's accuracy (0 in journals written before
    /// it was kept).
    #[serde(default, with = "crate::lossless_json::scalar")]
    pub(crate) speed_unit: f64,
    #[serde(with = "crate::lossless_json::vector")]
    pub(crate) variables: Vec<f64>,
    #[serde(with = "crate::lossless_json::vector")]
    pub(crate) constraint_multipliers: Vec<f64>,
    #[serde(with = "crate::lossless_json::vector")]
    pub(crate) bound_multipliers: Vec<f64>,
    /// The interior check points the NLP imposed.
    pub(crate) check_points: CheckPoints,
}

/// The relative amount by which a converged OC speed may fall below the rigid TMP speed
/// ([`OcpSolution::rigid_speed`]) before it is withheld: 10⁻³, above the transcription's
/// discretization error (2·10⁻⁴ on the terminal state).
pub const BELOW_RIGID_SLACK: f64 = 1e-3;

impl OcpSolution {
    /// The TCP speed uᵀ J_v(q_d) q̇(t_f) (m/s) of the optimal trajectory, or the
    /// [`crate::Error::NotConverged`] of the NLP method's status when it did not converge, or
    /// [`crate::Error::BelowRigidSpeed`] when it converged below the rigid speed
    /// ([`OcpSolution::rigid_speed`]).
    pub fn speed(&self) -> Result<f64> {
        if let Some(error) = self.status.error_of(self.method, self.iterations) {
            return Err(error);
        }
        match self.rigid_speed {
            Some(rigid) if self.is_below_rigid() => Err(crate::Error::BelowRigidSpeed { speed: self.last_speed, rigid }),
            _ => Ok(self.last_speed),
        }
    }

    /// Whether the solve converged below the rigid TMP speed ([`OcpSolution::rigid_speed`]) by more
    /// than [`BELOW_RIGID_SLACK`].
    pub fn is_below_rigid(&self) -> bool {
        self.is_converged() && self.rigid_speed.is_some_and(|rigid| self.last_speed < (1.0 - BELOW_RIGID_SLACK) * rigid)
    }

    /// Whether [`OcpSolution::speed`] gives a speed: converged, and not below the rigid speed.
    pub fn has_speed(&self) -> bool {
        self.is_converged() && !self.is_below_rigid()
    }

    /// The SQP status as a snake_case name for machine-readable output (the CLI's JSON, the Python
    /// dicts): "converged", "below_rigid" ([`OcpSolution::is_below_rigid`]), "iteration_limit",
    /// "time_limit", "locally_infeasible", "line_search_failed", "qp_failed" or "diverged".
    pub fn status_name(&self) -> &'static str {
        if self.is_below_rigid() {
            return "below_rigid";
        }
        match self.status {
            SqpStatus::Converged => "converged",
            SqpStatus::IterationLimit => "iteration_limit",
            SqpStatus::TimeLimit => "time_limit",
            SqpStatus::LocallyInfeasible => "locally_infeasible",
            SqpStatus::LineSearchFailed => "line_search_failed",
            SqpStatus::QpFailed(_) => "qp_failed",
            SqpStatus::Diverged => "diverged",
        }
    }

    /// Whether the SQP converged.
    pub fn is_converged(&self) -> bool {
        self.status.is_converged()
    }

    /// uᵀ J_v q̇(t_f) at the last iterate whatever the status: a diagnostic, not an answer unless
    /// [`OcpSolution::is_converged`].
    pub fn speed_at_last_iterate(&self) -> f64 {
        self.last_speed
    }

    /// The NLP variables of the last iterate (for warm starts; layout of
    /// [`crate::ocp::ShootingNlp`]).
    pub fn variables(&self) -> &[f64] {
        &self.variables
    }

    /// The multipliers of the last iterate: (λ of the constraint rows, z of the variable bounds),
    /// in the layout and sign convention of [`crate::optim::Nlp`] for the
    /// [`crate::ocp::ShootingNlp`] of [`OcpSolution::check_points`] — for warm starts and for
    /// checking optimality conditions.
    pub fn multipliers(&self) -> (&[f64], &[f64]) {
        (&self.constraint_multipliers, &self.bound_multipliers)
    }

    /// The interior check points the last NLP imposed: with the settings' intervals and
    /// [`Trajectory::substeps`] they rebuild that NLP
    /// ([`crate::ocp::ShootingNlp::with_check_points`]).
    pub fn check_points(&self) -> &CheckPoints {
        &self.check_points
    }
}
