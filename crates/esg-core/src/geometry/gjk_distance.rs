//! Euclidean distance from a point to a convex polytope by the Gilbert–Johnson–Keerthi algorithm.

use nalgebra::{DMatrix, DVector};

use super::ConvexPolytope;
use crate::error::{Error, NumericalMethod, Result, SolverStatus};

/// Relative duality gap at which GJK stops: ‖x‖² − xᵀw ≤ GAP · ‖x‖².
const GAP: f64 = 1e-13;
const MAX_ITERATIONS: usize = 200;

/// The distance from `point` to `polytope` and the closest point of the polytope
/// (Gilbert, Johnson & Keerthi 1988; in any dimension).
///
/// Works on the translated set Q = P − p: keeps a simplex of support points, replaces it by the face
/// nearest to the origin (Johnson's sub-algorithm, here by trying every face of the small simplex), and
/// adds the support point w of Q in direction −x. It stops when the lower bound xᵀw/‖x‖ meets the
/// upper bound ‖x‖, which for a polytope happens after finitely many steps.
pub(crate) fn gjk_distance(polytope: &ConvexPolytope, point: &DVector<f64>) -> Result<(f64, DVector<f64>)> {
    gjk_distance_capped(polytope, point, MAX_ITERATIONS)
}

/// [`gjk_distance`] with at most `max_iterations` support points.
fn gjk_distance_capped(polytope: &ConvexPolytope, point: &DVector<f64>, max_iterations: usize) -> Result<(f64, DVector<f64>)> {
    let support = |d: &DVector<f64>| polytope.support_point(d) - point;
    let scale = point.norm().max(polytope.support_point(&(-point.clone())).norm()).max(f64::MIN_POSITIVE);
    let mut simplex: Vec<DVector<f64>> = vec![support(&(-point.clone()))];
    let mut x = simplex[0].clone();
    for _ in 0..max_iterations {
        let xx = x.norm_squared();
        if xx.sqrt() <= 1e-15 * scale {
            return Ok((0.0, point.clone()));
        }
        let w = support(&(-x.clone()));
        if xx - x.dot(&w) <= GAP * xx || simplex.iter().any(|s| (s - &w).norm() <= 1e-15 * scale) {
            return Ok((xx.sqrt(), x + point));
        }
        simplex.push(w);
        let (closest, face) = nearest_face(&simplex);
        if closest.norm_squared() >= xx {
            // No progress in floating point: x is as close as the arithmetic allows.
            return Ok((xx.sqrt(), x + point));
        }
        x = closest;
        simplex = face;
    }
    Err(Error::NotConverged { method: NumericalMethod::GjkDistance, status: SolverStatus::IterationLimit { iterations: max_iterations } })
}

/// The point of conv(simplex) nearest the origin and the smallest face containing it, by trying the
/// affine hull of every face: a face qualifies when the origin's projection onto its hull has positive
/// barycentric coordinates; the nearest qualifying projection is the answer. A single vertex always
/// qualifies, so the search starts from the first one (the simplex is never empty: the caller has just
/// added a support point).
fn nearest_face(simplex: &[DVector<f64>]) -> (DVector<f64>, Vec<DVector<f64>>) {
    let m = simplex.len();
    let mut best = (simplex[0].norm_squared(), simplex[0].clone(), 1u32);
    for mask in 2u32..(1 << m) {
        let idx: Vec<usize> = (0..m).filter(|i| mask & (1 << i) != 0).collect();
        let Some(p) = affine_projection(simplex, &idx) else { continue };
        let d = p.norm_squared();
        if d < best.0 {
            best = (d, p, mask);
        }
    }
    let (_, p, mask) = best;
    let face = (0..m).filter(|i| mask & (1 << i) != 0).map(|i| simplex[i].clone()).collect();
    (p, face)
}

/// Projection of the origin onto the affine hull of the chosen points, if it lies strictly inside
/// their convex hull (all barycentric coordinates positive) and the points are affinely independent.
fn affine_projection(points: &[DVector<f64>], idx: &[usize]) -> Option<DVector<f64>> {
    let p0 = &points[idx[0]];
    if idx.len() == 1 {
        return Some(p0.clone());
    }
    let d = DMatrix::from_columns(&idx[1..].iter().map(|&i| &points[i] - p0).collect::<Vec<_>>());
    let gram = d.tr_mul(&d);
    let rhs = -(d.tr_mul(p0));
    let chol = gram.clone().cholesky()?;
    let lambda = chol.solve(&rhs);
    // Affinely dependent points give an ill-conditioned Gram matrix: skip that face.
    let diag_max = gram.diagonal().max();
    if chol.l().diagonal().min().powi(2) <= 1e-14 * diag_max {
        return None;
    }
    let first = 1.0 - lambda.sum();
    if first <= 0.0 || lambda.iter().any(|&l| l <= 0.0) {
        return None;
    }
    Some(p0 + d * lambda)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance from (3, 0.5) to the square [−1, 1]² is 2 (closest point (1, 0.5), on an edge):
    /// GJK needs several support points; capped below that, it reports the typed iteration limit.
    #[test]
    fn iteration_cap_is_a_typed_status() {
        let square = ConvexPolytope::Vertices(DMatrix::from_column_slice(2, 4, &[1.0, 1.0, -1.0, 1.0, -1.0, -1.0, 1.0, -1.0]));
        let point = DVector::from_column_slice(&[3.0, 0.5]);
        let (distance, closest) = gjk_distance(&square, &point).unwrap();
        assert!((distance - 2.0).abs() < 1e-12 && (closest[1] - 0.5).abs() < 1e-12, "{distance} {closest}");
        match gjk_distance_capped(&square, &point, 1) {
            Err(Error::NotConverged { method: NumericalMethod::GjkDistance, status: SolverStatus::IterationLimit { iterations: 1 } }) => {}
            other => panic!("expected the GJK iteration limit, got {other:?}"),
        }
    }
}
