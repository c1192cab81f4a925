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
        match m.clone().cholesky() {
            Some(chol) => Ok(chol.solve(&rhs)),
            None => {
                // Name the first joint whose leading block of M is not positive definite.
                let n = self.dof();
                let k = (1..=n).find(|&k| m.view((0, 0), (k, k)).clone_owned().cholesky().is_none()).unwrap_or(n);
                Err(Error::SingularMassMatrix { joint: self.joints[k - 1].name.clone() })
            }
        }
    }
}
