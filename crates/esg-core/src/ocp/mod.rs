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
//! Layout: [`problem`] (the data, validated), [`settings`] (the numerical choices), [`integrator`]
//! (RK4 and its exact sensitivities by dual numbers), [`shooting`] (the [`crate::optim::Nlp`]),
//! [`initial_guess`], [`solution`], [`solve`].

pub mod initial_guess;
pub mod integrator;
pub mod problem;
pub mod settings;
pub mod shooting;
pub mod solution;
pub mod solve;

pub use integrator::{ElasticDynamics, IntervalSensitivities};
pub use problem::OcpProblem;
pub use settings::{OcpHessian, OcpSettings, OcpSettingsBuilder};
pub use shooting::ShootingNlp;
pub use solution::{OcpSolution, Trajectory};
pub use solve::{sweep_directions, verify_direction, verify_direction_warm};
