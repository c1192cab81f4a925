#![allow(missing_docs)] // criterion_group! generates an undocumented function
//! Criterion benchmark: the derivatives `esg verify` evaluates on every shooting interval of every
//! SQP iteration (`esg_core::ocp::ElasticDynamics`), on the paper's 3R and the 7-DOF arm
//! (data/): the RK4 interval map with its first derivatives (6 sub-steps, forward mode through the
//! stage Jacobians) and the weighted Hessian of the interval's explicit-Euler model (the SQP's
//! default quadratic model). A solve of the 3R evaluates 40 of each per iteration.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use esg_core::ocp::ElasticDynamics;
use esg_core::{ChainOptions, Robot};

fn derivatives(c: &mut Criterion) {
    for (file, q) in [("planar3r.urdf", vec![1.9, -1.2, -1.2]), ("arm7.urdf", vec![0.3, 0.6, -0.2, -1.2, 0.4, 0.8, 0.1])] {
        let urdf = format!("{}/../../data/{file}", env!("CARGO_MANIFEST_DIR"));
        let robot = Arc::new(Robot::from_urdf_file(&urdf, &ChainOptions::default()).expect("shipped URDF loads"));
        let n = robot.dof();
        let mut dynamics = ElasticDynamics::new(robot, &vec![500.0; n], &vec![0.0; n]).unwrap();
        let x: Vec<f64> = q.iter().map(|v| v + 0.03).chain(q.iter().copied()).chain((0..n).map(|i| 0.2 * i as f64 - 0.5)).collect();
        let w: Vec<f64> = (0..n).map(|i| 1.0 - 0.3 * i as f64).collect();
        let weights: Vec<f64> = (0..3 * n).map(|a| 0.4 - 0.05 * a as f64).collect();
        let mut group = c.benchmark_group(format!("elastic dynamics, {file}"));
        group.bench_function("interval map and first derivatives (6 RK4 steps)", |b| {
            b.iter(|| black_box(dynamics.sensitivities(black_box(&x), &w, 0.8, 40, 6).unwrap().d_end[(0, 0)]))
        });
        group.bench_function("weighted Euler-model Hessian", |b| {
            b.iter(|| black_box(dynamics.weighted_euler_hessian(black_box(&x), &w, 0.8, 40, &weights).unwrap()[(0, 0)]))
        });
        group.finish();
    }
}

criterion_group!(benches, derivatives);
criterion_main!(benches);
