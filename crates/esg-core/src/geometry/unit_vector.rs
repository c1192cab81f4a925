//! Directions to unit vectors without overflow or underflow: every command that takes a direction
//! (radial speeds, reflected masses, the optimal-control problem) normalizes it here.

use crate::error::{Error, Result};

/// u = d / |d| into `unit` (the length of `direction`), with d first divided by its largest
/// component |d|_∞, so that components of 1e308 do not overflow |d|² and components of 1e-320
/// (subnormal) do not underflow it: |d / |d|_∞| lies in [1, √n].
///
/// Errors: [`Error::NotFinite`] for a NaN or infinite component; [`Error::ZeroDirection`] if every
/// component is zero. No heap allocation.
pub(crate) fn normalize_into(direction: &[f64], unit: &mut [f64]) -> Result<()> {
    if let Some(&value) = direction.iter().find(|x| !x.is_finite()) {
        return Err(Error::NotFinite { what: "direction component".to_owned(), value });
    }
    let largest = direction.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if largest == 0.0 {
        return Err(Error::ZeroDirection { direction: direction.to_vec() });
    }
    for (u, &x) in unit.iter_mut().zip(direction) {
        *u = x / largest;
    }
    let norm = unit.iter().map(|x| x * x).sum::<f64>().sqrt();
    unit.iter_mut().for_each(|u| *u /= norm);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::normalize_into;
    use crate::error::Error;

    /// Against the hand-normalized direction (3, −4, 0)/5, scaled by powers of two (exact) from the
    /// subnormal range to near the largest float.
    #[test]
    fn extreme_scales_give_the_same_unit_vector() {
        for exponent in [-1070i32, -1000, -500, 0, 500, 1000, 1020] {
            // 2^exponent by halving or doubling (exact; powi rounds 2^-1070 to 0).
            let s = (0..exponent.unsigned_abs()).fold(1.0, |s: f64, _| if exponent < 0 { 0.5 * s } else { 2.0 * s });
            let mut u = [0.0; 3];
            normalize_into(&[3.0 * s, -4.0 * s, 0.0], &mut u).unwrap();
            for (got, want) in u.iter().zip([0.6, -0.8, 0.0]) {
                assert!((got - want).abs() <= 2.0 * f64::EPSILON, "2^{exponent}: {u:?}");
            }
        }
    }

    #[test]
    fn zero_and_non_finite_are_errors() {
        let mut u = [0.0; 2];
        assert!(matches!(normalize_into(&[0.0, -0.0], &mut u), Err(Error::ZeroDirection { .. })));
        assert!(matches!(normalize_into(&[f64::NAN, 1.0], &mut u), Err(Error::NotFinite { .. })));
        assert!(matches!(normalize_into(&[f64::INFINITY, 1.0], &mut u), Err(Error::NotFinite { .. })));
    }
}
