//! `esg.brake`: near-time-optimal braking of an elastic-joint robot (esg_core::control), simulated on
//! the full dynamics beside the same robot with the motors held still — `esg brake`.

use esg_core::control::{proportional_damping, simulate_braking, simulate_holding, SimulationSettings};
use esg_core::ElasticJoints;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert;
use crate::errors::{value_error, IntoPyResult};
use crate::robot::PyRobot;

/// Brakes `robot` from (q, qd, theta = q unless given); SI units. Returns a dict like the CLI JSON with
/// the trajectory as arrays.
#[pyfunction]
#[pyo3(signature = (robot, q, qd, stiffness, phi_max, *, theta=None, motor_velocity=None, damping_ratio=None, damping=None, dt=1e-3, max_time=5.0))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn brake<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyRobot>,
    q: &Bound<'py, PyAny>,
    qd: &Bound<'py, PyAny>,
    stiffness: &Bound<'py, PyAny>,
    phi_max: &Bound<'py, PyAny>,
    theta: Option<&Bound<'py, PyAny>>,
    motor_velocity: Option<&Bound<'py, PyAny>>,
    damping_ratio: Option<f64>,
    damping: Option<&Bound<'py, PyAny>>,
    dt: f64,
    max_time: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let robot = &robot.get().inner;
    let n = robot.dof();
    let q = convert::joint_vector(q, n, "joint positions q", "q")?;
    let qd = convert::joint_vector(qd, n, "joint velocities qd", "qd")?;
    let theta = match theta {
        Some(t) => convert::joint_vector(t, n, "motor positions theta", "theta")?,
        None => q.clone(),
    };
    let stiffness = convert::per_joint(Some(stiffness), "stiffness", "stiffness")?.unwrap_or_default();
    let phi_max = convert::per_joint(Some(phi_max), "maximum deflection", "phi_max")?.unwrap_or_default();
    let motor_velocity = convert::per_joint(motor_velocity, "motor velocity limits", "motor_velocity")?;
    let limits = robot.motor_velocity_limits(motor_velocity.as_deref()).py()?;
    let springs = ElasticJoints::from_stiffness(robot, &stiffness, &phi_max).py()?;
    let springs = match (damping_ratio, convert::per_joint(damping, "joint damping", "damping")?) {
        (Some(_), Some(_)) => return Err(value_error("give damping_ratio or damping, not both")),
        (_, Some(d)) => springs.with_damping(robot, &d).py()?,
        (Some(ratio), None) => {
            let k = springs.stiffness().map(<[f64]>::to_vec).unwrap_or_default();
            let d = proportional_damping(robot, &q, &k, ratio).py()?;
            springs.with_damping(robot, &d).py()?
        }
        (None, None) => springs,
    };
    let settings = SimulationSettings { dt, max_time, ..SimulationSettings::default() };
    let (braking, holding) = py
        .detach(|| {
            let braking = simulate_braking(robot, &springs, &limits, &q, &qd, &theta, &settings)?;
            let holding = simulate_holding(robot, &springs, &q, &qd, &theta, &SimulationSettings { record_trajectory: false, ..settings })?;
            Ok::<_, esg_core::Error>((braking, holding))
        })
        .py()?;
    let out = PyDict::new(py);
    out.set_item("status", braking.status.as_str())?;
    out.set_item("braking_time", braking.braking_time)?;
    out.set_item("holding_time", holding.braking_time)?;
    out.set_item("holding_status", holding.status.as_str())?;
    out.set_item("max_deflection", braking.max_deflection)?;
    out.set_item("max_deflection_ratio", braking.max_deflection_ratio)?;
    out.set_item("max_motor_velocity", braking.max_motor_velocity)?;
    out.set_item("max_motor_velocity_ratio", braking.max_motor_velocity_ratio)?;
    let steps = braking.trajectory.len();
    let trajectory = PyDict::new(py);
    trajectory.set_item("t", convert::to_numpy(py, braking.trajectory.iter().map(|s| s.t).collect(), &[steps])?)?;
    type Field = fn(&esg_core::control::TrajectorySample) -> &[f64];
    let fields: [(&str, Field); 4] = [("q", |s| &s.q), ("qd", |s| &s.qd), ("theta", |s| &s.theta), ("theta_dot", |s| &s.theta_dot)];
    for (name, field) in fields {
        let data: Vec<f64> = braking.trajectory.iter().flat_map(|s| field(s).iter().copied()).collect();
        trajectory.set_item(name, convert::to_numpy(py, data, &[steps, n])?)?;
    }
    out.set_item("trajectory", trajectory)?;
    Ok(out.into_any())
}
