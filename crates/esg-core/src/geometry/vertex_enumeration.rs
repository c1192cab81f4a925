//! Vertex enumeration and facet reduction for H-polytopes of low dimension.

use nalgebra::{DMatrix, DVector};

use super::zonotope::{binomial, combinations};
use super::{Halfspaces, Polytope, Subspace};
use crate::error::{Error, Result};

/// Enumerations above this many k-subsets of constraints are refused.
const MAX_SUBSETS: f64 = 2.0e7;

impl Halfspaces {
    /// Vertices and irredundant facets.
    ///
    /// In the k-dimensional affine hull (basis N of the null space of E, coordinates y, x = N y) every
    /// vertex solves k linearly independent constraints (A N)_S y = b_S with equality and satisfies all
    /// others; each k-subset is tried. A constraint is a facet when the vertices on it span k − 1
    /// affine dimensions. Exact, and fast for the sizes of velocity sets (k ≤ 3, tens of rows).
    pub fn to_polytope(&self) -> Result<Polytope> {
        let dim = self.dim();
        let hull = if self.equalities.nrows() == 0 {
            DMatrix::identity(dim, dim)
        } else {
            Subspace::null_space_of(&self.equalities)
        };
        let k = hull.ncols();
        let a = &self.normals * &hull;
        let b = &self.offsets;
        let m = a.nrows();
        let scale = b.iter().fold(0.0_f64, |s, x| s.max(x.abs())).max(f64::MIN_POSITIVE);
        let tol = 1e-9 * scale;
        if binomial(m, k) > MAX_SUBSETS {
            return Err(Error::TooLarge {
                what: "vertex enumeration".into(),
                detail: format!("{m} constraints in {k} dimensions"),
            });
        }
        let mut vertices: Vec<DVector<f64>> = Vec::new();
        if k == 0 {
            vertices.push(DVector::zeros(0));
        }
        for subset in combinations(m, if k == 0 { m + 1 } else { k }) {
            let lu = a.select_rows(&subset).lu();
            let Some(y) = lu.solve(&b.select_rows(&subset)) else { continue };
            if !y.iter().all(|v| v.is_finite()) || (&a * &y - b).iter().any(|&r| r > tol) {
                continue;
            }
            // Reject nearly singular subsets: the solution must reproduce the active constraints.
            if (a.select_rows(&subset) * &y - b.select_rows(&subset)).norm() > tol {
                continue;
            }
            if !vertices.iter().any(|v| (v - &y).norm() <= 1e-9 * scale) {
                vertices.push(y);
            }
        }
        let mut facets = Vec::new();
        for i in 0..m {
            let on: Vec<&DVector<f64>> = vertices.iter().filter(|v| (a.row(i) * *v)[0] >= b[i] - tol).collect();
            if on.len() < k.max(1) {
                continue;
            }
            let spread = DMatrix::from_columns(&on.iter().map(|v| *v - on[0]).collect::<Vec<_>>());
            let affine_rank = if k <= 1 { 0 } else { Subspace::range_of(&spread).rank() };
            if affine_rank + 1 >= k {
                facets.push(i);
            }
        }
        // Report each vertex once. A vertex where more than k constraints meet (common in strong-sense
        // slices) is found from every k-subset of them; the facet normals carry rounding errors that the
        // ill-conditioned subsets amplify, so the copies differ by up to ~1e-8·scale and escape the
        // 1e-9 test above (arm7 strong TMP: 88 points for 60 vertices). The facets above used every copy.
        let mut distinct: Vec<&DVector<f64>> = Vec::new();
        for v in &vertices {
            if !distinct.iter().any(|d| (*d - v).norm() <= 1e-7 * scale) {
                distinct.push(v);
            }
        }
        let lifted: Vec<DVector<f64>> = distinct.iter().map(|y| &hull * *y).collect();
        let halfspaces = Halfspaces {
            normals: self.normals.select_rows(&facets),
            offsets: self.offsets.select_rows(&facets),
            equalities: self.equalities.clone(),
        }
        .deduplicated();
        Ok(Polytope {
            vertices: if lifted.is_empty() { DMatrix::zeros(dim, 0) } else { DMatrix::from_columns(&lifted) },
            halfspaces,
        })
    }
}
