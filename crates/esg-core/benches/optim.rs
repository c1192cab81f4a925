#![allow(missing_docs)] // criterion_group! generates an undocumented function
//! Criterion benchmarks of the SQP method on the shape of problem `esg verify` will solve: the
//! pendulum swing-up of `tests/optim_shooting.rs` (explicit Euler multiple shooting, N = 100
//! intervals, 302 variables, 204 equality constraints, bounded controls, exact block Hessian) from a
//! cold start and from a neighbouring solution, and its first (most expensive) iteration, plus
//! Hock–Schittkowski 71 as a small dense reference; and the warm start with its QPs answered by
//! Clarabel alone, the repair method and the dual active-set method. Run: `cargo bench -p esg-core
//! --bench optim`.

use criterion::{criterion_group, criterion_main, Criterion};
use esg_core::optim::{ActiveSetMethod, HessianMode, Nlp, NlpDims, QpSettings, SqpSettings, SqpSolver};
use std::hint::black_box;
use std::ops::Range;

/// min Σ ½u_k² dt s.t. θ_{k+1} = θ_k + dt ω_k, ω_{k+1} = ω_k + dt(−sin θ_k + u_k), |u| ≤ u_max,
/// (θ, ω)(0) = (0, 0), (θ, ω)(T) = (π, 0); variables (θ_k, ω_k, u_k) per node, then (θ_N, ω_N).
struct SwingUp {
    n: usize,
    dt: f64,
    u_max: f64,
}

impl Nlp for SwingUp {
    fn dims(&self) -> NlpDims {
        NlpDims { variables: 3 * self.n + 2, constraints: 2 * self.n + 4 }
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
        for k in 0..self.n {
            lower[3 * k + 2] = -self.u_max;
            upper[3 * k + 2] = self.u_max;
        }
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(0.0);
        let t = lower.len() - 2;
        lower[t] = std::f64::consts::PI;
        upper.copy_from_slice(lower);
    }
    fn objective(&mut self, w: &[f64]) -> f64 {
        (0..self.n).map(|k| 0.5 * w[3 * k + 2] * w[3 * k + 2] * self.dt).sum()
    }
    fn gradient(&mut self, w: &[f64], g: &mut [f64]) {
        g.fill(0.0);
        for k in 0..self.n {
            g[3 * k + 2] = w[3 * k + 2] * self.dt;
        }
    }
    fn constraints(&mut self, w: &[f64], c: &mut [f64]) {
        c[0] = w[0];
        c[1] = w[1];
        for k in 0..self.n {
            let (th, om, u) = (w[3 * k], w[3 * k + 1], w[3 * k + 2]);
            c[2 + 2 * k] = w[3 * k + 3] - (th + self.dt * om);
            c[3 + 2 * k] = w[3 * k + 4] - (om + self.dt * (-th.sin() + u));
        }
        let t = c.len() - 2;
        c[t] = w[3 * self.n];
        c[t + 1] = w[3 * self.n + 1];
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let mut e = vec![(0, 0), (1, 1)];
        for k in 0..self.n {
            let (r, x) = (2 + 2 * k, 3 * k);
            e.extend([(r, x + 3), (r, x), (r, x + 1)]);
            e.extend([(r + 1, x + 4), (r + 1, x), (r + 1, x + 1), (r + 1, x + 2)]);
        }
        let t = 2 * self.n + 2;
        e.extend([(t, 3 * self.n), (t + 1, 3 * self.n + 1)]);
        e
    }
    fn jacobian_values(&mut self, w: &[f64], v: &mut [f64]) {
        v[0] = 1.0;
        v[1] = 1.0;
        for k in 0..self.n {
            let p = 2 + 7 * k;
            v[p..p + 7].copy_from_slice(&[1.0, -1.0, -self.dt, 1.0, self.dt * w[3 * k].cos(), -1.0, -self.dt]);
        }
        let t = v.len() - 2;
        v[t] = 1.0;
        v[t + 1] = 1.0;
    }
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        Some((0..self.n).flat_map(|k| [(3 * k, 3 * k), (3 * k + 2, 3 * k + 2)]).collect())
    }
    fn hessian_values(&mut self, w: &[f64], lambda: &[f64], v: &mut [f64]) {
        for k in 0..self.n {
            v[2 * k] = -lambda[3 + 2 * k] * self.dt * w[3 * k].sin();
            v[2 * k + 1] = self.dt;
        }
    }
    fn hessian_blocks(&self) -> Option<Vec<Range<usize>>> {
        let mut b: Vec<Range<usize>> = (0..self.n).map(|k| 3 * k..3 * k + 3).collect();
        b.push(3 * self.n..3 * self.n + 2);
        Some(b)
    }
}

fn initial_guess(p: &SwingUp) -> Vec<f64> {
    let mut w = vec![0.0; p.dims().variables];
    for k in 0..=p.n {
        w[3 * k] = std::f64::consts::PI * k as f64 / p.n as f64;
    }
    w
}

fn swing_up(c: &mut Criterion) {
    let settings = SqpSettings::builder().hessian(HessianMode::Exact).tolerance(1e-7).build().unwrap();
    let mut problem = SwingUp { n: 100, dt: 0.1, u_max: 0.5 };
    let w0 = initial_guess(&problem);
    let mut solver = SqpSolver::new(settings.clone());
    let first = solver.solve(&mut problem, &w0).unwrap();
    let o = first.optimal().unwrap();
    let (x, lambda, z) = (o.x.to_vec(), o.constraint_multipliers.to_vec(), o.bound_multipliers.to_vec());
    let mut group = c.benchmark_group("sqp swing-up N=100");
    group.sample_size(20);
    group.bench_function("cold start (reused solver)", |b| b.iter(|| black_box(solver.solve(&mut problem, &w0).unwrap().iterations)));
    let mut neighbour = SwingUp { n: 100, dt: 0.1, u_max: 0.52 };
    group.bench_function("warm start from the |u| <= 0.5 solution", |b| {
        b.iter(|| black_box(solver.solve_warm(&mut neighbour, &x, Some((&lambda, &z))).unwrap().iterations))
    });
    let mut one = SqpSolver::new(SqpSettings::builder().hessian(HessianMode::Exact).max_iterations(1).build().unwrap());
    let _ = one.solve(&mut problem, &w0);
    // From the straight-line guess the first linearization is inconsistent: this is the regular QP
    // (to Clarabel's infeasibility certificate) and two elastic QPs, the most expensive iteration.
    group.bench_function("first iteration (infeasible QP, elastic mode)", |b| {
        b.iter(|| black_box(one.solve(&mut problem, &w0).unwrap().iterations))
    });
    group.finish();
}

/// The swing-up's warm start with its QPs answered three ways: Clarabel alone, then tried first on
/// the previous QP's active set by the repair method and by the dual active-set method (the
/// verifier's default; `optim::dual_active_set`).
fn qp_methods(c: &mut Criterion) {
    let mut problem = SwingUp { n: 100, dt: 0.1, u_max: 0.5 };
    let w0 = initial_guess(&problem);
    let reference = SqpSolver::new(SqpSettings::builder().hessian(HessianMode::Exact).tolerance(1e-7).build().unwrap())
        .solve(&mut problem, &w0)
        .unwrap();
    let o = reference.optimal().unwrap();
    let (x, lambda, z) = (o.x.to_vec(), o.constraint_multipliers.to_vec(), o.bound_multipliers.to_vec());
    let mut neighbour = SwingUp { n: 100, dt: 0.1, u_max: 0.52 };
    let mut group = c.benchmark_group("sqp swing-up N=100, warm start, QPs by");
    group.sample_size(20);
    let methods = [
        ("Clarabel alone", QpSettings { active_set_tries: 0, ..QpSettings::default() }),
        (
            "repair tries, then Clarabel",
            QpSettings { active_set_tries: 6, active_set_method: ActiveSetMethod::Repair, ..QpSettings::default() },
        ),
        (
            "dual active-set method, then Clarabel",
            QpSettings { active_set_tries: 6, active_set_method: ActiveSetMethod::Dual, ..QpSettings::default() },
        ),
    ];
    for (name, qp) in methods {
        let settings = SqpSettings::builder().hessian(HessianMode::Exact).tolerance(1e-7).qp(qp).build().unwrap();
        let mut solver = SqpSolver::new(settings);
        group
            .bench_function(name, |b| b.iter(|| black_box(solver.solve_warm(&mut neighbour, &x, Some((&lambda, &z))).unwrap().iterations)));
    }
    group.finish();
}

/// Hock–Schittkowski 71, exact Hessian (lower triangle), from (1, 5, 5, 1).
struct Hs071;

impl Nlp for Hs071 {
    fn dims(&self) -> NlpDims {
        NlpDims { variables: 4, constraints: 2 }
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(1.0);
        upper.fill(5.0);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&[25.0, 40.0]);
        upper.copy_from_slice(&[f64::INFINITY, 40.0]);
    }
    fn objective(&mut self, x: &[f64]) -> f64 {
        x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
        g.copy_from_slice(&[x[3] * (2.0 * x[0] + x[1] + x[2]), x[0] * x[3], x[0] * x[3] + 1.0, x[0] * (x[0] + x[1] + x[2])]);
    }
    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        c[0] = x[0] * x[1] * x[2] * x[3];
        c[1] = x.iter().map(|v| v * v).sum();
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..2).flat_map(|i| (0..4).map(move |j| (i, j))).collect()
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) {
        v[..4].copy_from_slice(&[x[1] * x[2] * x[3], x[0] * x[2] * x[3], x[0] * x[1] * x[3], x[0] * x[1] * x[2]]);
        for j in 0..4 {
            v[4 + j] = 2.0 * x[j];
        }
    }
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        Some((0..4).flat_map(|i| (0..=i).map(move |j| (i, j))).collect())
    }
    fn hessian_values(&mut self, x: &[f64], l: &[f64], v: &mut [f64]) {
        v.copy_from_slice(&[
            2.0 * x[3] + 2.0 * l[1],
            x[3] + l[0] * x[2] * x[3],
            2.0 * l[1],
            x[3] + l[0] * x[1] * x[3],
            l[0] * x[0] * x[3],
            2.0 * l[1],
            2.0 * x[0] + x[1] + x[2] + l[0] * x[1] * x[2],
            x[0] + l[0] * x[0] * x[2],
            x[0] + l[0] * x[0] * x[1],
            2.0 * l[1],
        ]);
    }
}

fn hs071(c: &mut Criterion) {
    let mut solver = SqpSolver::new(SqpSettings::builder().hessian(HessianMode::Exact).tolerance(1e-8).build().unwrap());
    c.bench_function("sqp hs071 (exact Hessian)", |b| {
        b.iter(|| black_box(solver.solve(&mut Hs071, &[1.0, 5.0, 5.0, 1.0]).unwrap().iterations))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default();
    targets = swing_up, qp_methods, hs071
}
criterion_main!(benches);
