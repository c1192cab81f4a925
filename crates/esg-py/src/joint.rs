//! `esg.Joint`: the 1-DOF visco-elastic joint of paper 001 (esg_core::joint::ViscoElasticJoint).

use esg_core::joint::{JointDamping, MaxSpeedBound, ViscoElasticJoint};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;

use crate::errors::{value_error, IntoPyResult};

/// A link of inertia M on a spring of stiffness K with damping, deflection limited to φmax, driven by a
/// motor that is a velocity source |θ̇| ≤ u_max (paper 001). States are [q̇, φ].
#[pyclass(name = "Joint", module = "esg", frozen)]
pub struct PyJoint {
    inner: ViscoElasticJoint,
}

fn state(x: [f64; 2]) -> PyResult<[f64; 2]> {
    if x.iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(crate::errors::esg_error_msg(format!("state [q̇, φ] must be finite, got {x:?}")))
    }
}

#[pymethods]
impl PyJoint {
    #[new]
    #[pyo3(signature = (inertia, stiffness, phi_max, motor_velocity, *, damping_ratio=None, damping=None))]
    fn new(
        inertia: f64,
        stiffness: f64,
        phi_max: f64,
        motor_velocity: f64,
        damping_ratio: Option<f64>,
        damping: Option<f64>,
    ) -> PyResult<Self> {
        let damping = match (damping_ratio, damping) {
            (Some(_), Some(_)) => return Err(value_error("give damping_ratio or damping, not both")),
            (_, Some(dj)) => JointDamping::Coefficient(dj),
            (Some(d), None) => JointDamping::Ratio(d),
            (None, None) => JointDamping::Ratio(0.0),
        };
        Ok(Self { inner: ViscoElasticJoint::new(inertia, stiffness, damping, phi_max, motor_velocity).py()? })
    }

    #[getter]
    fn inertia(&self) -> f64 {
        self.inner.inertia()
    }
    #[getter]
    fn stiffness(&self) -> f64 {
        self.inner.stiffness()
    }
    #[getter]
    fn damping_ratio(&self) -> f64 {
        self.inner.damping_ratio()
    }
    #[getter]
    fn damping(&self) -> f64 {
        self.inner.damping_coefficient()
    }
    #[getter]
    fn phi_max(&self) -> f64 {
        self.inner.phi_max()
    }
    #[getter]
    fn motor_velocity(&self) -> f64 {
        self.inner.u_max()
    }
    #[getter]
    fn omega(&self) -> f64 {
        self.inner.omega()
    }
    #[getter]
    fn omega_d(&self) -> f64 {
        self.inner.omega_d()
    }
    #[getter]
    fn sqrt_esl(&self) -> f64 {
        self.inner.sqrt_esl()
    }
    /// The maximum link speed from rest, the smaller of (19) and (22).
    #[getter]
    fn max_speed(&self) -> f64 {
        self.inner.max_speed().speed
    }
    /// "limit_cycle" or "deflection": which of (19) and (22) binds.
    #[getter]
    fn max_speed_bound(&self) -> &'static str {
        match self.inner.max_speed().bound {
            MaxSpeedBound::LimitCycle => "limit_cycle",
            MaxSpeedBound::Deflection => "deflection",
        }
    }
    #[getter]
    fn max_speed_limit_cycle(&self) -> Option<f64> {
        self.inner.max_speed_limit_cycle()
    }
    #[getter]
    fn max_speed_deflection(&self) -> f64 {
        self.inner.max_speed_deflection_bounded()
    }
    #[getter]
    fn deflection_at_max_speed(&self) -> f64 {
        self.inner.deflection_at_max_speed()
    }
    #[getter]
    fn reaching_case(&self) -> &'static str {
        self.inner.reaching_case().as_str()
    }
    #[getter]
    fn braking_case(&self) -> &'static str {
        self.inner.braking_case().as_str()
    }
    #[getter]
    fn region(&self) -> &'static str {
        self.inner.design_region().as_str()
    }

    fn is_reachable(&self, x: [f64; 2]) -> PyResult<bool> {
        Ok(self.inner.is_reachable(state(x)?))
    }
    fn is_brakable(&self, x: [f64; 2]) -> PyResult<bool> {
        Ok(self.inner.is_brakable(state(x)?))
    }
    /// Minimum time from rest to `x` [s], None if `x` is not reachable.
    fn min_time_to_reach(&self, x: [f64; 2]) -> PyResult<Option<f64>> {
        let x = state(x)?;
        Ok(if self.inner.is_reachable(x) { self.inner.min_time_to_reach(x) } else { None })
    }
    /// Minimum time from `x` to rest [s], None if `x` is not brakable.
    fn min_time_to_brake(&self, x: [f64; 2]) -> PyResult<Option<f64>> {
        let x = state(x)?;
        Ok(if self.inner.is_brakable(x) { self.inner.min_time_to_brake(x) } else { None })
    }
    /// The time-optimal input u = θ̇ at `x` that brakes the joint to rest (closed-form feedback law).
    fn braking_control(&self, x: [f64; 2]) -> PyResult<f64> {
        Ok(self.inner.braking_control(state(x)?))
    }
    /// The boundary of the reachable set as an (n, 2) array of [q̇, φ] (a closed polyline).
    #[pyo3(signature = (n_points=400))]
    fn reachable_boundary<'py>(&self, py: Python<'py>, n_points: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        polyline(py, self.inner.reachable_boundary(n_points))
    }
    /// The boundary of the brakable set as an (n, 2) array of [q̇, φ] (a closed polyline).
    #[pyo3(signature = (n_points=400))]
    fn brakable_boundary<'py>(&self, py: Python<'py>, n_points: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        polyline(py, self.inner.brakable_boundary(n_points))
    }

    fn __repr__(&self) -> String {
        format!(
            "Joint(inertia={}, stiffness={}, phi_max={}, motor_velocity={}, damping_ratio={})",
            self.inner.inertia(),
            self.inner.stiffness(),
            self.inner.phi_max(),
            self.inner.u_max(),
            self.inner.damping_ratio()
        )
    }
}

fn polyline(py: Python<'_>, points: Vec<[f64; 2]>) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let n = points.len();
    let flat: Vec<f64> = points.into_iter().flatten().collect();
    let array = Array2::from_shape_vec((n, 2), flat).map_err(|e| value_error(e.to_string()))?;
    Ok(array.into_pyarray(py))
}
