//! Coriolis and centrifugal torques by the recursive Newton–Euler algorithm.

use nalgebra::{DVector, RealField};

use super::spatial::{body_inertias, joint_axes, Force, Motion};
use crate::robot::Robot;

impl Robot {
    /// The Coriolis/centrifugal torque vector C(q, q̇) q̇ (recursive Newton–Euler with q̈ = 0 and zero
    /// gravity, Featherstone 2008 §5.3, in world coordinates):
    /// V_k = V_{k−1} + S_k q̇_k, A_k = A_{k−1} + V_k ×ₘ S_k q̇_k, F_k = I_k A_k + V_k ×_f I_k V_k,
    /// τ_k = S_kᵀ Σ_{j≥k} F_j.
    ///
    /// Paper 000 eq. (1a) with g = 0. `q` and `qd` must have [`Robot::dof`] entries.
    pub fn coriolis<T: RealField + Copy>(&self, q: &[T], qd: &[T]) -> DVector<T> {
        self.inverse_dynamics(q, qd, None)
    }

    /// Gravity-free inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ (`qdd = None` means q̈ = 0).
    pub fn inverse_dynamics<T: RealField + Copy>(&self, q: &[T], qd: &[T], qdd: Option<&[T]>) -> DVector<T> {
        assert_eq!(qd.len(), self.dof(), "inverse_dynamics: qd has the wrong length");
        let frames = self.joint_frames(q);
        let axes = joint_axes(self, &frames);
        let inertias = body_inertias(self, &frames);
        let n = self.dof();
        let mut velocity = Motion::zero();
        let mut acceleration = Motion::zero();
        let mut forces = Vec::with_capacity(n);
        for k in 0..n {
            let joint_velocity = axes[k].scaled(qd[k]);
            velocity = velocity.add(&joint_velocity);
            acceleration = acceleration.add(&velocity.cross_motion(&joint_velocity));
            if let Some(qdd) = qdd {
                acceleration = acceleration.add(&axes[k].scaled(qdd[k]));
            }
            let momentum = inertias[k].apply(&velocity);
            forces.push(inertias[k].apply(&acceleration).add(&velocity.cross_force(&momentum)));
        }
        let mut tau = DVector::zeros(n);
        let mut composite = Force::zero();
        for k in (0..n).rev() {
            composite = composite.add(&forces[k]);
            tau[k] = axes[k].dot(&composite);
        }
        tau
    }
}
