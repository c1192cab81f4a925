//! Warm starts of the optimal-control verifier from a neighbouring direction's solution, on the
//! paper's planar 3R (K = 500 Nm/rad, φmax = 8°, θ̇max = 2 rad/s, q = [110, −70, −70]°, axes xy,
//! weak sense). The warm solve at 46° from the cold solution at 45° must converge, in fewer SQP
//! iterations than that cold solve took (the cost of a cold solve nearby). `ESG_OCP_LONG=1` also
//! solves 46° cold, the direct reference (prints both; the speeds may differ by landing on another
//! local optimum — the problem is non-convex). Measured (release): 45° cold 25 iterations; 46° warm
//! 5 iterations, 46° cold 23. A farther neighbour need not help: 49° warm from 45° took 48
//! iterations and landed on another branch (4.446 against 4.365 m/s).

mod common;

use esg_core::ocp::{verify_direction_warm, OcpProblem, OcpSettings};
use esg_core::{ElasticJoints, Sense};

#[test]
fn warm_start_from_the_neighbouring_direction() {
    let robot = common::planar3r();
    let q = common::deg(&[110.0, -70.0, -70.0]);
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let axes = "xy".parse().unwrap();
    let settings = OcpSettings::default();
    let (a, b) = (45f64.to_radians(), 46f64.to_radians());
    let first = OcpProblem::new(&robot, &q, &springs, &[2.0; 3], &axes, &[a.cos(), a.sin()], Sense::Weak).unwrap();
    let second = first.with_direction(&[b.cos(), b.sin()]).unwrap();
    let neighbour = esg_core::ocp::solve::solve(first, &settings, None).unwrap();
    assert!(neighbour.is_converged(), "{:?}", neighbour.status);
    let warm = verify_direction_warm(second.clone(), &settings, &neighbour).unwrap();
    println!(
        "45° cold: {} iterations {:.2} s, {:.4} m/s; 46° warm from 45°: {} iterations {:.2} s, {:.4} m/s",
        neighbour.iterations,
        neighbour.seconds,
        neighbour.speed_at_last_iterate(),
        warm.iterations,
        warm.seconds,
        warm.speed_at_last_iterate()
    );
    assert!(warm.is_converged(), "warm {:?}", warm.status);
    assert!(warm.iterations < neighbour.iterations, "warm {} vs cold neighbour {}", warm.iterations, neighbour.iterations);
    if std::env::var("ESG_OCP_LONG").is_ok() {
        let cold = esg_core::ocp::solve::solve(second, &settings, None).unwrap();
        println!(
            "46° cold: {:?}, {} iterations {:.2} s, {:.4} m/s",
            cold.status,
            cold.iterations,
            cold.seconds,
            cold.speed_at_last_iterate()
        );
        assert!(cold.is_converged());
    }
}

/// The types the CLI and the Python binding will move between threads (one direction per rayon
/// task) are `Send` (and the shared inputs `Sync`): checked at compile time.
#[test]
fn types_cross_threads() {
    fn send<T: Send>() {}
    fn sync<T: Sync>() {}
    send::<esg_core::ocp::OcpSolution>();
    send::<esg_core::ocp::ShootingNlp>();
    send::<OcpProblem>();
    sync::<OcpProblem>();
    sync::<OcpSettings>();
}
