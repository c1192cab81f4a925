//! Optimal-control verification of the speed hypotheses (paper 000, Sec. IV; DESIGN.md §3): the
//! largest TCP speed an elastic-joint robot reaches along a task direction u, found by solving
//!
//! ```text
//!   minimize    −uᵀ J_v(q_d) q̇(t_f) + ε t_f + ∫₀^t_f ½ wᵀ R w dt
//!   subject to  θ̇ = w,   M(q) q̈ + C(q, q̇) q̇ = K(θ − q) + D(w − q̇)         (no gravity)
//!               θ(0) = q(0) = q_d,  q̇(0) = 0,  q(t_f) = q_d
//!               (I − u uᵀ) J_v(q_d) q̇(t_f) = 0,  uᵀ J_v(q_d) q̇(t_f) ≥ 0
//!               J_ω(q_d) q̇(t_f) = 0                                          (strong sense only)
//!               |θ − q| ≤ φmax,  |w| ≤ θ̇max,  0 < t_f ≤ T_max
//! ```
//!
//! by direct multiple shooting (Bock & Plitt, *A multiple shooting algorithm for direct solution of
//! optimal control problems*, IFAC 1984): the motor velocity w is piecewise constant on N intervals
//! of the scaled time τ = t / t_f ∈ [0, 1], each interval is integrated by RK4 with a fixed number of
//! sub-steps ([`integrator`]), and the node states, controls and t_f are the variables of a nonlinear
//! program ([`shooting`]) that the SQP method of [`crate::optim`] solves.
//!
//! The entry point is [`verify_direction`] ([`solve`]); it returns an [`OcpSolution`] whose speed is
//! reachable only through [`OcpSolution::speed`], which fails unless the SQP converged.
//!
//! # Choices
//!
//! - **Derivatives.** Exact first derivatives of the RK4 interval map by the chain rule through its
//!   stages, the stage Jacobians from dual numbers and Cholesky solves
//!   ([`ElasticDynamics::sensitivities`], checked against forward mode through the whole interval
//!   and against central differences in `tests/ocp_integrator.rs`).
//! - **Hessian.** Tried and dropped: with the eigenvalue modification of
//!   [`crate::optim::HessianMode::Exact`] the SQP converges linearly near the optimum (the exact
//!   reduced Hessian on the null space of the equalities alone is indefinite on nearly every
//!   iteration of the 3R), so the augmentation ρJᵀJ was extended to the predicted-active
//!   inequalities and bounds: positive definite only from ρ ≈ 10⁸ max|H|/max|J|², where the QP is so
//!   ill-conditioned that the SQP stalled at a stationarity of 3·10⁻³; taking the weakly active ones
//!   in too stalled it at 10. Damped BFGS does not converge on shooting problems (see
//!   `tests/optim_shooting.rs`); the default [`OcpHessian::EulerModel`] gives the SQP the exact
//!   Hessian of the Lagrangian of an explicit-Euler model of each interval (same iterations as the
//!   exact RK4 Hessian on the 3R at a fraction of the cost); [`OcpHessian::Exact`] is the exact
//!   one; either is made positive definite on the null space of the equality constraints by the
//!   SQP ([`crate::optim::HessianMode::Exact`]). Gauss–Newton-type ([`OcpHessian::GaussNewton`])
//!   did not converge within 150 iterations on the 3R.
//! - **Deflection between nodes.** |θ − q| ≤ φmax is imposed at the nodes and at 2S − 1 interior
//!   check points per interval (step ends and Hermite-interpolated step midpoints), so that a fine
//!   re-simulation exceeds φmax by less than 0.5 % (`tests/ocp_planar3r.rs`; with step ends only
//!   at S = 4 it exceeded it by 0.72 %). The interior points are generated: imposed only on the
//!   intervals where a converged solve violated them ([`solve::solve`]); the speeds are those of
//!   imposing them everywhere (3R, [110, −70, −70]°, 0° and 90°: equal to 9 digits).
//! - **Integration accuracy.** After a converged solve the controls are re-simulated with twice
//!   the sub-steps; if the terminal state moves by more than 2·10⁻⁴ the problem is solved again,
//!   warm-started, with the sub-steps RK4's fourth-order rate predicts for half that
//!   ([`solve::solve`]). On the paper's configurations long trajectories (t_f ≈ 1–1.4 s at
//!   [70, 30, 30]°) needed 8 to 24 steps per interval; at 6 a fine re-simulation missed
//!   ω_z(t_f) = 0 by 2.4·10⁻³.
//! - **Non-convexity.** The motor can pump the springs once or several times; different starts
//!   reach different local optima (on the 3R at [110, −70, −70]°, 0°, weak: 5.0473 m/s from the
//!   pumping guess, 5.0426 m/s in the warm-started 100-direction sweep).
//!   [`sweep_directions`] runs warm-started passes in both orders and keeps the better.
//!
//! # Cost (release build, 2-core machine, the 3R with the default settings)
//!
//! The paper-000 Fig. 5 run (`benches/python/fig5.py`, 1200 solves, all converged, machine shared
//! with other jobs): median 1.8–3.0 s and 21–35 SQP iterations per kept solve at [140, −100, −100]°
//! and [110, −70, −70]°, 7.3–8.0 s and 58–76 iterations at [70, 30, 30]° (long trajectories whose
//! sub-steps are refined). Per iteration about 30 % is the evaluations and 70 % the QP subproblems
//! (Clarabel, about 20 interior-point iterations per QP). A warm start from the neighbouring
//! direction needs a fraction of a cold solve's iterations. Since that run about 1.6× less per
//! solve (README, "Cost"): the Euler-model Hessian and the stage Jacobians exploit the structure
//! of q̈ = M(q)⁻¹(τ − C(q, q̇)q̇) ([`integrator`]), the QP's quadratic term stays block-diagonal
//! ([`OcpSettingsBuilder::equality_augmentation`]), and only the last discretization is polished
//! ([`solve::solve`]); the QPs are now about half. The goal of 90 ms per solve is far: near the
//! optimum the SQP converges linearly (see the Hessian above).
//!
//! Layout: [`problem`] (the data, validated), [`settings`] (the numerical choices), [`integrator`]
//! (RK4 and its exact sensitivities by dual numbers), [`check_points`] (where the deflection bound is
//! imposed between the nodes), [`shooting_grid`] (the multiple-shooting
//! layout both problems share), [`shooting`] (the [`crate::optim::Nlp`]),
//! [`initial_guess`], [`solution`], [`solve`] (one direction), [`verification`] (many directions,
//! both sweeps, the MAPE of the hypotheses), [`journal`] (a sweep that resumes where it stopped).
//!
//! The same machinery also solves the minimum-time braking problem of paper 001, Sec. IV (the
//! reference for the braking controller of [`crate::control`]): [`braking_problem`] (the data and
//! the problem), [`braking_shooting`] (its NLP), [`braking_solve`] ([`minimum_time_braking`]).

pub mod braking_problem;
pub mod braking_shooting;
pub mod braking_solve;
pub mod check_points;
pub mod initial_guess;
pub mod integrator;
pub mod journal;
pub mod problem;
mod resimulation;
pub mod scaling;
pub mod sense_relaxation;
pub mod settings;
pub mod shooting;
pub mod shooting_grid;
pub mod solution;
pub mod solve;
pub mod verification;

pub use braking_problem::BrakingOcpProblem;
pub use braking_shooting::BrakingShootingNlp;
pub use braking_solve::{braking_settings, minimum_time_braking, solve_braking, BrakingOcpSolution};
pub use check_points::{CheckPointGeneration, CheckPoints, INHERIT_MARGIN};
pub use integrator::{ElasticDynamics, IntervalSensitivities};
pub use journal::VerificationJournal;
pub use problem::OcpProblem;
pub use scaling::{braking_scaling, shooting_scaling};
pub use settings::{NlpMethod, OcpHessian, OcpSettings, OcpSettingsBuilder};
pub use shooting::ShootingNlp;
pub use shooting_grid::ShootingGrid;
pub use solution::{OcpSolution, Trajectory, BELOW_RIGID_SLACK};
pub use solve::{verify_direction, verify_direction_warm};
pub use verification::{
    mean_absolute_percentage_error, solves_per_direction, sweep_directions, verify_directions, verify_directions_with_journal, Mape,
    Verification,
};
