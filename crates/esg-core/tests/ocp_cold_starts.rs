//! The cold pass of the direction sweep ([`OcpSettings::cold_starts`]) on the one-joint robot of the
//! optimal-control tests (K = 500 Nm/rad, φmax = 8°, θ̇max = 2 rad/s, weak sense, three directions:
//! ±y, along which the TCP moves, and (0.6, 0.8) between them, along which it cannot — its optimum is
//! standing still, the objective ε t_f at the shortest time):
//! it adds one solve per direction and sense (counted through the progress callback: 3 × 3 against
//! 2 × 3; none for two directions, whose two chains already start one each cold — the assertion that
//! fails if the pass is not run), and the solve kept per direction is the best of a superset of
//! candidates — the same deterministic chains and a cold solve of every direction — so its objective
//! is at most the one kept without the cold pass (fails if the best is not kept) and at most that of a
//! cold solve of the direction alone (`verify_direction`). On this robot the three solves of a
//! direction reach the same optimum, so the last two assertions check the keeping, not that the cold
//! pass finds better optima: that is the arm7 measurement of the README (too long for a test).

mod common;

use std::sync::atomic::{AtomicUsize, Ordering};

use esg_core::ocp::{solves_per_direction, verify_direction, verify_directions, OcpSettings};
use esg_core::{AnalysisOptions, ChainOptions, ElasticJoints, Hypothesis, Robot, Sense, VelocityAnalysis};

#[test]
fn the_cold_pass_adds_a_solve_per_direction_and_keeps_the_best() {
    let robot = Robot::from_urdf_str(common::ONE_JOINT_URDF, &ChainOptions::default()).unwrap();
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let axes: esg_core::TaskAxes = "xy".parse().unwrap();
    let options = AnalysisOptions::builder().springs(springs.clone()).axes(axes.clone()).build();
    let analysis = VelocityAnalysis::new(&robot, &[0.0], &options).unwrap();
    let directions = vec![vec![0.0, 1.0], vec![0.6, 0.8], vec![0.0, -1.0]];
    let base = OcpSettings::builder().intervals(20).build().unwrap();
    let cold = OcpSettings::builder().intervals(20).cold_starts(true).build().unwrap();
    assert_eq!((solves_per_direction(3, &base), solves_per_direction(3, &cold)), (2, 3));
    assert_eq!((solves_per_direction(2, &cold), solves_per_direction(1, &cold)), (2, 1), "no cold pass where the chains start cold");

    let run = |settings: &OcpSettings| {
        let calls = AtomicUsize::new(0);
        let report = verify_directions(&analysis, &[Sense::Weak], &directions, &[Hypothesis::Tmp], settings, &|| {
            calls.fetch_add(1, Ordering::Relaxed);
        })
        .unwrap();
        (report, calls.into_inner())
    };
    let (without, calls_without) = run(&base);
    let (with, calls_with) = run(&cold);
    assert_eq!((calls_without, calls_with), (2 * directions.len(), 3 * directions.len()));
    let (without, with) = (without.solves(Sense::Weak).unwrap(), with.solves(Sense::Weak).unwrap());
    for (k, u) in directions.iter().enumerate() {
        let alone = verify_direction(&robot, &[0.0], &springs, &[2.0], &axes, u, Sense::Weak, &cold).unwrap();
        assert!(with[k].is_converged() && without[k].is_converged() && alone.is_converged(), "direction {k}");
        println!(
            "direction {k}: objective {:.9} (cold pass), {:.9} (chains only), {:.9} (cold alone)",
            with[k].objective, without[k].objective, alone.objective
        );
        assert!(with[k].objective <= without[k].objective, "direction {k}: the kept solve got worse with more candidates");
        assert!(with[k].objective <= alone.objective, "direction {k}: the cold solve of the direction was not among the candidates");
    }
}
