//! The maximum link speed of a joint started from rest: limit cycle (19)–(21), deflection bound
//! (22)–(23), the deflection at the maximum speed (24), and which of the two binds.

use super::ViscoElasticJoint;
use std::f64::consts::PI;

/// k = D / √(1 − D²), the exponent rate of the damped spirals (0 for D = 0).
fn rate(d: f64) -> f64 {
    d / (1.0 - d * d).sqrt()
}

/// F₁(D) = exp(−D/√(1−D²) · (π − atan2(2D√(1−D²), 1 − 2D²))), paper 001 eq. (20), for 0 ≤ D < 1.
///
/// The OCR text leaves unclear whether the bracket is inside the exponent; it is (docs/papers.md,
/// design §4), and the tests check it by simulating the bang-bang limit cycle. Derivation: on the
/// limit-cycle arc with u = u_max from [−a, 0] the speed deviation from u_max is
/// (a + u_max) e^{−Dωt} cos(ω_d t + ψ)/cos ψ with sin ψ = D; it peaks at ω_d t = π − 2ψ, where the
/// factor is F₁ = e^{−k(π − 2ψ)}, 2ψ = atan2(2D√(1−D²), 1 − 2D²). Note F₁ = F₃².
pub fn f1(d: f64) -> f64 {
    let s = (1.0 - d * d).sqrt();
    (-rate(d) * (PI - (2.0 * d * s).atan2(1.0 - 2.0 * d * d))).exp()
}

/// F₂(D) = exp(−π D / √(1 − D²)), paper 001 eq. (21): the decay of the spiral over one half period
/// π/ω_d (e^{A π/ω_d} = −F₂ I).
pub fn f2(d: f64) -> f64 {
    (-PI * rate(d)).exp()
}

/// F₃(D) = exp(−D/√(1−D²) · atan(√(1−D²)/D)), paper 001 eq. (23), for 0 ≤ D < 1 (F₃(0) = 1).
///
/// As for (20), the whole product is the exponent: read literally, F₃ → 0 for D → 0 and (22) would
/// contradict the undamped speed u_max + ω φmax of paper 000 eq. (2). Derivation: from x_ch =
/// [u_max, φmax] with u = u_max the speed is u_max + ω² φmax e^{−Dωt} sin(ω_d t)/ω_d, largest at
/// ω_d t = atan(√(1−D²)/D) = acos D with value u_max + ω φmax F₃.
pub fn f3(d: f64) -> f64 {
    let s = (1.0 - d * d).sqrt();
    (-rate(d) * s.atan2(d)).exp()
}

/// Which constraint limits the maximum speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MaxSpeedBound {
    /// The bang-bang limit cycle (case r1): (19), approached only after infinitely many motor cycles.
    LimitCycle,
    /// The maximum deflection (cases r2, r3): (22), reached from the charged state x_ch = [u_max, φmax].
    Deflection,
}

/// The maximum link speed reachable from rest and the constraint that limits it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaxSpeed {
    /// The speed [rad/s or m/s].
    pub speed: f64,
    /// Which of (19) and (22) binds.
    pub bound: MaxSpeedBound,
}

impl ViscoElasticJoint {
    /// The peak speed of the bang-bang limit cycle, q̇max,lc = u_max (1 + 2 F₁(D) / (1 − F₂(D))),
    /// paper 001 eq. (19); `None` for D = 0 (no limit cycle: the speed grows without bound).
    pub fn max_speed_limit_cycle(&self) -> Option<f64> {
        let d = self.damping_ratio();
        (d > 0.0).then(|| self.u_max() * (1.0 + 2.0 * f1(d) / (1.0 - f2(d))))
    }

    /// The largest |φ| on the limit cycle, φ_lc = 2 u_max F₃(D) / (ω (1 − F₂(D))) (the deflection bound
    /// of case r1, equivalent to (25)); `None` for D = 0.
    pub fn limit_cycle_max_deflection(&self) -> Option<f64> {
        let d = self.damping_ratio();
        (d > 0.0).then(|| 2.0 * self.u_max() * f3(d) / (self.omega() * (1.0 - f2(d))))
    }

    /// The deflection-bounded maximum speed q̇max,φmax = u_max (1 + √e_SL F₃(D)) = u_max + ω φmax F₃(D),
    /// paper 001 eq. (22): from x_ch = [u_max, φmax] with u = u_max. For D = 0 it is u_max + ω φmax =
    /// u_max + √(2U/M) (paper 000 eq. (2)).
    pub fn max_speed_deflection_bounded(&self) -> f64 {
        self.u_max() * (1.0 + self.sqrt_esl() * f3(self.damping_ratio()))
    }

    /// The maximum speed the joint reaches from rest: the smaller of (19) and (22) (case r1: the limit
    /// cycle, its supremum not attained; r2, r3: the deflection bound, attained).
    pub fn max_speed(&self) -> MaxSpeed {
        let phi = self.max_speed_deflection_bounded();
        match self.max_speed_limit_cycle() {
            Some(lc) if lc < phi => MaxSpeed { speed: lc, bound: MaxSpeedBound::LimitCycle },
            _ => MaxSpeed { speed: phi, bound: MaxSpeedBound::Deflection },
        }
    }

    /// The deflection where the maximum speed is reached, φ = 2D/ω (q̇max − u_max), paper 001 eq. (24)
    /// (q̈ = 0 in (7) with u = u_max), for the binding maximum of [`ViscoElasticJoint::max_speed`]. Zero for
    /// D = 0: all spring energy becomes kinetic energy.
    pub fn deflection_at_max_speed(&self) -> f64 {
        2.0 * self.damping_ratio() / self.omega() * (self.max_speed().speed - self.u_max())
    }
}
