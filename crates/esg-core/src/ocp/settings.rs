//! The numerical choices of the optimal-control verifier, made through a validated builder.
//!
//! ```
//! use esg_core::ocp::OcpSettings;
//!
//! let settings = OcpSettings::builder().intervals(30).regularization(0.1).time_weight(1e-3).max_time(2.0).build()?;
//! assert_eq!(settings.intervals(), 30);
//! assert!(OcpSettings::builder().intervals(0).build().is_err());
//! assert_eq!(OcpSettings::builder().max_iterations(2000).build()?.max_iterations(), 2000);
//! assert_eq!(OcpSettings::default().max_iterations(), OcpSettings::DEFAULT_MAX_ITERATIONS);
//! assert!(OcpSettings::builder().max_iterations(0).build().is_err());
//! # Ok::<(), esg_core::Error>(())
//! ```

use super::check_points::CheckPointGeneration;
use crate::error::{Error, Result};
use crate::optim::{ActiveSetMethod, HessianMode, InteriorPointSettings, QpSettings, SqpSettings};

/// The quadratic model of the Lagrangian handed to the SQP's QP subproblems.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum OcpHessian {
    /// The exact Hessian of the Lagrangian, ∇²f − Σ λ_k ∇²F_k + Σ μ_s ∇²s (continuity and sub-step
    /// deflection constraints), per node block, of the map of [`OcpSettings::hessian_substeps`] RK4
    /// steps: with one step (the default) and no sub-step weights by the step's second-order
    /// adjoint ([`crate::ocp::ElasticDynamics::weighted_rk4_hessian`]: four structured Hessians of
    /// the right-hand side), else by second-order forward mode (hyper-dual numbers, Fike & Alonso,
    /// AIAA 2011-886), m(m+1)/2 passes of the whole map per interval for the m = 4n + 1 block
    /// variables; exact to rounding either way. The solver convexifies it where needed
    /// ([`HessianMode::Exact`]). Newton-type local convergence with
    /// [`OcpSettingsBuilder::eqp_step`].
    Exact,
    /// The exact Hessian of the explicit-Euler model x + (t_f/N) f(x, w) of each interval instead
    /// of the RK4 map ([`crate::ocp::ElasticDynamics::weighted_euler_hessian`]): the same
    /// structure and sign pattern of the curvature, O(t_f/N) wrong in its values, several times
    /// cheaper. The default: on the paper's 3R it takes the same number of SQP iterations as
    /// [`OcpHessian::Exact`] (25/31/14/40 against 27/28/16/43 in `tests/ocp_planar3r.rs`) at
    /// about half the time per iteration.
    #[default]
    EulerModel,
    /// Gauss–Newton-type: the Hessian of the objective alone (the control-effort term
    /// ½ T wᵀRw / N is the only curved one) plus a small proximal diagonal δ on every variable, which
    /// keeps the QP bounded where the objective is linear. Cheap (no second derivatives of the
    /// dynamics), but only linearly convergent, because the curvature of the constraints is what
    /// makes the speed a nonlinear function of the controls.
    GaussNewton,
}

/// The method that solves the shooting NLP.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum NlpMethod {
    /// Sequential quadratic programming with Clarabel QPs ([`crate::optim::SqpSolver`]), its
    /// quadratic model made positive definite block by block. The default.
    #[default]
    Sqp,
    /// The primal-dual interior-point method ([`crate::optim::InteriorPointSolver`]): the
    /// Hessian of [`OcpSettings::hessian`] used as it is, modified only by IPOPT's inertia
    /// correction, the deflection bounds as barrier terms.
    InteriorPoint,
}

/// Settings of [`crate::ocp::verify_direction`]; build them with [`OcpSettings::builder`].
#[derive(Clone, Debug, PartialEq)]
pub struct OcpSettings {
    pub(crate) intervals: usize,
    pub(crate) substeps: usize,
    pub(crate) regularization: f64,
    pub(crate) time_weight: f64,
    pub(crate) max_time: f64,
    pub(crate) min_time: f64,
    pub(crate) hessian: OcpHessian,
    pub(crate) min_speed: f64,
    pub(crate) discretization_tolerance: f64,
    pub(crate) max_refinements: usize,
    pub(crate) hessian_substeps: Option<usize>,
    pub(crate) proximal: f64,
    pub(crate) substep_deflection: bool,
    pub(crate) adaptive_check_points: bool,
    pub(crate) check_point_generation: CheckPointGeneration,
    pub(crate) equality_augmentation: bool,
    pub(crate) eqp_step: bool,
    pub(crate) max_iterations: Option<usize>,
    pub(crate) cold_starts: bool,
    pub(crate) nlp_method: NlpMethod,
    pub(crate) sqp: SqpSettings,
}

impl Default for OcpSettings {
    fn default() -> Self {
        OcpSettingsBuilder::new().settings
    }
}

impl OcpSettings {
    /// The default SQP iteration limit of each SQP solve ([`OcpSettingsBuilder::max_iterations`]).
    /// Solves that converge stop long before it (the paper's 3R: 14–150 per SQP solve; the 600
    /// directions of Fig. 5 at most 500 in all SQP solves of a direction); 1000 rather than 300
    /// because slow 7-DOF solves do converge past 300: on arm7's 100-direction strong sphere
    /// (README) three directions stopped at 300 and converge at 1000, after 704–935 iterations in all.
    pub const DEFAULT_MAX_ITERATIONS: usize = 1000;
    /// A builder with the defaults.
    pub fn builder() -> OcpSettingsBuilder {
        OcpSettingsBuilder::new()
    }
    /// Shooting intervals N (the motor velocity is constant on each).
    pub fn intervals(&self) -> usize {
        self.intervals
    }
    /// RK4 sub-steps per interval.
    pub fn substeps(&self) -> usize {
        self.substeps
    }
    /// The control weight r of R = r I in ∫ ½ wᵀRw dt.
    pub fn regularization(&self) -> f64 {
        self.regularization
    }
    /// The weight ε of t_f in the objective.
    pub fn time_weight(&self) -> f64 {
        self.time_weight
    }
    /// The upper bound T_max on t_f (s).
    pub fn max_time(&self) -> f64 {
        self.max_time
    }
    /// The lower bound on t_f (s) (positive: the time scaling needs t_f > 0).
    pub fn min_time(&self) -> f64 {
        self.min_time
    }
    /// The lower bound on the terminal speed uᵀ J_v q̇(t_f) (m/s) (0: the problem's
    /// uᵀ J_v q̇(t_f) ≥ 0). A positive bound turns the verifier into a feasibility question — can
    /// the robot reach this speed along u? — that ends infeasible when it cannot.
    pub fn min_speed(&self) -> f64 {
        self.min_speed
    }
    /// The largest accepted difference of the terminal states simulated with S and 2S sub-steps
    /// (see [`crate::ocp::solve::solve`]).
    pub fn discretization_tolerance(&self) -> f64 {
        self.discretization_tolerance
    }
    /// How often the sub-steps may be raised to meet the discretization tolerance
    /// ([`crate::ocp::solve`]).
    pub fn max_refinements(&self) -> usize {
        self.max_refinements
    }
    /// The most sub-steps per interval a refinement raises them to: S · 2^r with S =
    /// [`OcpSettings::substeps`] and r = [`OcpSettings::max_refinements`], the grid of r doublings.
    pub fn finest_substeps(&self) -> usize {
        self.substeps << self.max_refinements
    }
    /// The Hessian model.
    pub fn hessian(&self) -> OcpHessian {
        self.hessian
    }
    /// RK4 steps per interval of the map whose exact Hessian [`OcpHessian::Exact`] evaluates
    /// (`None`: the transcription's own, [`OcpSettings::substeps`]). Fewer steps make the
    /// Hessian a model of the same interval map to O(h⁴) at a fraction of the cost (the passes are
    /// m(m + 1)/2 per step), without the curvature of the interior deflection constraints.
    pub fn hessian_substeps(&self) -> usize {
        self.hessian_substeps.unwrap_or(self.substeps).min(self.substeps)
    }
    /// The proximal diagonal δ of [`OcpHessian::GaussNewton`].
    pub fn proximal(&self) -> f64 {
        self.proximal
    }
    /// Whether |θ − q| ≤ φmax is also imposed at the interior RK4 sub-steps of every interval.
    pub fn substep_deflection(&self) -> bool {
        self.substep_deflection
    }
    /// Whether the interior check points are imposed only on the intervals that need them
    /// (constraint generation, see [`crate::ocp::solve::solve`]) rather than on every interval
    /// from the start (only with [`OcpSettings::substep_deflection`]).
    pub fn adaptive_check_points(&self) -> bool {
        self.adaptive_check_points
    }
    /// What the check-point generation imposes ([`OcpSettingsBuilder::check_point_generation`]).
    pub fn check_point_generation(&self) -> CheckPointGeneration {
        self.check_point_generation
    }
    /// Whether the SQP may convexify with ρJ_EᵀJ_E ([`OcpSettingsBuilder::equality_augmentation`]).
    pub fn equality_augmentation(&self) -> bool {
        self.equality_augmentation
    }
    /// Whether the SQP takes Newton's step on the QP's active set ([`OcpSettingsBuilder::eqp_step`]).
    pub fn eqp_step(&self) -> bool {
        self.eqp_step
    }
    /// The SQP iteration limit of each solve ([`OcpSettingsBuilder::max_iterations`]).
    pub fn max_iterations(&self) -> usize {
        self.sqp.max_iterations()
    }
    /// Whether a sweep over directions also solves every direction from the pumping guess
    /// ([`OcpSettingsBuilder::cold_starts`]).
    pub fn cold_starts(&self) -> bool {
        self.cold_starts
    }
    /// The SQP settings.
    pub fn sqp(&self) -> &SqpSettings {
        &self.sqp
    }
    /// The method that solves the shooting NLP.
    pub fn nlp_method(&self) -> NlpMethod {
        self.nlp_method
    }
    /// The interior-point settings of [`NlpMethod::InteriorPoint`]: the SQP settings' tolerances,
    /// iteration and time limits.
    pub fn interior_point(&self) -> InteriorPointSettings {
        let s = &self.sqp;
        InteriorPointSettings::builder()
            .tol_stationarity(s.tol_stationarity())
            .tol_feasibility(s.tol_feasibility())
            .tol_complementarity(s.tol_complementarity())
            .max_iterations(s.max_iterations())
            .time_limit(s.time_limit())
            .verbose(s.verbose())
            .build()
            .unwrap_or_default()
    }
}

/// The builder of [`OcpSettings`]; [`OcpSettingsBuilder::build`] checks every value.
#[derive(Clone, Debug)]
pub struct OcpSettingsBuilder {
    settings: OcpSettings,
}

impl Default for OcpSettingsBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl OcpSettingsBuilder {
    /// The defaults: N = 40 intervals of 6 RK4 sub-steps, the Hessian's map one RK4 step per
    /// interval, R = 0.1 I and ε = 10⁻³ (paper 000,
    /// Sec. IV), T_max = 3 s, t_f ≥ 10 ms, the Euler-model Hessian, proximal δ = 10⁻⁴ (Gauss–Newton
    /// only), deflection imposed at the sub-steps too (on the intervals that need it: generated, see [`OcpSettings::adaptive_check_points`]), terminal-state discretization tolerance 2·10⁻⁴ with up to two refinements of the sub-steps (to at most 24), SQP tolerances 10⁻⁶ (feasibility, complementarity) and 10⁻⁴ (stationarity) — both, and the discretization tolerance, in the units of the scaled NLP (module `ocp::scaling`) — with at most [`OcpSettings::DEFAULT_MAX_ITERATIONS`] iterations per SQP solve, QPs without iterative refinement ([`QpSettings::iterative_refinement`]) and tried first from the previous QP's active set by the dual active-set method, up to six factorizations ([`QpSettings::active_set_tries`], [`QpSettings::active_set_method`]).
    pub fn new() -> Self {
        // Stationarity 10⁻⁴ (feasibility and complementarity 10⁻⁶): the SQP converges linearly near the
        // optimum (see the module docs), and on the 3R at [110, −70, −70]° the speed moved by 1.7·10⁻⁷
        // (0°) and 3.2·10⁻⁷ (90°) relative between 10⁻⁴ and 10⁻⁶, for 10–25 % fewer iterations.
        // The QPs without Clarabel's iterative refinement: on the 3R at [110, −70, −70]°, 4 cold
        // directions × 2 senses, the same SQP iterations (661) and speeds to 10⁻¹⁰ in 24 % less time
        // (20.2 → 15.4 s, one run each; see QpSettings::iterative_refinement).
        // Each QP first tried on the previous one's active set, up to six factorizations: on the
        // same sweep the same SQP iterations and speeds, by the repair method 321 of the 450 QPs
        // answered without Clarabel, 7877 → 3087 factorizations, the kept solves' seconds 0.54×
        // (median of three pairs; docs/verify-performance.md, "QPs on the predicted active set"); by the dual method,
        // the default, 448 QPs and 501 factorizations (docs/verify-performance.md, "A dual active-set method").
        let qp = QpSettings { iterative_refinement: false, active_set_tries: 6, ..QpSettings::default() };
        let sqp = SqpSettings::builder()
            .hessian(HessianMode::Exact)
            .tolerance(1e-6)
            .tol_stationarity(1e-4)
            .max_iterations(OcpSettings::DEFAULT_MAX_ITERATIONS)
            .equality_augmentation(false)
            .qp(qp)
            .build();
        Self {
            settings: OcpSettings {
                intervals: 40,
                substeps: 6,
                regularization: 0.1,
                time_weight: 1e-3,
                max_time: 3.0,
                min_time: 0.01,
                hessian: OcpHessian::EulerModel,
                min_speed: 0.0,
                discretization_tolerance: 2e-4,
                max_refinements: 2,
                hessian_substeps: Some(1),
                proximal: 1e-4,
                substep_deflection: true,
                adaptive_check_points: true,
                check_point_generation: CheckPointGeneration::Intervals,
                equality_augmentation: false,
                eqp_step: false,
                max_iterations: None,
                cold_starts: false,
                nlp_method: NlpMethod::Sqp,
                sqp: sqp.unwrap_or_default(),
            },
        }
    }
    /// Shooting intervals N (at least 2).
    pub fn intervals(mut self, n: usize) -> Self {
        self.settings.intervals = n;
        self
    }
    /// RK4 sub-steps per interval (at least 1).
    pub fn substeps(mut self, s: usize) -> Self {
        self.settings.substeps = s;
        if let Some(h) = self.settings.hessian_substeps.as_mut() {
            *h = (*h).min(s);
        }
        self
    }
    /// The control weight r ≥ 0 of R = r I.
    pub fn regularization(mut self, r: f64) -> Self {
        self.settings.regularization = r;
        self
    }
    /// The time weight ε ≥ 0.
    pub fn time_weight(mut self, epsilon: f64) -> Self {
        self.settings.time_weight = epsilon;
        self
    }
    /// The bound T_max on t_f (positive, finite, above the lower bound).
    pub fn max_time(mut self, t: f64) -> Self {
        self.settings.max_time = t;
        self
    }
    /// The lower bound on t_f (positive, below T_max).
    pub fn min_time(mut self, t: f64) -> Self {
        self.settings.min_time = t;
        self
    }
    /// The lower bound on the terminal speed (non-negative, finite; see [`OcpSettings::min_speed`]).
    pub fn min_speed(mut self, speed: f64) -> Self {
        self.settings.min_speed = speed;
        self
    }
    /// The discretization tolerance (positive, finite).
    pub fn discretization_tolerance(mut self, tol: f64) -> Self {
        self.settings.discretization_tolerance = tol;
        self
    }
    /// The largest number of sub-step refinements (0: none; at most 4).
    pub fn max_refinements(mut self, refinements: usize) -> Self {
        self.settings.max_refinements = refinements;
        self
    }
    /// The Hessian model.
    pub fn hessian(mut self, hessian: OcpHessian) -> Self {
        self.settings.hessian = hessian;
        self
    }
    /// RK4 steps per interval of the Hessian's map (at least 1; at most the sub-steps, see
    /// [`OcpSettings::hessian_substeps`]).
    pub fn hessian_substeps(mut self, steps: usize) -> Self {
        self.settings.hessian_substeps = Some(steps);
        self
    }
    /// The proximal diagonal δ ≥ 0 of [`OcpHessian::GaussNewton`].
    pub fn proximal(mut self, delta: f64) -> Self {
        self.settings.proximal = delta;
        self
    }
    /// Whether the deflection bound is imposed at the interior sub-steps too.
    pub fn substep_deflection(mut self, on: bool) -> Self {
        self.settings.substep_deflection = on;
        self
    }
    /// Whether the interior check points are generated where needed (see
    /// [`OcpSettings::adaptive_check_points`]).
    pub fn adaptive_check_points(mut self, on: bool) -> Self {
        self.settings.adaptive_check_points = on;
        self
    }
    /// What the check-point generation imposes where a solve violated the deflection bound
    /// between the nodes ([`crate::ocp::CheckPoints::impose_violated`]): whole intervals (the default) or
    /// single points with a margin. Measured (docs/verify-performance.md, "Check points"): on arm7 points cut the cost of
    /// an SQP iteration, on the paper's 3R a strong sweep with points ends in longer optima (t_f
    /// up to 1.7 s instead of 0.8 s, up to 0.2 % faster) on some directions after more SQP iterations.
    pub fn check_point_generation(mut self, generation: CheckPointGeneration) -> Self {
        self.settings.check_point_generation = generation;
        self
    }
    /// Whether the SQP may try H + ρJ_EᵀJ_E before eigenvalue modification
    /// ([`crate::optim::SqpSettingsBuilder::equality_augmentation`]; default off, and it replaces the
    /// SQP settings' own choice). Off because it never applies to these problems: the Hessian of the
    /// Lagrangian is indefinite on the null space of the equalities (design notes §4,
    /// `tests/ocp_second_order.rs`), and with it on, the paper's 3R and the braking problems of
    /// `examples/braking_ocp_table.rs` took exactly the same iterates, and six 3R solves took 13 %
    /// longer (19.0 s against 16.6 s, one run each: the larger QP pattern and six factorizations per
    /// iteration).
    pub fn equality_augmentation(mut self, on: bool) -> Self {
        self.settings.equality_augmentation = on;
        self
    }
    /// Whether the SQP replaces the QP's step, where it can, by Newton's step on the QP's active set
    /// with the exact Hessian of the shooting NLP, the states condensed out, or by a step along
    /// negative curvature to the next constraint ([`crate::optim::eqp`]; default off). Needs
    /// [`OcpHessian::Exact`] ([`OcpSettingsBuilder::build`] refuses it otherwise: Newton's step on
    /// the Euler model's curvature is not Newton's — on the paper's 3R at [110, −70, −70]°, 270°,
    /// weak sense, the solve then ended at the iteration limit). What it buys is measured in
    /// docs/verify-performance.md ("Newton steps on the active set"): fewer SQP iterations, not less time.
    pub fn eqp_step(mut self, on: bool) -> Self {
        self.settings.eqp_step = on;
        self
    }
    /// The SQP iteration limit of each SQP solve (a direction's solve runs several: check-point
    /// rounds, refinements, the final polish); at least 1, default
    /// [`OcpSettings::DEFAULT_MAX_ITERATIONS`]. A solve that reaches it is
    /// reported with the status `iteration_limit`, without a speed. The Panda's weak-sense solve of
    /// the README needs 1231 iterations in all (the longest single SQP solve 617).
    pub fn max_iterations(mut self, iterations: usize) -> Self {
        self.settings.max_iterations = Some(iterations);
        self
    }
    /// Whether [`crate::ocp::verify_directions`] and [`crate::ocp::sweep_directions`] solve every
    /// direction a third time, from the pumping guess alone, beside the two chains of warm starts,
    /// and keep the best of the three (default false; about 1.5× the cost). Warm starts help where
    /// neighbouring directions are close; on a sparse sphere they can be worse than no start: on the
    /// 7-DOF arm of the README, weak sense, six directions, the chains kept 4.78 m/s at one
    /// direction where a cold solve alone reaches 5.02 m/s.
    pub fn cold_starts(mut self, cold: bool) -> Self {
        self.settings.cold_starts = cold;
        self
    }
    /// Factorizations at most per QP on the previous QP's active set before Clarabel is called
    /// ([`QpSettings::active_set_tries`]; default 6, 0 for Clarabel alone). An answer found so is
    /// kept only where it meets the QP's optimality conditions at Clarabel's tolerance, so the SQP
    /// iterates are those of Clarabel's answers to that tolerance; on the paper's 3R sweep it cuts the
    /// factorizations sixfold (docs/verify-performance.md, "A dual active-set method for the QPs"). Set it after
    /// [`OcpSettingsBuilder::sqp`], which replaces it.
    pub fn qp_active_set_tries(mut self, tries: u32) -> Self {
        self.settings.sqp.qp.active_set_tries = tries;
        self
    }
    /// How the QPs are tried on the previous QP's active set ([`QpSettings::active_set_method`];
    /// default [`ActiveSetMethod::Dual`]). Set it after [`OcpSettingsBuilder::sqp`], which replaces it.
    pub fn qp_active_set_method(mut self, method: ActiveSetMethod) -> Self {
        self.settings.sqp.qp.active_set_method = method;
        self
    }
    /// The method that solves the shooting NLP (default [`NlpMethod::Sqp`]).
    pub fn nlp_method(mut self, method: NlpMethod) -> Self {
        self.settings.nlp_method = method;
        self
    }
    /// The SQP settings (their Hessian mode is replaced by [`HessianMode::Exact`]: the problem
    /// always supplies its Hessian, see [`OcpHessian`]; their equality augmentation by
    /// [`OcpSettingsBuilder::equality_augmentation`], their EQP step by
    /// [`OcpSettingsBuilder::eqp_step`], their iteration limit by
    /// [`OcpSettingsBuilder::max_iterations`] if it is given).
    pub fn sqp(mut self, sqp: SqpSettings) -> Self {
        self.settings.sqp = sqp;
        self
    }

    /// The settings, or [`Error::OutOfRange`] / [`Error::NotFinite`] naming the first bad value.
    pub fn build(self) -> Result<OcpSettings> {
        let mut s = self.settings;
        let check = |what: &str, value: f64, ok: bool, requirement: &str| -> Result<()> {
            if value.is_nan() {
                Err(Error::NotFinite { what: format!("optimal-control setting {what}"), value })
            } else if ok {
                Ok(())
            } else {
                Err(Error::OutOfRange { what: format!("optimal-control setting {what}"), requirement: requirement.to_owned(), value })
            }
        };
        let non_negative = |v: f64| v.is_finite() && v >= 0.0;
        check("intervals", s.intervals as f64, (2..=10_000).contains(&s.intervals), "in 2..=10000")?;
        check("substeps", s.substeps as f64, (1..=1000).contains(&s.substeps), "in 1..=1000")?;
        check("regularization", s.regularization, non_negative(s.regularization), "non-negative and finite")?;
        check("time_weight", s.time_weight, non_negative(s.time_weight), "non-negative and finite")?;
        check("min_time", s.min_time, s.min_time.is_finite() && s.min_time > 0.0, "positive and finite")?;
        check("max_time", s.max_time, s.max_time.is_finite() && s.max_time > s.min_time, "finite and above the lower bound on t_f")?;
        if let Some(steps) = s.hessian_substeps {
            check("hessian_substeps", steps as f64, steps >= 1 && steps <= s.substeps, "between 1 and the sub-steps")?;
        }
        check("min_speed", s.min_speed, non_negative(s.min_speed), "non-negative and finite")?;
        check(
            "discretization_tolerance",
            s.discretization_tolerance,
            s.discretization_tolerance.is_finite() && s.discretization_tolerance > 0.0,
            "positive and finite",
        )?;
        check("max_refinements", s.max_refinements as f64, s.max_refinements <= 4, "at most 4")?;
        check("proximal", s.proximal, non_negative(s.proximal), "non-negative and finite")?;
        if let CheckPointGeneration::Points { margin } = s.check_point_generation {
            check("check_point_generation margin", margin, non_negative(margin), "non-negative and finite")?;
        }
        if s.eqp_step && s.hessian != OcpHessian::Exact {
            return Err(Error::OutOfRange {
                what: "optimal-control setting eqp_step".to_owned(),
                requirement: "with the Hessian OcpHessian::Exact".to_owned(),
                value: 1.0,
            });
        }
        if let Some(iterations) = s.max_iterations {
            check("max_iterations", iterations as f64, iterations >= 1, "at least 1")?;
            s.sqp.max_iterations = iterations;
        }
        s.sqp = rebuild_exact(&s.sqp, s.equality_augmentation);
        s.sqp.eqp_step = s.eqp_step;
        Ok(s)
    }
}

/// The same SQP settings with [`HessianMode::Exact`] and the equality augmentation `augmentation`.
fn rebuild_exact(sqp: &SqpSettings, augmentation: bool) -> SqpSettings {
    let mut sqp = sqp.clone();
    sqp.hessian = HessianMode::Exact;
    sqp.equality_augmentation = augmentation;
    sqp
}
