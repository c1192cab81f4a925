//! The partial derivatives ∂ID/∂q and ∂ID/∂q̇ of the gravity-free inverse dynamics
//! ID(q, q̇, q̈) = M(q) q̈ + C(q, q̇) q̇, by differentiating the recursive Newton–Euler algorithm
//! (`rnea.rs`) along one input direction at a time: one value pass, then one tangent pass per
//! column, all in f64, sharing the value pass. This is the forward-mode form of the analytic
//! derivatives of Carpentier & Mansard, *Analytical derivatives of rigid body dynamics algorithms*
//! (RSS 2018), in world coordinates.
//!
//! # The recursions
//!
//! The value pass (Featherstone 2008 §5.3, world coordinates: `rnea.rs`'s `forward_recursion`,
//! shared with `rnea_into`): with the joint
//! velocity v_k = S_k q̇_k,
//!
//! ```text
//!   V_k = V_{k−1} + v_k,   A_k = A_{k−1} + V_k ×ₘ v_k + S_k q̈_k,
//!   F_k = I_k A_k + V_k ×_f (I_k V_k),   τ_k = S_k · Σ_{i≥k} F_i.
//! ```
//!
//! Along q_j the bodies j, j + 1, … move rigidly with the twist S = S_j (see
//! `crate::workspace`'s joint tangents): for k ≥ j, dS_k = S ×ₘ S_k and dI_k X = S ×_f (I_k X) −
//! I_k (S ×ₘ X) (the rate of a world inertia under a rigid motion, as an operator); for k < j both
//! are 0. Along q̇_j, dq̇ = e_j and the kinematics stay. Either way
//!
//! ```text
//!   dv_k = dS_k q̇_k + S_k dq̇_k,   dV_k = dV_{k−1} + dv_k,
//!   dA_k = dA_{k−1} + dV_k ×ₘ v_k + V_k ×ₘ dv_k + dS_k q̈_k,
//!   dF_k = dI_k A_k + I_k dA_k + dV_k ×_f (I_k V_k) + V_k ×_f (dI_k V_k + I_k dV_k),
//!   dτ_k = dS_k · Σ_{i≥k} F_i + S_k · Σ_{i≥k} dF_i,
//! ```
//!
//! exact to rounding, where the dual-number pass of the same recursion repeats the value pass in
//! every column. The tests compare with dual numbers through the forward kinematics.

use nalgebra::DMatrix;

use super::rnea::forward_recursion;
use super::spatial::{Force, Motion, WorldInertia};

/// The value pass of the recursive Newton–Euler algorithm, kept for its tangent passes (storage
/// reused between calls).
#[derive(Clone, Debug)]
pub(crate) struct RneaDerivatives {
    velocity: Vec<Motion<f64>>,
    joint_velocity: Vec<Motion<f64>>,
    acceleration: Vec<Motion<f64>>,
    momentum: Vec<Force<f64>>,
    /// Σ_{i≥k} F_i.
    composite: Vec<Force<f64>>,
    d_force: Vec<Force<f64>>,
}

/// dI X = S ×_f (I X) − I (S ×ₘ X): the rate of the world inertia I applied to X when its body
/// moves with the twist S.
fn inertia_rate_applied(inertia: &WorldInertia<f64>, twist: &Motion<f64>, x: &Motion<f64>) -> Force<f64> {
    let moved = twist.cross_force(&inertia.apply(x));
    let turned = inertia.apply(&twist.cross_motion(x));
    Force { moment: moved.moment - turned.moment, force: moved.force - turned.force }
}

impl RneaDerivatives {
    /// Storage for a chain of `n` joints.
    pub fn new(n: usize) -> Self {
        Self {
            velocity: vec![Motion::zero(); n],
            joint_velocity: vec![Motion::zero(); n],
            acceleration: vec![Motion::zero(); n],
            momentum: vec![Force::zero(); n],
            composite: vec![Force::zero(); n],
            d_force: vec![Force::zero(); n],
        }
    }

    /// Number of joints the storage is sized for.
    pub fn dof(&self) -> usize {
        self.velocity.len()
    }

    /// ∂ID/∂q (column j into `d_q`) and ∂ID/∂q̇ (column j into `d_qd`), both n × n, at the motion
    /// axes and world inertias of one configuration, the velocities `qd` and accelerations `qdd`.
    pub fn compute(
        &mut self,
        axes: &[Motion<f64>],
        inertias: &[WorldInertia<f64>],
        qd: &[f64],
        qdd: &[f64],
        d_q: &mut DMatrix<f64>,
        d_qd: &mut DMatrix<f64>,
    ) {
        let n = axes.len();
        forward_recursion(axes, inertias, qd, Some(qdd), |k, body| {
            (self.velocity[k], self.joint_velocity[k], self.acceleration[k], self.momentum[k], self.d_force[k]) =
                (body.velocity, body.joint_velocity, body.acceleration, body.momentum, body.force);
        });
        let mut composite = Force::zero();
        for k in (0..n).rev() {
            composite = composite.add(&self.d_force[k]);
            self.composite[k] = composite;
        }
        for j in 0..n {
            self.along_joint(axes, inertias, qd, qdd, j);
            self.write_column(axes, j, Some(&axes[j]), d_q);
            self.along_velocity(axes, inertias, j);
            self.write_column(axes, j, None, d_qd);
        }
    }

    /// The dF_k of the tangent pass along q_j into `d_force` (0 for k < j).
    fn along_joint(&mut self, axes: &[Motion<f64>], inertias: &[WorldInertia<f64>], qd: &[f64], qdd: &[f64], j: usize) {
        let twist = axes[j];
        let (mut d_velocity, mut d_acceleration) = (Motion::zero(), Motion::zero());
        for k in 0..j {
            self.d_force[k] = Force::zero();
        }
        for k in j..axes.len() {
            let (velocity, inertia) = (&self.velocity[k], &inertias[k]);
            let d_axis = twist.cross_motion(&axes[k]);
            let d_joint_velocity = d_axis.scaled(qd[k]);
            d_velocity = d_velocity.add(&d_joint_velocity);
            d_acceleration = d_acceleration
                .add(&d_velocity.cross_motion(&self.joint_velocity[k]))
                .add(&velocity.cross_motion(&d_joint_velocity))
                .add(&d_axis.scaled(qdd[k]));
            let d_momentum = inertia_rate_applied(inertia, &twist, velocity).add(&inertia.apply(&d_velocity));
            self.d_force[k] = inertia_rate_applied(inertia, &twist, &self.acceleration[k])
                .add(&inertia.apply(&d_acceleration))
                .add(&d_velocity.cross_force(&self.momentum[k]))
                .add(&velocity.cross_force(&d_momentum));
        }
    }

    /// The dF_k of the tangent pass along q̇_j into `d_force` (0 for k < j).
    fn along_velocity(&mut self, axes: &[Motion<f64>], inertias: &[WorldInertia<f64>], j: usize) {
        let d_velocity = axes[j];
        let mut d_acceleration = Motion::zero();
        for k in 0..j {
            self.d_force[k] = Force::zero();
        }
        for (k, inertia) in inertias.iter().enumerate().skip(j) {
            let velocity = &self.velocity[k];
            d_acceleration = d_acceleration.add(&d_velocity.cross_motion(&self.joint_velocity[k]));
            if k == j {
                d_acceleration = d_acceleration.add(&velocity.cross_motion(&axes[j]));
            }
            let d_momentum = inertia.apply(&d_velocity);
            self.d_force[k] =
                inertia.apply(&d_acceleration).add(&d_velocity.cross_force(&self.momentum[k])).add(&velocity.cross_force(&d_momentum));
        }
    }

    /// dτ_k = dS_k · Σ_{i≥k} F_i + S_k · Σ_{i≥k} dF_i into column `j` of `out`; dS_k = S ×ₘ S_k
    /// for k ≥ j along a joint (`twist` = S), 0 along a velocity (`twist` = None).
    fn write_column(&self, axes: &[Motion<f64>], j: usize, twist: Option<&Motion<f64>>, out: &mut DMatrix<f64>) {
        let mut d_composite = Force::zero();
        for k in (0..axes.len()).rev() {
            d_composite = d_composite.add(&self.d_force[k]);
            let mut value = axes[k].dot(&d_composite);
            if let Some(twist) = twist.filter(|_| k >= j) {
                value += twist.cross_motion(&axes[k]).dot(&self.composite[k]);
            }
            out[(k, j)] = value;
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;
    use num_dual::Dual64;

    use super::RneaDerivatives;
    use crate::test_chains::{arm7, mixed_chain};
    use crate::workspace::Workspace;

    fn constant(v: &[f64]) -> Vec<Dual64> {
        v.iter().map(|&x| Dual64::from_re(x)).collect()
    }

    /// Against forward-mode dual numbers: ∂ID/∂q_k through the forward kinematics and Newton–Euler
    /// with q_k seeded, ∂ID/∂q̇ⱼ through Newton–Euler with q̇ⱼ seeded.
    #[test]
    fn tangent_passes_equal_dual_numbers() {
        for robot in [mixed_chain(), arm7()] {
            let n = robot.dof();
            let mut derivatives = RneaDerivatives::new(n);
            let (mut d_q, mut d_qd) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
            let mut ws: Workspace<f64> = Workspace::new(&robot);
            let mut dual: Workspace<Dual64> = Workspace::new(&robot);
            for s in 0..3 {
                let q: Vec<f64> = (0..n).map(|i| 1.3 * (0.9 * (i + 1) as f64 * (s as f64 + 1.1)).sin()).collect();
                let qd: Vec<f64> = (0..n).map(|i| 1.5 * (1.3 * i as f64 + s as f64).cos()).collect();
                let qdd: Vec<f64> = (0..n).map(|i| 2.0 * (0.7 * i as f64 - s as f64).sin()).collect();
                ws.update_kinematics(&robot, &q).unwrap();
                ws.inverse_dynamics_derivatives(&mut derivatives, &qd, &qdd, &mut d_q, &mut d_qd).unwrap();
                let scale = 1.0 + d_q.amax().max(d_qd.amax());
                for k in 0..n {
                    let mut seeded = constant(&q);
                    seeded[k] = seeded[k].derivative();
                    dual.update_kinematics(&robot, &seeded).unwrap();
                    let id = dual.inverse_dynamics(&constant(&qd), Some(&constant(&qdd))).unwrap();
                    for r in 0..n {
                        let error = (d_q[(r, k)] - id[r].eps).abs();
                        assert!(error <= 1e-13 * scale, "∂τ_{r}/∂q_{k}: {} vs dual {} ({error:e})", d_q[(r, k)], id[r].eps);
                    }
                    dual.update_kinematics(&robot, &constant(&q)).unwrap();
                    let mut seeded = constant(&qd);
                    seeded[k] = seeded[k].derivative();
                    let id = dual.inverse_dynamics(&seeded, Some(&constant(&qdd))).unwrap();
                    for r in 0..n {
                        let error = (d_qd[(r, k)] - id[r].eps).abs();
                        assert!(error <= 1e-13 * scale, "∂τ_{r}/∂q̇_{k}: {} vs dual {} ({error:e})", d_qd[(r, k)], id[r].eps);
                    }
                }
                assert!(d_q.amax() > 1e-2 && d_qd.amax() > 1e-2, "the test must see nonzero derivatives");
            }
        }
    }

    #[test]
    fn storage_of_another_size_is_an_error() {
        let robot = arm7();
        let mut ws: Workspace<f64> = Workspace::new(&robot);
        ws.update_kinematics(&robot, &[0.1; 7]).unwrap();
        let (mut d_q, mut d_qd) = (DMatrix::zeros(7, 7), DMatrix::zeros(7, 7));
        let error = ws.inverse_dynamics_derivatives(&mut RneaDerivatives::new(3), &[0.0; 7], &[0.0; 7], &mut d_q, &mut d_qd);
        assert!(matches!(error, Err(crate::Error::WrongLength { .. })), "{error:?}");
        let mut small = DMatrix::zeros(3, 7);
        let error = ws.inverse_dynamics_derivatives(&mut RneaDerivatives::new(7), &[0.0; 7], &[0.0; 7], &mut small, &mut d_qd);
        assert!(matches!(error, Err(crate::Error::WrongLength { .. })), "{error:?}");
    }
}
