//! # esg-core — elastic speed gain
//!
//! How fast can a robot's end effector go? For a rigid robot the answer is the translational
//! manipulability polytope (TMP); for a robot with elastic joints, springs store energy and release it
//! as speed, and paper 000 (Mansfeld, Keppler, Haddadin, *Speed Gain in Elastic Joint Robots: An
//! Energy Conversion-Based Approach*, RA-L 2021) proposes velocity sets that estimate it:
//! hypotheses H1a, H1b, H2a, H2b, H2c and H2c-simple, each in the weak sense (angular velocity free)
//! and the strong sense (angular velocity zero).
//!
//! This crate loads the robot from URDF ([`Robot`]), computes J(q), M(q) and C(q, q̇) q̇ (generic over
//! the scalar type), builds every velocity set ([`VelocitySet`]) and gives the maximum speed in any
//! direction — the radial function — by two independent methods: geometry (zonotope facets and
//! Cyrus–Beck clipping, closed-form ellipsoids, GJK + Newton for Minkowski sums) and an exact
//! second-order cone program solved by Clarabel.
//!
//! ```
//! use esg_core::{AnalysisOptions, ChainOptions, ElasticJoints, Hypothesis, Method, Robot, Sense, TaskAxes, VelocityAnalysis};
//!
//! let robot = Robot::from_urdf_file(
//!     concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/planar3r.urdf"),
//!     &ChainOptions::default(),
//! )?;
//! let q = [110f64.to_radians(), -70f64.to_radians(), -70f64.to_radians()];
//! let springs = ElasticJoints::from_energy(&robot, &[2.0])?;
//! let analysis = VelocityAnalysis::new(&robot, &q, &AnalysisOptions::builder().springs(springs).axes("xy".parse()?).build())?;
//! let rigid = analysis.velocity_set(Hypothesis::Tmp, Sense::Weak)?.radial_speed(&[1.0, 0.0], Method::Geometric)?;
//! let elastic = analysis.velocity_set(Hypothesis::H2c, Sense::Weak)?.radial_speed(&[1.0, 0.0], Method::Geometric)?;
//! assert!(elastic > rigid);
//! # Ok::<(), esg_core::Error>(())
//! ```
#![warn(missing_docs)]

pub mod control;
pub mod dynamics;
pub mod elastic;
pub mod error;
pub mod geometry;
pub mod joint;
pub mod kinematics;
mod lossless_json;
pub mod ocp;
pub mod optim;
mod parallel;
pub mod robot;
pub mod safety;
pub mod sets;
pub mod supported_range;
#[cfg(test)]
mod test_chains;
pub mod workspace;

pub use dynamics::derivatives::{forward_dynamics_derivatives, jacobian_derivatives, mass_matrix_derivatives, ForwardDynamicsDerivatives};
pub use elastic::ElasticJoints;
pub use error::{Error, Result};
pub use joint::{BrakingCase, DesignRegion, JointDamping, OptimalTrajectory, ReachingCase, ViscoElasticJoint};
/// The linear algebra crate of esg's API (`DMatrix`, `DVector`, `RealField`): name the same types.
pub use nalgebra;
pub use robot::{ChainOptions, Joint, JointKind, Robot};
pub use sets::{
    directions, max_speeds, path_speed_limits, AnalysisOptions, AnalysisOptionsBuilder, Hypothesis, Method, Sense, SpeedTable, TaskAxes,
    VelocityAnalysis, VelocitySet, Waypoint, WaypointStatus, MAX_DIRECTIONS,
};
pub use workspace::Workspace;
