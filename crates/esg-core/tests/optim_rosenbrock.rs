//! Rosenbrock's function f = (1 − x)² + 100(y − x²)² with the bound x ≤ ½ active at the optimum.
//!
//! Reference, by hand: for fixed x the minimum over y is at y = x² (f = (1 − x)²), which decreases
//! in x on x ≤ ½; so the constrained optimum is (½, ¼) with f = ¼, and the bound multiplier is
//! z = −∂f/∂x = 2(1 − x) + 400x(y − x²) = 1 (positive: the upper bound is active).
//!
//! Also here: an iteration limit ends with `IterationLimit`, never `Converged`, and its `optimal()` is
//! the typed error; and no function is ever evaluated outside the bounds (the method guarantees it
//! for every trial point, see `esg_core::optim::SqpSolver`).

use esg_core::error::{Error, NumericalMethod, SolverStatus};
use esg_core::optim::{HessianMode, Nlp, NlpDims, SqpSettings, SqpSolver, SqpStatus};

/// Rosenbrock with x ≤ ½ (and y ≤ 10, a bound that stays inactive), recording every point at which
/// the objective or the constraints are evaluated.
#[derive(Default)]
struct Rosenbrock {
    evaluated: Vec<[f64; 2]>,
}

impl Nlp for Rosenbrock {
    fn dims(&self) -> NlpDims {
        NlpDims { variables: 2, constraints: 0 }
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&[f64::NEG_INFINITY, -10.0]);
        upper.copy_from_slice(&[0.5, 10.0]);
    }
    fn constraint_bounds(&self, _lower: &mut [f64], _upper: &mut [f64]) {}
    fn objective(&mut self, x: &[f64]) -> f64 {
        self.evaluated.push([x[0], x[1]]);
        (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2)
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
        g[0] = -2.0 * (1.0 - x[0]) - 400.0 * x[0] * (x[1] - x[0] * x[0]);
        g[1] = 200.0 * (x[1] - x[0] * x[0]);
    }
    fn constraints(&mut self, _x: &[f64], _c: &mut [f64]) {}
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn jacobian_values(&mut self, _x: &[f64], _v: &mut [f64]) {}
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        Some(vec![(0, 0), (0, 1), (1, 1)])
    }
    fn hessian_values(&mut self, x: &[f64], _lambda: &[f64], v: &mut [f64]) {
        v[0] = 2.0 - 400.0 * (x[1] - x[0] * x[0]) + 800.0 * x[0] * x[0];
        v[1] = -400.0 * x[0];
        v[2] = 200.0;
    }
}

fn check_optimum(mode: HessianMode) -> usize {
    let mut problem = Rosenbrock::default();
    let settings = SqpSettings::builder().hessian(mode).tolerance(1e-8).max_iterations(200).build().unwrap();
    let solution = SqpSolver::new(settings).solve(&mut problem, &[-1.2, 1.0]).unwrap();
    assert_eq!(solution.status, SqpStatus::Converged, "{mode:?}: {solution:?}");
    let optimum = solution.optimal().unwrap();
    assert!((optimum.x[0] - 0.5).abs() < 1e-8, "{mode:?}: x = {:?}", optimum.x);
    assert!((optimum.x[1] - 0.25).abs() < 1e-6, "{mode:?}: x = {:?}", optimum.x);
    assert!((optimum.objective - 0.25).abs() < 1e-8, "{mode:?}: f = {}", optimum.objective);
    assert!((optimum.bound_multipliers[0] - 1.0).abs() < 1e-5, "{mode:?}: z = {:?}", optimum.bound_multipliers);
    assert!(optimum.bound_multipliers[1].abs() < 1e-6, "{mode:?}: z = {:?}", optimum.bound_multipliers);
    println!("rosenbrock {mode:?}: {} iterations, {:?}, counts {:?}", solution.iterations, solution.residuals, solution.counts);
    solution.iterations
}

#[test]
fn exact_hessian_finds_the_bound_constrained_optimum() {
    check_optimum(HessianMode::Exact);
}

#[test]
fn damped_bfgs_finds_the_bound_constrained_optimum() {
    check_optimum(HessianMode::DampedBfgs);
}

#[test]
fn iteration_limit_is_reported_as_such() {
    let mut problem = Rosenbrock::default();
    let settings = SqpSettings::builder().max_iterations(3).build().unwrap();
    let solution = SqpSolver::new(settings).solve(&mut problem, &[-1.2, 1.0]).unwrap();
    assert_eq!(solution.status, SqpStatus::IterationLimit);
    assert_eq!(solution.iterations, 3);
    match solution.optimal() {
        Err(Error::NotConverged { method: NumericalMethod::Sqp, status: SolverStatus::IterationLimit { iterations: 3 } }) => {}
        other => panic!("expected the iteration-limit error, got {other:?}"),
    }
    // The point is still there for diagnostics, under a name that says what it is.
    assert!(solution.last_iterate().x.iter().all(|v| v.is_finite()));
}

#[test]
fn every_evaluated_point_respects_the_bounds() {
    for mode in [HessianMode::Exact, HessianMode::DampedBfgs] {
        let mut problem = Rosenbrock::default();
        // Start outside the box: x₀ is projected onto it.
        let solution = SqpSolver::new(SqpSettings::builder().hessian(mode).build().unwrap()).solve(&mut problem, &[3.0, 20.0]).unwrap();
        assert_eq!(solution.status, SqpStatus::Converged, "{mode:?}");
        assert!(problem.evaluated.len() > 3);
        for p in &problem.evaluated {
            assert!(p[0] <= 0.5 && (-10.0..=10.0).contains(&p[1]), "{mode:?}: evaluated at {p:?}, outside the bounds");
        }
    }
}

/// The interior-point method: the same optimum and multipliers (the hand-derived reference above),
/// every evaluated point strictly inside the box, and its own iteration-limit error.
#[test]
fn interior_point_finds_the_bound_constrained_optimum_strictly_inside() {
    use esg_core::optim::{InteriorPointSettings, InteriorPointSolver};
    let mut problem = Rosenbrock::default();
    let settings = InteriorPointSettings::builder().tolerance(1e-8).build().unwrap();
    let solution = InteriorPointSolver::new(settings).solve(&mut problem, &[-1.2, 1.0]).unwrap();
    assert_eq!(solution.status, SqpStatus::Converged, "{solution:?}");
    let optimum = solution.optimal().unwrap();
    // x sits at the barrier's distance μ/z ≈ 10⁻⁹ below its active bound.
    assert!((optimum.x[0] - 0.5).abs() < 1e-8, "x = {:?}", optimum.x);
    assert!((optimum.x[1] - 0.25).abs() < 1e-6, "x = {:?}", optimum.x);
    assert!((optimum.objective - 0.25).abs() < 1e-8, "f = {}", optimum.objective);
    assert!((optimum.bound_multipliers[0] - 1.0).abs() < 1e-5, "z = {:?}", optimum.bound_multipliers);
    assert!(optimum.bound_multipliers[1].abs() < 1e-6, "z = {:?}", optimum.bound_multipliers);
    for p in &problem.evaluated {
        assert!(p[0] < 0.5 && p[1] > -10.0 && p[1] < 10.0, "evaluated at {p:?}, not strictly inside the bounds");
    }
    println!("rosenbrock interior point: {} iterations, {:?}, counts {:?}", solution.iterations, solution.residuals, solution.counts);

    let limited = InteriorPointSettings::builder().max_iterations(3).build().unwrap();
    let solution = InteriorPointSolver::new(limited).solve(&mut Rosenbrock::default(), &[-1.2, 1.0]).unwrap();
    assert_eq!((solution.status, solution.iterations), (SqpStatus::IterationLimit, 3));
    match solution.optimal() {
        Err(Error::NotConverged { method: NumericalMethod::InteriorPoint, status: SolverStatus::IterationLimit { iterations: 3 } }) => {}
        other => panic!("expected the interior-point iteration-limit error, got {other:?}"),
    }
}
