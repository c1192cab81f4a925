//! Second-order optimality of a converged solve: the paper's 3R (data/planar3r.urdf; K = 500 Nm/rad,
//! φmax = 8°, θ̇max = 2 rad/s, [110, −70, −70]°, strong sense, direction 90°, the default settings).
//!
//! First-order conditions are what the SQP stops on; whether the point is a strict local minimum
//! is not. The second-order sufficient condition (Nocedal & Wright, 2nd ed., Theorem 12.6): the
//! Hessian of the Lagrangian is positive definite on the null space of the active constraints'
//! Jacobian — equalities, inequality rows and bounds whose multipliers are nonzero. The reference is
//! independent of the solver's own Hessian: Z_AᵀHZ_A is formed from central differences of the
//! Lagrangian's gradient ∇f + Jᵀλ (the NLP's first derivatives) along an orthonormal basis Z_A of
//! that null space, found by a dense eigendecomposition of A_AᵀA_A.
//!
//! The same test reports the Hessian reduced to the null space of the equalities alone, which is
//! indefinite: the curvature the SQP's convexification has to deal with (design notes §4).

mod common;

use esg_core::nalgebra::{DMatrix, DVector, SymmetricEigen};
use esg_core::ocp::{verify_direction, OcpProblem, OcpSettings, ShootingNlp};
use esg_core::optim::Nlp;
use esg_core::{ElasticJoints, Sense};

/// An orthonormal basis of the null space of the rows `a` (n columns): eigenvectors of aᵀa with
/// eigenvalue below 10⁻¹² of the largest.
fn null_space(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.ncols();
    let eigen = SymmetricEigen::new(a.transpose() * a);
    let largest = eigen.eigenvalues.max();
    let columns: Vec<usize> = (0..n).filter(|&k| eigen.eigenvalues[k] < 1e-12 * largest).collect();
    DMatrix::from_fn(n, columns.len(), |i, k| eigen.eigenvectors[(i, columns[k])])
}

/// ∇ₓL(x, λ) = ∇f(x) + J(x)ᵀλ of the NLP.
fn lagrangian_gradient(nlp: &mut ShootingNlp, structure: &[(usize, usize)], x: &[f64], lambda: &[f64]) -> DVector<f64> {
    let mut g = vec![0.0; x.len()];
    nlp.gradient(x, &mut g);
    let mut values = vec![0.0; structure.len()];
    nlp.jacobian_values(x, &mut values);
    for (&(i, j), v) in structure.iter().zip(&values) {
        g[j] += v * lambda[i];
    }
    DVector::from_vec(g)
}

/// Zᵀ ∇²ₓₓL Z by central differences of ∇ₓL along the columns of Z (step 10⁻⁵), symmetrized.
fn reduced_hessian(nlp: &mut ShootingNlp, structure: &[(usize, usize)], x: &[f64], lambda: &[f64], z: &DMatrix<f64>) -> DMatrix<f64> {
    let h = 1e-5;
    let mut hz = DMatrix::zeros(x.len(), z.ncols());
    for k in 0..z.ncols() {
        let shifted = |sign: f64| -> Vec<f64> { x.iter().enumerate().map(|(i, xi)| xi + sign * h * z[(i, k)]).collect() };
        let plus = lagrangian_gradient(nlp, structure, &shifted(1.0), lambda);
        let minus = lagrangian_gradient(nlp, structure, &shifted(-1.0), lambda);
        hz.set_column(k, &((plus - minus) / (2.0 * h)));
    }
    let reduced = z.transpose() * hz;
    (&reduced + reduced.transpose()) * 0.5
}

/// The constraints of the NLP at a solution: the Jacobian (dense), the equality rows, and the
/// strongly active inequality rows and bounds — multipliers above 10⁻⁶ of the largest.
struct ActiveSet {
    jac: DMatrix<f64>,
    equalities: Vec<usize>,
    rows: Vec<usize>,
    bounds: Vec<usize>,
}

impl ActiveSet {
    fn at(nlp: &mut ShootingNlp, structure: &[(usize, usize)], x: &[f64], lambda: &[f64], z: &[f64]) -> Self {
        let dims = nlp.dims();
        let (n, m) = (dims.variables, dims.constraints);
        let mut values = vec![0.0; structure.len()];
        nlp.jacobian_values(x, &mut values);
        let mut jac = DMatrix::<f64>::zeros(m, n);
        for (&(i, j), v) in structure.iter().zip(&values) {
            jac[(i, j)] += v;
        }
        let (mut cl, mut cu, mut xl, mut xu) = (vec![0.0; m], vec![0.0; m], vec![0.0; n], vec![0.0; n]);
        nlp.constraint_bounds(&mut cl, &mut cu);
        nlp.variable_bounds(&mut xl, &mut xu);
        let largest = lambda.iter().chain(z).fold(0.0f64, |a, v| a.max(v.abs()));
        let active = |v: f64| v.abs() > 1e-6 * largest;
        Self {
            jac,
            equalities: (0..m).filter(|&i| cl[i] == cu[i]).collect(),
            rows: (0..m).filter(|&i| cl[i] != cu[i] && active(lambda[i])).collect(),
            bounds: (0..n).filter(|&j| xl[j] != xu[j] && active(z[j])).collect(),
        }
    }

    /// The equality rows, and with `with_active` the active rows and bounds, stacked.
    fn stack(&self, with_active: bool) -> DMatrix<f64> {
        let n = self.jac.ncols();
        let mut a: Vec<DVector<f64>> = self.equalities.iter().map(|&i| self.jac.row(i).transpose()).collect();
        if with_active {
            a.extend(self.rows.iter().map(|&i| self.jac.row(i).transpose()));
            a.extend(self.bounds.iter().map(|&j| DVector::from_fn(n, |k, _| f64::from(u8::from(k == j)))));
        }
        DMatrix::from_columns(&a).transpose()
    }
}

#[test]
fn converged_solve_satisfies_the_second_order_sufficient_condition() {
    let robot = common::planar3r();
    let q_d = common::deg(&[110.0, -70.0, -70.0]);
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let (limits, axes, u) = ([2.0; 3], "xy".parse().unwrap(), [0.0, 1.0]);
    let settings = OcpSettings::default();
    let solution = verify_direction(&robot, &q_d, &springs, &limits, &axes, &u, Sense::Strong, &settings).unwrap();
    assert!(solution.is_converged(), "{:?}", solution.status);

    // The NLP of the last solve: its sub-steps and check points.
    let problem = OcpProblem::new(&robot, &q_d, &springs, &limits, &axes, &u, Sense::Strong).unwrap();
    let last = OcpSettings::builder().substeps(solution.trajectory.substeps).build().unwrap();
    let mut nlp = ShootingNlp::with_check_points(problem, last, solution.check_points().clone()).unwrap();
    let dims = nlp.dims();
    let (n, m) = (dims.variables, dims.constraints);
    let x = solution.variables().to_vec();
    let (lambda, z) = solution.multipliers();
    assert_eq!((x.len(), lambda.len(), z.len()), (n, m, n));
    let structure = nlp.jacobian_structure();
    let set = ActiveSet::at(&mut nlp, &structure, &x, lambda, z);

    // Stationarity at the returned point, with the returned multipliers.
    let stationarity = lagrangian_gradient(&mut nlp, &structure, &x, lambda) + DVector::from_column_slice(z);
    assert!(stationarity.amax() < 1e-3, "‖∇L‖∞ = {:e}", stationarity.amax());

    let z_active = null_space(&set.stack(true));
    assert!(z_active.ncols() > 0, "the active constraints leave no free direction");
    let reduced = reduced_hessian(&mut nlp, &structure, &x, lambda, &z_active);
    let eigenvalues = SymmetricEigen::new(reduced.clone()).eigenvalues;
    let (min, max) = (eigenvalues.min(), eigenvalues.max());
    println!(
        "{} equalities, {} active rows, {} active bounds: null space of dimension {}, reduced Hessian eigenvalues {min:.3e} … {max:.3e}",
        set.equalities.len(),
        set.rows.len(),
        set.bounds.len(),
        z_active.ncols()
    );
    // Positive with a margin: the differences' error in these entries is about 10⁻⁸ (rounding of
    // ∇L ~ 10⁻¹³ over the step 10⁻⁵), the eigenvalues were 1.3·10⁻⁴ … 6·10⁻³ when written.
    assert!(max > 0.0 && min > 1e-3 * max, "not a strict local minimum: reduced eigenvalues {min:e} … {max:e}");

    let z_equalities = null_space(&set.stack(false));
    let eigenvalues = SymmetricEigen::new(reduced_hessian(&mut nlp, &structure, &x, lambda, &z_equalities)).eigenvalues;
    println!(
        "on the null space of the equalities alone (dimension {}): eigenvalues {:.3e} … {:.3e}, {} negative",
        z_equalities.ncols(),
        eigenvalues.min(),
        eigenvalues.max(),
        eigenvalues.iter().filter(|v| **v < 0.0).count()
    );
}

/// The local rate of the SQP's quadratic models at the converged solve (a measurement, not a check;
/// ignored by default): with W = Z_AᵀHZ_A the reduced Hessian of the test above (by differences
/// of ∇L) and W_B = Z_AᵀBZ_A that of a model B, an SQP step on the right active set contracts the
/// error by max |1 − μ| over the generalized eigenvalues μ of (W, W_B) (Nocedal & Wright, 2nd ed.,
/// §18.7: the step is Newton's with W replaced by W_B). Models: the Euler-model and the exact
/// (one RK4 step) Hessians as they are, and with every node block's eigenvalues raised to 10⁻⁸ —
/// what the QP gets.
///
/// `cargo test --release -p esg-core --test ocp_second_order -- --ignored --nocapture`
#[test]
#[ignore]
fn local_rates_of_the_qp_models() {
    use esg_core::ocp::OcpHessian;
    let robot = common::planar3r();
    let q_d = common::deg(&[110.0, -70.0, -70.0]);
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let (limits, axes, u) = ([2.0; 3], "xy".parse().unwrap(), [0.0, 1.0]);
    for sense in [Sense::Strong, Sense::Weak] {
        let solution = verify_direction(&robot, &q_d, &springs, &limits, &axes, &u, sense, &OcpSettings::default()).unwrap();
        assert!(solution.is_converged());
        let problem = OcpProblem::new(&robot, &q_d, &springs, &limits, &axes, &u, sense).unwrap();
        for hessian in [OcpHessian::EulerModel, OcpHessian::Exact] {
            let last = OcpSettings::builder().substeps(solution.trajectory.substeps).hessian(hessian).build().unwrap();
            let mut nlp = ShootingNlp::with_check_points(problem.clone(), last, solution.check_points().clone()).unwrap();
            let n = nlp.dims().variables;
            let x = solution.variables().to_vec();
            let (lambda, z) = solution.multipliers();
            let structure = nlp.jacobian_structure();
            let set = ActiveSet::at(&mut nlp, &structure, &x, lambda, z);
            let z_a = null_space(&set.stack(true));
            let w = reduced_hessian(&mut nlp, &structure, &x, lambda, &z_a);
            let hs = nlp.hessian_structure().unwrap();
            let mut hv = vec![0.0; hs.len()];
            nlp.hessian_values(&x, lambda, &mut hv);
            let mut h = DMatrix::<f64>::zeros(n, n);
            for (&(i, j), v) in hs.iter().zip(&hv) {
                h[(i, j)] += v;
                if i != j {
                    h[(j, i)] += v;
                }
            }
            let mut clipped = h.clone();
            for r in nlp.hessian_blocks().unwrap() {
                let block = h.view((r.start, r.start), (r.len(), r.len())).into_owned();
                let e = SymmetricEigen::new(block);
                let b = &e.eigenvectors * DMatrix::from_diagonal(&e.eigenvalues.map(|l| l.max(1e-8))) * e.eigenvectors.transpose();
                clipped.view_mut((r.start, r.start), (r.len(), r.len())).copy_from(&b);
            }
            for (name, model) in [("as it is", &h), ("blocks made positive definite", &clipped)] {
                let w_b = z_a.transpose() * model * &z_a;
                let w_b = (&w_b + w_b.transpose()) * 0.5;
                let Some(chol) = w_b.clone().cholesky() else {
                    println!("{sense:?}, {hessian:?} Hessian {name}: reduced model not positive definite");
                    continue;
                };
                let l_inv = chol.l().try_inverse().unwrap();
                let g = &l_inv * &w * l_inv.transpose();
                let mu = SymmetricEigen::new((&g + g.transpose()) * 0.5).eigenvalues;
                let rate = mu.iter().fold(0.0f64, |r, v| r.max((1.0 - v).abs()));
                println!(
                    "{sense:?}, {hessian:?} Hessian {name}: null space {}, μ ∈ [{:.3}, {:.3}], rate {rate:.3}",
                    z_a.ncols(),
                    mu.min(),
                    mu.max()
                );
            }
        }
    }
}
