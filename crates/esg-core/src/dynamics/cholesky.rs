//! The one Cholesky factorization of the mass matrix, in place, generic over the scalar.

use nalgebra::{DMatrix, DVector, RealField};

/// Relative pivot tolerance: a pivot at most this fraction of the largest diagonal entry of M means a
/// joint that moves no inertia (M is only positive semidefinite).
pub const PIVOT_TOLERANCE: f64 = 1e-12;

/// Writes the lower factor L of M = L Lᵀ into `l` (same size as `m`, strictly upper part zeroed),
/// without allocating. `Err(j)` names the first pivot j that is not positive (relative to the largest
/// diagonal entry, [`PIVOT_TOLERANCE`]) or not a number.
pub fn cholesky_into<T: RealField + Copy>(m: &DMatrix<T>, l: &mut DMatrix<T>) -> Result<(), usize> {
    let n = m.nrows();
    let mut scale = T::zero();
    for i in 0..n {
        if m[(i, i)] > scale {
            scale = m[(i, i)];
        }
    }
    let floor = scale * nalgebra::convert::<f64, T>(PIVOT_TOLERANCE);
    // Column-major storage, indexed directly: entry (i, j) at i + j·rows.
    let (mr, lr) = (m.nrows(), l.nrows());
    let ms = m.as_slice();
    let ls = l.as_mut_slice();
    ls.fill(T::zero());
    for j in 0..n {
        let mut pivot = ms[j + j * mr];
        for k in 0..j {
            pivot -= ls[j + k * lr] * ls[j + k * lr];
        }
        // A NaN pivot is refused too.
        if !pivot.is_finite() || pivot <= floor || pivot <= T::zero() {
            return Err(j);
        }
        let d = pivot.sqrt();
        ls[j + j * lr] = d;
        for i in j + 1..n {
            let mut s = ms[i + j * mr];
            for k in 0..j {
                s -= ls[i + k * lr] * ls[j + k * lr];
            }
            ls[i + j * lr] = s / d;
        }
    }
    Ok(())
}

/// Solves L Lᵀ x = b in place (`x` holds b on entry), without allocating.
pub fn cholesky_solve_in_place<T: RealField + Copy>(l: &DMatrix<T>, x: &mut DVector<T>) {
    let n = l.nrows();
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[(i, k)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= l[(k, i)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
}
