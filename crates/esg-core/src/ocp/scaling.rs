//! The units the SQP solves the shooting NLP in ([`crate::optim::scaling`]): each variable and row
//! divided by a power of two near the size the problem itself gives it, so that the solver's
//! absolute tolerances (10⁻⁶ on the rows, 10⁻⁴ on stationarity) are relative ones, and a
//! millimetre robot, a slow motor or a stiff spring is solved as the paper's 3R is.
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
//! the same program, so the solve is too (`tests/ocp_units.rs`); unscaled, the 3R with lengths in
//! millimetres stopped at 10⁻⁵ of its speed.
//!
//! The weights ε and R are not scaled: they are part of the problem as paper 000 poses it, in SI
//! units. Where ε t_f or the control effort outweighs the robot's speeds (the weights of a metre
//! robot given to a millimetre one), the optimum of the weighted problem is slower than the rigid
//! robot, and the solve says so ([`crate::Error::BelowRigidSpeed`]).

use super::integrator::ElasticDynamics;
use super::problem::OcpProblem;
use super::shooting::ShootingNlp;
use crate::error::Result;
use crate::optim::scaling::nearest_power_of_two;
use crate::optim::{Nlp, NlpScaling};

/// The scales of `nlp` (see the [module documentation](self)).
pub fn shooting_scaling(nlp: &ShootingNlp) -> Result<NlpScaling> {
    let problem = nlp.problem();
    let grid = nlp.grid();
    let n = problem.dof();
    let root = slowest_modal_inertia(problem, grid.dynamics())?.sqrt();
    let state = state_scales(problem, grid.dynamics())?;
    let (position, velocity) = (&state[n..2 * n], &state[2 * n..]);
    let time = nearest_power_of_two(2.0 * std::f64::consts::PI * root);
    let deflection: Vec<f64> = problem.max_deflection().iter().map(|&p| nearest_power_of_two(p)).collect();
    let dims = nlp.dims();
    let (mut variables, mut rows) = (vec![0.0; dims.variables], vec![0.0; dims.constraints]);
    grid.scales(&state, velocity, time, &deflection, &mut variables, &mut rows);
    let speed = nearest_power_of_two(problem.speed_scale());
    let t = grid.terminal_start();
    rows[t..t + n].copy_from_slice(position);
    let e = &problem.terminal_rows;
    for r in 0..e.nrows() {
        rows[t + n + r] = nearest_power_of_two((0..n).map(|j| e[(r, j)].abs() * problem.motor_limits()[j]).sum());
    }
    let last = rows.len() - 1;
    rows[last] = speed;
    NlpScaling::new(variables, rows, speed)
}

/// The scales of a state [θ, q, q̇] (3n): p, p, v (see the [module documentation](self)).
pub(crate) fn state_scales(problem: &OcpProblem, dynamics: &ElasticDynamics) -> Result<Vec<f64>> {
    let root = slowest_modal_inertia(problem, dynamics)?.sqrt();
    let velocity = problem.motor_limits().iter().map(|&l| nearest_power_of_two(l));
    let position: Vec<f64> = problem.motor_limits().iter().map(|&l| nearest_power_of_two(l * root)).collect();
    Ok(position.iter().chain(&position).copied().chain(velocity).collect())
}

/// m_max = 1 / ω_min² of the slowest vibration mode at q_d.
fn slowest_modal_inertia(problem: &OcpProblem, dynamics: &ElasticDynamics) -> Result<f64> {
    Ok(dynamics.modal_inertias(problem.configuration())?.into_iter().fold(0.0, f64::max))
}
