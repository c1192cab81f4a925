//! The globalization matters: from far away the full-step (local) SQP method diverges while the line
//! search on the ℓ1 merit function converges.
//!
//! min √(1 + x²) + √(1 + y²) s.t. x + y = 2, optimum (1, 1) by symmetry and convexity (reference
//! by hand). On the constraint, x = 1 + t, y = 1 − t, and the objective's curvature decays like
//! 1/|t|³, so Newton's step from |t| ≫ 1 overshoots to |t| of order t³ (the same mechanism that makes
//! Newton's method on √(1 + x²) diverge from |x| > 1, x ↦ −x³). From (6, −4) the full-step
//! iterates reach |x| ≈ 1e6 within 50 iterations; the line search converges in a handful.

use esg_core::optim::{Globalization, HessianMode, Nlp, NlpDims, SqpSettings, SqpSolver, SqpStatus};

struct Hyperbolic;

impl Nlp for Hyperbolic {
    fn dims(&self) -> NlpDims {
        NlpDims { variables: 2, constraints: 1 }
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower[0] = 2.0;
        upper[0] = 2.0;
    }
    fn objective(&mut self, x: &[f64]) -> f64 {
        x.iter().map(|v| (1.0 + v * v).sqrt()).sum()
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
        for (gi, v) in g.iter_mut().zip(x) {
            *gi = v / (1.0 + v * v).sqrt();
        }
    }
    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        c[0] = x[0] + x[1];
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (0, 1)]
    }
    fn jacobian_values(&mut self, _x: &[f64], v: &mut [f64]) {
        v.fill(1.0);
    }
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        Some(vec![(0, 0), (1, 1)])
    }
    fn hessian_values(&mut self, x: &[f64], _lambda: &[f64], v: &mut [f64]) {
        for (vi, xi) in v.iter_mut().zip(x) {
            *vi = (1.0 + xi * xi).powf(-1.5);
        }
    }
}

const START: [f64; 2] = [6.0, -4.0];

#[test]
fn full_steps_diverge_from_far_away() {
    let settings =
        SqpSettings::builder().hessian(HessianMode::Exact).globalization(Globalization::FullStep).max_iterations(50).build().unwrap();
    let solution = SqpSolver::new(settings).solve(&mut Hyperbolic, &START).unwrap();
    assert_ne!(solution.status, SqpStatus::Converged, "{solution:?}");
    assert!(solution.optimal().is_err());
    let x = solution.last_iterate().x;
    println!("full steps: {:?} after {} iterations at {x:?}", solution.status, solution.iterations);
    // The iterates run away (the floor δ = 1e-8 on the convexified Hessian's eigenvalues caps one
    // step at about |∇f|/δ, so they grow without overflowing within the iteration limit).
    assert!(matches!(solution.status, SqpStatus::Diverged | SqpStatus::IterationLimit), "{solution:?}");
    assert!(x[0].abs() > 1e5, "{solution:?}");
}

#[test]
fn line_search_converges_from_far_away() {
    let settings = SqpSettings::builder().hessian(HessianMode::Exact).tolerance(1e-9).build().unwrap();
    let solution = SqpSolver::new(settings).solve(&mut Hyperbolic, &START).unwrap();
    assert_eq!(solution.status, SqpStatus::Converged, "{solution:?}");
    let o = solution.optimal().unwrap();
    assert!((o.x[0] - 1.0).abs() < 1e-8 && (o.x[1] - 1.0).abs() < 1e-8, "{:?}", o.x);
    println!("line search: {} iterations, {:?}, counts {:?}", solution.iterations, solution.residuals, solution.counts);
}

#[test]
fn full_steps_converge_from_close() {
    // The local method is fine near the solution: the difference above is the globalization's.
    let settings =
        SqpSettings::builder().hessian(HessianMode::Exact).globalization(Globalization::FullStep).tolerance(1e-9).build().unwrap();
    let solution = SqpSolver::new(settings).solve(&mut Hyperbolic, &[1.3, 0.7]).unwrap();
    assert_eq!(solution.status, SqpStatus::Converged, "{solution:?}");
}
