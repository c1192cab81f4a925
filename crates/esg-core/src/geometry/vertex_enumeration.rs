//! Vertex enumeration and facet reduction for H-polytopes of low dimension.

use nalgebra::{DMatrix, DVector};

use super::zonotope::{binomial, combinations};
use super::{Halfspaces, Polytope, Subspace};
use crate::error::{Error, Result};

/// Enumerations above this many k-subsets of constraints are refused.
const MAX_SUBSETS: f64 = 2.0e7;

/// Smallest |det| — the volume spanned by k unit constraint normals — of a subset that can define a
/// vertex.
const MIN_SUBSET_VOLUME: f64 = 1e-8;

impl Halfspaces {
    /// Vertices and irredundant facets.
    ///
    /// In the k-dimensional affine hull (basis N of the null space of E, coordinates y, x = N y) every
    /// vertex solves k linearly independent constraints (A N)_S y = b_S with equality and satisfies all
    /// others. For k = 2, 3 the vertices come from the convex hull of the polar dual
    /// (`dual_hull_vertices.rs`, O(m log m)); otherwise, or if that fails its checks, each k-subset is
    /// tried. A constraint is a facet when the vertices on it span k − 1 affine dimensions.
    pub fn to_polytope(&self) -> Result<Polytope> {
        let dim = self.dim();
        let hull = if self.equalities.nrows() == 0 { DMatrix::identity(dim, dim) } else { Subspace::null_space_of(&self.equalities)? };
        let k = hull.ncols();
        let a = &self.normals * &hull;
        let b = &self.offsets;
        let m = a.nrows();
        // Tolerance of each row's residual aᵢᵀy − bᵢ, relative to the magnitudes in it (|aᵢ| ≤ 1). One
        // global scale such as max |b| is dominated by nearly irrelevant sliced rows (offset 8e8 on
        // arm7's strong TMP at q = 0) and then accepts points far outside the real facets.
        let row_tol = |bi: f64, y: &DVector<f64>| 1e-9 * (bi.abs() + y.norm());
        let vertices = match super::dual_hull_vertices::vertices_by_duality(&a, b, &row_tol) {
            Some(found) => distinct_points(found.into_iter().filter(|y| is_vertex(&a, b, y, &row_tol)), 1e-9),
            None => vertices_by_subsets(&a, b, &row_tol)?,
        };
        let mut facets = Vec::new();
        for i in 0..m {
            let on: Vec<&DVector<f64>> = vertices.iter().filter(|v| (a.row(i) * *v)[0] >= b[i] - row_tol(b[i], v)).collect();
            if on.len() < k.max(1) {
                continue;
            }
            let spread = DMatrix::from_columns(&on.iter().map(|v| *v - on[0]).collect::<Vec<_>>());
            let affine_rank = if k <= 1 { 0 } else { Subspace::range_of(&spread)?.rank() };
            if affine_rank + 1 >= k {
                facets.push(i);
            }
        }
        // Report each vertex once. A vertex where more than k constraints meet (common in strong-sense
        // slices) is found from every k-subset of them; the facet normals carry rounding errors that the
        // ill-conditioned subsets amplify, so the copies differ by up to ~1e-8 of the vertex norm and
        // escape the 1e-9 test above (arm7 strong TMP: 88 points for 60 vertices). The facets above
        // used every copy.
        let radius = 1e-7 * vertices.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let mut distinct: Vec<&DVector<f64>> = Vec::new();
        for v in &vertices {
            if !distinct.iter().any(|d| (*d - v).norm() <= radius) {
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
        Ok(Polytope { vertices: if lifted.is_empty() { DMatrix::zeros(dim, 0) } else { DMatrix::from_columns(&lifted) }, halfspaces })
    }
}

/// The vertices of { y : A y ≤ b } by trying every k-subset of constraints (refused above
/// `MAX_SUBSETS`).
fn vertices_by_subsets(a: &DMatrix<f64>, b: &DVector<f64>, row_tol: &dyn Fn(f64, &DVector<f64>) -> f64) -> Result<Vec<DVector<f64>>> {
    let (m, k) = a.shape();
    if binomial(m, k) > MAX_SUBSETS {
        return Err(Error::TooLarge { what: "vertex enumeration".into(), detail: format!("{m} constraints in {k} dimensions") });
    }
    let mut vertices: Vec<DVector<f64>> = Vec::new();
    if k == 0 {
        vertices.push(DVector::zeros(0));
    }
    for subset in combinations(m, if k == 0 { m + 1 } else { k }) {
        let lu = a.select_rows(&subset).lu();
        // Nearly parallel constraints (one facet plane computed twice from different pairs of nearly
        // coplanar generators, normals ~1e-9 apart) meet almost anywhere along their common plane,
        // and LU returns an arbitrary point of it that passes every test below (arm7 weak TMP: six
        // interior points of a facet reported as vertices). Such a subset defines no vertex.
        if lu.determinant().abs() <= MIN_SUBSET_VOLUME {
            continue;
        }
        let Some(y) = lu.solve(&b.select_rows(&subset)) else { continue };
        if !y.iter().all(|v| v.is_finite()) || (a * &y - b).iter().zip(b.iter()).any(|(&r, &bi)| r > row_tol(bi, &y)) {
            continue;
        }
        // Reject nearly singular subsets: the solution must reproduce the active constraints.
        if subset.iter().any(|&i| ((a.row(i) * &y)[0] - b[i]).abs() > row_tol(b[i], &y)) {
            continue;
        }
        if !vertices.iter().any(|v| (v - &y).norm() <= 1e-9 * y.norm()) {
            vertices.push(y);
        }
    }
    Ok(vertices)
}

/// A point of the polytope is a vertex when the normals of the constraints tight there span all k
/// dimensions, well conditioned (σ_k > 1e-7 for unit normals): a point inside an edge, found from
/// a sliver of nearly parallel constraints, is not one.
fn is_vertex(a: &DMatrix<f64>, b: &DVector<f64>, y: &DVector<f64>, row_tol: &dyn Fn(f64, &DVector<f64>) -> f64) -> bool {
    let k = a.ncols();
    let tight: Vec<usize> = (0..a.nrows()).filter(|&i| (a.row(i) * y)[0] >= b[i] - row_tol(b[i], y)).collect();
    if tight.len() < k {
        return false;
    }
    let normals = a.select_rows(&tight);
    let gram = normals.tr_mul(&normals);
    gram.symmetric_eigenvalues().min() > 1e-14 * tight.len() as f64
}

/// The points without repeats closer than `relative` of their norm.
fn distinct_points(points: impl Iterator<Item = DVector<f64>>, relative: f64) -> Vec<DVector<f64>> {
    let mut out: Vec<DVector<f64>> = Vec::new();
    for y in points {
        if !out.iter().any(|v| (v - &y).norm() <= relative * y.norm()) {
            out.push(y);
        }
    }
    out
}
