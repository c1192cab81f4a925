//! The optimal-control verifier in other units. The problem's physics (no gravity) has two exact
//! symmetries, derived by hand from M(q) q̈ + C(q, q̇) q̇ = K (θ − q) and the objective
//! −uᵀJ_v q̇(t_f) + ε t_f + ∫ ½ wᵀRw dt:
//!
//! - **Lengths times L** (inertias times L², so M times L²), stiffness times L², ε and R times L: the
//!   same motions solve it, J_v is multiplied by L, so the speed is L times the original one and t_f
//!   is the same.
//! - **Time divided by s**: θ̇max times s, stiffness times s², T_max and t_min divided by s, ε times s²
//!   (R unchanged): q(t) ↦ q(s t) maps solutions to solutions, so the speed is s times the original
//!   one and t_f is divided by s.
//!
//! With L = s = 2⁻¹⁰ every transformed input is exact in floating point. The reference is the solve
//! of the paper's 3R in SI units, transformed. Before the NLP was scaled (`esg_core::ocp::scaling`)
//! the slow 3R "converged" in 7 iterations 4.7× below its speed, the millimetre one 1.1·10⁻⁸ off it
//! (lengths leave the velocities unchanged; only the objective was 2¹⁰ smaller than the tolerances
//! assume), and the slow braking failed its line search.

mod common;

use common::*;
use esg_core::ocp::{verify_direction, OcpSettings, OcpSolution};
use esg_core::{ChainOptions, ElasticJoints, Robot, Sense};

const FACTOR: f64 = 1.0 / 1024.0;

fn solve(robot: &Robot, stiffness: f64, limits: f64, settings: &OcpSettings) -> OcpSolution {
    let q = deg(&[110.0, -70.0, -70.0]);
    let springs = ElasticJoints::from_stiffness(robot, &[stiffness], &[8f64.to_radians()]).unwrap();
    let solution =
        verify_direction(robot, &q, &springs, &[limits; 3], &"xy".parse().unwrap(), &[1.0, 0.0], Sense::Strong, settings).unwrap();
    assert!(solution.is_converged(), "{:?} after {} iterations", solution.status, solution.iterations);
    solution
}

fn settings(time_weight: f64, regularization: f64, max_time: f64, min_time: f64) -> OcpSettings {
    OcpSettings::builder().time_weight(time_weight).regularization(regularization).max_time(max_time).min_time(min_time).build().unwrap()
}

/// The paper's 3R in SI units: (speed, final time, iterations).
fn reference() -> (f64, f64, usize) {
    let s = solve(&planar3r(), 500.0, 2.0, &settings(1e-3, 0.1, 3.0, 0.01));
    (s.speed().unwrap(), s.final_time, s.iterations)
}

#[test]
fn a_millimetre_robot_is_solved_as_the_metre_robot() {
    let (speed, final_time, iterations) = reference();
    let text = std::fs::read_to_string(data_path("planar3r.urdf")).unwrap();
    let small = text.replace("xyz=\"0.5 0 0\"", &format!("xyz=\"{} 0 0\"", 0.5 * FACTOR));
    assert_ne!(small, text);
    let robot = Robot::from_urdf_str(&small, &ChainOptions::default()).unwrap();
    let l = FACTOR;
    let s = solve(&robot, 500.0 * l * l, 2.0, &settings(1e-3 * l, 0.1 * l, 3.0, 0.01));
    println!("metre: {speed} m/s, {iterations} it; millimetre: {} m/s, {} it", s.speed().unwrap(), s.iterations);
    assert_close(s.speed().unwrap(), l * speed, 1e-9, 0.0, "the speed scales with the lengths");
    assert_close(s.final_time, final_time, 1e-9, 0.0, "the final time does not change");
    assert_eq!(s.iterations, iterations, "the scaled NLP is the same program");
}

#[test]
fn a_slow_robot_is_solved_as_the_fast_one() {
    let (speed, final_time, iterations) = reference();
    let s_ = FACTOR;
    let s = solve(&planar3r(), 500.0 * s_ * s_, 2.0 * s_, &settings(1e-3 * s_ * s_, 0.1, 3.0 / s_, 0.01 / s_));
    println!("fast: {speed} m/s, {iterations} it; slow: {} m/s, {} it", s.speed().unwrap(), s.iterations);
    assert_close(s.speed().unwrap(), s_ * speed, 1e-9, 0.0, "the speed scales with time");
    assert_close(s.final_time, final_time / s_, 1e-9, 0.0, "the final time scales inversely");
    assert_eq!(s.iterations, iterations, "the scaled NLP is the same program");
}

/// Minimum-time braking (`solve_braking`) under the time symmetry: θ̇max and q̇₀ times s, stiffness
/// times s², damping times s, t_min and T_max divided by s, R divided by s² (the objective
/// t_f + ∫ ½ R wᵀw dt is then divided by s): the braking time is divided by s. With the SQP's
/// default tolerances (stationarity 10⁻⁴) the braking time is settled only to about 10⁻⁴ relative
/// (the two solves differed by 8.6·10⁻⁷, then by 2.2·10⁻⁵ after the derivatives' rounding changed
/// with the joint tangents), so this test solves both to 10⁻⁹: measured equal to 6·10⁻¹⁰, in 25 and
/// 26 iterations (the last iteration's crossing of the tolerance is a matter of rounding: this problem
/// is damped and starts moving, and is not covariant to rounding as the speed problem above).
#[test]
fn a_slow_robot_brakes_as_the_fast_one_in_slow_motion() {
    use esg_core::ocp::{solve_braking, BrakingOcpProblem};
    let robot = planar3r();
    let (q0, qd0) = ([1.9, -1.2, -1.2], [0.5, -1.0, 1.0]);
    let brake = |s: f64| {
        let springs = ElasticJoints::from_stiffness(&robot, &[500.0 * s * s], &[8f64.to_radians()])
            .unwrap()
            .with_damping(&robot, &[3.0 * s; 3])
            .unwrap();
        let settings = OcpSettings::builder()
            .intervals(40)
            .substeps(4)
            .regularization(1e-3 / (s * s))
            .min_time(1e-3 / s)
            .max_time(2.0 / s)
            .sqp(esg_core::optim::SqpSettings::builder().tolerance(1e-9).build().unwrap())
            .build()
            .unwrap();
        let qd: Vec<f64> = qd0.iter().map(|v| v * s).collect();
        let problem = BrakingOcpProblem::new(&robot, &springs, &[2.0 * s; 3], &q0, &qd, &q0).unwrap();
        let solution = solve_braking(problem, &settings, &vec![vec![0.0; 3]; 40], 0.2 / s).unwrap();
        let time = solution.braking_time().unwrap_or_else(|e| panic!("s = {s}: {e} after {} iterations", solution.iterations));
        (time, solution.iterations)
    };
    let (fast, fast_iterations) = brake(1.0);
    let (slow, slow_iterations) = brake(FACTOR);
    println!("fast: {fast} s, {fast_iterations} it; slow: {slow} s, {slow_iterations} it");
    assert_close(slow, fast / FACTOR, 1e-8, 0.0, "the braking time scales inversely with time");
    assert!(slow_iterations.abs_diff(fast_iterations) <= 1, "the scaled NLP is the same program, up to rounding");
}
