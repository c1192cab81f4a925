//! The reusable per-configuration data of a robot — Pinocchio's `Data` beside its `Model` ([`Robot`]).

use nalgebra::{DMatrix, DVector, RealField};

mod joint_tangent;

use crate::dynamics::cholesky::{cholesky_into, cholesky_solve_in_place};
use crate::dynamics::mass_matrix::crba_into;
use crate::dynamics::rnea::rnea_into;
use crate::dynamics::rnea_derivatives::RneaDerivatives;
use crate::dynamics::spatial::{body_inertias_into, joint_axes_into, Force, Motion, WorldInertia};
use crate::error::{Error, Result};
use crate::kinematics::forward::joint_frames_into;
use crate::kinematics::jacobian::jacobian_into;
use crate::robot::{Pose, Robot};

/// Everything esg computes at one configuration, in storage owned by the caller and reused for the
/// next configuration: joint frames, world motion axes and body inertias, the TCP pose, J(q), M(q), its
/// Cholesky factor, and the result vector of the dynamics calls.
///
/// ```
/// # use esg_core::{ChainOptions, Robot, Workspace};
/// # let robot = Robot::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/arm7.urdf"), &ChainOptions::default())?;
/// let mut ws: Workspace = Workspace::new(&robot); // f64; allocates once
/// for q in [[0.1; 7], [0.2; 7]] {
///     ws.update(&robot, &q)?; // frames once, then J and M: no allocation
///     let qdd = ws.forward_dynamics(&robot, &[0.0; 7], &[1.0; 7])?; // no allocation
///     assert!(qdd[0].is_finite() && ws.jacobian()[(0, 0)].is_finite());
/// }
/// # Ok::<(), esg_core::Error>(())
/// ```
///
/// After [`Workspace::new`], [`Workspace::update`], [`Workspace::coriolis`],
/// [`Workspace::inverse_dynamics`], [`Workspace::forward_dynamics`] and [`Workspace::cholesky`] make
/// no heap allocation (tested with a counting allocator in `tests/allocations.rs`), except to build an
/// error. Generic over the scalar: the same workspace runs on dual numbers.
#[derive(Clone, Debug)]
pub struct Workspace<T: RealField + Copy = f64> {
    frames: Vec<Pose<T>>,
    axes: Vec<Motion<T>>,
    inertias: Vec<WorldInertia<T>>,
    forces: Vec<Force<T>>,
    tcp: Pose<T>,
    jacobian: DMatrix<T>,
    mass_matrix: DMatrix<T>,
    cholesky: DMatrix<T>,
    /// Whether `cholesky` factors the current `mass_matrix`.
    factored: bool,
    result: DVector<T>,
}

impl Workspace<f64> {
    /// ∂τ/∂q into `d_q` and ∂τ/∂q̇ into `d_qd` (n × n each) of τ = ID(q, q̇, q̈) = M(q)q̈ + C(q, q̇)q̇ at
    /// the configuration of the last update, by the tangent passes of recursive Newton–Euler
    /// ([`crate::dynamics::rnea_derivatives`]; `derivatives` is their storage).
    pub(crate) fn inverse_dynamics_derivatives(
        &self,
        derivatives: &mut RneaDerivatives,
        qd: &[f64],
        qdd: &[f64],
        d_q: &mut DMatrix<f64>,
        d_qd: &mut DMatrix<f64>,
    ) -> Result<()> {
        let n = self.dof();
        crate::error::ensure_count("joints of the Newton–Euler derivative storage", derivatives.dof(), n)?;
        crate::error::ensure_count("joint velocities q̇", qd.len(), n)?;
        crate::error::ensure_count("joint accelerations q̈", qdd.len(), n)?;
        for (what, matrix) in [("rows of ∂τ/∂q", &*d_q), ("rows of ∂τ/∂q̇", &*d_qd)] {
            crate::error::ensure_count(what, matrix.nrows(), n)?;
            crate::error::ensure_count(what, matrix.ncols(), n)?;
        }
        derivatives.compute(&self.axes, &self.inertias, qd, qdd, d_q, d_qd);
        Ok(())
    }
}

impl<T: RealField + Copy> Workspace<T> {
    /// Storage for `robot` (its number of joints), zero-filled.
    pub fn new(robot: &Robot) -> Self {
        let n = robot.dof();
        let zero_motion = Motion::zero();
        Self {
            frames: vec![Pose::identity(); n],
            axes: vec![zero_motion; n],
            inertias: vec![WorldInertia::zero(); n],
            forces: vec![Force::zero(); n],
            tcp: Pose::identity(),
            jacobian: DMatrix::zeros(6, n),
            mass_matrix: DMatrix::zeros(n, n),
            cholesky: DMatrix::zeros(n, n),
            factored: false,
            result: DVector::zeros(n),
        }
    }

    /// Number of joints the workspace is sized for.
    pub fn dof(&self) -> usize {
        self.frames.len()
    }

    /// Evaluates `robot` at `q` in one pass over the chain: joint frames, motion axes, body inertias and
    /// the TCP pose, then J(q) and M(q) (composite rigid body algorithm).
    pub fn update(&mut self, robot: &Robot, q: &[T]) -> Result<()> {
        self.update_kinematics(robot, q)?;
        self.compute_jacobian(robot);
        self.compute_mass_matrix();
        Ok(())
    }

    /// Only the frames, axes, inertias and TCP pose at `q` (what J, M and the dynamics are built from).
    pub fn update_kinematics(&mut self, robot: &Robot, q: &[T]) -> Result<()> {
        self.check(robot, "joint positions q", q.len())?;
        joint_frames_into(robot, q, &mut self.frames);
        self.kinematics_from_frames(robot);
        Ok(())
    }

    /// [`Workspace::update`] from the joint frames at some q computed by the caller (`frames`, as
    /// [`Robot::joint_frames`] gives them — then every number equals that of `update(robot, q)`): for
    /// a caller that needed the frames first, e.g. for the TCP position.
    pub(crate) fn update_from_frames(&mut self, robot: &Robot, frames: &[Pose<T>]) -> Result<()> {
        self.check(robot, "joint frames", frames.len())?;
        self.frames.copy_from_slice(frames);
        self.kinematics_from_frames(robot);
        self.compute_jacobian(robot);
        self.compute_mass_matrix();
        Ok(())
    }

    /// Axes, inertias and TCP pose from the current frames.
    fn kinematics_from_frames(&mut self, robot: &Robot) {
        joint_axes_into(robot, &self.frames, &mut self.axes);
        body_inertias_into(robot, &self.frames, &mut self.inertias);
        if let Some(last) = self.frames.last() {
            self.tcp = robot.tcp_pose(last);
        }
        self.factored = false;
    }

    /// J(q) from the current frames ([`Robot::jacobian`]'s formula).
    pub fn compute_jacobian(&mut self, robot: &Robot) {
        jacobian_into(robot, &self.frames, &self.tcp.translation, &mut self.jacobian);
    }

    /// M(q) from the current axes and inertias ([`crate::dynamics`]: composite rigid body algorithm).
    pub fn compute_mass_matrix(&mut self) {
        crba_into(&self.axes, &self.inertias, &mut self.mass_matrix);
        self.factored = false;
    }

    /// The TCP pose (orientation of the TCP link, translation at the TCP point).
    pub fn tcp_pose(&self) -> &Pose<T> {
        &self.tcp
    }

    /// The joint frames in the base frame.
    pub fn joint_frames(&self) -> &[Pose<T>] {
        &self.frames
    }

    /// The 6×n Jacobian [J_v; J_ω] of the last [`Workspace::update`].
    pub fn jacobian(&self) -> &DMatrix<T> {
        &self.jacobian
    }

    /// The n×n mass matrix of the last [`Workspace::update`].
    pub fn mass_matrix(&self) -> &DMatrix<T> {
        &self.mass_matrix
    }

    /// The lower Cholesky factor L of M = L Lᵀ (computed on first use after each update), or
    /// [`Error::SingularMassMatrix`] naming the first joint whose pivot is not positive.
    pub fn cholesky(&mut self, robot: &Robot) -> Result<&DMatrix<T>> {
        if !self.factored {
            cholesky_into(&self.mass_matrix, &mut self.cholesky)
                .map_err(|j| Error::SingularMassMatrix { joint: robot.joints()[j].name.clone() })?;
            self.factored = true;
        }
        Ok(&self.cholesky)
    }

    /// The Cholesky factor if [`Workspace::cholesky`] ran since the last update.
    pub fn cholesky_factor(&self) -> Option<&DMatrix<T>> {
        self.factored.then_some(&self.cholesky)
    }

    /// C(q, q̇) q̇ at the configuration of the last update (recursive Newton–Euler, gravity-free).
    pub fn coriolis(&mut self, qd: &[T]) -> Result<&DVector<T>> {
        self.inverse_dynamics(qd, None)
    }

    /// τ = M(q) q̈ + C(q, q̇) q̇ at the configuration of the last update (`qdd = None`: q̈ = 0).
    pub fn inverse_dynamics(&mut self, qd: &[T], qdd: Option<&[T]>) -> Result<&DVector<T>> {
        let n = self.dof();
        crate::error::ensure_count("joint velocities q̇", qd.len(), n)?;
        if let Some(qdd) = qdd {
            crate::error::ensure_count("joint accelerations q̈", qdd.len(), n)?;
        }
        rnea_into(&self.axes, &self.inertias, qd, qdd, &mut self.forces, &mut self.result);
        Ok(&self.result)
    }

    /// q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇) at the configuration of the last [`Workspace::update`].
    pub fn forward_dynamics(&mut self, robot: &Robot, qd: &[T], tau: &[T]) -> Result<&DVector<T>> {
        crate::error::ensure_count("joint torques τ", tau.len(), self.dof())?;
        self.cholesky(robot)?;
        self.inverse_dynamics(qd, None)?;
        for (r, &t) in self.result.iter_mut().zip(tau) {
            *r = t - *r;
        }
        cholesky_solve_in_place(&self.cholesky, &mut self.result);
        Ok(&self.result)
    }

    fn check(&self, robot: &Robot, what: &str, len: usize) -> Result<()> {
        crate::error::ensure_count("joints of the robot for this workspace", robot.dof(), self.dof())?;
        crate::error::ensure_count(what, len, self.dof())
    }
}
