//! Minimum-time braking by optimal control ([`esg_core::ocp::minimum_time_braking`]), the reference
//! of paper 001 Sec. IV's braking controller.
//!
//! References: (1) one joint — the 1-DOF time-optimal theory of `esg_core::joint`
//! (`ViscoElasticJoint::min_time_to_brake`, exact event-driven braking), independent of the
//! transcription: the OC time must equal it within the grid's resolution; (2) the planar 3R from moving
//! states of tests/braking_planar3r.rs — the OC is a lower bound on the controller's braking time, and
//! its controls, re-simulated by RK4 with 8 times the sub-steps, must stop the robot (speeds and
//! deflections below the controller's tolerances) within |w| ≤ θ̇max and |θ − q| ≤ 1.005 φmax.

use esg_core::control::{simulate_braking, Decoupling, SimulationSettings};
use esg_core::joint::JointDamping;
use esg_core::ocp::{braking_settings, minimum_time_braking, solve_braking, BrakingOcpProblem, BrakingOcpSolution, ElasticDynamics};
use esg_core::{ChainOptions, ElasticJoints, Robot, ViscoElasticJoint, Workspace};
use std::sync::Arc;

mod common;
// One revolute joint with a 2 kg point mass 0.5 m out (I = 0.5 kg m²), θ̇max = 2 rad/s.
use common::ONE_JOINT_URDF as ONE_JOINT;

/// The largest |q̇|, |θ − q| at the end and the largest |θ − q| / φmax along the way when the OC
/// controls are re-simulated with `factor` times the transcription's sub-steps.
fn resimulate(robot: &Robot, springs: &ElasticJoints, start: &[f64], oc: &BrakingOcpSolution, factor: usize) -> (f64, f64, f64) {
    let n = robot.dof();
    let (k, phi) = (springs.stiffness().unwrap(), springs.max_deflection().unwrap());
    let d = springs.damping().map_or_else(|| vec![0.0; n], <[f64]>::to_vec);
    let mut dynamics = ElasticDynamics::new(Arc::new(robot.clone()), k, &d).unwrap();
    let tr = &oc.trajectory;
    let steps = tr.substeps * factor;
    let mut x = start.to_vec();
    let mut ratio = 0.0f64;
    for w in &tr.w {
        let (end, sub) = dynamics.interval(&x, w, oc.final_time, tr.w.len(), steps).unwrap();
        for (b, s) in sub.iter().enumerate() {
            ratio = ratio.max(s.abs() / phi[b % n]);
        }
        x = end;
        for i in 0..n {
            ratio = ratio.max((x[i] - x[n + i]).abs() / phi[i]);
        }
    }
    let speed = x[2 * n..].iter().map(|v| v.abs()).fold(0.0, f64::max);
    let deflection = (0..n).map(|i| (x[i] - x[n + i]).abs()).fold(0.0, f64::max);
    (speed, deflection, ratio)
}

#[test]
fn one_joint_minimum_time_equals_the_one_dof_theory() {
    let robot = Robot::from_urdf_str(ONE_JOINT, &ChainOptions::default()).unwrap();
    let (m, k, phi_max, u_max, zeta): (f64, f64, f64, f64, f64) = (0.5, 500.0, 8f64.to_radians(), 2.0, 0.1);
    let d = 2.0 * zeta * (k * m).sqrt();
    let springs = ElasticJoints::from_stiffness(&robot, &[k], &[phi_max]).unwrap().with_damping(&robot, &[d]).unwrap();
    let joint = ViscoElasticJoint::new(m, k, JointDamping::Ratio(zeta), phi_max, u_max).unwrap();
    let settings = braking_settings();
    let n_int = settings.intervals() as f64;
    for (qd0, phi0) in [(1.0, 0.0), (2.5, 0.0), (-3.0, 0.0), (1.5, 0.05)] {
        let t_min = joint.min_time_to_brake([qd0, phi0]).expect("brakable state");
        let q0 = 0.2;
        let oc = minimum_time_braking(&robot, &springs, &[u_max], &[q0], &[qd0], &[q0 + phi0], &settings).unwrap();
        let t = oc.braking_time().unwrap_or_else(|e| panic!("({qd0}, {phi0}): {e} after {} iterations", oc.iterations));
        println!(
            "q̇0 = {qd0}, φ0 = {phi0}: OC {t:.6} s ({} iterations), 1-DOF minimum time {t_min:.6} s, controller guess {:?} s, difference {:.2} intervals",
            oc.iterations,
            oc.guess_time,
            (t - t_min) / (t / n_int)
        );
        // The work counts cover every solve (check-point rounds, refinements), as the iterations do.
        assert!(oc.counts.qp_solves >= oc.iterations as u64 && oc.counts.qp_iterations >= oc.counts.qp_solves, "{:?}", oc.counts);
        // A lower bound up to the RK4 error; above it by less than half an interval of the control grid
        // (observed: 0.01 intervals, the regularization's share).
        assert!(t >= t_min * (1.0 - 1e-4), "{t} < {t_min}");
        assert!(t <= t_min + 0.5 * t / n_int, "{t} vs {t_min}");
        let start = [q0 + phi0, q0, qd0];
        let (speed, deflection, ratio) = resimulate(&robot, &springs, &start, &oc, 8);
        assert!(speed <= 1e-4 && deflection <= 1e-5, "{speed} {deflection}");
        assert!(ratio <= 1.005, "{ratio}");
    }
}

/// Started cold (w = 0, t_f = 0.2 s) instead of from the controller, the SQP finds the same minimum
/// time (one joint, and the 3R from one moving state).
#[test]
fn cold_start_finds_the_same_minimum_time() {
    let one = Robot::from_urdf_str(ONE_JOINT, &ChainOptions::default()).unwrap();
    let d = 2.0 * 0.1 * (500.0f64 * 0.5).sqrt();
    let one_springs = ElasticJoints::from_stiffness(&one, &[500.0], &[8f64.to_radians()]).unwrap().with_damping(&one, &[d]).unwrap();
    let r3 = planar3r();
    let (q3, qd3) = ([1.9, -1.2, -1.2], [0.5, -1.0, 1.0]);
    let r3_springs = springs(&r3, &q3);
    let r3_limits = r3.motor_velocity_limits(None).unwrap();
    // (robot, springs, motor limits, q0, q̇0)
    type Case<'a> = (&'a Robot, &'a ElasticJoints, Vec<f64>, Vec<f64>, Vec<f64>);
    let cases: [Case; 2] =
        [(&one, &one_springs, vec![2.0], vec![0.2], vec![2.5]), (&r3, &r3_springs, r3_limits, q3.to_vec(), qd3.to_vec())];
    let settings = braking_settings();
    for (robot, springs, limits, q0, qd0) in cases {
        let warm = minimum_time_braking(robot, springs, &limits, &q0, &qd0, &q0, &settings).unwrap().braking_time().unwrap();
        let problem = BrakingOcpProblem::new(robot, springs, &limits, &q0, &qd0, &q0).unwrap();
        let cold = solve_braking(problem, &settings, &vec![vec![0.0; robot.dof()]; settings.intervals()], 0.2).unwrap();
        let t = cold.braking_time().unwrap_or_else(|e| panic!("{e} after {} iterations", cold.iterations));
        println!("{} joints: warm {warm:.6} s, cold {t:.6} s ({} iterations)", robot.dof(), cold.iterations);
        assert!((t - warm).abs() <= 1e-4 * warm, "{t} vs {warm}");
    }
}

/// Invalid input is an error, not a solve: springs given by energy only, a wrong length, a
/// non-positive motor limit.
#[test]
fn invalid_input_is_refused() {
    let robot = Robot::from_urdf_str(ONE_JOINT, &ChainOptions::default()).unwrap();
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[0.1]).unwrap();
    let settings = braking_settings();
    assert!(minimum_time_braking(&robot, &springs, &[2.0], &[0.0], &[1.0, 0.0], &[0.0], &settings).is_err());
    assert!(minimum_time_braking(&robot, &springs, &[0.0], &[0.0], &[1.0], &[0.0], &settings).is_err());
    assert!(minimum_time_braking(&robot, &springs, &[2.0], &[0.0], &[f64::NAN], &[0.0], &settings).is_err());
    let energy = ElasticJoints::from_energy(&robot, &[1.0]).unwrap();
    assert!(minimum_time_braking(&robot, &energy, &[2.0], &[0.0], &[1.0], &[0.0], &settings).is_err());
}

fn planar3r() -> Robot {
    Robot::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/planar3r.urdf"), &ChainOptions::default()).expect("URDF loads")
}

/// K = 500, φmax = 8°, D = β K with the fastest mode's damping ratio 0.1 at q0 (as
/// tests/braking_planar3r.rs).
fn springs(robot: &Robot, q0: &[f64]) -> ElasticJoints {
    let mut ws: Workspace = Workspace::new(robot);
    ws.update(robot, q0).unwrap();
    let mut dec = Decoupling::new(robot.dof());
    dec.compute(ws.mass_matrix(), &vec![500.0; robot.dof()]).unwrap();
    let m_min = dec.modal_inertia().iter().copied().fold(f64::INFINITY, f64::min);
    ElasticJoints::from_stiffness(robot, &[500.0], &[8f64.to_radians()])
        .unwrap()
        .with_damping(robot, &[2.0 * 0.1 * m_min.sqrt() * 500.0])
        .unwrap()
}

#[test]
fn planar_3r_minimum_time_is_a_lower_bound_on_the_controller() {
    let robot = planar3r();
    let limits = robot.motor_velocity_limits(None).unwrap();
    let sim = SimulationSettings { max_time: 3.0, record_trajectory: false, ..SimulationSettings::default() };
    // The last state's optimum runs along the deflection bound (max |φ|/φmax = 1).
    for (q0, qd0) in [([1.9, -1.2, -1.2], [0.5, -1.0, 1.0]), ([0.0, 0.4, -0.4], [-1.5, 1.5, 0.5]), ([1.0, 1.0, 1.0], [0.8, 0.8, 0.8])] {
        let springs = springs(&robot, &q0);
        let brake = simulate_braking(&robot, &springs, &limits, &q0, &qd0, &q0, &sim).unwrap();
        let t_controller = brake.braking_time.expect("the controller stops");
        let oc = minimum_time_braking(&robot, &springs, &limits, &q0, &qd0, &q0, &braking_settings()).unwrap();
        let t = oc.braking_time().unwrap_or_else(|e| panic!("{q0:?}: {e} after {} iterations", oc.iterations));
        let start: Vec<f64> = q0.iter().chain(&q0).chain(&qd0).copied().collect();
        let (speed, deflection, ratio) = resimulate(&robot, &springs, &start, &oc, 8);
        println!(
            "{q0:?} {qd0:?}: controller {t_controller:.4} s, OC {t:.5} s ({} iterations, {:.2} s); fine re-simulation |q̇| {speed:.1e}, |φ| {deflection:.1e}, max |φ|/φmax {ratio:.5}",
            oc.iterations, oc.seconds
        );
        assert!(t <= t_controller, "OC {t} > controller {t_controller}");
        assert!(speed <= sim.speed_tolerance && deflection <= sim.deflection_tolerance, "{speed} {deflection}");
        assert!(ratio <= 1.005, "{ratio}");
        for w in &oc.trajectory.w {
            for (v, l) in w.iter().zip(&limits) {
                assert!(v.abs() <= l * (1.0 + 1e-9), "|w| = {v} > {l}");
            }
        }
    }
}
