//! Forward dynamics of the rigid chain.

use nalgebra::{DVector, RealField};

use crate::error::Result;
use crate::robot::Robot;
use crate::workspace::Workspace;

impl Robot {
    /// Joint accelerations q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇) (gravity-free), by the Cholesky factorization of
    /// M ([`Workspace::forward_dynamics`]).
    ///
    /// Fails with [`crate::Error::SingularMassMatrix`] when M(q) is not positive definite, and with
    /// [`crate::Error::WrongLength`] when a vector does not have [`Robot::dof`] entries. Allocates a
    /// [`Workspace`] per call.
    pub fn forward_dynamics<T: RealField + Copy>(&self, q: &[T], qd: &[T], tau: &[T]) -> Result<DVector<T>> {
        let mut workspace = Workspace::new(self);
        workspace.update(self, q)?;
        Ok(workspace.forward_dynamics(self, qd, tau)?.clone())
    }
}
