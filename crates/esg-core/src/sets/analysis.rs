//! A robot evaluated at one configuration: everything the velocity sets are built from.

use std::sync::{Arc, OnceLock};

use nalgebra::{DMatrix, SymmetricEigen};

use super::{Hypothesis, Sense, TaskAxes, VelocitySet};
use crate::elastic::ElasticJoints;
use crate::error::{Error, Result};
use crate::geometry::Zonotope;
use crate::robot::Robot;
use crate::supported_range;
use crate::workspace::Workspace;

/// What a [`VelocityAnalysis`] evaluates besides the configuration: motor velocity limits (the URDF's
/// `<limit velocity>` unless overridden), the springs (needed by every hypothesis but the rigid TMP)
/// and the task axes. Built with [`AnalysisOptions::builder`]; checked against the robot (number of
/// values, supported magnitudes) by [`VelocityAnalysis::new`].
#[derive(Clone, Debug, PartialEq)]
pub struct AnalysisOptions {
    motor_velocity: Option<Vec<f64>>,
    springs: Option<ElasticJoints>,
    axes: TaskAxes,
}

impl Default for AnalysisOptions {
    /// URDF motor limits, no springs, task axes xyz.
    fn default() -> Self {
        Self { motor_velocity: None, springs: None, axes: TaskAxes::xyz() }
    }
}

impl AnalysisOptions {
    /// A builder starting from the defaults.
    pub fn builder() -> AnalysisOptionsBuilder {
        AnalysisOptionsBuilder(Self::default())
    }

    /// The motor velocity limits given (one value for all joints, or one per joint), if any.
    pub fn motor_velocity(&self) -> Option<&[f64]> {
        self.motor_velocity.as_deref()
    }

    /// The springs, if given.
    pub fn springs(&self) -> Option<&ElasticJoints> {
        self.springs.as_ref()
    }

    /// The task axes.
    pub fn axes(&self) -> &TaskAxes {
        &self.axes
    }
}

/// Builds [`AnalysisOptions`]: `AnalysisOptions::builder().springs(s).axes(TaskAxes::xyz()).build()`.
#[derive(Clone, Debug)]
pub struct AnalysisOptionsBuilder(AnalysisOptions);

impl AnalysisOptionsBuilder {
    /// Motor velocity limits θ̇max [rad/s, m/s]: one value for every joint, or one per joint.
    pub fn motor_velocity(mut self, limits: &[f64]) -> Self {
        self.0.motor_velocity = Some(limits.to_vec());
        self
    }

    /// Overrides the URDF limits when `limits` is `Some` (for callers holding an `Option`).
    pub fn motor_velocity_if(self, limits: Option<&[f64]>) -> Self {
        match limits {
            Some(limits) => self.motor_velocity(limits),
            None => self,
        }
    }

    /// The springs of the elastic joints.
    pub fn springs(mut self, springs: ElasticJoints) -> Self {
        self.0.springs = Some(springs);
        self
    }

    /// The springs when `springs` is `Some` (for callers holding an `Option`).
    pub fn springs_if(mut self, springs: Option<ElasticJoints>) -> Self {
        self.0.springs = springs.or(self.0.springs);
        self
    }

    /// The translational task axes (default xyz).
    pub fn axes(mut self, axes: TaskAxes) -> Self {
        self.0.axes = axes;
        self
    }

    /// The options. Their values are checked against the robot by [`VelocityAnalysis::new`]: how many
    /// limits a robot needs, and which magnitudes esg supports for it, depend on the robot.
    pub fn build(self) -> AnalysisOptions {
        self.0
    }
}

/// The robot at configuration q with its motor limits and springs: J(q), M(q) and its Cholesky factor,
/// computed once and shared by every velocity set.
///
/// It owns what it needs (the robot behind an [`Arc`], a [`Workspace`]): it is `Send + Sync + 'static`,
/// can live in a planner's state or move to another thread, and [`VelocityAnalysis::update`] moves it
/// to the next configuration reusing its storage.
#[derive(Clone, Debug)]
pub struct VelocityAnalysis {
    robot: Arc<Robot>,
    q: Vec<f64>,
    workspace: Workspace,
    motor_limits: Vec<f64>,
    elastic: Option<ElasticJoints>,
    axes: TaskAxes,
    /// J_v(task rows) · { |q̇ᵢ| ≤ θ̇maxᵢ }, the weak motor box that TMP and H2c share, built on first
    /// use at the current configuration.
    weak_motor_box: OnceLock<Zonotope>,
}

impl VelocityAnalysis {
    /// Evaluates `robot` at `q` with `options` (motor limits, springs, task axes), validated here.
    pub fn new(robot: &Robot, q: &[f64], options: &AnalysisOptions) -> Result<Self> {
        Self::with_shared_robot(Arc::new(robot.clone()), q, options)
    }

    /// [`VelocityAnalysis::new`] for a robot already shared (no copy of the model).
    pub fn with_shared_robot(robot: Arc<Robot>, q: &[f64], options: &AnalysisOptions) -> Result<Self> {
        robot.check_configuration(q)?;
        let motor_limits = robot.motor_velocity_limits(options.motor_velocity())?;
        if let Some(springs) = options.springs() {
            crate::error::ensure_count("spring energies (one per joint)", springs.energy().len(), robot.dof())?;
        }
        let workspace = Workspace::new(&robot);
        let mut analysis = Self {
            robot,
            q: Vec::with_capacity(q.len()),
            workspace,
            motor_limits,
            elastic: options.springs().cloned(),
            axes: options.axes().clone(),
            weak_motor_box: OnceLock::new(),
        };
        analysis.update(q)?;
        Ok(analysis)
    }

    /// Moves the analysis to configuration `q` (same robot, limits, springs and axes), reusing its
    /// storage: J, M and the Cholesky factor are recomputed in place. On error (a bad q, a mass matrix
    /// that is not positive definite there) the analysis stays at its previous configuration.
    pub fn update(&mut self, q: &[f64]) -> Result<()> {
        self.update_with_frames(q, None)
    }

    /// [`VelocityAnalysis::update`], with the joint frames at `q` when the caller has them already
    /// (`Robot::joint_frames(q)`: the same numbers as computing them here; that caller has checked
    /// `q` with [`Robot::check_configuration`]).
    pub(crate) fn update_with_frames(&mut self, q: &[f64], frames: Option<&[crate::robot::Pose<f64>]>) -> Result<()> {
        if frames.is_none() {
            self.robot.check_configuration(q)?;
        }
        self.weak_motor_box = OnceLock::new();
        let kinematics = match frames {
            Some(frames) => self.workspace.update_from_frames(&self.robot, frames),
            None => self.workspace.update(&self.robot, q),
        };
        let evaluated = kinematics.and_then(|()| self.workspace.cholesky(&self.robot).map(|_| ()));
        match evaluated {
            Ok(()) => {
                self.q.clear();
                self.q.extend_from_slice(q);
                Ok(())
            }
            Err(error) => {
                if !self.q.is_empty() {
                    // The previous configuration evaluated and factored before: restore it.
                    self.workspace.update(&self.robot, &self.q)?;
                    self.workspace.cholesky(&self.robot)?;
                }
                Err(error)
            }
        }
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The robot, shared.
    pub fn shared_robot(&self) -> &Arc<Robot> {
        &self.robot
    }

    /// Joint positions q.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The 6×n Jacobian J(q).
    pub fn jacobian(&self) -> &DMatrix<f64> {
        self.workspace.jacobian()
    }

    /// The mass matrix M(q).
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        self.workspace.mass_matrix()
    }

    /// Lower Cholesky factor L of M = L Lᵀ.
    pub fn cholesky_l(&self) -> &DMatrix<f64> {
        self.workspace.cholesky_factor().expect("factored by update(), which every constructor runs")
    }

    /// Motor velocity limits θ̇max.
    pub fn motor_limits(&self) -> &[f64] {
        &self.motor_limits
    }

    /// The springs, if given.
    pub fn elastic(&self) -> Option<&ElasticJoints> {
        self.elastic.as_ref()
    }

    /// The task axes.
    pub fn axes(&self) -> &TaskAxes {
        &self.axes
    }

    /// J_v restricted to the task rows (d×n).
    pub fn task_jacobian(&self) -> DMatrix<f64> {
        self.jacobian().select_rows(self.axes.rows())
    }

    /// The angular rows J_ω (3×n).
    pub fn angular_jacobian(&self) -> DMatrix<f64> {
        self.jacobian().rows(3, 3).into_owned()
    }

    /// [J_v(task rows); J_ω] ((d+3)×n): the map whose image, sliced at ω = 0, is a strong-sense set.
    pub fn combined_jacobian(&self) -> DMatrix<f64> {
        let rows: Vec<usize> = self.axes.rows().iter().copied().chain(3..6).collect();
        self.jacobian().select_rows(&rows)
    }

    /// The zonotope J_v(task rows) · { |q̇ᵢ| ≤ θ̇maxᵢ } ([`Zonotope::from_box`]), computed once per
    /// configuration for the weak sets of TMP and H2c.
    pub(crate) fn weak_motor_box(&self) -> &Zonotope {
        self.weak_motor_box.get_or_init(|| Zonotope::from_box(&self.task_jacobian(), &self.motor_limits))
    }

    /// The springs, or the error naming the hypothesis that needs them.
    pub(crate) fn require_elastic(&self, hypothesis: Hypothesis) -> Result<&ElasticJoints> {
        self.elastic.as_ref().ok_or_else(|| Error::MissingElastic { hypothesis: hypothesis.to_string() })
    }

    /// Box half-widths of the box hypotheses: θ̇max (TMP), θ̇max + √(2Uᵢ/mᵢ) (H2a with the link's own
    /// inertia about its axis, H2b with M_ii), paper 000 eq. (9).
    pub fn box_limits(&self, hypothesis: Hypothesis) -> Result<Vec<f64>> {
        match hypothesis {
            Hypothesis::Tmp | Hypothesis::H2c | Hypothesis::H2cSimple => Ok(self.motor_limits.clone()),
            Hypothesis::H2a | Hypothesis::H2b => {
                let energy = self.require_elastic(hypothesis)?.energy();
                (0..self.robot.dof())
                    .map(|i| {
                        let inertia = if hypothesis == Hypothesis::H2b { self.mass_matrix()[(i, i)] } else { self.link_inertia(i) };
                        if energy[i] == 0.0 {
                            Ok(self.motor_limits[i])
                        } else if inertia > 0.0 {
                            let limit = self.motor_limits[i] + (2.0 * energy[i] / inertia).sqrt();
                            let what = format!(
                                "{hypothesis} joint speed bound θ̇max + √(2U/m) of joint '{}' (m = {inertia:e})",
                                self.robot.joints()[i].name
                            );
                            supported_range::JOINT_SPEED.check(&what, &[limit])?;
                            Ok(limit)
                        } else {
                            Err(Error::OutOfRange {
                                what: format!("inertia of the link moved by joint '{}' about its axis", self.robot.joints()[i].name),
                                requirement: "positive when the joint stores spring energy".into(),
                                value: inertia,
                            })
                        }
                    })
                    .collect()
            }
            Hypothesis::H1a | Hypothesis::H1b => Err(Error::OutOfRange {
                what: format!("box limits of {hypothesis}"),
                requirement: "asked of a box hypothesis".into(),
                value: f64::NAN,
            }),
        }
    }

    /// mᵢ of H2a (paper 000 eq. (9), "the link inertia about the current axis"): the inertia of the
    /// rigid body moved directly by joint i (link i with everything fixed to it, not the links beyond
    /// joint i + 1) about joint axis i; its mass for a prismatic joint.
    pub fn link_inertia(&self, i: usize) -> f64 {
        let joint = &self.robot.joints()[i];
        let body = &self.robot.bodies()[i].inertia;
        if joint.kind.is_rotational() {
            body.inertia_about_axis(&joint.axis.into_inner())
        } else {
            body.mass
        }
    }

    /// The energy V of the ellipsoid hypotheses: V_ch = ½ θ̇maxᵀ M θ̇max + U (H1a, eq. (4a)),
    /// V_f = V_ch + θ̇maxᵀ √(2M) √u_S (H1b, eq. (4b), √(2M) the symmetric square root, √u_S elementwise),
    /// U (the spring ellipsoid of H2c, eq. (10)).
    ///
    /// θ̇max enters as the vector of the positive limits, as in the paper. So V_ch and V_f depend on the
    /// sign convention of the joint axes, and the cross term θ̇maxᵀ √(2M) √u_S can be negative when
    /// √(2M) has negative off-diagonal entries — then V_f < V_ch and H1b lies inside H1a. The property
    /// tests found such robots (two joints with opposite axes); on the paper's 3R robot V_f > V_ch.
    pub fn ellipsoid_energy(&self, hypothesis: Hypothesis) -> Result<f64> {
        let elastic = self.require_elastic(hypothesis)?;
        if !matches!(hypothesis, Hypothesis::H1a | Hypothesis::H1b) {
            return Ok(elastic.total_energy());
        }
        let theta = nalgebra::DVector::from_column_slice(&self.motor_limits);
        let v_ch = 0.5 * theta.dot(&(self.mass_matrix() * &theta)) + elastic.total_energy();
        if hypothesis == Hypothesis::H1a {
            return Ok(v_ch);
        }
        let sqrt_2m = symmetric_sqrt(&(self.mass_matrix() * 2.0));
        let sqrt_u = nalgebra::DVector::from_iterator(elastic.energy().len(), elastic.energy().iter().map(|u| u.sqrt()));
        Ok(v_ch + theta.dot(&(sqrt_2m * sqrt_u)))
    }

    /// The velocity set of `hypothesis` in `sense`.
    pub fn velocity_set(&self, hypothesis: Hypothesis, sense: Sense) -> Result<VelocitySet> {
        VelocitySet::new(self, hypothesis, sense)
    }
}

/// Symmetric positive semidefinite square root by eigendecomposition: Q diag(√λ) Qᵀ.
fn symmetric_sqrt(a: &DMatrix<f64>) -> DMatrix<f64> {
    let eig = SymmetricEigen::new(a.clone());
    let sqrt = eig.eigenvalues.map(|l| l.max(0.0).sqrt());
    &eig.eigenvectors * DMatrix::from_diagonal(&sqrt) * eig.eigenvectors.transpose()
}
