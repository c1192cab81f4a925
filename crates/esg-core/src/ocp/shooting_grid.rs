//! What the direct-multiple-shooting transcriptions of esg's optimal-control problems share: the
//! node layout of the variables, the interval rows, their derivatives, and the integrator.
//!
//! # Variables
//!
//! Node by node, z_k = [x_k (3n), w_k (n), T_k (1)] for k = 0 … N − 1, then x_N (3n), with
//! x = [θ, q, q̇]: the states at the nodes τ_k = k/N, the motor velocity on interval k, and a copy
//! T_k of the final time t_f per interval, tied by T_{k+1} = T_k. The copies keep the Hessian of
//! the Lagrangian block-diagonal (one block per node, [`crate::optim::Nlp::hessian_blocks`]): with one global t_f
//! every interval's curvature would couple to it (the standard device, e.g. Leineweber et al.,
//! Comput. Chem. Eng. 27, 2003, §2).
//!
//! # Rows of the grid (in this order; the problem's terminal rows follow)
//!
//! ```text
//!   x_0 − x_start = 0                                                                 (3n)
//!   for k = 0 … N − 1:
//!     x_{k+1} − F(x_k, w_k, T_k) = 0                    continuity (RK4, [`integrator`]) (3n)
//!     T_{k+1} − T_k = 0                                 k < N − 1                       (1)
//!     −φmax ≤ s_b(x_k, w_k, T_k) ≤ φmax                 interior check points b imposed ([`CheckPoints`])
//!     −φmax ≤ θ_{k+1} − q_{k+1} ≤ φmax                  node deflection (k + 1 < N, or always) (n)
//! ```
//!
//! Bounds: |w_k| ≤ θ̇max, t_min ≤ T_k ≤ T_max. Objective term shared by the problems: the
//! control effort Σ_k ½ (T_k / N) r w_kᵀw_k, exact for piecewise-constant w.
//!
//! # Derivatives
//!
//! A continuity row depends on x_{k+1} (identity) and densely on z_k (−∂F/∂z_k,
//! [`ElasticDynamics::sensitivities`]); an interior check point densely on z_k. The Hessian of the
//! Lagrangian L = f + λᵀc is, per node block, ∇²(effort) − Σₐ λₐ ∇²Fₐ + Σ_b μ_b ∇²s_b
//! ([`OcpHessian::Exact`], hyper-dual numbers), its explicit-Euler model
//! ([`OcpHessian::EulerModel`]), or ∇²(effort) + δ I ([`OcpHessian::GaussNewton`]); the problems'
//! own objective and terminal rows are linear in the variables.
//!
//! [`integrator`]: crate::ocp::integrator

use std::ops::Range;

use nalgebra::DMatrix;

use super::check_points::CheckPoints;
use super::integrator::{ElasticDynamics, IntervalSensitivities};
use super::settings::{OcpHessian, OcpSettings};
use super::solution::Trajectory;
use crate::error::{Error, Result};
use crate::optim::{Stage, StageLayout};
use crate::parallel::StatePool;

/// The layout, interval rows and integrator of a multiple-shooting NLP (see the
/// [module documentation](self)).
#[derive(Debug)]
pub struct ShootingGrid {
    settings: OcpSettings,
    dynamics: ElasticDynamics,
    n: usize,
    /// Per interval, the interior check points where |θ − q| ≤ φmax is imposed.
    check_points: CheckPoints,
    /// Whether the node deflection row follows the last interval too (it does not where the
    /// problem's terminal rows fix the deflection there).
    final_node_deflection: bool,
    /// Per interval k: the first row of its group; then the first terminal row.
    group_starts: Vec<usize>,
    /// The first error of an evaluation (an integration that failed, e.g. a singular mass matrix):
    /// the values are then NaN and the SQP rejects the point.
    error: Option<crate::Error>,
    /// Wall-clock seconds spent in the evaluations (values, derivatives, Hessians).
    evaluation_seconds: f64,
    /// The parallel evaluations' copies of `dynamics` (their workspaces), kept between evaluations.
    workers: StatePool<ElasticDynamics>,
}

impl ShootingGrid {
    /// The grid of `settings` for the `dynamics`, with the interior `check_points` imposed (of
    /// the settings' intervals, sub-steps and the dynamics' joints).
    pub(crate) fn new(
        dynamics: ElasticDynamics,
        settings: OcpSettings,
        check_points: CheckPoints,
        final_node_deflection: bool,
    ) -> Result<Self> {
        let n = dynamics.dof();
        crate::error::ensure_count("intervals of the check points", check_points.intervals(), settings.intervals)?;
        crate::error::ensure_count("sub-steps of the check points", check_points.substeps(), settings.substeps)?;
        crate::error::ensure_count("joints of the check points", check_points.dof(), n)?;
        let mut grid = Self {
            settings,
            dynamics,
            n,
            check_points,
            final_node_deflection,
            group_starts: Vec::new(),
            error: None,
            evaluation_seconds: 0.0,
            workers: StatePool::new(),
        };
        let mut row = 3 * n;
        for k in 0..grid.intervals() {
            grid.group_starts.push(row);
            row += grid.group_rows(k);
        }
        grid.group_starts.push(row);
        Ok(grid)
    }

    /// The settings.
    pub fn settings(&self) -> &OcpSettings {
        &self.settings
    }
    /// The integrator.
    pub fn dynamics(&self) -> &ElasticDynamics {
        &self.dynamics
    }
    /// The integrator (for re-simulation with the same discretization).
    pub fn dynamics_mut(&mut self) -> &mut ElasticDynamics {
        &mut self.dynamics
    }
    /// The interior check points imposed.
    pub fn check_points(&self) -> &CheckPoints {
        &self.check_points
    }
    /// The first evaluation error since the NLP was made, if any.
    pub fn evaluation_error(&self) -> Option<&crate::Error> {
        self.error.as_ref()
    }
    /// Wall-clock seconds spent evaluating constraints, Jacobians and Hessians so far (the rest of
    /// a solve is the SQP's own work, mostly the QPs).
    pub fn evaluation_seconds(&self) -> f64 {
        self.evaluation_seconds
    }
    /// Shooting intervals N.
    pub fn intervals(&self) -> usize {
        self.settings.intervals
    }
    /// Variables of a node block, 4n + 1.
    pub fn block_size(&self) -> usize {
        4 * self.n + 1
    }
    /// Index of x_k (k ≤ N).
    pub fn state_index(&self, k: usize) -> usize {
        k * self.block_size()
    }
    /// Index of w_k (k < N).
    pub fn control_index(&self, k: usize) -> usize {
        k * self.block_size() + 3 * self.n
    }
    /// Index of T_k (k < N).
    pub fn time_index(&self, k: usize) -> usize {
        k * self.block_size() + 4 * self.n
    }
    /// Number of variables, N (4n + 1) + 3n.
    pub(crate) fn variables(&self) -> usize {
        self.intervals() * self.block_size() + 3 * self.n
    }
    /// The first row after the grid's (where the problem's terminal rows start).
    pub(crate) fn terminal_start(&self) -> usize {
        self.group_starts[self.intervals()]
    }

    /// Interior deflection rows of interval k.
    fn sub_rows_of(&self, k: usize) -> usize {
        self.check_points.of(k).len()
    }
    /// Whether interval k's group ends with the deflection rows of node k + 1.
    fn has_node_deflection(&self, k: usize) -> bool {
        k + 1 < self.intervals() || self.final_node_deflection
    }
    /// Whether interval k's group has the row T_{k+1} − T_k.
    fn has_time_row(&self, k: usize) -> bool {
        k + 1 < self.intervals()
    }
    /// The joint of each deflection row of interval k's group, in order: its interior check
    /// points, then node k + 1's n rows if it has them.
    fn deflection_joints(&self, k: usize) -> impl Iterator<Item = usize> + '_ {
        let n = self.n;
        let node = if self.has_node_deflection(k) { 0..n } else { 0..0 };
        self.check_points.of(k).iter().map(move |b| b % n).chain(node)
    }
    /// Rows of interval k's group before its interior check points.
    fn head_rows(&self, k: usize) -> usize {
        3 * self.n + usize::from(self.has_time_row(k))
    }
    /// Number of constraint rows of interval k's group.
    fn group_rows(&self, k: usize) -> usize {
        self.head_rows(k) + self.sub_rows_of(k) + if self.has_node_deflection(k) { self.n } else { 0 }
    }

    /// (x_k, w_k, T_k) of the variables x.
    pub(crate) fn block<'a>(&self, x: &'a [f64], k: usize) -> (&'a [f64], &'a [f64], f64) {
        let s = self.state_index(k);
        (&x[s..s + 3 * self.n], &x[s + 3 * self.n..s + 4 * self.n], x[s + 4 * self.n])
    }

    fn record(&mut self, error: crate::Error) {
        if self.error.is_none() {
            self.error = Some(error);
        }
    }

    /// Runs `f` and adds its wall-clock time to [`Self::evaluation_seconds`].
    pub(crate) fn timed<T>(&mut self, f: impl FnOnce(&mut Self) -> T) -> T {
        let start = std::time::Instant::now();
        let out = f(self);
        self.evaluation_seconds += start.elapsed().as_secs_f64();
        out
    }

    /// Constraint multipliers `lambda` of an NLP of the same problem with the check points
    /// `from`, lifted to this grid's rows (`rows` in all, terminal rows included): every row both
    /// have keeps its multiplier — an interior check point when `from` imposes one at the same
    /// instant of the interval, for the same joint —, rows new to this one start at 0.
    pub(crate) fn lift_multipliers(&self, rows: usize, from: &CheckPoints, lambda: &[f64]) -> Option<Vec<f64>> {
        let n = self.n;
        if from.intervals() != self.intervals() || from.dof() != n {
            return None;
        }
        let steps = self.settings.substeps;
        let mut out = vec![0.0; rows];
        out[..3 * n].copy_from_slice(lambda.get(..3 * n)?);
        let mut old = 3 * n;
        for k in 0..self.intervals() {
            let new = self.group_starts[k];
            let head = self.head_rows(k);
            let tail = if self.has_node_deflection(k) { n } else { 0 };
            out[new..new + head].copy_from_slice(lambda.get(old..old + head)?);
            let old_sub = from.of(k).len();
            let new_sub = self.sub_rows_of(k);
            for (r, &b) in self.check_points.of(k).iter().enumerate() {
                if let Some(at) = from.same_instant(k, b, steps) {
                    out[new + head + r] = *lambda.get(old + head + at)?;
                }
            }
            out[new + head + new_sub..new + head + new_sub + tail]
                .copy_from_slice(lambda.get(old + head + old_sub..old + head + old_sub + tail)?);
            old += head + old_sub + tail;
        }
        let t = self.terminal_start();
        let terminal = rows.checked_sub(t)?;
        out[t..].copy_from_slice(lambda.get(old..old + terminal)?);
        (old + terminal == lambda.len()).then_some(out)
    }

    /// Writes the bounds of the variables: |w_k| ≤ `motor_limits`, t_min ≤ T_k ≤ T_max, the states
    /// free.
    pub(crate) fn variable_bounds(&self, motor_limits: &[f64], lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
        for k in 0..self.intervals() {
            let c = self.control_index(k);
            for i in 0..self.n {
                lower[c + i] = -motor_limits[i];
                upper[c + i] = motor_limits[i];
            }
            lower[self.time_index(k)] = self.settings.min_time;
            upper[self.time_index(k)] = self.settings.max_time;
        }
    }

    /// Writes the bounds of the grid's rows: x_0 = `start`, the continuity and time rows 0, the
    /// deflection rows ±`max_deflection`. The terminal rows' bounds are the problem's.
    pub(crate) fn constraint_bounds(&self, start: &[f64], max_deflection: &[f64], lower: &mut [f64], upper: &mut [f64]) {
        let n = self.n;
        lower[..3 * n].copy_from_slice(start);
        upper[..3 * n].copy_from_slice(start);
        for k in 0..self.intervals() {
            let first = self.group_starts[k];
            let head = self.head_rows(k);
            lower[first..first + head].fill(0.0);
            upper[first..first + head].fill(0.0);
            let row = first + head;
            for (row, i) in (row..).zip(self.deflection_joints(k)) {
                lower[row] = -max_deflection[i];
                upper[row] = max_deflection[i];
            }
        }
    }

    /// Writes the scales ([`crate::optim::NlpScaling`]) of the variables and of the grid's rows:
    /// `state` (3n) for x_k and for the start and continuity rows, `control` (n) for w_k, `time`
    /// for T_k and the rows T_{k+1} − T_k, `deflection` (n) for the deflection rows. The problem's
    /// terminal rows (from [`Self::terminal_start`]) are left to the caller.
    pub(crate) fn scales(&self, state: &[f64], control: &[f64], time: f64, deflection: &[f64], variables: &mut [f64], rows: &mut [f64]) {
        let n = self.n;
        for k in 0..=self.intervals() {
            let s = self.state_index(k);
            variables[s..s + 3 * n].copy_from_slice(state);
            if k < self.intervals() {
                variables[s + 3 * n..s + 4 * n].copy_from_slice(control);
                variables[s + 4 * n] = time;
            }
        }
        rows[..3 * n].copy_from_slice(state);
        for k in 0..self.intervals() {
            let mut row = self.group_starts[k];
            rows[row..row + 3 * n].copy_from_slice(state);
            row += 3 * n;
            if self.has_time_row(k) {
                rows[row] = time;
                row += 1;
            }
            for (r, i) in (row..).zip(self.deflection_joints(k)) {
                rows[r] = deflection[i];
            }
        }
    }

    /// `f` plus the control effort Σ_k ½ (T_k / N) r w_kᵀw_k, added interval by interval.
    pub(crate) fn add_control_effort(&self, x: &[f64], mut f: f64) -> f64 {
        let (n_int, r) = (self.intervals(), self.settings.regularization);
        for k in 0..n_int {
            let (_, w, t) = self.block(x, k);
            f += 0.5 * r * t / n_int as f64 * w.iter().map(|v| v * v).sum::<f64>();
        }
        f
    }

    /// Adds the gradient of the control effort ([`Self::add_control_effort`]) to `g`: r T_k / N · w_k and ½ r / N · w_kᵀw_k.
    pub(crate) fn add_control_effort_gradient(&self, x: &[f64], g: &mut [f64]) {
        let (n_int, r) = (self.intervals(), self.settings.regularization);
        for k in 0..n_int {
            let (_, w, t) = self.block(x, k);
            let c = self.control_index(k);
            for i in 0..self.n {
                g[c + i] += r * t / n_int as f64 * w[i];
            }
            g[self.time_index(k)] += 0.5 * r / n_int as f64 * w.iter().map(|v| v * v).sum::<f64>();
        }
    }

    /// Writes the values of the grid's rows into `c` (NaN on an interval whose integration failed).
    pub(crate) fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        let n = self.n;
        let (n_int, steps) = (self.intervals(), self.settings.substeps);
        c[..3 * n].copy_from_slice(&x[..3 * n]);
        let maps = self.per_interval(|dynamics, k| {
            let (xs, w, t) = self.block(x, k);
            dynamics.interval(xs, w, t, n_int, steps)
        });
        for (k, map) in maps.into_iter().enumerate() {
            let (_, _, t) = self.block(x, k);
            let mut row = self.group_starts[k];
            let next = self.state_index(k + 1);
            let rows = self.sub_rows_of(k);
            match map {
                Ok((end, sub)) => {
                    for a in 0..3 * n {
                        c[row + a] = x[next + a] - end[a];
                    }
                    row += 3 * n;
                    if self.has_time_row(k) {
                        c[row] = x[self.time_index(k + 1)] - t;
                        row += 1;
                    }
                    for (r, &b) in self.check_points.of(k).iter().enumerate() {
                        c[row + r] = sub[b];
                    }
                    row += rows;
                }
                Err(e) => {
                    self.record(e);
                    let head = self.head_rows(k) + rows;
                    c[row..row + head].fill(f64::NAN);
                    row += head;
                }
            }
            if self.has_node_deflection(k) {
                for i in 0..n {
                    c[row + i] = x[next + i] - x[next + n + i];
                }
            }
        }
    }

    /// The (row, column) entries of the grid's rows, in the order [`Self::jacobian_values`] writes
    /// them.
    pub(crate) fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let n = self.n;
        let m = self.block_size();
        let mut e: Vec<(usize, usize)> = (0..3 * n).map(|a| (a, a)).collect();
        for k in 0..self.intervals() {
            let mut row = self.group_starts[k];
            let (zk, next) = (self.state_index(k), self.state_index(k + 1));
            for a in 0..3 * n {
                e.push((row + a, next + a));
                e.extend((0..m).map(|j| (row + a, zk + j)));
            }
            row += 3 * n;
            if self.has_time_row(k) {
                e.push((row, self.time_index(k + 1)));
                e.push((row, self.time_index(k)));
                row += 1;
            }
            for b in 0..self.sub_rows_of(k) {
                e.extend((0..m).map(|j| (row + b, zk + j)));
            }
            row += self.sub_rows_of(k);
            if self.has_node_deflection(k) {
                for i in 0..n {
                    e.push((row + i, next + i));
                    e.push((row + i, next + n + i));
                }
            }
        }
        e
    }

    /// Writes the values of [`Self::jacobian_structure`] at x into the front of `v`; returns how
    /// many it wrote.
    pub(crate) fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) -> usize {
        let n = self.n;
        let m = self.block_size();
        let sens = self.all_sensitivities(x);
        v[..3 * n].fill(1.0);
        let mut p = 3 * n;
        for (k, s) in sens.iter().enumerate() {
            for a in 0..3 * n {
                v[p] = 1.0;
                p += 1;
                for j in 0..m {
                    v[p] = s.as_ref().map_or(f64::NAN, |s| -s.d_end[(a, j)]);
                    p += 1;
                }
            }
            if self.has_time_row(k) {
                v[p] = 1.0;
                v[p + 1] = -1.0;
                p += 2;
            }
            for &b in self.check_points.of(k) {
                for j in 0..m {
                    v[p] = s.as_ref().map_or(f64::NAN, |s| s.d_sub[(b, j)]);
                    p += 1;
                }
            }
            if self.has_node_deflection(k) {
                for _ in 0..n {
                    v[p] = 1.0;
                    v[p + 1] = -1.0;
                    p += 2;
                }
            }
        }
        p
    }

    /// The sensitivities of every interval at x (None where the integration failed).
    fn all_sensitivities(&mut self, x: &[f64]) -> Vec<Option<IntervalSensitivities>> {
        let (n_int, s) = (self.intervals(), self.settings.substeps);
        let results = self.per_interval(|dynamics, k| {
            let (xs, w, t) = self.block(x, k);
            dynamics.sensitivities(xs, w, t, n_int, s)
        });
        results
            .into_iter()
            .map(|r| match r {
                Ok(sens) => Some(sens),
                Err(e) => {
                    self.record(e);
                    None
                }
            })
            .collect()
    }

    /// `f(dynamics, k)` for every interval k, in interval order: in parallel (the `parallel`
    /// feature), each worker with its own copy of the dynamics and its workspaces, kept in the grid
    /// for the next evaluation (the workspaces hold no results between calls). The intervals
    /// are independent and each is computed by the same code on any thread, so the values are
    /// those of the serial loop, bit for bit. A single direction's solve so uses both cores; in a
    /// sweep, whose chains already keep the cores busy, the intervals run on the chain's thread.
    fn per_interval<R: Send>(&self, f: impl Fn(&mut ElasticDynamics, usize) -> R + Sync + Send) -> Vec<R> {
        let intervals: Vec<usize> = (0..self.intervals()).collect();
        let dynamics = &self.dynamics;
        self.workers.map(&intervals, || dynamics.clone(), |d, &k| f(d, k))
    }

    /// The stages of the grid for the SQP's stage-wise convexification: the states of stage k are
    /// x_k and, after the first, the time copy T_k; its controls w_k, and on the first stage T_0
    /// (free, not fixed by the initial rows); its dynamics rows the continuity rows of interval k
    /// and T_{k+1} − T_k.
    pub(crate) fn stage_layout(&self) -> StageLayout {
        let n = self.n;
        let stages = (0..self.intervals())
            .map(|k| {
                let x = self.state_index(k);
                let mut states: Vec<usize> = (x..x + 3 * n).collect();
                let mut controls: Vec<usize> = (self.control_index(k)..self.control_index(k) + n).collect();
                if k == 0 {
                    controls.push(self.time_index(k));
                } else {
                    states.push(self.time_index(k));
                }
                let start = self.group_starts[k];
                let dynamics_rows = (start..start + self.head_rows(k)).collect();
                Stage { states, controls, dynamics_rows }
            })
            .collect();
        let xn = self.state_index(self.intervals());
        StageLayout { initial_rows: (0..3 * n).collect(), stages, final_states: (xn..xn + 3 * n).collect() }
    }

    /// The node blocks, one per interval and the final state x_N.
    pub(crate) fn hessian_blocks(&self) -> Vec<Range<usize>> {
        let m = self.block_size();
        let mut blocks: Vec<Range<usize>> = (0..self.intervals()).map(|k| k * m..(k + 1) * m).collect();
        let last = self.intervals() * m;
        blocks.push(last..last + 3 * self.n);
        blocks
    }

    /// The upper triangles of the node blocks, block by block, row by row.
    pub(crate) fn hessian_structure(&self) -> Vec<(usize, usize)> {
        let mut e = Vec::new();
        for block in self.hessian_blocks() {
            for i in block.clone() {
                e.extend((i..block.end).map(|j| (i, j)));
            }
        }
        e
    }

    /// Writes the Hessian of the Lagrangian at (x, λ) in the order of [`Self::hessian_structure`]
    /// (the model the settings choose, see the [module documentation](self)).
    pub(crate) fn hessian_values(&mut self, x: &[f64], lambda: &[f64], v: &mut [f64]) {
        let n = self.n;
        let m = self.block_size();
        let n_int = self.intervals();
        let r = self.settings.regularization;
        let steps = self.settings.substeps;
        v.fill(0.0);
        let blocks = self.per_interval(|dynamics, k| {
            let (xs, w, t) = self.block(x, k);
            let row = self.group_starts[k];
            let end_weights: Vec<f64> = lambda[row..row + 3 * n].iter().map(|l| -l).collect();
            match self.settings.hessian {
                OcpHessian::Exact => {
                    let sub_start = row + self.head_rows(k);
                    let hessian_steps = self.settings.hessian_substeps();
                    let mut full_sub = vec![0.0; (2 * hessian_steps - 1) * n];
                    if hessian_steps == steps {
                        for (r, &b) in self.check_points.of(k).iter().enumerate() {
                            full_sub[b] = lambda[sub_start + r];
                        }
                    }
                    if hessian_steps == 1 && full_sub.iter().all(|v| *v == 0.0) {
                        // The same matrix, by the second-order adjoint of the step.
                        dynamics.weighted_rk4_hessian(xs, w, t, n_int, &end_weights)
                    } else {
                        dynamics.weighted_hessian(xs, w, t, n_int, hessian_steps, &end_weights, &full_sub)
                    }
                }
                OcpHessian::EulerModel => dynamics.weighted_euler_hessian(xs, w, t, n_int, &end_weights),
                OcpHessian::GaussNewton => Ok(DMatrix::from_diagonal_element(m, m, self.settings.proximal)),
            }
        });
        let mut p = 0;
        for (k, result) in blocks.into_iter().enumerate() {
            let (_, w, t) = self.block(x, k);
            let mut h = result.unwrap_or_else(|e| {
                self.record(e);
                DMatrix::zeros(m, m)
            });
            // ∇² of ½ (T/N) r wᵀw: (w, w) = r T / N · I, (w, T) = r w / N.
            for i in 0..n {
                h[(3 * n + i, 3 * n + i)] += r * t / n_int as f64;
                h[(3 * n + i, 4 * n)] += r * w[i] / n_int as f64;
                h[(4 * n, 3 * n + i)] += r * w[i] / n_int as f64;
            }
            for i in 0..m {
                for j in i..m {
                    v[p] = h[(i, j)];
                    p += 1;
                }
            }
        }
        let delta = if self.settings.hessian == OcpHessian::GaussNewton { self.settings.proximal } else { 0.0 };
        for i in 0..3 * n {
            for j in i..3 * n {
                v[p] = if i == j { delta } else { 0.0 };
                p += 1;
            }
        }
    }

    /// The node trajectory of the variables x, and t_f (T_0).
    pub(crate) fn trajectory(&self, x: &[f64]) -> (Trajectory, f64) {
        let n = self.n;
        let n_int = self.intervals();
        let tf = x[self.time_index(0)];
        let node = |k: usize, part: usize| x[self.state_index(k) + part * n..self.state_index(k) + (part + 1) * n].to_vec();
        let trajectory = Trajectory {
            t: (0..=n_int).map(|k| tf * k as f64 / n_int as f64).collect(),
            theta: (0..=n_int).map(|k| node(k, 0)).collect(),
            q: (0..=n_int).map(|k| node(k, 1)).collect(),
            qd: (0..=n_int).map(|k| node(k, 2)).collect(),
            w: (0..n_int).map(|k| x[self.control_index(k)..self.control_index(k) + n].to_vec()).collect(),
            substeps: self.settings.substeps,
        };
        (trajectory, tf)
    }

    /// The variables of the trajectory that the piecewise-constant `controls` (N rows of n,
    /// clipped to `motor_limits`) drive from `start` over t_f = `tf`: the nodes simulated with the
    /// grid's integrator, so that the continuity rows hold exactly.
    pub(crate) fn simulate_controls(&mut self, start: &[f64], controls: &[Vec<f64>], motor_limits: &[f64], tf: f64) -> Result<Vec<f64>> {
        let n = self.n;
        let n_int = self.intervals();
        let steps = self.settings.substeps;
        crate::error::ensure_count("control intervals", controls.len(), n_int)?;
        let mut x = vec![0.0; self.variables()];
        let mut state = start.to_vec();
        for (k, w) in controls.iter().enumerate() {
            crate::error::ensure_len("motor velocities w", w, n)?;
            let w: Vec<f64> = w.iter().zip(motor_limits).map(|(v, l)| v.clamp(-l, *l)).collect();
            let s = self.state_index(k);
            x[s..s + 3 * n].copy_from_slice(&state);
            x[s + 3 * n..s + 4 * n].copy_from_slice(&w);
            x[s + 4 * n] = tf;
            match self.dynamics.interval(&state, &w, tf, n_int, steps) {
                Ok((end, _)) if end.iter().all(|v| v.is_finite()) => state = end,
                // The state left the robot's domain (non-finite, or a mass matrix that does not
                // factor): RK4 diverged, which it does on a vibration faster than its step resolves.
                _ => {
                    let step = tf / (n_int * steps) as f64;
                    let period = self.dynamics.fastest_period(&start[n..2 * n])?;
                    return Err(Error::UnresolvedVibration { period, step });
                }
            }
        }
        let s = self.state_index(n_int);
        x[s..s + 3 * n].copy_from_slice(&state);
        Ok(x)
    }
}
