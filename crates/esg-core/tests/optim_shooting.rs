//! Multiple-shooting-shaped problems, the structure `esg verify` will hand the SQP method: variables
//! ordered node by node (x₀, u₀, x₁, u₁, …, x_N), continuity constraints x_{k+1} − F(x_k, u_k) = 0
//! (a block-banded Jacobian), an initial condition, bounds on the controls, and a Hessian that is
//! block-diagonal with one block per node ([`Nlp::hessian_blocks`]).
//!
//! 1. Linear–quadratic (double integrator, N = 50): min Σ ½(x_kᵀQx_k + r u_k²) + ½x_NᵀQ_f x_N with
//!    x₀ fixed. Reference: the backward Riccati recursion (Anderson & Moore, *Optimal Control: Linear
//!    Quadratic Methods*, 1990, §2.4; Bertsekas, *Dynamic Programming and Optimal Control*, Vol. I,
//!    §4.1): P_N = Q_f, K_k = (r + BᵀP_{k+1}B)⁻¹BᵀP_{k+1}A, P_k = Q + AᵀP_{k+1}(A − BK_k), optimal
//!    u_k = −K_k x_k and cost ½x₀ᵀP₀x₀ — a computation that shares nothing with the SQP's.
//! 2. Pendulum swing-up (explicit Euler, N = 100, 302 variables): min Σ ½u_k² dt s.t. θ̇ = ω,
//!    ω̇ = −sin θ + u, |u| ≤ 0.5 (less than gravity: it must pump, and the bound is active), from rest
//!    at θ = 0 to rest at θ = π, from states on a straight line and zero controls. No closed form;
//!    checked with the exact Hessian (whose state blocks are indefinite, −λ dt sin θ, so the
//!    convexification by ρJ_EᵀJ_E is what keeps Newton's convergence): it converges within 40
//!    iterations, the end conditions hold, the controls stay within their bounds and saturate.
//!    (Partitioned damped BFGS does not converge on this problem within 400 iterations — the
//!    Lagrangian's negative curvature in the states is what damped BFGS cannot represent; it is
//!    not asserted here.)

use esg_core::optim::{
    Globalization, HessianMode, Nlp, NlpDims, SqpSettings, SqpSettingsBuilder, SqpSolver, SqpStatus, Stage, StageLayout,
};
use std::ops::Range;
use std::sync::Mutex;

// dhat's counting allocator, for the allocations per SQP iteration (test 3). It counts the whole
// process, so every test of this file holds `SERIAL` while it runs.
#[global_allocator]
static ALLOCATOR: dhat::Alloc = dhat::Alloc;
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

const NX: usize = 2;
const NU: usize = 1;
const NW: usize = NX + NU;

/// A two-state, one-control shooting problem: linear (double integrator, quadratic state cost) or
/// the pendulum.
struct Shooting {
    n: usize,
    dt: f64,
    pendulum: bool,
    x0: [f64; 2],
    u_max: f64,
}

impl Shooting {
    /// The swing-up's initial guess: states on the straight line from (0, 0) to (π, 0), zero
    /// controls.
    fn swing_up_guess(&self) -> Vec<f64> {
        let mut w0 = vec![0.0; self.dims().variables];
        for k in 0..=self.n {
            w0[self.x(k)] = std::f64::consts::PI * k as f64 / self.n as f64;
        }
        w0
    }
    fn x(&self, k: usize) -> usize {
        k * NW
    }
    fn u(&self, k: usize) -> usize {
        k * NW + NX
    }
    /// F(x, u) and its Jacobian rows ∂F/∂(θ, ω, u).
    fn step(&self, x: &[f64], u: f64) -> ([f64; 2], [[f64; 3]; 2]) {
        let dt = self.dt;
        if self.pendulum {
            ([x[0] + dt * x[1], x[1] + dt * (-x[0].sin() + u)], [[1.0, dt, 0.0], [-dt * x[0].cos(), 1.0, dt]])
        } else {
            ([x[0] + dt * x[1] + 0.5 * dt * dt * u, x[1] + dt * u], [[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt]])
        }
    }
    /// Stage cost weights (Q diagonal, r) and terminal Q_f diagonal of the linear case.
    const Q: [f64; 2] = [1.0, 0.1];
    const R: f64 = 0.5;
    const QF: [f64; 2] = [10.0, 10.0];
}

impl Nlp for Shooting {
    fn dims(&self) -> NlpDims {
        let terminal = if self.pendulum { NX } else { 0 };
        NlpDims { variables: self.n * NW + NX, constraints: NX + self.n * NX + terminal }
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
        for k in 0..self.n {
            lower[self.u(k)] = -self.u_max;
            upper[self.u(k)] = self.u_max;
        }
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(0.0);
        lower[..NX].copy_from_slice(&self.x0);
        if self.pendulum {
            let t = lower.len() - NX;
            lower[t] = std::f64::consts::PI;
        }
        upper.copy_from_slice(lower);
    }
    fn objective(&mut self, w: &[f64]) -> f64 {
        let mut f = 0.0;
        for k in 0..self.n {
            let (x, u) = (&w[self.x(k)..self.x(k) + NX], w[self.u(k)]);
            f += if self.pendulum {
                0.5 * u * u * self.dt
            } else {
                0.5 * (Self::Q[0] * x[0] * x[0] + Self::Q[1] * x[1] * x[1] + Self::R * u * u)
            };
        }
        if !self.pendulum {
            let x = &w[self.x(self.n)..];
            f += 0.5 * (Self::QF[0] * x[0] * x[0] + Self::QF[1] * x[1] * x[1]);
        }
        f
    }
    fn gradient(&mut self, w: &[f64], g: &mut [f64]) {
        g.fill(0.0);
        for k in 0..self.n {
            let (i, j) = (self.x(k), self.u(k));
            if self.pendulum {
                g[j] = w[j] * self.dt;
            } else {
                g[i] = Self::Q[0] * w[i];
                g[i + 1] = Self::Q[1] * w[i + 1];
                g[j] = Self::R * w[j];
            }
        }
        if !self.pendulum {
            let i = self.x(self.n);
            g[i] = Self::QF[0] * w[i];
            g[i + 1] = Self::QF[1] * w[i + 1];
        }
    }
    fn constraints(&mut self, w: &[f64], c: &mut [f64]) {
        c[..NX].copy_from_slice(&w[..NX]);
        for k in 0..self.n {
            let (next, _) = self.step(&w[self.x(k)..self.x(k) + NX], w[self.u(k)]);
            for a in 0..NX {
                c[NX + k * NX + a] = w[self.x(k + 1) + a] - next[a];
            }
        }
        if self.pendulum {
            let t = c.len() - NX;
            c[t..].copy_from_slice(&w[self.x(self.n)..]);
        }
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let mut e: Vec<(usize, usize)> = (0..NX).map(|a| (a, a)).collect();
        for k in 0..self.n {
            for a in 0..NX {
                let row = NX + k * NX + a;
                e.push((row, self.x(k + 1) + a));
                for b in 0..NW {
                    e.push((row, self.x(k) + b));
                }
            }
        }
        if self.pendulum {
            let t = NX + self.n * NX;
            e.extend((0..NX).map(|a| (t + a, self.x(self.n) + a)));
        }
        e
    }
    fn jacobian_values(&mut self, w: &[f64], v: &mut [f64]) {
        let mut p = 0;
        for _ in 0..NX {
            v[p] = 1.0;
            p += 1;
        }
        for k in 0..self.n {
            let (_, jac) = self.step(&w[self.x(k)..self.x(k) + NX], w[self.u(k)]);
            for row in jac {
                v[p] = 1.0;
                p += 1;
                for d in row {
                    v[p] = -d;
                    p += 1;
                }
            }
        }
        for value in &mut v[p..] {
            *value = 1.0;
        }
    }
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        // One dense upper triangle per node block (the last block is x_N alone).
        Some(
            self.hessian_blocks()?
                .into_iter()
                .flat_map(|r| {
                    let r2 = r.clone();
                    r.flat_map(move |i| r2.clone().filter(move |&j| j >= i).map(move |j| (i, j)))
                })
                .collect(),
        )
    }
    fn hessian_values(&mut self, w: &[f64], lambda: &[f64], v: &mut [f64]) {
        v.fill(0.0);
        // Within a node block of size 3 the upper-triangle order is (0,0) (0,1) (0,2) (1,1) (1,2) (2,2).
        for k in 0..self.n {
            let b = 6 * k;
            if self.pendulum {
                // c = ω_{k+1} − ω_k − dt(−sin θ_k + u_k): ∂²c/∂θ² = −dt sin θ_k.
                let l = lambda[NX + k * NX + 1];
                v[b] = l * (-self.dt * w[self.x(k)].sin());
                v[b + 5] = self.dt;
            } else {
                v[b] = Self::Q[0];
                v[b + 3] = Self::Q[1];
                v[b + 5] = Self::R;
            }
        }
        let b = 6 * self.n;
        if !self.pendulum {
            v[b] = Self::QF[0];
            v[b + 2] = Self::QF[1];
        }
    }
    fn hessian_blocks(&self) -> Option<Vec<Range<usize>>> {
        let mut blocks: Vec<Range<usize>> = (0..self.n).map(|k| k * NW..(k + 1) * NW).collect();
        blocks.push(self.n * NW..self.n * NW + NX);
        Some(blocks)
    }
    fn stage_layout(&self) -> Option<StageLayout> {
        let stages = (0..self.n)
            .map(|k| Stage {
                states: (self.x(k)..self.x(k) + NX).collect(),
                controls: vec![self.u(k)],
                dynamics_rows: (NX + k * NX..NX + (k + 1) * NX).collect(),
            })
            .collect();
        Some(StageLayout { initial_rows: (0..NX).collect(), stages, final_states: (self.x(self.n)..self.x(self.n) + NX).collect() })
    }
}

/// The Riccati solution of the linear case: controls and optimal cost.
fn riccati(p: &Shooting) -> (Vec<f64>, f64) {
    use esg_core::nalgebra::{Matrix2, Vector2};
    let dt = p.dt;
    let a = Matrix2::new(1.0, dt, 0.0, 1.0);
    let b = Vector2::new(0.5 * dt * dt, dt);
    let q = Matrix2::from_diagonal(&Vector2::from(Shooting::Q));
    let mut pk = Matrix2::from_diagonal(&Vector2::from(Shooting::QF));
    let mut gains = vec![Vector2::zeros().transpose(); p.n];
    for k in (0..p.n).rev() {
        let k_gain = (b.transpose() * pk * a) / (Shooting::R + (b.transpose() * pk * b)[0]);
        pk = q + a.transpose() * pk * (a - b * k_gain);
        gains[k] = k_gain;
    }
    let x0 = Vector2::from(p.x0);
    let cost = 0.5 * (x0.transpose() * pk * x0)[0];
    let mut x = x0;
    let mut u = Vec::with_capacity(p.n);
    for gain in gains.iter() {
        let uk = -(gain * x)[0];
        u.push(uk);
        x = a * x + b * uk;
    }
    (u, cost)
}

#[test]
fn linear_quadratic_matches_riccati() {
    let _serial = serial();
    let mut p = Shooting { n: 50, dt: 0.1, pendulum: false, x0: [1.0, -0.5], u_max: f64::INFINITY };
    let (u_ref, cost_ref) = riccati(&p);
    for mode in [HessianMode::Exact, HessianMode::DampedBfgs] {
        let settings = SqpSettings::builder().hessian(mode).tolerance(1e-9).verbose(std::env::var("ESG_VERBOSE").is_ok()).build().unwrap();
        let w0 = vec![0.0; p.dims().variables];
        let solution = SqpSolver::new(settings).solve(&mut p, &w0).unwrap();
        assert_eq!(solution.status, SqpStatus::Converged, "{mode:?}: {:?}", solution.status);
        let o = solution.optimal().unwrap();
        assert!((o.objective - cost_ref).abs() < 1e-8 * cost_ref, "{mode:?}: {} vs Riccati {cost_ref}", o.objective);
        for (k, u) in u_ref.iter().enumerate() {
            assert!((o.x[p.u(k)] - u).abs() < 1e-6, "{mode:?}: u[{k}] = {} vs Riccati {u}", o.x[p.u(k)]);
        }
        if mode == HessianMode::Exact {
            assert_eq!(solution.iterations, 1, "an LQ problem is a QP");
        }
        println!("LQ {mode:?}: {} iterations, {:.2} ms, residuals {:?}", solution.iterations, 1e3 * solution.seconds, solution.residuals);
    }
}

/// The swing-up's SQP settings: the exact Hessian, tolerance 10⁻⁷, at most 400 iterations, the
/// iterations printed with `ESG_VERBOSE` set.
fn swing_up_settings() -> SqpSettingsBuilder {
    SqpSettings::builder().hessian(HessianMode::Exact).tolerance(1e-7).max_iterations(400).verbose(std::env::var("ESG_VERBOSE").is_ok())
}

#[test]
fn pendulum_swing_up_with_bounded_controls() {
    let _serial = serial();
    let mut p = Shooting { n: 100, dt: 0.1, pendulum: true, x0: [0.0, 0.0], u_max: 0.5 };
    let w0 = p.swing_up_guess();
    let solve = |p: &mut Shooting, globalization: Globalization| {
        let settings = swing_up_settings().globalization(globalization).build().unwrap();
        let solution = SqpSolver::new(settings).solve(p, &w0).unwrap();
        println!(
            "pendulum, exact Hessian, {globalization:?}: {:?}, {} iterations, {:.1} ms ({:.2} ms/iteration), objective {:.9}, residuals {:?}, counts {:?}",
            solution.status,
            solution.iterations,
            1e3 * solution.seconds,
            1e3 * solution.seconds / solution.iterations.max(1) as f64,
            solution.objective,
            solution.residuals,
            solution.counts
        );
        solution
    };
    let solution = solve(&mut p, Globalization::Filter);
    assert_eq!(solution.status, SqpStatus::Converged);
    assert!(solution.iterations <= 40, "the exact reduced Hessian should give fast local convergence: {}", solution.iterations);
    let o = solution.optimal().unwrap();
    let end = &o.x[p.x(p.n)..];
    assert!((end[0] - std::f64::consts::PI).abs() < 1e-7 && end[1].abs() < 1e-7, "end {end:?}");
    assert!((0..p.n).all(|k| o.x[p.u(k)].abs() <= p.u_max), "a control outside its bounds");
    let saturated = (0..p.n).filter(|&k| o.x[p.u(k)].abs() > p.u_max - 1e-6).count();
    assert!(saturated > 0, "the control bound should be active somewhere");
    // (The ℓ1-merit line search, Globalization::LineSearch, had not converged after 400 iterations
    // on this problem, stationarity 4e-3: the filter is why this converges.)
}

/// Newton's step on the QP's active set ([`SqpSettingsBuilder::eqp_step`], the states condensed
/// out, `optim::eqp`) against the QP's step with the exact Hessian's blocks made positive definite
/// one by one (`equality_augmentation(false)`, which changes the reduced Hessian wherever a block
/// is indefinite — here every block, −λ dt cos θ): the same optimum, in fewer iterations.
#[test]
fn eqp_steps_restore_newton_convergence_on_the_pendulum() {
    let _serial = serial();
    let mut p = Shooting { n: 100, dt: 0.1, pendulum: true, x0: [0.0, 0.0], u_max: 0.5 };
    let w0 = p.swing_up_guess();
    let solve = |p: &mut Shooting, eqp: bool| {
        let settings = swing_up_settings().equality_augmentation(false).eqp_step(eqp).build().unwrap();
        let solution = SqpSolver::new(settings).solve(p, &w0).unwrap();
        println!(
            "pendulum, eqp {eqp}: {:?}, {} iterations, objective {:.9}, counts {:?}",
            solution.status, solution.iterations, solution.objective, solution.counts
        );
        solution
    };
    let blockwise = solve(&mut p, false);
    let newton = solve(&mut p, true);
    assert_eq!(blockwise.status, SqpStatus::Converged);
    assert_eq!(newton.status, SqpStatus::Converged);
    assert!(
        (newton.objective - blockwise.objective).abs() < 1e-6 * blockwise.objective.abs(),
        "{} vs {}",
        newton.objective,
        blockwise.objective
    );
    let (a, b) = (newton.optimal().unwrap(), blockwise.optimal().unwrap());
    let gap = a.x.iter().zip(b.x).fold(0.0f64, |m, (u, v)| m.max((u - v).abs()));
    assert!(gap < 1e-4, "the two solves end at different points: {gap:e}");
    assert!(newton.counts.eqp_steps > 0, "no EQP step was taken");
    assert!(newton.iterations < blockwise.iterations, "{} EQP iterations, {} blockwise", newton.iterations, blockwise.iterations);
}

/// A warm start from a neighbouring problem's solution (as `esg verify` will do from one direction to
/// the next): the swing-up with |u| ≤ 0.52 from the solution for |u| ≤ 0.5 (variables and
/// multipliers, one solver so that its workspace is reused) converges, to the same point as from the
/// cold start, in fewer iterations.
#[test]
fn warm_start_from_a_neighbouring_solution() {
    let _serial = serial();
    let mut p = Shooting { n: 100, dt: 0.1, pendulum: true, x0: [0.0, 0.0], u_max: 0.5 };
    let w0 = p.swing_up_guess();
    let settings = SqpSettings::builder().hessian(HessianMode::Exact).tolerance(1e-7).build().unwrap();
    let mut solver = SqpSolver::new(settings);
    let first = solver.solve(&mut p, &w0).unwrap();
    let o = first.optimal().unwrap();
    let (x, lambda, z) = (o.x.to_vec(), o.constraint_multipliers.to_vec(), o.bound_multipliers.to_vec());
    p.u_max = 0.52;
    let cold = solver.solve(&mut p, &w0).unwrap();
    let warm = solver.solve_warm(&mut p, &x, Some((&lambda, &z))).unwrap();
    println!(
        "|u| <= 0.52: cold {} iterations ({:.1} ms), warm {} iterations ({:.1} ms)",
        cold.iterations,
        1e3 * cold.seconds,
        warm.iterations,
        1e3 * warm.seconds
    );
    let (c, w) = (cold.optimal().unwrap(), warm.optimal().unwrap());
    // Both to the KKT tolerance 1e-7: the objectives agree to about that.
    assert!((c.objective - w.objective).abs() < 1e-6 * c.objective, "{} vs {}", c.objective, w.objective);
    assert!(warm.iterations < cold.iterations, "warm {} vs cold {}", warm.iterations, cold.iterations);
}

/// Heap blocks allocated by `f` (call it while holding [`serial`]).
fn allocations(f: impl FnOnce()) -> u64 {
    let _profiler = dhat::Profiler::builder().testing().build();
    let before = dhat::HeapStats::get().total_blocks;
    f();
    dhat::HeapStats::get().total_blocks - before
}

/// Heap blocks per SQP iteration, measured as the difference between solves of a + 4 and a
/// iterations with one solver (so that the workspace and Clarabel's solver exist already), early
/// (a = 4) and late (a = 14), at N = 50 and N = 100 shooting intervals. Asserted: partitioned BFGS
/// iterations that need no conditioning repair (the early window) allocate a bounded number of
/// blocks, the same at both N (the QP refill, Clarabel's solve and the filter allocate nothing per
/// variable). Printed: the rest — the eigendecompositions of convexified exact-Hessian blocks and of
/// repaired BFGS blocks allocate a few blocks each.
#[test]
fn allocations_per_iteration() {
    let _serial = serial();
    for mode in [HessianMode::Exact, HessianMode::DampedBfgs] {
        let mut table = Vec::new();
        for n in [50, 100] {
            let mut p = Shooting { n, dt: 10.0 / n as f64, pendulum: true, x0: [0.0, 0.0], u_max: 0.5 };
            let w0 = p.swing_up_guess();
            let mut count = |iterations: usize| {
                let mut solver = SqpSolver::new(SqpSettings::builder().hessian(mode).max_iterations(iterations).build().unwrap());
                let _ = solver.solve(&mut p, &w0);
                allocations(|| {
                    let _ = solver.solve(&mut p, &w0);
                })
            };
            let per_iteration = |a: usize, count: &mut dyn FnMut(usize) -> u64| (count(a + 4).saturating_sub(count(a))) as f64 / 4.0;
            let early = per_iteration(4, &mut count);
            let late = per_iteration(14, &mut count);
            table.push((n, early, late));
        }
        println!("{mode:?}: heap blocks per SQP iteration (N, iterations 4–8, iterations 14–18): {table:?}");
        if mode == HessianMode::DampedBfgs {
            assert!(table.iter().all(|&(_, early, _)| early <= 4.0), "{table:?}");
        }
    }
}

/// A measurement, not a check (ignored by default; `cargo test -p esg-core --test optim_shooting
/// -- --ignored --nocapture`): the swing-up over 10 s at N = 200, 500, 1000 intervals (up to 3002
/// variables), exact Hessian, iterations and milliseconds per iteration.
#[test]
#[ignore]
fn scaling_with_the_number_of_intervals() {
    let _serial = serial();
    for n in [200usize, 500, 1000] {
        let mut p = Shooting { n, dt: 10.0 / n as f64, pendulum: true, x0: [0.0, 0.0], u_max: 0.5 };
        let w0 = p.swing_up_guess();
        let settings = SqpSettings::builder().hessian(HessianMode::Exact).tolerance(1e-7).max_iterations(200).build().unwrap();
        let solution = SqpSolver::new(settings).solve(&mut p, &w0).unwrap();
        println!(
            "N = {n} ({} variables): {:?}, {} iterations, {:.1} ms ({:.2} ms/iteration), f = {:.9}, counts {:?}",
            p.dims().variables,
            solution.status,
            solution.iterations,
            1e3 * solution.seconds,
            1e3 * solution.seconds / solution.iterations.max(1) as f64,
            solution.objective,
            solution.counts
        );
    }
}
