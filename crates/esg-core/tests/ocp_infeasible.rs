//! Deliberately infeasible optimal-control problems end with a non-converged status and no speed.
//!
//! The problem as the paper states it is always feasible (staying at rest, w = 0, meets every
//! condition with speed 0), so infeasibility needs a demand: a terminal speed v_min
//! (`OcpSettings::min_speed`) above what the robot can reach. References: for the one-joint robot
//! (m = 2 kg at l = 0.5 m, K = 500 Nm/rad, φmax = 8°, θ̇max = 2 rad/s) the hand-derived largest
//! speed l θ̇max + √(2U/m) = 1 + 2.208 = 3.21 m/s (DESIGN.md §3; `ocp_one_joint.rs`), so 6 m/s is
//! out of reach; and within T_max = 0.02 s the link cannot gain more than l · (K φmax / I) · T_max
//! = 0.5 · 139.6 rad/s² · 0.02 s = 1.40 m/s (|q̈| = K|θ − q|/I ≤ K φmax/I at all times), so
//! 1.5 m/s is out of reach too.

use esg_core::ocp::{verify_direction, OcpSettings};
use esg_core::optim::SqpSettings;
use esg_core::{ChainOptions, ElasticJoints, Error, Robot, Sense};

mod common;
use common::ONE_JOINT_URDF as ONE_JOINT;

fn solve(min_speed: f64, max_time: f64) -> esg_core::ocp::OcpSolution {
    let robot = Robot::from_urdf_str(ONE_JOINT, &ChainOptions::default()).unwrap();
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let sqp = SqpSettings::builder().tolerance(1e-6).max_iterations(60).build().unwrap();
    let settings = OcpSettings::builder().intervals(20).min_time(0.005).max_time(max_time).min_speed(min_speed).sqp(sqp).build().unwrap();
    verify_direction(&robot, &[0.0], &springs, &[2.0], &"xy".parse().unwrap(), &[0.0, 1.0], Sense::Weak, &settings).unwrap()
}

fn check_withheld(solution: &esg_core::ocp::OcpSolution, what: &str) {
    println!(
        "{what}: {:?} after {} iterations, {:.2} s, feasibility {:.3e}, last-iterate speed {:.3}",
        solution.status,
        solution.iterations,
        solution.seconds,
        solution.residuals.feasibility,
        solution.speed_at_last_iterate()
    );
    assert!(!solution.is_converged(), "{what}: an infeasible problem reported as converged");
    assert!(matches!(solution.speed(), Err(Error::NotConverged { .. })), "{what}: a speed was given");
}

#[test]
fn unreachable_speed_is_infeasible() {
    check_withheld(&solve(6.0, 2.0), "v_min = 6 m/s");
}

#[test]
fn too_short_a_time_is_infeasible() {
    check_withheld(&solve(1.5, 0.02), "v_min = 1.5 m/s with T_max = 0.02 s");
}

/// The same problem with a reachable demand converges (the infeasibility above is the demand's).
#[test]
fn reachable_speed_is_feasible() {
    let solution = solve(3.0, 2.0);
    assert!(solution.speed().unwrap() >= 3.0 - 1e-6);
}
