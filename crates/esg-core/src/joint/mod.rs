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
//!
//! # For a braking controller
//!
//! Build a [`ViscoElasticJoint`] per mode and step (no allocation), check
//! [`ViscoElasticJoint::is_brakable`], and apply [`ViscoElasticJoint::braking_control`] (closed form, no
//! root finding, no allocation; well under a microsecond). [`ViscoElasticJoint::simulate_braking`] gives
//! the whole time-optimal trajectory and [`ViscoElasticJoint::min_time_to_brake`] its duration.
//!
//! # What the paper leaves open, and how it was settled here
//!
//! - (20), (23), (28): the bracket belongs to the exponent (checked by simulation, joint_max_speed and
//!   joint_cases tests). F₁ = F₃², so (25) = 2F₃/(1 − F₂).
//! - x_ch is first printed as [q̇max, φmax]; it is [u_max, φmax] (as later in the text). In the
//!   construction of R's boundary, "after hitting x₁ = 0 we switch" means φ = x₂ = 0: there the boundary's
//!   normal is orthogonal to b, the condition for a switch on the boundary of a reachable set.
//! - R ⊂ B: the text's criterion "q̇(−φmax) ≥ u_max" is read as q̇(P) ≤ u_max (B's lower edge ends at
//!   x_ch⁻ = [u_max, −φmax]); it agrees with a direct containment check everywhere on a grid.
//! - The quasi-singular subcases are described only in words. The synthesis here (time_optimal.rs) adds to
//!   S_b/S_r the boundary control on |φ| = φmax, left on S, and the corner arcs (the boundary arcs of B
//!   into x_ch⁻ and of R out of x_ch), followed when the unconstrained input would meet the constraint
//!   where boundary control is impossible. The linear program of the tests needed exactly this "bang-bang-
//!   singular-bang" structure (b2,3): the second bang arc touches φ = −φmax tangentially at x_ch⁻. In
//!   cases b1, r1, r2 no state strictly inside the set touches the constraint (as the paper says).
//! - Fig. 10 is not in the text: the numbering of the eight regions is fixed by the text's constraints
//!   and esg's ordering ([`DesignRegion`]).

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
