//! What the optimal-control verifier does with problems its transcription or its tolerances do not
//! resolve: it says so instead of giving a number.
//!
//! - The planar 3R of paper 000 with links of half a millimetre (inertias and stiffness times 2⁻²⁰) and
//!   the weights of the metre robot (R = 0.1, ε = 10⁻³, in SI units): the control effort ∫ ½ wᵀRw dt
//!   ≈ 0.2 outweighs its speeds of 5·10⁻³ m/s, so the weighted optimum stands nearly still, 10⁵× below
//!   the rigid robot's TMP speed, which the elastic robot can reach too (its motors at a TMP vertex,
//!   the links following). `verify_directions` withholds a converged speed below the rigid TMP speed
//!   of its direction (reference: the TMP set of the same analysis). (The case that first showed the
//!   defect, motor limits of 10⁻³ rad/s, was the SQP's absolute tolerances; the NLP is now scaled
//!   and that case converges at 14× the rigid speed.)
//! - Springs of 10¹⁰ Nm/rad on a one-joint robot (M = 0.5 kg m²): the vibration period
//!   2π √(M/K) = 4.4·10⁻⁵ s (hand formula) is shorter than RK4 can step over with the transcription's
//!   sub-steps (4.2·10⁻⁵ s at the shortest t_f), the initial guess diverged and the error said "the
//!   mass matrix is not positive definite" (of the diverged state; so did the planar 3R with 10⁹ Nm/rad
//!   from the command line); now it names the period and the step.

mod common;

use common::*;
use esg_core::ocp::{verify_direction, verify_directions, OcpSettings};
use esg_core::{AnalysisOptions, ElasticJoints, Error, Hypothesis, Method, Robot, Sense, VelocityAnalysis};

#[test]
fn a_speed_below_the_rigid_speed_is_withheld() {
    let text = std::fs::read_to_string(data_path("planar3r.urdf")).unwrap();
    let small = text.replace("xyz=\"0.5 0 0\"", &format!("xyz=\"{} 0 0\"", 0.5 / 1024.0));
    let robot = Robot::from_urdf_str(&small, &esg_core::ChainOptions::default()).unwrap();
    let q = deg(&[110.0, -70.0, -70.0]);
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0 / 1024f64.powi(2)], &[8f64.to_radians()]).unwrap();
    let options = AnalysisOptions::builder().springs(springs).axes("xy".parse().unwrap()).build();
    let analysis = VelocityAnalysis::new(&robot, &q, &options).unwrap();
    let u = vec![1.0, 0.0];
    let report =
        verify_directions(&analysis, &[Sense::Strong], std::slice::from_ref(&u), &[Hypothesis::H2c], &OcpSettings::default(), &|| {})
            .unwrap();
    let solution = &report.solves(Sense::Strong).unwrap()[0];
    let rigid = analysis.velocity_set(Hypothesis::Tmp, Sense::Strong).unwrap().radial_speed(&u, Method::Geometric).unwrap();
    println!(
        "{:?} after {} iterations: last-iterate speed {:.3e} m/s, rigid TMP {rigid:.3e} m/s",
        solution.status,
        solution.iterations,
        solution.speed_at_last_iterate()
    );
    assert_eq!(solution.rigid_speed, Some(rigid));
    assert!(solution.is_converged() && solution.speed_at_last_iterate() < rigid, "the case no longer shows the defect");
    assert!(solution.is_below_rigid() && !solution.has_speed());
    assert_eq!(solution.status_name(), "below_rigid");
    assert!(matches!(solution.speed(), Err(Error::BelowRigidSpeed { .. })), "{:?}", solution.speed());
    let mape = report.mape_of(Sense::Strong, Hypothesis::H2c).unwrap();
    assert_eq!((mape.directions, mape.percent), (0, None), "a withheld speed must not enter the MAPE");
}

#[test]
fn springs_too_stiff_for_the_transcription_name_their_period() {
    let robot = Robot::from_urdf_str(ONE_JOINT_URDF, &esg_core::ChainOptions::default()).unwrap();
    let (k, m) = (1e10, 0.5);
    let springs = ElasticJoints::from_stiffness(&robot, &[k], &[8f64.to_radians()]).unwrap();
    let result =
        verify_direction(&robot, &[0.0], &springs, &[2.0], &"xy".parse().unwrap(), &[0.0, 1.0], Sense::Weak, &OcpSettings::default());
    let Err(Error::UnresolvedVibration { period, step }) = result else { panic!("{result:?}") };
    let hand = 2.0 * std::f64::consts::PI * (m / k).sqrt();
    assert_close(period, hand, 1e-9, 0.0, "the fastest period against 2π √(M/K)");
    assert!(2.0 * std::f64::consts::PI / period * step > 2.8, "RK4 is stable for ω h ≤ 2.8: period {period}, step {step}");
}
