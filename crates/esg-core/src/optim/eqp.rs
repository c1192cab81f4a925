//! The EQP step: Newton's step on the active set of the QP subproblem, with the problem's own
//! Hessian instead of its convexification, for optimal-control problems that state their stages
//! ([`StageLayout`]).
//!
//! The QP of an SQP iteration needs a positive definite quadratic term (Clarabel's P ⪰ 0, see
//! [`super::hessian`]); where the Hessian H of the Lagrangian is indefinite its blocks are modified,
//! and the QP's step is no longer Newton's. Second-order sufficiency asks only that H be positive
//! definite on the null space of the active constraints, and on the multiple-shooting problems of
//! [`crate::ocp`] it is there while the blocks are not: the modified reduced Hessian is 2–6 times
//! too stiff in some direction, a linear rate of 0.55–0.81 on the paper's 3R (design notes §4).
//! So the QP is kept for what it does well — finding the active set 𝒜 — and the step is then the
//! solution of the equality-constrained QP on 𝒜 with H itself,
//!
//! ```text
//!   min ½ pᵀHp + ∇fᵀp   s.t.   J_i p = r_i  (the equalities and the rows in 𝒜; r_i = bound − c_i)
//!                              p_j = r_j    (the bounds in 𝒜),
//! ```
//!
//! the step of active-set SQP methods (Nocedal & Wright, 2nd ed., §18.2, "EQP") and of the SLQP
//! method of Byrd, Gould, Nocedal & Waltz (Math. Program. 100, 2004), there with an LP, here with
//! the convex QP choosing 𝒜.
//!
//! **How it is solved: condensing.** The dynamics rows s_{k+1} − f_k(s_k, u_k) = 0 and the initial
//! rows make every state step an affine function of the control steps, Δs_0 = r_init,
//! Δs_{k+1} = A_kΔs_k + B_kΔu_k + r_k (A, B = ∂f/∂(s, u), r the rows' residuals), so p = TΔu + t
//! with T dense over the controls (Bock & Plitt's condensing, IFAC 1984). The EQP becomes dense in
//! the controls, min ½ΔuᵀWΔu + wᵀΔu s.t. CΔu = d with W = TᵀHT, w = Tᵀ(Ht + ∇f) and C, d the
//! remaining rows of 𝒜 (terminal equalities, active inequalities and bounds) through T. It is
//! solved in the null space of C (Nocedal & Wright §16.2): Δu = Δu_p + Zv with CΔu_p = d (least
//! squares) and ZᵀWZ v = −Zᵀ(WΔu_p + w) by a Cholesky factorization — **which exists exactly when H
//! is positive definite on the null space of 𝒜**, the second-order test, exact and stable where an
//! LDLᵀ factorization of the indefinite KKT matrix with static pivots miscounts the inertia.
//! The multipliers of C's rows are the least-squares solution of Cᵀy = −(WΔu + w); those of the
//! dynamics and initial rows follow backwards from stationarity in the states (each row has the
//! coefficient +1 on the state it defines): λ_k = −[Hp + ∇f + Σ (the rows already known)ᵀ(their
//! multipliers) + z]_{s_{k+1}}, from the last stage to the first.
//!
//! The step is taken only if it is Newton's step of the right problem:
//!
//! - ZᵀWZ is positive definite (else `EqpRejection::Inertia`);
//! - the rows of 𝒜 are consistent (else `EqpRejection::Singular`);
//! - every multiplier of an active inequality keeps the sign of its side (else the QP's active set
//!   is not the EQP's: `EqpRejection::Multiplier`);
//! - the step satisfies the linearizations of the other rows and the bounds (else
//!   `EqpRejection::Infeasible`).
//!
//! **Negative curvature.** Where ZᵀWZ is not positive definite the QP's active set is not yet the
//! solution's (on the 3R, while the iterates creep along a direction of negative curvature that
//! the modified Hessian hides, growing 12 % per iteration for twenty iterations). Then the step is
//! the QP's step plus β times the eigenvector d of ZᵀWZ's most negative eigenvalue (mapped by Z
//! and T, so the active constraints stay as they are), signed downhill for the model at the QP's
//! step, with β the largest step before an inactive linearization or bound is reached — the move
//! of an active-set method along negative curvature to the next constraint (Nocedal & Wright
//! §16.5; Gill & Wong, *Methods for convex and general quadratic programming*, Math. Program.
//! Comput. 7, 2015). No multipliers come with it: the QP's are kept (`EqpOutcome::Curvature`).
//!
//! Near a solution whose active set the QP has found this gives Newton's local rate; elsewhere the
//! iteration is the QP's or a step along negative curvature. The cost: T (states × controls), the
//! dense W, an SVD and a symmetric eigendecomposition of the size of the controls (121 for N = 40
//! intervals of the 3R), a Cholesky factorization, and up to four EQPs where multipliers change
//! sign. Measured on eight 3R solves (docs/verify-performance.md, "Newton steps on the active set"): 30 % fewer SQP
//! iterations, 24 % more time — which is why it is an option.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use super::sparse::SparseMatrix;
use super::stage_layout::StageLayout;
use crate::error::{Error, Result};

/// The side of a constraint in the active set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Side {
    /// At its lower bound.
    Lower,
    /// At its upper bound.
    Upper,
    /// An equality.
    Equality,
}

/// Why an EQP step was not taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum EqpRejection {
    /// The active rows are inconsistent, a value is not finite, or a row of the stage layout does
    /// not have the coefficient +1 on the state it defines.
    Singular,
    /// H is not positive definite on the null space of the active constraints.
    Inertia,
    /// An active inequality's multiplier has the wrong sign.
    Multiplier,
    /// The step leaves the linearization of an inactive row or a bound.
    Infeasible,
}

/// The step the EQP gives.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum EqpOutcome {
    /// Newton's step on the active set, with its multipliers.
    Newton(EqpSolution),
    /// The QP's step moved along negative curvature to the next constraint (no multipliers).
    Curvature(Vec<f64>),
}

/// The data of one EQP: the problem's Hessian blocks (dense, over the variables `blocks`), the
/// gradient, the Jacobian, the constraint values `c` with bounds `[cl, cu]`, the variables `x` with
/// bounds `[xl, xu]`, the QP's step, and the relative slack `tol` of the inactive linearizations.
#[derive(Clone, Copy, Debug)]
pub(crate) struct EqpData<'a> {
    pub(crate) hessian: &'a [DMatrix<f64>],
    pub(crate) blocks: &'a [Vec<usize>],
    pub(crate) g: &'a [f64],
    pub(crate) jac: &'a SparseMatrix,
    pub(crate) c: &'a [f64],
    pub(crate) cl: &'a [f64],
    pub(crate) cu: &'a [f64],
    pub(crate) x: &'a [f64],
    pub(crate) xl: &'a [f64],
    pub(crate) xu: &'a [f64],
    pub(crate) qp_step: &'a [f64],
    pub(crate) tol: f64,
}

/// The EQP's step and multipliers (rows and bounds outside the active set have multiplier 0).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct EqpSolution {
    pub(crate) step: Vec<f64>,
    pub(crate) row_multipliers: Vec<f64>,
    pub(crate) bound_multipliers: Vec<f64>,
}

/// The EQP's objective in the controls, p = TΔu + t and ½ΔuᵀWΔu + wᵀΔu: what does not depend on
/// the active set (computed once per [`CondensedEqp::solve`], whatever the rounds of dropping).
#[derive(Clone, Debug)]
struct Condensed {
    t_mat: DMatrix<f64>,
    t_vec: DVector<f64>,
    w_mat: DMatrix<f64>,
    w_vec: DVector<f64>,
}

/// What a row is to the condensing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    /// Initial row i (defines state i of stage 0).
    Initial,
    /// A dynamics row of stage k.
    Dynamics(usize),
    /// Any other row.
    Other,
}

/// What a variable is: the state i of stage k (k = N: the final states), or a control (its place
/// in the condensed control vector is in `CondensedEqp::controls`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Variable {
    State(usize, usize),
    Control,
}

/// The condensed EQP for a fixed layout and Jacobian pattern (see the [module documentation](self)).
#[derive(Clone, Debug)]
pub(crate) struct CondensedEqp {
    layout: StageLayout,
    role: Vec<Role>,
    variable: Vec<Variable>,
    /// The variable of each control of the condensed vector, in its order.
    controls: Vec<usize>,
    /// Per row: its stored nonzeros as (column, index into the Jacobian's values).
    rows: Vec<Vec<(usize, usize)>>,
}

fn invalid(what: String, requirement: &str) -> Error {
    Error::OutOfRange { what, requirement: requirement.to_owned(), value: 0.0 }
}

impl CondensedEqp {
    /// Checks `layout` against the Jacobian pattern `jac` and which rows are `equality` (the
    /// contract of [`StageLayout`]).
    pub(crate) fn new(layout: &StageLayout, jac: &SparseMatrix, equality: &[bool]) -> Result<Self> {
        let (n, m) = (jac.ncols(), jac.nrows());
        let n_stages = layout.stages.len();
        let mut variable = vec![None; n];
        let mut controls = Vec::new();
        let mut claim = |j: usize, v: Variable| -> Result<()> {
            match variable.get_mut(j) {
                Some(slot @ None) => {
                    *slot = Some(v);
                    Ok(())
                }
                _ => Err(invalid(format!("variable {j} of the stage layout"), "inside the problem and listed once")),
            }
        };
        for k in 0..=n_stages {
            for (i, &j) in layout.states(k).iter().enumerate() {
                claim(j, Variable::State(k, i))?;
            }
            if let Some(stage) = layout.stages.get(k) {
                for &j in &stage.controls {
                    claim(j, Variable::Control)?;
                    controls.push(j);
                }
            }
        }
        let Some(variable) = variable.into_iter().collect::<Option<Vec<Variable>>>() else {
            return Err(invalid("the stage layout".to_owned(), "every variable a state or a control of some stage"));
        };
        let mut role = vec![Role::Other; m];
        let mut defines = vec![usize::MAX; m];
        let is_equality = |r: usize| equality.get(r).copied().unwrap_or(false);
        if layout.initial_rows.len() != layout.states(0).len() {
            return Err(invalid("the initial rows".to_owned(), "one per state of the first stage"));
        }
        for (i, &r) in layout.initial_rows.iter().enumerate() {
            if r >= m || !is_equality(r) || role[r] != Role::Other {
                return Err(invalid(format!("initial row {r}"), "an equality row of the problem, listed once"));
            }
            role[r] = Role::Initial;
            defines[r] = layout.states(0)[i];
        }
        for (k, stage) in layout.stages.iter().enumerate() {
            if stage.dynamics_rows.len() != layout.states(k + 1).len() {
                return Err(invalid(format!("the dynamics rows of stage {k}"), "one per state of the next stage"));
            }
            for (i, &r) in stage.dynamics_rows.iter().enumerate() {
                if r >= m || !is_equality(r) || role[r] != Role::Other {
                    return Err(invalid(format!("dynamics row {r} of stage {k}"), "an equality row of the problem, listed once"));
                }
                role[r] = Role::Dynamics(k);
                defines[r] = layout.states(k + 1)[i];
            }
        }
        let mut rows = vec![Vec::new(); m];
        for (r, c, nz) in jac.iter_nonzeros() {
            rows[r].push((c, nz));
            let allowed = match role[r] {
                Role::Other => true,
                Role::Initial => c == defines[r],
                Role::Dynamics(k) => {
                    c == defines[r] || matches!(variable[c], Variable::State(s, _) if s == k) || layout.stages[k].controls.contains(&c)
                }
            };
            if !allowed {
                return Err(invalid(
                    format!("row {r} of the stage layout, column {c}"),
                    "entries only on the state it defines and (dynamics rows) the stage's states and controls",
                ));
            }
        }
        for r in (0..m).filter(|&r| role[r] != Role::Other) {
            if !rows[r].iter().any(|&(c, _)| c == defines[r]) {
                return Err(invalid(format!("row {r} of the stage layout"), "an entry on the state it defines"));
            }
        }
        Ok(Self { layout: layout.clone(), role, variable, controls, rows })
    }

    /// The EQP on the active rows `active_rows` (row, side; the equalities among them) and bounds
    /// `active_bounds` (variable, side), with the Hessian's blocks `hessian` (dense, over the
    /// variables `blocks`), the gradient `g`, the Jacobian `jac`, the constraint values `c` with
    /// bounds `[cl, cu]` and the variables `x` with bounds `[xl, xu]`; `tol` is the relative slack
    /// of the inactive linearizations.
    /// The EQP step on the active rows `active_rows` (row, side; the equalities among them) and
    /// bounds `active_bounds` (variable, side). An active inequality whose multiplier comes out with
    /// the wrong sign is dropped and the EQP solved again (at most three times): the QP's active set
    /// may hold weakly active constraints that Newton's step leaves.
    pub(crate) fn solve(
        &self,
        data: &EqpData,
        active_rows: &[(usize, Side)],
        active_bounds: &[(usize, Side)],
    ) -> std::result::Result<EqpOutcome, EqpRejection> {
        let condensed = self.condense(data)?;
        let (mut rows, mut bounds) = (active_rows.to_vec(), active_bounds.to_vec());
        for _ in 0..4 {
            let solution = match self.solve_on(data, &condensed, &rows, &bounds)? {
                EqpOutcome::Newton(solution) => solution,
                curvature => return Ok(curvature),
            };
            let scale = solution.row_multipliers.iter().chain(&solution.bound_multipliers).fold(1.0f64, |a, v| a.max(v.abs()));
            let wrong = |value: f64, side: Side| match side {
                Side::Upper => value < -1e-8 * scale,
                Side::Lower => value > 1e-8 * scale,
                Side::Equality => false,
            };
            let before = rows.len() + bounds.len();
            rows.retain(|&(i, side)| self.role[i] != Role::Other || !wrong(solution.row_multipliers[i], side));
            bounds.retain(|&(j, side)| !wrong(solution.bound_multipliers[j], side));
            if rows.len() + bounds.len() == before {
                let step = DVector::from_column_slice(&solution.step);
                return match self.step_limit(data, &rows, &step, &DVector::zeros(step.len())) {
                    Some(_) => Ok(EqpOutcome::Newton(solution)),
                    None => Err(EqpRejection::Infeasible),
                };
            }
        }
        Err(EqpRejection::Multiplier)
    }

    /// T, t, W and w of the data (see [`Condensed`]).
    fn condense(&self, data: &EqpData) -> std::result::Result<Condensed, EqpRejection> {
        let EqpData { hessian, blocks, g, jac, c, cl, x, .. } = *data;
        let (n, nu) = (x.len(), self.controls.len());
        if nu == 0 {
            // Nothing to condense onto (every variable a state): the QP's step stands.
            return Err(EqpRejection::Singular);
        }
        let jv = jac.values();
        // p = T Δu + t, stage by stage.
        let mut t_mat = DMatrix::<f64>::zeros(n, nu);
        let mut t_vec = DVector::<f64>::zeros(n);
        for (o, &j) in self.controls.iter().enumerate() {
            t_mat[(j, o)] = 1.0;
        }
        for &r in &self.layout.initial_rows {
            // Δs = c_L − c: the row's only entry is +1 on its state.
            match self.rows[r].first() {
                Some(&(j, k)) if jv[k] == 1.0 => t_vec[j] = cl[r] - c[r],
                _ => return Err(EqpRejection::Singular),
            }
        }
        for stage in &self.layout.stages {
            for &r in &stage.dynamics_rows {
                // Δs_next = c_L − c − Σ (the entries on the stage's own variables) × their steps.
                let mut next = None;
                let mut row_t = DVector::<f64>::zeros(nu);
                let mut row_c = cl[r] - c[r];
                for &(col, k) in &self.rows[r] {
                    if self.is_defined_by(r, col) {
                        if jv[k] != 1.0 {
                            return Err(EqpRejection::Singular);
                        }
                        next = Some(col);
                    } else {
                        row_t.axpy(-jv[k], &t_mat.row(col).transpose(), 1.0);
                        row_c -= jv[k] * t_vec[col];
                    }
                }
                let Some(next) = next else { return Err(EqpRejection::Singular) };
                t_mat.set_row(next, &row_t.transpose());
                t_vec[next] = row_c;
            }
        }
        // W = TᵀHT and w = Tᵀ(Ht + ∇f), block by block.
        let mut w_mat = DMatrix::<f64>::zeros(nu, nu);
        let mut w_vec = t_mat.tr_mul(&DVector::from_column_slice(g));
        for (h, vars) in hessian.iter().zip(blocks) {
            let tb = DMatrix::from_fn(vars.len(), nu, |a, o| t_mat[(vars[a], o)]);
            let htb = h * &tb;
            w_mat.gemm_tr(1.0, &tb, &htb, 1.0);
            let tv = DVector::from_fn(vars.len(), |a, _| t_vec[vars[a]]);
            w_vec.gemv_tr(1.0, &tb, &(h * tv), 1.0);
        }
        w_mat = (&w_mat + w_mat.transpose()) * 0.5;
        if !w_mat.iter().chain(w_vec.iter()).all(|v| v.is_finite()) {
            return Err(EqpRejection::Singular);
        }
        Ok(Condensed { t_mat, t_vec, w_mat, w_vec })
    }

    /// The EQP on exactly the given active set (see [`Self::solve`]), without the sign test.
    fn solve_on(
        &self,
        data: &EqpData,
        condensed: &Condensed,
        active_rows: &[(usize, Side)],
        active_bounds: &[(usize, Side)],
    ) -> std::result::Result<EqpOutcome, EqpRejection> {
        let EqpData { hessian, blocks, g, jac, c, cl, cu, x, xl, xu, .. } = *data;
        let Condensed { t_mat, t_vec, w_mat, w_vec } = condensed;
        let (n, nu) = (x.len(), self.controls.len());
        let jv = jac.values();
        // C Δu = d: the active rows that are neither initial nor dynamics rows, and the active
        // bounds, through T.
        let others: Vec<(usize, Side)> = active_rows.iter().copied().filter(|&(i, _)| self.role[i] == Role::Other).collect();
        let mc = others.len() + active_bounds.len();
        let mut c_mat = DMatrix::<f64>::zeros(mc, nu);
        let mut d_vec = DVector::<f64>::zeros(mc);
        for (a, &(i, side)) in others.iter().enumerate() {
            let mut rhs = if side == Side::Upper { cu[i] } else { cl[i] } - c[i];
            for &(col, k) in &self.rows[i] {
                for o in 0..nu {
                    c_mat[(a, o)] += jv[k] * t_mat[(col, o)];
                }
                rhs -= jv[k] * t_vec[col];
            }
            d_vec[a] = rhs;
        }
        for (b, &(j, side)) in active_bounds.iter().enumerate() {
            let a = others.len() + b;
            c_mat.set_row(a, &t_mat.row(j));
            d_vec[a] = if side == Side::Upper { xu[j] } else { xl[j] } - x[j] - t_vec[j];
        }
        if !c_mat.iter().chain(d_vec.iter()).all(|v| v.is_finite()) {
            return Err(EqpRejection::Singular);
        }

        // Δu = Δu_p + Zv: Δu_p the least-squares solution of CΔu = d, Z a basis of C's null space
        // (eigenvectors of CᵀC with eigenvalue ≤ 10⁻¹² of the largest).
        let (du_p, pinv, z) = if mc == 0 {
            (DVector::zeros(nu), DMatrix::zeros(nu, 0), DMatrix::identity(nu, nu))
        } else {
            let svd = c_mat.clone().svd(true, true);
            let eps = 1e-10 * svd.singular_values.max().max(f64::MIN_POSITIVE);
            let Ok(pinv) = svd.pseudo_inverse(eps) else { return Err(EqpRejection::Singular) };
            let du_p = &pinv * &d_vec;
            if (&c_mat * &du_p - &d_vec).amax() > 1e-8 * (1.0 + d_vec.amax()) {
                return Err(EqpRejection::Singular);
            }
            let eigen = SymmetricEigen::new(c_mat.tr_mul(&c_mat));
            let top = eigen.eigenvalues.max().max(f64::MIN_POSITIVE);
            let free: Vec<usize> = (0..nu).filter(|&k| eigen.eigenvalues[k] <= 1e-12 * top).collect();
            let z = DMatrix::from_fn(nu, free.len(), |i, k| eigen.eigenvectors[(i, free[k])]);
            (du_p, pinv, z)
        };
        let du = if z.ncols() == 0 {
            du_p
        } else {
            let reduced = z.tr_mul(&(w_mat * &z));
            let reduced = (&reduced + reduced.transpose()) * 0.5;
            match reduced.clone().cholesky() {
                Some(chol) => {
                    let rhs = z.tr_mul(&(w_mat * &du_p + w_vec));
                    &du_p - &z * chol.solve(&rhs)
                }
                None => return self.curvature_step(data, active_rows, condensed, &z, reduced),
            }
        };
        let p = t_mat * &du + t_vec;
        if !p.iter().all(|v| v.is_finite()) {
            return Err(EqpRejection::Singular);
        }

        // Multipliers: C's rows by least squares, Cᵀy = −(WΔu + w); then the dynamics and initial
        // rows backwards from stationarity in the state each defines.
        let y = -(pinv.transpose() * (w_mat * &du + w_vec));
        let mut row_multipliers = vec![0.0; c.len()];
        let mut bound_multipliers = vec![0.0; n];
        for (a, &(i, _)) in others.iter().enumerate() {
            row_multipliers[i] = y[a];
        }
        for (b, &(j, _)) in active_bounds.iter().enumerate() {
            bound_multipliers[j] = y[others.len() + b];
        }
        // v = Hp + ∇f + Σ_(C's rows) J_iᵀy_i + z.
        let mut v = DVector::from_column_slice(g);
        for (h, vars) in hessian.iter().zip(blocks) {
            let hp = h * DVector::from_fn(vars.len(), |a, _| p[vars[a]]);
            for (a, &j) in vars.iter().enumerate() {
                v[j] += hp[a];
            }
        }
        for &(i, _) in &others {
            for &(col, k) in &self.rows[i] {
                v[col] += jv[k] * row_multipliers[i];
            }
        }
        for (j, z) in bound_multipliers.iter().enumerate() {
            v[j] += z;
        }
        let groups: Vec<&Vec<usize>> =
            std::iter::once(&self.layout.initial_rows).chain(self.layout.stages.iter().map(|s| &s.dynamics_rows)).collect();
        for rows in groups.into_iter().rev() {
            for &r in rows {
                if let Some(&(defined, _)) = self.rows[r].iter().find(|&&(col, _)| self.is_defined_by(r, col)) {
                    row_multipliers[r] = -v[defined];
                }
            }
            for &r in rows {
                for &(col, k) in &self.rows[r] {
                    v[col] += jv[k] * row_multipliers[r];
                }
            }
        }
        Ok(EqpOutcome::Newton(EqpSolution { step: p.as_slice().to_vec(), row_multipliers, bound_multipliers }))
    }

    /// The QP's step moved along the most negative eigenvector of the reduced Hessian `reduced`
    /// (over the null-space basis `z` of the active constraints), downhill for the model
    /// ½ΔuᵀWΔu + wᵀΔu at the QP's step, to the first inactive linearization or bound it reaches.
    fn curvature_step(
        &self,
        data: &EqpData,
        active_rows: &[(usize, Side)],
        condensed: &Condensed,
        z: &DMatrix<f64>,
        reduced: DMatrix<f64>,
    ) -> std::result::Result<EqpOutcome, EqpRejection> {
        let Condensed { t_mat, w_mat, w_vec, .. } = condensed;
        let eigen = SymmetricEigen::new(reduced);
        let k = eigen.eigenvalues.imin();
        let mut d = z * eigen.eigenvectors.column(k);
        let base = DVector::from_column_slice(data.qp_step);
        let u_qp = DVector::from_iterator(self.controls.len(), self.controls.iter().map(|&j| base[j]));
        if d.dot(&(w_mat * &u_qp + w_vec)) > 0.0 {
            d = -d;
        }
        let direction = t_mat * d;
        match self.step_limit(data, active_rows, &base, &direction) {
            Some(beta) if beta.is_finite() && beta * direction.amax() > 1e-3 * base.amax() => {
                Ok(EqpOutcome::Curvature((base + direction * beta).as_slice().to_vec()))
            }
            _ => Err(EqpRejection::Inertia),
        }
    }

    /// The largest β ≥ 0 (∞ if none) for which base + β·direction satisfies the linearizations of the
    /// rows outside `active_rows` (other than initial and dynamics rows) and the bounds, within the
    /// slack; `None` if base itself does not.
    fn step_limit(&self, data: &EqpData, active_rows: &[(usize, Side)], base: &DVector<f64>, direction: &DVector<f64>) -> Option<f64> {
        let EqpData { jac, c, cl, cu, x, xl, xu, tol, .. } = *data;
        let (mut jb, mut jd) = (vec![0.0; c.len()], vec![0.0; c.len()]);
        jac.mul_add(base.as_slice(), &mut jb);
        jac.mul_add(direction.as_slice(), &mut jd);
        let mut active = vec![false; c.len()];
        for &(i, _) in active_rows {
            active[i] = true;
        }
        let mut beta = f64::INFINITY;
        let mut limit = |at: f64, v0: f64, dv: f64, lo: f64, up: f64| -> bool {
            let slack = tol * (1.0 + at.abs());
            let (lo, up) = (lo - slack, up + slack);
            if v0 < lo || v0 > up {
                return false;
            }
            if dv > 0.0 && up.is_finite() {
                beta = beta.min((up - v0) / dv);
            } else if dv < 0.0 && lo.is_finite() {
                beta = beta.min((lo - v0) / dv);
            }
            true
        };
        for i in (0..c.len()).filter(|&i| !active[i] && self.role[i] == Role::Other) {
            if !limit(c[i], c[i] + jb[i], jd[i], cl[i], cu[i]) {
                return None;
            }
        }
        for j in 0..x.len() {
            if !limit(x[j], x[j] + base[j], direction[j], xl[j], xu[j]) {
                return None;
            }
        }
        Some(beta.max(0.0))
    }

    /// Whether `col` is the state that row `r` (an initial or dynamics row) defines.
    fn is_defined_by(&self, r: usize, col: usize) -> bool {
        match (self.role[r], self.variable[col]) {
            (Role::Initial, Variable::State(0, i)) => self.layout.initial_rows.get(i) == Some(&r),
            (Role::Dynamics(k), Variable::State(s, i)) => s == k + 1 && self.layout.stages[k].dynamics_rows.get(i) == Some(&r),
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    //! The condensed EQP against a dense solve of the KKT system of the same equality-constrained
    //! QP (nalgebra's LU of [H Aᵀ; A 0], which knows nothing of stages), on a three-stage problem
    //! with two states and one control per stage, an indefinite Hessian, one active row on a state
    //! of the last stage and one active control bound.

    use super::*;
    use crate::optim::stage_layout::Stage;

    /// Variables [s₀ (2), u₀, s₁ (2), u₁, s₂ (2), u₂, s₃ (2)]; rows: initial (0, 1), dynamics of
    /// stage k (2 + 2k, 3 + 2k), then the row s₃,₀ + s₃,₁ ≤ 1 (8) and the row u₀ − u₁ ≤ 5 (9).
    struct Case {
        layout: StageLayout,
        jac: SparseMatrix,
        equality: Vec<bool>,
        hessian: Vec<DMatrix<f64>>,
        blocks: Vec<Vec<usize>>,
        g: Vec<f64>,
        c: Vec<f64>,
        cl: Vec<f64>,
        cu: Vec<f64>,
        x: Vec<f64>,
        xl: Vec<f64>,
        xu: Vec<f64>,
    }

    fn case(curvature: f64) -> Case {
        let stages: Vec<Stage> = (0..3)
            .map(|k| Stage { states: vec![3 * k, 3 * k + 1], controls: vec![3 * k + 2], dynamics_rows: vec![2 + 2 * k, 3 + 2 * k] })
            .collect();
        let layout = StageLayout { initial_rows: vec![0, 1], stages, final_states: vec![9, 10] };
        let a = [[0.9, 0.2], [-0.3, 1.1]];
        let b = [0.1, 0.7];
        let mut entries = vec![(0, 0), (1, 1)];
        let mut values = vec![1.0, 1.0];
        for k in 0..3 {
            for i in 0..2 {
                let r = 2 + 2 * k + i;
                entries.push((r, 3 * (k + 1) + i));
                values.push(1.0);
                for (j, a_ij) in a[i].iter().enumerate() {
                    entries.push((r, 3 * k + j));
                    values.push(-a_ij * (1.0 + 0.1 * k as f64));
                }
                entries.push((r, 3 * k + 2));
                values.push(-b[i]);
            }
        }
        entries.extend([(8, 9), (8, 10), (9, 2), (9, 5)]);
        values.extend([1.0, 1.0, 1.0, -1.0]);
        let mut jac = SparseMatrix::from_entries("test Jacobian", 10, 11, &entries).unwrap();
        jac.set_values(&values).unwrap();
        let equality = (0..10).map(|r| r < 8).collect();
        // Blocks: indefinite state curvature (−curvature), positive control curvature.
        let block = |k: usize| {
            let mut m = DMatrix::from_row_slice(3, 3, &[-curvature, 0.3, 0.1, 0.3, 0.5, 0.05, 0.1, 0.05, 1.0 + 0.2 * k as f64]);
            m[(1, 1)] += 0.1 * k as f64;
            m
        };
        let hessian = vec![block(0), block(1), block(2), DMatrix::from_row_slice(2, 2, &[0.4, -0.1, -0.1, 0.2])];
        let blocks = vec![vec![0, 1, 2], vec![3, 4, 5], vec![6, 7, 8], vec![9, 10]];
        let g = vec![0.1, -0.2, 0.3, 0.05, 0.4, -0.6, 0.2, -0.1, 0.25, -1.0, -1.5];
        let c = vec![0.01, -0.02, 0.03, 0.0, -0.01, 0.02, 0.0, 0.01, 0.95, 0.0];
        let (mut cl, mut cu) = (vec![0.0; 10], vec![0.0; 10]);
        cl[8] = f64::NEG_INFINITY;
        cu[8] = 1.0;
        cl[9] = f64::NEG_INFINITY;
        cu[9] = 5.0;
        let x = vec![0.0, 0.0, 0.3, 0.1, 0.1, 0.5, 0.2, 0.0, -0.2, 0.5, 0.45];
        let mut xl = vec![f64::NEG_INFINITY; 11];
        let mut xu = vec![f64::INFINITY; 11];
        for k in 0..3 {
            xl[3 * k + 2] = -0.5;
            xu[3 * k + 2] = 0.5;
        }
        Case { layout, jac, equality, hessian, blocks, g, c, cl, cu, x, xl, xu }
    }

    fn data<'a>(case: &'a Case, qp_step: &'a [f64]) -> EqpData<'a> {
        EqpData {
            hessian: &case.hessian,
            blocks: &case.blocks,
            g: &case.g,
            jac: &case.jac,
            c: &case.c,
            cl: &case.cl,
            cu: &case.cu,
            x: &case.x,
            xl: &case.xl,
            xu: &case.xu,
            qp_step,
            tol: 1e-9,
        }
    }

    fn dense(case: &Case) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut h = DMatrix::zeros(11, 11);
        for (m, vars) in case.hessian.iter().zip(&case.blocks) {
            for (a, &i) in vars.iter().enumerate() {
                for (b, &j) in vars.iter().enumerate() {
                    h[(i, j)] += m[(a, b)];
                }
            }
        }
        let mut j = DMatrix::zeros(10, 11);
        for (r, col, k) in case.jac.iter_nonzeros() {
            j[(r, col)] += case.jac.values()[k];
        }
        (h, j)
    }

    /// The active set: the equalities, row 8 at its upper bound, u₅ (variable 5) at its upper bound.
    const ROWS: [(usize, Side); 9] = [
        (0, Side::Equality),
        (1, Side::Equality),
        (2, Side::Equality),
        (3, Side::Equality),
        (4, Side::Equality),
        (5, Side::Equality),
        (6, Side::Equality),
        (7, Side::Equality),
        (8, Side::Upper),
    ];
    const BOUNDS: [(usize, Side); 1] = [(5, Side::Upper)];

    #[test]
    fn newton_step_and_multipliers_equal_the_dense_kkt_solution() {
        let case = case(0.2);
        let eqp = CondensedEqp::new(&case.layout, &case.jac, &case.equality).unwrap();
        let zero = vec![0.0; 11];
        let outcome = eqp.solve(&data(&case, &zero), &ROWS, &BOUNDS).unwrap();
        let EqpOutcome::Newton(solution) = outcome else { panic!("expected Newton's step, got {outcome:?}") };

        // Dense reference: [H Aᵀ; A 0] [p; y] = [−g; r].
        let (h, j) = dense(&case);
        let mut a_rows: Vec<DVector<f64>> = ROWS.iter().map(|&(i, _)| j.row(i).transpose()).collect();
        a_rows.push(DVector::from_fn(11, |k, _| f64::from(u8::from(k == 5))));
        let a = DMatrix::from_columns(&a_rows).transpose();
        let m = a.nrows();
        let mut kkt = DMatrix::zeros(11 + m, 11 + m);
        kkt.view_mut((0, 0), (11, 11)).copy_from(&h);
        kkt.view_mut((0, 11), (11, m)).copy_from(&a.transpose());
        kkt.view_mut((11, 0), (m, 11)).copy_from(&a);
        let mut rhs = DVector::zeros(11 + m);
        for k in 0..11 {
            rhs[k] = -case.g[k];
        }
        for (a_i, &(i, side)) in ROWS.iter().enumerate() {
            rhs[11 + a_i] = if side == Side::Upper { case.cu[i] } else { case.cl[i] } - case.c[i];
        }
        rhs[11 + ROWS.len()] = case.xu[5] - case.x[5];
        let reference = kkt.lu().solve(&rhs).unwrap();
        for k in 0..11 {
            assert!((solution.step[k] - reference[k]).abs() < 1e-10, "step {k}: {} vs {}", solution.step[k], reference[k]);
        }
        for (a_i, &(i, _)) in ROWS.iter().enumerate() {
            let y = reference[11 + a_i];
            assert!((solution.row_multipliers[i] - y).abs() < 1e-9, "row {i}: {} vs {y}", solution.row_multipliers[i]);
        }
        assert!((solution.bound_multipliers[5] - reference[11 + ROWS.len()]).abs() < 1e-9);
        // The reference's reduced Hessian is positive definite here (else the branch is wrong).
        assert!(solution.row_multipliers[8] > 0.0 && solution.bound_multipliers[5] > 0.0, "{solution:?}");
    }

    #[test]
    fn negative_reduced_curvature_moves_along_it_to_the_next_constraint() {
        // Active: the equalities and u₁'s bound; a negative curvature in u₀ makes the reduced
        // Hessian over (u₀, u₂) indefinite.
        // Row 8's bound moved to 10 and the control bounds to ±2, so that the convex case's Newton
        // step is a feasible base.
        let loosen = |case: &mut Case| {
            case.cu[8] = 10.0;
            for k in [2, 8] {
                case.xl[k] = -2.0;
                case.xu[k] = 2.0;
            }
        };
        let mut case = case(0.2);
        case.hessian[0][(2, 2)] = -5.0;
        loosen(&mut case);
        let eqp = CondensedEqp::new(&case.layout, &case.jac, &case.equality).unwrap();
        let rows = &ROWS[..8];
        // A base step that satisfies these constraints: Newton's step of the convex case.
        let mut convex = self::case(0.2);
        loosen(&mut convex);
        let zero = vec![0.0; 11];
        let EqpOutcome::Newton(base) =
            eqp.solve_on(&data(&convex, &zero), &eqp.condense(&data(&convex, &zero)).unwrap(), rows, &BOUNDS).unwrap()
        else {
            panic!()
        };
        let outcome = eqp.solve(&data(&case, &base.step), rows, &BOUNDS).unwrap();
        let EqpOutcome::Curvature(step) = outcome else { panic!("expected a curvature step, got {outcome:?}") };
        let (h, j) = dense(&case);
        let d = DVector::from_iterator(11, step.iter().zip(&base.step).map(|(s, b)| s - b));
        assert!(d.amax() > 1e-6, "the step did not move");
        // Along negative curvature, keeping the active constraints.
        assert!(d.dot(&(&h * &d)) < 0.0, "dᵀHd = {}", d.dot(&(&h * &d)));
        for &(i, _) in rows {
            assert!(j.row(i).transpose().dot(&d).abs() < 1e-10, "row {i} moved");
        }
        assert!(d[5].abs() < 1e-12, "the active bound moved");
        // Downhill for the model at the base: gᵀd + (H base)ᵀd ≤ 0.
        let g = DVector::from_column_slice(&case.g);
        assert!((&g + &h * DVector::from_column_slice(&base.step)).dot(&d) <= 0.0);
        // To the next constraint: one inactive row or bound reached, none passed.
        let p = DVector::from_column_slice(&step);
        let jp = &j * &p;
        let values = [case.c[8] + jp[8] - case.cu[8], case.c[9] + jp[9] - case.cu[9]];
        let controls = [case.x[2] + p[2], case.x[8] + p[8]];
        // (within the slack 10⁻⁹ (1 + |value|) of the ratio test)
        assert!(values.iter().all(|v| *v <= 1e-8) && controls.iter().all(|u| u.abs() <= 2.0 + 1e-8), "{values:?} {controls:?}");
        let reached = values.iter().any(|v| v.abs() < 1e-8) || controls.iter().any(|u| (u.abs() - 2.0).abs() < 1e-8);
        assert!(reached, "no constraint reached: {values:?} {controls:?}");
    }

    #[test]
    fn a_wrong_signed_multiplier_drops_its_constraint() {
        // u₂ (variable 8, at −0.2) declared at its upper bound 0.5, where the objective pushes it
        // down: Newton's step on that set gives the bound a negative multiplier, and it is dropped —
        // the result is the step without it.
        let case = case(0.2);
        let eqp = CondensedEqp::new(&case.layout, &case.jac, &case.equality).unwrap();
        let zero = vec![0.0; 11];
        let EqpOutcome::Newton(expected) = eqp.solve(&data(&case, &zero), &ROWS, &BOUNDS).unwrap() else { panic!() };
        let EqpOutcome::Newton(forced) = eqp
            .solve_on(&data(&case, &zero), &eqp.condense(&data(&case, &zero)).unwrap(), &ROWS, &[(5, Side::Upper), (8, Side::Upper)])
            .unwrap()
        else {
            panic!()
        };
        assert!(forced.bound_multipliers[8] < 0.0, "the set-up should give a wrong sign: {}", forced.bound_multipliers[8]);
        let outcome = eqp.solve(&data(&case, &zero), &ROWS, &[(5, Side::Upper), (8, Side::Upper)]).unwrap();
        let EqpOutcome::Newton(solution) = outcome else { panic!("{outcome:?}") };
        for k in 0..11 {
            assert!((solution.step[k] - expected.step[k]).abs() < 1e-10);
        }
        assert_eq!(solution.bound_multipliers[8], 0.0);
    }

    #[test]
    fn a_layout_that_breaks_the_contract_is_refused() {
        let case = case(0.2);
        let mut layout = case.layout.clone();
        // Stage 1's dynamics rows listed as stage 0's: they have entries on stage 1's variables.
        layout.stages[0].dynamics_rows = vec![4, 5];
        assert!(CondensedEqp::new(&layout, &case.jac, &case.equality).is_err());
        let mut layout = case.layout.clone();
        layout.initial_rows = vec![0];
        assert!(CondensedEqp::new(&layout, &case.jac, &case.equality).is_err());
        let mut equality = case.equality.clone();
        equality[3] = false;
        assert!(CondensedEqp::new(&case.layout, &case.jac, &equality).is_err());
        let mut layout = case.layout.clone();
        layout.stages[2].controls.push(0);
        assert!(CondensedEqp::new(&layout, &case.jac, &case.equality).is_err(), "a variable listed twice");
    }
}
