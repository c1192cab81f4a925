//! Dot products and squared norms of slices summed in exactly nalgebra's order, for hot loops that
//! work on the storage of dynamic matrices directly and must give the same numbers as nalgebra's
//! `dot`, `norm_squared` and `norm` of a dynamic column.

/// xᵀy summed as nalgebra sums the dot product of two dynamic columns (`Matrix::dotx`): eight
/// interleaved partial sums over blocks of eight, added pairwise to 0, then the rest in order.
#[inline]
pub(crate) fn dot(x: &[f64], y: &[f64]) -> f64 {
    if x.len() < 8 {
        // No block: the partial sums are zero, and the rest is summed in order.
        let mut res = 0.0;
        for (a, b) in x.iter().zip(y) {
            res += a * b;
        }
        return res;
    }
    let mut acc = [0.0; 8];
    let blocks = x.len() / 8 * 8;
    for (a, b) in x[..blocks].chunks_exact(8).zip(y[..blocks].chunks_exact(8)) {
        for l in 0..8 {
            acc[l] += a[l] * b[l];
        }
    }
    let mut res = 0.0;
    res += acc[0] + acc[4];
    res += acc[1] + acc[5];
    res += acc[2] + acc[6];
    res += acc[3] + acc[7];
    for (a, b) in x[blocks..].iter().zip(&y[blocks..]) {
        res += a * b;
    }
    res
}

/// |x|² as nalgebra's `norm_squared` of a dynamic column: 0 + xᵀx (its `norm` is the square root).
#[inline]
pub(crate) fn norm_squared(x: &[f64]) -> f64 {
    0.0 + dot(x, x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    /// Bit for bit nalgebra's sums, below, at and above the block length.
    #[test]
    fn equal_nalgebra_bit_for_bit() {
        for len in [0, 1, 3, 7, 8, 9, 16, 21] {
            let x: Vec<f64> = (0..len).map(|i| (i as f64 * 0.7).sin() * 10f64.powi(i % 5 - 2)).collect();
            let y: Vec<f64> = (0..len).map(|i| (i as f64 * 1.3).cos() * 10f64.powi(2 - i % 4)).collect();
            let (vx, vy) = (DVector::from_column_slice(&x), DVector::from_column_slice(&y));
            assert_eq!(dot(&x, &y).to_bits(), vx.dot(&vy).to_bits(), "len {len}");
            assert_eq!(norm_squared(&x).to_bits(), vx.norm_squared().to_bits(), "len {len}");
        }
    }
}
