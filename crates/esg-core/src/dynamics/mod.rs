//! Gravity-free rigid-body dynamics of the chain, generic over the scalar type:
//! M(q) by the composite rigid body algorithm, C(q, q̇) q̇ by recursive Newton–Euler, forward dynamics.

mod forward;
mod mass_matrix;
mod rnea;
mod spatial;
