#![allow(missing_docs)] // criterion_group! generates an undocumented function
//! Criterion benchmarks: the paper's 3R workload (every hypothesis, both senses, 100 directions, three
//! configurations — 1.1 s in MATLAB according to paper 000), the exact cone program as the in-run peer,
//! and M(q), J(q) on the 7-DOF arm.

use criterion::{criterion_group, criterion_main, Criterion};
use esg_core::{directions, max_speeds, ChainOptions, ElasticJoints, Hypothesis, Method, Robot, Sense, TaskAxes, VelocityAnalysis};
use std::hint::black_box;

fn data(name: &str) -> Robot {
    Robot::from_urdf_file(format!("{}/../../data/{name}", env!("CARGO_MANIFEST_DIR")), &ChainOptions::default()).expect("shipped URDF loads")
}

fn paper_configurations() -> Vec<Vec<f64>> {
    [[140.0, -100.0, -100.0], [110.0, -70.0, -70.0], [70.0, 30.0, 30.0]]
        .iter()
        .map(|q: &[f64; 3]| q.iter().map(|d| d.to_radians()).collect())
        .collect()
}

fn planar_workload(c: &mut Criterion) {
    let robot = data("planar3r.urdf");
    let springs = ElasticJoints::from_energy(&robot, &[2.0]).unwrap();
    let dirs = directions(2, 100).unwrap();
    let axes: TaskAxes = "xy".parse().unwrap();
    let configs = paper_configurations();
    c.bench_function("planar3r: all sets, both senses, 100 directions, 3 configurations (geometric)", |b| {
        b.iter(|| {
            for q in &configs {
                let analysis = VelocityAnalysis::new(&robot, q, None, Some(springs.clone()), axes.clone()).unwrap();
                black_box(max_speeds(&analysis, &Hypothesis::ALL, &Sense::ALL, &dirs, Method::Geometric).unwrap());
            }
        })
    });
    // The peer: the same radial values from the exact cone program, one direction per set.
    let analysis = VelocityAnalysis::new(&robot, &configs[1], None, Some(springs.clone()), axes.clone()).unwrap();
    for (h, sense) in [(Hypothesis::H2c, Sense::Strong), (Hypothesis::Tmp, Sense::Weak)] {
        let set = analysis.velocity_set(h, sense).unwrap();
        c.bench_function(&format!("planar3r {h} {sense}: one radial speed, geometric"), |b| {
            b.iter(|| black_box(set.radial_speed(black_box(&[0.6, 0.8]), Method::Geometric).unwrap()))
        });
        c.bench_function(&format!("planar3r {h} {sense}: one radial speed, exact (Clarabel)"), |b| {
            b.iter(|| black_box(set.radial_speed(black_box(&[0.6, 0.8]), Method::Exact).unwrap()))
        });
    }
}

fn arm_dynamics(c: &mut Criterion) {
    let robot = data("arm7.urdf");
    let q = [0.3, -0.5, 0.8, -1.2, 0.4, 0.9, -0.2];
    c.bench_function("arm7: mass matrix M(q) (CRBA)", |b| b.iter(|| black_box(robot.mass_matrix(black_box(&q)))));
    c.bench_function("arm7: Jacobian J(q)", |b| b.iter(|| black_box(robot.jacobian(black_box(&q)))));
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let dirs = directions(3, 100).unwrap();
    c.bench_function("arm7: all sets, both senses, 100 directions (geometric)", |b| {
        b.iter(|| {
            let analysis = VelocityAnalysis::new(&robot, &q, None, Some(springs.clone()), TaskAxes::xyz()).unwrap();
            black_box(max_speeds(&analysis, &Hypothesis::ALL, &Sense::ALL, &dirs, Method::Geometric).unwrap())
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default();
    targets = planar_workload, arm_dynamics
}
criterion_main!(benches);
