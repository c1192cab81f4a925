//! `esg.path_speed_limits`: the maximum TCP speed along a joint-space path (esg-core's
//! `path_speed_limits`).

use esg_core::{AnalysisOptions, Hypothesis, TaskAxes, WaypointStatus};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert;
use crate::errors::{value_error, IntoPyResult};
use crate::robot::PyRobot;
use crate::sets::{parse_senses, springs};

/// Speed limits along a path: for each row of `path` ((N, n) joint positions), the unit TCP tangent in
/// the task axes and the maximum speed along it of each requested set.
#[pyfunction]
#[pyo3(signature = (robot, path, hypothesis="all", sense="both", motor_velocity=None, energy=None, stiffness=None, phi_max=None, axes="xyz"))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn path_speed_limits<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyRobot>,
    path: &Bound<'py, PyAny>,
    hypothesis: &str,
    sense: &str,
    motor_velocity: Option<&Bound<'py, PyAny>>,
    energy: Option<&Bound<'py, PyAny>>,
    stiffness: Option<&Bound<'py, PyAny>>,
    phi_max: Option<&Bound<'py, PyAny>>,
    axes: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let robot = &robot.get().inner;
    let n = robot.dof();
    let batch = convert::joint_vectors(path, n, "joint positions of the path", "path")?;
    if !batch.batched {
        return Err(value_error(format!("path must be a 2-D array of shape (N, {n}), one configuration per row")));
    }
    let rows: Vec<Vec<f64>> = batch.data.chunks(n).map(<[f64]>::to_vec).collect();
    let axes: TaskAxes = axes.parse().py()?;
    let d = axes.dim();
    let hypotheses: Vec<Hypothesis> = if hypothesis.trim().eq_ignore_ascii_case("all") {
        Hypothesis::ALL.to_vec()
    } else {
        hypothesis.split(',').map(|h| h.parse().py()).collect::<PyResult<_>>()?
    };
    let senses = parse_senses(sense)?;
    let motor_velocity = convert::per_joint(motor_velocity, "motor velocity limits", "motor_velocity")?;
    let elastic = springs(robot, energy, stiffness, phi_max)?;
    let options = AnalysisOptions::builder().motor_velocity_if(motor_velocity.as_deref()).springs_if(elastic).axes(axes).build();
    let waypoints = py.detach(|| esg_core::path_speed_limits(robot, &rows, &options, &hypotheses, &senses)).py()?;

    let count = waypoints.len();
    let mut tangent = vec![f64::NAN; count * d];
    for (w, row) in waypoints.iter().zip(tangent.chunks_mut(d)) {
        if let Some(t) = &w.tangent {
            row.copy_from_slice(t);
        }
    }
    let status: Vec<String> =
        waypoints.iter().map(|w| if w.status == WaypointStatus::Ok { "ok".to_owned() } else { w.status.to_string() }).collect();
    let speeds = PyDict::new(py);
    for &s in &senses {
        let per_sense = PyDict::new(py);
        for &h in hypotheses.iter().filter(|h| h.is_defined_in(s)) {
            let values: Vec<f64> = waypoints.iter().map(|w| w.speed(s, h).unwrap_or(f64::NAN)).collect();
            per_sense.set_item(h.name(), convert::to_numpy(py, values, &[count])?)?;
        }
        speeds.set_item(s.name(), per_sense)?;
    }
    let out = PyDict::new(py);
    out.set_item("tangent", convert::to_numpy(py, tangent, &[count, d])?)?;
    out.set_item("status", status)?;
    out.set_item("speeds", speeds)?;
    Ok(out.into_any())
}
