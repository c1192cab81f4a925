//! Evenly spread unit directions.

use std::f64::consts::PI;

/// `count` unit directions in a task space of dimension `dim`:
/// in 2-D u_k = (cos 2πk/N, sin 2πk/N); in 3-D the Fibonacci sphere z_k = 1 − (2k+1)/N,
/// r_k = √(1 − z_k²), φ_k = k π (3 − √5), u_k = (r_k cos φ_k, r_k sin φ_k, z_k); in 1-D alternately +1, −1.
pub fn directions(dim: usize, count: usize) -> Vec<Vec<f64>> {
    (0..count)
        .map(|k| match dim {
            1 => vec![if k % 2 == 0 { 1.0 } else { -1.0 }],
            2 => {
                let a = 2.0 * PI * k as f64 / count as f64;
                vec![a.cos(), a.sin()]
            }
            _ => {
                let z = 1.0 - (2 * k + 1) as f64 / count as f64;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let phi = k as f64 * PI * (3.0 - 5f64.sqrt());
                vec![r * phi.cos(), r * phi.sin(), z]
            }
        })
        .collect()
}
