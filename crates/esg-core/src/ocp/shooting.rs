//! The direct-multiple-shooting transcription of [`OcpProblem`] as an [`Nlp`]: the grid of
//! [`crate::ocp::shooting_grid`] with the speed problem's start and terminal rows.
//!
//! # Constraints (in this row order)
//!
//! ```text
//!   x_0 − x_start = 0                                   x_start = [q_d, q_d, 0]        (3n)
//!   for k = 0 … N − 1:
//!     x_{k+1} − F(x_k, w_k, T_k) = 0                    continuity                      (3n)
//!     T_{k+1} − T_k = 0                                 k < N − 1                       (1)
//!     −φmax ≤ s(x_k, w_k, T_k) ≤ φmax                   interior sub-steps, if imposed  ((2S−1)n)
//!     −φmax ≤ θ_{k+1} − q_{k+1} ≤ φmax                  node deflection                 (n)
//!   q_N − q_d = 0                                                                       (n)
//!   E q̇_N = 0                                           [`OcpProblem`]'s terminal rows (r)
//!   uᵀ J_v q̇_N ≥ v_min        (v_min = 0 unless [`OcpSettings::min_speed`] is set)     (1)
//! ```
//!
//! Variables and bounds: those of the grid, z_k = [x_k, w_k, T_k], |w_k| ≤ θ̇max,
//! t_min ≤ T_k ≤ T_max.
//!
//! # Objective
//!
//! f = −cᵀ q̇_N + ε T_0 + Σ_k ½ (T_k / N) w_kᵀ R w_k, the control integral exact for piecewise-
//! constant w (c = J_vᵀ u). The terminal rows and the first two terms are linear: the Hessian of the
//! Lagrangian is the grid's.

use std::ops::Range;

use super::check_points::CheckPoints;
use super::problem::OcpProblem;
use super::settings::OcpSettings;
use super::shooting_grid::ShootingGrid;
use crate::error::Result;
use crate::optim::{Nlp, NlpDims, StageLayout};

/// The shooting NLP of one [`OcpProblem`] (see the [module documentation](self)).
#[derive(Debug)]
pub struct ShootingNlp {
    problem: OcpProblem,
    grid: ShootingGrid,
    n: usize,
}

impl ShootingNlp {
    /// The NLP of `problem` with `settings`.
    pub fn new(problem: OcpProblem, settings: OcpSettings) -> Result<Self> {
        let points = CheckPoints::uniform(settings.intervals, settings.substeps, problem.dof(), settings.substep_deflection);
        Self::with_check_points(problem, settings, points)
    }

    /// The NLP with the interior deflection check points `check_points` imposed (the nodes are
    /// always checked): the device of [`crate::ocp::solve`]'s constraint generation.
    pub fn with_check_points(problem: OcpProblem, settings: OcpSettings, check_points: CheckPoints) -> Result<Self> {
        let dynamics = super::integrator::ElasticDynamics::new(problem.robot.clone(), &problem.stiffness, &problem.damping)?;
        let grid = ShootingGrid::new(dynamics, settings, check_points, true)?;
        Ok(Self { n: problem.dof(), problem, grid })
    }

    /// Constraint multipliers `lambda` of an NLP of the same problem with the check points
    /// `from`, lifted to this NLP's rows: every row both have keeps its multiplier (an interior
    /// point where `from` has one at the same instant), rows new to this one start at 0.
    pub fn lift_multipliers(&self, from: &CheckPoints, lambda: &[f64]) -> Option<Vec<f64>> {
        self.grid.lift_multipliers(self.dims().constraints, from, lambda)
    }

    /// The problem.
    pub fn problem(&self) -> &OcpProblem {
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
}

impl Nlp for ShootingNlp {
    fn dims(&self) -> NlpDims {
        let constraints = self.grid.terminal_start() + self.n + self.problem.terminal_rows.nrows() + 1;
        NlpDims { variables: self.grid.variables(), constraints }
    }

    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.grid.variable_bounds(&self.problem.motor_limits, lower, upper);
    }

    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        let n = self.n;
        let start: Vec<f64> = self.problem.q_d.iter().chain(&self.problem.q_d).copied().chain(std::iter::repeat_n(0.0, n)).collect();
        self.grid.constraint_bounds(&start, &self.problem.max_deflection, lower, upper);
        let t = self.grid.terminal_start();
        lower[t..t + n].copy_from_slice(&self.problem.q_d);
        upper[t..t + n].copy_from_slice(&self.problem.q_d);
        lower[t + n..].fill(0.0);
        upper[t + n..].fill(0.0);
        let last = lower.len() - 1;
        lower[last] = self.settings().min_speed;
        upper[last] = f64::INFINITY;
    }

    fn objective(&mut self, x: &[f64]) -> f64 {
        let qd_n = &x[self.grid.state_index(self.grid.intervals()) + 2 * self.n..];
        let f = -self.problem.speed_along(qd_n) + self.settings().time_weight * x[self.grid.time_index(0)];
        self.grid.add_control_effort(x, f)
    }

    fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
        g.fill(0.0);
        let s = self.grid.state_index(self.grid.intervals()) + 2 * self.n;
        for i in 0..self.n {
            g[s + i] = -self.problem.speed_row[i];
        }
        g[self.grid.time_index(0)] += self.settings().time_weight;
        self.grid.add_control_effort_gradient(x, g);
    }

    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        let (n, problem) = (self.n, &self.problem);
        self.grid.timed(|grid| {
            grid.constraints(x, c);
            let t = grid.terminal_start();
            let xn = grid.state_index(grid.intervals());
            c[t..t + n].copy_from_slice(&x[xn + n..xn + 2 * n]);
            let qd_n = &x[xn + 2 * n..xn + 3 * n];
            let e = &problem.terminal_rows;
            for r in 0..e.nrows() {
                c[t + n + r] = (0..n).map(|j| e[(r, j)] * qd_n[j]).sum();
            }
            let last = c.len() - 1;
            c[last] = problem.speed_along(qd_n);
        });
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let n = self.n;
        let mut e = self.grid.jacobian_structure();
        let t = self.grid.terminal_start();
        let xn = self.grid.state_index(self.grid.intervals());
        e.extend((0..n).map(|i| (t + i, xn + n + i)));
        for r in 0..self.problem.terminal_rows.nrows() {
            e.extend((0..n).map(|j| (t + n + r, xn + 2 * n + j)));
        }
        let last = t + n + self.problem.terminal_rows.nrows();
        e.extend((0..n).map(|j| (last, xn + 2 * n + j)));
        e
    }

    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) {
        let (n, problem) = (self.n, &self.problem);
        self.grid.timed(|grid| {
            let mut p = grid.jacobian_values(x, v);
            v[p..p + n].fill(1.0);
            p += n;
            let e = &problem.terminal_rows;
            for r in 0..e.nrows() {
                for j in 0..n {
                    v[p] = e[(r, j)];
                    p += 1;
                }
            }
            for j in 0..n {
                v[p] = problem.speed_row[j];
                p += 1;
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
