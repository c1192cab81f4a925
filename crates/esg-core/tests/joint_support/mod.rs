//! Independent reference computations for the joint tests (paper 001): the minimum time of the 1-DOF
//! joint by bisection on the final time over a linear program, solved by Clarabel.
//!
//! The linear program: N steps of length h = T/N, the exact zero-order-hold discretization
//! x_{k+1} = A_d x_k + b_d u_k (e^{Ah}, the same closed form as the library's flow but only through
//! `ExactFlow::zero_order_hold`), |u_k| ≤ u_max, |φ_k| ≤ φmax at the grid points, and the terminal error
//! s ≥ |x_N − x_target| (both components) minimized. The state is feasible in time T when s* ≈ 0. Both
//! problems are monotone in T (one can wait at the origin), so bisection on T finds the minimum time to
//! within the grid's resolution.
#![allow(dead_code)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT};
use esg_core::joint::ExactFlow;
use esg_core::ViscoElasticJoint;

/// The problem: from `from` to `to` (unit coordinates: ω = 1, u_max = 1, φmax = e).
pub struct MinTimeLp {
    pub d: f64,
    pub e: f64,
    pub from: [f64; 2],
    pub to: [f64; 2],
    pub steps: usize,
}

impl MinTimeLp {
    pub fn braking(joint: &ViscoElasticJoint, x0: [f64; 2], steps: usize) -> Self {
        Self { d: joint.damping_ratio(), e: joint.sqrt_esl(), from: joint.to_unit(x0), to: [0.0, 0.0], steps }
    }
    pub fn reaching(joint: &ViscoElasticJoint, xd: [f64; 2], steps: usize) -> Self {
        Self { d: joint.damping_ratio(), e: joint.sqrt_esl(), from: [0.0, 0.0], to: joint.to_unit(xd), steps }
    }

    /// The smallest terminal error max |x_N − to| over admissible inputs in unit time `t` (`None` if
    /// Clarabel fails).
    pub fn terminal_error(&self, t: f64) -> Option<f64> {
        self.solve(t).map(|s| s.0)
    }

    /// The smallest terminal error and the inputs u_0..u_{N-1} achieving it.
    pub fn solve(&self, t: f64) -> Option<(f64, Vec<f64>)> {
        let n = self.steps;
        let h = t / n as f64;
        let (ad, bd) = ExactFlow::new(1.0, self.d).ok()?.zero_order_hold(h);
        // x_k = F_k from + G_k u: propagate the affine maps row by row.
        let nv = n + 1; // u_0..u_{n-1}, s
        let mut rows: Vec<usize> = Vec::new();
        let mut cols: Vec<usize> = Vec::new();
        let mut vals: Vec<f64> = Vec::new();
        let mut b: Vec<f64> = Vec::new();
        let mut push_row = |coef: &[f64], extra: Option<(usize, f64)>, rhs: f64, rows: &mut Vec<usize>, b: &mut Vec<f64>| {
            let r = b.len();
            for (j, &c) in coef.iter().enumerate() {
                if c != 0.0 {
                    rows.push(r);
                    cols.push(j);
                    vals.push(c);
                }
            }
            if let Some((j, c)) = extra {
                rows.push(r);
                cols.push(j);
                vals.push(c);
            }
            b.push(rhs);
        };
        // |u_k| <= 1
        for k in 0..n {
            let mut c = vec![0.0; n];
            c[k] = 1.0;
            push_row(&c, None, 1.0, &mut rows, &mut b);
            c[k] = -1.0;
            push_row(&c, None, 1.0, &mut rows, &mut b);
        }
        let mut x0 = self.from;
        let mut g = [vec![0.0; n], vec![0.0; n]];
        for k in 0..n {
            // x_{k+1} = ad x_k + bd u_k
            let nx = [ad[0][0] * x0[0] + ad[0][1] * x0[1], ad[1][0] * x0[0] + ad[1][1] * x0[1]];
            let mut ng = [vec![0.0; n], vec![0.0; n]];
            for j in 0..k {
                ng[0][j] = ad[0][0] * g[0][j] + ad[0][1] * g[1][j];
                ng[1][j] = ad[1][0] * g[0][j] + ad[1][1] * g[1][j];
            }
            ng[0][k] = bd[0];
            ng[1][k] = bd[1];
            x0 = nx;
            g = ng;
            // |phi_{k+1}| <= e
            let neg: Vec<f64> = g[1].iter().map(|v| -v).collect();
            push_row(&g[1], None, self.e - x0[1], &mut rows, &mut b);
            push_row(&neg, None, self.e + x0[1], &mut rows, &mut b);
        }
        // |x_N - to| <= s (component-wise)
        for i in 0..2 {
            let neg: Vec<f64> = g[i].iter().map(|v| -v).collect();
            push_row(&g[i], Some((n, -1.0)), self.to[i] - x0[i], &mut rows, &mut b);
            push_row(&neg, Some((n, -1.0)), x0[i] - self.to[i], &mut rows, &mut b);
        }
        let m = b.len();
        let a = CscMatrix::new_from_triplets(m, nv, rows, cols, vals);
        let p = CscMatrix::new(nv, nv, vec![0; nv + 1], vec![], vec![]);
        let mut q = vec![0.0; nv];
        q[n] = 1.0;
        let cones = [SupportedConeT::NonnegativeConeT(m)];
        let settings =
            DefaultSettingsBuilder::default().verbose(false).tol_gap_abs(1e-10).tol_gap_rel(1e-10).tol_feas(1e-10).build().ok()?;
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).ok()?;
        solver.solve();
        use clarabel::solver::SolverStatus as S;
        match solver.solution.status {
            S::Solved | S::AlmostSolved => Some((solver.solution.x[n].max(0.0), solver.solution.x[..n].to_vec())),
            // No admissible input at all (e.g. |φ| > φmax after the first step): no terminal error is reached.
            S::PrimalInfeasible => Some((f64::INFINITY, vec![])),
            status => {
                eprintln!("Clarabel: {status:?} at t = {t}");
                None
            }
        }
    }

    /// Feasible in unit time t: terminal error below `tol`.
    pub fn feasible(&self, t: f64, tol: f64) -> bool {
        self.terminal_error(t).is_some_and(|s| s <= tol)
    }

    /// The minimum unit time by bisection on [lo, hi] to `resolution` (hi must be feasible).
    pub fn min_time(&self, mut lo: f64, mut hi: f64, resolution: f64, tol: f64) -> f64 {
        while hi - lo > resolution {
            let mid = 0.5 * (lo + hi);
            if self.feasible(mid, tol) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }
}

/// Classic fourth-order Runge–Kutta for ẋ = A x + b u with a constant input (an integration independent
/// of the library's closed-form flow), `steps` steps over `t` (physical units: ω, D).
pub fn rk4(omega: f64, d: f64, x: [f64; 2], u: f64, t: f64, steps: usize) -> [f64; 2] {
    let f = |x: [f64; 2]| [2.0 * d * omega * (u - x[0]) + omega * omega * x[1], u - x[0]];
    let h = t / steps as f64;
    let mut x = x;
    for _ in 0..steps {
        let k1 = f(x);
        let k2 = f([x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1]]);
        let k3 = f([x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1]]);
        let k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]]);
        x = [x[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]), x[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])];
    }
    x
}

/// Like [`rk4`], calling `visit` with every intermediate state.
pub fn rk4_visit(omega: f64, d: f64, x: [f64; 2], u: f64, t: f64, steps: usize, mut visit: impl FnMut([f64; 2])) -> [f64; 2] {
    let h = t / steps as f64;
    let mut x = x;
    for _ in 0..steps {
        x = rk4(omega, d, x, u, h, 1);
        visit(x);
    }
    x
}

/// The largest of `f` over a unimodal neighbourhood: golden-section refinement of a sampled maximum.
pub fn refine_max(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if f(c) > f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    f(0.5 * (a + b))
}
