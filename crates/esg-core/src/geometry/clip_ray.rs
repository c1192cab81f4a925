//! Cyrus–Beck clipping of the ray from the origin against a polytope in H-representation.

use nalgebra::storage::Storage;
use nalgebra::{Dyn, Vector};

use super::{Halfspaces, RANK_TOLERANCE};

impl Halfspaces {
    /// The radial function ρ(v) = max { s ≥ 0 : s v ∈ P } by Cyrus–Beck line clipping (Cyrus & Beck
    /// 1978) of the ray s ↦ s v, s ≥ 0, which starts at the interior point 0: every facet aᵢᵀx ≤ bᵢ
    /// with aᵢᵀv > 0 is a potential exit, and the ray leaves at s = minᵢ bᵢ / (aᵢᵀv).
    ///
    /// A direction with a component across a flat set (E v ≠ 0) leaves at once: ρ = 0.
    pub fn radial<S: Storage<f64, Dyn>>(&self, v: &Vector<f64, Dyn, S>) -> f64 {
        let norm = v.norm();
        let dim = v.len();
        let row_dot = |m: &nalgebra::DMatrix<f64>, i: usize| -> f64 { (0..dim).map(|j| m[(i, j)] * v[j]).sum() };
        if (0..self.equalities.nrows()).any(|i| row_dot(&self.equalities, i).abs() > RANK_TOLERANCE * norm) {
            return 0.0;
        }
        let mut exit = f64::INFINITY;
        for (i, &b) in self.offsets.iter().enumerate() {
            let along = row_dot(&self.normals, i);
            if along > RANK_TOLERANCE * norm {
                exit = exit.min(b / along);
            }
        }
        exit
    }
}
