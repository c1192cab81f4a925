//! The braking simulation's plant integration (RK4 with step-doubling error control,
//! `control/simulation.rs`) against a hand-derived solution, whatever the control period.
//!
//! One joint (`common::ONE_JOINT_URDF`, a 2 kg point mass at 0.5 m: M = 0.5 kg m²; K = 500 Nm/rad,
//! so ω = 31.6 rad/s and a period of 0.199 s; damping ratio D = 0.1) with the motor held still:
//! φ = θ − q obeys
//! φ̈ + 2Dω φ̇ + ω² φ = 0, so φ(t) = e^{−Dωt} (φ₀ cos ω_d t + (φ̇₀ + Dω φ₀)/ω_d sin ω_d t) with
//! ω_d = ω √(1 − D²) and φ̇₀ = −q̇₀, q̇ = −φ̇ and q = θ − φ. Measured: within 9.5e-11 for control
//! periods of 1 ms, 50 ms and 0.5 s (asserted: 1e-8). With a fixed 4 RK4 steps per period (the code
//! before; the same as this code with an infinite tolerance) the 1 ms period was as close, the 50 ms
//! one 4.2e-5 off and the 0.5 s one diverged (1.3e5 off after 1 s: ω h = 4 is beyond RK4's stability
//! bound 2.8).

mod common;

use esg_core::control::{simulate_holding, SimulationSettings};
use esg_core::error::{NumericalMethod, SolverStatus};
use esg_core::{ChainOptions, ElasticJoints, Error, Robot};

#[test]
fn a_held_joint_follows_its_damped_oscillation_for_any_control_period() {
    let robot = Robot::from_urdf_str(common::ONE_JOINT_URDF, &ChainOptions::default()).unwrap();
    let (m, k, zeta): (f64, f64, f64) = (0.5, 500.0, 0.1);
    let springs =
        ElasticJoints::from_stiffness(&robot, &[k], &[0.2]).unwrap().with_damping(&robot, &[2.0 * zeta * (k * m).sqrt()]).unwrap();
    let (omega, q0, qd0, phi0) = ((k / m).sqrt(), 0.2, 1.5, 0.05);
    let omega_d = omega * (1.0 - zeta * zeta).sqrt();
    let exact = |t: f64| {
        let decay = (-zeta * omega * t).exp();
        let b = (-qd0 + zeta * omega * phi0) / omega_d;
        let (c, s) = ((omega_d * t).cos(), (omega_d * t).sin());
        let phi = decay * (phi0 * c + b * s);
        let phi_dot = decay * ((-zeta * omega) * (phi0 * c + b * s) + omega_d * (-phi0 * s + b * c));
        (q0 + phi0 - phi, -phi_dot)
    };
    for dt in [1e-3, 0.05, 0.5] {
        let settings = SimulationSettings { dt, max_time: 1.0, ..SimulationSettings::default() };
        let out = simulate_holding(&robot, &springs, &[q0], &[qd0], &[q0 + phi0], &settings).unwrap();
        let mut worst: f64 = 0.0;
        for sample in &out.trajectory {
            let (q, qd) = exact(sample.t);
            worst = worst.max((sample.q[0] - q).abs()).max((sample.qd[0] - qd).abs() / omega);
            assert_eq!(sample.theta[0], q0 + phi0, "the motor is held");
        }
        println!("dt = {dt} s: {} samples, largest error {worst:.2e} (q in rad, q̇ / ω in rad)", out.trajectory.len());
        assert!(out.trajectory.len() > 2 && worst <= 1e-8, "dt = {dt}: the plant is {worst:e} off the exact oscillation");
    }
}

/// A motion too fast for the control period (the planar 3R's first link at 10⁴ rad/s, whipping the
/// others through the Coriolis terms; one period of 1 s) ends with the
/// integration's own status — before, the fixed-step state diverged to NaN and was reported as a defect
/// of esg ("please report") or as a mass matrix that did not factor.
#[test]
fn a_motion_too_fast_for_the_period_is_reported_as_such() {
    let robot = common::planar3r();
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[0.2]).unwrap();
    let q = [1.9, -1.2, -1.2];
    let settings = SimulationSettings { dt: 1.0, max_time: 1.0, ..SimulationSettings::default() };
    let result = simulate_holding(&robot, &springs, &q, &[1e4, 0.0, 0.0], &q, &settings);
    assert!(
        matches!(result, Err(Error::NotConverged { method: NumericalMethod::Simulation, status: SolverStatus::StepLimit { .. } })),
        "{result:?}"
    );
}
