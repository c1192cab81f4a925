//! n-DOF near-time-optimal braking (paper 001 Sec. IV) on the planar 3R arm (data/planar3r.urdf):
//! K = 500 Nm/rad, φmax = 8°, θ̇max = 2 rad/s (the URDF's), damping ratio 0.1 per joint (D_i from M_ii at
//! the initial configuration), from several moving states with relaxed springs (θ = q).
//!
//! References: the motor bound |θ̇_i| ≤ θ̇max_i at every control step (guaranteed by Algorithm 1's box,
//! exact up to rounding); the deflection bound φmax (guaranteed only for the linearized model: checked
//! to within 5 %); and the same robot with the motors held still, which must not stop sooner.

use esg_core::control::{simulate_braking, simulate_holding, BrakingStatus, Decoupling, SimulationSettings};
use esg_core::{ChainOptions, ElasticJoints, Robot, Workspace};

fn robot() -> Robot {
    Robot::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/planar3r.urdf"), &ChainOptions::default()).expect("URDF loads")
}

/// Springs K = 500, φmax = 8°, stiffness-proportional damping D = β K (so that QᵀDQ = β I and the
/// modes decouple exactly) with β = 2 ζ √(min_j m_j) at q0: every mode's damping ratio β / (2√m_j) is at
/// most ζ, the fastest mode's exactly ζ.
fn springs(robot: &Robot, q0: &[f64], zeta: f64) -> ElasticJoints {
    let mut ws: Workspace = Workspace::new(robot);
    ws.update(robot, q0).expect("valid q");
    let k = 500.0;
    let mut dec = Decoupling::new(robot.dof());
    dec.compute(ws.mass_matrix(), &vec![k; robot.dof()]).unwrap();
    let m_min = dec.modal_inertia().iter().copied().fold(f64::INFINITY, f64::min);
    let beta = 2.0 * zeta * m_min.sqrt();
    ElasticJoints::from_stiffness(robot, &[k], &[8f64.to_radians()]).unwrap().with_damping(robot, &[beta * k]).unwrap()
}

#[test]
fn brakes_the_planar_3r_from_moving_states() {
    let robot = robot();
    let limits = robot.motor_velocity_limits(None).unwrap();
    let settings = SimulationSettings { max_time: 3.0, ..SimulationSettings::default() };
    let states: [([f64; 3], [f64; 3]); 4] = [
        ([0.3, -0.5, 0.8], [1.0, 0.0, 0.0]),
        ([1.9, -1.2, -1.2], [0.5, -1.0, 1.0]),
        ([0.0, 0.4, -0.4], [-1.5, 1.5, 0.5]),
        ([1.0, 1.0, 1.0], [0.8, 0.8, 0.8]),
    ];
    for (q0, qd0) in states {
        let springs = springs(&robot, &q0, 0.1);
        let brake = simulate_braking(&robot, &springs, &limits, &q0, &qd0, &q0, &settings).unwrap();
        let hold_settings = SimulationSettings { max_time: 20.0, record_trajectory: false, ..settings };
        let hold = simulate_holding(&robot, &springs, &q0, &qd0, &q0, &hold_settings).unwrap();
        println!(
            "q0 {q0:?} qd0 {qd0:?}: braking {:?} s ({:?}), holding {:?} s; max |θ̇|/θ̇max {:.4}, max |φ|/φmax {:.4}, unbrakable steps {}",
            brake.braking_time,
            brake.status,
            hold.braking_time,
            brake.max_motor_velocity_ratio,
            brake.max_deflection_ratio,
            brake.unbrakable_steps
        );
        assert_eq!(brake.status, BrakingStatus::Stopped, "{q0:?} {qd0:?}");
        for s in &brake.trajectory {
            for (w, l) in s.theta_dot.iter().zip(&limits) {
                assert!(w.abs() <= *l * (1.0 + 1e-12), "|θ̇| = {w} > {l}");
            }
        }
        assert!(brake.max_deflection_ratio <= 1.05, "max |φ|/φmax = {}", brake.max_deflection_ratio);
        if let Some(th) = hold.braking_time {
            assert!(brake.braking_time.unwrap() <= th, "braking {:?} > holding {th}", brake.braking_time);
        }
    }
}

#[test]
fn undamped_holding_never_stops() {
    let robot = robot();
    let q0 = [0.3, -0.5, 0.8];
    let springs = springs(&robot, &q0, 0.0);
    let settings = SimulationSettings { max_time: 0.5, record_trajectory: false, ..SimulationSettings::default() };
    let hold = simulate_holding(&robot, &springs, &q0, &[1.0, 0.0, 0.0], &q0, &settings).unwrap();
    assert_eq!(hold.status, BrakingStatus::TimeLimit);
    assert_eq!(hold.braking_time, None);
    let limits = robot.motor_velocity_limits(None).unwrap();
    let settings = SimulationSettings { max_time: 3.0, ..settings };
    let brake = simulate_braking(&robot, &springs, &limits, &q0, &[1.0, 0.0, 0.0], &q0, &settings).unwrap();
    println!("undamped: braking {:?} s, max |θ̇|/θ̇max {:.4}", brake.braking_time, brake.max_motor_velocity_ratio);
    assert_eq!(brake.status, BrakingStatus::Stopped);
}

/// Non-proportional damping D_i = 2ζ√(K M_ii(q0)) (the known limitation of the control module's
/// documentation: the modal laws neglect the off-diagonal QᵀDQ): whether or not the run stops, the
/// motor bound holds at every step and the outcome says how it ended.
#[test]
fn non_proportional_damping_keeps_the_motor_bound() {
    let robot = robot();
    let limits = robot.motor_velocity_limits(None).unwrap();
    let q0 = [0.3, -0.5, 0.8];
    let mut ws: Workspace = Workspace::new(&robot);
    ws.update(&robot, &q0).unwrap();
    let d: Vec<f64> = (0..3).map(|i| 2.0 * 0.1 * (500.0 * ws.mass_matrix()[(i, i)]).sqrt()).collect();
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap().with_damping(&robot, &d).unwrap();
    let settings = SimulationSettings { max_time: 1.0, ..SimulationSettings::default() };
    let brake = simulate_braking(&robot, &springs, &limits, &q0, &[1.0, 0.0, 0.0], &q0, &settings).unwrap();
    println!(
        "non-proportional damping: {:?}, {:?} s, max |θ̇|/θ̇max {:.4}",
        brake.status, brake.braking_time, brake.max_motor_velocity_ratio
    );
    assert!(matches!(brake.status, BrakingStatus::Stopped | BrakingStatus::TimeLimit));
    assert_eq!(brake.braking_time.is_some(), brake.status == BrakingStatus::Stopped);
    for s in &brake.trajectory {
        for (w, l) in s.theta_dot.iter().zip(&limits) {
            assert!(w.abs() <= *l * (1.0 + 1e-12));
        }
    }
}
