//! The radial function of a polytope ⊕ ellipsoid Minkowski sum.

use nalgebra::storage::Storage;
use nalgebra::{DMatrix, DVector, Vector3};
use nalgebra::{Dyn, Vector};

use super::support_minimization::LowDimensionalSum;
use super::{gjk_distance, ConvexPolytope, Ellipsoid, Subspace, RANK_TOLERANCE};
use crate::error::{Error, NumericalMethod, Result, SolverStatus};

const MAX_NEWTON_STEPS: usize = 100;

/// The Minkowski sum P ⊕ E of a polytope and an ellipsoid that spans it (the polytope lies in the span
/// of the ellipsoid) — hypothesis H2c, paper 000 eqs. (8), (10): motor box ⊕ spring ellipsoid.
#[derive(Clone, Debug)]
pub struct MinkowskiSum {
    polytope: ConvexPolytope,
    ellipsoid: Ellipsoid,
    /// The polytope in whitened coordinates, where the ellipsoid is the unit ball.
    whitened: ConvexPolytope,
    /// The span of the ellipsoid at the rank tolerance when that cut is coarser than the ellipsoid's
    /// own (`None`: the same subspace, the usual case): the whitening divides by its singular values,
    /// so noise-level ones (kept by the ellipsoid's own radial function) are cut here.
    truncated_span: Option<Subspace>,
    /// The whitening map x ↦ Σ⁻¹ Uᵀ x (r×D).
    whitening: DMatrix<f64>,
    /// The exact support-function method, when r ≤ 3.
    low_dimensional: Option<LowDimensionalSum>,
}

impl MinkowskiSum {
    /// P ⊕ E. The ellipsoid must span the polytope, as the energy ellipsoid of a velocity set does
    /// (both are images of the same Jacobian, and M is positive definite).
    pub fn new(polytope: ConvexPolytope, ellipsoid: Ellipsoid) -> Result<Self> {
        if let ConvexPolytope::Vertices(v) = &polytope {
            if v.ncols() == 0 {
                return Err(Error::OutOfRange { what: "number of polytope vertices".into(), requirement: "at least 1".into(), value: 0.0 });
            }
        }
        let own = ellipsoid.span();
        let sigma_max = own.singular_values.first().copied().unwrap_or(0.0);
        let truncated_span = own.singular_values.iter().any(|&s| s <= RANK_TOLERANCE * sigma_max).then(|| own.truncated(RANK_TOLERANCE));
        let span = truncated_span.as_ref().unwrap_or(own);
        let mut whitening = span.basis.transpose();
        for (mut row, s) in whitening.row_iter_mut().zip(&span.singular_values) {
            row /= *s;
        }
        let whitened = polytope.linear_image(&whitening);
        let low_dimensional = LowDimensionalSum::new(&whitened);
        Ok(Self { polytope, ellipsoid, whitened, truncated_span, whitening, low_dimensional })
    }

    /// The span of the ellipsoid at the rank tolerance (`Subspace::truncated`).
    fn span(&self) -> &Subspace {
        self.truncated_span.as_ref().unwrap_or(self.ellipsoid.span())
    }

    /// The polytope summand.
    pub fn polytope(&self) -> &ConvexPolytope {
        &self.polytope
    }

    /// The ellipsoid summand.
    pub fn ellipsoid(&self) -> &Ellipsoid {
        &self.ellipsoid
    }

    /// Support functions add under Minkowski sums: h_{P⊕E}(d) = h_P(d) + h_E(d).
    pub fn support(&self, d: &DVector<f64>) -> f64 {
        self.polytope.support(d) + self.ellipsoid.support(d)
    }

    /// The radial function ρ(v) = max { s ≥ 0 : s v ∈ P ⊕ E }.
    ///
    /// In up to three (whitened) dimensions by exact minimization of the summed support functions
    /// (see `support_minimization.rs`); above, or for very many generators, by
    /// [`MinkowskiSum::radial_by_distance`].
    pub fn radial<S: Storage<f64, Dyn>>(&self, v: &Vector<f64, Dyn, S>) -> Result<f64> {
        self.radial_with(v, true)
    }

    /// The radial function by point–polytope distances (GJK) and Newton's method, in any dimension.
    ///
    /// In coordinates where E is the unit ball B, s·e ∈ P ⊕ B ⇔ dist(s·e, P) ≤ 1. The distance
    /// δ(s) = dist(s e, P) (GJK) is convex in s, so Newton's method on δ(s) = 1 started at the upper bound
    /// s₀ = h_P(e) + 1 (no point of the sum lies beyond its support plane) decreases monotonically to
    /// the largest root, with δ'(s) = eᵀ(s e − x*)/δ(s) from the closest point x*.
    pub fn radial_by_distance<S: Storage<f64, Dyn>>(&self, v: &Vector<f64, Dyn, S>) -> Result<f64> {
        self.radial_with(v, false)
    }

    fn radial_with<S: Storage<f64, Dyn>>(&self, v: &Vector<f64, Dyn, S>, allow_support: bool) -> Result<f64> {
        let norm = v.norm();
        let span = self.span();
        let across: f64 = span.complement.column_iter().map(|c| c.dot(v).powi(2)).sum();
        if span.rank() == 0 || across.sqrt() > RANK_TOLERANCE * norm {
            return Ok(0.0);
        }
        if let (Some(low), true) = (&self.low_dimensional, allow_support) {
            let mut w = Vector3::<f64>::zeros();
            for (k, row) in self.whitening.row_iter().enumerate() {
                w[k] = row.iter().zip(v.iter()).map(|(a, b)| a * b).sum::<f64>();
            }
            let w_norm = w.norm();
            return Ok(low.radial(&(w / w_norm)) / w_norm);
        }
        let w = &self.whitening * v;
        let w_norm = w.norm();
        let e = &w / w_norm;
        let mut s = self.whitened.support(&e) + 1.0;
        for _ in 0..MAX_NEWTON_STEPS {
            let (distance, closest) = gjk_distance(&self.whitened, &(&e * s))?;
            let excess = distance - 1.0;
            if excess <= 1e-13 * s.max(1.0) {
                return Ok(s / w_norm);
            }
            let slope = e.dot(&(&e * s - closest)) / distance;
            let next = s - excess / slope;
            if next.is_nan() || next >= s {
                return Ok(s / w_norm);
            }
            s = next;
        }
        Err(Error::NotConverged {
            method: NumericalMethod::MinkowskiNewton,
            status: SolverStatus::IterationLimit { iterations: MAX_NEWTON_STEPS },
        })
    }
}
