//! `esg.Robot`: the esg-core chain loaded from URDF, with kinematics and dynamics on single
//! configurations and on (N, n) batches.

use std::path::PathBuf;

use esg_core::{ChainOptions, Robot};
use pyo3::prelude::*;

use crate::convert::{self, JointBatch};
use crate::errors::{esg_error, IntoPyResult};

/// A serial chain of revolute, continuous and prismatic joints from a base link to a TCP link, with
/// the inertia each joint moves (fixed joints merged, off-chain branches frozen as rigid bodies).
#[pyclass(name = "Robot", module = "esg", frozen)]
pub struct PyRobot {
    pub(crate) inner: Robot,
}

fn options(tcp: Option<String>, base: Option<String>, tcp_offset: Option<&Bound<'_, PyAny>>) -> PyResult<ChainOptions> {
    let tcp_offset = tcp_offset.map(|o| convert::fixed_vector::<3>(o, "TCP offset", "tcp_offset")).transpose()?;
    Ok(ChainOptions { base, tcp, tcp_offset })
}

/// Checks every row of a batch with `check` (esg-core's validation); for a batch the row index is
/// appended to the message.
fn check_rows(batch: &JointBatch, n: usize, check: impl Fn(&[f64]) -> esg_core::Result<()>) -> PyResult<()> {
    for (k, row) in batch.rows(n).enumerate() {
        if let Err(e) = check(row) {
            return Err(if batch.batched { crate::errors::esg_error_msg(format!("{e} (row {k})")) } else { esg_error(e) });
        }
    }
    Ok(())
}

impl PyRobot {
    /// Validated joint positions, one vector or a batch.
    fn configurations(&self, q: &Bound<'_, PyAny>) -> PyResult<JointBatch> {
        let n = self.inner.dof();
        let batch = convert::joint_vectors(q, n, "joint positions q", "q")?;
        check_rows(&batch, n, |row| self.inner.check_configuration(row))?;
        Ok(batch)
    }

    /// Evaluates `f` on every configuration (GIL released for batches) and stacks the results of
    /// shape `item_shape`. esg-core's kinematics and dynamics return raw numbers; a result that is not
    /// finite (finite inputs whose products overflow double precision) raises `EsgError`, naming
    /// `function` and the inputs of the row (`inputs(k)`, e.g. "q = [...]").
    fn map_rows<'py>(
        &self,
        py: Python<'py>,
        batch: &JointBatch,
        item_shape: &[usize],
        function: &str,
        inputs: impl Fn(usize) -> String,
        f: impl Fn(usize, &[f64], &mut Vec<f64>) + Send + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.inner.dof();
        let count = batch.count(n);
        let item_len: usize = item_shape.iter().product();
        // Err(k): the result of row k is not finite.
        let run = || -> Result<Vec<f64>, usize> {
            let mut out = Vec::with_capacity(count * item_len);
            for (k, row) in batch.rows(n).enumerate() {
                let start = out.len();
                f(k, row, &mut out);
                if !out[start..].iter().all(|v| v.is_finite()) {
                    return Err(k);
                }
            }
            Ok(out)
        };
        let result = if batch.batched { py.detach(run) } else { run() };
        let out = result.map_err(|k| {
            let row = if batch.batched { format!(" (row {k})") } else { String::new() };
            crate::errors::esg_error_msg(format!(
                "{function}: the result is not finite for {} (the inputs overflow double precision){row}",
                inputs(k)
            ))
        })?;
        if batch.batched {
            let shape: Vec<usize> = std::iter::once(count).chain(item_shape.iter().copied()).collect();
            convert::to_numpy(py, out, &shape)
        } else {
            convert::to_numpy(py, out, item_shape)
        }
    }
}

/// "q = [0.1, 0.2]" for messages.
fn named(name: &str, values: &[f64]) -> String {
    format!("{name} = {values:?}")
}

#[pymethods]
impl PyRobot {
    /// Loads the chain from a URDF file (meshes are never opened).
    #[staticmethod]
    #[pyo3(signature = (path, tcp=None, base=None, tcp_offset=None))]
    fn from_urdf(path: PathBuf, tcp: Option<String>, base: Option<String>, tcp_offset: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let options = options(tcp, base, tcp_offset)?;
        Ok(Self { inner: Robot::from_urdf_file(path, &options).py()? })
    }

    /// Loads the chain from URDF text.
    #[staticmethod]
    #[pyo3(signature = (text, tcp=None, base=None, tcp_offset=None))]
    fn from_urdf_string(text: &str, tcp: Option<String>, base: Option<String>, tcp_offset: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let options = options(tcp, base, tcp_offset)?;
        Ok(Self { inner: Robot::from_urdf_str(text, &options).py()? })
    }

    /// Robot name from the URDF.
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// Number of movable joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Movable joint names, base to TCP.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names()
    }

    /// Joint types ("revolute", "continuous", "prismatic"), base to TCP.
    #[getter]
    fn joint_types(&self) -> Vec<String> {
        self.inner.joints().iter().map(|j| j.kind.to_string()).collect()
    }

    /// Base link name.
    #[getter]
    fn base_link(&self) -> &str {
        self.inner.base_link()
    }

    /// TCP link name.
    #[getter]
    fn tcp_link(&self) -> &str {
        self.inner.tcp_link()
    }

    /// TCP point in the TCP link frame [m], shape (3,).
    #[getter]
    fn tcp_offset<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::to_numpy(py, self.inner.tcp_offset().to_vec(), &[3])
    }

    /// Motor velocity limits θ̇max from the URDF `<limit velocity>`, shape (n,); raises `EsgError`
    /// when a joint has none.
    #[getter]
    fn motor_velocity_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let limits = self.inner.motor_velocity_limits(None).py()?;
        convert::to_numpy(py, limits, &[self.inner.dof()])
    }

    /// Joint position limits, shape (n, 2), rows (lower, upper); (-inf, inf) for a joint without
    /// limits (continuous).
    #[getter]
    fn position_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let data = self
            .inner
            .joints()
            .iter()
            .flat_map(|j| {
                let (lo, hi) = j.position_limits.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
                [lo, hi]
            })
            .collect();
        convert::to_numpy(py, data, &[self.inner.dof(), 2])
    }

    /// TCP pose in the base frame as a 4×4 homogeneous matrix (the TCP link orientation, the
    /// translation at the TCP point). `q` (n,) → (4, 4); `q` (N, n) → (N, 4, 4).
    fn fk<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let batch = self.configurations(q)?;
        let n = self.inner.dof();
        let inputs = |k: usize| named("q", batch.row(n, k));
        self.map_rows(py, &batch, &[4, 4], "fk", inputs, |_, row, out| {
            let h = self.inner.forward_kinematics(row).to_homogeneous();
            for i in 0..4 {
                out.extend(h.row(i).iter());
            }
        })
    }

    /// Geometric Jacobian [J_v; J_ω] of the TCP point in the base frame, translational rows first.
    /// `q` (n,) → (6, n); `q` (N, n) → (N, 6, n).
    fn jacobian<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let batch = self.configurations(q)?;
        let n = self.inner.dof();
        let inputs = |k: usize| named("q", batch.row(n, k));
        self.map_rows(py, &batch, &[6, n], "jacobian", inputs, |_, row, out| convert::push_rows(out, &self.inner.jacobian(row)))
    }

    /// Joint-space mass matrix M(q) (composite rigid body algorithm).
    /// `q` (n,) → (n, n); `q` (N, n) → (N, n, n).
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let batch = self.configurations(q)?;
        let n = self.inner.dof();
        let inputs = |k: usize| named("q", batch.row(n, k));
        self.map_rows(py, &batch, &[n, n], "mass_matrix", inputs, |_, row, out| convert::push_rows(out, &self.inner.mass_matrix(row)))
    }

    /// Coriolis and centrifugal torques C(q, q̇) q̇ (gravity-free recursive Newton–Euler with q̈ = 0).
    /// `q`, `qd` (n,) → (n,); `q`, `qd` (N, n) → (N, n).
    fn coriolis<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let batch = self.configurations(q)?;
        let n = self.inner.dof();
        let velocities = convert::joint_vectors(qd, n, "joint velocities qd", "qd")?;
        if velocities.batched != batch.batched || velocities.count(n) != batch.count(n) {
            return Err(crate::errors::value_error(format!(
                "q and qd must have the same shape: q has {} row(s) of {n} values{}, qd has {} row(s){}",
                batch.count(n),
                if batch.batched { " (2-D)" } else { " (1-D)" },
                velocities.count(n),
                if velocities.batched { " (2-D)" } else { " (1-D)" },
            )));
        }
        check_rows(&velocities, n, |row| match row.iter().find(|v| !v.is_finite()) {
            Some(&value) => Err(esg_core::Error::NotFinite { what: "joint velocity".into(), value }),
            None => Ok(()),
        })?;
        let inputs = |k: usize| format!("{} and {}", named("q", batch.row(n, k)), named("q̇", velocities.row(n, k)));
        self.map_rows(py, &batch, &[n], "coriolis", inputs, |k, row, out| out.extend(self.inner.coriolis(row, velocities.row(n, k)).iter()))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name='{}', dof={}, base_link='{}', tcp_link='{}')",
            self.inner.name(),
            self.inner.dof(),
            self.inner.base_link(),
            self.inner.tcp_link()
        )
    }
}
