//! Deliberately infeasible programs end with `SqpStatus::LocallyInfeasible`, and `optimal()` is the
//! typed error — never a point.
//!
//! 1. Linear: x + y ≥ 3 and x + y ≤ 1 (inconsistent at every point; every QP is infeasible).
//! 2. Nonlinear with a bound: x² + y² ≤ 1 and x ≥ 2. The violation max(x² + y² − 1, 0) over x ≥ 2 is
//!    smallest, 3, at (2, 0), a stationary point of the violation (reference by hand).
//! 3. Nonlinear equalities: x² + y² = 1 and x² + y² = 4 (two circles that do not meet).

use esg_core::error::{Error, NumericalMethod, SolverStatus};
use esg_core::optim::{HessianMode, Nlp, NlpDims, SqpSettings, SqpSolver, SqpStatus};

/// Two constraints on (x, y), objective x² + y² (so that the QPs are strictly convex).
struct Infeasible {
    kind: usize,
}

impl Nlp for Infeasible {
    fn dims(&self) -> NlpDims {
        NlpDims { variables: 2, constraints: if self.kind == 1 { 1 } else { 2 } }
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
        if self.kind == 1 {
            lower[0] = 2.0;
        }
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        match self.kind {
            0 => {
                lower.copy_from_slice(&[3.0, f64::NEG_INFINITY]);
                upper.copy_from_slice(&[f64::INFINITY, 1.0]);
            }
            1 => {
                lower[0] = f64::NEG_INFINITY;
                upper[0] = 1.0;
            }
            _ => {
                lower.copy_from_slice(&[1.0, 4.0]);
                upper.copy_from_slice(&[1.0, 4.0]);
            }
        }
    }
    fn objective(&mut self, x: &[f64]) -> f64 {
        x[0] * x[0] + x[1] * x[1]
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
        g[0] = 2.0 * x[0];
        g[1] = 2.0 * x[1];
    }
    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        match self.kind {
            0 => c.fill(x[0] + x[1]),
            _ => c.fill(x[0] * x[0] + x[1] * x[1]),
        }
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..self.dims().constraints).flat_map(|i| [(i, 0), (i, 1)]).collect()
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) {
        for (k, value) in v.iter_mut().enumerate() {
            *value = if self.kind == 0 { 1.0 } else { 2.0 * x[k % 2] };
        }
    }
    // For the interior-point method (the SQP runs below use damped BFGS): the Lagrangian's Hessian
    // is (2 + 2 Σ λᵢ [nonlinear rows]) I.
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        Some(vec![(0, 0), (1, 1)])
    }
    fn hessian_values(&mut self, _x: &[f64], lambda: &[f64], v: &mut [f64]) {
        let curvature = if self.kind == 0 { 0.0 } else { lambda.iter().sum::<f64>() };
        v.fill(2.0 + 2.0 * curvature);
    }
}

fn check(kind: usize, x0: &[f64]) -> esg_core::optim::SqpSolution {
    let mut problem = Infeasible { kind };
    let settings = SqpSettings::builder().hessian(HessianMode::DampedBfgs).build().unwrap();
    let solution = SqpSolver::new(settings).solve(&mut problem, x0).unwrap();
    assert_eq!(solution.status, SqpStatus::LocallyInfeasible, "problem {kind}: {solution:?}");
    assert!(matches!(
        solution.optimal(),
        Err(Error::NotConverged { method: NumericalMethod::Sqp, status: SolverStatus::LocallyInfeasible })
    ));
    println!(
        "infeasible {kind}: {} iterations, violation {:.6}, point {:?}, counts {:?}",
        solution.iterations,
        solution.residuals.feasibility,
        solution.last_iterate().x,
        solution.counts
    );
    solution
}

#[test]
fn inconsistent_linear_constraints() {
    let s = check(0, &[0.3, -2.0]);
    // Every point with 1 ≤ x + y ≤ 3 minimizes the ℓ1 violation (2); the largest single violation
    // there is between 1 and 2.
    let x = s.last_iterate().x;
    assert!((1.0 - 1e-9..=3.0 + 1e-9).contains(&(x[0] + x[1])), "stopped at {x:?}");
    assert!((1.0 - 1e-9..=2.0 + 1e-9).contains(&s.residuals.feasibility));
}

#[test]
fn disk_left_of_a_bound() {
    let s = check(1, &[3.0, 1.0]);
    let x = s.last_iterate().x;
    assert!((x[0] - 2.0).abs() < 1e-6 && x[1].abs() < 1e-3, "stopped at {x:?}, expected near the stationary point (2, 0)");
    assert!((s.residuals.feasibility - 3.0).abs() < 1e-3);
}

#[test]
fn two_circles_that_do_not_meet() {
    check(2, &[0.5, 2.0]);
}

/// The interior-point method on the same three programs: `LocallyInfeasible` with its own method in
/// the error, at the stationary points of the violation found above.
#[test]
fn interior_point_reports_infeasibility() {
    use esg_core::optim::{InteriorPointSettings, InteriorPointSolver};
    for (kind, x0) in [(0, [0.3, -2.0]), (1, [3.0, 1.0]), (2, [0.5, 2.0])] {
        let mut problem = Infeasible { kind };
        let solution = InteriorPointSolver::new(InteriorPointSettings::default()).solve(&mut problem, &x0).unwrap();
        assert_eq!(solution.status, SqpStatus::LocallyInfeasible, "problem {kind}: {solution:?}");
        assert!(matches!(
            solution.optimal(),
            Err(Error::NotConverged { method: NumericalMethod::InteriorPoint, status: SolverStatus::LocallyInfeasible })
        ));
        let x = solution.last_iterate().x;
        match kind {
            0 => assert!((1.0 - 1e-6..=3.0 + 1e-6).contains(&(x[0] + x[1])), "stopped at {x:?}"),
            1 => assert!((x[0] - 2.0).abs() < 1e-3 && x[1].abs() < 1e-2, "stopped at {x:?}, expected near (2, 0)"),
            _ => {}
        }
        println!("infeasible {kind}, interior point: {} iterations, point {x:?}", solution.iterations);
    }
}
