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
//! 3. The SQP's feasibility projection (`SqpSettingsBuilder::feasibility_projection`, step 1b of
//!    `optim::sqp`) on problem 1 with its Hessian 2λ*I = I reported `hessian_scale` = 4 times too
//!    large: an SQP step on the circle's tangent then corrects only a quarter of the error, a linear
//!    rate of ¾ as with the verifier's convexified model (design notes §4), and every full step p
//!    leaves the violation ½pᵀ∇²c p = ‖p‖². With a tight feasibility tolerance the iterates meet the
//!    stationarity tolerance long before the feasibility one; the projection ends the solve there,
//!    at a point that meets every tolerance (a projected point that does not is refused). Checked
//!    against the analytic minimizer: on the tangent the stationarity residual is the distance to x*
//!    times the true curvature 1, so a residual below `tol` leaves x within about `tol` of x*.

use esg_core::optim::{HessianMode, Nlp, NlpDims, SqpSettings, SqpSolution, SqpSolver, SqpStatus};

/// min a·f₁ + b·f₂ on the circle x² + y² = r², where the objective is `objective(x)`.
struct OnCircle {
    radius2: f64,
    maratos: bool,
    /// The factor on the reported Hessian of the Lagrangian (1: the exact one).
    hessian_scale: f64,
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
        v[0] = self.hessian_scale * (f + 2.0 * lambda[0]);
        v[1] = v[0];
    }
}

#[test]
fn linear_objective_on_a_circle() {
    for mode in [HessianMode::Exact, HessianMode::DampedBfgs] {
        let mut problem = OnCircle { radius2: 2.0, maratos: false, hessian_scale: 1.0 };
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
    let mut problem = OnCircle { radius2: 1.0, maratos: true, hessian_scale: 1.0 };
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

/// Problem 3 from a point on the circle, 60° from the minimizer, with the multiplier's true value.
fn solve_stiff(projection: bool, tol_stationarity: f64, tol_feasibility: f64) -> SqpSolution {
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
    let mut problem = OnCircle { radius2: 2.0, maratos: false, hessian_scale: 4.0 };
    SqpSolver::new(settings).solve_warm(&mut problem, &x0, Some((&[0.5], &[0.0, 0.0]))).unwrap()
}

fn distance_to_minimizer(solution: &SqpSolution) -> f64 {
    let x = &solution.optimal().unwrap().x;
    ((x[0] + 1.0).powi(2) + (x[1] + 1.0).powi(2)).sqrt()
}

#[test]
fn the_projection_ends_a_linearly_convergent_solve_where_it_meets_the_tolerances() {
    let (tol_s, tol_f) = (1e-4, 1e-12);
    let with = solve_stiff(true, tol_s, tol_f);
    let without = solve_stiff(false, tol_s, tol_f);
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
    let s = solve_stiff(true, 1e-2, 1e-15);
    assert_eq!(s.status, SqpStatus::Converged, "{s:?}");
    assert!(distance_to_minimizer(&s) <= 3e-2);
    // One QP per regular iteration (no second-order corrections or retries on this problem) and one
    // per projection tried: more projections were tried than taken.
    let c = s.counts;
    assert_eq!(c.second_order_corrections + c.elastic_iterations, 0, "{c:?}");
    let regular = s.iterations as u64 - c.feasibility_projections;
    assert!(c.qp_solves - regular > c.feasibility_projections, "no projection was refused: {c:?}");
}
