//! The n-DOF near-time-optimal braking controller of paper 001 Sec. IV (Fig. 12).

use nalgebra::DMatrix;

use super::control_box::box_scale;
use super::decoupling::Decoupling;
use crate::elastic::ElasticJoints;
use crate::error::{ensure_finite, ensure_len, Error, Result};
use crate::joint::{JointDamping, ViscoElasticJoint};
use crate::robot::Robot;
use crate::workspace::Workspace;

/// The modal boxes are shrunk by this relative margin, so that rounding in θ̇ = Q u_Q cannot push a
/// motor velocity past its limit.
const BOX_MARGIN: f64 = 1e-9;

/// The largest modal damping ratio the controller's model uses. The 1-DOF theory is for underdamped
/// joints (D < 1); a mode damped more strongly (e.g. a light wrist mode, m_j small, under
/// stiffness-proportional damping: D_j = d_j / (2√m_j)) is braked with the law of this ratio.
pub const MAX_MODAL_DAMPING_RATIO: f64 = 0.95;

/// One control step of the braking controller, with reusable storage: build once per robot, then call
/// [`BrakingController::step`] every control period (default 1 ms).
///
/// A step, at the measured state (q, q̇, θ):
///
/// 1. M(q) (composite rigid body algorithm) and the decoupling Q of M q̈ = K(θ − q), QᵀKQ = I,
///    QᵀMQ = diag(m_j) ([`Decoupling`], paper 001 (31)–(32));
/// 2. the modal state of mode j, x_j = [q̇_Q,j, φ_Q,j] with q̇_Q = QᵀK q̇ and φ_Q = QᵀK (θ − q);
/// 3. the modal boxes (Algorithm 1, hypercube shape; [`box_scale`]):
///    u_Q,max = min_i θ̇max_i / Σ_j |Q_ij| and φ_Q,max = min_i φmax_i / Σ_j |Q_ij|, both reduced by a
///    relative 1e-9;
/// 4. per mode the 1-DOF joint of inertia m_j, stiffness 1, damping coefficient d_j = (QᵀDQ)_jj (ratio
///    capped at [`MAX_MODAL_DAMPING_RATIO`]; the off-diagonal part of QᵀDQ is neglected, exact for D ∝ K),
///    deflection limit φ_Q,max and motor limit u_Q,max ([`ViscoElasticJoint`]), and its time-optimal
///    braking input for the sampled loop, u_Q,j = braking_control_sampled(x_j, dt)
///    ([`ViscoElasticJoint::braking_control_sampled`]);
/// 5. the motor velocity command θ̇ = Q u_Q (from θ = Q θ_Q).
///
/// The command needs no clipping: |θ̇_i| = |Σ_j Q_ij u_Q,j| ≤ u_Q,max Σ_j |Q_ij| ≤ θ̇max_i by step 3.
/// In the linearized, decoupled model the modal deflections stay in |φ_Q,j| ≤ φ_Q,max and so
/// |φ_i| ≤ Σ_j |Q_ij| φ_Q,max ≤ φmax_i; on the real robot Q drifts with q and Coriolis forces act, so this
/// is approximate there.
///
/// As in the paper, Coriolis/centrifugal terms and gravity are left out of the model the controller
/// decouples (gravity is assumed compensated). After [`BrakingController::new`], a step makes no heap
/// allocation (except to build an error).
#[derive(Clone, Debug)]
pub struct BrakingController {
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    phi_max: Vec<f64>,
    motor_limits: Vec<f64>,
    dt: f64,
    ws: Workspace,
    decoupling: Decoupling,
    modal_speed: Vec<f64>,
    modal_deflection: Vec<f64>,
    modal_input: Vec<f64>,
    deflection: Vec<f64>,
    ones: Vec<f64>,
    command: Vec<f64>,
    input_bound: f64,
    deflection_bound: f64,
    overdamped_modes: usize,
}

impl BrakingController {
    /// A controller for `robot` with linear springs `springs` (stiffness K_i > 0 and maximum deflection
    /// φmax_i > 0 per joint, optional damping D_i ≥ 0; [`ElasticJoints::from_stiffness`]), motor velocity
    /// limits θ̇max_i > 0 (`motor_limits`, one per joint) and control period `dt` > 0 (s).
    ///
    /// Errors: [`Error::MissingElastic`] for springs given by energy only; [`Error::WrongLength`],
    /// [`Error::NotFinite`], [`Error::OutOfRange`] for bad values.
    pub fn new(robot: &Robot, springs: &ElasticJoints, motor_limits: &[f64], dt: f64) -> Result<Self> {
        let n = robot.dof();
        let (Some(k), Some(phi)) = (springs.stiffness(), springs.max_deflection()) else {
            return Err(Error::MissingElastic { hypothesis: "braking control".into() });
        };
        let positive = |what: &str, values: &[f64]| -> Result<()> {
            ensure_len(what, values, n)?;
            ensure_finite(what, values)?;
            match values.iter().find(|v| **v <= 0.0) {
                Some(&value) => Err(Error::OutOfRange { what: what.into(), requirement: "positive".into(), value }),
                None => Ok(()),
            }
        };
        positive("joint stiffness K", k)?;
        positive("maximum deflection phi_max", phi)?;
        positive("motor velocity limits", motor_limits)?;
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Error::OutOfRange { what: "control period dt".into(), requirement: "positive and finite".into(), value: dt });
        }
        let damping = springs.damping().map_or_else(|| vec![0.0; n], <[f64]>::to_vec);
        Ok(Self {
            stiffness: k.to_vec(),
            damping,
            phi_max: phi.to_vec(),
            motor_limits: motor_limits.to_vec(),
            dt,
            ws: Workspace::new(robot),
            decoupling: Decoupling::new(n),
            modal_speed: vec![0.0; n],
            modal_deflection: vec![0.0; n],
            modal_input: vec![0.0; n],
            deflection: vec![0.0; n],
            ones: vec![1.0; n],
            command: vec![0.0; n],
            input_bound: 0.0,
            deflection_bound: 0.0,
            overdamped_modes: 0,
        })
    }

    /// The control period dt (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The motor velocity limits θ̇max_i.
    pub fn motor_limits(&self) -> &[f64] {
        &self.motor_limits
    }

    /// The motor velocity command θ̇ of the last step.
    pub fn command(&self) -> &[f64] {
        &self.command
    }

    /// The decoupling of the last step (Q, modal inertias).
    pub fn decoupling(&self) -> &Decoupling {
        &self.decoupling
    }

    /// The modal state x_j = [q̇_Q,j, φ_Q,j] of every mode at the last step.
    pub fn modal_state(&self, mode: usize) -> Option<[f64; 2]> {
        Some([*self.modal_speed.get(mode)?, *self.modal_deflection.get(mode)?])
    }

    /// The modal input bound u_Q,max and deflection bound φ_Q,max of the last step (Algorithm 1).
    pub fn modal_bounds(&self) -> (f64, f64) {
        (self.input_bound, self.deflection_bound)
    }

    /// How many modes are outside their brakable set at the last step (0: every mode can be braked
    /// without leaving its deflection box, in the linearized model); their input is still the braking
    /// law's, within the box. Computed on demand (~0.5 µs per mode), not by [`BrakingController::step`].
    pub fn unbrakable_modes(&self) -> Result<usize> {
        let mut count = 0;
        for j in 0..self.decoupling.dof() {
            if !self.modal_joint(j)?.is_brakable([self.modal_speed[j], self.modal_deflection[j]]) {
                count += 1;
            }
        }
        Ok(count)
    }

    /// How many modes had a damping ratio ≥ [`MAX_MODAL_DAMPING_RATIO`] at the last step (braked with
    /// the law of that ratio).
    pub fn overdamped_modes(&self) -> usize {
        self.overdamped_modes
    }

    /// The 1-DOF joint of mode j at the last step: inertia m_j, stiffness 1, damping ratio
    /// min(d_j / (2√m_j), [`MAX_MODAL_DAMPING_RATIO`]) with d_j = (QᵀDQ)_jj, deflection limit φ_Q,max,
    /// motor limit u_Q,max.
    pub fn modal_joint(&self, mode: usize) -> Result<ViscoElasticJoint> {
        let n = self.decoupling.dof();
        if mode >= n {
            return Err(Error::OutOfRange { what: "mode index".into(), requirement: format!("below {n}"), value: mode as f64 });
        }
        let m = self.decoupling.modal_inertia()[mode];
        let ratio = self.decoupling.modal_damping(&self.damping, mode) / (2.0 * m.sqrt());
        ViscoElasticJoint::new(m, 1.0, JointDamping::Ratio(ratio.min(MAX_MODAL_DAMPING_RATIO)), self.deflection_bound, self.input_bound)
    }

    /// One control step at the state (q, q̇, θ): the motor velocity command θ̇ (see the type's
    /// documentation), also kept in [`BrakingController::command`].
    ///
    /// Errors: [`Error::WrongLength`] / [`Error::NotFinite`] for bad states, [`Error::OutOfRange`] for a
    /// mass matrix that is not positive definite or a modal joint outside the 1-DOF model's range (e.g.
    /// √e_SL outside [1e-6, 1e6]).
    pub fn step(&mut self, robot: &Robot, q: &[f64], qd: &[f64], theta: &[f64]) -> Result<&[f64]> {
        let n = self.decoupling.dof();
        ensure_len("joint velocities", qd, n)?;
        ensure_len("motor positions theta", theta, n)?;
        ensure_finite("joint velocities", qd)?;
        ensure_finite("motor positions theta", theta)?;
        ensure_finite("joint positions", q)?;
        self.ws.update_kinematics(robot, q)?;
        self.ws.compute_mass_matrix();
        self.decoupling.compute(self.ws.mass_matrix(), &self.stiffness)?;
        for ((d, t), q) in self.deflection.iter_mut().zip(theta).zip(q) {
            *d = t - q;
        }
        self.decoupling.to_modal(qd, &mut self.modal_speed);
        self.decoupling.to_modal(&self.deflection, &mut self.modal_deflection);
        let qm: &DMatrix<f64> = self.decoupling.q();
        self.input_bound = box_scale(qm, &self.ones, &self.motor_limits) * (1.0 - BOX_MARGIN);
        self.deflection_bound = box_scale(qm, &self.ones, &self.phi_max) * (1.0 - BOX_MARGIN);
        self.overdamped_modes = 0;
        for j in 0..n {
            let m = self.decoupling.modal_inertia()[j];
            if self.decoupling.modal_damping(&self.damping, j) / (2.0 * m.sqrt()) >= MAX_MODAL_DAMPING_RATIO {
                self.overdamped_modes += 1;
            }
            let joint = self.modal_joint(j)?;
            let x = [self.modal_speed[j], self.modal_deflection[j]];
            self.modal_input[j] = joint.braking_control_sampled(x, self.dt);
        }
        self.decoupling.from_modal(&self.modal_input, &mut self.command);
        Ok(&self.command)
    }
}
