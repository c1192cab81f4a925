//! Solving one direction: build the shooting NLP, start from a guess or from a neighbouring
//! direction's solution, run the SQP, and package the result.
//!
//! ```no_run
//! use esg_core::ocp::{verify_direction, OcpSettings};
//! use esg_core::{ChainOptions, ElasticJoints, Robot, Sense};
//!
//! let robot = Robot::from_urdf_file("data/planar3r.urdf", &ChainOptions::default())?;
//! let q = [110f64.to_radians(), -70f64.to_radians(), -70f64.to_radians()];
//! let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()])?;
//! let limits = robot.motor_velocity_limits(None)?;
//! let solution = verify_direction(&robot, &q, &springs, &limits, &"xy".parse()?, &[1.0, 0.0], Sense::Weak, &OcpSettings::default())?;
//! println!("{} m/s after {} iterations", solution.speed()?, solution.iterations);
//! # Ok::<(), esg_core::Error>(())
//! ```

use std::time::Instant;

use super::check_points::{CheckPoints, INHERIT_MARGIN};
use super::initial_guess::pumping_guess;
use super::problem::OcpProblem;
use super::resimulation;
use super::scaling::{shooting_scaling, solve_in_units, speed_problem_units};
use super::settings::OcpSettings;
use super::shooting::ShootingNlp;
use super::solution::OcpSolution;
use crate::elastic::ElasticJoints;
use crate::error::Result;
use crate::optim::Nlp;
use crate::robot::Robot;
use crate::sets::{Sense, TaskAxes};

/// The largest TCP speed along `direction` (in the task `axes`) that `robot` with `springs` and
/// motor velocity limits `motor_limits` reaches at `q_d` from rest, in `sense` (see
/// [`crate::ocp`] for the problem), solved from the pumping guess of
/// [`crate::ocp::initial_guess`].
///
/// `Err` only for invalid input ([`OcpProblem::new`]); a solve that did not converge is an
/// `Ok` whose [`OcpSolution::speed`] fails.
#[allow(clippy::too_many_arguments)]
pub fn verify_direction(
    robot: &Robot,
    q_d: &[f64],
    springs: &ElasticJoints,
    motor_limits: &[f64],
    axes: &TaskAxes,
    direction: &[f64],
    sense: Sense,
    settings: &OcpSettings,
) -> Result<OcpSolution> {
    let problem = OcpProblem::new(robot, q_d, springs, motor_limits, axes, direction, sense)?;
    solve(problem, settings, None)
}

/// [`verify_direction`] for a built problem, started from `previous` — the solution of a
/// neighbouring direction (same robot, configuration, sense and number of intervals): its variables
/// and, when the NLP has the same size, its multipliers. A `previous` of another size is ignored
/// (cold start).
pub fn verify_direction_warm(problem: OcpProblem, settings: &OcpSettings, previous: &OcpSolution) -> Result<OcpSolution> {
    solve(problem, settings, Some(previous))
}

/// The stationarity tolerance of the check-point generation rounds (the last solve uses the
/// settings' own).
const GENERATION_STATIONARITY: f64 = 1e-2;

/// At most this many rounds of check-point generation per solve.
const MAX_GENERATION_ROUNDS: usize = 8;

/// Solves `problem` from `warm` if it fits, else from the pumping guess; then checks the
/// transcription, and solves again, warm-started, until it passes:
///
/// - **Check points between the nodes** (constraint generation, the exchange method of
///   semi-infinite programming: Hettich & Kortanek, *Semi-infinite programming*, SIAM Review 35,
///   1993, §7). With [`OcpSettings::adaptive_check_points`], |θᵢ − qᵢ| ≤ φmax,ᵢ is imposed at the
///   interior check points (one joint, one sub-step instant) only once a solve has violated the
///   bound between the nodes (by more than 10⁻⁴ φmax): on the violated intervals, or only at the
///   violated points and those near the bound ([`OcpSettings::check_point_generation`],
///   [`CheckPoints::impose_violated`]). The trajectory touches the bound at a few dozen of the
///   thousands of points, and each imposed one is a dense row of every QP. A warm start begins with
///   the points its solution needed, at the same instants ([`CheckPoints::at_substeps`]), but for
///   the intervals that solution kept clear of the bound (`inherited_check_points`); a refinement
///   keeps them.
/// - **Integration accuracy**: the controls of a converged solve are re-simulated with twice the
///   RK4 sub-steps, and if the terminal state differs from the one with the transcription's
///   sub-steps by more than [`OcpSettings::discretization_tolerance`] (the RK4 error of the coarse
///   one is 16/15 of that difference, Richardson), the sub-steps are raised to the count the RK4
///   rate predicts will halve the tolerance (`resimulation::refined_substeps`) — at most
///   [`OcpSettings::max_refinements`] times and to at most [`OcpSettings::finest_substeps`] —
///   and the solve on the refined grid is the polish, to the settings' stationarity tolerance
///   (refined again, and polished again, where the prediction fell short). A solve that needs no
///   refinement is polished on its own grid.
///
/// The iterations, work counts and seconds of the result count every solve.
pub fn solve(problem: OcpProblem, settings: &OcpSettings, warm: Option<&OcpSolution>) -> Result<OcpSolution> {
    let start = Instant::now();
    let mut current = settings.clone();
    let n_int = settings.intervals;
    let n = problem.dof();
    let adaptive = settings.substep_deflection && settings.adaptive_check_points;
    let mut points = match warm {
        Some(w) if adaptive && w.check_points.intervals() == n_int && w.check_points.dof() == n => {
            inherited_check_points(&problem, settings, w)?
        }
        _ => CheckPoints::uniform(n_int, settings.substeps, n, settings.substep_deflection && !adaptive),
    };
    // The generation rounds only need the intervals that touch the bound: they stop at a looser
    // stationarity, and the solve is polished to the settings' tolerance once no interval is added.
    let tight = settings.sqp.tol_stationarity;
    if adaptive {
        current.sqp.tol_stationarity = tight.max(GENERATION_STATIONARITY);
    }
    let (mut solution, mut between) = solve_once(problem.clone(), &current, points.clone(), warm)?;
    let (mut iterations, mut evaluation, mut counts) = (solution.iterations, solution.evaluation_seconds, solution.counts);
    let (mut refinements, mut rounds) = (0, 0);
    while solution.is_converged() {
        let imposed = if adaptive && rounds < MAX_GENERATION_ROUNDS {
            let ratios = resimulation::deflection_ratios(std::mem::take(&mut between), problem.max_deflection())?;
            points.impose_violated(&ratios, settings.check_point_generation)?
        } else {
            0
        };
        if imposed > 0 {
            rounds += 1;
        } else {
            // The sub-steps are refined while the tolerance is still loose (the integration error
            // of the controls does not depend on how tightly they are optimal), and the refined
            // grid is polished at once: its sub-steps are predicted to meet the tolerance, so it is
            // the last discretization but where the prediction falls short. A polish from a
            // perturbed start costs tens of linearly convergent iterations (design notes §4).
            solution.discretization_error = discretization_error(&problem, &current, &solution)?;
            if let Some(substeps) = resimulation::refinement(settings, current.substeps, refinements, solution.discretization_error) {
                refinements += 1;
                current.substeps = substeps;
                current.sqp.tol_stationarity = tight;
                points = if adaptive {
                    points.at_substeps(current.substeps)
                } else {
                    CheckPoints::uniform(n_int, current.substeps, n, settings.substep_deflection)
                };
            } else if current.sqp.tol_stationarity > tight {
                current.sqp.tol_stationarity = tight;
            } else {
                break;
            }
        }
        let (next, next_between) = solve_once(problem.clone(), &current, points.clone(), Some(&solution))?;
        iterations += next.iterations;
        evaluation += next.evaluation_seconds;
        counts += next.counts;
        (solution, between) = (next, next_between);
    }
    solution.iterations = iterations;
    solution.evaluation_seconds = evaluation;
    solution.counts = counts;
    solution.seconds = start.elapsed().as_secs_f64();
    Ok(solution)
}

/// The check points a warm start begins with: those of its solution `warm` ([`CheckPoints::at_substeps`]),
/// but on the intervals where `warm`'s trajectory, re-simulated on its own grid, stays clear of the
/// bound by more than [`INHERIT_MARGIN`] φmax ([`CheckPoints::release_clear_intervals`]).
///
/// Measured on the paper's 3R at [70, 30, 30]°, 20 directions, both senses, one thread, against
/// inheriting every point: CPU time 58, 65 s → 51, 51 s in alternating runs; the kept speeds'
/// median relative difference 10⁻⁷, at most 1 % where a chain found another optimum
/// (docs/verify-performance.md, "Check points along a chain").
fn inherited_check_points(problem: &OcpProblem, settings: &OcpSettings, warm: &OcpSolution) -> Result<CheckPoints> {
    let mut points = warm.check_points.at_substeps(settings.substeps);
    let mut dynamics = super::integrator::ElasticDynamics::new(problem.robot.clone(), &problem.stiffness, &problem.damping)?;
    let between = resimulation::substep_deflections(&mut dynamics, &warm.trajectory, warm.final_time, warm.check_points.substeps());
    // A trajectory that cannot be re-simulated releases nothing: the solve starts from every point.
    if let Ok(ratios) = resimulation::deflection_ratios(between, problem.max_deflection()) {
        points.release_clear_intervals(&ratios, INHERIT_MARGIN)?;
    }
    Ok(points)
}

/// How far the terminal state moves with twice the sub-steps, from rest at q_d, in the units of the
/// scaled NLP ([`crate::ocp::scaling`]).
fn discretization_error(problem: &OcpProblem, settings: &OcpSettings, solution: &OcpSolution) -> Result<f64> {
    let mut dynamics = super::integrator::ElasticDynamics::new(problem.robot.clone(), &problem.stiffness, &problem.damping)?;
    let n = problem.dof();
    let start: Vec<f64> = problem.q_d.iter().chain(&problem.q_d).copied().chain(std::iter::repeat_n(0.0, n)).collect();
    let units = speed_problem_units(problem, &dynamics)?;
    resimulation::discretization_error(&mut dynamics, &start, &solution.trajectory.w, solution.final_time, settings.substeps, &units.state)
}

/// One NLP solve (SQP or interior point, [`OcpSettings::nlp_method`]) of `problem` with `settings`
/// and the interior `check_points` (no refinement), with its trajectory's deflections between the
/// nodes ([`resimulation::substep_deflections`]).
fn solve_once(
    problem: OcpProblem,
    settings: &OcpSettings,
    check_points: CheckPoints,
    warm: Option<&OcpSolution>,
) -> Result<(OcpSolution, Vec<Result<Vec<f64>>>)> {
    let start = Instant::now();
    let mut nlp = ShootingNlp::with_check_points(problem, settings.clone(), check_points)?;
    let dims = nlp.dims();
    let warm = warm.filter(|w| w.variables.len() == dims.variables);
    let lifted = warm.and_then(|w| nlp.lift_multipliers(&w.check_points, &w.constraint_multipliers));
    let multipliers = warm.zip(lifted.as_deref()).map(|(w, l)| (l, w.bound_multipliers.as_slice()));
    let x0 = match warm {
        Some(w) => w.variables.clone(),
        None => pumping_guess(&mut nlp)?,
    };
    let scaling = shooting_scaling(&nlp)?;
    let result = solve_in_units(&mut nlp, &scaling, settings, &x0, multipliers)?;
    let point = result.last_iterate();
    let x = point.x.to_vec();
    let (trajectory, final_time) = nlp.grid().trajectory(&x);
    let between = resimulation::substep_deflections(nlp.grid_mut().dynamics_mut(), &trajectory, final_time, settings.substeps);
    let problem = nlp.problem();
    let (max_deflection, max_deflection_ratio) = resimulation::largest_deflection(&trajectory, &between, problem.max_deflection());
    let last_speed = problem.speed_along(trajectory.qd.last().map_or(&[][..], |v| v.as_slice()));
    let solution = OcpSolution {
        status: result.status,
        iterations: result.iterations,
        seconds: start.elapsed().as_secs_f64(),
        evaluation_seconds: nlp.grid().evaluation_seconds(),
        counts: result.counts,
        objective: result.objective,
        residuals: result.residuals,
        final_time,
        discretization_error: f64::NAN,
        max_deflection_ratio,
        max_deflection,
        trajectory,
        direction: problem.direction().to_vec(),
        sense: problem.sense(),
        last_speed,
        speed_unit: problem.speed_scale(),
        method: result.method,
        constraint_multipliers: point.constraint_multipliers.to_vec(),
        bound_multipliers: point.bound_multipliers.to_vec(),
        check_points: nlp.grid().check_points().clone(),
        variables: x,
        rigid_speed: None,
    };
    Ok((solution, between))
}
