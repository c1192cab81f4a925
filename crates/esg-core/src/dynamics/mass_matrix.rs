//! The joint-space mass matrix by the composite rigid body algorithm.

use nalgebra::{DMatrix, RealField};

use super::spatial::{body_inertias, joint_axes, WorldInertia};
use crate::robot::Robot;

impl Robot {
    /// The mass matrix M(q) (composite rigid body algorithm, Featherstone 2008 §6.2, in world
    /// coordinates): with I^c_k = Σ_{j≥k} I_j the composite inertia of the bodies from k to the TCP and
    /// S_i the world motion axis of joint i, M_ij = S_iᵀ I^c_{max(i,j)} S_j. Kinetic energy ½ q̇ᵀ M q̇.
    ///
    /// Paper 000 eq. (1a). `q` must have [`Robot::dof`] entries.
    pub fn mass_matrix<T: RealField + Copy>(&self, q: &[T]) -> DMatrix<T> {
        let frames = self.joint_frames(q);
        let axes = joint_axes(self, &frames);
        let inertias = body_inertias(self, &frames);
        let n = self.dof();
        let mut m = DMatrix::zeros(n, n);
        let mut composite = WorldInertia::zero();
        for k in (0..n).rev() {
            composite = composite.add(&inertias[k]);
            let f = composite.apply(&axes[k]);
            for i in 0..=k {
                let mik = axes[i].dot(&f);
                m[(i, k)] = mik;
                m[(k, i)] = mik;
            }
        }
        m
    }
}
