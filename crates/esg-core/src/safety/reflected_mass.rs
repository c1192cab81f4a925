//! The reflected mass of the TCP along a direction (Khatib's operational-space inertia), of the elastic
//! robot and of its rigid counterpart.

use nalgebra::{DMatrix, DVector};

use crate::dynamics::cholesky::cholesky_into;
use crate::error::{ensure_finite, Error, Result};
use crate::geometry::normalize_into;
use crate::robot::Robot;
use crate::sets::VelocityAnalysis;
use crate::workspace::Workspace;

/// `‖J_vᵀ u‖` at most this fraction of `‖J_v‖_F` is rounding noise: the TCP cannot move along `u` and
/// its reflected mass is infinite. Forward kinematics carries errors of ~1e-16 of the reach; a real
/// lever arm 1e-11 of the reach is sub-nanometre on any robot (the same scale as
/// [`crate::geometry::tolerances::ZERO_COLUMN`]).
pub const RANK_DEFICIENT: f64 = 1e-11;

/// The rotor inertias reflected through the gears, one per joint: B_i·r_i² [kg m²] for a revolute
/// joint with rotor inertia B_i and gear ratio r_i (a mass \[kg\] for a prismatic joint).
///
/// Paper 000 Sec. V: on the elastic robot the springs decouple the rotors from the links, so the
/// link-side M(q) is what an impact feels; the rigid counterpart's links are driven by the motors
/// only, and its mass matrix holds both, M(q) + diag(B_i r_i²).
#[derive(Clone, Debug, PartialEq)]
pub struct RotorInertia(Vec<f64>);

impl RotorInertia {
    /// One value for every joint, or one per joint; every value finite and non-negative.
    pub fn new(robot: &Robot, values: &[f64]) -> Result<Self> {
        let values = crate::robot::chain::broadcast("rotor inertia", values, robot.dof())?;
        crate::robot::chain::ensure_non_negative("rotor inertia", &values)?;
        Ok(Self(values))
    }

    /// No rotor inertia: the rigid counterpart has the link-side mass matrix.
    pub fn zero(robot: &Robot) -> Self {
        Self(vec![0.0; robot.dof()])
    }

    /// The values, one per joint.
    pub fn values(&self) -> &[f64] {
        &self.0
    }
}

/// The reflected masses at one configuration along one direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReflectedMasses {
    /// The elastic robot (link-side M(q)) \[kg\]; `f64::INFINITY` where the TCP cannot move along u.
    pub elastic: f64,
    /// The rigid counterpart (M(q) + diag(B_i r_i²)) \[kg\]; infinite where the elastic one is.
    pub rigid: f64,
}

/// Evaluates the reflected mass of the TCP along unit directions u,
///
/// ```text
///     m_u = 1 / (uᵀ J_v(q) M(q)⁻¹ J_v(q)ᵀ u)
/// ```
///
/// (Khatib's operational-space inertia Λ_v = (J_v M⁻¹ J_vᵀ)⁻¹ seen along u; paper 000 Sec. V, ref. \[21\]),
/// with the Cholesky factor M = L Lᵀ: m_u = 1 / ‖L⁻¹ J_vᵀ u‖², one triangular solve, no inverse.
/// J_v is the translational part of the TCP Jacobian (the angular velocity is free, as in the weak
/// sense), u is in the base frame.
///
/// Holds the rigid counterpart's factor and the scratch vectors: after [`ReflectedMass::new`],
/// [`ReflectedMass::update`] and [`ReflectedMass::along`] make no heap allocation.
#[derive(Clone, Debug)]
pub struct ReflectedMass {
    rotor: RotorInertia,
    rigid_mass_matrix: DMatrix<f64>,
    rigid_cholesky: DMatrix<f64>,
    elastic_cholesky: DMatrix<f64>,
    jacobian_v: DMatrix<f64>,
    scratch: DVector<f64>,
    jacobian_norm: f64,
}

impl ReflectedMass {
    /// Storage for `robot`, with the rotor inertias of its rigid counterpart.
    pub fn new(robot: &Robot, rotor: RotorInertia) -> Result<Self> {
        let n = robot.dof();
        crate::error::ensure_count("rotor inertias", rotor.0.len(), n)?;
        Ok(Self {
            rotor,
            rigid_mass_matrix: DMatrix::zeros(n, n),
            rigid_cholesky: DMatrix::zeros(n, n),
            elastic_cholesky: DMatrix::zeros(n, n),
            jacobian_v: DMatrix::zeros(3, n),
            scratch: DVector::zeros(n),
            jacobian_norm: 0.0,
        })
    }

    /// The rotor inertias of the rigid counterpart.
    pub fn rotor_inertia(&self) -> &RotorInertia {
        &self.rotor
    }

    /// Takes J_v, M and its factor from a workspace updated at the configuration
    /// ([`Workspace::update`]), and factors the rigid counterpart's M + diag(B_i r_i²).
    pub fn update(&mut self, robot: &Robot, workspace: &mut Workspace) -> Result<()> {
        crate::error::ensure_count("joints of the workspace", workspace.dof(), self.scratch.len())?;
        self.elastic_cholesky.copy_from(workspace.cholesky(robot)?);
        self.load(robot, workspace.jacobian(), workspace.mass_matrix())
    }

    /// [`ReflectedMass::update`] from a velocity analysis (its J, M and factor: no second evaluation).
    pub fn update_from_analysis(&mut self, analysis: &VelocityAnalysis) -> Result<()> {
        crate::error::ensure_count("joints of the analysis", analysis.q().len(), self.scratch.len())?;
        self.elastic_cholesky.copy_from(analysis.cholesky_l());
        self.load(analysis.robot(), analysis.jacobian(), analysis.mass_matrix())
    }

    fn load(&mut self, robot: &Robot, jacobian: &DMatrix<f64>, mass_matrix: &DMatrix<f64>) -> Result<()> {
        self.jacobian_v.copy_from(&jacobian.rows(0, 3));
        self.jacobian_norm = self.jacobian_v.norm();
        self.rigid_mass_matrix.copy_from(mass_matrix);
        for (i, &b) in self.rotor.0.iter().enumerate() {
            self.rigid_mass_matrix[(i, i)] += b;
        }
        cholesky_into(&self.rigid_mass_matrix, &mut self.rigid_cholesky)
            .map_err(|j| Error::SingularMassMatrix { joint: robot.joints()[j].name.clone() })
    }

    /// The reflected masses along `direction` (any non-zero length; normalized here) at the
    /// configuration of the last [`ReflectedMass::update`].
    pub fn along(&mut self, direction: &[f64]) -> Result<ReflectedMasses> {
        let u = unit_direction(direction)?;
        // w = J_vᵀ u
        for (j, w) in self.scratch.iter_mut().enumerate() {
            *w = (0..3).map(|r| self.jacobian_v[(r, j)] * u[r]).sum();
        }
        if self.scratch.norm() <= RANK_DEFICIENT * self.jacobian_norm {
            return Ok(ReflectedMasses { elastic: f64::INFINITY, rigid: f64::INFINITY });
        }
        let elastic = inverse_squared_solve(&self.elastic_cholesky, &self.scratch);
        let rigid = inverse_squared_solve(&self.rigid_cholesky, &self.scratch);
        Ok(ReflectedMasses { elastic, rigid })
    }
}

/// 1 / ‖L⁻¹ w‖² by forward substitution; y = L⁻¹ w lives in a stack buffer for chains of up to 32
/// joints (longer chains allocate it).
fn inverse_squared_solve(l: &DMatrix<f64>, w: &DVector<f64>) -> f64 {
    let n = w.len();
    // y_i = (w_i − Σ_{k<i} L_ik y_k) / L_ii; a fixed stack buffer for the usual chain lengths.
    let mut stack = [0.0f64; 32];
    let mut heap;
    let y: &mut [f64] = if n <= stack.len() {
        &mut stack[..n]
    } else {
        heap = vec![0.0; n];
        &mut heap[..]
    };
    let mut sum = 0.0;
    for i in 0..n {
        let mut s = w[i];
        for k in 0..i {
            s -= l[(i, k)] * y[k];
        }
        y[i] = s / l[(i, i)];
        sum += y[i] * y[i];
    }
    1.0 / sum
}

/// `direction` as a unit 3-vector in the base frame.
pub(crate) fn unit_direction(direction: &[f64]) -> Result<[f64; 3]> {
    crate::error::ensure_count("direction (x, y, z)", direction.len(), 3)?;
    ensure_finite("direction", direction)?;
    let mut unit = [0.0; 3];
    normalize_into(direction, &mut unit)?;
    Ok(unit)
}
