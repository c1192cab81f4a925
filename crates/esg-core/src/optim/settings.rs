//! The settings of the SQP method, made through a validated builder.
//!
//! ```
//! use esg_core::optim::{HessianMode, SqpSettings};
//!
//! let settings = SqpSettings::builder().tolerance(1e-8).max_iterations(200).hessian(HessianMode::DampedBfgs).build()?;
//! assert_eq!(settings.max_iterations(), 200);
//! assert!(SqpSettings::builder().armijo(0.7).build().is_err()); // sufficient decrease must be in (0, ½)
//! # Ok::<(), esg_core::Error>(())
//! ```

use super::qp::QpSettings;
use crate::error::{Error, Result};

/// Where the quadratic term of the QP subproblem comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum HessianMode {
    /// The problem's [`Nlp::hessian_values`](crate::optim::Nlp::hessian_values) if it has a
    /// [`hessian_structure`](crate::optim::Nlp::hessian_structure), else damped BFGS.
    #[default]
    Auto,
    /// The problem's Hessian H (exact or Gauss–Newton), made positive definite for the QP: H itself
    /// if it is, else H + ρJ_EᵀJ_E (same QP solution; positive definite when H is on the null space
    /// of the equality constraints), else with each block's eigenvalues below the minimum curvature
    /// raised to it (Nocedal & Wright, 2nd ed., §3.4). A problem without a Hessian is an error.
    Exact,
    /// Damped BFGS updates (Powell 1978; Nocedal & Wright, Procedure 18.2), block by block over
    /// [`Nlp::hessian_blocks`](crate::optim::Nlp::hessian_blocks).
    DampedBfgs,
}

/// How the step length is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum Globalization {
    /// Backtracking line search with a filter (Wächter & Biegler 2005, as in IPOPT) and a
    /// second-order correction; where no step is acceptable to the filter, the ℓ1 merit function
    /// along the same step decides. The default.
    #[default]
    Filter,
    /// Backtracking on the ℓ1 merit function with a second-order correction.
    LineSearch,
    /// Every QP step taken in full: the local SQP method (Nocedal & Wright, Algorithm 18.1), for
    /// comparison and tests; it converges only from close enough to a solution.
    FullStep,
}

/// The settings of [`SqpSolver`](crate::optim::SqpSolver). Build them with [`SqpSettings::builder`];
/// [`SqpSettings::default`] is the builder's defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct SqpSettings {
    pub(crate) tol_stationarity: f64,
    pub(crate) tol_feasibility: f64,
    pub(crate) tol_complementarity: f64,
    pub(crate) max_iterations: usize,
    pub(crate) time_limit: f64,
    pub(crate) hessian: HessianMode,
    pub(crate) min_curvature: f64,
    pub(crate) globalization: Globalization,
    pub(crate) armijo: f64,
    pub(crate) backtrack: f64,
    pub(crate) min_step: f64,
    pub(crate) penalty_margin: f64,
    pub(crate) initial_penalty: f64,
    pub(crate) max_penalty: f64,
    pub(crate) second_order_correction: bool,
    pub(crate) feasibility_projection: bool,
    pub(crate) equality_augmentation: bool,
    pub(crate) eqp_step: bool,
    pub(crate) qp: QpSettings,
    pub(crate) verbose: bool,
}

impl Default for SqpSettings {
    fn default() -> Self {
        SqpSettingsBuilder::new().settings
    }
}

impl SqpSettings {
    /// A builder with the defaults.
    pub fn builder() -> SqpSettingsBuilder {
        SqpSettingsBuilder::new()
    }

    /// Tolerance on the scaled stationarity ‖∇f + Jᵀλ + z‖∞ / s_d (see [`crate::optim::KktResiduals`]).
    pub fn tol_stationarity(&self) -> f64 {
        self.tol_stationarity
    }

    /// Tolerance on the largest constraint violation (absolute, in the constraints' units).
    pub fn tol_feasibility(&self) -> f64 {
        self.tol_feasibility
    }

    /// Tolerance on the scaled complementarity.
    pub fn tol_complementarity(&self) -> f64 {
        self.tol_complementarity
    }

    /// The largest number of SQP iterations (QP steps).
    pub fn max_iterations(&self) -> usize {
        self.max_iterations
    }

    /// Wall-clock limit in seconds (∞ for none).
    pub fn time_limit(&self) -> f64 {
        self.time_limit
    }

    /// The Hessian mode.
    pub fn hessian(&self) -> HessianMode {
        self.hessian
    }

    /// The least eigenvalue of a convexified exact Hessian block.
    pub fn min_curvature(&self) -> f64 {
        self.min_curvature
    }

    /// The globalization.
    pub fn globalization(&self) -> Globalization {
        self.globalization
    }

    /// The sufficient-decrease constant η of the Armijo condition.
    pub fn armijo(&self) -> f64 {
        self.armijo
    }

    /// The factor by which the step length shrinks at each backtracking step.
    pub fn backtrack(&self) -> f64 {
        self.backtrack
    }

    /// The shortest step length tried before the line search fails.
    pub fn min_step(&self) -> f64 {
        self.min_step
    }

    /// The settings of the QP subproblems' Clarabel solver.
    pub fn qp(&self) -> QpSettings {
        self.qp
    }

    /// Whether each iteration is printed to stderr.
    pub fn verbose(&self) -> bool {
        self.verbose
    }

    /// Whether the exact mode may convexify the Hessian with ρJ_EᵀJ_E (see
    /// [`SqpSettingsBuilder::equality_augmentation`]).
    pub fn equality_augmentation(&self) -> bool {
        self.equality_augmentation
    }

    /// Whether the exact mode replaces the QP's step by the EQP step on its active set (see
    /// [`SqpSettingsBuilder::eqp_step`]).
    pub fn eqp_step(&self) -> bool {
        self.eqp_step
    }

    /// Whether an iterate that meets every test but feasibility is projected onto its linearized
    /// constraints (see [`SqpSettingsBuilder::feasibility_projection`]).
    pub fn feasibility_projection(&self) -> bool {
        self.feasibility_projection
    }
}

/// The builder of [`SqpSettings`]; [`SqpSettingsBuilder::build`] checks every value.
#[derive(Clone, Debug)]
pub struct SqpSettingsBuilder {
    settings: SqpSettings,
}

impl Default for SqpSettingsBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl SqpSettingsBuilder {
    /// The defaults: tolerances 1e-6, 100 iterations, no time limit, [`HessianMode::Auto`], minimum
    /// curvature 1e-8, line search with η = 1e-4, backtracking factor ½, shortest step 1e-10, penalty
    /// margin ρ = 0.1, initial penalty 1, largest penalty 1e10, second-order correction on, QP
    /// tolerance 1e-9 with solver reuse, quiet.
    pub fn new() -> Self {
        Self {
            settings: SqpSettings {
                tol_stationarity: 1e-6,
                tol_feasibility: 1e-6,
                tol_complementarity: 1e-6,
                max_iterations: 100,
                time_limit: f64::INFINITY,
                hessian: HessianMode::Auto,
                min_curvature: 1e-8,
                globalization: Globalization::Filter,
                armijo: 1e-4,
                backtrack: 0.5,
                min_step: 1e-10,
                penalty_margin: 0.1,
                initial_penalty: 1.0,
                max_penalty: 1e10,
                second_order_correction: true,
                feasibility_projection: true,
                equality_augmentation: true,
                eqp_step: false,
                qp: QpSettings::default(),
                verbose: false,
            },
        }
    }

    /// Sets the three KKT tolerances (stationarity, feasibility, complementarity) at once.
    pub fn tolerance(mut self, tol: f64) -> Self {
        self.settings.tol_stationarity = tol;
        self.settings.tol_feasibility = tol;
        self.settings.tol_complementarity = tol;
        self
    }

    /// Tolerance on the scaled stationarity.
    pub fn tol_stationarity(mut self, tol: f64) -> Self {
        self.settings.tol_stationarity = tol;
        self
    }

    /// Tolerance on the largest constraint violation.
    pub fn tol_feasibility(mut self, tol: f64) -> Self {
        self.settings.tol_feasibility = tol;
        self
    }

    /// Tolerance on the scaled complementarity.
    pub fn tol_complementarity(mut self, tol: f64) -> Self {
        self.settings.tol_complementarity = tol;
        self
    }

    /// The largest number of SQP iterations (at least 1).
    pub fn max_iterations(mut self, iterations: usize) -> Self {
        self.settings.max_iterations = iterations;
        self
    }

    /// Wall-clock limit in seconds (positive; ∞ for none).
    pub fn time_limit(mut self, seconds: f64) -> Self {
        self.settings.time_limit = seconds;
        self
    }

    /// The Hessian mode.
    pub fn hessian(mut self, mode: HessianMode) -> Self {
        self.settings.hessian = mode;
        self
    }

    /// The least eigenvalue of a convexified exact Hessian block (positive).
    pub fn min_curvature(mut self, curvature: f64) -> Self {
        self.settings.min_curvature = curvature;
        self
    }

    /// The globalization.
    pub fn globalization(mut self, globalization: Globalization) -> Self {
        self.settings.globalization = globalization;
        self
    }

    /// The Armijo constant η, in (0, ½).
    pub fn armijo(mut self, eta: f64) -> Self {
        self.settings.armijo = eta;
        self
    }

    /// The backtracking factor, in (0, 1).
    pub fn backtrack(mut self, factor: f64) -> Self {
        self.settings.backtrack = factor;
        self
    }

    /// The shortest step length, in (0, 1).
    pub fn min_step(mut self, alpha: f64) -> Self {
        self.settings.min_step = alpha;
        self
    }

    /// The margin ρ of the penalty update μ ≥ (1 + ρ)‖λ̂‖∞, in (0, 1) (see [`crate::optim::SqpSolver`]).
    pub fn penalty_margin(mut self, rho: f64) -> Self {
        self.settings.penalty_margin = rho;
        self
    }

    /// The initial ℓ1 penalty μ₀ (positive) and the largest μ (at least μ₀).
    pub fn penalty(mut self, initial: f64, max: f64) -> Self {
        self.settings.initial_penalty = initial;
        self.settings.max_penalty = max;
        self
    }

    /// Whether a rejected full step is retried with a second-order correction.
    pub fn second_order_correction(mut self, on: bool) -> Self {
        self.settings.second_order_correction = on;
        self
    }

    /// Whether an iterate xₖ that meets the stationarity and complementarity tolerances but not the
    /// feasibility one is first projected onto its linearized constraints (on by default): the
    /// QP min ½qᵀBq s.t. c_L ≤ c(xₖ) + Jq ≤ c_U, x_L ≤ xₖ + q ≤ x_U — the step of the QP
    /// subproblem without its gradient, in the metric of the last quadratic model B — and the
    /// solve ends at xₖ + q if it meets every tolerance there with the multipliers kept (a Newton
    /// step on the constraints alone, whose violation is O(‖q‖²)); else it goes on from xₖ. The
    /// iteration then ends where it met the tolerances: without it, a linearly convergent SQP whose
    /// steps still move along a direction of small curvature keeps a second-order violation
    /// ½pᵀ∇²c p of each full step above the feasibility tolerance until the steps themselves are
    /// small, long after stationarity was met (on the optimal-control verifier's warm-started
    /// sweeps, tens to hundreds of iterations). See the module documentation of [`crate::optim::sqp`].
    pub fn feasibility_projection(mut self, on: bool) -> Self {
        self.settings.feasibility_projection = on;
        self
    }

    /// Whether the exact Hessian mode may make an indefinite Hessian H positive definite by
    /// H + ρJ_EᵀJ_E (J_E the equality rows; exact where H is positive definite on their null space,
    /// see the SQP's Hessian model) before it falls back to eigenvalue modification. On (the
    /// default): the QP's quadratic term has J_EᵀJ_E's pattern too, and each iteration tests up to
    /// six candidates by a sparse factorization. Off: the term stays block-diagonal (smaller QPs)
    /// and no candidate is tested — for problems where H is known not to be positive definite on
    /// that null space, such as the speed problem of [`crate::ocp`].
    pub fn equality_augmentation(mut self, on: bool) -> Self {
        self.settings.equality_augmentation = on;
        self
    }

    /// Whether the exact Hessian mode replaces the QP's step, where it can, by Newton's step on the
    /// QP's active set with the problem's own Hessian ([`crate::optim::eqp`]): one extra sparse
    /// factorization per iteration, for the local rate of the unmodified reduced Hessian. Off by
    /// default.
    pub fn eqp_step(mut self, on: bool) -> Self {
        self.settings.eqp_step = on;
        self
    }

    /// The settings of the QP subproblems (tolerance positive, at least one Clarabel iteration).
    pub fn qp(mut self, qp: QpSettings) -> Self {
        self.settings.qp = qp;
        self
    }

    /// Whether each iteration is printed to stderr.
    pub fn verbose(mut self, verbose: bool) -> Self {
        self.settings.verbose = verbose;
        self
    }

    /// The settings, or [`Error::OutOfRange`] / [`Error::NotFinite`] naming the first bad value.
    pub fn build(self) -> Result<SqpSettings> {
        let s = self.settings;
        let check = |what: &str, value: f64, ok: bool, requirement: &str| -> Result<()> {
            if value.is_nan() {
                Err(Error::NotFinite { what: format!("SQP setting {what}"), value })
            } else if ok {
                Ok(())
            } else {
                Err(Error::OutOfRange { what: format!("SQP setting {what}"), requirement: requirement.to_owned(), value })
            }
        };
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let open_unit = |v: f64| v > 0.0 && v < 1.0;
        check("tol_stationarity", s.tol_stationarity, positive(s.tol_stationarity), "positive and finite")?;
        check("tol_feasibility", s.tol_feasibility, positive(s.tol_feasibility), "positive and finite")?;
        check("tol_complementarity", s.tol_complementarity, positive(s.tol_complementarity), "positive and finite")?;
        check("max_iterations", s.max_iterations as f64, s.max_iterations >= 1, "at least 1")?;
        check("time_limit", s.time_limit, s.time_limit > 0.0, "positive")?;
        check("min_curvature", s.min_curvature, positive(s.min_curvature), "positive and finite")?;
        check("armijo", s.armijo, s.armijo > 0.0 && s.armijo < 0.5, "in (0, 0.5)")?;
        check("backtrack", s.backtrack, open_unit(s.backtrack), "in (0, 1)")?;
        check("min_step", s.min_step, open_unit(s.min_step), "in (0, 1)")?;
        check("penalty_margin", s.penalty_margin, open_unit(s.penalty_margin), "in (0, 1)")?;
        check("initial_penalty", s.initial_penalty, positive(s.initial_penalty), "positive and finite")?;
        check(
            "max_penalty",
            s.max_penalty,
            s.max_penalty.is_finite() && s.max_penalty >= s.initial_penalty,
            "finite and at least the initial penalty",
        )?;
        check("qp tolerance", s.qp.tolerance, positive(s.qp.tolerance), "positive and finite")?;
        check("qp max_iterations", f64::from(s.qp.max_iterations), s.qp.max_iterations >= 1, "at least 1")?;
        Ok(s)
    }
}
