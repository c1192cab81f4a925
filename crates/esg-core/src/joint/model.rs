//! The 1-DOF visco-elastic joint: parameters, derived constants, validated constructor (paper 001 Sec. II).

use super::spiral::Unit;
use crate::error::{Error, Result};

/// How the joint damping is given: the damping ratio D, or the damping coefficient D_J [Nms/rad].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointDamping {
    /// The damping ratio D = D_J / (2√(K M)) (dimensionless, 0 ≤ D < 1).
    Ratio(f64),
    /// The damping coefficient D_J of τ_J = K φ + D_J φ̇ [Nms/rad or Ns/m], D_J ≥ 0.
    Coefficient(f64),
}

/// A visco-elastic joint of paper 001, Fig. 1, with the motor a velocity source: link inertia M, spring
/// stiffness K, joint damping, maximum deflection φmax and motor velocity limit u_max = θ̇max.
///
/// State x = [q̇, φ] (link velocity, deflection φ = θ − q), input u = θ̇, dynamics (8):
/// ẋ₁ = 2Dω (u − x₁) + ω² x₂, ẋ₂ = u − x₁, with |u| ≤ u_max and |φ| ≤ φmax.
///
/// The value is `Copy`, holds no heap memory and is built in a few floating-point operations, so the
/// n-DOF braking controller can build one per mode in every control step. Only underdamped joints
/// (0 ≤ D < 1) are accepted: the theory of paper 001 is for them (Sec. II-A); [`super::ExactFlow`]
/// integrates any D ≥ 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViscoElasticJoint {
    inertia: f64,
    stiffness: f64,
    damping_ratio: f64,
    phi_max: f64,
    u_max: f64,
    omega: f64,
    pub(super) unit: Unit,
}

/// The smallest and largest √e_SL accepted: outside, one of the two energies (motor ½ M u_max², spring
/// ½ K φmax²) is below 1e-12 of the other, and the sets degenerate to a segment.
const SQRT_ESL_RANGE: (f64, f64) = (1e-6, 1e6);

fn positive(what: &str, value: f64) -> Result<f64> {
    if !value.is_finite() {
        Err(Error::NotFinite { what: what.to_owned(), value })
    } else if value <= 0.0 {
        Err(Error::OutOfRange { what: what.to_owned(), requirement: "positive".into(), value })
    } else {
        Ok(value)
    }
}

impl ViscoElasticJoint {
    /// A joint of link inertia M [kg m² or kg], stiffness K [Nm/rad or N/m], damping (ratio D or
    /// coefficient D_J), maximum deflection φmax [rad or m] and motor velocity limit u_max [rad/s or m/s].
    ///
    /// Derived: ω = √(K/M), D = D_J / (2√(K M)), ω_d = ω √(1 − D²), √e_SL = ω φmax / u_max. The
    /// square roots are taken of K and M apart (√K / √M, √K √M), so that K M and K / M cannot
    /// overflow or underflow where ω and D are representable (K = M = 1e200 is ω = 1).
    ///
    /// Errors: [`Error::NotFinite`] for a NaN or infinite value; [`Error::OutOfRange`] for M, K, φmax or
    /// u_max not positive, a negative damping, D ≥ 1 (paper 001 treats underdamped joints only), or
    /// √e_SL outside [1e-6, 1e6].
    pub fn new(inertia: f64, stiffness: f64, damping: JointDamping, phi_max: f64, u_max: f64) -> Result<Self> {
        let inertia = positive("link inertia M", inertia)?;
        let stiffness = positive("joint stiffness K", stiffness)?;
        let phi_max = positive("maximum deflection phi_max", phi_max)?;
        let u_max = positive("motor velocity limit u_max", u_max)?;
        let damping_ratio = match damping {
            JointDamping::Ratio(d) => {
                if !d.is_finite() {
                    return Err(Error::NotFinite { what: "damping ratio D".into(), value: d });
                }
                d
            }
            JointDamping::Coefficient(dj) => {
                if !dj.is_finite() {
                    return Err(Error::NotFinite { what: "joint damping D_J".into(), value: dj });
                }
                if dj < 0.0 {
                    return Err(Error::OutOfRange { what: "joint damping D_J".into(), requirement: "non-negative".into(), value: dj });
                }
                dj / (2.0 * stiffness.sqrt() * inertia.sqrt())
            }
        };
        if !(0.0..1.0).contains(&damping_ratio) {
            return Err(Error::OutOfRange {
                what: "damping ratio D".into(),
                requirement: "in [0, 1) (paper 001 treats underdamped joints)".into(),
                value: damping_ratio,
            });
        }
        let omega = stiffness.sqrt() / inertia.sqrt();
        let sqrt_esl = omega * phi_max / u_max;
        if !sqrt_esl.is_finite() || !(SQRT_ESL_RANGE.0..=SQRT_ESL_RANGE.1).contains(&sqrt_esl) {
            return Err(Error::OutOfRange {
                what: "energy ratio sqrt(e_SL) = omega phi_max / u_max".into(),
                requirement: "between 1e-6 and 1e6".into(),
                value: sqrt_esl,
            });
        }
        Ok(Self { inertia, stiffness, damping_ratio, phi_max, u_max, omega, unit: Unit::new(damping_ratio, sqrt_esl) })
    }

    /// Link inertia M.
    pub fn inertia(&self) -> f64 {
        self.inertia
    }
    /// Joint stiffness K.
    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }
    /// Damping ratio D = D_J / (2√(K M)).
    pub fn damping_ratio(&self) -> f64 {
        self.damping_ratio
    }
    /// Damping coefficient D_J = 2 D √K √M.
    pub fn damping_coefficient(&self) -> f64 {
        2.0 * self.damping_ratio * self.stiffness.sqrt() * self.inertia.sqrt()
    }
    /// Maximum deflection φmax.
    pub fn phi_max(&self) -> f64 {
        self.phi_max
    }
    /// Motor velocity limit u_max = θ̇max.
    pub fn u_max(&self) -> f64 {
        self.u_max
    }
    /// Undamped eigenfrequency ω = √(K/M) [rad/s].
    pub fn omega(&self) -> f64 {
        self.omega
    }
    /// Damped eigenfrequency ω_d = ω √(1 − D²) [rad/s] (paper 001 after (17)).
    pub fn omega_d(&self) -> f64 {
        self.omega * self.unit.wd
    }
    /// Energy ratio √e_SL = ω φmax / u_max (paper 001 Sec. III-A; paper 000: √(2U/M) / u_max).
    pub fn sqrt_esl(&self) -> f64 {
        self.unit.e
    }
    /// Exploitable spring energy U = ½ K φmax².
    pub fn spring_energy(&self) -> f64 {
        0.5 * self.stiffness * self.phi_max * self.phi_max
    }
    /// The switching time of the bang-bang control t_s = π / ω_d (paper 001 after (17)).
    pub fn switching_time(&self) -> f64 {
        std::f64::consts::PI / self.omega_d()
    }
    /// The system matrix A and input vector b of (8).
    pub fn system(&self) -> ([[f64; 2]; 2], [f64; 2]) {
        let (d, w) = (self.damping_ratio, self.omega);
        ([[-2.0 * d * w, w * w], [-1.0, 0.0]], [2.0 * d * w, 1.0])
    }
    /// The exact flow of this joint's linear dynamics.
    pub fn flow(&self) -> super::ExactFlow {
        super::ExactFlow { omega: self.omega, damping_ratio: self.damping_ratio }
    }

    /// A physical state [q̇, φ] in the dimensionless units of the theory: [q̇ / u_max, φ ω / u_max]
    /// (time in units of 1/ω). In them ω = 1, u_max = 1 and φmax = √e_SL.
    pub fn to_unit(&self, x: [f64; 2]) -> [f64; 2] {
        [x[0] / self.u_max, x[1] * self.omega / self.u_max]
    }
    /// The inverse of [`ViscoElasticJoint::to_unit`].
    pub fn from_unit(&self, x: [f64; 2]) -> [f64; 2] {
        [x[0] * self.u_max, x[1] * self.u_max / self.omega]
    }
}
