//! With the `parallel` feature, `max_speeds`, `path_speed_limits` and the optimal-control solves
//! (their shooting intervals: integration, sensitivities, Hessian blocks) run on rayon's threads;
//! their results must equal, bit for bit, the same calls inside a one-thread pool (the serial order).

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

/// One optimal-control solve of the paper's 3R ([110, −70, −70]°, K = 500 Nm/rad, φmax = 8°,
/// θ̇max = 2 rad/s, 10 intervals, at most 12 SQP iterations: converged or not, the iterates of 12
/// iterations must agree), compared as its serde JSON with the wall-clock figures zeroed: every
/// float of the solution, the trajectory and the warm-start data.
#[test]
fn an_optimal_control_solve_is_bit_identical() {
    use esg_core::ocp::{verify_direction, OcpSettings};
    let robot = planar3r();
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let settings = OcpSettings::builder().intervals(10).max_iterations(12).build().unwrap();
    let q = deg(&[110.0, -70.0, -70.0]);
    let run = || {
        let mut s = verify_direction(&robot, &q, &springs, &[2.0; 3], &"xy".parse().unwrap(), &[0.0, 1.0], Sense::Weak, &settings).unwrap();
        s.seconds = 0.0;
        s.evaluation_seconds = 0.0;
        serde_json::to_string(&s).unwrap()
    };
    let (a, b) = (serially(run), in_parallel(run));
    assert_eq!(a, b);
}
