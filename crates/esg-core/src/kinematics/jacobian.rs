//! The geometric Jacobian at the TCP point.

use nalgebra::{DMatrix, RealField, Vector3};

use crate::robot::Robot;

impl Robot {
    /// The 6×n geometric Jacobian J = [J_v; J_ω] of the TCP point in the base frame, translational rows
    /// first: column i is [z_i × (p_tcp − p_i); z_i] for a rotational joint and [z_i; 0] for a prismatic
    /// one, with z_i the world joint axis and p_i the origin of joint frame i (a point on the axis).
    pub fn jacobian<T: RealField + Copy>(&self, q: &[T]) -> DMatrix<T> {
        let frames = self.joint_frames(q);
        let tcp = self.tcp_pose(frames.last().expect("a robot has at least one joint")).translation;
        let mut jac = DMatrix::zeros(6, self.dof());
        for (i, (joint, frame)) in self.joints.iter().zip(&frames).enumerate() {
            let axis: Vector3<T> = frame.rotation * joint.axis.into_inner().map(nalgebra::convert::<f64, T>);
            let (v, w) = if joint.kind.is_rotational() { (axis.cross(&(tcp - frame.translation)), axis) } else { (axis, Vector3::zeros()) };
            jac.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
            jac.fixed_view_mut::<3, 1>(3, i).copy_from(&w);
        }
        jac
    }
}
