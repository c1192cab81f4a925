//! Ellipsoids as linear images of the unit ball.

use nalgebra::{DMatrix, DVector};

use super::{Subspace, RANK_TOLERANCE};

/// The ellipsoid E = { B z : ‖z‖ ≤ 1 } ⊂ R^D (possibly flat). The joint-space energy ellipsoid
/// q̇ᵀ M q̇ ≤ 2V mapped by a Jacobian T is B = √(2V) T L⁻ᵀ with M = L Lᵀ (paper 000 eqs. (5), (6), (10)).
#[derive(Clone, Debug)]
pub struct Ellipsoid {
    /// D×k shape matrix B.
    pub shape: DMatrix<f64>,
    span: Subspace,
}

impl Ellipsoid {
    /// The ellipsoid B · unit ball.
    pub fn new(shape: DMatrix<f64>) -> Self {
        let span = Subspace::range_of(&shape);
        Self { shape, span }
    }

    /// The image under `task` of the joint-space energy ellipsoid { q̇ : q̇ᵀ M q̇ ≤ 2V }, given the
    /// lower Cholesky factor L of M: B = √(2V) (L⁻¹ Tᵀ)ᵀ.
    pub fn from_energy(task: &DMatrix<f64>, cholesky_l: &DMatrix<f64>, energy: f64) -> Self {
        let x = cholesky_l.solve_lower_triangular(&task.transpose()).expect("Cholesky factor is invertible");
        Self::new(x.transpose() * (2.0 * energy).sqrt())
    }

    /// Ambient dimension D.
    pub fn dim(&self) -> usize {
        self.shape.nrows()
    }

    /// The subspace the ellipsoid spans.
    pub fn span(&self) -> &Subspace {
        &self.span
    }

    /// Support function h(d) = ‖Bᵀ d‖ (for the energy ellipsoid √(2V · dᵀ T M⁻¹ Tᵀ d)).
    pub fn support(&self, d: &DVector<f64>) -> f64 {
        (self.shape.tr_mul(d)).norm()
    }

    /// Radial function ρ(v) = 1 / ‖B⁺ v‖ for v in the span of B, and 0 across a flat ellipsoid.
    /// For a full ellipsoid this is √(2V / vᵀ (T M⁻¹ Tᵀ)⁻¹ v), paper 000 eq. (6).
    pub fn radial(&self, v: &DVector<f64>) -> f64 {
        let norm = v.norm();
        let across: f64 = self.span.complement.column_iter().map(|c| c.dot(v).powi(2)).sum();
        if self.span.rank() == 0 || across.sqrt() > RANK_TOLERANCE * norm {
            return 0.0;
        }
        let whitened: f64 = self.span.basis.column_iter().zip(&self.span.singular_values).map(|(c, s)| (c.dot(v) / s).powi(2)).sum();
        1.0 / whitened.sqrt()
    }

    /// Coordinates in which the ellipsoid is the unit ball of its span: x ↦ Σ⁻¹ Uᵀ x.
    pub fn whiten(&self, x: &DVector<f64>) -> DVector<f64> {
        let mut w = self.span.basis.tr_mul(x);
        for (wi, s) in w.iter_mut().zip(&self.span.singular_values) {
            *wi /= s;
        }
        w
    }

    /// The whitening map as a matrix (r×D).
    pub fn whitening_matrix(&self) -> DMatrix<f64> {
        let mut w = self.span.basis.transpose();
        for (mut row, s) in w.row_iter_mut().zip(&self.span.singular_values) {
            row /= *s;
        }
        w
    }
}
