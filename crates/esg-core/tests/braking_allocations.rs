//! One control step of the n-DOF braking controller (paper 001 Sec. IV) makes no heap allocation after
//! `BrakingController::new`. Reference: dhat's counting global allocator (this binary has this one test;
//! the harness's own thread can still allocate now and then, hence the three passes below).

use esg_core::control::BrakingController;
use esg_core::{ChainOptions, ElasticJoints, Robot};

#[global_allocator]
static ALLOCATOR: dhat::Alloc = dhat::Alloc;

#[test]
fn braking_step_makes_no_allocation() {
    let robot = Robot::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/arm7.urdf"), &ChainOptions::default()).unwrap();
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap().with_damping(&robot, &[5.0]).unwrap();
    let limits = robot.motor_velocity_limits(None).unwrap();
    let mut controller = BrakingController::new(&robot, &springs, &limits, 1e-3).unwrap();
    let _profiler = dhat::Profiler::builder().testing().build();
    // Three identical passes: the steps are deterministic, so an allocating step would allocate in every
    // pass, while a block of another thread (the harness's) lands in one pass at most.
    let mut passes = Vec::new();
    let mut checksum = 0.0;
    for _ in 0..3 {
        let mut in_steps = 0;
        for k in 0..200 {
            let s = k as f64 * 0.01;
            let q = [0.3 + s, -0.4, 0.5, -1.0 + s, 0.2, 1.0, -0.3];
            let qd = [0.3, -0.4 + s, 0.5, 0.6, -0.5, 0.4, 0.8];
            let theta = [0.31 + s, -0.41, 0.49, -0.99 + s, 0.21, 1.0, -0.3];
            let b0 = dhat::HeapStats::get().total_blocks;
            checksum += controller.step(&robot, &q, &qd, &theta).unwrap()[0];
            in_steps += dhat::HeapStats::get().total_blocks - b0;
        }
        passes.push(in_steps);
    }
    assert!(checksum.is_finite());
    // Counted around each call only: the harness itself may allocate between calls.
    assert_eq!(passes.iter().min(), Some(&0), "heap blocks in 200 control steps, per pass: {passes:?}");
}
