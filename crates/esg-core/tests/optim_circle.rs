//! Nonlinear equality constraints with analytic optima.
//!
//! 1. min x + y s.t. x² + y² = 2: by Lagrange, (1, 1) + λ(2x, 2y) = 0 on the circle gives the
//!    minimizer (−1, −1), f = −2, λ = ½.
//! 2. Nocedal & Wright, 2nd ed., Example 15.4 (the Maratos example): min 2(x₁² + x₂² − 1) − x₁ s.t.
//!    x₁² + x₂² = 1, minimizer (1, 0) with (in the sign convention L = f + λc) λ = −3/2. Near the
//!    solution the full SQP step increases the ℓ1 merit function (the Maratos effect); the
//!    second-order correction lets it be taken. Checked: it converges from a point on the circle
//!    (N&W's starting point is x = (cos θ, sin θ) near the solution) and the full steps are accepted
//!    through the correction.

use esg_core::optim::{HessianMode, Nlp, NlpDims, SqpSettings, SqpSolver, SqpStatus};

/// min a·f₁ + b·f₂ on the circle x² + y² = r², where the objective is `objective(x)`.
struct OnCircle {
    radius2: f64,
    maratos: bool,
}

impl Nlp for OnCircle {
    fn dims(&self) -> NlpDims {
        NlpDims { variables: 2, constraints: 1 }
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower[0] = self.radius2;
        upper[0] = self.radius2;
    }
    fn objective(&mut self, x: &[f64]) -> f64 {
        if self.maratos {
            2.0 * (x[0] * x[0] + x[1] * x[1] - 1.0) - x[0]
        } else {
            x[0] + x[1]
        }
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
        if self.maratos {
            g[0] = 4.0 * x[0] - 1.0;
            g[1] = 4.0 * x[1];
        } else {
            g.fill(1.0);
        }
    }
    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        c[0] = x[0] * x[0] + x[1] * x[1];
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (0, 1)]
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) {
        v[0] = 2.0 * x[0];
        v[1] = 2.0 * x[1];
    }
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        Some(vec![(0, 0), (1, 1)])
    }
    fn hessian_values(&mut self, _x: &[f64], lambda: &[f64], v: &mut [f64]) {
        let f = if self.maratos { 4.0 } else { 0.0 };
        v[0] = f + 2.0 * lambda[0];
        v[1] = f + 2.0 * lambda[0];
    }
}

#[test]
fn linear_objective_on_a_circle() {
    for mode in [HessianMode::Exact, HessianMode::DampedBfgs] {
        let mut problem = OnCircle { radius2: 2.0, maratos: false };
        let settings = SqpSettings::builder().hessian(mode).tolerance(1e-9).build().unwrap();
        let solution = SqpSolver::new(settings).solve(&mut problem, &[-2.0, 0.5]).unwrap();
        assert_eq!(solution.status, SqpStatus::Converged, "{mode:?}: {solution:?}");
        let o = solution.optimal().unwrap();
        assert!((o.x[0] + 1.0).abs() < 1e-8 && (o.x[1] + 1.0).abs() < 1e-8, "{mode:?}: {:?}", o.x);
        assert!((o.objective + 2.0).abs() < 1e-8);
        assert!((o.constraint_multipliers[0] - 0.5).abs() < 1e-7, "{mode:?}: λ = {:?}", o.constraint_multipliers);
        println!("circle {mode:?}: {} iterations, {:?}", solution.iterations, solution.residuals);
    }
}

#[test]
fn maratos_example_converges_with_the_second_order_correction() {
    let theta: f64 = 0.3;
    let x0 = [theta.cos(), theta.sin()];
    let mut problem = OnCircle { radius2: 1.0, maratos: true };
    let settings = SqpSettings::builder().hessian(HessianMode::Exact).tolerance(1e-10).build().unwrap();
    let solution = SqpSolver::new(settings).solve_warm(&mut problem, &x0, Some((&[-1.5], &[0.0, 0.0]))).unwrap();
    assert_eq!(solution.status, SqpStatus::Converged, "{solution:?}");
    let o = solution.optimal().unwrap();
    assert!((o.x[0] - 1.0).abs() < 1e-9 && o.x[1].abs() < 1e-9, "{:?}", o.x);
    assert!((o.constraint_multipliers[0] + 1.5).abs() < 1e-8, "λ = {:?}", o.constraint_multipliers);
    assert!(solution.counts.second_order_corrections > 0, "the Maratos effect should have needed a correction: {:?}", solution.counts);
    // Without the correction the method still converges, through shorter steps.
    let plain = SqpSettings::builder().hessian(HessianMode::Exact).tolerance(1e-10).second_order_correction(false).build().unwrap();
    let without = SqpSolver::new(plain).solve_warm(&mut problem, &x0, Some((&[-1.5], &[0.0, 0.0]))).unwrap();
    println!(
        "Maratos: {} iterations with SOC ({} corrections, {} function evaluations), {} without ({:?}, {} function evaluations)",
        solution.iterations,
        solution.counts.second_order_corrections,
        solution.counts.function_evaluations,
        without.iterations,
        without.status,
        without.counts.function_evaluations
    );
}
