//! The exact radial value of a velocity set as a second-order cone program, solved by Clarabel.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus as Clarabel, SupportedConeT};
use nalgebra::{DMatrix, DVector};

use crate::error::{Error, NumericalMethod, Result, SolverStatus};

/// A velocity set described in joint space for the cone program: joint velocities q̇ = a + b with a in
/// the box |aᵢ| ≤ lᵢ and b in the energy ellipsoid bᵀ M b ≤ 2V (either part may be absent), mapped to
/// the task by `task`, plus linear constraints `null_a` a = 0 and `null_b` b = 0 (the strong-sense
/// h2c-simple variant, where each summand is restricted to the null space of J_ω by itself).
#[derive(Clone, Debug)]
pub struct RadialProgram<'a> {
    /// D×n task map T (J_v, or [J_v; J_ω] for the strong sense).
    pub task: &'a DMatrix<f64>,
    /// Box half-widths l (motor part), if any.
    pub box_limits: Option<&'a [f64]>,
    /// (lower Cholesky factor L of M, energy V) of the ellipsoid part, if any.
    pub ellipsoid: Option<(&'a DMatrix<f64>, f64)>,
    /// Rows that must annihilate the box part.
    pub null_a: Option<&'a DMatrix<f64>>,
    /// Rows that must annihilate the ellipsoid part.
    pub null_b: Option<&'a DMatrix<f64>>,
}

/// Solves  maximize s  subject to  T (a + b) = s v,  |a| ≤ l,  ‖Lᵀ b‖ ≤ √(2V),  N_a a = 0,  N_b b = 0
/// with Clarabel (interior point, Goulart & Chen 2024) and returns the optimal s = ρ(v).
///
/// The status is checked: anything but `Solved` is an [`Error::NotConverged`] with
/// [`NumericalMethod::ConeProgram`] and the [`SolverStatus`] Clarabel reported. A program Clarabel
/// refuses to set up (inconsistent dimensions, which `program` cannot produce when its matrices have
/// the sizes documented above) is an [`Error::Internal`].
pub fn radial_socp(program: &RadialProgram<'_>, v: &DVector<f64>) -> Result<f64> {
    let t = program.task;
    let (dim, n) = t.shape();
    let has_a = program.box_limits.is_some();
    let has_b = program.ellipsoid.is_some();
    // Variables: [s, a (if any), b (if any)].
    let a0 = 1;
    let b0 = a0 + if has_a { n } else { 0 };
    let nvar = b0 + if has_b { n } else { 0 };
    let mut rows = Triplets::default();
    let mut rhs = Vec::new();
    let mut cones = Vec::new();

    // The speed is solved for in units of an estimate σ of the set's size (s = σ s'), so that the
    // interior point method's tolerances, absolute in part, are relative to the answer: a set of
    // µm/s comes back as accurately as one of m/s.
    let column = |j: usize| t.column(j).norm();
    let box_size: f64 = program.box_limits.map_or(0.0, |l| (0..n).map(|j| column(j) * l[j]).sum());
    // The ellipsoid image √(2V) T L⁻ᵀ · ball: its Frobenius norm bounds its size.
    let ellipsoid_size = program
        .ellipsoid
        .map_or(0.0, |(l, energy)| l.solve_lower_triangular(&t.transpose()).map_or(0.0, |x| (2.0 * energy).sqrt() * x.norm()));
    let sigma = match box_size.max(ellipsoid_size) {
        size if size.is_finite() && size > 0.0 => size,
        _ => 1.0,
    };

    // Zero cone: T a + T b − σ s' v = 0, then N_a a = 0, N_b b = 0.
    let mut zero_rows = 0;
    for i in 0..dim {
        rows.push(zero_rows, 0, -sigma * v[i]);
        for j in 0..n {
            if has_a {
                rows.push(zero_rows, a0 + j, t[(i, j)]);
            }
            if has_b {
                rows.push(zero_rows, b0 + j, t[(i, j)]);
            }
        }
        rhs.push(0.0);
        zero_rows += 1;
    }
    for (null, offset, present) in [(program.null_a, a0, has_a), (program.null_b, b0, has_b)] {
        if let (Some(null), true) = (null, present) {
            for row in null.row_iter() {
                for j in 0..n {
                    rows.push(zero_rows, offset + j, row[j]);
                }
                rhs.push(0.0);
                zero_rows += 1;
            }
        }
    }
    cones.push(SupportedConeT::ZeroConeT(zero_rows));
    let mut m = zero_rows;

    // Nonnegative cone: l − a ≥ 0, l + a ≥ 0.
    if let Some(l) = program.box_limits {
        for (j, &lj) in l.iter().enumerate() {
            rows.push(m, a0 + j, 1.0);
            rhs.push(lj);
            rows.push(m + 1, a0 + j, -1.0);
            rhs.push(lj);
            m += 2;
        }
        cones.push(SupportedConeT::NonnegativeConeT(2 * n));
    }

    // Second-order cone: (√(2V), Lᵀ b) ∈ SOC.
    if let Some((l, energy)) = program.ellipsoid {
        rhs.push((2.0 * energy).sqrt());
        m += 1;
        for i in 0..n {
            // (Lᵀ b)_i = Σ_j L_ji b_j; the slack is b_vec − A x, so A holds −Lᵀ.
            for (j, &l_ji) in l.column(i).iter().enumerate() {
                rows.push(m, b0 + j, -l_ji);
            }
            rhs.push(0.0);
            m += 1;
        }
        cones.push(SupportedConeT::SecondOrderConeT(n + 1));
    }

    let a_mat = rows.into_csc(m, nvar);
    let p = CscMatrix::new(nvar, nvar, vec![0; nvar + 1], vec![], vec![]);
    let mut q = vec![0.0; nvar];
    q[0] = -1.0;
    // Tight tolerances first; near the optimum of some well-posed programs the interior point iterates
    // lose primal feasibility below 1e-10 and Clarabel stops with `AlmostSolved` (seen on arm7, e.g.
    // weak H2c along x). Then solve again to Clarabel's default tolerances (1e-8), and accept only
    // `Solved`.
    let not_converged = |status| Error::NotConverged { method: NumericalMethod::ConeProgram, status };
    for tol in [1e-10, 1e-8] {
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .build()
            .map_err(|e| Error::Internal { what: format!("the Clarabel settings are invalid: {e}") })?;
        let mut solver = DefaultSolver::new(&p, &q, &a_mat, &rhs, &cones, settings)
            .map_err(|e| Error::Internal { what: format!("the cone program is malformed: {e}") })?;
        solver.solve();
        let status = match solver.solution.status {
            Clarabel::Solved => return Ok(sigma * solver.solution.x[0].max(0.0)),
            Clarabel::AlmostSolved => continue,
            Clarabel::Unsolved => SolverStatus::Unsolved,
            Clarabel::PrimalInfeasible => SolverStatus::PrimalInfeasible,
            Clarabel::DualInfeasible => SolverStatus::DualInfeasible,
            Clarabel::AlmostPrimalInfeasible => SolverStatus::AlmostPrimalInfeasible,
            Clarabel::AlmostDualInfeasible => SolverStatus::AlmostDualInfeasible,
            Clarabel::MaxIterations => SolverStatus::MaxIterations,
            Clarabel::MaxTime => SolverStatus::MaxTime,
            Clarabel::NumericalError => SolverStatus::NumericalError,
            Clarabel::InsufficientProgress => SolverStatus::InsufficientProgress,
            Clarabel::CallbackTerminated => SolverStatus::CallbackTerminated,
        };
        return Err(not_converged(status));
    }
    Err(not_converged(SolverStatus::AlmostSolved))
}

#[derive(Default)]
struct Triplets {
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
}

impl Triplets {
    fn push(&mut self, r: usize, c: usize, v: f64) {
        if v != 0.0 {
            self.rows.push(r);
            self.cols.push(c);
            self.vals.push(v);
        }
    }

    fn into_csc(self, m: usize, n: usize) -> CscMatrix<f64> {
        CscMatrix::new_from_triplets(m, n, self.rows, self.cols, self.vals)
    }
}
