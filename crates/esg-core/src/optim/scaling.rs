//! Diagonal scaling of a nonlinear program: the solvers see the problem in units in which its
//! variables, rows and objective are of order one, so that their absolute tolerances and the
//! Hessian's regularization mean the same for a millimetre robot as for a metre one.
//!
//! With positive scales d (variables), r (constraint rows) and σ (objective), the scaled program
//! in x̃ = x / d is
//!
//! ```text
//!   minimize f̃(x̃) = f(d ⊙ x̃) / σ   subject to   c_L / r ≤ c(d ⊙ x̃) / r ≤ c_U / r,   x_L / d ≤ x̃ ≤ x_U / d
//! ```
//!
//! whose derivatives are ∇f̃ = d ⊙ ∇f / σ, J̃ᵢⱼ = Jᵢⱼ dⱼ / rᵢ and ∇²L̃ᵢⱼ = dᵢ ∇²Lᵢⱼ(x, λ) dⱼ / σ with
//! λᵢ = σ λ̃ᵢ / rᵢ. Its KKT points are those of the original with λ = σ λ̃ / r and z = σ z̃ / d
//! (the stationarity ∇f̃ + J̃ᵀλ̃ + z̃ = (d / σ) ⊙ (∇f + Jᵀλ + z)); the scaling changes what the
//! solver's tolerances measure, not the solution (Betts, *Practical Methods for Optimal Control
//! Using Nonlinear Programming*, 2nd ed., SIAM 2010, §1.16; IPOPT applies the same transformation
//! with scales of its own choosing, Wächter & Biegler, Math. Program. 106, 2006, §3.8).
//!
//! Scales that are powers of two make the transformation exact in floating point: x̃ · d
//! reproduces x bit for bit, and a Jacobian entry +1 whose row and column have the same scale
//! stays +1 (as [`crate::optim::StageLayout`] requires of the dynamics rows).

use std::ops::Range;

use super::problem::{Nlp, NlpDims};
use super::solution::SqpSolution;
use super::stage_layout::StageLayout;
use crate::error::{Error, Result};

/// The scales d, r and σ of a program (see the [module documentation](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct NlpScaling {
    variables: Vec<f64>,
    constraints: Vec<f64>,
    objective: f64,
}

impl NlpScaling {
    /// Scales `variables` (d, one per variable), `constraints` (r, one per row) and `objective`
    /// (σ), each positive and finite.
    pub fn new(variables: Vec<f64>, constraints: Vec<f64>, objective: f64) -> Result<Self> {
        let check = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::OutOfRange {
                    what: format!("{what} scale of a nonlinear program"),
                    requirement: "positive and finite".into(),
                    value: v,
                })
            }
        };
        variables.iter().try_for_each(|&v| check("variable", v))?;
        constraints.iter().try_for_each(|&v| check("constraint", v))?;
        check("objective", objective)?;
        Ok(Self { variables, constraints, objective })
    }

    /// The variable scales d.
    pub fn variables(&self) -> &[f64] {
        &self.variables
    }
    /// The constraint scales r.
    pub fn constraints(&self) -> &[f64] {
        &self.constraints
    }
    /// The objective scale σ.
    pub fn objective(&self) -> f64 {
        self.objective
    }

    /// x̃ = x / d.
    pub fn scale_point(&self, x: &[f64]) -> Vec<f64> {
        x.iter().zip(&self.variables).map(|(x, d)| x / d).collect()
    }

    /// The scaled program's multipliers λ̃ = λ r / σ, z̃ = z d / σ.
    pub fn scale_multipliers(&self, lambda: &[f64], z: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let s = self.objective;
        (
            lambda.iter().zip(&self.constraints).map(|(l, r)| l * r / s).collect(),
            z.iter().zip(&self.variables).map(|(z, d)| z * d / s).collect(),
        )
    }

    /// A solution of the scaled program in the original units: x = d x̃, λ = σ λ̃ / r,
    /// z = σ z̃ / d, f = σ f̃. Its [`SqpSolution::residuals`] stay those of the scaled program
    /// (the measures its tolerances were tested on).
    pub fn unscale_solution(&self, solution: &mut SqpSolution) {
        let s = self.objective;
        solution.x.iter_mut().zip(&self.variables).for_each(|(x, d)| *x *= d);
        solution.lambda.iter_mut().zip(&self.constraints).for_each(|(l, r)| *l = s * *l / r);
        solution.z.iter_mut().zip(&self.variables).for_each(|(z, d)| *z = s * *z / d);
        solution.objective *= s;
    }
}

/// `problem` as seen in the units of `scaling` (see the [module documentation](self)): an
/// [`Nlp`] that any of esg's solvers takes; its solution goes back with
/// [`NlpScaling::unscale_solution`].
pub struct ScaledNlp<'a, P: Nlp + ?Sized> {
    problem: &'a mut P,
    scaling: &'a NlpScaling,
    /// dⱼ / rᵢ per Jacobian entry.
    jacobian_factors: Vec<f64>,
    /// dᵢ dⱼ / σ per Hessian entry (empty without second derivatives).
    hessian_factors: Vec<f64>,
    /// The unscaled point of the last call.
    x: Vec<f64>,
    /// The unscaled multipliers of the last Hessian.
    lambda: Vec<f64>,
}

impl<'a, P: Nlp + ?Sized> ScaledNlp<'a, P> {
    /// `problem` scaled by `scaling`, whose lengths must be its dimensions.
    pub fn new(problem: &'a mut P, scaling: &'a NlpScaling) -> Result<Self> {
        let NlpDims { variables, constraints } = problem.dims();
        crate::error::ensure_count("variable scales", scaling.variables.len(), variables)?;
        crate::error::ensure_count("constraint scales", scaling.constraints.len(), constraints)?;
        let (d, r, s) = (&scaling.variables, &scaling.constraints, scaling.objective);
        let jacobian_factors = problem.jacobian_structure().iter().map(|&(i, j)| d[j] / r[i]).collect();
        let hessian_factors = problem.hessian_structure().map_or_else(Vec::new, |e| e.iter().map(|&(i, j)| d[i] * d[j] / s).collect());
        Ok(Self { problem, scaling, jacobian_factors, hessian_factors, x: vec![0.0; variables], lambda: vec![0.0; constraints] })
    }

    fn unscale(&mut self, x: &[f64]) {
        self.x.iter_mut().zip(x.iter().zip(&self.scaling.variables)).for_each(|(out, (x, d))| *out = x * d);
    }
}

impl<P: Nlp + ?Sized> Nlp for ScaledNlp<'_, P> {
    fn dims(&self) -> NlpDims {
        self.problem.dims()
    }

    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.problem.variable_bounds(lower, upper);
        for ((l, u), d) in lower.iter_mut().zip(upper.iter_mut()).zip(&self.scaling.variables) {
            *l /= d;
            *u /= d;
        }
    }

    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.problem.constraint_bounds(lower, upper);
        for ((l, u), r) in lower.iter_mut().zip(upper.iter_mut()).zip(&self.scaling.constraints) {
            *l /= r;
            *u /= r;
        }
    }

    fn objective(&mut self, x: &[f64]) -> f64 {
        self.unscale(x);
        self.problem.objective(&self.x) / self.scaling.objective
    }

    fn gradient(&mut self, x: &[f64], gradient: &mut [f64]) {
        self.unscale(x);
        self.problem.gradient(&self.x, gradient);
        let s = self.scaling.objective;
        gradient.iter_mut().zip(&self.scaling.variables).for_each(|(g, d)| *g = *g * d / s);
    }

    fn constraints(&mut self, x: &[f64], values: &mut [f64]) {
        self.unscale(x);
        self.problem.constraints(&self.x, values);
        values.iter_mut().zip(&self.scaling.constraints).for_each(|(c, r)| *c /= r);
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.problem.jacobian_structure()
    }

    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) {
        self.unscale(x);
        self.problem.jacobian_values(&self.x, values);
        values.iter_mut().zip(&self.jacobian_factors).for_each(|(v, f)| *v *= f);
    }

    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        self.problem.hessian_structure()
    }

    fn hessian_values(&mut self, x: &[f64], lambda: &[f64], values: &mut [f64]) {
        self.unscale(x);
        let s = self.scaling.objective;
        self.lambda.iter_mut().zip(lambda.iter().zip(&self.scaling.constraints)).for_each(|(out, (l, r))| *out = s * l / r);
        self.problem.hessian_values(&self.x, &self.lambda, values);
        values.iter_mut().zip(&self.hessian_factors).for_each(|(v, f)| *v *= f);
    }

    fn hessian_blocks(&self) -> Option<Vec<Range<usize>>> {
        self.problem.hessian_blocks()
    }

    fn stage_layout(&self) -> Option<StageLayout> {
        self.problem.stage_layout()
    }
}

/// The power of two nearest to `value` (positive and finite) in the logarithm: 2^round(log₂ value).
pub(crate) fn nearest_power_of_two(value: f64) -> f64 {
    let (mantissa, exponent) = frexp(value);
    // value = m · 2^e with m in [½, 1): round up when m ≥ 1/√2.
    let e = if mantissa >= std::f64::consts::FRAC_1_SQRT_2 { exponent } else { exponent - 1 };
    f64::from(e).exp2()
}

/// value = m · 2^e with m in [½, 1) (positive normal or subnormal `value`).
fn frexp(value: f64) -> (f64, i32) {
    let e = value.log2().floor() as i32 + 1;
    let m = value / f64::from(e).exp2();
    // log2 may round across an integer; one correction step restores m in [½, 1).
    if m >= 1.0 {
        (m / 2.0, e + 1)
    } else if m < 0.5 {
        (m * 2.0, e - 1)
    } else {
        (m, e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::{SqpSettings, SqpSolver};

    /// min (x − 3·10⁴)² / 10⁸ + y  s.t.  x·y ≥ 10⁻³·10⁴ (= 10),  y ≥ 0: badly scaled on purpose.
    struct Skewed;
    impl Nlp for Skewed {
        fn dims(&self) -> NlpDims {
            NlpDims { variables: 2, constraints: 1 }
        }
        fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
            lower.copy_from_slice(&[f64::NEG_INFINITY, 0.0]);
            upper.fill(f64::INFINITY);
        }
        fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
            lower[0] = 10.0;
            upper[0] = f64::INFINITY;
        }
        fn objective(&mut self, x: &[f64]) -> f64 {
            (x[0] - 3e4).powi(2) / 1e8 + x[1]
        }
        fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
            g[0] = 2.0 * (x[0] - 3e4) / 1e8;
            g[1] = 1.0;
        }
        fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
            c[0] = x[0] * x[1];
        }
        fn jacobian_structure(&self) -> Vec<(usize, usize)> {
            vec![(0, 0), (0, 1)]
        }
        fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) {
            v[0] = x[1];
            v[1] = x[0];
        }
        fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
            Some(vec![(0, 0), (1, 0)])
        }
        fn hessian_values(&mut self, _x: &[f64], lambda: &[f64], v: &mut [f64]) {
            v[0] = 2.0 / 1e8;
            v[1] = lambda[0];
        }
    }

    /// Every value of the scaled program is the transformation of the module documentation of the
    /// original's (a hand-written second evaluation).
    #[test]
    fn values_and_derivatives_are_transformed() {
        let scaling = NlpScaling::new(vec![8192.0, 2f64.powi(-10)], vec![4.0], 0.5).unwrap();
        let mut original = Skewed;
        let xt = [1.5, 700.0];
        let x = [xt[0] * 8192.0, xt[1] * 2f64.powi(-10)];
        let lt = [0.25];
        let l = [0.5 * lt[0] / 4.0];
        let mut scaled_problem = Skewed;
        let mut scaled = ScaledNlp::new(&mut scaled_problem, &scaling).unwrap();
        assert_eq!(scaled.objective(&xt), original.objective(&x) / 0.5);
        let (mut g, mut gt) = ([0.0; 2], [0.0; 2]);
        original.gradient(&x, &mut g);
        scaled.gradient(&xt, &mut gt);
        assert_eq!(gt, [g[0] * 8192.0 / 0.5, g[1] * 2f64.powi(-10) / 0.5]);
        let (mut c, mut ct) = ([0.0], [0.0]);
        original.constraints(&x, &mut c);
        scaled.constraints(&xt, &mut ct);
        assert_eq!(ct[0], c[0] / 4.0);
        let (mut j, mut jt) = ([0.0; 2], [0.0; 2]);
        original.jacobian_values(&x, &mut j);
        scaled.jacobian_values(&xt, &mut jt);
        assert_eq!(jt, [j[0] * 8192.0 / 4.0, j[1] * 2f64.powi(-10) / 4.0]);
        let (mut h, mut ht) = ([0.0; 2], [0.0; 2]);
        original.hessian_values(&x, &l, &mut h);
        scaled.hessian_values(&xt, &lt, &mut ht);
        assert_eq!(ht, [h[0] * 8192.0 * 8192.0 / 0.5, h[1] * 8192.0 * 2f64.powi(-10) / 0.5]);
        let (mut lo, mut up) = ([0.0; 2], [0.0; 2]);
        scaled.variable_bounds(&mut lo, &mut up);
        assert_eq!((lo[1], up[0]), (0.0, f64::INFINITY));
        let (mut lo, mut up) = ([0.0], [0.0]);
        scaled.constraint_bounds(&mut lo, &mut up);
        assert_eq!(lo[0], 2.5);
    }

    /// The scaled solve reaches the optimum of the original, found by hand: on x y = 10 the
    /// objective (x − 3·10⁴)²/10⁸ + 10/x is stationary where 2 (x − 3·10⁴) x² = 10⁹, solved here by
    /// bisection; the multiplier is λ = −1/x (∂f/∂y + λ x = 0).
    #[test]
    fn scaled_solve_finds_the_original_optimum() {
        let (mut lo, mut hi) = (3e4, 4e4);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if 2.0 * (mid - 3e4) * mid * mid > 1e9 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let x_star = 0.5 * (lo + hi);
        let scaling = NlpScaling::new(vec![32768.0, 2f64.powi(-12)], vec![8.0], 2f64.powi(-12)).unwrap();
        let mut problem = Skewed;
        let x0 = scaling.scale_point(&[2e4, 1e-3]);
        let mut scaled = ScaledNlp::new(&mut problem, &scaling).unwrap();
        let mut solution = SqpSolver::new(SqpSettings::default()).solve(&mut scaled, &x0).unwrap();
        scaling.unscale_solution(&mut solution);
        let optimum = solution.optimal().unwrap();
        assert!((optimum.x[0] - x_star).abs() < 1e-6 * x_star, "{} vs {x_star}", optimum.x[0]);
        assert!((optimum.x[1] - 10.0 / x_star).abs() < 1e-6 * (10.0 / x_star));
        assert!((optimum.constraint_multipliers[0] + 1.0 / x_star).abs() < 1e-6 / x_star);
    }

    #[test]
    fn powers_of_two_round_in_the_logarithm() {
        for (value, expected) in [(1.0, 1.0), (1.41, 1.0), (1.42, 2.0), (0.7, 0.5), (0.71, 1.0), (6.0, 8.0), (3e-300, 2f64.powi(-995))] {
            assert_eq!(nearest_power_of_two(value), expected, "{value}");
        }
        assert_eq!(nearest_power_of_two(5e-324), 5e-324);
    }

    #[test]
    fn bad_scales_and_lengths_are_refused() {
        assert!(NlpScaling::new(vec![1.0, 0.0], vec![1.0], 1.0).is_err());
        assert!(NlpScaling::new(vec![1.0, 1.0], vec![f64::NAN], 1.0).is_err());
        assert!(NlpScaling::new(vec![1.0, 1.0], vec![1.0], -1.0).is_err());
        let scaling = NlpScaling::new(vec![1.0], vec![1.0], 1.0).unwrap();
        assert!(ScaledNlp::new(&mut Skewed, &scaling).is_err());
    }
}
