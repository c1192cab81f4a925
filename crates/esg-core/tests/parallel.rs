//! With the `parallel` feature, `max_speeds` and `path_speed_limits` run on rayon's threads; their
//! results must equal, bit for bit, the same calls inside a one-thread pool (the serial order).

mod common;

use common::*;
use esg_core::{max_speeds, path_speed_limits, AnalysisOptions, ElasticJoints, Hypothesis, Method, Sense, VelocityAnalysis};

fn serially<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(f)
}

fn in_parallel<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new().num_threads(4).build().unwrap().install(f)
}

#[test]
fn max_speeds_are_bit_identical() {
    let robot = arm7();
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let options = AnalysisOptions::builder().springs(springs).build();
    let analysis = VelocityAnalysis::new(&robot, &[0.3, -0.6, 0.2, 0.9, -0.4, 1.2, 0.5], &options).unwrap();
    let dirs = esg_core::directions(3, 64).unwrap();
    let run = || max_speeds(&analysis, &Hypothesis::ALL, &Sense::ALL, &dirs, Method::Geometric).unwrap();
    let (a, b) = (serially(run), in_parallel(run));
    assert_eq!(a, b);
    assert_eq!(a.speeds.iter().map(|(_, sets)| sets.len()).sum::<usize>(), 13);
}

#[test]
fn path_speed_limits_are_bit_identical() {
    let robot = arm7();
    let springs = ElasticJoints::from_energy(&robot, &[3.0]).unwrap();
    let options = AnalysisOptions::builder().springs(springs).build();
    let mut rng = SeededRng::new(9);
    let start = rng.vec(7, -1.5, 1.5);
    let step = rng.vec(7, -0.01, 0.01);
    let path: Vec<Vec<f64>> = (0..300).map(|k| start.iter().zip(&step).map(|(a, d)| a + d * k as f64).collect()).collect();
    let run =
        || path_speed_limits(&robot, &path, &options, &[Hypothesis::Tmp, Hypothesis::H2c, Hypothesis::H2cSimple], &Sense::ALL).unwrap();
    let (a, b) = (serially(run), in_parallel(run));
    assert_eq!(a, b);
    assert_eq!(a.len(), 300);
}
