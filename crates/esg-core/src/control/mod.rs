//! Near-time-optimal braking of an n-DOF robot with visco-elastic joints (paper 001 Sec. IV).
//!
//! The robot: link side M(q) q̈ + C(q, q̇) q̇ = K (θ − q) + D (θ̇ − q̇), motors as velocity sources
//! θ̇ = u with |u_i| ≤ θ̇max_i, deflections φ = θ − q with |φ_i| ≤ φmax_i, K and D diagonal.
//!
//! At each control step the controller ([`BrakingController`], braking.rs)
//!
//! 1. linearizes at the current q as the paper does (C = 0, gravity compensated: (29)–(30)),
//!    M(q) q̈ = K (θ − q);
//! 2. decouples it with the generalized eigenproblem (31) ([`Decoupling`], decoupling.rs): Q with
//!    QᵀKQ = I and QᵀMQ = diag(m_i), so that with q = Q q_Q, θ = Q θ_Q every mode is the 1-DOF joint
//!    m_i q̈_Q,i = θ_Q,i − q_Q,i (32) of stiffness 1;
//! 3. shrinks the modal control box and the modal deflection box so that the boxes mapped back by Q lie
//!    inside |θ̇_i| ≤ θ̇max_i and |φ_i| ≤ φmax_i (Algorithm 1; control_box.rs);
//! 4. brakes every mode with the time-optimal 1-DOF law of [`crate::joint`] and maps the modal inputs
//!    back, θ̇ = Q u_Q.
//!
//! # Damping
//!
//! The decoupling diagonalizes M and K only. A joint damping D decouples with them when it is
//! stiffness-proportional, D = β K (then QᵀDQ = β I; the tests use it); otherwise the controller keeps
//! the diagonal of QᵀDQ and neglects the rest. Known limitation: with non-proportional damping, e.g.
//! D_i = 2ζ √(K_i M_ii(q0)), the time-optimal (bang-bang, deadbeat near rest) modal laws meet the
//! neglected coupling D (θ̇ − q̇) and the closed loop ends in a limit cycle instead of at rest: observed
//! on the 3R (ζ = 0.01 … 0.1) and on the 7-DOF arm (ζ = 0.05, 0.1), status
//! [`BrakingStatus::TimeLimit`].
//!
//! simulation.rs runs it on the full nonlinear robot (Coriolis included, RK4) and, for comparison, the
//! same robot with the motors held still ([`simulate_braking`], [`simulate_holding`]).

mod braking;
mod control_box;
mod decoupling;
mod proportional_damping;
mod simulation;

pub use braking::{BrakingController, MAX_MODAL_DAMPING_RATIO};
pub use control_box::{algorithm1_corners, box_scale};
pub use decoupling::Decoupling;
pub use proportional_damping::proportional_damping;
pub use simulation::{
    simulate_braking, simulate_holding, BrakingOutcome, BrakingStatus, SimulationSettings, TrajectorySample, MAX_SUBSTEPS,
};
