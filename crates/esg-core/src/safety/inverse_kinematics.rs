//! Position inverse kinematics of the TCP: damped least squares (Levenberg–Marquardt) inside the joint
//! limits.
//!
//! Written here rather than taken from a crate: the IK crates of the Rust ecosystem (`k`, `urdf-viz`'s
//! solvers) carry their own robot models, and a Safety Map needs thousands of solves on esg's own
//! [`Robot`]/[`Workspace`], allocation-free, with the joint limits as hard bounds.

use nalgebra::{Matrix3, Vector3};

use crate::error::{ensure_finite, Error, Result};
use crate::robot::{JointKind, Robot};
use crate::workspace::Workspace;

/// Options of [`InverseKinematics`], built and validated by [`IkSettings::builder`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSettings {
    max_iterations: usize,
    tolerance: Option<f64>,
    max_step: f64,
}

impl Default for IkSettings {
    /// 200 iterations, tolerance 1e-7 of the robot's reach, steps of at most 0.5 rad (or 0.5 of the
    /// reach, for prismatic joints).
    fn default() -> Self {
        Self { max_iterations: 200, tolerance: None, max_step: 0.5 }
    }
}

impl IkSettings {
    /// A builder starting from the defaults.
    pub fn builder() -> IkSettingsBuilder {
        IkSettingsBuilder(Self::default())
    }

    /// The iteration limit of one solve.
    pub fn max_iterations(&self) -> usize {
        self.max_iterations
    }
}

/// Builds [`IkSettings`]; [`IkSettingsBuilder::build`] checks the values.
#[derive(Clone, Copy, Debug)]
pub struct IkSettingsBuilder(IkSettings);

impl IkSettingsBuilder {
    /// Iteration limit of one solve (≥ 1).
    pub fn max_iterations(mut self, iterations: usize) -> Self {
        self.0.max_iterations = iterations;
        self
    }

    /// Position tolerance \[m\] (positive; default 1e-7 of the robot's reach).
    pub fn tolerance(mut self, metres: f64) -> Self {
        self.0.tolerance = Some(metres);
        self
    }

    /// Largest joint step of one iteration \[rad\] (positive; prismatic joints: this fraction of the reach).
    pub fn max_step(mut self, radians: f64) -> Self {
        self.0.max_step = radians;
        self
    }

    /// The settings, or an error naming the value out of range.
    pub fn build(self) -> Result<IkSettings> {
        let s = self.0;
        if s.max_iterations == 0 {
            return Err(Error::OutOfRange { what: "IK iteration limit".into(), requirement: "at least 1".into(), value: 0.0 });
        }
        for (what, value) in [("IK tolerance", s.tolerance.unwrap_or(1.0)), ("IK step limit", s.max_step)] {
            ensure_finite(what, &[value])?;
            if value <= 0.0 {
                return Err(Error::OutOfRange { what: what.into(), requirement: "positive".into(), value });
            }
        }
        Ok(s)
    }
}

/// How one solve ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IkStatus {
    /// The TCP is within the tolerance of the target.
    Converged {
        /// Iterations used.
        iterations: usize,
    },
    /// The iteration limit was reached, or no step reduced the error any more (a target out of reach,
    /// or one the joint limits forbid from this seed).
    NotConverged {
        /// The remaining distance to the target \[m\].
        residual: f64,
    },
}

/// Damped least-squares position IK of the TCP within the joint limits:
///
/// ```text
///     Δq_F = J_Fᵀ (J_F J_Fᵀ + λ² I₃)⁻¹ e,   e = p* − p(q),   q ← Π(q + Δq)
/// ```
///
/// J_F is J_v(q) with the columns of the joints held at a limit (those whose descent direction
/// (J_vᵀ e)_i points out of the box) zeroed, Π the projection onto the joint limits. λ² is relative to
/// the scale of J_v J_vᵀ (trace / 3) and adapted Levenberg–Marquardt style: halved after a step that
/// lowers ‖e‖, multiplied by 4 and the step retried otherwise. The orientation of the TCP is free: the
/// Safety Map asks for every configuration that puts the TCP at a point.
///
/// Continuous joints (and revolute joints without valid limits) are unbounded. After
/// [`InverseKinematics::new`], [`InverseKinematics::solve`] makes no heap allocation.
#[derive(Clone, Debug)]
pub struct InverseKinematics {
    settings: IkSettings,
    tolerance: f64,
    reach: f64,
    lower: Vec<f64>,
    upper: Vec<f64>,
    workspace: Workspace,
    q: Vec<f64>,
    trial: Vec<f64>,
    step: Vec<f64>,
    free: Vec<bool>,
}

impl InverseKinematics {
    /// A solver for `robot`.
    pub fn new(robot: &Robot, settings: IkSettings) -> Self {
        let (lower, upper) = joint_bounds(robot);
        let reach = robot_reach(robot);
        let n = robot.dof();
        Self {
            settings,
            tolerance: settings.tolerance.unwrap_or(1e-7 * reach),
            reach,
            lower,
            upper,
            workspace: Workspace::new(robot),
            q: vec![0.0; n],
            trial: vec![0.0; n],
            step: vec![0.0; n],
            free: vec![true; n],
        }
    }

    /// The position tolerance in use \[m\].
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Lower joint bounds (−∞ for unbounded joints).
    pub fn lower_bounds(&self) -> &[f64] {
        &self.lower
    }

    /// Upper joint bounds (+∞ for unbounded joints).
    pub fn upper_bounds(&self) -> &[f64] {
        &self.upper
    }

    /// The configuration of the last solve (the solution when it converged, else the best iterate).
    pub fn solution(&self) -> &[f64] {
        &self.q
    }

    /// Moves the TCP of `robot` to `target` (base frame) starting from `seed` (projected onto the joint
    /// limits first). The configuration is [`InverseKinematics::solution`].
    pub fn solve(&mut self, robot: &Robot, target: &[f64; 3], seed: &[f64]) -> Result<IkStatus> {
        robot.check_configuration(seed)?;
        ensure_finite("IK target", target)?;
        let target = Vector3::from(*target);
        for ((q, &s), (&lo, &hi)) in self.q.iter_mut().zip(seed).zip(self.lower.iter().zip(&self.upper)) {
            *q = s.clamp(lo, hi);
        }
        let mut error = self.position_error(robot, &target)?;
        let mut mu = 1e-3;
        let max_step = self.settings.max_step;
        for iteration in 0..self.settings.max_iterations {
            let distance = error.norm();
            if distance <= self.tolerance {
                return Ok(IkStatus::Converged { iterations: iteration });
            }
            // Free joints: zero the columns of those held at a limit by the descent direction J_vᵀ e.
            let jacobian = self.workspace.jacobian();
            let mut jjt = Matrix3::zeros();
            for i in 0..self.q.len() {
                let column = Vector3::new(jacobian[(0, i)], jacobian[(1, i)], jacobian[(2, i)]);
                let descent = column.dot(&error);
                let held = (self.q[i] <= self.lower[i] && descent < 0.0) || (self.q[i] >= self.upper[i] && descent > 0.0);
                self.free[i] = !held;
                if !held {
                    jjt += column * column.transpose();
                }
            }
            if jjt.trace() <= 0.0 {
                return Ok(IkStatus::NotConverged { residual: distance });
            }
            let scale = jjt.trace() / 3.0;
            // Levenberg–Marquardt: retry with more damping until the error falls.
            let mut improved = false;
            while mu < 1e12 {
                let damped = jjt + Matrix3::identity() * (mu * scale);
                let Some(z) = damped.cholesky().map(|c| c.solve(&error)) else {
                    mu *= 4.0;
                    continue;
                };
                let jacobian = self.workspace.jacobian();
                let mut largest: f64 = 0.0;
                for i in 0..self.q.len() {
                    self.step[i] =
                        if self.free[i] { jacobian[(0, i)] * z[0] + jacobian[(1, i)] * z[1] + jacobian[(2, i)] * z[2] } else { 0.0 };
                    let limit = if robot.joints()[i].kind == JointKind::Prismatic { max_step * self.reach } else { max_step };
                    largest = largest.max(self.step[i].abs() / limit);
                }
                let shrink = if largest > 1.0 { 1.0 / largest } else { 1.0 };
                for i in 0..self.q.len() {
                    self.trial[i] = (self.q[i] + shrink * self.step[i]).clamp(self.lower[i], self.upper[i]);
                }
                std::mem::swap(&mut self.q, &mut self.trial);
                let trial_error = self.position_error(robot, &target)?;
                if trial_error.norm() < distance {
                    error = trial_error;
                    mu = (mu * 0.5).max(1e-9);
                    improved = true;
                    break;
                }
                std::mem::swap(&mut self.q, &mut self.trial);
                mu *= 4.0;
            }
            if !improved {
                // Restore the workspace to the best iterate.
                self.position_error(robot, &target)?;
                return Ok(IkStatus::NotConverged { residual: distance });
            }
        }
        let residual = error.norm();
        Ok(if residual <= self.tolerance {
            IkStatus::Converged { iterations: self.settings.max_iterations }
        } else {
            IkStatus::NotConverged { residual }
        })
    }

    /// e = p* − p(q) at `self.q`, updating the frames and J.
    fn position_error(&mut self, robot: &Robot, target: &Vector3<f64>) -> Result<Vector3<f64>> {
        self.workspace.update_kinematics(robot, &self.q)?;
        self.workspace.compute_jacobian(robot);
        Ok(target - self.workspace.tcp_pose().translation)
    }
}

/// The joint limits as bounds: (lower, upper), ±∞ for continuous joints and joints without valid limits.
pub(crate) fn joint_bounds(robot: &Robot) -> (Vec<f64>, Vec<f64>) {
    robot
        .joints()
        .iter()
        .map(|j| match (j.kind, j.position_limits) {
            (JointKind::Continuous, _) | (_, None) => (f64::NEG_INFINITY, f64::INFINITY),
            (_, Some((lo, hi))) => (lo, hi),
        })
        .unzip()
}

/// A length scale of the robot: the sum of the joint-to-joint distances, the travel of the prismatic
/// joints and the TCP offset [m] (at least 1e-300, so tolerances relative to it stay positive).
pub(crate) fn robot_reach(robot: &Robot) -> f64 {
    let links: f64 = robot.joints().iter().skip(1).map(|j| j.origin.translation.norm()).sum::<f64>()
        + robot
            .joints()
            .iter()
            .filter(|j| j.kind == JointKind::Prismatic)
            .filter_map(|j| j.position_limits.map(|(lo, hi)| lo.abs().max(hi.abs())))
            .sum::<f64>();
    let tcp = robot.tcp_frame.translation.norm() + robot.tcp_offset.norm();
    (links + tcp).max(1e-300)
}
