//! Gravity-free rigid-body dynamics of the chain, generic over the scalar type:
//! M(q) by the composite rigid body algorithm, C(q, q̇) q̇ by recursive Newton–Euler, forward dynamics.

pub mod cholesky;
pub mod derivatives;
mod forward;
pub(crate) mod mass_matrix;
pub(crate) mod rnea;
pub(crate) mod rnea_derivatives;
pub(crate) mod spatial;
