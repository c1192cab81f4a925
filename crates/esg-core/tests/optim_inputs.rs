//! A malformed problem is an `Err` naming what is wrong (never a panic, never a status), and the
//! settings builder refuses bad values. A problem whose functions return non-finite values at some
//! trial points is solved by rejecting those points.

use esg_core::error::Error;
use esg_core::optim::{HessianMode, Nlp, NlpDims, SqpSettings, SqpSolver, SqpStatus};

/// min (x − 2)² + (y − 1)² s.t. x + y ≤ 2 (optimum (1.5, 0.5)), with knobs that break it.
#[derive(Clone, Default)]
struct Knobs {
    swapped_bounds: bool,
    jacobian_out_of_range: bool,
    nan_bound: bool,
    /// The objective is NaN where x > 1.7 (a domain the solver must back off from).
    nan_beyond: bool,
    blocks: Option<Vec<std::ops::Range<usize>>>,
    with_hessian: bool,
    nan_returned: usize,
}

impl Nlp for Knobs {
    fn dims(&self) -> NlpDims {
        NlpDims { variables: 2, constraints: 1 }
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&[-10.0, -10.0]);
        upper.copy_from_slice(&[10.0, 10.0]);
        if self.swapped_bounds {
            lower[1] = 11.0;
        }
        if self.nan_bound {
            upper[0] = f64::NAN;
        }
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower[0] = f64::NEG_INFINITY;
        upper[0] = 2.0;
    }
    fn objective(&mut self, x: &[f64]) -> f64 {
        if self.nan_beyond && x[0] > 1.7 {
            self.nan_returned += 1;
            return f64::NAN;
        }
        (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2)
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
        g[0] = 2.0 * (x[0] - 2.0);
        g[1] = 2.0 * (x[1] - 1.0);
    }
    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        c[0] = x[0] + x[1];
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        if self.jacobian_out_of_range {
            vec![(0, 0), (1, 1)]
        } else {
            vec![(0, 0), (0, 1)]
        }
    }
    fn jacobian_values(&mut self, _x: &[f64], v: &mut [f64]) {
        v.fill(1.0);
    }
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        self.with_hessian.then(|| vec![(0, 0), (1, 1)])
    }
    fn hessian_values(&mut self, _x: &[f64], _lambda: &[f64], v: &mut [f64]) {
        v.fill(2.0);
    }
    fn hessian_blocks(&self) -> Option<Vec<std::ops::Range<usize>>> {
        self.blocks.clone()
    }
}

fn solve(problem: &mut Knobs, x0: &[f64]) -> esg_core::Result<esg_core::optim::SqpSolution> {
    SqpSolver::new(SqpSettings::default()).solve(problem, x0)
}

#[test]
fn malformed_problems_are_errors() {
    assert!(matches!(solve(&mut Knobs::default(), &[0.0]), Err(Error::WrongLength { expected: 2, got: 1, .. })));
    assert!(matches!(solve(&mut Knobs::default(), &[0.0, f64::NAN]), Err(Error::NotFinite { .. })));
    assert!(matches!(solve(&mut Knobs { swapped_bounds: true, ..Knobs::default() }, &[0.0, 0.0]), Err(Error::OutOfRange { .. })));
    assert!(matches!(solve(&mut Knobs { nan_bound: true, ..Knobs::default() }, &[0.0, 0.0]), Err(Error::NotFinite { .. })));
    assert!(matches!(solve(&mut Knobs { jacobian_out_of_range: true, ..Knobs::default() }, &[0.0, 0.0]), Err(Error::OutOfRange { .. })));
    // Blocks with a gap, blocks past n.
    let one_short: Vec<std::ops::Range<usize>> = std::iter::once(0..1).collect();
    for blocks in [one_short, vec![0..1, 1..3], vec![1..2, 0..1]] {
        let mut p = Knobs { blocks: Some(blocks.clone()), ..Knobs::default() };
        assert!(matches!(solve(&mut p, &[0.0, 0.0]), Err(Error::OutOfRange { .. })), "{blocks:?}");
    }
    // The objective is NaN at the initial point.
    let mut p = Knobs { nan_beyond: true, ..Knobs::default() };
    assert!(matches!(solve(&mut p, &[5.0, 0.0]), Err(Error::NotFinite { .. })));
    // The exact Hessian of a problem that has none.
    let settings = SqpSettings::builder().hessian(HessianMode::Exact).build().unwrap();
    assert!(matches!(SqpSolver::new(settings).solve(&mut Knobs::default(), &[0.0, 0.0]), Err(Error::OutOfRange { .. })));
    // Initial multipliers of the wrong length.
    let r = SqpSolver::new(SqpSettings::default()).solve_warm(&mut Knobs::default(), &[0.0, 0.0], Some((&[0.0, 0.0], &[0.0, 0.0])));
    assert!(matches!(r, Err(Error::WrongLength { .. })));
}

#[test]
fn bad_settings_are_refused() {
    let b = SqpSettings::builder;
    assert!(b().tolerance(0.0).build().is_err());
    assert!(b().tolerance(f64::NAN).build().is_err());
    assert!(b().max_iterations(0).build().is_err());
    assert!(b().armijo(0.5).build().is_err());
    assert!(b().backtrack(1.0).build().is_err());
    assert!(b().min_step(0.0).build().is_err());
    assert!(b().penalty(2.0, 1.0).build().is_err());
    assert!(b().time_limit(-1.0).build().is_err());
    assert!(b().min_curvature(0.0).build().is_err());
    assert!(b().build().is_ok());
}

#[test]
fn non_finite_trial_points_are_rejected() {
    // Damped BFGS starts from B = I: the first QP step from (−8, 9.5) goes to the projection of
    // x₀ − ∇f onto the feasible set, clipped to the box, x = 10, where the objective is NaN.
    let mut p = Knobs { nan_beyond: true, ..Knobs::default() };
    let solution = solve(&mut p, &[-8.0, 9.5]).unwrap();
    assert_eq!(solution.status, SqpStatus::Converged, "{solution:?}");
    assert!(p.nan_returned > 0, "the test should have made the solver meet NaN");
    let o = solution.optimal().unwrap();
    assert!((o.x[0] - 1.5).abs() < 1e-6 && (o.x[1] - 0.5).abs() < 1e-6, "{:?}", o.x);
}

#[test]
fn reused_solver_gives_the_same_answer() {
    let mut solver = SqpSolver::new(SqpSettings::default());
    let a = solver.solve(&mut Knobs { with_hessian: true, ..Knobs::default() }, &[-3.0, 4.0]).unwrap();
    let b = solver.solve(&mut Knobs { with_hessian: true, ..Knobs::default() }, &[-3.0, 4.0]).unwrap();
    // The second solve reuses the Clarabel solver, and with it the equilibration Clarabel computed
    // from the first QP of the first solve: equal to rounding, not bitwise.
    for (x, y) in a.optimal().unwrap().x.iter().zip(b.optimal().unwrap().x) {
        assert!((x - y).abs() < 1e-9);
    }
    assert_eq!(a.iterations, b.iterations);
    // A fresh Clarabel solver at every QP gives the same point to the QP tolerance.
    let qp = esg_core::optim::QpSettings { reuse_solver: false, ..esg_core::optim::QpSettings::default() };
    let c = SqpSolver::new(SqpSettings::builder().qp(qp).build().unwrap())
        .solve(&mut Knobs { with_hessian: true, ..Knobs::default() }, &[-3.0, 4.0])
        .unwrap();
    for (x, y) in a.optimal().unwrap().x.iter().zip(c.optimal().unwrap().x) {
        assert!((x - y).abs() < 1e-8);
    }
}

/// min (x − 1)² + (y − 2)², nothing else: no constraint and no bound, so the QP has no row at all.
struct Unconstrained;

impl Nlp for Unconstrained {
    fn dims(&self) -> NlpDims {
        NlpDims { variables: 2, constraints: 0 }
    }
    fn constraint_bounds(&self, _lower: &mut [f64], _upper: &mut [f64]) {}
    fn objective(&mut self, x: &[f64]) -> f64 {
        (x[0] - 1.0).powi(2) + (x[1] - 2.0).powi(2)
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
        g[0] = 2.0 * (x[0] - 1.0);
        g[1] = 2.0 * (x[1] - 2.0);
    }
    fn constraints(&mut self, _x: &[f64], _c: &mut [f64]) {}
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn jacobian_values(&mut self, _x: &[f64], _v: &mut [f64]) {}
}

#[test]
fn a_problem_without_rows_is_solved() {
    let solution = SqpSolver::new(SqpSettings::default()).solve(&mut Unconstrained, &[5.0, -3.0]).unwrap();
    let o = solution.optimal().unwrap();
    assert!((o.x[0] - 1.0).abs() < 1e-6 && (o.x[1] - 2.0).abs() < 1e-6, "{:?}", o.x);
}

#[test]
fn a_time_limit_is_reported_as_such() {
    // A limit far below one iteration's time: the solve stops before its first QP.
    let settings = SqpSettings::builder().time_limit(1e-12).build().unwrap();
    let solution = SqpSolver::new(settings).solve(&mut Unconstrained, &[5.0, -3.0]).unwrap();
    assert_eq!(solution.status, SqpStatus::TimeLimit);
    assert!(matches!(
        solution.optimal(),
        Err(Error::NotConverged { method: esg_core::error::NumericalMethod::Sqp, status: esg_core::error::SolverStatus::TimeLimit })
    ));
}
