//! The SQP method: a line-search sequential quadratic programming method for [`Nlp`]s.
//!
//! Each iteration (Nocedal & Wright, *Numerical Optimization*, 2nd ed., Algorithm 18.3, §18.4):
//!
//! 1. **Convergence test** on the KKT residuals at (xₖ, λₖ, zₖ) ([`KktResiduals`]).
//!    **Feasibility projection** (on by default,
//!    [`SqpSettingsBuilder::feasibility_projection`](super::SqpSettingsBuilder::feasibility_projection)):
//!    if only the feasibility test fails, xₖ is projected onto its linearized constraints in the
//!    metric of the last model B, q = argmin ½qᵀBq s.t. c_L ≤ c + Jq ≤ c_U, x_L ≤ xₖ + q ≤ x_U (the
//!    QP of step 3 without its gradient); if xₖ + q, with the multipliers kept, meets every
//!    tolerance, the solve ends there (the violation after this Newton step on the constraints alone
//!    is O(‖q‖²), its change of stationarity O(‖q‖)); else the iteration goes on from xₖ as if no
//!    projection had been tried, and the next try waits five iterations. (Taking a projected point
//!    that failed the test as the next iterate stalled a filter line search at α = ½ for hundreds of
//!    iterations on a two-joint test robot.) Why: a full step p leaves the violation ½pᵀ∇²c p, so
//!    while a linearly convergent iteration still moves along a direction of small curvature
//!    (design notes §4), the iterates stay above the feasibility tolerance long after they met the
//!    others — on the optimal-control verifier's 3R at [70, 30, 30]° one warm-started solve took 274
//!    iterations, 24 with the projection, its speed 5·10⁻⁵ higher.
//! 2. **Quadratic model** P ≻ 0 of ∇²ₓₓL(xₖ, λₖ), block-diagonal plus, in the exact mode, an
//!    augmented-Lagrangian term: the problem's Hessian H if it is positive definite, else
//!    H + ρJ_EᵀJ_E (J_E the equality rows), which leaves the QP's solution that of H and is positive
//!    definite when H is on the null space of J_E — the exact reduced Hessian of multiple shooting,
//!    whose state blocks are often indefinite — else H with each block's eigenvalues raised to δ;
//!    or damped BFGS block by block (see [`super::hessian`]).
//! 3. **QP subproblem** (§18.1, (18.11)) min ½pᵀBp + ∇fᵀp s.t. c_L ≤ c + Jp ≤ c_U, x_L ≤ x + p ≤ x_U,
//!    solved by Clarabel ([`QpSubproblem`]); its solution gives the step p and the multiplier
//!    estimates λ̂, ẑ. If Clarabel finds it unbounded, B + δI is tried with δ = 10⁻⁴, 10⁻³, … up
//!    to 10 (the "add δI until the QP solve succeeds" safeguard); a persisting failure ends the
//!    solve with [`SqpStatus::QpFailed`].
//!
//!    With [`SqpSettingsBuilder::eqp_step`](super::SqpSettingsBuilder::eqp_step) and a problem that
//!    states its stages ([`Nlp::stage_layout`]), the QP's step is then replaced, where it passes its
//!    tests, by Newton's step on the QP's active set with the problem's own Hessian, or moved along
//!    negative curvature to the next constraint ([`super::eqp`]); its second-order correction is
//!    the EQP's too.
//! 4. **Inconsistent linearization**: if the QP is infeasible — or Clarabel fails on it otherwise
//!    (insufficient progress, numerical error, its iteration limit), which is how it ends on
//!    nearly inconsistent constraints — its elastic form (§18.3, (18.12)) is
//!    solved instead, which minimizes ½pᵀBp + ∇fᵀp + μ·(ℓ1 violation of the linearized constraints).
//!    The penalty is raised by factors of 10 until the step achieves at least a tenth of the
//!    reduction of the linearized violation that the largest penalty achieves (a steering rule in
//!    the spirit of Byrd, Nocedal & Waltz, *Steering exact penalty methods for nonlinear
//!    programming*, Optim. Methods Softw. 23, 2008). If even the largest penalty reduces the
//!    linearized violation by no more than the feasibility tolerance while the violation exceeds
//!    it, xₖ is a stationary point of the violation: [`SqpStatus::LocallyInfeasible`].
//! 5. **Filter line search** (the default, [`Globalization::Filter`]; Wächter & Biegler, *Line search
//!    filter methods for nonlinear programming: motivation and global convergence*, SIAM J. Optim.
//!    16, 2005, as in IPOPT; Nocedal & Wright §15.4): backtracking α = 1, ½, … until the trial point
//!    is acceptable to the filter of earlier (θ, f) pairs (θ = ‖viol‖₁, see [`super::filter`]) and
//!    either (f-type, when θₖ is below θ_min, ∇fᵀp < 0 and α(−∇fᵀp)^2.3 > θₖ^1.1) satisfies Armijo on f,
//!    f(xₖ + αp) ≤ f(xₖ) + ηα∇fᵀp, or (otherwise) reduces θ or f by a margin against the current
//!    iterate; non-f-type iterates enter the filter. Where no step length is acceptable, the **ℓ1
//!    merit function** φ(x; μ) = f(x) + μ‖viol(x)‖₁ (§15.4, §18.3; exact for μ > ‖λ*‖∞, Theorem
//!    17.3) decides along the same p — it takes the place of IPOPT's feasibility restoration — and
//!    it is the whole line search with [`Globalization::LineSearch`]: Armijo
//!    φ(xₖ + αp) ≤ φ(xₖ) + ηαD with D = ∇fᵀp + μ(‖viol_lin(p)‖₁ − ‖viol(xₖ)‖₁). The penalty is kept at
//!    μ ≥ (1 + ρ)‖λ'‖∞ (Han 1977; Powell 1978; λ' the multipliers of the QP as solved), which with
//!    P ≻ 0 makes p a descent direction, D ≤ −pᵀPp − (μ − ‖λ'‖∞)‖viol‖₁ (Theorem 18.2). The rule
//!    (18.36), μ ≥ (∇fᵀp + ½pᵀBp) / ((1 − ρ)‖viol‖₁), was tried first: it drives μ up whenever the
//!    violation is small and the step raises f (on the pendulum swing-up of the tests to 3·10³ at a
//!    violation of 5·10⁻⁴), after which the merit function is dominated by second-order violations
//!    and the steps stall at α ≈ 2·10⁻³. Even with Powell's rule the merit line search needs more
//!    than 400 iterations there, the filter 22. Both Armijo tests are relaxed by the rounding error
//!    10ε_mach|φ| (IPOPT's relaxation, Wächter & Biegler 2006, §3.9). A rejected full step whose
//!    violation did not fall tenfold is retried once with a **second-order correction** (§18.3,
//!    "Second-order correction"; §15.6): the QP again with c(xₖ) replaced by c(xₖ + p) − Jp, which
//!    removes the Maratos effect. Trial points at which the problem returns non-finite values are
//!    rejected like any other. No step length ≥ the minimum: [`SqpStatus::LineSearchFailed`] (after
//!    one reset of a BFGS model to the identity).
//! 6. **Update** xₖ₊₁ = xₖ + αp and the multipliers in full, λₖ₊₁ = λ̂, zₖ₊₁ = ẑ, whatever α (as
//!    SNOPT does, Gill, Murray & Saunders, SIAM Review 47, 2005; Algorithm 18.3 damps them by α too,
//!    which after a short step leaves an exact Hessian without the curvature of the constraints for
//!    many iterations — seen with the ℓ1 merit line search on a linear objective with a nonlinear
//!    equality, 27 iterations instead of 7); BFGS with s = xₖ₊₁ − xₖ, y = ∇ₓL(xₖ₊₁, λₖ₊₁) − ∇ₓL(xₖ, λₖ₊₁), skipped after an
//!    elastic step.
//!
//! **Why a line search and not a trust region.** The QP with a positive definite P is a convex
//! problem Clarabel solves reliably and sparsely; a trust region would add a constraint ‖p‖∞ ≤ Δ
//! (more rows, and an infeasible QP whenever Δ is smaller than the distance to the linearized
//! feasible set, which needs the Byrd–Omojokun splitting, §18.5) for a robustness that the positive
//! definite P already provides to the line search. The filter because the ℓ1 merit function alone
//! rejects too many good steps on shooting problems (above); the ℓ1 merit function as its fallback
//! because it matches the elastic QP of step 4 (the same ℓ1 penalty).
//!
//! **Bounds hold at every iterate**: x₀ is projected onto [x_L, x_U], every QP step satisfies the
//! bounds (it is clipped onto them to remove Clarabel's tolerance), and every trial point
//! xₖ + αp, 0 < α ≤ 1, lies between two points of the box, so the problem is never evaluated
//! outside its bounds (the trial point is clipped once more against rounding).
//!
//! **Reuse**: an [`SqpSolver`] keeps its workspace (buffers, Jacobian pattern, Hessian model,
//! Clarabel solvers) between solves of problems with the same structure, as in a sweep over
//! directions; one iteration allocates only in the eigendecomposition of modified exact Hessian
//! blocks, the BFGS block temporaries, the first positive-definiteness test (QDLDL's symbolic
//! analysis, kept afterwards), the filter's entries, inside Clarabel, and in the dense condensed
//! matrices of the EQP step when it is on.

use std::ops::Range;
use std::time::Instant;

use super::eqp::{CondensedEqp, EqpData, EqpOutcome, Side};
use super::filter::{self, Filter};
use super::hessian::HessianModel;
use super::problem::{Nlp, NlpDims, StartingData};
use super::qp::{BoundKind, QpStatus, QpSubproblem, QpWork};
use super::settings::{Globalization, HessianMode, SqpSettings};
use super::solution::{KktResiduals, SqpCounts, SqpSolution};
use super::sparse::SparseMatrix;
use super::stage_layout::StageLayout;
use super::status::SqpStatus;
use crate::error::{Error, NumericalMethod, Result};

/// The relative slack of the EQP step's inactive linearizations (about Clarabel's tolerance).
const EQP_SLACK: f64 = 1e-8;

/// Which EQP step an iteration took.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum EqpKind {
    Newton,
    Curvature,
}

/// After a feasibility projection (step 1b) that did not end the solve, the next try waits this many
/// iterations.
const PROJECTION_SPACING: usize = 5;

/// Iterates or values beyond this magnitude count as diverged.
const DIVERGENCE: f64 = 1e20;
/// The scaling threshold s_max of the KKT residuals (IPOPT's default).
const S_MAX: f64 = 100.0;

/// The SQP solver. Build it once with its settings and call [`SqpSolver::solve`] for each problem;
/// the workspace is kept for the next problem of the same structure.
#[derive(Debug)]
pub struct SqpSolver {
    settings: SqpSettings,
    workspace: Option<Workspace>,
}

/// What identifies a problem's structure.
#[derive(Clone, Debug, PartialEq)]
struct Structure {
    dims: NlpDims,
    jacobian: Vec<(usize, usize)>,
    hessian: Option<Vec<(usize, usize)>>,
    blocks: Option<Vec<Range<usize>>>,
    stages: Option<StageLayout>,
    exact: bool,
    row_kinds: Vec<BoundKind>,
    var_kinds: Vec<BoundKind>,
}

#[derive(Debug)]
struct Workspace {
    structure: Structure,
    jac: SparseMatrix,
    jac_prev: SparseMatrix,
    jac_entries: Vec<f64>,
    hess_entries: Vec<f64>,
    model: HessianModel,
    qp: QpSubproblem,
    eqp: Option<CondensedEqp>,
    active_rows: Vec<(usize, Side)>,
    active_bounds: Vec<(usize, Side)>,
    elastic: Option<QpSubproblem>,
    x: Vec<f64>,
    trial: Vec<f64>,
    g: Vec<f64>,
    g_prev: Vec<f64>,
    c: Vec<f64>,
    c_trial: Vec<f64>,
    lambda: Vec<f64>,
    z: Vec<f64>,
    xl: Vec<f64>,
    xu: Vec<f64>,
    cl: Vec<f64>,
    cu: Vec<f64>,
    row_lo: Vec<f64>,
    row_up: Vec<f64>,
    var_lo: Vec<f64>,
    var_up: Vec<f64>,
    p: Vec<f64>,
    lambda_qp: Vec<f64>,
    z_qp: Vec<f64>,
    jp: Vec<f64>,
    work_m: Vec<f64>,
    work_n: Vec<f64>,
    s: Vec<f64>,
    y: Vec<f64>,
}

/// The step of one iteration and how it was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Regular,
    Elastic,
}

impl SqpSolver {
    /// A solver with these settings.
    pub fn new(settings: SqpSettings) -> Self {
        Self { settings, workspace: None }
    }

    /// The settings.
    pub fn settings(&self) -> &SqpSettings {
        &self.settings
    }

    /// Solves `problem` from `x0` (projected onto the bounds), with zero initial multipliers.
    ///
    /// Returns the [`SqpSolution`] whatever the status — look at it, or call
    /// [`SqpSolution::optimal`]. An [`Error`] only for a problem that is not well formed: sizes that
    /// disagree with [`Nlp::dims`], non-finite `x0`, NaN bounds or a lower bound above an upper one,
    /// a Jacobian or Hessian entry outside the matrix, bad Hessian blocks, [`HessianMode::Exact`] for
    /// a problem without a Hessian, non-finite values at `x0` ([`Error::NotFinite`]).
    pub fn solve<P: Nlp + ?Sized>(&mut self, problem: &mut P, x0: &[f64]) -> Result<SqpSolution> {
        self.solve_warm(problem, x0, None)
    }

    /// [`SqpSolver::solve`] from initial multipliers (λ₀, z₀), e.g. those of a neighbouring problem's
    /// solution ([`SqpSolution::last_iterate`]).
    pub fn solve_warm<P: Nlp + ?Sized>(
        &mut self,
        problem: &mut P,
        x0: &[f64],
        multipliers: Option<(&[f64], &[f64])>,
    ) -> Result<SqpSolution> {
        let start = Instant::now();
        let StartingData { dims, xl, xu, cl, cu } = StartingData::read(problem, x0, multipliers)?;
        let hessian = problem.hessian_structure();
        let exact = match self.settings.hessian {
            HessianMode::Auto => hessian.is_some(),
            HessianMode::Exact if hessian.is_none() => {
                return Err(Error::OutOfRange {
                    what: "SQP Hessian mode".to_owned(),
                    requirement: "Auto or DampedBfgs for a problem without a Hessian structure".to_owned(),
                    value: 0.0,
                })
            }
            HessianMode::Exact => true,
            HessianMode::DampedBfgs => false,
        };
        let structure = Structure {
            dims,
            jacobian: problem.jacobian_structure(),
            hessian,
            blocks: problem.hessian_blocks(),
            stages: if exact && self.settings.eqp_step { problem.stage_layout() } else { None },
            exact,
            row_kinds: cl.iter().zip(&cu).map(|(&l, &u)| BoundKind::of(l, u)).collect(),
            var_kinds: xl.iter().zip(&xu).map(|(&l, &u)| BoundKind::of(l, u)).collect(),
        };
        let reuse = self.workspace.as_ref().is_some_and(|w| w.structure == structure);
        if !reuse {
            self.workspace = None;
            self.workspace = Some(Workspace::new(structure, &self.settings)?);
        }
        let Some(w) = self.workspace.as_mut() else {
            return Err(Error::Internal { what: "the SQP workspace was not set up".to_owned() });
        };
        w.model.reset();
        w.xl = xl;
        w.xu = xu;
        w.cl = cl;
        w.cu = cu;
        for (j, xj) in w.x.iter_mut().enumerate() {
            *xj = x0[j].clamp(w.xl[j], w.xu[j]);
        }
        match multipliers {
            Some((lambda0, z0)) => {
                w.lambda.copy_from_slice(lambda0);
                w.z.copy_from_slice(z0);
                // The warm start's active set is the first QP's prediction (the dual active-set
                // method only): on the 3R sweep of the README 21 more of 450 QPs answered without
                // Clarabel, 871 → 501 factorizations.
                w.qp.predict_from_multipliers(lambda0, z0);
            }
            None => {
                w.lambda.fill(0.0);
                w.z.fill(0.0);
            }
        }
        run(&self.settings, w, problem, start)
    }
}

impl Workspace {
    fn new(structure: Structure, settings: &SqpSettings) -> Result<Self> {
        let NlpDims { variables: n, constraints: m } = structure.dims;
        let jac = SparseMatrix::from_entries("Jacobian", m, n, &structure.jacobian)?;
        let equality: Vec<bool> = structure.row_kinds.iter().map(|k| *k == BoundKind::Equality).collect();
        let augment = settings.equality_augmentation.then_some((&jac, &equality[..]));
        let model = HessianModel::new(n, structure.hessian.as_deref(), structure.blocks.as_deref(), structure.exact, augment)?;
        let qp = QpSubproblem::new(model.matrix(), &jac, &structure.row_kinds, &structure.var_kinds, false, settings.qp)?;
        let eqp = match &structure.stages {
            Some(layout) => Some(CondensedEqp::new(layout, &jac, &equality)?),
            None => None,
        };
        let hess_len = structure.hessian.as_ref().map_or(0, Vec::len);
        Ok(Self {
            jac_prev: jac.clone(),
            jac_entries: vec![0.0; structure.jacobian.len()],
            hess_entries: vec![0.0; hess_len],
            eqp,
            active_rows: Vec::new(),
            active_bounds: Vec::new(),
            jac,
            model,
            qp,
            elastic: None,
            x: vec![0.0; n],
            trial: vec![0.0; n],
            g: vec![0.0; n],
            g_prev: vec![0.0; n],
            c: vec![0.0; m],
            c_trial: vec![0.0; m],
            lambda: vec![0.0; m],
            z: vec![0.0; n],
            xl: vec![0.0; n],
            xu: vec![0.0; n],
            cl: vec![0.0; m],
            cu: vec![0.0; m],
            row_lo: vec![0.0; m],
            row_up: vec![0.0; m],
            var_lo: vec![0.0; n],
            var_up: vec![0.0; n],
            p: vec![0.0; n],
            lambda_qp: vec![0.0; m],
            z_qp: vec![0.0; n],
            jp: vec![0.0; m],
            work_m: vec![0.0; m],
            work_n: vec![0.0; n],
            s: vec![0.0; n],
            y: vec![0.0; n],
            structure,
        })
    }
}

/// ‖viol(c)‖₁ = Σᵢ max(c_L,i − cᵢ, 0) + max(cᵢ − c_U,i, 0).
fn violation(c: &[f64], cl: &[f64], cu: &[f64]) -> f64 {
    c.iter().zip(cl.iter().zip(cu)).map(|(&ci, (&l, &u))| (l - ci).max(0.0) + (ci - u).max(0.0)).sum()
}

/// maxᵢ of the violation.
fn max_violation(c: &[f64], cl: &[f64], cu: &[f64]) -> f64 {
    c.iter().zip(cl.iter().zip(cu)).map(|(&ci, (&l, &u))| (l - ci).max(ci - u).max(0.0)).fold(0.0, f64::max)
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, b| a.max(b.abs()))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The complementarity of signed multipliers `mult` of values `v` with bounds `[lo, up]`.
fn complementarity(v: &[f64], mult: &[f64], lo: &[f64], up: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for ((&vi, &mi), (&l, &u)) in v.iter().zip(mult).zip(lo.iter().zip(up)) {
        if l == u {
            continue;
        }
        let plus = mi.max(0.0);
        let minus = (-mi).max(0.0);
        let upper = if u.is_finite() { plus * (u - vi).abs() } else { plus };
        let lower = if l.is_finite() { minus * (vi - l).abs() } else { minus };
        worst = worst.max(upper).max(lower);
    }
    worst
}

fn kkt(w: &mut Workspace) -> KktResiduals {
    let (n, m) = (w.x.len(), w.c.len());
    w.work_n.copy_from_slice(&w.g);
    w.jac.mul_transpose_add(&w.lambda, &mut w.work_n);
    for (r, zj) in w.work_n.iter_mut().zip(&w.z) {
        *r += zj;
    }
    let l1: f64 = w.lambda.iter().chain(&w.z).map(|v| v.abs()).sum();
    let s_d = if n + m > 0 { (l1 / (n + m) as f64).max(S_MAX) / S_MAX } else { 1.0 };
    KktResiduals {
        stationarity: inf_norm(&w.work_n) / s_d,
        feasibility: max_violation(&w.c, &w.cl, &w.cu),
        complementarity: complementarity(&w.c, &w.lambda, &w.cl, &w.cu).max(complementarity(&w.x, &w.z, &w.xl, &w.xu)) / s_d,
    }
}

/// The convergence test: every KKT residual within its tolerance.
fn meets_tolerances(settings: &SqpSettings, r: &KktResiduals) -> bool {
    r.stationarity <= settings.tol_stationarity
        && r.feasibility <= settings.tol_feasibility
        && r.complementarity <= settings.tol_complementarity
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// The SQP iteration (see the module documentation).
fn run<P: Nlp + ?Sized>(settings: &SqpSettings, w: &mut Workspace, problem: &mut P, start: Instant) -> Result<SqpSolution> {
    let mut counts = SqpCounts::default();
    let qp_before = w.qp.work();
    let elastic_before = w.elastic.as_ref().map_or(QpWork::default(), QpSubproblem::work);
    let line_search = settings.globalization != Globalization::FullStep;

    // Values at x₀.
    let mut f = problem.objective(&w.x);
    problem.constraints(&w.x, &mut w.c);
    counts.function_evaluations += 1;
    if !f.is_finite() {
        return Err(Error::NotFinite { what: "objective at the initial point".to_owned(), value: f });
    }
    if let Some(&value) = w.c.iter().find(|v| !v.is_finite()) {
        return Err(Error::NotFinite { what: "constraints at the initial point".to_owned(), value });
    }
    evaluate_derivatives(w, problem, &mut counts);
    if let Some(&value) = w.g.iter().chain(&w.jac_entries).find(|v| !v.is_finite()) {
        return Err(Error::NotFinite { what: "derivatives at the initial point".to_owned(), value });
    }

    let mut penalty = settings.initial_penalty;
    let mut filter = Filter::default();
    filter.reset(violation(&w.c, &w.cl, &w.cu));
    let mut iterations = 0;
    let mut residuals;
    let mut reset_done = false;
    let mut projection_allowed_from = 0;
    let trace = settings.verbose;
    if trace {
        eprintln!("{:>4} {:>14} {:>9} {:>9} {:>9} {:>9} {:>9} mode", "iter", "objective", "feas", "stat", "compl", "penalty", "alpha");
    }
    let status = loop {
        residuals = kkt(w);
        if meets_tolerances(settings, &residuals) {
            break SqpStatus::Converged;
        }
        if iterations >= settings.max_iterations {
            break SqpStatus::IterationLimit;
        }
        if start.elapsed().as_secs_f64() > settings.time_limit {
            break SqpStatus::TimeLimit;
        }

        // 1b. Feasibility projection of an iterate that only misses the feasibility tolerance: the
        // solve ends at the projected point if it meets every tolerance, else goes on from xₖ.
        if settings.feasibility_projection
            && iterations > 0
            && projection_allowed_from <= iterations
            && residuals.stationarity <= settings.tol_stationarity
            && residuals.complementarity <= settings.tol_complementarity
        {
            projection_allowed_from = iterations + PROJECTION_SPACING;
            if let Some(ft) = feasibility_projection(settings, w, problem, &mut counts)? {
                std::mem::swap(&mut w.x, &mut w.trial);
                std::mem::swap(&mut w.c, &mut w.c_trial);
                w.g_prev.copy_from_slice(&w.g);
                w.jac_prev.values_mut().copy_from_slice(w.jac.values());
                evaluate_derivatives(w, problem, &mut counts);
                let projected = kkt(w);
                if all_finite(&w.g) && all_finite(w.jac.values()) && meets_tolerances(settings, &projected) {
                    f = ft;
                    iterations += 1;
                    counts.feasibility_projections += 1;
                    residuals = projected;
                    if trace {
                        eprintln!(
                            "{:>4} {:>14.7e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} projection",
                            iterations, f, residuals.feasibility, residuals.stationarity, residuals.complementarity, penalty, 1.0
                        );
                    }
                    break SqpStatus::Converged;
                }
                // Not a solution: back to xₖ (its values were kept in the trial and previous buffers).
                std::mem::swap(&mut w.x, &mut w.trial);
                std::mem::swap(&mut w.c, &mut w.c_trial);
                w.g.copy_from_slice(&w.g_prev);
                w.jac.values_mut().copy_from_slice(w.jac_prev.values());
            }
        }

        // 2. The quadratic model.
        let rho = if w.model.is_exact() {
            problem.hessian_values(&w.x, &w.lambda, &mut w.hess_entries);
            w.model.set_exact(&w.hess_entries, &w.jac, settings.min_curvature)
        } else {
            w.model.write(0.0, None);
            0.0
        };

        // 3. The regular QP, with regularization retries.
        write_step_bounds(w);
        let mut shift = 0.0;
        let mut outcome = None;
        loop {
            let status = w.qp.solve(w.model.matrix(), &w.g, &w.jac, &w.row_lo, &w.row_up, &w.var_lo, &w.var_up, 0.0)?;
            if status.is_usable() {
                outcome = Some(Mode::Regular);
                break;
            }
            if !matches!(status, QpStatus::DualInfeasible | QpStatus::AlmostDualInfeasible) {
                // Infeasible, or a failure (insufficient progress, numerical error, iteration
                // limit), which is how Clarabel ends on nearly inconsistent linearizations: the
                // elastic form is always feasible.
                break;
            }
            if shift >= 10.0 {
                return finish(
                    settings,
                    w,
                    SqpStatus::QpFailed(status),
                    iterations,
                    f,
                    residuals,
                    penalty,
                    counts,
                    start,
                    qp_before,
                    elastic_before,
                );
            }
            shift = if shift == 0.0 { 1e-4 } else { shift * 10.0 };
            w.model.write(shift, Some(&w.jac));
        }
        let theta = violation(&w.c, &w.cl, &w.cu);
        let mut eqp_kind = None;
        let mode = match outcome {
            Some(mode) => {
                w.p.copy_from_slice(w.qp.step());
                w.lambda_qp.copy_from_slice(w.qp.row_multipliers());
                w.z_qp.copy_from_slice(w.qp.bound_multipliers());
                eqp_kind = eqp_step(w);
                match eqp_kind {
                    Some(EqpKind::Newton) => counts.eqp_steps += 1,
                    Some(EqpKind::Curvature) => counts.curvature_steps += 1,
                    None => {}
                }
                mode
            }
            None => {
                // 4. Elastic mode.
                counts.elastic_iterations += 1;
                w.model.without_augmentation(settings.min_curvature);
                match elastic_step(settings, w, theta, &mut penalty)? {
                    Ok(()) => Mode::Elastic,
                    Err(status) => {
                        return finish(settings, w, status, iterations, f, residuals, penalty, counts, start, qp_before, elastic_before);
                    }
                }
            }
        };
        for j in 0..w.p.len() {
            w.p[j] = w.p[j].clamp(w.var_lo[j], w.var_up[j]);
        }

        // 5. Merit function and line search.
        w.jp.fill(0.0);
        w.jac.mul_add(&w.p, &mut w.jp);
        for i in 0..w.c.len() {
            w.work_m[i] = w.c[i] + w.jp[i];
        }
        let theta_lin = violation(&w.work_m, &w.cl, &w.cu);
        let php = w.model.quadratic_form(&w.p, &mut w.work_n).max(0.0);
        let gp = dot(&w.g, &w.p);
        if mode == Mode::Regular {
            // μ ≥ (1 + ρ)‖λ'‖∞ (Han 1977, Powell 1978) with the multipliers λ' of the QP as solved:
            // with its P ≻ 0 it makes p a descent direction, D ≤ −pᵀPp − (μ − ‖λ'‖∞)‖viol‖₁
            // (Nocedal & Wright, Theorem 18.2).
            let trial = (1.0 + settings.penalty_margin) * inf_norm(&w.lambda_qp);
            if trial > penalty {
                penalty = trial.min(settings.max_penalty);
            }
            // The multipliers of the exact Hessian's QP, λ̂ = λ' + ρ (J p)_E (see the Hessian model).
            if rho > 0.0 && eqp_kind != Some(EqpKind::Newton) {
                for (i, kind) in w.structure.row_kinds.iter().enumerate() {
                    if *kind == BoundKind::Equality {
                        w.lambda_qp[i] += rho * w.jp[i];
                    }
                }
            }
        }
        let eqp_taken = eqp_kind == Some(EqpKind::Newton);
        let mut derivative = gp + penalty * (theta_lin - theta);
        if derivative >= 0.0 {
            // An inexact QP solution; ask for a decrease of the model's curvature term at least.
            derivative = -0.5 * php;
        }
        let phi0 = f + penalty * theta;
        // Armijo's tests are relaxed by the rounding error of the function they test (IPOPT's
        // relaxation, Wächter & Biegler 2006, §3.9: 10 ε_mach |φ|), else steps whose predicted
        // decrease is below the rounding, as near a solution, are rejected at random.
        let noise = |v: f64| 10.0 * f64::EPSILON * v.abs();
        // The filter's switching condition (Wächter & Biegler 2005, (19)–(20) with IPOPT's
        // s_f = 2.3, s_θ = 1.1, δ = 1): f-type when nearly feasible and p is a strong enough
        // descent direction for f.
        let f_type = |alpha: f64| theta <= filter.theta_min() && gp < 0.0 && alpha * (-gp).powf(2.3) > theta.powf(1.1);
        let merit_test =
            |alpha: f64, ft: f64, theta_t: f64| ft + penalty * theta_t <= phi0 + settings.armijo * alpha * derivative + noise(phi0);
        let filter_test = |alpha: f64, ft: f64, theta_t: f64| {
            filter.acceptable(theta_t, ft)
                && if f_type(alpha) {
                    ft <= f + settings.armijo * alpha * gp + noise(f)
                } else {
                    theta_t <= (1.0 - filter::GAMMA_THETA) * theta || ft <= f - filter::GAMMA_F * theta + noise(f)
                }
        };
        let mut use_filter = settings.globalization == Globalization::Filter;
        let mut alpha = 1.0;
        let mut corrected = false;
        let mut fell_back = false;
        let accepted = loop {
            for j in 0..w.x.len() {
                w.trial[j] = (w.x[j] + alpha * w.p[j]).clamp(w.xl[j], w.xu[j]);
            }
            let ft = problem.objective(&w.trial);
            problem.constraints(&w.trial, &mut w.c_trial);
            counts.function_evaluations += 1;
            let finite = ft.is_finite() && all_finite(&w.c_trial) && inf_norm(&w.trial) < DIVERGENCE;
            if !line_search {
                if !finite {
                    return finish(
                        settings,
                        w,
                        SqpStatus::Diverged,
                        iterations,
                        f,
                        residuals,
                        penalty,
                        counts,
                        start,
                        qp_before,
                        elastic_before,
                    );
                }
                break Some(ft);
            }
            let theta_t = violation(&w.c_trial, &w.cl, &w.cu);
            let test = |a: f64, ft: f64, th: f64| if use_filter { filter_test(a, ft, th) } else { merit_test(a, ft, th) };
            if finite && test(alpha, ft, theta_t) {
                break Some(ft);
            }
            if alpha == 1.0
                && settings.second_order_correction
                && mode == Mode::Regular
                && finite
                && !w.c.is_empty()
                && theta_t >= 0.1 * theta
            {
                if let Some((fs, theta_s)) = second_order_correction(w, problem, &mut counts, eqp_taken)? {
                    if test(1.0, fs, theta_s) {
                        w.trial.copy_from_slice(&w.work_n);
                        w.c_trial.copy_from_slice(&w.work_m);
                        corrected = true;
                        break Some(fs);
                    }
                }
            }
            alpha *= settings.backtrack;
            if alpha < settings.min_step {
                if use_filter {
                    // No step acceptable to the filter: the ℓ1 merit function along the same p
                    // takes the place of a feasibility restoration phase for this iteration.
                    use_filter = false;
                    fell_back = true;
                    alpha = 1.0;
                    continue;
                }
                break None;
            }
        };
        let Some(ft) = accepted else {
            if !w.model.is_exact() && !reset_done {
                w.model.reset();
                counts.hessian_resets += 1;
                reset_done = true;
                continue;
            }
            return finish(
                settings,
                w,
                SqpStatus::LineSearchFailed,
                iterations,
                f,
                residuals,
                penalty,
                counts,
                start,
                qp_before,
                elastic_before,
            );
        };
        reset_done = false;
        if corrected {
            counts.second_order_corrections += 1;
        }
        if settings.globalization == Globalization::Filter && (fell_back || !f_type(if corrected { 1.0 } else { alpha })) {
            filter.add(theta, f);
        }

        // 6. Update.
        for j in 0..w.x.len() {
            w.s[j] = w.trial[j] - w.x[j];
        }
        std::mem::swap(&mut w.x, &mut w.trial);
        std::mem::swap(&mut w.c, &mut w.c_trial);
        f = ft;
        let step = if corrected { 1.0 } else { alpha };
        w.lambda.copy_from_slice(&w.lambda_qp);
        w.z.copy_from_slice(&w.z_qp);
        w.g_prev.copy_from_slice(&w.g);
        w.jac_prev.values_mut().copy_from_slice(w.jac.values());
        evaluate_derivatives(w, problem, &mut counts);
        iterations += 1;
        if !all_finite(&w.g) || !all_finite(w.jac.values()) {
            residuals = KktResiduals { stationarity: f64::INFINITY, ..kkt(w) };
            return finish(settings, w, SqpStatus::Diverged, iterations, f, residuals, penalty, counts, start, qp_before, elastic_before);
        }
        if !w.model.is_exact() && mode == Mode::Regular {
            // y = ∇f(xₖ₊₁) − ∇f(xₖ) + (Jₖ₊₁ − Jₖ)ᵀλₖ₊₁ — not after an elastic step, whose
            // multipliers are bounded by the penalty rather than estimates of the Lagrangian's
            // (after one, the initial scaling (6.20) made a block's eigenvalues span 10¹²).
            for j in 0..w.y.len() {
                w.y[j] = w.g[j] - w.g_prev[j];
            }
            w.jac.mul_transpose_add(&w.lambda, &mut w.y);
            w.work_m.iter_mut().zip(&w.lambda).for_each(|(a, &l)| *a = -l);
            w.jac_prev.mul_transpose_add(&w.work_m, &mut w.y);
            w.model.bfgs_update(&w.s, &w.y);
        }
        if trace {
            let tag = match (mode, eqp_kind, corrected) {
                (Mode::Regular, None, false) => "qp",
                (Mode::Regular, None, true) => "qp+soc",
                (Mode::Regular, Some(EqpKind::Newton), false) => "eqp",
                (Mode::Regular, Some(EqpKind::Newton), true) => "eqp+soc",
                (Mode::Regular, Some(EqpKind::Curvature), false) => "curvature",
                (Mode::Regular, Some(EqpKind::Curvature), true) => "curvature+soc",
                (Mode::Elastic, _, _) => "elastic",
            };
            eprintln!(
                "{:>4} {:>14.7e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {tag}",
                iterations, f, residuals.feasibility, residuals.stationarity, residuals.complementarity, penalty, step
            );
        }
    };
    finish(settings, w, status, iterations, f, residuals, penalty, counts, start, qp_before, elastic_before)
}

/// Replaces the QP's step (and multipliers) in the workspace by the EQP's on the QP's active set
/// (see [`super::eqp`]) where the settings ask for it and the EQP step passes its tests.
fn eqp_step(w: &mut Workspace) -> Option<EqpKind> {
    let eqp = w.eqp.as_ref()?;
    // Active: a multiplier above 10⁻⁶ of the largest, or the QP's step ending on the bound (weakly
    // active constraints block directions too).
    let largest = w.lambda_qp.iter().chain(&w.z_qp).fold(0.0f64, |a, v| a.max(v.abs()));
    let threshold = 1e-6 * largest;
    w.jp.fill(0.0);
    w.jac.mul_add(&w.p, &mut w.jp);
    w.active_rows.clear();
    for (i, kind) in w.structure.row_kinds.iter().enumerate() {
        if let Some(side) = active_side(*kind, w.lambda_qp[i], w.c[i] + w.jp[i], w.cl[i], w.cu[i], threshold) {
            w.active_rows.push((i, side));
        }
    }
    w.active_bounds.clear();
    for (j, kind) in w.structure.var_kinds.iter().enumerate() {
        if let Some(side) = active_side(*kind, w.z_qp[j], w.x[j] + w.p[j], w.xl[j], w.xu[j], threshold) {
            w.active_bounds.push((j, side));
        }
    }
    match eqp.solve(&eqp_data(w, &w.c), &w.active_rows, &w.active_bounds) {
        Ok(EqpOutcome::Newton(solution)) => {
            w.p.copy_from_slice(&solution.step);
            w.lambda_qp.copy_from_slice(&solution.row_multipliers);
            w.z_qp.copy_from_slice(&solution.bound_multipliers);
            Some(EqpKind::Newton)
        }
        Ok(EqpOutcome::Curvature(step)) => {
            w.p.copy_from_slice(&step);
            Some(EqpKind::Curvature)
        }
        Err(_) => None,
    }
}

/// The side on which a row or bound of kind `kind`, with multiplier `multiplier` and value
/// `value` after the QP's step, is in the EQP's active set, if it is: equalities always;
/// inequalities with a multiplier above `threshold` or a value on the bound.
fn active_side(kind: BoundKind, multiplier: f64, value: f64, lower: f64, upper: f64, threshold: f64) -> Option<Side> {
    let on = |bound: f64| bound.is_finite() && (value - bound).abs() <= 1e-8 * (1.0 + bound.abs());
    match kind {
        BoundKind::Equality => Some(Side::Equality),
        _ if (multiplier > threshold || on(upper)) && upper.is_finite() => Some(Side::Upper),
        _ if (multiplier < -threshold || on(lower)) && lower.is_finite() => Some(Side::Lower),
        _ => None,
    }
}

/// The EQP's data at the workspace's iterate, with constraint values `c`.
fn eqp_data<'a>(w: &'a Workspace, c: &'a [f64]) -> EqpData<'a> {
    let (hessian, blocks) = w.model.raw_blocks();
    EqpData { hessian, blocks, g: &w.g, jac: &w.jac, c, cl: &w.cl, cu: &w.cu, x: &w.x, xl: &w.xl, xu: &w.xu, qp_step: &w.p, tol: EQP_SLACK }
}

fn evaluate_derivatives<P: Nlp + ?Sized>(w: &mut Workspace, problem: &mut P, counts: &mut SqpCounts) {
    problem.gradient(&w.x, &mut w.g);
    problem.jacobian_values(&w.x, &mut w.jac_entries);
    // Lengths match by construction.
    let _ = w.jac.set_values(&w.jac_entries);
    counts.derivative_evaluations += 1;
}

/// Step 4: the elastic QP with the steering rule. `Ok(Ok(()))` leaves the step and multipliers in
/// the workspace; `Ok(Err(status))` ends the solve.
fn elastic_step(settings: &SqpSettings, w: &mut Workspace, theta: f64, penalty: &mut f64) -> Result<std::result::Result<(), SqpStatus>> {
    if w.elastic.is_none() {
        w.elastic = Some(QpSubproblem::new(w.model.matrix(), &w.jac, &w.structure.row_kinds, &w.structure.var_kinds, true, settings.qp)?);
    }
    let Some(qp) = w.elastic.as_mut() else {
        return Err(Error::Internal { what: "the elastic QP was not set up".to_owned() });
    };
    let mut solve = |mu: f64, w_model: &HessianModel| -> Result<std::result::Result<f64, QpStatus>> {
        let status = qp.solve(w_model.matrix(), &w.g, &w.jac, &w.row_lo, &w.row_up, &w.var_lo, &w.var_up, mu)?;
        if !status.is_usable() {
            return Ok(Err(status));
        }
        // The linearized violation Σ t.
        Ok(Ok(qp.violations().iter().map(|t| t.max(0.0)).sum()))
    };
    let mut mu = penalty.max(1.0).min(settings.max_penalty);
    let lin = match solve(mu, &w.model)? {
        Ok(v) => v,
        Err(status) => return Ok(Err(SqpStatus::QpFailed(status))),
    };
    if lin > settings.tol_feasibility && mu < settings.max_penalty {
        // What the largest penalty achieves.
        let lin_max = match solve(settings.max_penalty, &w.model)? {
            Ok(v) => v,
            Err(status) => return Ok(Err(SqpStatus::QpFailed(status))),
        };
        let reduction_max = theta - lin_max;
        if reduction_max <= settings.tol_feasibility && theta > settings.tol_feasibility {
            return Ok(Err(SqpStatus::LocallyInfeasible));
        }
        // Raise μ until the step achieves a tenth of that reduction.
        let mut lin = lin;
        loop {
            if theta - lin >= 0.1 * reduction_max {
                break;
            }
            mu *= 10.0;
            if mu >= settings.max_penalty {
                mu = settings.max_penalty;
            }
            lin = match solve(mu, &w.model)? {
                Ok(v) => v,
                Err(status) => return Ok(Err(SqpStatus::QpFailed(status))),
            };
            if mu >= settings.max_penalty {
                break;
            }
        }
    } else if lin > settings.tol_feasibility && theta - lin <= settings.tol_feasibility && theta > settings.tol_feasibility {
        return Ok(Err(SqpStatus::LocallyInfeasible));
    }
    *penalty = penalty.max(mu);
    w.p.copy_from_slice(qp.step());
    w.lambda_qp.copy_from_slice(qp.row_multipliers());
    w.z_qp.copy_from_slice(qp.bound_multipliers());
    Ok(Ok(()))
}

/// The second-order correction of a rejected full step (see the module documentation): the
/// corrected point in `w.work_n`, its constraints in `w.work_m`, and its (objective, violation), or
/// `None` if the correction QP fails or the values there are not finite.
fn second_order_correction<P: Nlp + ?Sized>(
    w: &mut Workspace,
    problem: &mut P,
    counts: &mut SqpCounts,
    eqp: bool,
) -> Result<Option<(f64, f64)>> {
    if eqp {
        // The EQP again on the same active set, with c(x + p) − Jp in place of c(x).
        let Some(solver) = w.eqp.as_ref() else { return Ok(None) };
        for i in 0..w.c.len() {
            w.work_m[i] = w.c_trial[i] - w.jp[i];
        }
        let Ok(EqpOutcome::Newton(solution)) = solver.solve(&eqp_data(w, &w.work_m), &w.active_rows, &w.active_bounds) else {
            return Ok(None);
        };
        for (j, &dj) in solution.step.iter().enumerate() {
            w.work_n[j] = (w.x[j] + dj).clamp(w.xl[j], w.xu[j]);
        }
        let fs = problem.objective(&w.work_n);
        problem.constraints(&w.work_n, &mut w.work_m);
        counts.function_evaluations += 1;
        return Ok((fs.is_finite() && all_finite(&w.work_m)).then(|| (fs, violation(&w.work_m, &w.cl, &w.cu))));
    }
    // cl ≤ c(x + p) + J(d − p) ≤ cu.
    for i in 0..w.c.len() {
        let shifted = w.c_trial[i] - w.jp[i];
        w.work_m[i] = w.cl[i] - shifted;
        w.row_up[i] = w.cu[i] - shifted;
    }
    let status = w.qp.solve(w.model.matrix(), &w.g, &w.jac, &w.work_m, &w.row_up, &w.var_lo, &w.var_up, 0.0)?;
    // Restore the QP bounds of this iteration.
    for i in 0..w.c.len() {
        w.row_up[i] = w.cu[i] - w.c[i];
    }
    if !status.is_usable() {
        return Ok(None);
    }
    for (j, &dj) in w.qp.step().iter().enumerate() {
        w.work_n[j] = (w.x[j] + dj.clamp(w.var_lo[j], w.var_up[j])).clamp(w.xl[j], w.xu[j]);
    }
    let fs = problem.objective(&w.work_n);
    problem.constraints(&w.work_n, &mut w.work_m);
    counts.function_evaluations += 1;
    if fs.is_finite() && all_finite(&w.work_m) {
        Ok(Some((fs, violation(&w.work_m, &w.cl, &w.cu))))
    } else {
        Ok(None)
    }
}

/// The bounds of a step p from xₖ in the QP subproblem: c_L − c ≤ Jp ≤ c_U − c (rows) and
/// x_L − x ≤ p ≤ x_U − x (variables).
fn write_step_bounds(w: &mut Workspace) {
    for i in 0..w.c.len() {
        w.row_lo[i] = w.cl[i] - w.c[i];
        w.row_up[i] = w.cu[i] - w.c[i];
    }
    for j in 0..w.x.len() {
        w.var_lo[j] = w.xl[j] - w.x[j];
        w.var_up[j] = w.xu[j] - w.x[j];
    }
}

/// Step 1b: the projection q of xₖ onto its linearized constraints in the last model's metric,
/// min ½qᵀBq s.t. c_L ≤ c + Jq ≤ c_U, x_L ≤ xₖ + q ≤ x_U (the QP subproblem without its gradient).
/// `Some(f(xₖ + q))`, with xₖ + q in `trial` and its constraints in `c_trial`, if xₖ + q meets the
/// feasibility tolerance (the caller then tests the others); else `None`.
fn feasibility_projection<P: Nlp + ?Sized>(
    settings: &SqpSettings,
    w: &mut Workspace,
    problem: &mut P,
    counts: &mut SqpCounts,
) -> Result<Option<f64>> {
    write_step_bounds(w);
    w.work_n.fill(0.0);
    let status = w.qp.solve(w.model.matrix(), &w.work_n, &w.jac, &w.row_lo, &w.row_up, &w.var_lo, &w.var_up, 0.0)?;
    if !status.is_usable() {
        return Ok(None);
    }
    for (j, &qj) in w.qp.step().iter().enumerate() {
        w.trial[j] = (w.x[j] + qj.clamp(w.var_lo[j], w.var_up[j])).clamp(w.xl[j], w.xu[j]);
    }
    let ft = problem.objective(&w.trial);
    problem.constraints(&w.trial, &mut w.c_trial);
    counts.function_evaluations += 1;
    let feasible = ft.is_finite() && all_finite(&w.c_trial) && max_violation(&w.c_trial, &w.cl, &w.cu) <= settings.tol_feasibility;
    Ok(feasible.then_some(ft))
}

#[allow(clippy::too_many_arguments)]
fn finish(
    settings: &SqpSettings,
    w: &Workspace,
    status: SqpStatus,
    iterations: usize,
    objective: f64,
    residuals: KktResiduals,
    penalty: f64,
    mut counts: SqpCounts,
    start: Instant,
    qp_before: QpWork,
    elastic_before: QpWork,
) -> Result<SqpSolution> {
    let elastic = w.elastic.as_ref().map_or(QpWork::default(), QpSubproblem::work);
    let work = (w.qp.work() - qp_before) + (elastic - elastic_before);
    counts.qp_solves = work.solves;
    counts.qp_iterations = work.factorizations;
    counts.qp_active_set_solves = work.active_set_solves;
    if settings.verbose {
        eprintln!("SQP: {status} after {iterations} iterations, objective {objective:.9e}");
    }
    Ok(SqpSolution {
        status,
        iterations,
        objective,
        residuals,
        penalty,
        seconds: start.elapsed().as_secs_f64(),
        counts,
        method: NumericalMethod::Sqp,
        x: w.x.clone(),
        lambda: w.lambda.clone(),
        z: w.z.clone(),
    })
}
