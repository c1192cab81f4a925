//! Property: on a random strictly convex QP (an NLP with quadratic objective and linear constraints:
//! equalities, one- and two-sided inequalities, bounds), the SQP method with the exact Hessian
//! equals Clarabel run directly on the QP in x (the reference: the QP written out here in Clarabel's
//! standard form, independently of `esg_core::optim::QpSubproblem`'s layout).
//!
//! Both solve to Clarabel tolerances 1e-10. Agreement is judged as an interior-point method's answer
//! must be: the objective values agree to
//! 1e-9 (relative), the SQP point is feasible to 1e-8, and the points agree to what strong convexity
//! implies, ‖x − x*‖ ≤ √(2 Δf / λ_min(H)) with λ_min(H) ≥ ½ by construction. The points themselves can
//! differ by ~1e-6 when a constraint is weakly active (zero multiplier and zero slack at x*), where
//! Clarabel's complementarity tolerance of 1e-9 leaves x accurate to about its square root.
//!
//! (a) From a feasible start, the first SQP step is the QP's solution, the full step is accepted
//!     (from a feasible point the step decreases the ℓ1 merit function by at least (½ − η)pᵀHp), and
//!     the method stops after exactly one iteration.
//! (b) From an arbitrary start (projected onto the bounds, constraints possibly violated), it
//!     converges to the same point (KKT tolerance 1e-9; objectives agree to 1e-8: the last iterate
//!     need not be a QP solution when the last step was shortened).
//!
//! The seed is fixed, so that every run checks the same cases, unless `ESG_PROPTEST_SEED` is set to
//! another number or to `random` (as in `uneven_magnitudes.rs`); `ESG_PROPTEST_CASES` sets the number
//! of cases (default 48).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use esg_core::nalgebra::{DMatrix, DVector};
use esg_core::optim::{HessianMode, Nlp, NlpDims, QpSettings, SqpSettings, SqpSolver, SqpStatus};

/// The SQP's QP subproblems to the reference's tolerance.
const QP_SETTINGS: QpSettings = QpSettings {
    tolerance: 1e-10,
    max_iterations: 200,
    reuse_solver: true,
    iterative_refinement: true,
    active_set_tries: 0,
    active_set_method: esg_core::optim::ActiveSetMethod::Dual,
};
use proptest::prelude::*;

#[derive(Clone, Debug)]
struct RandomQp {
    h: DMatrix<f64>,
    g: DVector<f64>,
    /// Rows of the linear constraints (equalities first) and their bounds.
    a: DMatrix<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    xl: Vec<f64>,
    xu: Vec<f64>,
    feasible: Vec<f64>,
}

impl Nlp for RandomQp {
    fn dims(&self) -> NlpDims {
        NlpDims { variables: self.h.nrows(), constraints: self.a.nrows() }
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&self.xl);
        upper.copy_from_slice(&self.xu);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&self.lower);
        upper.copy_from_slice(&self.upper);
    }
    fn objective(&mut self, x: &[f64]) -> f64 {
        let x = DVector::from_column_slice(x);
        0.5 * x.dot(&(&self.h * &x)) + self.g.dot(&x)
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
        g.copy_from_slice((&self.h * DVector::from_column_slice(x) + &self.g).as_slice());
    }
    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        c.copy_from_slice((&self.a * DVector::from_column_slice(x)).as_slice());
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let (m, n) = self.a.shape();
        (0..m).flat_map(|i| (0..n).map(move |j| (i, j))).collect()
    }
    fn jacobian_values(&mut self, _x: &[f64], v: &mut [f64]) {
        let (m, n) = self.a.shape();
        for i in 0..m {
            for j in 0..n {
                v[i * n + j] = self.a[(i, j)];
            }
        }
    }
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        let n = self.h.nrows();
        Some((0..n).flat_map(|i| (i..n).map(move |j| (i, j))).collect())
    }
    fn hessian_values(&mut self, _x: &[f64], _lambda: &[f64], v: &mut [f64]) {
        let n = self.h.nrows();
        let mut k = 0;
        for i in 0..n {
            for j in i..n {
                v[k] = self.h[(i, j)];
                k += 1;
            }
        }
    }
}

/// n, equalities, inequalities, then uniform numbers in [−1, 1] for everything else.
fn random_qp() -> impl Strategy<Value = (RandomQp, Vec<f64>)> {
    (2usize..=6, 0usize..=2, 0usize..=3)
        .prop_flat_map(|(n, meq, min)| {
            let meq = meq.min(n - 1);
            (Just((n, meq, min)), proptest::collection::vec(-1.0f64..1.0, n * n + n + (meq + min) * n + n + 3 * min + 3 * n + n))
        })
        .prop_map(|((n, meq, min), r)| {
            let mut it = r.into_iter();
            let mut next = move || it.next().unwrap_or(0.0);
            let l = DMatrix::from_fn(n, n, |_, _| next());
            let h = &l * l.transpose() + DMatrix::identity(n, n) * 0.5;
            let g = DVector::from_fn(n, |_, _| 2.0 * next());
            let m = meq + min;
            let a = DMatrix::from_fn(m, n, |_, _| next());
            let feasible: Vec<f64> = (0..n).map(|_| next()).collect();
            let af = &a * DVector::from_column_slice(&feasible);
            let (mut lower, mut upper) = (vec![0.0; m], vec![0.0; m]);
            for i in 0..m {
                if i < meq {
                    lower[i] = af[i];
                    upper[i] = af[i];
                } else {
                    let (kind, w1, w2) = (next(), next().abs(), next().abs());
                    lower[i] = if kind < 0.3 { af[i] - w1 } else { f64::NEG_INFINITY };
                    upper[i] = if kind > -0.3 { af[i] + w2 } else { f64::INFINITY };
                }
            }
            let (mut xl, mut xu) = (vec![f64::NEG_INFINITY; n], vec![f64::INFINITY; n]);
            for j in 0..n {
                let (kind, w1, w2) = (next(), next().abs(), next().abs());
                if kind < -0.2 {
                    xl[j] = feasible[j] - w1;
                }
                if kind > 0.2 {
                    xu[j] = feasible[j] + w2;
                }
            }
            let start: Vec<f64> = (0..n).map(|_| 3.0 * next()).collect();
            (RandomQp { h, g, a, lower, upper, xl, xu, feasible }, start)
        })
}

/// The QP solved by Clarabel directly, in x.
fn clarabel_reference(qp: &RandomQp) -> Vec<f64> {
    let (m, n) = qp.a.shape();
    let mut rows = Vec::new(); // (coefficients, rhs) of a·x ≤ rhs or = rhs
    let mut eq = Vec::new();
    for i in 0..m {
        let a: Vec<f64> = qp.a.row(i).iter().copied().collect();
        if qp.lower[i] == qp.upper[i] {
            eq.push((a, qp.upper[i]));
        } else {
            if qp.upper[i].is_finite() {
                rows.push((a.clone(), qp.upper[i]));
            }
            if qp.lower[i].is_finite() {
                rows.push((a.iter().map(|v| -v).collect(), -qp.lower[i]));
            }
        }
    }
    for j in 0..n {
        let e = |s: f64| (0..n).map(|k| if k == j { s } else { 0.0 }).collect::<Vec<f64>>();
        if qp.xu[j].is_finite() {
            rows.push((e(1.0), qp.xu[j]));
        }
        if qp.xl[j].is_finite() {
            rows.push((e(-1.0), -qp.xl[j]));
        }
    }
    let all: Vec<_> = eq.iter().chain(&rows).collect();
    let (mut ri, mut ci, mut vi, mut b) = (vec![], vec![], vec![], vec![]);
    for (r, (a, rhs)) in all.iter().enumerate() {
        for (c, &v) in a.iter().enumerate() {
            ri.push(r);
            ci.push(c);
            vi.push(v);
        }
        b.push(*rhs);
    }
    let a_mat = CscMatrix::new_from_triplets(all.len(), n, ri, ci, vi);
    let (mut hr, mut hc, mut hv) = (vec![], vec![], vec![]);
    for c in 0..n {
        for r in 0..=c {
            hr.push(r);
            hc.push(c);
            hv.push(qp.h[(r, c)]);
        }
    }
    let p = CscMatrix::new_from_triplets(n, n, hr, hc, hv);
    let mut cones = Vec::new();
    if !eq.is_empty() {
        cones.push(SupportedConeT::ZeroConeT(eq.len()));
    }
    if !rows.is_empty() {
        cones.push(SupportedConeT::NonnegativeConeT(rows.len()));
    }
    let settings = DefaultSettingsBuilder::default().verbose(false).tol_feas(1e-10).tol_gap_abs(1e-10).tol_gap_rel(1e-10).build().unwrap();
    let mut solver = DefaultSolver::new(&p, qp.g.as_slice(), &a_mat, &b, &cones, settings).unwrap();
    solver.solve();
    assert!(matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved), "{:?}", solver.solution.status);
    solver.solution.x.clone()
}

fn seed() -> proptest::test_runner::RngSeed {
    use proptest::test_runner::RngSeed;
    match std::env::var("ESG_PROPTEST_SEED").ok().as_deref() {
        Some("random") => RngSeed::Random,
        Some(s) => s.parse().map_or(RngSeed::Random, RngSeed::Fixed),
        None => RngSeed::Fixed(20_261_215),
    }
}

fn cases() -> u32 {
    std::env::var("ESG_PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(48)
}

/// Objective and largest violation (constraints and bounds) of `x`, for failure messages.
fn assess(qp: &RandomQp, x: &[f64]) -> (f64, f64) {
    let mut q = qp.clone();
    let f = q.objective(x);
    let ax = &qp.a * DVector::from_column_slice(x);
    let mut worst: f64 = 0.0;
    for i in 0..ax.len() {
        worst = worst.max(qp.lower[i] - ax[i]).max(ax[i] - qp.upper[i]);
    }
    for (j, &xj) in x.iter().enumerate() {
        worst = worst.max(qp.xl[j] - xj).max(xj - qp.xu[j]);
    }
    (f, worst)
}

/// Whether `x` agrees with the reference `x_ref` (see the module documentation).
fn agrees(qp: &RandomQp, x: &[f64], x_ref: &[f64], relative: f64) -> bool {
    let ((f, violation), (f_ref, _)) = (assess(qp, x), assess(qp, x_ref));
    let df = relative * (1.0 + f_ref.abs());
    let distance = x.iter().zip(x_ref).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
    (f - f_ref).abs() <= df && violation <= 1e-8 && distance <= (2.0 * df / 0.5).sqrt() + 1e-9
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), rng_seed: seed(), ..ProptestConfig::default() })]

    #[test]
    fn one_sqp_iteration_from_a_feasible_start_is_the_qp_solution((qp, _start) in random_qp()) {
        let reference = clarabel_reference(&qp);
        let mut problem = qp.clone();
        let settings = SqpSettings::builder().hessian(HessianMode::Exact).tolerance(1e-7).qp(QP_SETTINGS).build().unwrap();
        let solution = SqpSolver::new(settings).solve(&mut problem, &qp.feasible).unwrap();
        prop_assert_eq!(solution.status, SqpStatus::Converged, "{:?}", solution);
        prop_assert_eq!(solution.iterations, 1, "{:?}", solution);
        let x = solution.optimal().unwrap().x;
        prop_assert!(
            agrees(&qp, x, &reference, 1e-9),
            "SQP {:?} (f, violation {:?}, residuals {:?}) vs Clarabel {:?} (f, violation {:?})",
            x,
            assess(&qp, x),
            solution.residuals,
            reference,
            assess(&qp, &reference)
        );
    }

    #[test]
    fn sqp_from_anywhere_converges_to_the_qp_solution((qp, start) in random_qp()) {
        let reference = clarabel_reference(&qp);
        let mut problem = qp.clone();
        let settings = SqpSettings::builder().hessian(HessianMode::Exact).tolerance(1e-9).qp(QP_SETTINGS).build().unwrap();
        let solution = SqpSolver::new(settings).solve(&mut problem, &start).unwrap();
        prop_assert_eq!(solution.status, SqpStatus::Converged, "{:?}", solution);
        prop_assert!(solution.iterations <= 10, "{:?}", solution);
        let x = solution.optimal().unwrap().x;
        prop_assert!(
            agrees(&qp, x, &reference, 1e-8),
            "SQP {:?} (f, violation {:?}, residuals {:?}) vs Clarabel {:?} (f, violation {:?})",
            x,
            assess(&qp, x),
            solution.residuals,
            reference,
            assess(&qp, &reference)
        );
    }
}
