//! The data of one optimal-control problem (DESIGN.md §3; paper 000, Sec. IV): the robot with its
//! linear springs and motor limits, the configuration q_d, the task direction u and the sense.
//!
//! Everything that stays fixed during a solve is computed here once: J_v(q_d) on the task rows, the
//! speed row cᵀ = uᵀ J_v(q_d), and the terminal equality rows E with E q̇(t_f) = 0:
//!
//! - weak sense: the rows of A = B J_v(q_d), where the d − 1 rows of B are an orthonormal basis of
//!   the orthogonal complement of u in the task space — the same set as (I − u uᵀ) J_v q̇ = 0 of
//!   DESIGN.md §3 without its one redundant row (I − u uᵀ has rank d − 1);
//! - strong sense: A also holds the three rows of J_ω(q_d);
//! - E = an orthonormal basis of the row space of A: the right singular vectors vᵢᵀ of A with
//!   σᵢ > 10⁻⁹ σ_max (Golub & Van Loan, *Matrix Computations*, 4th ed., §2.4), so that E q̇ = 0 ⟺
//!   A q̇ = 0 and the QP's equality rows are linearly independent (zero rows such as ω_x, ω_y of a
//!   planar robot drop out).
//!
//! Since q(t_f) = q_d is imposed, these conditions are linear in q̇(t_f).

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};

use crate::elastic::ElasticJoints;
use crate::error::{ensure_finite, ensure_len, Error, Result};
use crate::geometry::normalize_into;
use crate::robot::Robot;
use crate::sets::{Sense, TaskAxes};

/// One problem: maximize the TCP speed along `direction` at t_f. Build it with [`OcpProblem::new`].
#[derive(Clone, Debug)]
pub struct OcpProblem {
    pub(crate) robot: Arc<Robot>,
    pub(crate) q_d: Vec<f64>,
    pub(crate) stiffness: Vec<f64>,
    pub(crate) max_deflection: Vec<f64>,
    pub(crate) damping: Vec<f64>,
    pub(crate) motor_limits: Vec<f64>,
    pub(crate) axes: TaskAxes,
    pub(crate) direction: Vec<f64>,
    pub(crate) sense: Sense,
    /// cᵀ = uᵀ J_v(q_d) (n): the TCP speed along u is c · q̇.
    pub(crate) speed_row: DVector<f64>,
    /// The terminal equality rows E (r×n), E q̇(t_f) = 0.
    pub(crate) terminal_rows: DMatrix<f64>,
    /// Σ_j |J_v e_j| θ̇max,j: a bound on the TCP speed of the rigid robot in any direction.
    pub(crate) speed_scale: f64,
}

impl OcpProblem {
    /// The problem for `robot` at `q_d` (rad / m), its linear `springs` (stiffness, maximum
    /// deflection and optionally damping: [`ElasticJoints::from_stiffness`]), the motor velocity
    /// limits θ̇max (one per joint, positive: e.g. [`Robot::motor_velocity_limits`]), the task
    /// `axes` and a `direction` u in them (any nonzero length; normalized here), in `sense`.
    ///
    /// Fails when q_d is not a valid configuration, when the springs are given by energies alone
    /// or have a zero stiffness or deflection (a joint without spring cannot be driven by its motor
    /// in this model), when a length is wrong, or with [`Error::ZeroDirection`].
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        robot: &Robot,
        q_d: &[f64],
        springs: &ElasticJoints,
        motor_limits: &[f64],
        axes: &TaskAxes,
        direction: &[f64],
        sense: Sense,
    ) -> Result<Self> {
        Self::with_shared_robot(Arc::new(robot.clone()), q_d, springs, motor_limits, axes, direction, sense)
    }

    /// [`OcpProblem::new`] with a robot shared between problems (parallel directions).
    #[allow(clippy::too_many_arguments)]
    pub fn with_shared_robot(
        robot: Arc<Robot>,
        q_d: &[f64],
        springs: &ElasticJoints,
        motor_limits: &[f64],
        axes: &TaskAxes,
        direction: &[f64],
        sense: Sense,
    ) -> Result<Self> {
        let n = robot.dof();
        robot.check_configuration(q_d)?;
        let not_linear = || Error::OutOfRange {
            what: "springs of the optimal-control problem".into(),
            requirement: "linear springs (stiffness and maximum deflection), not energies alone".into(),
            value: f64::NAN,
        };
        let stiffness = springs.stiffness().ok_or_else(not_linear)?.to_vec();
        let max_deflection = springs.max_deflection().ok_or_else(not_linear)?.to_vec();
        ensure_len("stiffness", &stiffness, n)?;
        ensure_len("maximum deflection", &max_deflection, n)?;
        for (what, values) in [("stiffness", &stiffness), ("maximum deflection", &max_deflection)] {
            ensure_finite(what, values)?;
            if let Some(&bad) = values.iter().find(|&&v| v <= 0.0) {
                return Err(Error::OutOfRange {
                    what: format!("{what} of the optimal-control problem"),
                    requirement: "positive".into(),
                    value: bad,
                });
            }
        }
        let damping = springs.damping().map_or_else(|| vec![0.0; n], <[f64]>::to_vec);
        ensure_len("motor velocity limits", motor_limits, n)?;
        ensure_finite("motor velocity limit", motor_limits)?;
        if let Some(&bad) = motor_limits.iter().find(|&&v| v <= 0.0) {
            return Err(Error::OutOfRange { what: "motor velocity limit".into(), requirement: "positive".into(), value: bad });
        }
        let d = axes.dim();
        ensure_len("direction", direction, d)?;
        let mut u = DVector::zeros(d);
        normalize_into(direction, u.as_mut_slice())?;
        let jacobian = robot.jacobian(q_d)?;
        let jv = jacobian.select_rows(axes.rows());
        let speed_row = jv.transpose() * &u;
        // Orthonormal complement of u in ℝᵈ: the last d − 1 columns of the Householder reflector
        // H = I − 2 v vᵀ / vᵀv with v = u − s e₁ (s = −sign(u₁)), which maps e₁ to ±u.
        let mut complement = Vec::with_capacity(d.saturating_sub(1));
        if d > 1 {
            let s = if u[0] >= 0.0 { -1.0 } else { 1.0 };
            let mut v = u.clone();
            v[0] -= s;
            let vv = v.dot(&v);
            for j in 1..d {
                let mut column = DVector::from_fn(d, |i, _| if i == j { 1.0 } else { 0.0 });
                column -= &v * (2.0 * v[j] / vv);
                complement.push(column);
            }
        }
        let mut rows: Vec<DVector<f64>> = complement.iter().map(|b| jv.transpose() * b).collect();
        if sense == Sense::Strong {
            let jw = jacobian.rows(3, 3).into_owned();
            rows.extend((0..3).map(|r| jw.row(r).transpose()));
        }
        let terminal_rows = row_space_basis(&rows, n, jacobian.norm())?;
        let speed_scale = jv.column_iter().zip(motor_limits).map(|(column, l)| column.norm() * l).sum::<f64>();
        Ok(Self {
            robot,
            q_d: q_d.to_vec(),
            stiffness,
            max_deflection,
            damping,
            motor_limits: motor_limits.to_vec(),
            axes: axes.clone(),
            direction: u.iter().copied().collect(),
            sense,
            speed_row,
            terminal_rows,
            speed_scale,
        })
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }
    /// Number of joints n.
    pub fn dof(&self) -> usize {
        self.q_d.len()
    }
    /// The configuration q_d at which the speed is asked for.
    pub fn configuration(&self) -> &[f64] {
        &self.q_d
    }
    /// The unit task direction u.
    pub fn direction(&self) -> &[f64] {
        &self.direction
    }
    /// The sense (weak: ω(t_f) free; strong: ω(t_f) = 0).
    pub fn sense(&self) -> Sense {
        self.sense
    }
    /// The task axes u lives in.
    pub fn axes(&self) -> &TaskAxes {
        &self.axes
    }
    /// Spring stiffness K per joint.
    pub fn stiffness(&self) -> &[f64] {
        &self.stiffness
    }
    /// Maximum deflection φmax per joint.
    pub fn max_deflection(&self) -> &[f64] {
        &self.max_deflection
    }
    /// Joint damping D per joint (zeros when none was given).
    pub fn damping(&self) -> &[f64] {
        &self.damping
    }
    /// Motor velocity limits θ̇max per joint.
    pub fn motor_limits(&self) -> &[f64] {
        &self.motor_limits
    }
    /// Σ_j |J_v(q_d) e_j| θ̇max,j (m/s): a bound on the rigid robot's TCP speed in any direction,
    /// the speed unit of the scaled NLP ([`crate::ocp::scaling`]); 1 m/s where the TCP cannot move.
    pub fn speed_scale(&self) -> f64 {
        if self.speed_scale > 0.0 {
            self.speed_scale
        } else {
            1.0
        }
    }
    /// The TCP speed along u of the joint velocity q̇ at q_d: uᵀ J_v(q_d) q̇.
    pub fn speed_along(&self, qd: &[f64]) -> f64 {
        self.speed_row.iter().zip(qd).map(|(c, v)| c * v).sum()
    }
    /// The largest violation of the terminal velocity conditions: |E q̇|∞ (the rows of E are an
    /// orthonormal basis in joint space, see the module docs, so this is in rad/s or m/s of joint
    /// velocity) and max(−uᵀ J_v q̇, 0) (m/s).
    pub fn terminal_velocity_violation(&self, qd: &[f64]) -> f64 {
        let v = DVector::from_column_slice(qd);
        let e = &self.terminal_rows * &v;
        e.amax().max(-self.speed_along(qd)).max(0.0)
    }
    /// The problem with another direction (same robot, springs, limits and sense).
    pub fn with_direction(&self, direction: &[f64]) -> Result<Self> {
        let springs = self.springs()?;
        Self::with_shared_robot(self.robot.clone(), &self.q_d, &springs, &self.motor_limits, &self.axes, direction, self.sense)
    }
    fn springs(&self) -> Result<ElasticJoints> {
        let s = ElasticJoints::from_stiffness(&self.robot, &self.stiffness, &self.max_deflection)?;
        if self.damping.iter().any(|&d| d != 0.0) {
            s.with_damping(&self.robot, &self.damping)
        } else {
            Ok(s)
        }
    }
}

/// An orthonormal basis (as rows, r×n) of the span of `rows` (each of length n): the right singular
/// vectors of the stacked matrix whose singular values exceed 10⁻⁹ times `scale` (the Frobenius
/// norm of the robot's Jacobian, of which the rows are combinations). Relative to the Jacobian and
/// not to the largest row: a row that is rounding error only — J_vᵀb for b ⊥ u when u is the only
/// direction the TCP can move in, as for one joint — must not be normalized into a constraint
/// q̇(t_f) = 0.
fn row_space_basis(rows: &[DVector<f64>], n: usize, scale: f64) -> Result<DMatrix<f64>> {
    if rows.is_empty() {
        return Ok(DMatrix::zeros(0, n));
    }
    // The columns of Aᵀ (n × r) orthogonalized by one-sided Jacobi (`geometry::jacobi_svd`, not
    // nalgebra's SVD, see there): Aᵀ V = W, w_j = σ_j u_j with u_j the right singular vectors of A.
    let a_t = DMatrix::from_fn(n, rows.len(), |j, i| rows[i][j]);
    let columns = crate::geometry::jacobi_svd::orthogonalize_columns(a_t)?;
    let sigma = columns.singular_values();
    let keep: Vec<usize> = (0..sigma.len()).filter(|&i| sigma[i] > 1e-9 * scale).collect();
    Ok(DMatrix::from_fn(keep.len(), n, |r, j| columns.w[(j, keep[r])] / sigma[keep[r]]))
}
