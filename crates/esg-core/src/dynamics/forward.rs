//! Forward dynamics of the rigid chain.

use nalgebra::{DVector, RealField};

use crate::error::{Error, Result};
use crate::robot::Robot;

impl Robot {
    /// Joint accelerations q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇) (gravity-free), by Cholesky factorization of M.
    ///
    /// Fails with [`Error::SingularMassMatrix`] when M(q) is not positive definite.
    pub fn forward_dynamics<T: RealField + Copy>(&self, q: &[T], qd: &[T], tau: &[T]) -> Result<DVector<T>> {
        assert_eq!(tau.len(), self.dof(), "forward_dynamics: tau has the wrong length");
        let m = self.mass_matrix(q);
        let bias = self.coriolis(q, qd);
        let rhs = DVector::from_column_slice(tau) - bias;
        let chol = m.cholesky().ok_or_else(|| Error::SingularMassMatrix { joint: self.joints[0].name.clone() })?;
        Ok(chol.solve(&rhs))
    }
}
