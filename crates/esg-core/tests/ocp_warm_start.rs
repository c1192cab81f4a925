//! Warm starts of the optimal-control verifier from a neighbouring direction's solution, on the
//! paper's planar 3R (K = 500 Nm/rad, φmax = 8°, θ̇max = 2 rad/s, q = [110, −70, −70]°, axes xy,
//! weak sense). Reference: the cold solve of the same problem — both must converge; the warm
//! solve's speed may differ only by landing on another local optimum, which is printed (the
//! problem is non-convex), and its iterations are printed beside the cold solve's.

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
    let (a, b) = (40f64.to_radians(), 44f64.to_radians());
    let first = OcpProblem::new(&robot, &q, &springs, &[2.0; 3], &axes, &[a.cos(), a.sin()], Sense::Weak).unwrap();
    let second = first.with_direction(&[b.cos(), b.sin()]).unwrap();
    let neighbour = esg_core::ocp::solve::solve(first, &settings, None).unwrap();
    assert!(neighbour.is_converged(), "{:?}", neighbour.status);
    let cold = esg_core::ocp::solve::solve(second.clone(), &settings, None).unwrap();
    let warm = verify_direction_warm(second, &settings, &neighbour).unwrap();
    println!(
        "44° cold: {} iterations {:.2} s, {:.4} m/s; warm from 40°: {} iterations {:.2} s, {:.4} m/s",
        cold.iterations,
        cold.seconds,
        cold.speed_at_last_iterate(),
        warm.iterations,
        warm.seconds,
        warm.speed_at_last_iterate()
    );
    assert!(cold.is_converged() && warm.is_converged(), "cold {:?}, warm {:?}", cold.status, warm.status);
    assert!(warm.iterations <= cold.iterations + 5, "warm {} vs cold {}", warm.iterations, cold.iterations);
}
