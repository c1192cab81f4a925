//! The magnitudes esg computes with, and the checks that keep every input inside them.
//!
//! Inside these ranges every intermediate quantity of the velocity sets stays far from the limits of
//! double precision: products such as θ̇max² · M_ij, 2U/m, or squared norms of Jacobian columns scaled
//! by their limits remain below 1e60 and above 1e-60, with no overflow, no denormal numbers, and
//! ratios that the relative tolerances of the geometry (see `geometry/tolerances.rs`) resolve. A value
//! outside is refused up front with [`Error::UnsupportedMagnitude`], which names it and the range —
//! esg never prints a number whose digits are rounding noise. The ranges are far wider than any robot:
//! motors from 0.0001 rpm to 10⁷ rpm, springs from a nanojoule to a gigajoule, lengths up to a
//! kilometre.

use crate::error::{Error, Result};

/// An interval [min, max] of magnitudes of one physical quantity. Zero is allowed where noted: it is
/// exact (a massless frame, a joint without spring), not a small number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupportedRange {
    /// Smallest positive magnitude.
    pub min: f64,
    /// Largest magnitude.
    pub max: f64,
    /// Whether exactly zero is allowed.
    pub zero_allowed: bool,
    /// The unit, for messages.
    pub unit: &'static str,
}

/// Motor velocity limits θ̇max [rad/s, m/s for prismatic joints].
pub const MOTOR_VELOCITY: SupportedRange = SupportedRange { min: 1e-6, max: 1e6, zero_allowed: false, unit: "rad/s" };
/// Exploitable spring energy U_i per joint \[J\]; zero means a rigid joint.
pub const SPRING_ENERGY: SupportedRange = SupportedRange { min: 1e-9, max: 1e9, zero_allowed: true, unit: "J" };
/// Joint speed bounds derived from the springs, θ̇max + √(2Uᵢ/mᵢ) of H2a/H2b [rad/s].
pub const JOINT_SPEED: SupportedRange = SupportedRange { min: 1e-6, max: 1e9, zero_allowed: false, unit: "rad/s" };
/// Lengths: joint origins, inertial origins, the TCP offset, prismatic joint positions \[m\].
pub const LENGTH: SupportedRange = SupportedRange { min: 0.0, max: 1e3, zero_allowed: true, unit: "m" };
/// Revolute joint positions \[rad\] (angles are periodic; the bound only keeps sin/cos arguments sane).
pub const ANGLE: SupportedRange = SupportedRange { min: 0.0, max: 1e6, zero_allowed: true, unit: "rad" };
/// Link masses \[kg\].
pub const MASS: SupportedRange = SupportedRange { min: 0.0, max: 1e6, zero_allowed: true, unit: "kg" };
/// Entries of link inertia tensors [kg m²].
pub const INERTIA: SupportedRange = SupportedRange { min: 0.0, max: 1e6, zero_allowed: true, unit: "kg m²" };

impl SupportedRange {
    /// Whether |value| lies in the range (value finite).
    pub fn contains(&self, value: f64) -> bool {
        let a = value.abs();
        value.is_finite() && ((a == 0.0 && self.zero_allowed) || (a >= self.min && a <= self.max))
    }

    /// `Ok` when every |value| lies in the range, else the error naming the first one outside.
    pub fn check(&self, what: &str, values: &[f64]) -> Result<()> {
        match values.iter().find(|v| !self.contains(**v)) {
            None => Ok(()),
            Some(&value) if value.is_nan() => Err(Error::NotFinite { what: what.to_owned(), value }),
            Some(&value) => {
                Err(Error::UnsupportedMagnitude { what: what.to_owned(), value, unit: self.unit.to_owned(), range: self.describe() })
            }
        }
    }

    /// "1e-6 to 1e6 rad/s", "0, or 1e-9 to 1e9 J", "magnitude at most 1e3 m".
    pub fn describe(&self) -> String {
        if self.min == 0.0 {
            format!("magnitude at most {:e} {}", self.max, self.unit)
        } else if self.zero_allowed {
            format!("0, or {:e} to {:e} {}", self.min, self.max, self.unit)
        } else {
            format!("{:e} to {:e} {}", self.min, self.max, self.unit)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_accept_inside_and_refuse_outside() {
        assert!(MOTOR_VELOCITY.check("v", &[1e-6, 2.0, 1e6]).is_ok());
        assert!(matches!(MOTOR_VELOCITY.check("v", &[2.0, 1e60]), Err(Error::UnsupportedMagnitude { value, .. }) if value == 1e60));
        assert!(matches!(MOTOR_VELOCITY.check("v", &[1e-320]), Err(Error::UnsupportedMagnitude { .. })));
        assert!(SPRING_ENERGY.check("U", &[0.0, 1e-9]).is_ok());
        assert!(SPRING_ENERGY.check("U", &[1e-12]).is_err());
        assert!(LENGTH.check("x", &[0.0, -999.0]).is_ok());
        assert!(LENGTH.check("x", &[1e308]).is_err());
        assert!(matches!(LENGTH.check("x", &[f64::NAN]), Err(Error::NotFinite { .. })));
        assert!(matches!(SPRING_ENERGY.check("U", &[f64::INFINITY]), Err(Error::UnsupportedMagnitude { .. })));
    }
}
