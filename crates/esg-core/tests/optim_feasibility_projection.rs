//! The SQP's feasibility projection (`SqpSettingsBuilder::feasibility_projection`, step 1b of
//! `optim::sqp`), on a problem with an analytic optimum and a deliberately linear rate.
//!
//! min x + y s.t. x² + y² = 2: by Lagrange, (1, 1) + λ(2x, 2y) = 0 on the circle gives the
//! minimizer x* = (−1, −1), λ* = ½, and the Hessian of the Lagrangian 2λ*I = I. The problem's
//! Hessian is reported `stiffness` times too large, so an SQP step on the circle's tangent corrects
//! only 1/`stiffness` of the error: the iteration converges linearly with the rate 1 − 1/stiffness,
//! the way the verifier's convexified model does (design notes §4), and every full step p leaves the
//! violation ½pᵀ∇²c p = ‖p‖². With a tight feasibility tolerance the iterates then meet the
//! stationarity tolerance long before the feasibility one; the projection ends the solve there, at a
//! point that meets every tolerance (a projected point that does not is refused).
//! Checked against the analytic minimizer: on the tangent the stationarity residual is the distance
//! to x* times the true curvature 1, so a residual below `tol` leaves x within about `tol` of x*.

use esg_core::optim::{HessianMode, Nlp, NlpDims, SqpSettings, SqpSolver, SqpStatus};

struct StiffCircle {
    stiffness: f64,
}

impl Nlp for StiffCircle {
    fn dims(&self) -> NlpDims {
        NlpDims { variables: 2, constraints: 1 }
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower[0] = 2.0;
        upper[0] = 2.0;
    }
    fn objective(&mut self, x: &[f64]) -> f64 {
        x[0] + x[1]
    }
    fn gradient(&mut self, _x: &[f64], g: &mut [f64]) {
        g.fill(1.0);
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
        // The true Hessian 2λI, too stiff by the factor (a positive definite but wrong model).
        v[0] = self.stiffness * 2.0 * lambda[0].max(0.05);
        v[1] = v[0];
    }
}

/// Solves from a point on the circle, 60° from the minimizer, with the multiplier's true value.
fn solve(projection: bool, tol_stationarity: f64, tol_feasibility: f64) -> esg_core::optim::SqpSolution {
    let settings = SqpSettings::builder()
        .hessian(HessianMode::Exact)
        .tol_stationarity(tol_stationarity)
        .tol_feasibility(tol_feasibility)
        .tol_complementarity(tol_feasibility)
        .feasibility_projection(projection)
        .max_iterations(2000)
        .build()
        .unwrap();
    let angle = 225f64.to_radians() + 60f64.to_radians();
    let x0 = [2f64.sqrt() * angle.cos(), 2f64.sqrt() * angle.sin()];
    SqpSolver::new(settings).solve_warm(&mut StiffCircle { stiffness: 4.0 }, &x0, Some((&[0.5], &[0.0, 0.0]))).unwrap()
}

fn distance_to_minimizer(solution: &esg_core::optim::SqpSolution) -> f64 {
    let x = &solution.optimal().unwrap().x;
    ((x[0] + 1.0).powi(2) + (x[1] + 1.0).powi(2)).sqrt()
}

#[test]
fn the_projection_ends_a_linearly_convergent_solve_where_it_meets_the_tolerances() {
    let (tol_s, tol_f) = (1e-4, 1e-12);
    let with = solve(true, tol_s, tol_f);
    let without = solve(false, tol_s, tol_f);
    for (name, s) in [("with", &with), ("without", &without)] {
        assert_eq!(s.status, SqpStatus::Converged, "{name}: {s:?}");
        assert!(s.residuals.feasibility <= tol_f && s.residuals.stationarity <= tol_s, "{name}: {:?}", s.residuals);
        let x = &s.optimal().unwrap().x;
        assert!((x[0] * x[0] + x[1] * x[1] - 2.0).abs() <= tol_f, "{name}: not on the circle: {x:?}");
        // Within a few stationarity tolerances of the analytic minimizer (the residual is the
        // distance times the curvature 1; the scaled residual's s_d is 1 here).
        assert!(distance_to_minimizer(s) <= 3.0 * tol_s, "{name}: {x:?} is {:.1e} from (−1, −1)", distance_to_minimizer(s));
    }
    assert!(with.counts.feasibility_projections >= 1, "{:?}", with.counts);
    assert_eq!(without.counts.feasibility_projections, 0);
    // The linear rate 3/4 takes the steps from 1 to ~10⁻⁶ (violation ‖p‖² ≤ 10⁻¹²) without the
    // projection, to the stationarity tolerance 10⁻⁴ with it.
    assert!(
        with.iterations + 10 <= without.iterations,
        "{} iterations with the projection, {} without",
        with.iterations,
        without.iterations
    );
    println!(
        "stiff circle: {} iterations ({} projections) with, {} without; distances {:.1e}, {:.1e}",
        with.iterations,
        with.counts.feasibility_projections,
        without.iterations,
        distance_to_minimizer(&with),
        distance_to_minimizer(&without)
    );
}

#[test]
fn a_projection_that_misses_the_tolerances_does_not_end_the_solve() {
    // A feasibility tolerance below what one Newton step on the circle reaches from the violation
    // of the first iterates (‖q‖² with ‖q‖ ~ 10⁻³ is 10⁻⁶ ≫ 10⁻¹⁵): the early projections are
    // refused, the solve goes on from the unprojected iterate and still converges to the minimizer.
    let s = solve(true, 1e-2, 1e-15);
    assert_eq!(s.status, SqpStatus::Converged, "{s:?}");
    assert!(distance_to_minimizer(&s) <= 3e-2);
    // One QP per regular iteration (no second-order corrections or retries on this problem) and one
    // per projection tried: more projections were tried than taken.
    let c = s.counts;
    assert_eq!(c.second_order_corrections + c.elastic_iterations, 0, "{c:?}");
    let regular = s.iterations as u64 - c.feasibility_projections;
    assert!(c.qp_solves - regular > c.feasibility_projections, "no projection was refused: {c:?}");
}
