//! Evenly spread unit directions.

use std::f64::consts::PI;

use crate::error::{Error, Result};

/// The most directions [`directions`] spreads in one call (a 10⁶-direction table of 3-D vectors is
/// 24 MB; larger requests are far beyond any useful resolution of a radial function and are refused
/// instead of exhausting memory).
pub const MAX_DIRECTIONS: usize = 1_000_000;

/// `count` unit directions in a task space of dimension `dim` (1, 2 or 3):
/// in 2-D u_k = (cos 2πk/N, sin 2πk/N); in 3-D the Fibonacci sphere z_k = 1 − (2k+1)/N,
/// r_k = √(1 − z_k²), φ_k = k π (3 − √5), u_k = (r_k cos φ_k, r_k sin φ_k, z_k); in 1-D alternately +1, −1.
///
/// `count` must lie in 1..=[`MAX_DIRECTIONS`].
pub fn directions(dim: usize, count: usize) -> Result<Vec<Vec<f64>>> {
    if !(1..=3).contains(&dim) {
        return Err(Error::OutOfRange { what: "task dimension".into(), requirement: "1, 2 or 3".into(), value: dim as f64 });
    }
    if !(1..=MAX_DIRECTIONS).contains(&count) {
        return Err(Error::OutOfRange {
            what: "number of directions".into(),
            requirement: format!("between 1 and {MAX_DIRECTIONS}"),
            value: count as f64,
        });
    }
    Ok((0..count)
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
        .collect())
}
