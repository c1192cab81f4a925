//! An equality-constrained convex QP, min ½xᵀHx + gᵀx s.t. Ax = b, solved by the SQP method, against
//! the solution of its KKT linear system
//!
//! ```text
//!   [H  Aᵀ] [x]   [−g]
//!   [A  0 ] [λ] = [ b]
//! ```
//!
//! solved independently by nalgebra's LU factorization (Nocedal & Wright, 2nd ed., §16.1, (16.4);
//! with the Lagrangian f + λᵀc of `esg_core::optim::Nlp`, the multiplier block has a plus sign).
//! The SQP method with the exact Hessian takes the QP step in one iteration and must stop there.

use esg_core::nalgebra::{DMatrix, DVector};
use esg_core::optim::{HessianMode, Nlp, NlpDims, SqpSettings, SqpSolver, SqpStatus};

/// The QP as an Nlp with dense H (upper triangle listed) and dense A.
struct EqualityQp {
    h: DMatrix<f64>,
    g: DVector<f64>,
    a: DMatrix<f64>,
    b: DVector<f64>,
}

impl Nlp for EqualityQp {
    fn dims(&self) -> NlpDims {
        NlpDims { variables: self.h.nrows(), constraints: self.a.nrows() }
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(self.b.as_slice());
        upper.copy_from_slice(self.b.as_slice());
    }
    fn objective(&mut self, x: &[f64]) -> f64 {
        let x = DVector::from_column_slice(x);
        0.5 * x.dot(&(&self.h * &x)) + self.g.dot(&x)
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
        let x = DVector::from_column_slice(x);
        g.copy_from_slice((&self.h * x + &self.g).as_slice());
    }
    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        c.copy_from_slice((&self.a * DVector::from_column_slice(x)).as_slice());
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..self.a.nrows()).flat_map(|i| (0..self.a.ncols()).map(move |j| (i, j))).collect()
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

fn problem() -> EqualityQp {
    let n = 6;
    // H = LLᵀ + I with a fixed L: positive definite, not diagonal.
    let l = DMatrix::from_fn(n, n, |i, j| if j <= i { 0.3 + 0.1 * ((i * 7 + j * 3) % 5) as f64 } else { 0.0 });
    let h = &l * l.transpose() + DMatrix::identity(n, n);
    let g = DVector::from_fn(n, |i, _| (i as f64 - 2.5) * 0.7);
    let a = DMatrix::from_row_slice(3, n, &[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, -1.0, 0.0, 2.0, 0.0, 0.5, 0.0, 0.3, -1.0, 0.0, 1.0, 0.0]);
    let b = DVector::from_column_slice(&[1.0, -0.5, 2.0]);
    EqualityQp { h, g, a, b }
}

/// The KKT system's solution by LU: (x, λ).
fn kkt_solution(qp: &EqualityQp) -> (DVector<f64>, DVector<f64>) {
    let (m, n) = qp.a.shape();
    let mut k = DMatrix::zeros(n + m, n + m);
    k.view_mut((0, 0), (n, n)).copy_from(&qp.h);
    k.view_mut((0, n), (n, m)).copy_from(&qp.a.transpose());
    k.view_mut((n, 0), (m, n)).copy_from(&qp.a);
    let mut rhs = DVector::zeros(n + m);
    rhs.rows_mut(0, n).copy_from(&(-&qp.g));
    rhs.rows_mut(n, m).copy_from(&qp.b);
    let sol = k.lu().solve(&rhs).expect("the KKT matrix of this QP is nonsingular");
    (sol.rows(0, n).into_owned(), sol.rows(n, m).into_owned())
}

#[test]
fn equality_qp_matches_the_kkt_system_in_one_iteration() {
    let mut qp = problem();
    let (x_ref, lambda_ref) = kkt_solution(&qp);
    let settings = SqpSettings::builder().hessian(HessianMode::Exact).tolerance(1e-8).build().unwrap();
    let solution = SqpSolver::new(settings).solve(&mut qp, &[3.0, -1.0, 0.0, 2.0, 5.0, -4.0]).unwrap();
    assert_eq!(solution.status, SqpStatus::Converged);
    assert_eq!(solution.iterations, 1, "the exact-Hessian SQP step on a QP is its solution");
    let optimum = solution.optimal().unwrap();
    for j in 0..x_ref.len() {
        assert!((optimum.x[j] - x_ref[j]).abs() < 1e-7, "x[{j}] = {} vs KKT {}", optimum.x[j], x_ref[j]);
    }
    for i in 0..lambda_ref.len() {
        let l = optimum.constraint_multipliers[i];
        assert!((l - lambda_ref[i]).abs() < 1e-6, "λ[{i}] = {l} vs KKT {}", lambda_ref[i]);
    }
    println!("equality QP: {} iterations, residuals {:?}", solution.iterations, solution.residuals);
}

#[test]
fn equality_qp_by_damped_bfgs_converges_to_the_same_point() {
    let mut qp = problem();
    let (x_ref, _) = kkt_solution(&qp);
    let settings = SqpSettings::builder().hessian(HessianMode::DampedBfgs).tolerance(1e-8).build().unwrap();
    let solution = SqpSolver::new(settings).solve(&mut qp, &[0.0; 6]).unwrap();
    let optimum = solution.optimal().unwrap();
    for j in 0..x_ref.len() {
        assert!((optimum.x[j] - x_ref[j]).abs() < 1e-6, "x[{j}] = {} vs KKT {}", optimum.x[j], x_ref[j]);
    }
    println!("equality QP (BFGS): {} iterations, residuals {:?}", solution.iterations, solution.residuals);
}
