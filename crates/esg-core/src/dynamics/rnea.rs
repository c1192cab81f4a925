//! Coriolis and centrifugal torques by the recursive Newton–Euler algorithm.

use nalgebra::{DVector, RealField};

use super::spatial::{Force, Motion, WorldInertia};
use crate::error::Result;
use crate::robot::Robot;
use crate::workspace::Workspace;

impl Robot {
    /// The Coriolis/centrifugal torque vector C(q, q̇) q̇ (`rnea_into` with q̈ = 0 and zero gravity).
    /// Paper 000 eq. (1a) with g = 0. [`Error::WrongLength`](crate::Error::WrongLength) unless `q` and
    /// `qd` have [`Robot::dof`] entries.
    pub fn coriolis<T: RealField + Copy>(&self, q: &[T], qd: &[T]) -> Result<DVector<T>> {
        self.inverse_dynamics(q, qd, None)
    }

    /// Gravity-free inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ (`qdd = None` means q̈ = 0).
    ///
    /// Allocates a [`Workspace`] per call. [`Error::WrongLength`](crate::Error::WrongLength) unless the
    /// vectors have [`Robot::dof`] entries.
    pub fn inverse_dynamics<T: RealField + Copy>(&self, q: &[T], qd: &[T], qdd: Option<&[T]>) -> Result<DVector<T>> {
        let mut workspace = Workspace::new(self);
        workspace.update_kinematics(self, q)?;
        Ok(workspace.inverse_dynamics(qd, qdd)?.clone())
    }
}

/// One body's quantities in the forward recursion of Newton–Euler ([`forward_recursion`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct BodyMotion<T: RealField + Copy> {
    /// The joint velocity v_k = S_k q̇_k.
    pub joint_velocity: Motion<T>,
    /// V_k = V_{k−1} + v_k.
    pub velocity: Motion<T>,
    /// A_k = A_{k−1} + V_k ×ₘ v_k (+ S_k q̈_k).
    pub acceleration: Motion<T>,
    /// The momentum I_k V_k.
    pub momentum: Force<T>,
    /// F_k = I_k A_k + V_k ×_f I_k V_k.
    pub force: Force<T>,
}

/// The forward recursion of the recursive Newton–Euler algorithm (Featherstone 2008 §5.3) in world
/// coordinates, gravity-free: hands each body k's [`BodyMotion`] to `visit`, base first.
pub(crate) fn forward_recursion<T: RealField + Copy>(
    axes: &[Motion<T>],
    inertias: &[WorldInertia<T>],
    qd: &[T],
    qdd: Option<&[T]>,
    mut visit: impl FnMut(usize, BodyMotion<T>),
) {
    let mut velocity = Motion::zero();
    let mut acceleration = Motion::zero();
    for k in 0..axes.len() {
        let joint_velocity = axes[k].scaled(qd[k]);
        velocity = velocity.add(&joint_velocity);
        acceleration = acceleration.add(&velocity.cross_motion(&joint_velocity));
        if let Some(qdd) = qdd {
            acceleration = acceleration.add(&axes[k].scaled(qdd[k]));
        }
        let momentum = inertias[k].apply(&velocity);
        let force = inertias[k].apply(&acceleration).add(&velocity.cross_force(&momentum));
        visit(k, BodyMotion { joint_velocity, velocity, acceleration, momentum, force });
    }
}

/// The recursive Newton–Euler algorithm in world coordinates, gravity-free, into `tau` with `forces`
/// as scratch: the [`forward_recursion`], then τ_k = S_kᵀ Σ_{j≥k} F_j.
pub(crate) fn rnea_into<T: RealField + Copy>(
    axes: &[Motion<T>],
    inertias: &[WorldInertia<T>],
    qd: &[T],
    qdd: Option<&[T]>,
    forces: &mut [Force<T>],
    tau: &mut DVector<T>,
) {
    forward_recursion(axes, inertias, qd, qdd, |k, body| forces[k] = body.force);
    let mut composite = Force::zero();
    for k in (0..axes.len()).rev() {
        composite = composite.add(&forces[k]);
        tau[k] = axes[k].dot(&composite);
    }
}
