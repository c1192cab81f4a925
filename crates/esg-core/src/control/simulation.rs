//! Closed-loop simulation of the braking controller on the full nonlinear robot, and of holding the
//! motors still for comparison.
//!
//! The plant (motors as velocity sources, K and D diagonal):
//!
//! ```text
//! θ̇ = w,   M(q) q̈ + C(q, q̇) q̇ = K (θ − q) + D (θ̇ − q̇),
//! ```
//!
//! with w held constant over each control step of length dt (zero-order hold, as a 1 kHz controller
//! does); M(q) and C(q, q̇) q̇ are esg's ([`crate::Workspace`]: composite rigid body algorithm,
//! recursive Newton–Euler), gravity-free (the paper assumes it compensated).
//!
//! The plant is integrated by RK4 with error control ([`SimulationSettings`]).

use super::braking::BrakingController;
use crate::elastic::ElasticJoints;
use crate::error::{ensure_finite, ensure_len, Error, NumericalMethod, Result, SolverStatus};
use crate::robot::Robot;
use crate::workspace::Workspace;

/// Step and stopping parameters of [`simulate_braking`] and [`simulate_holding`].
///
/// **Integration with error control.** Each control step is integrated by classical RK4 twice, with
/// S and with 2S equal steps, and the 2S result y₂ₛ is kept if Richardson's estimate of its error
/// (RK4 is of order 4, so err(y₂ₛ) ≈ (y₂ₛ − yₛ) / (2⁴ − 1)) is at most
/// [`SimulationSettings::tolerance`] · (1 + |y₂ₛ,ᵢ|) in every entry; otherwise S is doubled and the
/// step repeated (a trial whose state leaves the robot's domain — non-finite, or a mass matrix that
/// does not factor — counts as too inaccurate). S starts at [`SimulationSettings::substeps`], is halved
/// again (not below it) after a step whose error was below 1/32 of the tolerance, and may not exceed
/// [`MAX_SUBSTEPS`]: a motion that needs more ends with [`Error::NotConverged`]
/// ([`NumericalMethod::Simulation`]). So the simulated plant does not depend on dt beyond the
/// tolerance: a fixed step count diverged for joint speeds of 10⁴ rad/s (reported as a defect of esg)
/// and for dt = 1 s (reported as a mass matrix that does not factor).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationSettings {
    /// Control period dt (s) (default 1 ms).
    pub dt: f64,
    /// The fewest RK4 steps S of the coarse integration of a control period (default 2: the kept
    /// result takes at least 4); the error control doubles S where the tolerance needs it (see
    /// [`SimulationSettings`]).
    pub substeps: usize,
    /// Error allowed per control period in every state entry yᵢ, relative to 1 + |yᵢ| (default 1e-9).
    pub tolerance: f64,
    /// Simulated time after which the run ends as [`BrakingStatus::TimeLimit`] (s) (default 5 s).
    pub max_time: f64,
    /// Stopped when every |q̇_i| ≤ this (rad/s or m/s) (default 1e-3) ...
    pub speed_tolerance: f64,
    /// ... and every |φ_i| = |θ_i − q_i| ≤ this (rad or m) (default 1e-4).
    pub deflection_tolerance: f64,
    /// Whether to keep every control step's state in [`BrakingOutcome::trajectory`] (default true).
    pub record_trajectory: bool,
}

impl Default for SimulationSettings {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            substeps: 2,
            tolerance: 1e-9,
            max_time: 5.0,
            speed_tolerance: 1e-3,
            deflection_tolerance: 1e-4,
            record_trajectory: true,
        }
    }
}

/// The most RK4 steps per control period that the error control may take (2¹⁶: 15 ns steps at
/// the default 1 ms period).
pub const MAX_SUBSTEPS: usize = 1 << 16;

/// How a simulated run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum BrakingStatus {
    /// Every joint speed and deflection fell below the tolerances.
    Stopped,
    /// The run reached `max_time` without stopping (holding an undamped robot never stops).
    TimeLimit,
    /// The initial state is outside the brakable set of at least one mode (in the linearized,
    /// decoupled model with the boxes of Algorithm 1): the controller cannot promise |φ| ≤ φmax, and the
    /// run was not started.
    NotBrakable {
        /// How many modes are outside their brakable set.
        modes: usize,
    },
}

impl BrakingStatus {
    /// "stopped", "time_limit", "not_brakable".
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Stopped => "stopped",
            Self::TimeLimit => "time_limit",
            Self::NotBrakable { .. } => "not_brakable",
        }
    }
}

/// The state at the start of a control step and the motor velocity held over it.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectorySample {
    /// Time (s).
    pub t: f64,
    /// Link positions q.
    pub q: Vec<f64>,
    /// Link velocities q̇.
    pub qd: Vec<f64>,
    /// Motor positions θ.
    pub theta: Vec<f64>,
    /// Motor velocities θ̇ held from t to t + dt.
    pub theta_dot: Vec<f64>,
}

/// The result of a simulated run.
#[derive(Clone, Debug, PartialEq)]
pub struct BrakingOutcome {
    /// How the run ended.
    pub status: BrakingStatus,
    /// The first control instant at which the robot is stopped ([`BrakingStatus::Stopped`]), else `None`.
    pub braking_time: Option<f64>,
    /// max over the control instants and joints of |φ_i| (rad or m).
    pub max_deflection: f64,
    /// max over the run of |φ_i| / φmax_i.
    pub max_deflection_ratio: f64,
    /// max over the run and joints of |θ̇_i| (rad/s or m/s).
    pub max_motor_velocity: f64,
    /// max over the run of |θ̇_i| / θ̇max_i (≤ 1 for the braking controller).
    pub max_motor_velocity_ratio: f64,
    /// Control steps at which some mode was outside its brakable set ([`BrakingController::unbrakable_modes`]).
    pub unbrakable_steps: usize,
    /// Every control step (empty unless [`SimulationSettings::record_trajectory`]); the last sample is the
    /// final state with θ̇ = 0.
    pub trajectory: Vec<TrajectorySample>,
}

/// Brakes the robot from (q0, q̇0, θ0) with [`BrakingController`], re-linearizing every control step.
///
/// `springs` must be linear (stiffness, maximum deflection, optional damping), `motor_limits` one θ̇max_i
/// per joint. Errors: those of [`BrakingController::new`] and [`BrakingController::step`], and
/// [`Error::WrongLength`] / [`Error::NotFinite`] / [`Error::OutOfRange`] for bad states or settings.
pub fn simulate_braking(
    robot: &Robot,
    springs: &ElasticJoints,
    motor_limits: &[f64],
    q0: &[f64],
    qd0: &[f64],
    theta0: &[f64],
    settings: &SimulationSettings,
) -> Result<BrakingOutcome> {
    check(robot, q0, qd0, theta0, settings)?;
    let mut controller = BrakingController::new(robot, springs, motor_limits, settings.dt)?;
    controller.step(robot, q0, qd0, theta0)?;
    let unbrakable = controller.unbrakable_modes()?;
    if unbrakable > 0 {
        let plant = Plant::new(robot, springs, q0, qd0, theta0)?;
        let mut out = plant.outcome(BrakingStatus::NotBrakable { modes: unbrakable });
        plant.record(&mut out, 0.0, &vec![0.0; robot.dof()], settings, motor_limits);
        return Ok(out);
    }
    run(robot, springs, motor_limits, q0, qd0, theta0, settings, Some(&mut controller))
}

/// The same robot from the same state with the motors held still (θ̇ = 0): the comparison of paper 001
/// Sec. IV-C ("if damping were present, the robot would even stop without the braking controller").
/// Without damping it never stops: [`BrakingStatus::TimeLimit`], `braking_time` `None`.
pub fn simulate_holding(
    robot: &Robot,
    springs: &ElasticJoints,
    q0: &[f64],
    qd0: &[f64],
    theta0: &[f64],
    settings: &SimulationSettings,
) -> Result<BrakingOutcome> {
    check(robot, q0, qd0, theta0, settings)?;
    let limits = vec![f64::INFINITY; robot.dof()];
    run(robot, springs, &limits, q0, qd0, theta0, settings, None)
}

fn check(robot: &Robot, q0: &[f64], qd0: &[f64], theta0: &[f64], s: &SimulationSettings) -> Result<()> {
    let n = robot.dof();
    for (what, v) in [("joint positions q", q0), ("joint velocities qd", qd0), ("motor positions theta", theta0)] {
        ensure_len(what, v, n)?;
        ensure_finite(what, v)?;
    }
    for (what, v) in [
        ("control period dt", s.dt),
        ("maximum time", s.max_time),
        ("speed tolerance", s.speed_tolerance),
        ("deflection tolerance", s.deflection_tolerance),
        ("integration tolerance", s.tolerance),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(Error::OutOfRange { what: what.into(), requirement: "positive and finite".into(), value: v });
        }
    }
    if s.substeps == 0 || s.substeps > MAX_SUBSTEPS / 2 {
        return Err(Error::OutOfRange {
            what: "RK4 substeps".into(),
            requirement: format!("between 1 and {}", MAX_SUBSTEPS / 2),
            value: s.substeps as f64,
        });
    }
    if s.max_time / s.dt > 1e8 {
        return Err(Error::TooLarge {
            what: "simulation".into(),
            detail: format!("{} control steps (max_time / dt) exceed 1e8", s.max_time / s.dt),
        });
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn run(
    robot: &Robot,
    springs: &ElasticJoints,
    motor_limits: &[f64],
    q0: &[f64],
    qd0: &[f64],
    theta0: &[f64],
    settings: &SimulationSettings,
    mut controller: Option<&mut BrakingController>,
) -> Result<BrakingOutcome> {
    let n = robot.dof();
    let mut plant = Plant::new(robot, springs, q0, qd0, theta0)?;
    plant.substeps = settings.substeps;
    let mut out = plant.outcome(BrakingStatus::TimeLimit);
    let zero = vec![0.0; n];
    let steps = (settings.max_time / settings.dt).ceil() as usize;
    for k in 0..=steps {
        let t = k as f64 * settings.dt;
        if plant.stopped(settings) {
            out.status = BrakingStatus::Stopped;
            out.braking_time = Some(t);
            plant.record(&mut out, t, &zero, settings, motor_limits);
            break;
        }
        let w = match controller.as_deref_mut() {
            Some(c) => {
                let (q, qd, theta) = plant.split();
                let w = c.step(robot, q, qd, theta)?.to_vec();
                if c.unbrakable_modes()? > 0 {
                    out.unbrakable_steps += 1;
                }
                w
            }
            None => zero.clone(),
        };
        plant.record(&mut out, t, &w, settings, motor_limits);
        if k == steps {
            break;
        }
        plant.advance(robot, &w, settings)?;
    }
    Ok(out)
}

/// The plant state y = [q, q̇, θ], the RK4 storage and the error control's step count.
struct Plant {
    n: usize,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    phi_max: Vec<f64>,
    y: Vec<f64>,
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    tau: Vec<f64>,
    /// ẏ at the start of the control period (shared by both integrations of it).
    k_start: Vec<f64>,
    /// y at the start of the control period.
    start: Vec<f64>,
    /// yₛ, the coarse integration of the period.
    coarse: Vec<f64>,
    /// The current S (from [`SimulationSettings::substeps`] at the start of a run).
    substeps: usize,
    ws: Workspace,
}

impl Plant {
    fn new(robot: &Robot, springs: &ElasticJoints, q0: &[f64], qd0: &[f64], theta0: &[f64]) -> Result<Self> {
        let n = robot.dof();
        let (Some(k), Some(phi)) = (springs.stiffness(), springs.max_deflection()) else {
            return Err(Error::MissingElastic { hypothesis: "braking simulation".into() });
        };
        let y = q0.iter().chain(qd0).chain(theta0).copied().collect();
        Ok(Self {
            n,
            stiffness: k.to_vec(),
            damping: springs.damping().map_or_else(|| vec![0.0; n], <[f64]>::to_vec),
            phi_max: phi.to_vec(),
            y,
            k: std::array::from_fn(|_| vec![0.0; 3 * n]),
            tmp: vec![0.0; 3 * n],
            tau: vec![0.0; n],
            k_start: vec![0.0; 3 * n],
            start: vec![0.0; 3 * n],
            coarse: vec![0.0; 3 * n],
            substeps: 0,
            ws: Workspace::new(robot),
        })
    }

    fn split(&self) -> (&[f64], &[f64], &[f64]) {
        let (q, rest) = self.y.split_at(self.n);
        let (qd, theta) = rest.split_at(self.n);
        (q, qd, theta)
    }

    fn outcome(&self, status: BrakingStatus) -> BrakingOutcome {
        BrakingOutcome {
            status,
            braking_time: None,
            max_deflection: 0.0,
            max_deflection_ratio: 0.0,
            max_motor_velocity: 0.0,
            max_motor_velocity_ratio: 0.0,
            unbrakable_steps: 0,
            trajectory: Vec::new(),
        }
    }

    fn stopped(&self, s: &SimulationSettings) -> bool {
        let (q, qd, theta) = self.split();
        qd.iter().all(|v| v.abs() <= s.speed_tolerance) && q.iter().zip(theta).all(|(q, t)| (t - q).abs() <= s.deflection_tolerance)
    }

    fn record(&self, out: &mut BrakingOutcome, t: f64, w: &[f64], s: &SimulationSettings, motor_limits: &[f64]) {
        let (q, qd, theta) = self.split();
        for i in 0..self.n {
            let phi = (theta[i] - q[i]).abs();
            out.max_deflection = out.max_deflection.max(phi);
            out.max_deflection_ratio = out.max_deflection_ratio.max(phi / self.phi_max[i]);
            out.max_motor_velocity = out.max_motor_velocity.max(w[i].abs());
            out.max_motor_velocity_ratio = out.max_motor_velocity_ratio.max(w[i].abs() / motor_limits[i]);
        }
        if s.record_trajectory {
            out.trajectory.push(TrajectorySample { t, q: q.to_vec(), qd: qd.to_vec(), theta: theta.to_vec(), theta_dot: w.to_vec() });
        }
    }

    /// ẏ = f(y, w) into k[slot] at y = `state` (self.tmp or self.y).
    fn derivative(&mut self, robot: &Robot, use_tmp: bool, w: &[f64], slot: usize) -> Result<()> {
        let n = self.n;
        let state = if use_tmp { &self.tmp } else { &self.y };
        let (q, rest) = state.split_at(n);
        let (qd, theta) = rest.split_at(n);
        for i in 0..n {
            self.tau[i] = self.stiffness[i] * (theta[i] - q[i]) + self.damping[i] * (w[i] - qd[i]);
        }
        self.ws.update_kinematics(robot, q)?;
        self.ws.compute_mass_matrix();
        let qdd = self.ws.forward_dynamics(robot, qd, &self.tau)?;
        let k = &mut self.k[slot];
        k[..n].copy_from_slice(qd);
        k[n..2 * n].copy_from_slice(qdd.as_slice());
        k[2 * n..].copy_from_slice(w);
        Ok(())
    }

    /// One control period of length dt with θ̇ = w held, with the error control of
    /// [`SimulationSettings`]. Errors at the period's start state are the robot's and returned as such;
    /// failures inside a trial integration only reject it.
    fn advance(&mut self, robot: &Robot, w: &[f64], settings: &SimulationSettings) -> Result<()> {
        self.derivative(robot, false, w, 0)?;
        self.k_start.copy_from_slice(&self.k[0]);
        self.start.copy_from_slice(&self.y);
        loop {
            let s = self.substeps;
            let coarse = self.integrate(robot, w, settings.dt, s);
            std::mem::swap(&mut self.coarse, &mut self.y);
            let fine = self.integrate(robot, w, settings.dt, 2 * s);
            if coarse && fine {
                let error = self
                    .y
                    .iter()
                    .zip(&self.coarse)
                    .map(|(fine, coarse)| (fine - coarse).abs() / (15.0 * (1.0 + fine.abs())))
                    .fold(0.0, f64::max);
                if error <= settings.tolerance {
                    if error < settings.tolerance / 32.0 && s / 2 >= settings.substeps {
                        self.substeps = s / 2;
                    }
                    return Ok(());
                }
            }
            if 2 * s > MAX_SUBSTEPS / 2 {
                return Err(Error::NotConverged {
                    method: NumericalMethod::Simulation,
                    status: SolverStatus::StepLimit { steps_per_period: MAX_SUBSTEPS },
                });
            }
            self.substeps = 2 * s;
        }
    }

    /// y ← the period's start state advanced by `steps` RK4 steps over `dt`; whether every stage could
    /// be evaluated and the result is finite.
    fn integrate(&mut self, robot: &Robot, w: &[f64], dt: f64, steps: usize) -> bool {
        self.y.copy_from_slice(&self.start);
        let h = dt / steps as f64;
        for step in 0..steps {
            if self.rk4(robot, w, h, step == 0).is_err() {
                return false;
            }
        }
        self.y.iter().all(|v| v.is_finite())
    }

    /// One classical RK4 step of length h with θ̇ = w held; `at_start`: y is the period's start state,
    /// whose ẏ is known.
    fn rk4(&mut self, robot: &Robot, w: &[f64], h: f64, at_start: bool) -> Result<()> {
        if at_start {
            self.k[0].copy_from_slice(&self.k_start);
        } else {
            self.derivative(robot, false, w, 0)?;
        }
        for (slot, c) in [(1, 0.5), (2, 0.5), (3, 1.0)] {
            for i in 0..self.y.len() {
                self.tmp[i] = self.y[i] + c * h * self.k[slot - 1][i];
            }
            self.derivative(robot, true, w, slot)?;
        }
        for i in 0..self.y.len() {
            self.y[i] += h / 6.0 * (self.k[0][i] + 2.0 * self.k[1][i] + 2.0 * self.k[2][i] + self.k[3][i]);
        }
        Ok(())
    }
}
