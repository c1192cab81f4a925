//! `esg.verify`: the optimal-control verification of the speed hypotheses (esg-core's
//! `ocp::verify_directions`) — per sense the OC speed along every direction, the hypotheses' radial
//! speeds at the same directions and their MAPE against the converged OC speeds, as `esg verify`'s JSON.

use esg_core::ocp::{verify_directions, verify_directions_with_journal, OcpSettings, OcpSolution, VerificationJournal};
use esg_core::{AnalysisOptions, ElasticJoints, Hypothesis, TaskAxes, VelocityAnalysis};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert;
use crate::errors::{value_error, IntoPyResult};
use crate::robot::PyRobot;
use crate::sets::parse_senses;

/// The directions to verify: an int N (esg's N evenly spread directions), one direction (d,) or a
/// stack (D, d).
fn verify_directions_arg(obj: &Bound<'_, PyAny>, d: usize) -> PyResult<Vec<Vec<f64>>> {
    if let Ok(array) = convert::float_array(obj, "directions") {
        match array.shape.as_slice() {
            [len] if *len == d => return Ok(vec![array.data]),
            [len] => {
                let text = esg_core::Error::WrongLength { what: "direction".into(), expected: d, got: *len }.to_string();
                return Err(value_error(format!(
                    "{text} (directions has shape {}; the task axes have {d} components)",
                    convert::shape_str(&array.shape)
                )));
            }
            [] | [_, _] => {}
            shape => {
                return Err(value_error(format!(
                    "directions must be a 2-D array of shape (D, {d}), one direction of shape ({d},) or an int, got shape {}",
                    convert::shape_str(shape)
                )))
            }
        }
    }
    convert::directions(obj, d)
}

/// A count setting: `ValueError` when negative (its range is esg-core's to check).
fn count(value: i64, name: &str) -> PyResult<usize> {
    usize::try_from(value).map_err(|_| value_error(format!("{name} must be non-negative, got {value}")))
}

/// The verifier's numerical settings through esg-core's validated builder.
#[allow(clippy::too_many_arguments)]
fn settings(
    intervals: i64,
    substeps: Option<i64>,
    regularization: f64,
    time_weight: f64,
    max_time: f64,
    max_iterations: i64,
    cold_starts: bool,
    check_points: &str,
) -> PyResult<OcpSettings> {
    let intervals = count(intervals, "intervals")?;
    let substeps = substeps.map(|s| count(s, "substeps")).transpose()?;
    let max_iterations = count(max_iterations, "max_iterations")?;
    let builder = OcpSettings::builder()
        .intervals(intervals)
        .regularization(regularization)
        .time_weight(time_weight)
        .max_time(max_time)
        .max_iterations(max_iterations)
        .cold_starts(cold_starts)
        .check_point_generation(check_points.parse().py()?);
    match substeps {
        Some(s) => builder.substeps(s),
        None => builder,
    }
    .build()
    .py()
}

/// One solve as a dict, keyed as one solve of `esg verify`'s JSON plus the trajectory: status,
/// iterations, seconds and sub-steps always; the speed, t_f, the deflections and the discretization
/// error only when it converged (else None); the trajectory of the last iterate.
fn solve_dict<'py>(py: Python<'py>, k: usize, solution: &OcpSolution, n: usize) -> PyResult<Bound<'py, PyDict>> {
    let converged = |x: f64| (solution.has_speed() && x.is_finite()).then_some(x);
    let out = PyDict::new(py);
    out.set_item("direction", k)?;
    out.set_item("speed", solution.speed().ok())?;
    out.set_item("status", solution.status_name())?;
    out.set_item("iterations", solution.iterations)?;
    out.set_item("qp_solves", solution.counts.qp_solves)?;
    out.set_item("qp_iterations", solution.counts.qp_iterations)?;
    out.set_item("qp_active_set_solves", solution.counts.qp_active_set_solves)?;
    out.set_item("feasibility_projections", solution.counts.feasibility_projections)?;
    out.set_item("seconds", solution.seconds)?;
    out.set_item("final_time", converged(solution.final_time))?;
    out.set_item("substeps", solution.trajectory.substeps)?;
    out.set_item("max_deflection", converged(solution.max_deflection))?;
    out.set_item("max_deflection_ratio", converged(solution.max_deflection_ratio))?;
    out.set_item("discretization_error", converged(solution.discretization_error))?;
    let t = &solution.trajectory;
    let rows = |m: &[Vec<f64>]| -> PyResult<Bound<'py, PyAny>> { convert::to_numpy(py, m.concat(), &[m.len(), n]) };
    let trajectory = PyDict::new(py);
    trajectory.set_item("t", convert::to_numpy(py, t.t.clone(), &[t.t.len()])?)?;
    trajectory.set_item("theta", rows(&t.theta)?)?;
    trajectory.set_item("q", rows(&t.q)?)?;
    trajectory.set_item("qd", rows(&t.qd)?)?;
    trajectory.set_item("w", rows(&t.w)?)?;
    out.set_item("trajectory", trajectory)?;
    Ok(out)
}

/// Verifies the hypotheses by optimal control at configuration `q`: per sense and direction the
/// largest TCP speed the elastic-joint robot reaches from rest (DESIGN.md §3), the hypotheses'
/// radial speeds at the same directions, and their MAPE. Returns a dict like `esg verify`'s JSON.
#[pyfunction]
#[pyo3(signature = (
    robot, q, directions, *, stiffness, phi_max, sense="both", hypothesis="all", motor_velocity=None, axes="xyz",
    intervals=40, substeps=None, regularization=0.1, time_weight=1e-3, max_time=3.0, max_iterations=OcpSettings::DEFAULT_MAX_ITERATIONS as i64,
    cold_starts=false, check_points="intervals", journal=None
))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn verify<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyRobot>,
    q: &Bound<'py, PyAny>,
    directions: &Bound<'py, PyAny>,
    stiffness: &Bound<'py, PyAny>,
    phi_max: &Bound<'py, PyAny>,
    sense: &str,
    hypothesis: &str,
    motor_velocity: Option<&Bound<'py, PyAny>>,
    axes: &str,
    intervals: i64,
    substeps: Option<i64>,
    regularization: f64,
    time_weight: f64,
    max_time: f64,
    max_iterations: i64,
    cold_starts: bool,
    check_points: &str,
    journal: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let robot = &robot.get().inner;
    let n = robot.dof();
    let q = convert::joint_vector(q, n, "joint positions q", "q")?;
    let axes: TaskAxes = axes.parse().py()?;
    let d = axes.dim();
    let directions = verify_directions_arg(directions, d)?;
    let senses = parse_senses(sense)?;
    let hypotheses: Vec<Hypothesis> = if hypothesis.trim().eq_ignore_ascii_case("all") {
        Hypothesis::ALL.to_vec()
    } else {
        hypothesis.split(',').map(|h| h.parse().py()).collect::<PyResult<_>>()?
    };
    let stiffness = convert::per_joint(Some(stiffness), "stiffness", "stiffness")?.unwrap_or_default();
    let phi_max = convert::per_joint(Some(phi_max), "maximum deflection", "phi_max")?.unwrap_or_default();
    let motor_velocity = convert::per_joint(motor_velocity, "motor velocity limits", "motor_velocity")?;
    let springs = ElasticJoints::from_stiffness(robot, &stiffness, &phi_max).py()?;
    let settings = settings(intervals, substeps, regularization, time_weight, max_time, max_iterations, cold_starts, check_points)?;
    let options = AnalysisOptions::builder().motor_velocity_if(motor_velocity.as_deref()).springs(springs).axes(axes).build();
    let report = py
        .detach(|| {
            let analysis = VelocityAnalysis::new(robot, &q, &options)?;
            match journal {
                Some(path) => {
                    let journal = VerificationJournal::open(path, &analysis, &senses, &directions, &settings)?;
                    verify_directions_with_journal(&analysis, &senses, &directions, &hypotheses, &settings, &journal, &|| {})
                }
                None => verify_directions(&analysis, &senses, &directions, &hypotheses, &settings, &|| {}),
            }
        })
        .py()?;

    let count = report.directions.len();
    let out = PyDict::new(py);
    out.set_item("directions", convert::to_numpy(py, report.directions.concat(), &[count, d])?)?;
    let used = PyDict::new(py);
    used.set_item("intervals", settings.intervals())?;
    used.set_item("substeps", settings.substeps())?;
    used.set_item("regularization", settings.regularization())?;
    used.set_item("time_weight", settings.time_weight())?;
    used.set_item("max_time", settings.max_time())?;
    used.set_item("max_iterations", settings.max_iterations())?;
    used.set_item("cold_starts", settings.cold_starts())?;
    used.set_item("check_points", settings.check_point_generation().name())?;
    out.set_item("settings", used)?;
    let solves = PyDict::new(py);
    for (sense, list) in &report.solves {
        let dicts = list.iter().enumerate().map(|(k, s)| solve_dict(py, k, s, n)).collect::<PyResult<Vec<_>>>()?;
        solves.set_item(sense.name(), dicts)?;
    }
    out.set_item("solves", solves)?;
    let speeds = PyDict::new(py);
    for (sense, sets) in &report.speeds.speeds {
        let per_sense = PyDict::new(py);
        for (h, values) in sets {
            per_sense.set_item(h.name(), convert::to_numpy(py, values.clone(), &[count])?)?;
        }
        speeds.set_item(sense.name(), per_sense)?;
    }
    out.set_item("speeds", speeds)?;
    let mape = PyDict::new(py);
    for (sense, errors) in report.mape() {
        let per_sense = PyDict::new(py);
        for (h, m) in errors {
            let entry = PyDict::new(py);
            entry.set_item("percent", m.percent)?;
            entry.set_item("directions", m.directions)?;
            entry.set_item("overestimates", m.overestimates)?;
            entry.set_item("zero_speed", m.zero_speed)?;
            per_sense.set_item(h.name(), entry)?;
        }
        mape.set_item(sense.name(), per_sense)?;
    }
    out.set_item("mape", mape)?;
    Ok(out.into_any())
}
