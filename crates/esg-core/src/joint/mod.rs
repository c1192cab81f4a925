//! The 1-DOF visco-elastic joint of paper 001 (Mansfeld, Haddadin, IROS 2014): which states a joint with
//! limited elastic deflection can reach from rest, which it can be braked from, and how to do either in
//! minimum time.
//!
//! The model (paper 001 eq. (8)), with the motor a velocity source u = θ̇:
//!
//! ```text
//! x = [q̇, φ],  φ = θ − q,   ẋ = A x + b u = [[−2Dω, ω²], [−1, 0]] x + [2Dω, 1] u,
//! |u| ≤ u_max = θ̇max,  |φ| ≤ φmax,  ω = √(K/M),  D = D_J / (2√(K M)),  √e_SL = ω φmax / u_max.
//! ```
//!
//! - [`ViscoElasticJoint`] (model.rs) holds the parameters and every derived constant; it is `Copy` and
//!   built without allocation, so a braking controller can build one per mode and control step.
//! - [`ExactFlow`] (exact_flow.rs): the closed-form solution of the linear system over a step of constant
//!   input, for any damping ratio D ≥ 0.
//! - max_speed.rs: the maximum speeds (19)–(24); cases.rs: the case boundaries (25), (27), (28), the
//!   reaching and braking cases and the design regions of Fig. 10.
//! - reachable.rs, brakable.rs: the reachable set R and the brakable set B as closed polylines, with exact
//!   membership tests; switching.rs: the switching manifolds S_r, S_b; time_optimal.rs: the time-optimal
//!   feedback laws, minimum times and the exact event-driven simulator.
//!
//! Internally the theory works in dimensionless units (see [`ViscoElasticJoint::to_unit`]): speeds in
//! units of u_max, deflections in units of u_max/ω, time in units of 1/ω. In them the joint has ω = 1,
//! u_max = 1 and φmax = √e_SL, so everything depends on D and √e_SL alone.
//!
//! The paper treats underdamped joints (0 ≤ D < 1) and so does this module; [`ExactFlow`] also covers
//! D = 1 and D > 1.

mod brakable;
mod cases;
mod exact_flow;
mod max_speed;
mod model;
mod reachable;
mod spiral;
mod switching;
mod time_optimal;

pub use cases::{sqrt_esl_b12, sqrt_esl_r12, sqrt_esl_r23, sqrt_esl_subset_boundary, BrakingCase, DesignRegion, ReachingCase};
pub use exact_flow::ExactFlow;
pub use max_speed::{f1, f2, f3, MaxSpeed, MaxSpeedBound};
pub use model::{JointDamping, ViscoElasticJoint};
pub use switching::SwitchingCurve;
pub use time_optimal::{ArcKind, OptimalTrajectory, Segment, Subregion};
