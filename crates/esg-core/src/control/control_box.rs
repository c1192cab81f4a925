//! The modal control box of paper 001 Algorithm 1 (Sec. IV-B).
//!
//! The motor limits form the box Ω = {u : |u_i| ≤ u_max,i} (33). In modal coordinates u = Q u_Q it
//! becomes the parallelepiped Ω_Q = Q⁻¹(Ω) (34), whose bounds on u_Q,j are not independent. To brake
//! every mode on its own, the controller uses a box {|u_Q,j| ≤ k c_j} of a chosen shape c > 0 inside
//! Ω_Q, as large as possible: the largest k such that every corner v = k (±c_1, …, ±c_n) satisfies
//! |(Q v)_i| ≤ u_max,i.
//!
//! Algorithm 1 finds k by visiting the 2ⁿ corners ([`algorithm1_corners`]). As
//! max over the corners of |(Q v)_i| = k Σ_j |Q_ij| c_j, the same k is the closed form
//!
//! ```text
//! k = min_i  u_max,i / Σ_j |Q_ij| c_j                                   ([`box_scale`], O(n²))
//! ```
//!
//! The same construction bounds the modal deflections, with φmax in place of u_max.
//!
//! Differences from the printed algorithm: the paper starts from k = 1 (its modal box k·u_max is never
//! larger than u_max); with the K-orthonormal Q of [`super::Decoupling`] the modal coordinates are
//! scaled by √K_i, so that cap would be arbitrary, and k starts at +∞ here. The controller uses the
//! hypercube c = (1, …, 1), "the largest hypercube in the transformed control region" of the text; for
//! K = κ I and equal limits it is the printed algorithm's box.

use nalgebra::DMatrix;

/// The largest k with {|u_Q,j| ≤ k c_j} mapped by Q inside {|u_i| ≤ limits_i}: the closed form of
/// Algorithm 1 (see the module documentation). +∞ when no row of Q meets the shape (Q = 0), and no
/// check of the lengths beyond the matrix's (callers pass n entries).
pub fn box_scale(q: &DMatrix<f64>, shape: &[f64], limits: &[f64]) -> f64 {
    let mut k = f64::INFINITY;
    for (i, &limit) in limits.iter().enumerate() {
        let reach: f64 = shape.iter().enumerate().map(|(j, c)| q[(i, j)].abs() * c).sum();
        if reach > 0.0 {
            k = k.min(limit / reach);
        }
    }
    k
}

/// Algorithm 1 of paper 001 as printed, corner by corner, for the box shape `shape` (the paper's is
/// u_max): for every corner v of {|u_Q,j| ≤ c_j}, map it, ṽ = Q v, and k ← min(k, limit_j / |ṽ_j|).
/// Starts at k = +∞ (see the module documentation), so every component counts, and returns k; the
/// modal box is k·c.
///
/// Visits 2ⁿ corners: a reference for [`box_scale`] (n ≤ 20).
///
/// Note on the printed argmax: taking only the component of largest excess is enough when the limits are
/// equal; for unequal limits another component can need a smaller factor, so every exceeding component
/// is used here (this is what makes the result equal to [`box_scale`]).
pub fn algorithm1_corners(q: &DMatrix<f64>, shape: &[f64], limits: &[f64]) -> f64 {
    let n = shape.len().min(20);
    let mut k = f64::INFINITY;
    for corner in 0u32..(1u32 << n) {
        for (i, &limit) in limits.iter().enumerate() {
            let mapped: f64 = (0..n).map(|j| if corner >> j & 1 == 1 { -shape[j] } else { shape[j] } * q[(i, j)]).sum();
            if mapped.abs() > 0.0 {
                k = k.min(limit / mapped.abs());
            }
        }
    }
    k
}
