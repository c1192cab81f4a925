//! The H-representation of a zonotope whose generators are coplanar — three parallel revolute axes
//! make their J_v columns so — under uneven limits, against the exact rational radial function
//! (`common/exact_rational.rs`).
//!
//! Coplanar generators give the same facet from several pairs, with normals that differ by rounding;
//! over generators of limits 1e5…1e6 beside one of 1e-6 across the plane, that rounding moves the
//! thin slab's face by percents. `Zonotope::halfspaces` keeps the tightest of such repeats. The data
//! are rotated, so coplanar only up to rounding, and the exact value of the stored floats itself
//! moves by up to 1.7e-4 relative when they are perturbed by one ulp (measured over these 200 cases;
//! esg is within 5.6e-5 of it): that, not 1e-10, is what any floating-point computation can be asked
//! for here, and the test asks for 1e-3. Before, the first repeat found was kept: 3.3e-3 off at case
//! 27 here, up to 3.9 % over 200 cases of a probe with a slightly different sampling.

mod common;

use common::exact_rational::zonotope_radial_exact;
use common::SeededRng;
use esg_core::geometry::Zonotope;
use nalgebra::{DMatrix, DVector, Rotation3, Vector3};

#[test]
fn coplanar_generators_with_uneven_limits_keep_the_tightest_repeated_facet() {
    let mut rng = SeededRng::new(11);
    let mut worst: f64 = 0.0;
    for case in 0..200 {
        let rotation = Rotation3::from_euler_angles(rng.uniform(-3.0, 3.0), rng.uniform(-1.5, 1.5), rng.uniform(-3.0, 3.0));
        let (a, b) = (rng.uniform(0.0, std::f64::consts::TAU), rng.uniform(0.0, std::f64::consts::TAU));
        // Three generators in the plane z = 0 (before the rotation), one across it.
        let generators = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(a.cos(), a.sin(), 0.0),
            Vector3::new(b.cos(), b.sin(), 0.0),
            Vector3::new(0.3, -0.2, 1.0),
        ];
        let columns: Vec<DVector<f64>> = generators.iter().map(|g| DVector::from_column_slice((rotation * g).as_slice())).collect();
        let jacobian = DMatrix::from_columns(&columns);
        let limits = [1e6, 1e5, 1e6, 1e-6];
        // Nearly across the plane: the ray leaves through the slab's face.
        let u = rotation * Vector3::new(0.01, 0.02, 1.0).normalize();
        let halfspaces = Zonotope::from_box(&jacobian, &limits).halfspaces().unwrap();
        let esg = halfspaces.radial(&DVector::from_column_slice(u.as_slice()));
        let exact = zonotope_radial_exact(&jacobian, &limits, u.as_slice());
        let relative = ((esg - exact) / exact).abs();
        assert!(relative < 1e-3, "case {case} (a = {a}, b = {b}): esg {esg:e} against exact {exact:e}");
        worst = worst.max(relative);
    }
    eprintln!("largest relative difference from the exact value: {worst:e}");
}
