#![allow(missing_docs)] // criterion_group! generates an undocumented function
//! Criterion benchmark: one control step of the n-DOF braking controller of paper 001 Sec. IV on the
//! 7-DOF arm (data/arm7.urdf; K = 500 Nm/rad, φmax = 8°, the URDF's motor limits): M(q), the
//! K-orthonormal decoupling, Algorithm 1's boxes, seven 1-DOF sampled braking laws and θ̇ = Q u_Q.
//! Goal: ≤ 20 µs (well inside a 1 kHz control cycle).

use criterion::{criterion_group, criterion_main, Criterion};
use esg_core::control::BrakingController;
use esg_core::{ChainOptions, ElasticJoints, Robot};
use std::hint::black_box;

fn braking_step(c: &mut Criterion) {
    let robot = Robot::from_urdf_file(format!("{}/../../data/arm7.urdf", env!("CARGO_MANIFEST_DIR")), &ChainOptions::default())
        .expect("shipped URDF loads");
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap().with_damping(&robot, &[5.0]).unwrap();
    let limits = robot.motor_velocity_limits(None).unwrap();
    let mut controller = BrakingController::new(&robot, &springs, &limits, 1e-3).unwrap();
    let q = [0.3, -0.4, 0.5, -1.0, 0.2, 1.0, -0.3];
    let qd = [0.3, -0.4, 0.5, 0.6, -0.5, 0.4, 0.8];
    let theta = [0.31, -0.41, 0.49, -0.99, 0.21, 1.0, -0.3];
    c.bench_function("arm7: one braking control step (M, decoupling, Algorithm 1, 7 sampled 1-DOF laws)", |b| {
        b.iter(|| black_box(controller.step(&robot, black_box(&q), black_box(&qd), black_box(&theta)).unwrap()[0]))
    });
}

criterion_group!(benches, braking_step);
criterion_main!(benches);
