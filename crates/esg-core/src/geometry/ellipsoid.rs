//! Ellipsoids as linear images of the unit ball.

use nalgebra::storage::Storage;
use nalgebra::{DMatrix, DVector};
use nalgebra::{Dyn, Vector};

use super::{Subspace, RANK_TOLERANCE};
use crate::error::Result;

/// Singular values of the shape matrix at most this fraction of the largest are rounding noise (the
/// exact value is zero: an exactly singular Jacobian). Larger ones, however small, are real and are
/// kept: the radial value 1/‖B⁺v‖ is then exact to ~ε·σ_max/σ_min relative, the conditioning of the
/// problem itself. (Cutting them at the rank tolerance instead made the radial value jump near
/// singular configurations, off by up to 1e-4 against the cone program.)
const NOISE_FLOOR: f64 = 1e-13;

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
    pub fn new(shape: DMatrix<f64>) -> Result<Self> {
        let span = Subspace::range_of_relative(&shape, NOISE_FLOOR)?;
        Ok(Self { shape, span })
    }

    /// The image under `task` of the joint-space energy ellipsoid { q̇ : q̇ᵀ M q̇ ≤ 2V }, given the
    /// lower Cholesky factor L of M: B = √(2V) (L⁻¹ Tᵀ)ᵀ.
    pub fn from_energy(task: &DMatrix<f64>, cholesky_l: &DMatrix<f64>, energy: f64) -> Result<Self> {
        // A Cholesky factor has a positive diagonal; a zero one breaks this function's precondition.
        let mut x = task.transpose();
        if !cholesky_l.solve_lower_triangular_mut(&mut x) {
            return Err(crate::error::Error::Internal {
                what: "L⁻¹ Jᵀ of the energy ellipsoid: the Cholesky factor of M has a zero pivot".into(),
            });
        }
        // Bᵀ = √(2V) L⁻¹ Tᵀ, decomposed as it is (the range of B from its transpose, no copy back).
        x *= (2.0 * energy).sqrt();
        let shape = x.transpose();
        let span = Subspace::range_of_transpose_relative(x, NOISE_FLOOR)?;
        Ok(Self { shape, span })
    }

    /// Ambient dimension D.
    pub fn dim(&self) -> usize {
        self.shape.nrows()
    }

    /// The subspace the ellipsoid spans (singular values above the noise floor).
    pub fn span(&self) -> &Subspace {
        &self.span
    }

    /// Support function h(d) = ‖Bᵀ d‖ (for the energy ellipsoid √(2V · dᵀ T M⁻¹ Tᵀ d)).
    pub fn support(&self, d: &DVector<f64>) -> f64 {
        (self.shape.tr_mul(d)).norm()
    }

    /// Radial function ρ(v) = 1 / ‖B⁺ v‖ for v in the span of B, and 0 across a flat ellipsoid.
    /// For a full ellipsoid this is √(2V / vᵀ (T M⁻¹ Tᵀ)⁻¹ v), paper 000 eq. (6).
    pub fn radial<S: Storage<f64, Dyn>>(&self, v: &Vector<f64, Dyn, S>) -> f64 {
        let norm = v.norm();
        let across: f64 = self.span.complement.column_iter().map(|c| c.dot(v).powi(2)).sum();
        if self.span.rank() == 0 || across.sqrt() > RANK_TOLERANCE * norm {
            return 0.0;
        }
        let whitened: f64 = self.span.basis.column_iter().zip(&self.span.singular_values).map(|(c, s)| (c.dot(v) / s).powi(2)).sum();
        1.0 / whitened.sqrt()
    }
}
