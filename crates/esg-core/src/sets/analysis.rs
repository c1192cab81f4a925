//! A robot evaluated at one configuration: everything the velocity sets are built from.

use nalgebra::{DMatrix, SymmetricEigen};

use super::{Hypothesis, Sense, TaskAxes, VelocitySet};
use crate::elastic::ElasticJoints;
use crate::error::{Error, Result};
use crate::robot::Robot;
use crate::supported_range;

/// The robot at configuration q with its motor limits and springs: J(q), M(q) and its Cholesky factor,
/// computed once and shared by every velocity set.
#[derive(Clone, Debug)]
pub struct VelocityAnalysis<'r> {
    robot: &'r Robot,
    q: Vec<f64>,
    jacobian: DMatrix<f64>,
    mass_matrix: DMatrix<f64>,
    cholesky_l: DMatrix<f64>,
    motor_limits: Vec<f64>,
    elastic: Option<ElasticJoints>,
    axes: TaskAxes,
}

impl<'r> VelocityAnalysis<'r> {
    /// Evaluates `robot` at `q`. `motor_velocity` overrides the URDF limits (one value or one per
    /// joint); `elastic` is needed by every hypothesis but the rigid TMP.
    pub fn new(
        robot: &'r Robot,
        q: &[f64],
        motor_velocity: Option<&[f64]>,
        elastic: Option<ElasticJoints>,
        axes: TaskAxes,
    ) -> Result<Self> {
        robot.check_configuration(q)?;
        let motor_limits = robot.motor_velocity_limits(motor_velocity)?;
        let jacobian = robot.jacobian(q);
        let mass_matrix = robot.mass_matrix(q);
        let cholesky_l = cholesky_lower(robot, &mass_matrix)?;
        Ok(Self { robot, q: q.to_vec(), jacobian, mass_matrix, cholesky_l, motor_limits, elastic, axes })
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        self.robot
    }

    /// Joint positions q.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The 6×n Jacobian J(q).
    pub fn jacobian(&self) -> &DMatrix<f64> {
        &self.jacobian
    }

    /// The mass matrix M(q).
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass_matrix
    }

    /// Lower Cholesky factor L of M = L Lᵀ.
    pub fn cholesky_l(&self) -> &DMatrix<f64> {
        &self.cholesky_l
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
        self.jacobian.select_rows(self.axes.rows())
    }

    /// The angular rows J_ω (3×n).
    pub fn angular_jacobian(&self) -> DMatrix<f64> {
        self.jacobian.rows(3, 3).into_owned()
    }

    /// [J_v(task rows); J_ω] ((d+3)×n): the map whose image, sliced at ω = 0, is a strong-sense set.
    pub fn combined_jacobian(&self) -> DMatrix<f64> {
        let rows: Vec<usize> = self.axes.rows().iter().copied().chain(3..6).collect();
        self.jacobian.select_rows(&rows)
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
                        let inertia = if hypothesis == Hypothesis::H2b { self.mass_matrix[(i, i)] } else { self.link_inertia(i) };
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
        let theta = nalgebra::DVector::from_column_slice(&self.motor_limits);
        let v_ch = 0.5 * theta.dot(&(&self.mass_matrix * &theta)) + elastic.total_energy();
        match hypothesis {
            Hypothesis::H1a => Ok(v_ch),
            Hypothesis::H1b => {
                let sqrt_2m = symmetric_sqrt(&(&self.mass_matrix * 2.0));
                let sqrt_u = nalgebra::DVector::from_iterator(elastic.energy().len(), elastic.energy().iter().map(|u| u.sqrt()));
                Ok(v_ch + theta.dot(&(sqrt_2m * sqrt_u)))
            }
            _ => Ok(elastic.total_energy()),
        }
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

/// Cholesky factor of M, or the error naming the first joint whose leading minor is not positive.
fn cholesky_lower(robot: &Robot, m: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = m.nrows();
    let scale = m.diagonal().max().max(f64::MIN_POSITIVE);
    let mut l = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        let pivot = m[(j, j)] - (0..j).map(|k| l[(j, k)] * l[(j, k)]).sum::<f64>();
        if pivot.is_nan() || pivot <= 1e-12 * scale {
            return Err(Error::SingularMassMatrix { joint: robot.joints()[j].name.clone() });
        }
        l[(j, j)] = pivot.sqrt();
        for i in j + 1..n {
            l[(i, j)] = (m[(i, j)] - (0..j).map(|k| l[(i, k)] * l[(j, k)]).sum::<f64>()) / l[(j, j)];
        }
    }
    Ok(l)
}
