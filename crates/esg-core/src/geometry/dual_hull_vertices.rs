//! Vertex enumeration of polygons and 3-D polytopes by polar duality: a convex hull instead of a search
//! over k-subsets of constraints.

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Vector2, Vector3};

/// The vertices of P = { y ∈ R^k : A y ≤ b } for k = 2 or 3 with every bᵢ > 0 (the origin inside),
/// or `None` when this method does not apply or its answer does not pass the check below (the caller
/// then enumerates subsets).
///
/// Polar duality: P° = conv{ aᵢ/bᵢ }, and each facet { p : vᵀp = 1 } of P° is a vertex v of P (every
/// dual point satisfies vᵀpⱼ ≤ 1, i.e. Av ≤ b, with equality on the facet's k points). So v solves the
/// k constraints of the facet's points with equality. The hull: Andrew's monotone chain in 2-D (written
/// here: parry's 2-D hull asserts on degenerate input instead of returning an error), parry's
/// quickhull (`try_convex_hull`) in 3-D. O(m log m) against the C(m, k) subsets of
/// `Halfspaces::to_polytope`'s enumeration. Every vertex is checked against every constraint (with the
/// caller's row tolerance); one that fails, or a hull that fails, gives `None`.
pub(crate) fn vertices_by_duality(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    row_tol: &dyn Fn(f64, &DVector<f64>) -> f64,
) -> Option<Vec<DVector<f64>>> {
    let (m, k) = a.shape();
    if !(2..=3).contains(&k) || m <= k || b.iter().any(|&bi| bi.is_nan() || bi <= 0.0) {
        return None;
    }
    let point = |i: usize| -> Vec<f64> { (0..k).map(|j| a[(i, j)] / b[i]).collect() };
    // Each dual facet, as the k constraint rows on it.
    let facets: Vec<Vec<usize>> = if k == 2 {
        let hull = monotone_chain(
            &(0..m)
                .map(|i| {
                    let p = point(i);
                    [p[0], p[1]]
                })
                .collect::<Vec<_>>(),
        );
        if hull.len() < 3 {
            return None;
        }
        (0..hull.len()).map(|t| vec![hull[t], hull[(t + 1) % hull.len()]]).collect()
    } else {
        // parry returns the hull's own copies of the points: map them back to rows by their bits.
        let points: Vec<parry3d_f64::math::Vector> = (0..m)
            .map(|i| {
                let p = point(i);
                parry3d_f64::math::Vector::new(p[0], p[1], p[2])
            })
            .collect();
        let mut row_of: HashMap<[u64; 3], usize> = HashMap::with_capacity(m);
        for (i, p) in points.iter().enumerate() {
            row_of.entry([p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]).or_insert(i);
        }
        let (vertices, triangles) = parry3d_f64::transformation::try_convex_hull(&points).ok()?;
        let rows: Option<Vec<usize>> =
            vertices.iter().map(|p| row_of.get(&[p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]).copied()).collect();
        let rows = rows?;
        triangles.iter().map(|t| t.iter().map(|&v| rows[v as usize]).collect()).collect()
    };
    let mut out: Vec<DVector<f64>> = Vec::new();
    for rows in facets {
        let v = if k == 2 {
            let lhs = Matrix2::new(a[(rows[0], 0)], a[(rows[0], 1)], a[(rows[1], 0)], a[(rows[1], 1)]);
            let v = lhs.lu().solve(&Vector2::new(b[rows[0]], b[rows[1]]))?;
            DVector::from_column_slice(v.as_slice())
        } else {
            let lhs = Matrix3::from_fn(|r, c| a[(rows[r], c)]);
            let v = lhs.lu().solve(&Vector3::new(b[rows[0]], b[rows[1]], b[rows[2]]))?;
            DVector::from_column_slice(v.as_slice())
        };
        // A sliver triangle of coplanar dual points can give an ill-conditioned solve: the check
        // against every constraint catches it.
        if !v.iter().all(|x| x.is_finite()) || (a * &v - b).iter().zip(b.iter()).any(|(&r, &bi)| r > row_tol(bi, &v)) {
            return None;
        }
        out.push(v);
    }
    Some(out)
}

/// Indices of the convex hull of 2-D points, counter-clockwise, without collinear points (Andrew's
/// monotone chain, 1979). Total on any input: repeated or collinear points give a shorter hull.
fn monotone_chain(points: &[[f64; 2]]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&i, &j| points[i][0].total_cmp(&points[j][0]).then(points[i][1].total_cmp(&points[j][1])));
    let cross = |o: usize, a: usize, b: usize| {
        let (o, a, b) = (points[o], points[a], points[b]);
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<usize> = Vec::with_capacity(2 * points.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &usize>> = if pass == 0 { Box::new(order.iter()) } else { Box::new(order.iter().rev()) };
        for &i in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], i) <= 0.0 {
                hull.pop();
            }
            hull.push(i);
        }
        hull.pop(); // the last point of each chain starts the other
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotone_chain_of_a_square_with_inner_and_collinear_points() {
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5], [0.5, 0.0], [1.0, 1.0]];
        let mut hull: Vec<[f64; 2]> = monotone_chain(&pts).into_iter().map(|i| pts[i]).collect();
        hull.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        assert_eq!(hull, vec![[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0]]);
    }

    #[test]
    fn square_and_cube_by_duality() {
        let tol = |bi: f64, y: &DVector<f64>| 1e-9 * (bi.abs() + y.norm());
        // |x| ≤ 1, |y| ≤ 2 (with a redundant row): four vertices (±1, ±2).
        let a = DMatrix::from_row_slice(5, 2, &[1.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, -1.0, 1.0, 1.0]);
        let b = DVector::from_column_slice(&[1.0, 1.0, 2.0, 2.0, 10.0]);
        let v = vertices_by_duality(&a, &b, &tol).unwrap();
        assert_eq!(v.len(), 4);
        assert!(v.iter().all(|v| (v[0].abs() - 1.0).abs() < 1e-12 && (v[1].abs() - 2.0).abs() < 1e-12));
        // The unit cube: 12 triangles of the octahedron, 8 distinct corners.
        let a =
            DMatrix::from_row_slice(6, 3, &[1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0]);
        let b = DVector::from_element(6, 1.0);
        let v = vertices_by_duality(&a, &b, &tol).unwrap();
        assert!(v.iter().all(|v| v.iter().all(|x| (x.abs() - 1.0).abs() < 1e-12)));
        let mut corners: Vec<[i8; 3]> = v.iter().map(|v| [v[0].signum() as i8, v[1].signum() as i8, v[2].signum() as i8]).collect();
        corners.sort_unstable();
        corners.dedup();
        assert_eq!(corners.len(), 8);
    }
}
