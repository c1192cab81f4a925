//! Nonlinear programming: sparse matrices, a QP subproblem solved by Clarabel, and a sequential
//! quadratic programming (SQP) method for smooth nonlinear programs with bounds, equality and
//! inequality constraints; beside it, for problems with second derivatives, a primal-dual
//! interior-point method ([`InteriorPointSolver`], IPOPT's algorithm without its restoration phase,
//! see [`interior_point`]) that takes the same [`Nlp`] and returns the same [`SqpSolution`].
//!
//! The caller states the problem by implementing [`Nlp`] and solves it with [`SqpSolver`]; the result
//! is an [`SqpSolution`] whose answer is behind [`SqpSolution::optimal`], which fails unless the
//! status is [`SqpStatus::Converged`]. The algorithm, with its choices and their references, is
//! described in [`sqp`] (the iteration), [`qp`] (the subproblem and Clarabel), [`hessian`] (the
//! quadratic model), [`filter`] (the filter) and [`eqp`] (the optional Newton step on the QP's
//! active set, for problems that state their [`stage_layout`]), the form of the problem and the
//! signs of the multipliers in [`problem`].
//!
//! ```
//! use esg_core::optim::{Nlp, NlpDims, SqpSettings, SqpSolver};
//!
//! /// min x + y  subject to  x² + y² = 2: the optimum is (−1, −1) with λ = ½.
//! struct Circle;
//! impl Nlp for Circle {
//!     fn dims(&self) -> NlpDims { NlpDims { variables: 2, constraints: 1 } }
//!     fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) { lower[0] = 2.0; upper[0] = 2.0; }
//!     fn objective(&mut self, x: &[f64]) -> f64 { x[0] + x[1] }
//!     fn gradient(&mut self, _x: &[f64], g: &mut [f64]) { g.fill(1.0); }
//!     fn constraints(&mut self, x: &[f64], c: &mut [f64]) { c[0] = x[0] * x[0] + x[1] * x[1]; }
//!     fn jacobian_structure(&self) -> Vec<(usize, usize)> { vec![(0, 0), (0, 1)] }
//!     fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) { v[0] = 2.0 * x[0]; v[1] = 2.0 * x[1]; }
//! }
//!
//! let solution = SqpSolver::new(SqpSettings::default()).solve(&mut Circle, &[-2.0, 0.5])?;
//! let optimum = solution.optimal()?;
//! assert!((optimum.x[0] + 1.0).abs() < 1e-6 && (optimum.x[1] + 1.0).abs() < 1e-6);
//! assert!((optimum.constraint_multipliers[0] - 0.5).abs() < 1e-6);
//! # Ok::<(), esg_core::Error>(())
//! ```

pub(crate) mod active_set_guess;
pub(crate) mod dual_active_set;
pub mod eqp;
pub mod filter;
pub mod hessian;
pub mod interior_point;
pub mod interior_point_settings;
pub(crate) mod kkt_system;
pub mod problem;
pub mod qp;
pub mod scaling;
pub mod settings;
pub mod solution;
pub mod sparse;
pub mod sqp;
pub mod stage_layout;
pub mod status;

pub use interior_point::InteriorPointSolver;
pub use interior_point_settings::{InteriorPointSettings, InteriorPointSettingsBuilder};
pub use problem::{Nlp, NlpDims};
pub use qp::{ActiveSetMethod, BoundKind, QpSettings, QpStatus, QpSubproblem, QpWork};
pub use scaling::{NlpScaling, ScaledNlp};
pub use settings::{Globalization, HessianMode, SqpSettings, SqpSettingsBuilder};
pub use solution::{KktResiduals, Point, SqpCounts, SqpSolution};
pub use sparse::SparseMatrix;
pub use sqp::SqpSolver;
pub use stage_layout::{Stage, StageLayout};
pub use status::SqpStatus;
