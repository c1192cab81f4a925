//! Decoupling and the modal control box of paper 001 Sec. IV, Algorithm 1, over random inputs.
//!
//! References: the definitions themselves — QᵀKQ = I and QᵀMQ = diag(m) (generalized eigenproblem
//! (31)), also when the Jacobi iteration starts warm from another matrix's eigenvectors; for the box, every one of its 2ⁿ corners mapped back by Q lies in the original box |u_i| ≤
//! u_max,i, one of them on its boundary (largest box), and the closed form equals the printed
//! corner-by-corner Algorithm 1.

use esg_core::control::{algorithm1_corners, box_scale, Decoupling};
use esg_core::nalgebra::DMatrix;
use proptest::prelude::*;

/// A random SPD matrix A Aᵀ + 0.05 I (n×n) and diagonal K in [1, 1000], limits in [0.5, 3].
fn problem() -> impl Strategy<Value = (DMatrix<f64>, Vec<f64>, Vec<f64>)> {
    (1usize..=7).prop_flat_map(|n| {
        (prop::collection::vec(-1.0f64..1.0, n * n), prop::collection::vec(1.0f64..1000.0, n), prop::collection::vec(0.5f64..3.0, n))
            .prop_map(move |(a, k, u)| {
                let a = DMatrix::from_vec(n, n, a);
                let m = &a * a.transpose() + DMatrix::identity(n, n) * 0.05;
                (m, k, u)
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn decoupling_is_k_orthonormal_and_diagonalizes_m((m, k, _u) in problem()) {
        let n = k.len();
        let mut dec = Decoupling::new(n);
        // A first, different matrix, so that the decoupling of M starts warm from its eigenvectors.
        let previous = &m + DMatrix::from_fn(n, n, |i, j| if i == j { 0.1 * (i + 1) as f64 } else { 0.0 });
        dec.compute(&previous, &k).unwrap();
        dec.compute(&m, &k).unwrap();
        let q = dec.q();
        let kmat = DMatrix::from_diagonal(&esg_core::nalgebra::DVector::from_vec(k.clone()));
        let qkq = q.transpose() * &kmat * q;
        let qmq = q.transpose() * &m * q;
        let scale = m.norm() / k.iter().copied().fold(f64::INFINITY, f64::min);
        for i in 0..n {
            for j in 0..n {
                let id = if i == j { 1.0 } else { 0.0 };
                prop_assert!((qkq[(i, j)] - id).abs() < 1e-10, "QᵀKQ[{i},{j}] = {}", qkq[(i, j)]);
                let mq = if i == j { dec.modal_inertia()[i] } else { 0.0 };
                prop_assert!((qmq[(i, j)] - mq).abs() < 1e-10 * scale.max(1.0), "QᵀMQ[{i},{j}] = {} vs {mq}", qmq[(i, j)]);
            }
        }
        // Q⁻¹ = QᵀK: round trip.
        let x: Vec<f64> = (0..n).map(|i| (i as f64 + 1.0).sin()).collect();
        let (mut y, mut back) = (vec![0.0; n], vec![0.0; n]);
        dec.to_modal(&x, &mut y);
        dec.from_modal(&y, &mut back);
        for (a, b) in x.iter().zip(&back) {
            prop_assert!((a - b).abs() < 1e-10);
        }
    }

    #[test]
    fn algorithm1_box_maps_inside_the_original_box((m, k, u) in problem()) {
        let n = k.len();
        let mut dec = Decoupling::new(n);
        dec.compute(&m, &k).unwrap();
        let q = dec.q();
        let ones = vec![1.0; n];
        let scale = box_scale(q, &ones, &u);
        let corners = algorithm1_corners(q, &ones, &u);
        prop_assert!((scale - corners).abs() <= 1e-12 * scale, "closed form {scale} vs Algorithm 1 {corners}");
        // Also for the paper's shape u_max.
        let s2 = box_scale(q, &u, &u);
        prop_assert!((s2 - algorithm1_corners(q, &u, &u)).abs() <= 1e-12 * s2);
        let mut tight: f64 = 0.0;
        for (shape, k_box) in [(&ones, scale), (&u, s2)] {
            for corner in 0u32..(1 << n) {
                let v: Vec<f64> = (0..n).map(|j| if corner >> j & 1 == 1 { -k_box * shape[j] } else { k_box * shape[j] }).collect();
                for i in 0..n {
                    let mapped: f64 = (0..n).map(|j| q[(i, j)] * v[j]).sum();
                    prop_assert!(mapped.abs() <= u[i] * (1.0 + 1e-12), "corner {corner}: |(Qv)_{i}| = {} > {}", mapped.abs(), u[i]);
                    tight = tight.max(mapped.abs() / u[i]);
                }
            }
        }
        prop_assert!(tight > 1.0 - 1e-12, "the box is not the largest: max ratio {tight}");
    }
}
