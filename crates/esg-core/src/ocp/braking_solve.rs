//! Minimum-time braking of an elastic-joint robot by optimal control: the numerical reference for
//! the near-time-optimal braking controller of paper 001, Sec. IV ([`crate::control`]).
//!
//! The problem is [`crate::ocp::braking_problem`]'s, transcribed by
//! [`crate::ocp::braking_shooting`] and solved by the SQP of [`crate::optim`] with the numerical
//! choices of [`OcpSettings`] (intervals N, RK4 sub-steps, the Hessian model, the check points
//! between the nodes and their generation, the discretization refinement, the SQP tolerances;
//! [`OcpSettings::time_weight`] and [`OcpSettings::min_speed`] are not used: the objective is
//! t_f + ∫ ½ r wᵀw dt). [`braking_settings`] gives the ones used in the tests and the README.
//!
//! # Regularization
//!
//! Minimum time alone is linear in the controls, whose optimum is bang-bang, and the SQP's QPs are
//! then degenerate wherever a control is strictly inside its bounds; r = 10⁻³ (s⁻¹ per (rad/s)²)
//! gives them curvature. It changes the optimum: the time returned is that of the regularized
//! problem, an upper bound on the transcription's minimum time by at most the regularization's
//! share of the objective (r/2 ∫ wᵀw dt ≤ r/2 Σᵢ θ̇max,ᵢ² t_f, 0.6 % of t_f on the 3R).
//!
//! # Initial guess
//!
//! [`minimum_time_braking`] starts from the braking controller's own closed loop
//! ([`crate::control::simulate_braking`], 1 ms control period): t_f its braking time, w_k the
//! average of its commands over interval k, the node states simulated from these (continuity holds
//! exactly; the terminal condition to the controller's tolerances). When the controller does not
//! stop (not brakable, or no stop within T_max), w = 0 and t_f = T_max / 2 instead.
//!
//! ```no_run
//! use esg_core::ocp::{braking_settings, minimum_time_braking};
//! use esg_core::{ChainOptions, ElasticJoints, Robot};
//!
//! let robot = Robot::from_urdf_file("data/planar3r.urdf", &ChainOptions::default())?;
//! let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()])?;
//! let limits = robot.motor_velocity_limits(None)?;
//! let q0 = [0.3, -0.5, 0.8];
//! let solution = minimum_time_braking(&robot, &springs, &limits, &q0, &[1.0, 0.0, 0.0], &q0, &braking_settings())?;
//! println!("stops in {} s ({} SQP iterations)", solution.braking_time()?, solution.iterations);
//! # Ok::<(), esg_core::Error>(())
//! ```

use std::time::Instant;

use super::braking_problem::BrakingOcpProblem;
use super::braking_shooting::BrakingShootingNlp;
use super::check_points::CheckPoints;
use super::resimulation;
use super::scaling::{braking_scaling, solve_in_units, GridUnits};
use super::settings::OcpSettings;
use super::solution::Trajectory;
use crate::control::{simulate_braking, BrakingStatus, SimulationSettings};
use crate::elastic::ElasticJoints;
use crate::error::{NumericalMethod, Result};
use crate::optim::{KktResiduals, SqpCounts, SqpStatus};
use crate::robot::Robot;

/// The settings of the braking problem in the tests and the README: N = 40 intervals of 4 RK4
/// sub-steps, r = 10⁻³, 1 ms ≤ t_f ≤ 2 s, the defaults of [`OcpSettings`] otherwise (Euler-model
/// Hessian, generated check points, discretization tolerance 2·10⁻⁴ with up to two refinements, SQP
/// tolerances 10⁻⁶ / 10⁻⁴, at most 300 iterations).
pub fn braking_settings() -> OcpSettings {
    OcpSettings::builder().intervals(40).substeps(4).regularization(1e-3).min_time(1e-3).max_time(2.0).build().unwrap_or_default()
}

/// The result of [`minimum_time_braking`]: how the SQP ended, its statistics, the last iterate's
/// trajectory, and — only if it converged — the braking time ([`BrakingOcpSolution::braking_time`]).
#[derive(Clone, Debug, PartialEq)]
pub struct BrakingOcpSolution {
    /// How the SQP ended; only [`SqpStatus::Converged`] gives a time.
    pub status: SqpStatus,
    /// SQP iterations over all solves (check-point generation and refinement included).
    pub iterations: usize,
    /// Wall-clock seconds of the whole solve (guess included).
    pub seconds: f64,
    /// Seconds of `seconds` spent evaluating the shooting NLP.
    pub evaluation_seconds: f64,
    /// The SQP's work counts, summed over every solve (check-point rounds, refinements).
    pub counts: SqpCounts,
    /// The objective t_f + ∫ ½ r wᵀw dt at the last iterate.
    pub objective: f64,
    /// KKT residuals at the last iterate.
    pub residuals: KktResiduals,
    /// t_f of the last iterate (s), converged or not.
    pub final_time: f64,
    /// The braking time of the initial guess (the controller's), if it stopped.
    pub guess_time: Option<f64>,
    /// |x_N^(S) − x_N^(2S)|∞ of the terminal states re-simulated with S and 2S sub-steps (NaN when
    /// not converged).
    pub discretization_error: f64,
    /// The largest |θᵢ − qᵢ| / φmax,ᵢ over the nodes and the interior check points.
    pub max_deflection_ratio: f64,
    /// The largest |wᵢ| / θ̇max,ᵢ.
    pub max_motor_velocity_ratio: f64,
    /// max(|q̇(t_f)|∞, |θ(t_f) − q(t_f)|∞) of the last node.
    pub terminal_violation: f64,
    /// The node trajectory of the last iterate.
    pub trajectory: Trajectory,
    /// The NLP method of the last solve, named in the error of one that did not converge.
    pub(crate) method: NumericalMethod,
    pub(crate) variables: Vec<f64>,
}

impl BrakingOcpSolution {
    /// The minimum braking time t_f (s), or the [`crate::Error::NotConverged`] of the NLP
    /// method's status.
    pub fn braking_time(&self) -> Result<f64> {
        match self.status.error_of(self.method, self.iterations) {
            None => Ok(self.final_time),
            Some(error) => Err(error),
        }
    }
    /// Whether the SQP converged.
    pub fn is_converged(&self) -> bool {
        self.status.is_converged()
    }
    /// The NLP variables of the last iterate (layout of [`BrakingShootingNlp`]).
    pub fn variables(&self) -> &[f64] {
        &self.variables
    }
}

/// The minimum time in which `robot` with `springs` and motor velocity limits `motor_limits` comes
/// to rest with relaxed springs from (q₀, q̇₀, θ₀) (see [`crate::ocp::braking_problem`]), started
/// from the braking controller's trajectory (module docs).
///
/// `Err` only for invalid input; a solve that did not converge is an `Ok` whose
/// [`BrakingOcpSolution::braking_time`] fails.
#[allow(clippy::too_many_arguments)]
pub fn minimum_time_braking(
    robot: &Robot,
    springs: &ElasticJoints,
    motor_limits: &[f64],
    q0: &[f64],
    qd0: &[f64],
    theta0: &[f64],
    settings: &OcpSettings,
) -> Result<BrakingOcpSolution> {
    let start = Instant::now();
    let problem = BrakingOcpProblem::new(robot, springs, motor_limits, q0, qd0, theta0)?;
    let sim = SimulationSettings { max_time: settings.max_time, ..SimulationSettings::default() };
    let outcome = simulate_braking(robot, springs, motor_limits, q0, qd0, theta0, &sim)?;
    let n_int = settings.intervals;
    let (controls, tf, guess_time) = match (outcome.status, outcome.braking_time) {
        (BrakingStatus::Stopped, Some(tb)) if tb >= settings.min_time => {
            (average_controls(&outcome.trajectory, sim.dt, tb, n_int, robot.dof()), tb, Some(tb))
        }
        _ => (vec![vec![0.0; robot.dof()]; n_int], 0.5 * settings.max_time, None),
    };
    let mut solution = solve_braking(problem, settings, &controls, tf)?;
    solution.guess_time = guess_time;
    solution.seconds = start.elapsed().as_secs_f64();
    Ok(solution)
}

/// The averages of the zero-order-hold commands of `samples` (period `dt`) over the N equal
/// intervals of [0, tf].
fn average_controls(samples: &[crate::control::TrajectorySample], dt: f64, tf: f64, n_int: usize, n: usize) -> Vec<Vec<f64>> {
    let width = tf / n_int as f64;
    (0..n_int)
        .map(|k| {
            let (a, b) = (k as f64 * width, (k + 1) as f64 * width);
            let mut w = vec![0.0; n];
            for s in samples {
                let overlap = (b.min(s.t + dt) - a.max(s.t)).max(0.0);
                for (wi, v) in w.iter_mut().zip(&s.theta_dot) {
                    *wi += overlap * v / width;
                }
            }
            w
        })
        .collect()
}

/// The stationarity tolerance of the check-point generation rounds.
const GENERATION_STATIONARITY: f64 = 1e-2;
/// At most this many rounds of check-point generation.
const MAX_GENERATION_ROUNDS: usize = 8;

/// Solves `problem` from the controls `controls` (N rows of n, clipped to the limits) and final
/// time `tf`, with the check-point generation and the sub-step refinement of
/// [`crate::ocp::solve::solve`]: the interior check points imposed only where a converged solve
/// violated the bound ([`CheckPoints::impose_violated`]), then polished to the settings'
/// stationarity, then the sub-steps raised (to the count RK4's rate predicts for half the tolerance,
/// at most [`OcpSettings::finest_substeps`]) while the terminal state re-simulated with twice the
/// sub-steps moves by more than [`OcpSettings::discretization_tolerance`]; every re-solve
/// warm-started.
pub fn solve_braking(problem: BrakingOcpProblem, settings: &OcpSettings, controls: &[Vec<f64>], tf: f64) -> Result<BrakingOcpSolution> {
    let start = Instant::now();
    let mut current = settings.clone();
    let n_int = settings.intervals;
    let adaptive = settings.substep_deflection && settings.adaptive_check_points;
    let n = problem.dof();
    let mut points = CheckPoints::uniform(n_int, settings.substeps, n, settings.substep_deflection && !adaptive);
    let tight = settings.sqp.tol_stationarity;
    if adaptive {
        current.sqp.tol_stationarity = tight.max(GENERATION_STATIONARITY);
    }
    let mut nlp = BrakingShootingNlp::with_check_points(problem.clone(), current.clone(), points.clone())?;
    let x0 = from_controls(&mut nlp, controls, tf)?;
    let mut run = solve_once(nlp, &current, &x0, None)?;
    let (mut iterations, mut evaluation, mut counts) = (run.0.iterations, run.0.evaluation_seconds, run.0.counts);
    let (mut refinements, mut rounds) = (0, 0);
    while run.0.is_converged() {
        let imposed = if adaptive && rounds < MAX_GENERATION_ROUNDS {
            let ratios = resimulation::deflection_ratios(std::mem::take(&mut run.1.between), &problem.max_deflection)?;
            points.impose_violated(&ratios, settings.check_point_generation)?
        } else {
            0
        };
        if imposed > 0 {
            rounds += 1;
        } else if current.sqp.tol_stationarity > tight {
            current.sqp.tol_stationarity = tight;
        } else {
            run.0.discretization_error = discretization_error(&problem, &current, &run.0)?;
            let Some(substeps) = resimulation::refinement(settings, current.substeps, refinements, run.0.discretization_error) else {
                break;
            };
            refinements += 1;
            current.substeps = substeps;
            points = if adaptive {
                points.at_substeps(current.substeps)
            } else {
                CheckPoints::uniform(n_int, current.substeps, n, settings.substep_deflection)
            };
        }
        let nlp = BrakingShootingNlp::with_check_points(problem.clone(), current.clone(), points.clone())?;
        let lifted = nlp.lift_multipliers(&run.1.check_points, &run.1.lambda);
        let warm = lifted.map(|l| (l, run.1.z.clone()));
        let x = run.0.variables.clone();
        let next = solve_once(nlp, &current, &x, warm)?;
        iterations += next.0.iterations;
        evaluation += next.0.evaluation_seconds;
        counts += next.0.counts;
        run = next;
    }
    let mut solution = run.0;
    solution.iterations = iterations;
    solution.evaluation_seconds = evaluation;
    solution.counts = counts;
    solution.seconds = start.elapsed().as_secs_f64();
    Ok(solution)
}

/// The multipliers and the row layout of a finished solve, for the warm start of the next, and its
/// trajectory's deflections between the nodes ([`resimulation::substep_deflections`]), for the
/// check-point generation.
struct Multipliers {
    lambda: Vec<f64>,
    z: Vec<f64>,
    check_points: CheckPoints,
    between: Vec<Result<Vec<f64>>>,
}

/// The variables for `controls` and `tf`: the node states simulated from the start with the
/// transcription's integrator.
fn from_controls(nlp: &mut BrakingShootingNlp, controls: &[Vec<f64>], tf: f64) -> Result<Vec<f64>> {
    crate::error::ensure_finite("final time of the guess", &[tf])?;
    let tf = tf.clamp(nlp.settings().min_time, nlp.settings().max_time);
    let problem = nlp.problem().clone();
    nlp.grid_mut().simulate_controls(&problem.start, controls, &problem.motor_limits, tf)
}

/// One NLP solve (SQP or interior point, [`OcpSettings::nlp_method`]) from `x0` (and multipliers, if given).
fn solve_once(
    mut nlp: BrakingShootingNlp,
    settings: &OcpSettings,
    x0: &[f64],
    warm: Option<(Vec<f64>, Vec<f64>)>,
) -> Result<(BrakingOcpSolution, Multipliers)> {
    let start = Instant::now();
    let multipliers = warm.as_ref().map(|(l, z)| (l.as_slice(), z.as_slice()));
    let scaling = braking_scaling(&nlp)?;
    let result = solve_in_units(&mut nlp, &scaling, settings, x0, multipliers)?;
    let point = result.last_iterate();
    let x = point.x.to_vec();
    let n_int = nlp.grid().intervals();
    let (trajectory, tf) = nlp.grid().trajectory(&x);
    let problem = nlp.problem().clone();
    let phi = problem.max_deflection.clone();
    let limits = problem.motor_limits.clone();
    let between = resimulation::substep_deflections(nlp.grid_mut().dynamics_mut(), &trajectory, tf, settings.substeps);
    let (_, deflection) = resimulation::largest_deflection(&trajectory, &between, &phi);
    let motor = trajectory.w.iter().flat_map(|w| w.iter().zip(&limits).map(|(v, l)| v.abs() / l)).fold(0.0, f64::max);
    let last: Vec<f64> = x[nlp.grid().state_index(n_int)..].to_vec();
    let multipliers = Multipliers {
        lambda: point.constraint_multipliers.to_vec(),
        z: point.bound_multipliers.to_vec(),
        check_points: nlp.grid().check_points().clone(),
        between,
    };
    let solution = BrakingOcpSolution {
        status: result.status,
        iterations: result.iterations,
        seconds: start.elapsed().as_secs_f64(),
        evaluation_seconds: nlp.grid().evaluation_seconds(),
        counts: result.counts,
        objective: result.objective,
        residuals: result.residuals,
        final_time: tf,
        guess_time: None,
        discretization_error: f64::NAN,
        max_deflection_ratio: deflection,
        max_motor_velocity_ratio: motor,
        terminal_violation: problem.terminal_violation(&last),
        trajectory,
        method: result.method,
        variables: x,
    };
    Ok((solution, multipliers))
}

/// How far the terminal state moves with twice the sub-steps, from the braking start state, in the
/// units of the scaled NLP ([`crate::ocp::scaling`]).
fn discretization_error(problem: &BrakingOcpProblem, settings: &OcpSettings, solution: &BrakingOcpSolution) -> Result<f64> {
    let mut dynamics = super::integrator::ElasticDynamics::new(problem.robot.clone(), &problem.stiffness, &problem.damping)?;
    let n = problem.dof();
    let units = GridUnits::new(&dynamics, &problem.start[n..2 * n], &problem.motor_limits, &problem.max_deflection)?;
    let (w, tf) = (&solution.trajectory.w, solution.final_time);
    resimulation::discretization_error(&mut dynamics, &problem.start, w, tf, settings.substeps, &units.state)
}
