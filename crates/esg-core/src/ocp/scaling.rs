//! The units the SQP solves the shooting NLP in ([`crate::optim::scaling`]): each variable and row
//! divided by a power of two near the size the problem itself gives it, so that the solver's
//! absolute tolerances (10⁻⁶ on the rows, 10⁻⁴ on stationarity) are relative ones, and a
//! millimetre robot, or one slowed down in time, is solved as the paper's 3R is.
//!
//! ```text
//!   time              t_s = 2π √m_max       the slowest vibration period at q_d (QᵀKQ = I,
//!                                           QᵀM(q_d)Q = diag(mᵢ): paper 001 (31))
//!   motor and link    v_j = θ̇max,j          q̇_j, w_j and their rows
//!   velocities
//!   positions         p_j = θ̇max,j √m_max   θ_j, q_j and their rows: the motor's travel at full
//!                                           speed over one radian of the slowest vibration
//!   final time        t_s                   T_k and T_{k+1} − T_k
//!   deflections       φmax,j                the deflection rows θ_j − q_j at the nodes and between
//!   terminal rows     Σ_j |E_rj| v_j        E q̇(t_f) = 0 (r-th row); q(t_f) = q_d by p
//!   speed             σ = Σ_j |J_v e_j| v_j  the objective and the row uᵀ J_v q̇(t_f) ≥ v_min
//! ```
//!
//! each rounded to the nearest power of two. Every one of them is invariant under the two
//! symmetries of the problem's physics (no gravity): lengths times L with inertias times L²,
//! stiffnesses times L² and the weights ε, R times L (speeds times L, everything else the same);
//! and time divided by s — θ̇max times s, stiffness times s², damping times s, T_max and t_min
//! divided by s, ε times s² (speeds times s, t_f divided by s). Under either, the scaled NLP is
//! the same program, so the solve is too (`tests/ocp_units.rs`); unscaled, the 3R slowed down in
//! time by 2¹⁰ "converged" in 7 iterations 4.7× below its speed.
//!
//! The braking problem ([`crate::ocp::BrakingShootingNlp`]: minimize t_f) is solved in the same
//! units, at its start configuration, with its terminal rows q̇(t_f) = 0 by v and θ − q by φmax and
//! its objective by the time unit.
//!
//! The weights ε and R are not scaled: they are part of the problem as paper 000 poses it, in SI
//! units. Where ε t_f or the control effort outweighs the robot's speeds (the weights of a metre
//! robot given to a millimetre one), the optimum of the weighted problem is slower than the rigid
//! robot, and the solve says so ([`crate::Error::BelowRigidSpeed`]).

use super::braking_shooting::BrakingShootingNlp;
use super::integrator::ElasticDynamics;
use super::problem::OcpProblem;
use super::settings::{NlpMethod, OcpSettings};
use super::shooting::ShootingNlp;
use super::shooting_grid::ShootingGrid;
use crate::error::Result;
use crate::optim::scaling::nearest_power_of_two;
use crate::optim::{InteriorPointSolver, Nlp, NlpDims, NlpScaling, ScaledNlp, SqpSolution, SqpSolver};

/// The units of a grid's quantities at one configuration (see the [module documentation](self)).
pub(crate) struct GridUnits {
    /// [p, p, v] (3n) for a state [θ, q, q̇].
    pub(crate) state: Vec<f64>,
    /// The time unit, 2π √m_max rounded.
    pub(crate) time: f64,
    /// φmax rounded (n).
    pub(crate) deflection: Vec<f64>,
}

impl GridUnits {
    /// The units of the robot of `dynamics` at the configuration `q` with the motor limits θ̇max and
    /// the maximum deflections φmax.
    pub(crate) fn new(dynamics: &ElasticDynamics, q: &[f64], motor_limits: &[f64], max_deflection: &[f64]) -> Result<Self> {
        let m_max = dynamics.modal_inertias(q)?.into_iter().fold(0.0, f64::max);
        let root = m_max.sqrt();
        let position: Vec<f64> = motor_limits.iter().map(|&l| nearest_power_of_two(l * root)).collect();
        let velocity = motor_limits.iter().map(|&l| nearest_power_of_two(l));
        Ok(Self {
            state: position.iter().chain(&position).copied().chain(velocity).collect(),
            time: nearest_power_of_two(2.0 * std::f64::consts::PI * root),
            deflection: max_deflection.iter().map(|&p| nearest_power_of_two(p)).collect(),
        })
    }

    fn dof(&self) -> usize {
        self.deflection.len()
    }
    /// p (n).
    pub(crate) fn position(&self) -> &[f64] {
        &self.state[self.dof()..2 * self.dof()]
    }
    /// v (n).
    pub(crate) fn velocity(&self) -> &[f64] {
        &self.state[2 * self.dof()..]
    }

    /// The variable scales and the grid's row scales of an NLP of `dims` on `grid`; the rows from
    /// [`ShootingGrid::terminal_start`] are left at 1 for the problem to set.
    fn grid_scales(&self, grid: &ShootingGrid, dims: NlpDims) -> (Vec<f64>, Vec<f64>) {
        let (mut variables, mut rows) = (vec![1.0; dims.variables], vec![1.0; dims.constraints]);
        grid.scales(&self.state, self.velocity(), self.time, &self.deflection, &mut variables, &mut rows);
        (variables, rows)
    }
}

/// The units of the speed problem at q_d.
pub(crate) fn speed_problem_units(problem: &OcpProblem, dynamics: &ElasticDynamics) -> Result<GridUnits> {
    GridUnits::new(dynamics, problem.configuration(), problem.motor_limits(), problem.max_deflection())
}

/// The scales of the speed problem's `nlp` (see the [module documentation](self)).
pub fn shooting_scaling(nlp: &ShootingNlp) -> Result<NlpScaling> {
    let problem = nlp.problem();
    let units = speed_problem_units(problem, nlp.grid().dynamics())?;
    let n = problem.dof();
    let (variables, mut rows) = units.grid_scales(nlp.grid(), nlp.dims());
    let speed = nearest_power_of_two(problem.speed_scale());
    let t = nlp.grid().terminal_start();
    rows[t..t + n].copy_from_slice(units.position());
    let e = &problem.terminal_rows;
    for r in 0..e.nrows() {
        rows[t + n + r] = nearest_power_of_two((0..n).map(|j| e[(r, j)].abs() * problem.motor_limits()[j]).sum());
    }
    let last = rows.len() - 1;
    rows[last] = speed;
    NlpScaling::new(variables, rows, speed)
}

/// The scales of the braking problem's `nlp`: the grid's units at the start configuration, q̇(t_f) = 0
/// by v, θ(t_f) − q(t_f) = 0 by φmax, the objective t_f by the time unit.
pub fn braking_scaling(nlp: &BrakingShootingNlp) -> Result<NlpScaling> {
    let problem = nlp.problem();
    let n = problem.dof();
    let units = GridUnits::new(nlp.grid().dynamics(), &problem.start[n..2 * n], &problem.motor_limits, &problem.max_deflection)?;
    let (variables, mut rows) = units.grid_scales(nlp.grid(), nlp.dims());
    let t = nlp.grid().terminal_start();
    rows[t..t + n].copy_from_slice(units.velocity());
    rows[t + n..t + 2 * n].copy_from_slice(&units.deflection);
    NlpScaling::new(variables, rows, units.time)
}

/// Solves `nlp` from `x0` (and the multipliers λ, z, if given; all in SI units) by the NLP method of
/// `settings`, in the units of `scaling`; the solution comes back in SI units
/// ([`NlpScaling::unscale_solution`]).
pub(crate) fn solve_in_units<P: Nlp>(
    nlp: &mut P,
    scaling: &NlpScaling,
    settings: &OcpSettings,
    x0: &[f64],
    multipliers: Option<(&[f64], &[f64])>,
) -> Result<SqpSolution> {
    let x0 = scaling.scale_point(x0);
    let multipliers = multipliers.map(|(lambda, z)| scaling.scale_multipliers(lambda, z));
    let multipliers = multipliers.as_ref().map(|(lambda, z)| (lambda.as_slice(), z.as_slice()));
    let mut scaled = ScaledNlp::new(nlp, scaling)?;
    let mut result = match settings.nlp_method {
        NlpMethod::Sqp => SqpSolver::new(settings.sqp.clone()).solve_warm(&mut scaled, &x0, multipliers)?,
        NlpMethod::InteriorPoint => InteriorPointSolver::new(settings.interior_point()).solve_warm(&mut scaled, &x0, multipliers)?,
    };
    scaling.unscale_solution(&mut result);
    Ok(result)
}
