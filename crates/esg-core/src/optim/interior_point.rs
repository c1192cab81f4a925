//! A primal-dual interior-point method for [`Nlp`]s with exact second derivatives: the algorithm of
//! IPOPT (Wächter & Biegler, *On the implementation of an interior-point filter line-search
//! algorithm for large-scale nonlinear programming*, Math. Program. 106, 2006; cited below as WB)
//! without its feasibility restoration phase.
//!
//! **Why beside the SQP method.** The QP subproblems of [`super::SqpSolver`] need a positive
//! definite quadratic term, and on the shooting problems of `esg verify` the exact Hessian of the
//! Lagrangian is indefinite on the null space of the equalities: it is positive definite only once
//! the active deflection bounds are added, which a block-wise convexification cannot see, so the SQP
//! converges linearly (design notes §4). Here the inequalities are barrier terms whose curvature
//! μ/s² grows as they become active, and the Hessian is modified only when the whole KKT matrix has
//! the wrong inertia (by δ_w I, as IPOPT), i.e. when W + Σ is not positive definite on the null space
//! of *all* the linearized constraints with their barrier weights — the test the SQP's model lacks.
//!
//! **The problem** min f(x) s.t. c_L ≤ c(x) ≤ c_U, x_L ≤ x ≤ x_U is rewritten (WB §3.4) with a slack
//! s_r for every inequality row: c_r(x) − s_r = 0, c_L,r ≤ s_r ≤ c_U,r; equality rows c_r(x) = c_L,r;
//! rows without bounds are dropped; variables with x_L = x_U are fixed at that value. On v = (x, s)
//! with its bounds the barrier problem is
//!
//! ```text
//!   min φ_μ(v) = f(x) − μ Σ ln(vᵢ − lᵢ) − μ Σ ln(uᵢ − vᵢ)   s.t.  h(v) = 0,
//! ```
//!
//! and each iteration takes a Newton step on its primal-dual optimality conditions (WB eqs.
//! (4)–(5), (11)–(13)):
//!
//! 1. **Convergence** on the KKT residuals of the original problem: scaled stationarity of the
//!    Lagrangian, ‖h‖∞, and complementarity maxᵢ (vᵢ − lᵢ) z_L,i, (uᵢ − vᵢ) z_U,i ([`KktResiduals`]).
//! 2. **Barrier update**, monotone (Fiacco–McCormick, WB eq. (7)): once the barrier problem's error is
//!    below κ_ε μ, μ ← max(μ_min, min(κ_μ μ, μ^θ_μ)) with κ_ε = 10, κ_μ = 0.2, θ_μ = 1.5,
//!    μ_min = tol_complementarity / 10; the fraction to the boundary τ = max(0.99, 1 − μ).
//! 3. **Newton step** from the KKT system of `optim/kkt_system.rs` (the slacks condensed out), with
//!    IPOPT's inertia correction (WB Algorithm IC): δ_w = 0 first; if the inertia is not (n, m, 0),
//!    δ_w = 10⁻⁴ (or a third of the last one used), then ×100 (×8 after a first success) until it is;
//!    a singular K (a zero pivot, an inaccurate solve) gets δ_c = 10⁻⁸ μ^¼ on the rows first.
//! 4. **Fraction to the boundary** (WB eq. (15)): the largest α ≤ 1 with v + αΔv ≥ (1 − τ)(v − l)
//!    (and the same at the upper bounds), and separately for the bound multipliers z.
//! 5. **Filter line search** on (θ = ‖h‖₁, φ_μ) (WB §2.3, [`super::filter`]): backtracking by
//!    halves from that α; a trial point is accepted if the filter accepts it and either (switching
//!    condition, θ ≤ θ_min and a descent direction) Armijo holds on φ_μ, or θ or φ_μ decrease by a
//!    margin. The first rejected trial point whose θ did not decrease gets one **second-order
//!    correction** (WB §2.4): the same factorization with h(v) replaced by αh(v) + h(v + αΔv).
//!    No acceptable step: the filter is emptied once and the search repeated; a second failure ends
//!    the solve — [`SqpStatus::LocallyInfeasible`] if the constraints are violated and no step
//!    reduces their linearized ℓ1 violation by more than a thousandth (the elastic QP of the SQP method, solved once by
//!    Clarabel; IPOPT would enter its restoration phase here, which this solver does not have),
//!    else [`SqpStatus::LineSearchFailed`].
//! 6. **Update** v, and the constraint multipliers by the same α (WB eq. (14)); the bound multipliers
//!    by their own step, then kept within a factor κ_Σ = 10¹⁰ of μ/(v − l) (WB eq. (16)).
//!
//! **Multipliers** in the [`Nlp`] convention: λ = y (so λ_r = z_U,s − z_L,s on an inequality
//! row), z = z_U,x − z_L,x, and at a fixed variable the residual of stationarity.
//!
//! The problem must give its Hessian ([`Nlp::hessian_structure`]); there is no quasi-Newton mode.

use std::time::Instant;

use super::filter::{Filter, GAMMA_F, GAMMA_THETA};
use super::interior_point_settings::InteriorPointSettings;
use super::kkt_system::KktSystem;
use super::problem::{Nlp, NlpDims, StartingData};
use super::qp::{BoundKind, QpSettings, QpSubproblem};
use super::solution::{KktResiduals, SqpCounts, SqpSolution};
use super::sparse::SparseMatrix;
use super::status::SqpStatus;
use crate::error::{Error, NumericalMethod, Result};

/// Iterates or values beyond this magnitude count as diverged.
const DIVERGENCE: f64 = 1e20;
/// The scaling threshold s_max of the KKT residuals (IPOPT's default).
const S_MAX: f64 = 100.0;
/// κ_ε, κ_μ, θ_μ of the barrier update (WB eq. (7)).
const KAPPA_EPSILON: f64 = 10.0;
const KAPPA_MU: f64 = 0.2;
const THETA_MU: f64 = 1.5;
/// τ_min of the fraction to the boundary.
const TAU_MIN: f64 = 0.99;
/// κ_Σ of the bound multipliers' safeguard (WB eq. (16)).
const KAPPA_SIGMA: f64 = 1e10;
/// s_θ, s_φ, δ of the switching condition and η_φ of Armijo (WB §2.3).
const S_THETA: f64 = 1.1;
const S_PHI: f64 = 2.3;
const SWITCH_DELTA: f64 = 1.0;
const ETA_PHI: f64 = 1e-8;
/// γ_α of the smallest step length (WB eq. (23)).
const GAMMA_ALPHA: f64 = 0.05;
/// The inertia correction's constants (WB Algorithm IC): δ̄_w⁰, δ_w^min, δ_w^max, κ_w⁻, κ̄_w⁺, κ_w⁺,
/// δ̄_c, κ_c.
const DELTA_W_FIRST: f64 = 1e-4;
const DELTA_W_MIN: f64 = 1e-20;
const DELTA_W_MAX: f64 = 1e40;
const KAPPA_W_MINUS: f64 = 1.0 / 3.0;
const KAPPA_W_PLUS_FIRST: f64 = 100.0;
const KAPPA_W_PLUS: f64 = 8.0;
const DELTA_C: f64 = 1e-8;
const KAPPA_C: f64 = 0.25;

/// The interior-point solver. Build it once with its settings and call
/// [`InteriorPointSolver::solve`] for each problem; the workspace (the KKT pattern and its
/// fill-reducing order) is kept for the next problem of the same structure.
#[derive(Debug)]
pub struct InteriorPointSolver {
    settings: InteriorPointSettings,
    workspace: Option<Workspace>,
}

/// What identifies a problem's structure.
#[derive(Clone, Debug, PartialEq)]
struct Structure {
    dims: NlpDims,
    jacobian: Vec<(usize, usize)>,
    hessian: Vec<(usize, usize)>,
}

/// How a row enters the barrier problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Row {
    Equality,
    Inequality,
    Free,
}

#[derive(Debug)]
struct Workspace {
    structure: Structure,
    kkt: KktSystem,
    jac: SparseMatrix,
    jac_entries: Vec<f64>,
    hess_entries: Vec<f64>,
    rows: Vec<Row>,
    /// v = (x, s): the slack of row r at n + r (used only on inequality rows).
    v: Vec<f64>,
    v_trial: Vec<f64>,
    dv: Vec<f64>,
    dv_soc: Vec<f64>,
    lo: Vec<f64>,
    up: Vec<f64>,
    /// Whether entry i of v moves (a variable not fixed, the slack of an inequality row).
    free: Vec<bool>,
    row_used: Vec<bool>,
    y: Vec<f64>,
    dy: Vec<f64>,
    zl: Vec<f64>,
    zu: Vec<f64>,
    dzl: Vec<f64>,
    dzu: Vec<f64>,
    g: Vec<f64>,
    c: Vec<f64>,
    c_trial: Vec<f64>,
    cl: Vec<f64>,
    cu: Vec<f64>,
    /// The elastic QP of the infeasibility test and its proximal term, made when first needed.
    elastic: Option<(QpSubproblem, SparseMatrix)>,
    /// ∇_v of the Lagrangian (x part, then the slacks').
    grad_lag: Vec<f64>,
    sigma: Vec<f64>,
    diag_x: Vec<f64>,
    diag_c: Vec<f64>,
    rhs: Vec<f64>,
    rhs_s: Vec<f64>,
    /// Jᵀy at the iterate ([`Self::lagrangian_gradient`]).
    jty: Vec<f64>,
    /// h(v) at the iterate, and the second-order correction's.
    h: Vec<f64>,
    h_soc: Vec<f64>,
}

impl InteriorPointSolver {
    /// A solver with these settings.
    pub fn new(settings: InteriorPointSettings) -> Self {
        Self { settings, workspace: None }
    }

    /// The settings.
    pub fn settings(&self) -> &InteriorPointSettings {
        &self.settings
    }

    /// Solves `problem` from `x0` (moved strictly inside its bounds), with zero constraint
    /// multipliers and unit bound multipliers, at the barrier parameter μ₀.
    ///
    /// Returns the [`SqpSolution`] whatever the status — look at it, or call
    /// [`SqpSolution::optimal`]. An [`Error`] only for a problem that is not well formed: sizes that
    /// disagree with [`Nlp::dims`], non-finite `x0`, NaN bounds or a lower bound above an upper one,
    /// a Jacobian or Hessian entry outside the matrix, a problem without a Hessian, non-finite values
    /// at `x0` ([`Error::NotFinite`]).
    pub fn solve<P: Nlp + ?Sized>(&mut self, problem: &mut P, x0: &[f64]) -> Result<SqpSolution> {
        self.solve_warm(problem, x0, None)
    }

    /// [`InteriorPointSolver::solve`] from initial multipliers (λ₀, z₀) in the [`Nlp`] convention,
    /// e.g. those of a neighbouring problem's solution: the barrier starts at the settings' warm μ,
    /// the variables are pushed inside their bounds by the warm distance only, and each bound
    /// multiplier is at least μ over its distance to the bound.
    pub fn solve_warm<P: Nlp + ?Sized>(
        &mut self,
        problem: &mut P,
        x0: &[f64],
        multipliers: Option<(&[f64], &[f64])>,
    ) -> Result<SqpSolution> {
        let start = Instant::now();
        let StartingData { dims, xl, xu, cl, cu } = StartingData::read(problem, x0, multipliers)?;
        let (n, m) = (dims.variables, dims.constraints);
        let Some(hessian) = problem.hessian_structure() else {
            return Err(Error::OutOfRange {
                what: "interior-point method: the problem's Hessian".to_owned(),
                requirement: "given (Nlp::hessian_structure); the method has no quasi-Newton mode".to_owned(),
                value: 0.0,
            });
        };
        let structure = Structure { dims, jacobian: problem.jacobian_structure(), hessian };
        if !self.workspace.as_ref().is_some_and(|w| w.structure == structure) {
            self.workspace = None;
            self.workspace = Some(Workspace::new(structure)?);
        }
        let Some(w) = self.workspace.as_mut() else {
            return Err(Error::Internal { what: "the interior-point workspace was not set up".to_owned() });
        };
        w.set_bounds(&xl, &xu, &cl, &cu);
        let (mu0, push) = match multipliers {
            Some(_) => (self.settings.warm_barrier, self.settings.warm_barrier.min(self.settings.bound_push)),
            None => (self.settings.initial_barrier, self.settings.bound_push),
        };
        for (j, &x) in x0.iter().enumerate() {
            w.v[j] = if w.free[j] { push_inside(x, w.lo[j], w.up[j], push) } else { w.lo[j] };
        }
        let f0 = problem.objective(&w.v[..n]);
        problem.constraints(&w.v[..n], &mut w.c);
        if !f0.is_finite() {
            return Err(Error::NotFinite { what: "objective at the initial point".to_owned(), value: f0 });
        }
        if let Some(&value) = w.c.iter().find(|v| !v.is_finite()) {
            return Err(Error::NotFinite { what: "constraints at the initial point".to_owned(), value });
        }
        for r in 0..m {
            let i = n + r;
            w.v[i] = if w.rows[r] == Row::Inequality { push_inside(w.c[r], w.lo[i], w.up[i], push) } else { 0.0 };
        }
        w.y.fill(0.0);
        w.zl.fill(0.0);
        w.zu.fill(0.0);
        for i in 0..n + m {
            if !w.free[i] {
                continue;
            }
            let (to_lo, to_up) = (w.v[i] - w.lo[i], w.up[i] - w.v[i]);
            let (mut zl, mut zu) = (1.0, 1.0);
            if let Some((lambda0, z0)) = multipliers {
                let signed = if i < n { z0[i] } else { lambda0[i - n] };
                zl = (-signed).max(0.0).max(mu0 / to_lo);
                zu = signed.max(0.0).max(mu0 / to_up);
            }
            if to_lo.is_finite() {
                w.zl[i] = zl;
            }
            if to_up.is_finite() {
                w.zu[i] = zu;
            }
        }
        if let Some((lambda0, _)) = multipliers {
            for ((y, &l), &used) in w.y.iter_mut().zip(lambda0).zip(&w.row_used) {
                *y = if used { l } else { 0.0 };
            }
        }
        run(&self.settings, w, problem, f0, mu0, start)
    }
}

/// `value` moved strictly inside [lo, up] (WB §3.6): at least p_L = min(κ max(1, |l|), κ (u − l))
/// from the lower bound, and the same from the upper one.
fn push_inside(value: f64, lo: f64, up: f64, kappa: f64) -> f64 {
    let gap = up - lo;
    let mut v = value;
    if lo.is_finite() {
        let p = (kappa * lo.abs().max(1.0)).min(if gap.is_finite() { kappa * gap } else { f64::INFINITY });
        v = v.max(lo + p);
    }
    if up.is_finite() {
        let p = (kappa * up.abs().max(1.0)).min(if gap.is_finite() { kappa * gap } else { f64::INFINITY });
        v = v.min(up - p);
    }
    v
}

impl Workspace {
    fn new(structure: Structure) -> Result<Self> {
        let NlpDims { variables: n, constraints: m } = structure.dims;
        let jac = SparseMatrix::from_entries("Jacobian", m, n, &structure.jacobian)?;
        SparseMatrix::symmetric_upper_from_entries("Hessian", n, &structure.hessian)?;
        let kkt = KktSystem::new(n, m, &structure.hessian, &structure.jacobian)?;
        let nv = n + m;
        Ok(Self {
            kkt,
            jac,
            jac_entries: vec![0.0; structure.jacobian.len()],
            hess_entries: vec![0.0; structure.hessian.len()],
            rows: vec![Row::Free; m],
            v: vec![0.0; nv],
            v_trial: vec![0.0; nv],
            dv: vec![0.0; nv],
            dv_soc: vec![0.0; nv],
            lo: vec![0.0; nv],
            up: vec![0.0; nv],
            free: vec![false; nv],
            row_used: vec![false; m],
            y: vec![0.0; m],
            dy: vec![0.0; m],
            zl: vec![0.0; nv],
            zu: vec![0.0; nv],
            dzl: vec![0.0; nv],
            dzu: vec![0.0; nv],
            g: vec![0.0; n],
            c: vec![0.0; m],
            c_trial: vec![0.0; m],
            cl: vec![0.0; m],
            cu: vec![0.0; m],
            elastic: None,
            grad_lag: vec![0.0; nv],
            sigma: vec![0.0; nv],
            diag_x: vec![0.0; n],
            diag_c: vec![0.0; m],
            rhs: vec![0.0; n + m],
            rhs_s: vec![0.0; m],
            jty: vec![0.0; n],
            h: vec![0.0; m],
            h_soc: vec![0.0; m],
            structure,
        })
    }

    fn n(&self) -> usize {
        self.g.len()
    }

    fn m(&self) -> usize {
        self.c.len()
    }

    fn set_bounds(&mut self, xl: &[f64], xu: &[f64], cl: &[f64], cu: &[f64]) {
        let n = xl.len();
        for j in 0..n {
            self.lo[j] = xl[j];
            self.up[j] = xu[j];
            self.free[j] = xl[j] != xu[j];
        }
        for r in 0..cl.len() {
            let i = n + r;
            self.rows[r] = if cl[r] == cu[r] {
                Row::Equality
            } else if cl[r].is_finite() || cu[r].is_finite() {
                Row::Inequality
            } else {
                Row::Free
            };
            self.row_used[r] = self.rows[r] != Row::Free;
            self.free[i] = self.rows[r] == Row::Inequality;
            (self.lo[i], self.up[i]) = if self.free[i] { (cl[r], cu[r]) } else { (f64::NEG_INFINITY, f64::INFINITY) };
        }
        self.cl.copy_from_slice(cl);
        self.cu.copy_from_slice(cu);
    }

    /// h(v) of the rows at the constraint values `c` and slacks of `v` (0 on free rows).
    fn residual_of(&self, r: usize, c: &[f64], v: &[f64]) -> f64 {
        match self.rows[r] {
            Row::Equality => c[r] - self.cl[r],
            Row::Inequality => c[r] - v[self.n() + r],
            Row::Free => 0.0,
        }
    }

    /// θ = ‖h‖₁.
    fn theta(&self, c: &[f64], v: &[f64]) -> f64 {
        (0..self.m()).map(|r| self.residual_of(r, c, v).abs()).sum()
    }

    /// The barrier function φ_μ at objective `f` and `v`.
    fn barrier(&self, f: f64, v: &[f64], mu: f64) -> f64 {
        let mut phi = f;
        for (i, &vi) in v.iter().enumerate() {
            if !self.free[i] {
                continue;
            }
            if self.lo[i].is_finite() {
                phi -= mu * (vi - self.lo[i]).ln();
            }
            if self.up[i].is_finite() {
                phi -= mu * (self.up[i] - vi).ln();
            }
        }
        phi
    }

    /// ∇_v L = (∇f + Jᵀy − z_L + z_U, −y − z_L + z_U) into `grad_lag`, and Jᵀy into `jty` (which the
    /// Newton step's right-hand side reads).
    fn lagrangian_gradient(&mut self) {
        let n = self.n();
        self.jty.fill(0.0);
        self.jac.mul_transpose_add(&self.y, &mut self.jty);
        for ((l, g), jty) in self.grad_lag[..n].iter_mut().zip(&self.g).zip(&self.jty) {
            *l = g + jty;
        }
        for r in 0..self.m() {
            self.grad_lag[n + r] = if self.rows[r] == Row::Inequality { -self.y[r] } else { 0.0 };
        }
        for i in 0..self.v.len() {
            if self.free[i] {
                self.grad_lag[i] += self.zu[i] - self.zl[i];
            } else if i >= n {
                self.grad_lag[i] = 0.0;
            }
        }
    }

    /// The scaling s_d of the stationarity and s_c of the complementarity (WB eq. (5)).
    fn scalings(&self) -> (f64, f64) {
        let (nv, m) = (self.v.len(), self.m());
        let z1: f64 = self.zl.iter().chain(&self.zu).map(|v| v.abs()).sum();
        let y1: f64 = self.y.iter().map(|v| v.abs()).sum();
        let count = (nv + m) as f64;
        let s_d = if count > 0.0 { ((y1 + z1) / count).max(S_MAX) / S_MAX } else { 1.0 };
        let s_c = if nv > 0 { (z1 / nv as f64).max(S_MAX) / S_MAX } else { 1.0 };
        (s_d, s_c)
    }

    /// The three parts of the optimality error E_μ (WB eq. (5)): scaled stationarity, ‖h‖∞, scaled
    /// complementarity against μ. [`Self::lagrangian_gradient`] must be current.
    fn optimality_error(&self, mu: f64) -> (f64, f64, f64) {
        let (s_d, s_c) = self.scalings();
        let stationarity = self.grad_lag.iter().zip(&self.free).filter(|(_, &f)| f).fold(0.0f64, |a, (g, _)| a.max(g.abs()));
        let feasibility = (0..self.m()).fold(0.0f64, |a, r| a.max(self.residual_of(r, &self.c, &self.v).abs()));
        let mut complementarity: f64 = 0.0;
        for i in 0..self.v.len() {
            if !self.free[i] {
                continue;
            }
            if self.lo[i].is_finite() {
                complementarity = complementarity.max(((self.v[i] - self.lo[i]) * self.zl[i] - mu).abs());
            }
            if self.up[i].is_finite() {
                complementarity = complementarity.max(((self.up[i] - self.v[i]) * self.zu[i] - mu).abs());
            }
        }
        (stationarity / s_d, feasibility, complementarity / s_c)
    }

    /// Writes the barrier diagonal Σ = z_L/(v − l) + z_U/(u − v).
    fn barrier_diagonal(&mut self) {
        for i in 0..self.v.len() {
            let mut s = 0.0;
            if self.free[i] {
                if self.lo[i].is_finite() {
                    s += self.zl[i] / (self.v[i] - self.lo[i]);
                }
                if self.up[i].is_finite() {
                    s += self.zu[i] / (self.up[i] - self.v[i]);
                }
            }
            self.sigma[i] = s;
        }
    }

    /// ∂φ_μ/∂vᵢ.
    fn barrier_gradient(&self, i: usize, mu: f64) -> f64 {
        let mut d = if i < self.n() { self.g[i] } else { 0.0 };
        if self.lo[i].is_finite() {
            d -= mu / (self.v[i] - self.lo[i]);
        }
        if self.up[i].is_finite() {
            d += mu / (self.up[i] - self.v[i]);
        }
        d
    }

    /// Writes K for (δ_w, δ_c) and factors it: `Some(positive inertia)` or `None` if singular.
    fn factor(&mut self, delta_w: f64, delta_c: f64) -> Result<Option<usize>> {
        let n = self.n();
        for j in 0..n {
            self.diag_x[j] = if self.free[j] { self.sigma[j] + delta_w } else { 1.0 };
        }
        for r in 0..self.m() {
            self.diag_c[r] = match self.rows[r] {
                Row::Equality => delta_c,
                Row::Inequality => 1.0 / (self.sigma[n + r] + delta_w) + delta_c,
                Row::Free => 1.0,
            };
        }
        let var_free = &self.free[..n];
        self.kkt.write(&self.hess_entries, &self.diag_x, &self.jac_entries, &self.diag_c, var_free, &self.row_used)?;
        Ok(self.kkt.factor())
    }

    /// Solves for the step (Δv, Δy) with the current factorization and the row residuals `h` in
    /// the right-hand side (with `soc`, the second-order correction's `h_soc`), and writes it to
    /// `dv`, `dy` (or to `dv_soc` alone). `false` if the solve failed.
    fn newton_step(&mut self, mu: f64, delta_w: f64, soc: bool) -> bool {
        let n = self.n();
        for j in 0..n {
            self.rhs[j] = if self.free[j] { -(self.barrier_gradient(j, mu) + self.jty[j]) } else { 0.0 };
        }
        for r in 0..self.m() {
            let i = n + r;
            self.rhs[i] = match self.rows[r] {
                Row::Equality => -(if soc { self.h_soc[r] } else { self.h[r] }),
                Row::Inequality => {
                    // r_s = ∂φ_μ/∂s − y; Δs = (Δy − r_s)/(Σ_s + δ_w).
                    let r_s = self.barrier_gradient(i, mu) - self.y[r];
                    self.rhs_s[r] = r_s;
                    -(if soc { self.h_soc[r] } else { self.h[r] }) - r_s / (self.sigma[i] + delta_w)
                }
                Row::Free => 0.0,
            };
        }
        if !self.kkt.solve(&mut self.rhs) {
            return false;
        }
        let m = self.m();
        let target = if soc { &mut self.dv_soc } else { &mut self.dv };
        target[..n].copy_from_slice(&self.rhs[..n]);
        for r in 0..m {
            let i = n + r;
            target[i] = if self.rows[r] == Row::Inequality { (self.rhs[i] - self.rhs_s[r]) / (self.sigma[i] + delta_w) } else { 0.0 };
        }
        if !soc {
            for r in 0..m {
                self.dy[r] = if self.row_used[r] { self.rhs[n + r] } else { 0.0 };
            }
        }
        target.iter().all(|d| d.is_finite())
    }

    /// The steps of the bound multipliers for the step `dv` (WB eq. (12)).
    fn multiplier_steps(&mut self, mu: f64) {
        for i in 0..self.v.len() {
            self.dzl[i] = 0.0;
            self.dzu[i] = 0.0;
            if !self.free[i] {
                continue;
            }
            if self.lo[i].is_finite() {
                let d = self.v[i] - self.lo[i];
                self.dzl[i] = mu / d - self.zl[i] - self.zl[i] / d * self.dv[i];
            }
            if self.up[i].is_finite() {
                let d = self.up[i] - self.v[i];
                self.dzu[i] = mu / d - self.zu[i] + self.zu[i] / d * self.dv[i];
            }
        }
    }

    /// The largest α ≤ 1 with v + α dv strictly inside by the fraction τ (WB eq. (15)).
    fn primal_fraction_to_boundary(&self, dv: &[f64], tau: f64) -> f64 {
        let mut alpha: f64 = 1.0;
        for (i, &d) in dv.iter().enumerate() {
            if !self.free[i] {
                continue;
            }
            if d < 0.0 && self.lo[i].is_finite() {
                alpha = alpha.min(-tau * (self.v[i] - self.lo[i]) / d);
            }
            if d > 0.0 && self.up[i].is_finite() {
                alpha = alpha.min(tau * (self.up[i] - self.v[i]) / d);
            }
        }
        alpha
    }

    /// The same for the bound multipliers.
    fn dual_fraction_to_boundary(&self, tau: f64) -> f64 {
        let mut alpha: f64 = 1.0;
        for i in 0..self.v.len() {
            if self.dzl[i] < 0.0 && self.zl[i] > 0.0 {
                alpha = alpha.min(-tau * self.zl[i] / self.dzl[i]);
            }
            if self.dzu[i] < 0.0 && self.zu[i] > 0.0 {
                alpha = alpha.min(-tau * self.zu[i] / self.dzu[i]);
            }
        }
        alpha
    }

    /// The multipliers in the [`Nlp`] convention: λ = y, z = z_U − z_L on the variables, and at a
    /// fixed variable −(∇f + Jᵀλ)_j.
    fn nlp_multipliers(&mut self) -> (Vec<f64>, Vec<f64>) {
        let n = self.n();
        self.lagrangian_gradient();
        let z = (0..n).map(|j| if self.free[j] { self.zu[j] - self.zl[j] } else { -(self.g[j] + self.jty[j]) }).collect();
        (self.y.clone(), z)
    }

    /// Whether x is a stationary point of the ℓ1 violation ‖viol(c(x))‖₁ over the variable bounds:
    /// the elastic QP min ½‖p‖² + ‖viol(c + Jp)‖₁ over x_L ≤ x + p ≤ x_U (Clarabel) reduces the
    /// linearized violation by no more than max(`tol`, 10⁻³ ‖viol‖₁) — the SQP method's test of
    /// local infeasibility with a unit proximal term for its quadratic model (which keeps the step
    /// where the linearization holds), applied where this solver's line search has failed.
    fn infeasibility_stationary(&mut self, tol: f64) -> Result<bool> {
        let (n, m) = (self.n(), self.m());
        if self.elastic.is_none() {
            let diagonal: Vec<(usize, usize)> = (0..n).map(|j| (j, j)).collect();
            let mut proximal = SparseMatrix::symmetric_upper_from_entries("proximal term", n, &diagonal)?;
            proximal.set_values(&vec![1.0; n])?;
            let row_kinds: Vec<BoundKind> = (0..m).map(|r| BoundKind::of(self.cl[r], self.cu[r])).collect();
            let var_kinds: Vec<BoundKind> = (0..n).map(|j| BoundKind::of(self.lo[j], self.up[j])).collect();
            let qp = QpSubproblem::new(&proximal, &self.jac, &row_kinds, &var_kinds, true, QpSettings::default())?;
            self.elastic = Some((qp, proximal));
        }
        let Some((qp, proximal)) = self.elastic.as_mut() else { return Ok(false) };
        let row_lo: Vec<f64> = (0..m).map(|r| self.cl[r] - self.c[r]).collect();
        let row_up: Vec<f64> = (0..m).map(|r| self.cu[r] - self.c[r]).collect();
        let var_lo: Vec<f64> = (0..n).map(|j| if self.free[j] { self.lo[j] - self.v[j] } else { 0.0 }).collect();
        let var_up: Vec<f64> = (0..n).map(|j| if self.free[j] { self.up[j] - self.v[j] } else { 0.0 }).collect();
        let zero = vec![0.0; n];
        let status = qp.solve(proximal, &zero, &self.jac, &row_lo, &row_up, &var_lo, &var_up, 1.0)?;
        if !status.is_usable() {
            return Ok(false);
        }
        let linearized: f64 = qp.violations().iter().map(|t| t.max(0.0)).sum();
        let violation: f64 = (0..m).map(|r| (self.cl[r] - self.c[r]).max(0.0) + (self.c[r] - self.cu[r]).max(0.0)).sum();
        // An interior point stops within about μ of the bounds, so "no reduction" is relative.
        Ok(violation > tol && violation - linearized <= tol.max(1e-3 * violation))
    }
}

fn evaluate_derivatives<P: Nlp + ?Sized>(w: &mut Workspace, problem: &mut P, counts: &mut SqpCounts) -> Result<()> {
    let n = w.n();
    problem.gradient(&w.v[..n], &mut w.g);
    problem.jacobian_values(&w.v[..n], &mut w.jac_entries);
    w.jac.set_values(&w.jac_entries)?;
    counts.derivative_evaluations += 1;
    Ok(())
}

/// Outcome of one line search.
enum Search {
    Accepted { alpha: f64, f: f64, soc: bool, f_type: bool },
    Failed,
}

/// The interior-point iteration (see the module documentation).
fn run<P: Nlp + ?Sized>(
    settings: &InteriorPointSettings,
    w: &mut Workspace,
    problem: &mut P,
    f0: f64,
    mu0: f64,
    start: Instant,
) -> Result<SqpSolution> {
    let mut counts = SqpCounts { function_evaluations: 1, ..SqpCounts::default() };
    let (n, m) = (w.n(), w.m());
    evaluate_derivatives(w, problem, &mut counts)?;
    if let Some(&value) = w.g.iter().chain(&w.jac_entries).find(|v| !v.is_finite()) {
        return Err(Error::NotFinite { what: "derivatives at the initial point".to_owned(), value });
    }
    let mut f = f0;
    let mut mu = mu0;
    let mu_min = settings.tol_complementarity / (KAPPA_EPSILON + 1.0);
    let mut tau = TAU_MIN.max(1.0 - mu);
    let mut filter = Filter::default();
    filter.reset(w.theta(&w.c, &w.v));
    let mut last_delta_w = 0.0;
    let mut iterations = 0;
    let mut filter_reset_done = false;
    let mut force_mu_decrease = false;
    let mut residuals;
    if settings.verbose {
        eprintln!(
            "{:>4} {:>14} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
            "iter", "objective", "feas", "stat", "compl", "mu", "delta_w", "alpha"
        );
    }
    let status = loop {
        w.lagrangian_gradient();
        let (stat, feas, compl) = w.optimality_error(0.0);
        residuals = KktResiduals { stationarity: stat, feasibility: feas, complementarity: compl };
        if stat <= settings.tol_stationarity && feas <= settings.tol_feasibility && compl <= settings.tol_complementarity {
            break SqpStatus::Converged;
        }
        if iterations >= settings.max_iterations {
            break SqpStatus::IterationLimit;
        }
        if start.elapsed().as_secs_f64() > settings.time_limit {
            break SqpStatus::TimeLimit;
        }
        // 2. The barrier parameter.
        loop {
            let (s, h, c) = w.optimality_error(mu);
            if (s.max(h).max(c) > KAPPA_EPSILON * mu && !force_mu_decrease) || mu <= mu_min {
                break;
            }
            force_mu_decrease = false;
            mu = mu_min.max((KAPPA_MU * mu).min(mu.powf(THETA_MU)));
            tau = TAU_MIN.max(1.0 - mu);
            filter.reset(w.theta(&w.c, &w.v));
            filter_reset_done = false;
        }
        force_mu_decrease = false;

        // 3. The Newton step with inertia correction.
        problem.hessian_values(&w.v[..n], &w.y, &mut w.hess_entries);
        if w.hess_entries.iter().any(|v| !v.is_finite()) {
            break SqpStatus::Diverged;
        }
        w.barrier_diagonal();
        for r in 0..m {
            w.h[r] = w.residual_of(r, &w.c, &w.v);
        }
        let (mut delta_w, mut delta_c) = (0.0, 0.0);
        let solved = loop {
            let inertia = w.factor(delta_w, delta_c)?;
            let good = inertia == Some(n) && w.newton_step(mu, delta_w, false);
            if good {
                break true;
            }
            if inertia.is_none() && delta_c == 0.0 {
                // Singular: regularize the rows first (WB Algorithm IC, step IC-3).
                delta_c = DELTA_C * mu.powf(KAPPA_C);
                if delta_w == 0.0 {
                    continue;
                }
            }
            delta_w = if delta_w == 0.0 {
                if last_delta_w == 0.0 {
                    DELTA_W_FIRST
                } else {
                    DELTA_W_MIN.max(KAPPA_W_MINUS * last_delta_w)
                }
            } else if last_delta_w == 0.0 {
                KAPPA_W_PLUS_FIRST * delta_w
            } else {
                KAPPA_W_PLUS * delta_w
            };
            if delta_w > DELTA_W_MAX {
                break false;
            }
        };
        if !solved {
            break SqpStatus::Diverged;
        }
        if delta_w > 0.0 {
            last_delta_w = delta_w;
        }
        w.multiplier_steps(mu);

        // 4.–5. Fraction to the boundary and the filter line search.
        let alpha_max = w.primal_fraction_to_boundary(&w.dv, tau);
        let alpha_z = w.dual_fraction_to_boundary(tau);
        let theta = w.theta(&w.c, &w.v);
        let phi = w.barrier(f, &w.v, mu);
        let slope: f64 = (0..n + m).filter(|&i| w.free[i]).map(|i| w.barrier_gradient(i, mu) * w.dv[i]).sum();
        let tiny = (0..n + m).filter(|&i| w.free[i]).all(|i| (w.dv[i] / (1.0 + w.v[i].abs())).abs() < 10.0 * f64::EPSILON);
        let outcome = if tiny {
            // A step at the level of rounding: take it without the line search, and lower μ.
            force_mu_decrease = true;
            let ft = try_point(w, problem, &mut counts, alpha_max, false);
            Search::Accepted { alpha: alpha_max, f: ft, soc: false, f_type: true }
        } else {
            let mut outcome = line_search(w, problem, &mut counts, &filter, mu, tau, theta, phi, slope, alpha_max, delta_w);
            if matches!(outcome, Search::Failed) && !filter_reset_done {
                filter_reset_done = true;
                filter.reset(theta);
                outcome = line_search(w, problem, &mut counts, &filter, mu, tau, theta, phi, slope, alpha_max, delta_w);
            }
            outcome
        };
        let Search::Accepted { alpha, f: f_new, soc, f_type } = outcome else {
            let infeasible = theta > settings.tol_feasibility && w.infeasibility_stationary(settings.tol_feasibility)?;
            break if infeasible { SqpStatus::LocallyInfeasible } else { SqpStatus::LineSearchFailed };
        };
        if !f_type {
            filter.add(theta, phi);
        }
        // 6. The update (v_trial, c_trial hold the accepted point).
        std::mem::swap(&mut w.v, &mut w.v_trial);
        std::mem::swap(&mut w.c, &mut w.c_trial);
        f = f_new;
        for r in 0..m {
            w.y[r] += alpha * w.dy[r];
        }
        for i in 0..n + m {
            w.zl[i] += alpha_z * w.dzl[i];
            w.zu[i] += alpha_z * w.dzu[i];
            if !w.free[i] {
                continue;
            }
            // (max/min, not clamp: a distance rounded to zero must not panic.)
            if w.lo[i].is_finite() {
                let d = w.v[i] - w.lo[i];
                w.zl[i] = w.zl[i].max(mu / (KAPPA_SIGMA * d)).min(KAPPA_SIGMA * mu / d);
            }
            if w.up[i].is_finite() {
                let d = w.up[i] - w.v[i];
                w.zu[i] = w.zu[i].max(mu / (KAPPA_SIGMA * d)).min(KAPPA_SIGMA * mu / d);
            }
        }
        iterations += 1;
        if settings.verbose {
            eprintln!(
                "{iterations:>4} {f:>14.7e} {:>9.2e} {:>9.2e} {:>9.2e} {mu:>9.2e} {delta_w:>9.2e} {alpha:>9.2e}{}",
                residuals.feasibility,
                residuals.stationarity,
                residuals.complementarity,
                if soc { " soc" } else { "" }
            );
        }
        if !f.is_finite() || f.abs() > DIVERGENCE || w.v.iter().any(|v| !v.is_finite() || v.abs() > DIVERGENCE) {
            break SqpStatus::Diverged;
        }
        evaluate_derivatives(w, problem, &mut counts)?;
        if w.g.iter().chain(&w.jac_entries).any(|v| !v.is_finite()) {
            break SqpStatus::Diverged;
        }
    };
    let (lambda, z) = w.nlp_multipliers();
    if settings.verbose {
        eprintln!("interior point: {status} after {iterations} iterations, objective {f:.9e}");
    }
    Ok(SqpSolution {
        status,
        iterations,
        objective: f,
        residuals,
        penalty: 0.0,
        seconds: start.elapsed().as_secs_f64(),
        counts,
        method: NumericalMethod::InteriorPoint,
        x: w.v[..n].to_vec(),
        lambda,
        z,
    })
}

/// The filter line search from `alpha_max` (WB Algorithm A, steps A-5 to A-8, with one
/// second-order correction). On acceptance `v_trial` and `c_trial` hold the accepted point.
#[allow(clippy::too_many_arguments)]
fn line_search<P: Nlp + ?Sized>(
    w: &mut Workspace,
    problem: &mut P,
    counts: &mut SqpCounts,
    filter: &Filter,
    mu: f64,
    tau: f64,
    theta: f64,
    phi: f64,
    slope: f64,
    alpha_max: f64,
    delta_w: f64,
) -> Search {
    let m = w.m();
    let theta_min = filter.theta_min();
    // The smallest step length (WB eq. (23)).
    let alpha_min = GAMMA_ALPHA
        * if slope < 0.0 && theta <= theta_min {
            GAMMA_THETA.min(GAMMA_F * theta / -slope).min(SWITCH_DELTA * theta.powf(S_THETA) / (-slope).powf(S_PHI))
        } else if slope < 0.0 {
            GAMMA_THETA.min(GAMMA_F * theta / -slope)
        } else {
            GAMMA_THETA
        };
    let mut alpha = alpha_max;
    let mut first = true;
    let relax = 10.0 * f64::EPSILON * phi.abs();
    while alpha >= alpha_min.min(alpha_max) {
        let ft = try_point(w, problem, counts, alpha, false);
        let (theta_t, phi_t) = trial_measures(w, ft, mu);
        if let Some(f_type) = acceptable(filter, theta, phi, slope, alpha, theta_t, phi_t, theta_min, relax) {
            return Search::Accepted { alpha, f: ft, soc: false, f_type };
        }
        if first && theta_t.is_finite() && theta_t >= theta {
            // Second-order correction: h_soc = α h(v) + h(v + α Δv), the same factorization.
            for r in 0..m {
                w.h_soc[r] = alpha * w.h[r] + w.residual_of(r, &w.c_trial, &w.v_trial);
            }
            if w.newton_step(mu, delta_w, true) {
                let alpha_soc = w.primal_fraction_to_boundary(&w.dv_soc, tau);
                let fs = try_point(w, problem, counts, alpha_soc, true);
                let (theta_s, phi_s) = trial_measures(w, fs, mu);
                if let Some(f_type) = acceptable(filter, theta, phi, slope, alpha, theta_s, phi_s, theta_min, relax) {
                    counts.second_order_corrections += 1;
                    // The multipliers follow the corrected step's primal length.
                    return Search::Accepted { alpha: alpha_soc.min(alpha), f: fs, soc: true, f_type };
                }
            }
        }
        first = false;
        alpha *= 0.5;
    }
    Search::Failed
}

/// Evaluates the trial point v + α Δv (with `soc`, the second-order correction's step) into
/// `v_trial`, `c_trial`, and returns its objective.
fn try_point<P: Nlp + ?Sized>(w: &mut Workspace, problem: &mut P, counts: &mut SqpCounts, alpha: f64, soc: bool) -> f64 {
    let n = w.n();
    let step = if soc { &w.dv_soc } else { &w.dv };
    for ((t, v), d) in w.v_trial.iter_mut().zip(&w.v).zip(step) {
        *t = v + alpha * d;
    }
    let f = problem.objective(&w.v_trial[..n]);
    problem.constraints(&w.v_trial[..n], &mut w.c_trial);
    counts.function_evaluations += 1;
    f
}

/// θ and φ_μ at the trial point in `v_trial`, `c_trial` (∞ where a value is not finite).
fn trial_measures(w: &Workspace, f: f64, mu: f64) -> (f64, f64) {
    if !f.is_finite() || w.c_trial.iter().any(|c| !c.is_finite()) {
        return (f64::INFINITY, f64::INFINITY);
    }
    let theta = w.theta(&w.c_trial, &w.v_trial);
    let phi = w.barrier(f, &w.v_trial, mu);
    if phi.is_nan() {
        return (f64::INFINITY, f64::INFINITY);
    }
    (theta, phi)
}

/// WB's acceptance tests: `Some(f_type)` if the trial (θ_t, φ_t) is accepted at step length α.
#[allow(clippy::too_many_arguments)]
fn acceptable(
    filter: &Filter,
    theta: f64,
    phi: f64,
    slope: f64,
    alpha: f64,
    theta_t: f64,
    phi_t: f64,
    theta_min: f64,
    relax: f64,
) -> Option<bool> {
    if !theta_t.is_finite() || !phi_t.is_finite() || !filter.acceptable(theta_t, phi_t) {
        return None;
    }
    let switching = slope < 0.0 && theta <= theta_min && alpha * (-slope).powf(S_PHI) > SWITCH_DELTA * theta.powf(S_THETA);
    if switching {
        return (phi_t <= phi + ETA_PHI * alpha * slope + relax).then_some(true);
    }
    (theta_t <= (1.0 - GAMMA_THETA) * theta || phi_t <= phi - GAMMA_F * theta + relax).then_some(false)
}
