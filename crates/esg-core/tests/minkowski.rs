//! The radial function of polytope ⊕ ellipsoid sums by two independent algorithms: exact minimization
//! of the summed support functions (`MinkowskiSum::radial`, with its certified fast path, in up to three
//! dimensions) against point–polytope distances by GJK with Newton's method on the distance
//! (`MinkowskiSum::radial_by_distance`), on random zonotopes and random vertex lists.

use esg_core::geometry::{ConvexPolytope, Ellipsoid, MinkowskiSum, Zonotope};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

fn matrix(rows: usize, cols: usize, values: &[f64]) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |i, j| values[(i * cols + j) % values.len()])
}

fn check(sum: &MinkowskiSum, u: &DVector<f64>) -> Result<(), TestCaseError> {
    let by_support = sum.radial(u).unwrap();
    let by_distance = sum.radial_by_distance(u).unwrap();
    prop_assert!(by_support.is_finite() && by_support > 0.0);
    prop_assert!((by_support - by_distance).abs() <= 1e-8 * by_distance, "support {by_support} vs distance {by_distance}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Zonotope ⊕ ellipsoid in 2-D and 3-D with 1 to 6 generators.
    #[test]
    fn zonotope_sums_agree(
        dim in 2usize..=3,
        n in 1usize..=6,
        gens in prop::collection::vec(-1.0..1.0f64, 18),
        shape in prop::collection::vec(-1.0..1.0f64, 9),
        u in prop::collection::vec(-1.0..1.0f64, 3),
    ) {
        let mut b = matrix(dim, dim, &shape);
        for i in 0..dim { b[(i, i)] += 1.5; } // well-conditioned, full ellipsoid
        let sum = MinkowskiSum::new(ConvexPolytope::Zonotope(Zonotope { generators: matrix(dim, n, &gens) }), Ellipsoid::new(b).unwrap()).unwrap();
        let u = DVector::from_column_slice(&u[..dim]);
        prop_assume!(u.norm() > 1e-3);
        check(&sum, &u)?;
    }

    /// Centrally symmetric vertex lists (±points) ⊕ ellipsoid in 2-D and 3-D.
    #[test]
    fn vertex_sums_agree(
        dim in 2usize..=3,
        half in 1usize..=5,
        points in prop::collection::vec(-1.0..1.0f64, 15),
        shape in prop::collection::vec(-1.0..1.0f64, 9),
        u in prop::collection::vec(-1.0..1.0f64, 3),
    ) {
        let p = matrix(dim, half, &points);
        let vertices = DMatrix::from_fn(dim, 2 * half, |i, j| if j < half { p[(i, j)] } else { -p[(i, j - half)] });
        let mut b = matrix(dim, dim, &shape);
        for i in 0..dim { b[(i, i)] += 1.5; }
        let sum = MinkowskiSum::new(ConvexPolytope::Vertices(vertices), Ellipsoid::new(b).unwrap()).unwrap();
        let u = DVector::from_column_slice(&u[..dim]);
        prop_assume!(u.norm() > 1e-3);
        check(&sum, &u)?;
    }
}
