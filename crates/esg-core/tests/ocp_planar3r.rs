//! The optimal-control verifier on the paper's planar 3R (data/planar3r.urdf; paper 000, Sec. IV):
//! K = 500 Nm/rad, φmax = 8°, θ̇max = 2 rad/s, configuration [110, −70, −70]°, task axes xy, the
//! paper's weights R = 0.1 I and ε = 10⁻³, N = 40 intervals of 6 RK4 sub-steps (the defaults of `OcpSettings`).
//!
//! References, all independent of the solver:
//! - the rigid TMP speed of `VelocityAnalysis` (a rigid motion with w = q̇ ∈ TMP is not what the
//!   OC finds, but the elastic robot can at least do as well as the rigid one: the OC speed is never
//!   below it);
//! - a fine re-simulation from the returned controls, by an RK4 written here with 20× smaller steps
//!   (120 steps per interval), on `Robot::forward_dynamics`: the terminal conditions hold to 1e-3
//!   and |θ − q| ≤ 1.005 φmax at every fine step.
//!
//! The direction-by-direction solves are cold; `warm_started_sweeps_resimulate_within_the_bound`
//! checks the solves a sweep keeps (warm-started chains) at [70, 30, 30]°. `ESG_OCP_LONG=1` runs 12
//! directions per sense instead of 2, and the sweep with 8 directions in both senses.

mod common;

use esg_core::nalgebra::DVector;
use esg_core::ocp::{verify_direction, verify_directions, CheckPointGeneration, OcpSettings, OcpSolution};
use esg_core::{AnalysisOptions, ElasticJoints, Hypothesis, Method, Robot, Sense, VelocityAnalysis};

const K: f64 = 500.0;
const LIMIT: f64 = 2.0;

fn phi_max() -> f64 {
    8f64.to_radians()
}

/// Fine RK4 of θ̇ = w, M q̈ + C q̇ = K(θ − q) from the start at rest at q_d, `refine` steps per RK4
/// step of the transcription; returns the final state and the largest |θᵢ − qᵢ| seen at any step.
fn resimulate(robot: &Robot, q_d: &[f64], solution: &OcpSolution, refine: usize) -> (Vec<f64>, Vec<f64>, f64) {
    let n = q_d.len();
    let traj = &solution.trajectory;
    let steps = traj.substeps * refine;
    let h = solution.final_time / (traj.w.len() * steps) as f64;
    let f = |x: &DVector<f64>, w: &[f64]| -> DVector<f64> {
        let (theta, q, qd) = (x.rows(0, n), x.rows(n, n), x.rows(2 * n, n));
        let tau: Vec<f64> = (0..n).map(|i| K * (theta[i] - q[i])).collect();
        let q: Vec<f64> = q.iter().copied().collect();
        let qd: Vec<f64> = qd.iter().copied().collect();
        let qdd = robot.forward_dynamics(&q, &qd, &tau).unwrap();
        DVector::from_iterator(3 * n, w.iter().copied().chain(qd.iter().copied()).chain(qdd.iter().copied()))
    };
    let mut x = DVector::from_iterator(3 * n, q_d.iter().chain(q_d).copied().chain(std::iter::repeat_n(0.0, n)));
    let mut worst: f64 = 0.0;
    for w in &traj.w {
        for _ in 0..steps {
            let k1 = f(&x, w);
            let k2 = f(&(&x + &k1 * (h / 2.0)), w);
            let k3 = f(&(&x + &k2 * (h / 2.0)), w);
            let k4 = f(&(&x + &k3 * h), w);
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            worst = worst.max((0..n).map(|i| (x[i] - x[n + i]).abs()).fold(0.0, f64::max));
        }
    }
    (x.rows(n, n).iter().copied().collect(), x.rows(2 * n, n).iter().copied().collect(), worst)
}

/// The settings of the runs: the defaults, or a Hessian chosen by `ESG_OCP_GN`, `ESG_OCP_EULER` or
/// `ESG_OCP_HS=steps`.
fn settings_from_env() -> OcpSettings {
    match std::env::var("ESG_OCP_GN") {
        Ok(_) => OcpSettings::builder().hessian(esg_core::ocp::OcpHessian::GaussNewton).build().unwrap(),
        Err(_) if std::env::var("ESG_OCP_EULER").is_ok() => {
            OcpSettings::builder().hessian(esg_core::ocp::OcpHessian::EulerModel).build().unwrap()
        }
        Err(_) => match std::env::var("ESG_OCP_HS") {
            Ok(v) => OcpSettings::builder().hessian_substeps(v.parse().unwrap()).build().unwrap(),
            Err(_) => OcpSettings::default(),
        },
    }
}

fn check_configuration(q_deg: [f64; 3], count: usize, settings: &OcpSettings) {
    let robot = common::planar3r();
    let q = common::deg(&q_deg);
    let springs = ElasticJoints::from_stiffness(&robot, &[K], &[phi_max()]).unwrap();
    let axes: esg_core::TaskAxes = "xy".parse().unwrap();
    let analysis =
        VelocityAnalysis::new(&robot, &q, &AnalysisOptions::builder().springs(springs.clone()).axes(axes.clone()).build()).unwrap();
    let mut lines = Vec::new();
    for sense in Sense::ALL {
        let tmp = analysis.velocity_set(Hypothesis::Tmp, sense).unwrap();
        let h2c = analysis.velocity_set(Hypothesis::H2c, sense).unwrap();
        for d in 0..count {
            let angle = 2.0 * std::f64::consts::PI * (d as f64 + 0.25) / count as f64;
            let u = [angle.cos(), angle.sin()];
            let solution = verify_direction(&robot, &q, &springs, &[LIMIT; 3], &axes, &u, sense, settings).unwrap();
            let rigid = tmp.radial_speed(&u, Method::Geometric).unwrap();
            let hypothesis = h2c.radial_speed(&u, Method::Geometric).unwrap();
            lines.push(format!(
                "{q_deg:?} {sense:?} {:6.1}°: {:?} {} it {:.2} s, t_f {:.3} s, OC {:.4} m/s, TMP {rigid:.4}, H2c {hypothesis:.4}, max defl {:.4}, RK4 steps/interval {}, discretization error {:.1e}",
                angle.to_degrees(),
                solution.status,
                solution.iterations,
                solution.seconds,
                solution.final_time,
                solution.speed_at_last_iterate(),
                solution.max_deflection_ratio,
                solution.trajectory.substeps,
                solution.discretization_error
            ));
            println!("{}", lines.last().unwrap());
            check_solution(&robot, &q, &u, rigid, &solution, lines.last().unwrap());
        }
    }
}

/// The checks of one returned solution along `u`: converged, not below the rigid TMP speed `rigid`,
/// work counts consistent, and the fine re-simulation meets the terminal conditions to 1e-3 and the
/// deflection bound to 0.5 %.
fn check_solution(robot: &Robot, q: &[f64], u: &[f64; 2], rigid: f64, solution: &OcpSolution, line: &str) {
    let sense = solution.sense;
    let jacobian = robot.jacobian(q).unwrap();
    let speed = solution.speed().unwrap_or_else(|e| panic!("{e}; {line}"));
    assert!(speed >= rigid * (1.0 - 1e-6), "OC {speed} below the rigid TMP speed {rigid}; {line}");
    // The work counts cover every solve of the direction (check-point rounds, refinements,
    // polish), as the iterations do: each SQP iteration solves at least one QP, and each of
    // Clarabel's QP solves takes at least one interior-point iteration.
    let counts = solution.counts;
    assert!(counts.qp_solves >= solution.iterations as u64, "{} QPs for {} SQP iterations", counts.qp_solves, solution.iterations);
    assert!(counts.qp_iterations >= counts.qp_solves, "{counts:?}");
    // Fine re-simulation from the controls.
    let (q_end, qd_end, worst) = resimulate(robot, q, solution, 20);
    let position_error = q_end.iter().zip(q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(position_error < 1e-3, "q(t_f) − q_d = {position_error:e}; {line}");
    let v = &jacobian * DVector::from_column_slice(&qd_end);
    let along = u[0] * v[0] + u[1] * v[1];
    let across = (v[0] - along * u[0]).hypot(v[1] - along * u[1]);
    assert!(across < 1e-3, "(I − uuᵀ) J_v q̇(t_f) = {across:e}; {line}");
    assert!(along > 0.0 && (along - speed).abs() < 1e-3 * speed.max(1.0), "speed re-simulated {along} vs {speed}; {line}");
    if sense == Sense::Strong {
        assert!(v[5].abs() < 1e-3, "ω_z(t_f) = {:e}; {line}", v[5]);
    }
    assert!(worst <= 1.005 * phi_max(), "re-simulated deflection {:.5} φmax; {line}", worst / phi_max());
}

#[test]
fn planar3r_converges_beats_tmp_and_resimulates() {
    let count = if std::env::var("ESG_OCP_LONG").is_ok() { 12 } else { 2 };
    check_configuration([110.0, -70.0, -70.0], count, &settings_from_env());
}

/// The same checks with the check points generated point by point
/// ([`CheckPointGeneration::Points`]): between the imposed points the re-simulated deflection stays
/// within 0.5 % of φmax too.
#[test]
fn check_points_by_point_resimulate_within_the_bound() {
    let settings = OcpSettings::builder().check_point_generation(CheckPointGeneration::POINTS).build().unwrap();
    check_configuration([110.0, -70.0, -70.0], 2, &settings);
}

/// The paper's two other configurations, 4 directions per sense (behind `ESG_OCP_LONG=1`: about a
/// minute in a release build).
#[test]
fn other_paper_configurations() {
    if std::env::var("ESG_OCP_LONG").is_err() {
        return;
    }
    check_configuration([140.0, -100.0, -100.0], 4, &settings_from_env());
    check_configuration([70.0, 30.0, 30.0], 4, &settings_from_env());
}

/// The solves a sweep keeps are warm-started along two chains (`verify_directions`), each starting
/// with the check points of its neighbour's solution but for the intervals that solution kept clear
/// of the bound (`CheckPoints::release_clear_intervals`): every kept solve passes the same fine
/// re-simulation. [70, 30, 30]°, where the deflection bound binds on the most intervals; four
/// directions, weak sense (`ESG_OCP_LONG=1`: eight, both senses).
#[test]
fn warm_started_sweeps_resimulate_within_the_bound() {
    let long = std::env::var("ESG_OCP_LONG").is_ok();
    let robot = common::planar3r();
    let q = common::deg(&[70.0, 30.0, 30.0]);
    let springs = ElasticJoints::from_stiffness(&robot, &[K], &[phi_max()]).unwrap();
    let axes: esg_core::TaskAxes = "xy".parse().unwrap();
    let options = AnalysisOptions::builder().springs(springs).axes(axes).motor_velocity(&[LIMIT; 3]).build();
    let analysis = VelocityAnalysis::new(&robot, &q, &options).unwrap();
    let senses: &[Sense] = if long { &Sense::ALL } else { &[Sense::Weak] };
    let directions = esg_core::directions(2, if long { 8 } else { 4 }).unwrap();
    let report = verify_directions(&analysis, senses, &directions, &[Hypothesis::Tmp], &OcpSettings::default(), &|| {}).unwrap();
    for &sense in senses {
        let tmp = analysis.velocity_set(Hypothesis::Tmp, sense).unwrap();
        for (u, solution) in directions.iter().zip(report.solves(sense).unwrap()) {
            let u = [u[0], u[1]];
            let rigid = tmp.radial_speed(&u, Method::Geometric).unwrap();
            let line = format!(
                "{sense:?} {u:?}: {:?} {} it, {} sub-steps, max deflection {:.4} φmax",
                solution.status, solution.iterations, solution.trajectory.substeps, solution.max_deflection_ratio
            );
            println!("{line}");
            check_solution(&robot, &q, &u, rigid, solution, &line);
        }
    }
}
