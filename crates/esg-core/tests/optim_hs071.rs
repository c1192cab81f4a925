//! Hock–Schittkowski problem 71 (W. Hock, K. Schittkowski, *Test Examples for Nonlinear Programming
//! Codes*, Lecture Notes in Economics and Mathematical Systems 187, Springer 1981, problem 71; also
//! the example of IPOPT's tutorial):
//!
//! ```text
//!   minimize    x₁x₄(x₁ + x₂ + x₃) + x₃
//!   subject to  x₁x₂x₃x₄ ≥ 25,   x₁² + x₂² + x₃² + x₄² = 40,   1 ≤ xᵢ ≤ 5,   x₀ = (1, 5, 5, 1)
//! ```
//!
//! with the known optimum f* = 17.0140173 at x* = (1, 4.743, 3.82115, 1.37941) (to the digits the
//! literature quotes; each is checked to half a unit of its last digit); both constraints and the
//! bound x₁ ≥ 1 are active there.

use esg_core::optim::{HessianMode, Nlp, NlpDims, SqpSettings, SqpSolver, SqpStatus};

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
        g[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
        g[1] = x[0] * x[3];
        g[2] = x[0] * x[3] + 1.0;
        g[3] = x[0] * (x[0] + x[1] + x[2]);
    }
    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        c[0] = x[0] * x[1] * x[2] * x[3];
        c[1] = x.iter().map(|v| v * v).sum();
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..2).flat_map(|i| (0..4).map(move |j| (i, j))).collect()
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) {
        v[0] = x[1] * x[2] * x[3];
        v[1] = x[0] * x[2] * x[3];
        v[2] = x[0] * x[1] * x[3];
        v[3] = x[0] * x[1] * x[2];
        for j in 0..4 {
            v[4 + j] = 2.0 * x[j];
        }
    }
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        // Lower triangle, as in IPOPT's example (one triangle either way).
        Some((0..4).flat_map(|i| (0..=i).map(move |j| (i, j))).collect())
    }
    fn hessian_values(&mut self, x: &[f64], lambda: &[f64], v: &mut [f64]) {
        let (l0, l1) = (lambda[0], lambda[1]);
        // Order: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (3,2) (3,3).
        v[0] = 2.0 * x[3] + 2.0 * l1;
        v[1] = x[3] + l0 * x[2] * x[3];
        v[2] = 2.0 * l1;
        v[3] = x[3] + l0 * x[1] * x[3];
        v[4] = l0 * x[0] * x[3];
        v[5] = 2.0 * l1;
        v[6] = 2.0 * x[0] + x[1] + x[2] + l0 * x[1] * x[2];
        v[7] = x[0] + l0 * x[0] * x[2];
        v[8] = x[0] + l0 * x[0] * x[1];
        v[9] = 2.0 * l1;
    }
}

/// x* and half a unit of the last quoted digit of each entry.
const X_STAR: [(f64, f64); 4] = [(1.0, 1e-9), (4.743, 5e-4), (3.82115, 5e-6), (1.37941, 5e-6)];
const F_STAR: f64 = 17.0140173;

fn check(mode: HessianMode) {
    let settings = SqpSettings::builder().hessian(mode).tolerance(1e-8).build().unwrap();
    let solution = SqpSolver::new(settings).solve(&mut Hs071, &[1.0, 5.0, 5.0, 1.0]).unwrap();
    assert_eq!(solution.status, SqpStatus::Converged, "{mode:?}: {solution:?}");
    let optimum = solution.optimal().unwrap();
    assert!((optimum.objective - F_STAR).abs() < 5e-8, "{mode:?}: f = {}", optimum.objective);
    for (j, (x, half_digit)) in X_STAR.iter().enumerate() {
        assert!((optimum.x[j] - x).abs() < *half_digit, "{mode:?}: x = {:?}", optimum.x);
    }
    // Active: the product constraint at its lower bound (λ ≤ 0), x₁ at its lower bound (z ≤ 0).
    assert!(optimum.constraint_multipliers[0] < 0.0 && optimum.bound_multipliers[0] < 0.0, "{mode:?}: {optimum:?}");
    println!(
        "HS071 {mode:?}: {} iterations, f = {:.9}, λ = {:?}, {:?}, counts {:?}",
        solution.iterations, optimum.objective, optimum.constraint_multipliers, solution.residuals, solution.counts
    );
}

#[test]
fn hs071_exact_hessian() {
    check(HessianMode::Exact);
}

#[test]
fn hs071_damped_bfgs() {
    check(HessianMode::DampedBfgs);
}

/// The interior-point method on the same problem (it needs the exact Hessian, which HS071 gives):
/// the same optimum and active set, reached strictly inside the bounds.
#[test]
fn hs071_interior_point() {
    use esg_core::optim::{InteriorPointSettings, InteriorPointSolver};
    let settings = InteriorPointSettings::builder().tolerance(1e-8).build().unwrap();
    let solution = InteriorPointSolver::new(settings).solve(&mut Hs071, &[1.0, 5.0, 5.0, 1.0]).unwrap();
    assert_eq!(solution.status, SqpStatus::Converged, "{solution:?}");
    let optimum = solution.optimal().unwrap();
    assert!((optimum.objective - F_STAR).abs() < 5e-8, "f = {}", optimum.objective);
    // x₁ sits at the barrier's distance μ/z ≈ 2·10⁻⁹ from its active bound, not on it.
    for (j, (x, half_digit)) in X_STAR.iter().enumerate() {
        assert!((optimum.x[j] - x).abs() < half_digit.max(1e-8), "x = {:?}", optimum.x);
    }
    assert!(optimum.x.iter().all(|&x| x > 1.0 && x < 5.0), "strictly interior: {:?}", optimum.x);
    assert!(optimum.constraint_multipliers[0] < 0.0 && optimum.bound_multipliers[0] < 0.0, "{optimum:?}");
    println!(
        "HS071 interior point: {} iterations, f = {:.9}, {:?}, counts {:?}",
        solution.iterations, optimum.objective, solution.residuals, solution.counts
    );
}
