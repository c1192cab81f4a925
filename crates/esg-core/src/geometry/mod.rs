//! Convex geometry of velocity sets: zonotopes (box images) and their facets, ellipsoids, Cyrus–Beck
//! ray clipping, vertex enumeration, point–polytope distance (GJK), radial functions of Minkowski sums,
//! the exact radial value as a second-order cone program (Clarabel), and directions normalized without
//! overflow.

mod clip_ray;
mod dual_hull_vertices;
mod ellipsoid;
mod gjk_distance;
mod halfspaces;
mod householder_jacobi;
pub(crate) mod jacobi_svd;
mod minkowski_radial;
mod nalgebra_sums;
mod polytope;
mod socp_radial;
mod stack_or_heap;
mod subspace;
mod support_minimization;
pub mod tolerances;
mod unit_vector;
mod vertex_enumeration;
mod zonotope;

pub use ellipsoid::Ellipsoid;
pub use halfspaces::Halfspaces;
pub use minkowski_radial::MinkowskiSum;
pub use polytope::{ConvexPolytope, Polytope};
pub use socp_radial::{radial_socp, RadialProgram, CERTIFICATE_FLOOR, CERTIFICATE_TOLERANCE};
pub use subspace::Subspace;
pub use zonotope::Zonotope;

pub(crate) use gjk_distance::gjk_distance;
pub(crate) use unit_vector::normalize_into;

/// Relative tolerance below which a singular value counts as zero (rank decisions): [`tolerances::RANK`].
pub const RANK_TOLERANCE: f64 = tolerances::RANK;
