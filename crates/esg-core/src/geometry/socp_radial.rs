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
/// [`NumericalMethod::ConeProgram`] and the [`SolverStatus`] Clarabel reported.
///
/// **The answer is certified by weak duality**, outside Clarabel. For any y with yᵀv > 0 and any
/// y_a, y_b, every feasible point has ρ yᵀv = yᵀT(a + b) = w_aᵀa + w_bᵀb with w_a = Tᵀy + N_aᵀy_a and
/// w_b = Tᵀy + N_bᵀy_b, so
///
/// ```text
///   ρ(v) ≤ U = ( Σⱼ lⱼ |w_a,j| + √(2V) ‖L⁻¹ w_b‖ ) / yᵀv          (h_box(w_a) + h_ellipsoid(w_b))
/// ```
///
/// evaluated here from Clarabel's equality multipliers. `Solved` is accepted only if its s lies
/// within [`CERTIFICATE_TOLERANCE`] of U (relative) plus [`CERTIFICATE_FLOOR`] of the program's
/// size σ: a larger gap means that Clarabel's primal value or its multipliers are off by more than its
/// tolerances claim (seen on arm7 with motor limits 1e-6 and 1e6 rad/s: strong H1a 14 % low,
/// with U equal to the closed form); then the program is solved again at the looser tolerance, and if
/// that is not certified either the result is an [`Error::NotConverged`] with
/// [`SolverStatus::UncertifiedGap`]. A program Clarabel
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
    let mut last = SolverStatus::AlmostSolved;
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
            Clarabel::Solved => {
                let s = sigma * solver.solution.x[0].max(0.0);
                let upper = dual_bound(program, v, &solver.solution.z);
                let slack = CERTIFICATE_TOLERANCE * upper.max(s) + CERTIFICATE_FLOOR * sigma;
                if upper.is_finite() && (s - upper).abs() <= slack {
                    return Ok(s);
                }
                last = SolverStatus::UncertifiedGap;
                continue;
            }
            Clarabel::AlmostSolved => {
                last = SolverStatus::AlmostSolved;
                continue;
            }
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
    Err(not_converged(last))
}

/// The largest relative gap between the cone program's value and its weak-duality bound that
/// [`radial_socp`] accepts ...
pub const CERTIFICATE_TOLERANCE: f64 = 1e-6;
/// ... plus this fraction of the program's size σ (Σⱼ |Tⱼ| lⱼ or the ellipsoid image's Frobenius
/// norm): Clarabel's tolerances (10⁻⁸ at the looser try) are relative to data of that size, and its
/// multipliers tilt the bound by up to a few 10⁻⁹ σ on thin sets (measured on arm7 with one joint
/// 1000× faster than the others: U − s ≤ 3·10⁻⁹ σ where s was within 3·10⁻⁸ of the geometric value).
pub const CERTIFICATE_FLOOR: f64 = 1e-8;

/// U of [`radial_socp`]'s certificate from Clarabel's duals `z` (its KKT convention q + Aᵀz = 0 for
/// the program built there: the first `dim` zero-cone rows are T x − σ s' v = 0, then the rows of N_a,
/// then those of N_b): y = −z over the first rows (then σ yᵀv = 1), y_a, y_b = −z over the others.
/// Infinite when yᵀv ≤ 0 or a value is not finite.
fn dual_bound(program: &RadialProgram<'_>, v: &DVector<f64>, z: &[f64]) -> f64 {
    let t = program.task;
    let (dim, n) = t.shape();
    let y = DVector::from_iterator(dim, z[..dim].iter().map(|zi| -zi));
    let yv = y.dot(v);
    if yv.is_nan() || yv <= 0.0 {
        return f64::INFINITY;
    }
    let base = t.transpose() * &y;
    let mut next = dim;
    let mut with_null = |null: Option<&DMatrix<f64>>, present: bool| {
        let mut w = base.clone();
        if let (Some(null), true) = (null, present) {
            let k = null.nrows();
            let y_null = DVector::from_iterator(k, z[next..next + k].iter().map(|zi| -zi));
            w += null.transpose() * y_null;
            next += k;
        }
        w
    };
    let w_a = with_null(program.null_a, program.box_limits.is_some());
    let w_b = with_null(program.null_b, program.ellipsoid.is_some());
    let box_part = program.box_limits.map_or(0.0, |l| (0..n).map(|j| l[j] * w_a[j].abs()).sum());
    let ellipsoid_part = program
        .ellipsoid
        .map_or(0.0, |(l, energy)| l.solve_lower_triangular(&w_b).map_or(f64::INFINITY, |x| (2.0 * energy).sqrt() * x.norm()));
    let upper = (box_part + ellipsoid_part) / yv;
    if upper.is_finite() {
        upper
    } else {
        f64::INFINITY
    }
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
