//! A 1-joint robot (a 2 kg point mass at 0.5 m: M = 0.5 kg m²; K = 500 Nm/rad, φmax = 8°, θ̇max = 2 rad/s,
//! damping ratio 0.1): the n-DOF braking controller of paper 001 Sec. IV reduces to the 1-DOF law.
//!
//! Reference: `ViscoElasticJoint::min_time_to_brake` of the joint module (exact event-driven
//! time-optimal braking). The closed loop (1 ms sampled control, RK4 plant) must stop within
//! [t_min − dt, t_min + 2 dt]; its modal joint must be the physical joint rescaled (same ω, D, √e_SL).

use esg_core::control::{simulate_braking, BrakingController, BrakingStatus, SimulationSettings};
use esg_core::joint::JointDamping;
use esg_core::{ChainOptions, ElasticJoints, Robot, ViscoElasticJoint};

const URDF: &str = r#"<?xml version="1.0"?>
<robot name="one">
  <link name="base"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" effort="100" velocity="2.0"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
</robot>"#;

#[test]
fn one_joint_robot_brakes_like_the_one_dof_law() {
    let robot = Robot::from_urdf_str(URDF, &ChainOptions::default()).unwrap();
    let (m, k, phi_max, u_max, zeta): (f64, f64, f64, f64, f64) = (0.5, 500.0, 8f64.to_radians(), 2.0, 0.1);
    let d = 2.0 * zeta * (k * m).sqrt();
    let springs = ElasticJoints::from_stiffness(&robot, &[k], &[phi_max]).unwrap().with_damping(&robot, &[d]).unwrap();
    let joint = ViscoElasticJoint::new(m, k, JointDamping::Ratio(zeta), phi_max, u_max).unwrap();
    let settings = SimulationSettings {
        dt: 1e-3,
        substeps: 8,
        max_time: 2.0,
        speed_tolerance: 1e-4,
        deflection_tolerance: 1e-5,
        ..Default::default()
    };
    // (q̇0, φ0): moving with relaxed spring, and with a loaded spring.
    for (qd0, phi0) in [(1.0, 0.0), (2.5, 0.0), (-3.0, 0.0), (1.5, 0.05), (-0.5, -0.1)] {
        let t_min = joint.min_time_to_brake([qd0, phi0]).expect("brakable state");
        let q0 = 0.2;
        let out = simulate_braking(&robot, &springs, &[u_max], &[q0], &[qd0], &[q0 + phi0], &settings).unwrap();
        println!("q̇0 = {qd0}, φ0 = {phi0}: n-DOF controller {:?} s, 1-DOF minimum time {t_min:.5} s", out.braking_time);
        assert_eq!(out.status, BrakingStatus::Stopped);
        let t = out.braking_time.unwrap();
        assert!(t >= t_min - settings.dt && t <= t_min + 2.0 * settings.dt, "{t} vs {t_min}");
        assert!(out.max_motor_velocity_ratio <= 1.0);
        assert!(out.max_deflection_ratio <= 1.0 + 1e-6, "{}", out.max_deflection_ratio);

        // The modal joint is the physical joint in other units.
        let mut c = BrakingController::new(&robot, &springs, &[u_max], settings.dt).unwrap();
        c.step(&robot, &[q0], &[qd0], &[q0 + phi0]).unwrap();
        let mj = c.modal_joint(0).unwrap();
        assert!((mj.omega() - joint.omega()).abs() < 1e-9 * joint.omega());
        assert!((mj.damping_ratio() - zeta).abs() < 1e-9);
        assert!((mj.sqrt_esl() - joint.sqrt_esl()).abs() < 1e-6 * joint.sqrt_esl());
        let t_modal = mj.min_time_to_brake(c.modal_state(0).unwrap()).unwrap();
        assert!((t_modal - t_min).abs() < 1e-6 * t_min.max(1e-3), "{t_modal} vs {t_min}");
    }
}
