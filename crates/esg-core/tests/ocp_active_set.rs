//! The optimal-control verifier with its QPs tried on the predicted active set (the default,
//! `OcpSettingsBuilder::qp_active_set_tries(6)`, by the dual active-set method) against Clarabel
//! alone (`qp_active_set_tries(0)`) and against the repair method's tries
//! (`qp_active_set_method(ActiveSetMethod::Repair)`),
//! on the paper's planar 3R at [110, −70, −70]° (K = 500 Nm/rad, φmax = 8°, θ̇max = 2 rad/s), 90°,
//! both senses. The reference is the same verifier whose every QP is Clarabel's: an accepted
//! active-set answer meets the QP's optimality conditions at Clarabel's tolerance
//! (`tests/optim_qp_active_set.rs`), so the SQP must reach the same optimum, to the solve's own
//! accuracy, while answering some QPs without Clarabel and factoring fewer KKT matrices in all. That
//! accuracy is 10⁻⁵ relative in speed: each solve stops at the first iterate that meets the KKT
//! tolerances (the SQP's feasibility projection, `optim::sqp`), and two iterate sequences that part
//! at Clarabel's tolerance stop at two such points of the same optimum (in the weak sense here
//! 1.4·10⁻⁶ apart; before the projection, when both crept on to the feasibility tolerance, within
//! 10⁻⁶).

mod common;

use esg_core::ocp::{verify_direction, OcpSettings};
use esg_core::optim::ActiveSetMethod;
use esg_core::{ElasticJoints, Sense};

#[test]
fn active_set_answers_leave_the_optimum_and_save_factorizations() {
    let robot = common::planar3r();
    let q = common::deg(&[110.0, -70.0, -70.0]);
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let axes: esg_core::TaskAxes = "xy".parse().unwrap();
    let with = OcpSettings::default();
    let without = OcpSettings::builder().qp_active_set_tries(0).build().unwrap();
    let repair = OcpSettings::builder().qp_active_set_method(ActiveSetMethod::Repair).build().unwrap();
    for sense in Sense::ALL {
        let solve =
            |settings: &OcpSettings| verify_direction(&robot, &q, &springs, &[2.0; 3], &axes, &[0.0, 1.0], sense, settings).unwrap();
        let (a, b, c) = (solve(&with), solve(&without), solve(&repair));
        let (speed_a, speed_b, speed_c) = (a.speed().unwrap(), b.speed().unwrap(), c.speed().unwrap());
        assert!((speed_a - speed_b).abs() <= 1e-5 * speed_b, "{sense:?}: {speed_a} with active-set tries, {speed_b} without");
        assert!((speed_c - speed_b).abs() <= 1e-5 * speed_b, "{sense:?}: {speed_c} with the repair method's tries, {speed_b} without");
        // The dual method answers at least as many QPs as the repair method, with fewer factorizations.
        assert!(a.counts.qp_active_set_solves >= c.counts.qp_active_set_solves, "{sense:?}: {:?} against {:?}", a.counts, c.counts);
        assert!(a.counts.qp_iterations < c.counts.qp_iterations, "{sense:?}: {:?} against {:?}", a.counts, c.counts);
        assert_eq!(b.counts.qp_active_set_solves, 0, "{sense:?}: {:?}", b.counts);
        assert!(2 * a.counts.qp_active_set_solves >= a.counts.qp_solves, "{sense:?}: fewer than half the QPs answered, {:?}", a.counts);
        assert!(a.counts.qp_iterations < b.counts.qp_iterations, "{sense:?}: {:?} against {:?}", a.counts, b.counts);
        println!(
            "{sense:?}: {speed_a:.9} / {speed_b:.9} m/s, SQP iterations {} / {}, QPs answered on the active set {} of {} (repair: {} of {}), \
             factorizations {} / {} (repair: {})",
            a.iterations,
            b.iterations,
            a.counts.qp_active_set_solves,
            a.counts.qp_solves,
            c.counts.qp_active_set_solves,
            c.counts.qp_solves,
            a.counts.qp_iterations,
            b.counts.qp_iterations,
            c.counts.qp_iterations
        );
    }
}
