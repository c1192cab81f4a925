//! The direct-multiple-shooting transcription of [`BrakingOcpProblem`] as an [`Nlp`]: the grid of
//! [`crate::ocp::shooting_grid`] with the braking problem's start and terminal rows.
//!
//! # Constraints (in this row order)
//!
//! ```text
//!   x_0 − x_start = 0                                   x_start = [θ₀, q₀, q̇₀]           (3n)
//!   for k = 0 … N − 1:
//!     x_{k+1} − F(x_k, w_k, T_k) = 0                    continuity (RK4)                  (3n)
//!     T_{k+1} − T_k = 0                                 k < N − 1                         (1)
//!     −φmax ≤ s(x_k, w_k, T_k) ≤ φmax                   interior check points, if imposed ((2S−1)n)
//!     −φmax ≤ θ_{k+1} − q_{k+1} ≤ φmax                  node deflection, k + 1 < N        (n)
//!   q̇_N = 0                                                                               (n)
//!   θ_N − q_N = 0                                       (replaces the node deflection of x_N) (n)
//! ```
//!
//! Variables and bounds: those of the grid, z_k = [x_k, w_k, T_k], |w_k| ≤ θ̇max,
//! t_min ≤ T_k ≤ T_max.
//!
//! # Objective
//!
//! f = T_0 + Σ_k ½ (T_k / N) r w_kᵀ w_k (the control integral exact for piecewise-constant w). The
//! terminal rows and T_0 are linear: the Hessian of the Lagrangian is the grid's.

use std::ops::Range;

use super::braking_problem::BrakingOcpProblem;
use super::check_points::CheckPoints;
use super::settings::OcpSettings;
use super::shooting_grid::ShootingGrid;
use crate::error::Result;
use crate::optim::{Nlp, NlpDims, StageLayout};

/// The shooting NLP of one [`BrakingOcpProblem`] (see the [module documentation](self)).
#[derive(Debug)]
pub struct BrakingShootingNlp {
    problem: BrakingOcpProblem,
    grid: ShootingGrid,
    n: usize,
}

impl BrakingShootingNlp {
    /// The NLP with the interior check points `check_points` imposed (the nodes are always
    /// checked).
    pub fn with_check_points(problem: BrakingOcpProblem, settings: OcpSettings, check_points: CheckPoints) -> Result<Self> {
        let dynamics = super::integrator::ElasticDynamics::new(problem.robot.clone(), &problem.stiffness, &problem.damping)?;
        let grid = ShootingGrid::new(dynamics, settings, check_points, false)?;
        Ok(Self { n: problem.dof(), problem, grid })
    }

    /// The problem.
    pub fn problem(&self) -> &BrakingOcpProblem {
        &self.problem
    }
    /// The layout, settings and integrator of the transcription.
    pub fn grid(&self) -> &ShootingGrid {
        &self.grid
    }
    /// The grid, mutable (for re-simulation with its integrator).
    pub fn grid_mut(&mut self) -> &mut ShootingGrid {
        &mut self.grid
    }
    /// The settings.
    pub fn settings(&self) -> &OcpSettings {
        self.grid.settings()
    }

    /// Constraint multipliers of an NLP of the same problem with the check points `from` lifted
    /// to this NLP's rows (rows new to this one at 0).
    pub fn lift_multipliers(&self, from: &CheckPoints, lambda: &[f64]) -> Option<Vec<f64>> {
        self.grid.lift_multipliers(self.dims().constraints, from, lambda)
    }
}

impl Nlp for BrakingShootingNlp {
    fn dims(&self) -> NlpDims {
        NlpDims { variables: self.grid.variables(), constraints: self.grid.terminal_start() + 2 * self.n }
    }

    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.grid.variable_bounds(&self.problem.motor_limits, lower, upper);
    }

    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.grid.constraint_bounds(&self.problem.start, &self.problem.max_deflection, lower, upper);
        let t = self.grid.terminal_start();
        lower[t..].fill(0.0);
        upper[t..].fill(0.0);
    }

    fn objective(&mut self, x: &[f64]) -> f64 {
        self.grid.add_control_effort(x, x[self.grid.time_index(0)])
    }

    fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
        g.fill(0.0);
        g[self.grid.time_index(0)] = 1.0;
        self.grid.add_control_effort_gradient(x, g);
    }

    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        let n = self.n;
        self.grid.timed(|grid| {
            grid.constraints(x, c);
            let t = grid.terminal_start();
            let xn = grid.state_index(grid.intervals());
            for i in 0..n {
                c[t + i] = x[xn + 2 * n + i];
                c[t + n + i] = x[xn + i] - x[xn + n + i];
            }
        });
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let n = self.n;
        let mut e = self.grid.jacobian_structure();
        let t = self.grid.terminal_start();
        let xn = self.grid.state_index(self.grid.intervals());
        e.extend((0..n).map(|i| (t + i, xn + 2 * n + i)));
        for i in 0..n {
            e.push((t + n + i, xn + i));
            e.push((t + n + i, xn + n + i));
        }
        e
    }

    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) {
        let n = self.n;
        self.grid.timed(|grid| {
            let mut p = grid.jacobian_values(x, v);
            v[p..p + n].fill(1.0);
            p += n;
            for _ in 0..n {
                v[p] = 1.0;
                v[p + 1] = -1.0;
                p += 2;
            }
            debug_assert_eq!(p, v.len());
        });
    }

    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        Some(self.grid.hessian_structure())
    }

    fn hessian_values(&mut self, x: &[f64], lambda: &[f64], v: &mut [f64]) {
        self.grid.timed(|grid| grid.hessian_values(x, lambda, v));
    }

    fn hessian_blocks(&self) -> Option<Vec<Range<usize>>> {
        Some(self.grid.hessian_blocks())
    }

    fn stage_layout(&self) -> Option<StageLayout> {
        Some(self.grid.stage_layout())
    }
}
