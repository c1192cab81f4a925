//! n-DOF near-time-optimal braking (paper 001 Sec. IV) on the 7-DOF arm (data/arm7.urdf, the URDF's
//! motor velocity limits 1.7–2.6 rad/s): K = 500 Nm/rad, φmax = 8°, from several moving states with
//! relaxed springs (θ = q); stiffness-proportional damping D = β K (modal damping ratios ≤ 0.1) and no
//! damping.
//!
//! References: the motor bound |θ̇_i| ≤ θ̇max_i at every control step (Algorithm 1's box); the deflection
//! bound φmax (exact only for the linearized model: checked to within 5 %); the same robot with the motors
//! held still, which must not stop sooner when it stops at all (with D = 0 it never does).

use esg_core::control::{simulate_braking, simulate_holding, BrakingStatus, Decoupling, SimulationSettings};
use esg_core::{ChainOptions, ElasticJoints, Robot, Workspace};

fn robot() -> Robot {
    Robot::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/arm7.urdf"), &ChainOptions::default()).expect("URDF loads")
}

/// K = 500, φmax = 8°, D = β K with β = 2 ζ √(min_j m_j) at q0 (fastest mode's damping ratio ζ).
fn springs(robot: &Robot, q0: &[f64], zeta: f64) -> ElasticJoints {
    let (n, k) = (robot.dof(), 500.0);
    let mut ws: Workspace = Workspace::new(robot);
    ws.update(robot, q0).expect("valid q");
    let mut dec = Decoupling::new(n);
    dec.compute(ws.mass_matrix(), &vec![k; n]).unwrap();
    let m_min = dec.modal_inertia().iter().copied().fold(f64::INFINITY, f64::min);
    ElasticJoints::from_stiffness(robot, &[k], &[8f64.to_radians()]).unwrap().with_damping(robot, &[2.0 * zeta * m_min.sqrt() * k]).unwrap()
}

#[test]
fn brakes_the_arm_from_moving_states() {
    let robot = robot();
    let limits = robot.motor_velocity_limits(None).unwrap();
    let settings = SimulationSettings { max_time: 2.0, ..SimulationSettings::default() };
    let hold_settings = SimulationSettings { max_time: 10.0, record_trajectory: false, ..settings };
    let states: [([f64; 7], [f64; 7], f64); 4] = [
        ([0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0], [0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], 0.1),
        ([0.3, -0.4, 0.5, -1.0, 0.2, 1.0, -0.3], [0.3, -0.4, 0.5, 0.6, -0.5, 0.4, 0.8], 0.1),
        ([-0.5, 0.8, -0.3, -1.5, 0.6, 0.4, 0.2], [-0.6, 0.5, 0.0, -0.5, 1.0, -0.8, 0.0], 0.1),
        ([0.3, -0.4, 0.5, -1.0, 0.2, 1.0, -0.3], [0.3, -0.4, 0.5, 0.6, -0.5, 0.4, 0.8], 0.0),
    ];
    for (q0, qd0, zeta) in states {
        let springs = springs(&robot, &q0, zeta);
        let brake = simulate_braking(&robot, &springs, &limits, &q0, &qd0, &q0, &settings).unwrap();
        let hold = simulate_holding(&robot, &springs, &q0, &qd0, &q0, &hold_settings).unwrap();
        println!(
            "ζ {zeta}, qd0 {qd0:?}: braking {:?} s ({:?}), holding {:?} s ({:?}); max |θ̇|/θ̇max {:.4}, max |φ|/φmax {:.4}, unbrakable steps {}",
            brake.braking_time,
            brake.status,
            hold.braking_time,
            hold.status,
            brake.max_motor_velocity_ratio,
            brake.max_deflection_ratio,
            brake.unbrakable_steps
        );
        assert_eq!(brake.status, BrakingStatus::Stopped, "{qd0:?}");
        for s in &brake.trajectory {
            for (w, l) in s.theta_dot.iter().zip(&limits) {
                assert!(w.abs() <= *l * (1.0 + 1e-12), "|θ̇| = {w} > {l}");
            }
        }
        assert!(brake.max_deflection_ratio <= 1.05, "max |φ|/φmax = {}", brake.max_deflection_ratio);
        match hold.braking_time {
            Some(th) => assert!(brake.braking_time.unwrap() <= th),
            None => assert_eq!(hold.status, BrakingStatus::TimeLimit),
        }
        if zeta == 0.0 {
            assert_eq!(hold.braking_time, None, "an undamped robot held still keeps oscillating");
        }
    }
}
