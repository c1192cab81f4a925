//! The known exact case of the optimal-control verifier (DESIGN.md §3): one undamped elastic joint
//! with a point mass m = 2 kg at a lever arm l = 0.5 m (link inertia I = m l² = 0.5 kg m²),
//! K = 500 Nm/rad, φmax = 8°, θ̇max = 2 rad/s. Its largest link speed, hand-derived: in the frame of
//! a motor at full speed θ̇max the link is an undamped oscillator whose energy is at most the
//! spring's U = ½ K φmax², so q̇max = θ̇max + √(2U/I) and the TCP speed l q̇max
//! = l θ̇max + √(2U/m) (= 1 + 2.2077 = 3.2077 m/s here).
//!
//! The objective's regularization lowers the optimum below the speed; this test uses R = 10⁻⁴ I
//! and ε = 10⁻⁵ (the paper's R = 0.1 I, ε = 10⁻³ would cost about ½ · 0.1 · 2² · 0.37 s ≈ 0.07 of objective,
//! enough to move the optimal speed by more than the 0.5 % tolerance), so that their effect (≈ R θ̇max² t_f / 2 ≈ 10⁻⁴)
//! is far below the tolerance.

use esg_core::ocp::{verify_direction, OcpSettings};
use esg_core::{ChainOptions, ElasticJoints, Robot, Sense};

mod common;
use common::ONE_JOINT_URDF as ONE_JOINT;

#[test]
fn one_undamped_joint_reaches_the_hand_derived_speed() {
    let robot = Robot::from_urdf_str(ONE_JOINT, &ChainOptions::default()).unwrap();
    let (k, phi, limit, m, l) = (500.0, 8f64.to_radians(), 2.0, 2.0, 0.5);
    let springs = ElasticJoints::from_stiffness(&robot, &[k], &[phi]).unwrap();
    let u_energy = 0.5 * k * phi * phi;
    let exact = l * limit + (2.0 * u_energy / m).sqrt();
    let settings = OcpSettings::builder().intervals(40).regularization(1e-4).time_weight(1e-5).max_time(2.0).build().unwrap();
    // At q = 0 the TCP moves along +y.
    let solution =
        verify_direction(&robot, &[0.0], &springs, &[limit], &"xy".parse().unwrap(), &[0.0, 1.0], Sense::Weak, &settings).unwrap();
    println!(
        "one joint: {:?}, {} iterations, {:.3} s, t_f = {:.4} s, speed {:.5} vs exact {exact:.5} m/s, max deflection {:.4} φmax, residuals {:?}",
        solution.status,
        solution.iterations,
        solution.seconds,
        solution.final_time,
        solution.speed_at_last_iterate(),
        solution.max_deflection_ratio,
        solution.residuals
    );
    let speed = solution.speed().expect("the one-joint problem converges");
    assert!((speed - exact).abs() <= 5e-3 * exact, "OC speed {speed} vs hand-derived {exact}");
    assert!(solution.max_deflection_ratio <= 1.0 + 1e-6);
}

/// Away from q = 0 the TCP tangent (−sin q, cos q) has components on both task axes, and the
/// terminal condition (I − uuᵀ) J_v q̇ = 0 is rounding error only: a row of ~10⁻¹⁷ that must not be
/// normalized into q̇(t_f) = 0 (it was, and the solve "converged" to a speed of 10⁻¹⁶ at t_f = 10 ms).
/// Same hand-derived speed as at q = 0; the reverse tangent too.
#[test]
fn the_tangent_away_from_zero_reaches_the_hand_derived_speed() {
    let robot = Robot::from_urdf_str(ONE_JOINT, &ChainOptions::default()).unwrap();
    let (k, phi, limit, m, l) = (500.0, 8f64.to_radians(), 2.0, 2.0, 0.5);
    let springs = ElasticJoints::from_stiffness(&robot, &[k], &[phi]).unwrap();
    let exact = l * limit + (2.0 * 0.5 * k * phi * phi / m).sqrt();
    let settings = OcpSettings::builder().intervals(20).regularization(1e-4).time_weight(1e-5).max_time(2.0).build().unwrap();
    let q = 0.3f64;
    for sign in [1.0, -1.0] {
        let u = [-sign * q.sin(), sign * q.cos()];
        let solution = verify_direction(&robot, &[q], &springs, &[limit], &"xy".parse().unwrap(), &u, Sense::Weak, &settings).unwrap();
        let speed = solution.speed().expect("the one-joint problem converges");
        assert!((speed - exact).abs() <= 5e-3 * exact, "direction {u:?}: OC speed {speed} vs hand-derived {exact}");
    }
}

/// The second NLP method, the interior-point one with the exact Hessian
/// (`NlpMethod::InteriorPoint`, `OcpHessian::Exact`), reaches the same hand-derived speed: an
/// optimum found by an algorithm that shares only the transcription with the SQP method.
#[test]
fn the_interior_point_method_reaches_the_hand_derived_speed() {
    use esg_core::ocp::{NlpMethod, OcpHessian};
    let robot = Robot::from_urdf_str(ONE_JOINT, &ChainOptions::default()).unwrap();
    let (k, phi, limit, m, l) = (500.0, 8f64.to_radians(), 2.0, 2.0, 0.5);
    let springs = ElasticJoints::from_stiffness(&robot, &[k], &[phi]).unwrap();
    let exact = l * limit + (2.0 * 0.5 * k * phi * phi / m).sqrt();
    let settings = OcpSettings::builder()
        .intervals(40)
        .regularization(1e-4)
        .time_weight(1e-5)
        .max_time(2.0)
        .hessian(OcpHessian::Exact)
        .nlp_method(NlpMethod::InteriorPoint)
        .build()
        .unwrap();
    let solution =
        verify_direction(&robot, &[0.0], &springs, &[limit], &"xy".parse().unwrap(), &[0.0, 1.0], Sense::Weak, &settings).unwrap();
    println!(
        "one joint, interior point: {:?}, {} iterations, {:.3} s, speed {:.5} vs exact {exact:.5} m/s",
        solution.status,
        solution.iterations,
        solution.seconds,
        solution.speed_at_last_iterate()
    );
    let speed = solution.speed().expect("the one-joint problem converges with the interior-point method");
    assert!((speed - exact).abs() <= 5e-3 * exact, "OC speed {speed} vs hand-derived {exact}");
    assert!(solution.max_deflection_ratio <= 1.0 + 1e-6);
}
