//! The smooth nonlinear program the SQP method solves, as a trait the caller implements.
//!
//! ```text
//!   minimize    f(x)                 x ∈ ℝⁿ
//!   subject to  c_L ≤ c(x) ≤ c_U     c: ℝⁿ → ℝᵐ   (row i is an equality where c_L,i = c_U,i)
//!               x_L ≤ x ≤ x_U        (entries may be ±∞)
//! ```
//!
//! The layout is IPOPT's (Wächter & Biegler, *On the implementation of an interior-point filter
//! line-search algorithm for large-scale nonlinear programming*, Math. Program. 106, 2006), familiar
//! from CasADi: one constraint function with two-sided bounds, and sparse derivatives given as a
//! fixed list of (row, column) entries whose values are written in the same order at every iterate.
//!
//! **Multipliers** follow the same convention. The Lagrangian is
//! L(x, λ, z) = f(x) + λᵀc(x) + zᵀx, and at a KKT point ∇f + J(x)ᵀλ + z = 0 with λᵢ ≥ 0 where the
//! upper bound c_U,i is active, λᵢ ≤ 0 where the lower bound is active, λᵢ = 0 where neither is, and
//! the same for the bound multipliers z with x_U and x_L (Nocedal & Wright, *Numerical Optimization*,
//! 2nd ed., §12.3, with the signs of two-sided constraints folded into one multiplier).

use std::ops::Range;

use super::stage_layout::StageLayout;
use crate::error::{Error, Result};

/// The sizes of a nonlinear program.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NlpDims {
    /// Variables n.
    pub variables: usize,
    /// Constraint functions m (equalities and inequalities together).
    pub constraints: usize,
}

/// A smooth nonlinear program (see the [module documentation](self) for the form and the signs).
///
/// The structure methods ([`Nlp::dims`], the bounds, [`Nlp::jacobian_structure`],
/// [`Nlp::hessian_structure`], [`Nlp::hessian_blocks`]) are called once per solve; they must describe
/// the same problem for as long as it is solved. The value methods write into buffers the solver owns
/// and may keep state between calls (`&mut self`): the SQP method evaluates [`Nlp::objective`] and
/// [`Nlp::constraints`] at every trial point of its line search, and the accepted point is always
/// the last one so evaluated; it then calls [`Nlp::gradient`], [`Nlp::jacobian_values`] and (at the
/// start of the next iteration) [`Nlp::hessian_values`] at that same `x`. A problem whose
/// constraints come from an integration (multiple shooting) can therefore compute the sensitivities
/// together with the values and hand them out from a cache keyed by `x`.
///
/// Values that are not finite (a diverging integration) are allowed: the line search rejects such a
/// trial point and shortens the step.
pub trait Nlp {
    /// The numbers of variables and constraints.
    fn dims(&self) -> NlpDims;

    /// Writes the variable bounds x_L, x_U (length n; ±∞ for none). Default: no bounds.
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
    }

    /// Writes the constraint bounds c_L, c_U (length m; ±∞ for none; equal for an equality).
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]);

    /// The objective f(x).
    fn objective(&mut self, x: &[f64]) -> f64;

    /// Writes the gradient ∇f(x) (length n).
    fn gradient(&mut self, x: &[f64], gradient: &mut [f64]);

    /// Writes the constraint values c(x) (length m).
    fn constraints(&mut self, x: &[f64], values: &mut [f64]);

    /// The entries (row i < m, column j < n) of the constraint Jacobian J = ∂c/∂x that may be
    /// nonzero, in the order [`Nlp::jacobian_values`] writes them. An entry listed twice has the sum
    /// of its two values.
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;

    /// Writes the values of the entries of [`Nlp::jacobian_structure`] at `x`, in its order.
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]);

    /// The entries (i, j) of the Hessian of the Lagrangian ∇²ₓₓL = ∇²f + Σᵢ λᵢ ∇²cᵢ that may be
    /// nonzero, one triangle only (an entry (i, j) stands for (j, i) too), in the order
    /// [`Nlp::hessian_values`] writes them. `None` (the default): the problem gives no second
    /// derivatives, and the solver uses a quasi-Newton approximation.
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        None
    }

    /// Writes the values of the entries of [`Nlp::hessian_structure`] at (`x`, `lambda`): the exact
    /// Hessian of the Lagrangian, or an approximation of it such as a Gauss–Newton matrix. Called
    /// only if [`Nlp::hessian_structure`] is `Some`.
    fn hessian_values(&mut self, x: &[f64], lambda: &[f64], values: &mut [f64]) {
        let _ = (x, lambda);
        values.fill(0.0);
    }

    /// A partition of the variables into ranges within which the Hessian of the Lagrangian may be
    /// dense and between which it is zero — for direct multiple shooting, one block per shooting
    /// node (its state and control), since the Lagrangian is a sum of terms each of which depends on
    /// one node only (the continuity constraints x_{k+1} − F(x_k, u_k) are linear in x_{k+1}).
    /// Quasi-Newton updates are then made block by block (partitioned BFGS, Griewank & Toint 1982),
    /// which keeps the QP's quadratic term block-diagonal and sparse.
    ///
    /// `None` (the default): the blocks are the connected components of
    /// [`Nlp::hessian_structure`] if there is one, else one dense block of all variables (fine for
    /// tens of variables, not for thousands). Ranges that overlap, leave a gap or reach past n are
    /// refused by the solver.
    fn hessian_blocks(&self) -> Option<Vec<Range<usize>>> {
        None
    }

    /// The stages of an optimal-control problem — states, controls, initial and dynamics rows —
    /// if it is one ([`StageLayout`], whose contract the solver checks when it uses it). With it
    /// and [`crate::optim::SqpSettingsBuilder::eqp_step`], the SQP replaces the QP's step by
    /// Newton's step on the QP's active set where it can ([`super::eqp`]). `None` (the default):
    /// the QP's step.
    fn stage_layout(&self) -> Option<StageLayout> {
        None
    }
}

/// What a solver reads of a problem before its first iterate: the sizes and the bounds, checked
/// together with the starting point and multipliers.
pub(crate) struct StartingData {
    pub(crate) dims: NlpDims,
    pub(crate) xl: Vec<f64>,
    pub(crate) xu: Vec<f64>,
    pub(crate) cl: Vec<f64>,
    pub(crate) cu: Vec<f64>,
}

impl StartingData {
    /// Reads the sizes and bounds of `problem` and checks them with `x0` (n finite values) and the
    /// multipliers (λ₀: m, z₀: n finite values), if given.
    pub(crate) fn read<P: Nlp + ?Sized>(problem: &P, x0: &[f64], multipliers: Option<(&[f64], &[f64])>) -> Result<Self> {
        let dims = problem.dims();
        let (n, m) = (dims.variables, dims.constraints);
        crate::error::ensure_len("initial point x0", x0, n)?;
        crate::error::ensure_finite("initial point x0", x0)?;
        let (mut xl, mut xu, mut cl, mut cu) = (vec![0.0; n], vec![0.0; n], vec![0.0; m], vec![0.0; m]);
        problem.variable_bounds(&mut xl, &mut xu);
        problem.constraint_bounds(&mut cl, &mut cu);
        check_bounds("variable", &xl, &xu)?;
        check_bounds("constraint", &cl, &cu)?;
        if let Some((lambda0, z0)) = multipliers {
            crate::error::ensure_len("initial constraint multipliers", lambda0, m)?;
            crate::error::ensure_len("initial bound multipliers", z0, n)?;
            crate::error::ensure_finite("initial constraint multipliers", lambda0)?;
            crate::error::ensure_finite("initial bound multipliers", z0)?;
        }
        Ok(Self { dims, xl, xu, cl, cu })
    }
}

/// Checks bounds as the solvers read them: no NaN, lower ≤ upper, lower below +∞ and upper above −∞
/// (`what` names them in the error: "variable" or "constraint").
fn check_bounds(what: &str, lower: &[f64], upper: &[f64]) -> Result<()> {
    for (i, (&l, &u)) in lower.iter().zip(upper).enumerate() {
        if l.is_nan() || u.is_nan() {
            return Err(Error::NotFinite { what: format!("{what} bound {i}"), value: f64::NAN });
        }
        if l > u || l == f64::INFINITY || u == f64::NEG_INFINITY {
            return Err(Error::OutOfRange {
                what: format!("lower {what} bound {i}"),
                requirement: format!("at most the upper bound {u} and below +∞"),
                value: l,
            });
        }
    }
    Ok(())
}
