//! The joint-space mass matrix by the composite rigid body algorithm.

use nalgebra::{DMatrix, RealField};

use super::spatial::{Motion, WorldInertia};
use crate::error::Result;
use crate::robot::Robot;
use crate::workspace::Workspace;

impl Robot {
    /// The mass matrix M(q) by the composite rigid body algorithm (`crba_into`). Paper 000 eq. (1a).
    ///
    /// Allocates a [`Workspace`] per call. [`Error::WrongLength`](crate::Error::WrongLength) unless `q`
    /// has [`Robot::dof`] entries.
    pub fn mass_matrix<T: RealField + Copy>(&self, q: &[T]) -> Result<DMatrix<T>> {
        let mut workspace = Workspace::new(self);
        workspace.update_kinematics(self, q)?;
        workspace.compute_mass_matrix();
        Ok(workspace.mass_matrix().clone())
    }
}

/// The composite rigid body algorithm (Featherstone 2008 §6.2) in world coordinates, into `m`: with
/// I^c_k = Σ_{j≥k} I_j the composite inertia of the bodies from k to the TCP and S_i the world motion
/// axis of joint i, M_ij = S_iᵀ I^c_{max(i,j)} S_j. Kinetic energy ½ q̇ᵀ M q̇.
pub(crate) fn crba_into<T: RealField + Copy>(axes: &[Motion<T>], inertias: &[WorldInertia<T>], m: &mut DMatrix<T>) {
    let mut composite = WorldInertia::zero();
    for k in (0..axes.len()).rev() {
        composite = composite.add(&inertias[k]);
        let f = composite.apply(&axes[k]);
        for i in 0..=k {
            let mik = axes[i].dot(&f);
            m[(i, k)] = mik;
            m[(k, i)] = mik;
        }
    }
}
