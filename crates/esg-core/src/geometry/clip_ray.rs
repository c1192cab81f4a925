//! Cyrus–Beck clipping of the ray from the origin against a polytope in H-representation.

use nalgebra::DVector;

use super::{Halfspaces, RANK_TOLERANCE};

impl Halfspaces {
    /// The radial function ρ(v) = max { s ≥ 0 : s v ∈ P } by Cyrus–Beck line clipping (Cyrus & Beck
    /// 1978) of the ray s ↦ s v, s ≥ 0, which starts at the interior point 0: every facet aᵢᵀx ≤ bᵢ
    /// with aᵢᵀv > 0 is a potential exit, and the ray leaves at s = minᵢ bᵢ / (aᵢᵀv).
    ///
    /// A direction with a component across a flat set (E v ≠ 0) leaves at once: ρ = 0.
    pub fn radial(&self, v: &DVector<f64>) -> f64 {
        let norm = v.norm();
        if (&self.equalities * v).iter().any(|c| c.abs() > RANK_TOLERANCE * norm) {
            return 0.0;
        }
        let along = &self.normals * v;
        along
            .iter()
            .zip(self.offsets.iter())
            .filter(|(a, _)| **a > RANK_TOLERANCE * norm)
            .map(|(a, b)| b / a)
            .fold(f64::INFINITY, f64::min)
    }
}
