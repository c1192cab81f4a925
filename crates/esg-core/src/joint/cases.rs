//! The case boundaries (25), (27), (28) in the (√e_SL, D) plane, the reaching case r1/r2/r3, the braking
//! case b1/b2, whether R ⊂ B, and the design regions I–VIII of paper 001 Fig. 10.

use super::max_speed::{f1, f2, f3};
use super::reachable::{reach_polyline, ReachBoundary};
use super::ViscoElasticJoint;
use std::f64::consts::PI;

/// √e_SL,r12(D) = 2 F₁(D) / ((1 − F₂(D)) F₃(D)), paper 001 eq. (25): the boundary between r1 (above) and
/// r2 (below), where (19) = (22). Since F₁ = F₃² it equals 2F₃/(1 − F₂), the √e_SL at which the limit
/// cycle's largest deflection equals φmax. Infinite for D = 0.
pub fn sqrt_esl_r12(d: f64) -> f64 {
    if d <= 0.0 {
        f64::INFINITY
    } else {
        2.0 * f1(d) / ((1.0 - f2(d)) * f3(d))
    }
}

/// √e_SL,r23(D) = F₃(D), paper 001 eq. (27) (from (26), φ_Sr,max = u_max F₃(D)/ω, the largest deflection of
/// the first curve of S_r): the boundary between r2 (above) and r3 (below).
pub fn sqrt_esl_r23(d: f64) -> f64 {
    f3(d)
}

/// √e_SL,b12(D) = exp(D/√(1−D²) · (π − atan(√(1−D²)/D))), paper 001 eq. (28): the largest deflection of
/// the first curve of S_b in units of u_max/ω (the backward arc of u_max from the origin peaks at
/// ω_d t = π/2 + asin D). b1 above, b2 below. As in (20) and (23), the bracket belongs to the exponent;
/// the tests check the value against the traced curve.
pub fn sqrt_esl_b12(d: f64) -> f64 {
    let s = (1.0 - d * d).sqrt();
    (d / s * (PI - s.atan2(d))).exp()
}

/// The boundary R ⊂ B of Fig. 10: the √e_SL above which the reachable set lies in the brakable set, for
/// damping ratio D (0 ≤ D < 1), or `None` if R ⊄ B for every √e_SL up to 10⁶.
///
/// The paper omits its analytic form. Computed by bisection (60 halvings, on a logarithmic scale) of
/// [`ViscoElasticJoint::reachable_subset_of_brakable`]'s criterion q̇(P) ≤ u_max over √e_SL; in case r1
/// (above (25)) R ⊂ B always holds. That R ⊂ B holds exactly above one threshold is an observation the
/// tests check on a grid of D and √e_SL, not a theorem.
pub fn sqrt_esl_subset_boundary(d: f64) -> Option<f64> {
    if !(0.0..1.0).contains(&d) {
        return None;
    }
    let subset = |e: f64| {
        let unit = super::spiral::Unit::new(d, e);
        let case = if e > sqrt_esl_r12(d) {
            ReachingCase::R1
        } else if e < sqrt_esl_r23(d) {
            ReachingCase::R3
        } else {
            ReachingCase::R2
        };
        match unit.reach_boundary(case) {
            ReachBoundary::Deflection(_, a2) => a2.end(&unit)[0] <= 1.0,
            ReachBoundary::LimitCycle(_) => true,
        }
    };
    let (mut lo, mut hi) = (1e-6f64, sqrt_esl_r12(d).min(1e6) * (1.0 + 1e-12));
    if subset(lo) {
        return Some(lo);
    }
    if !subset(hi) {
        return None;
    }
    for _ in 0..60 {
        let mid = (lo * hi).sqrt();
        if subset(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The reaching case of paper 001 Sec. III-A.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ReachingCase {
    /// r1: R is enclosed by the bang-bang limit cycle; every state by bang-bang control (√e_SL > (25)).
    R1,
    /// r2: R is bounded by the maximum deflection; every state by bang-bang control ((27) ≤ √e_SL ≤ (25)).
    R2,
    /// r3: φmax cuts the first curve of S_r; quasi-singular arcs (boundary control on |φ| = φmax) occur
    /// (√e_SL < (27)).
    R3,
}

/// The braking case of paper 001 Sec. III-B.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BrakingCase {
    /// b1: the first curve of S_b lies within |φ| ≤ φmax (√e_SL ≥ (28)).
    B1,
    /// b2: φmax cuts the first curve of S_b; quasi-singular arcs occur (√e_SL < (28)).
    B2,
}

/// The design regions of paper 001 Fig. 10: the combinations of reaching case, braking case and whether
/// R ⊂ B that occur in the (√e_SL, D) plane for 0 ≤ D < 1.
///
/// The figure itself is not in the project's copy of the paper; its text fixes: I and II have
/// quasi-singular solutions for reaching and braking (r3, and then always b2 since (27) ≤ 1 ≤ (28));
/// III–VIII reach by bang-bang (r1 or r2); V–VII brake by bang-bang (b1); V has the best energy storage
/// with low damping; R ⊂ B needs more damping. Sweeping D ∈ [0, 1) and √e_SL ∈ [0.05, 5] (the tests
/// do) shows exactly eight combinations, which fit these constraints one to one when each of r3, r2 with
/// b2, and r2 with b1 is split by R ⊂ B: r1 always has R ⊂ B, and r1 with b2 occurs only with it. The
/// assignment of the numbers within the constraints (⊄ before ⊂) is esg's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DesignRegion {
    /// r3, b2, R ⊄ B: quasi-singular arcs both ways, low damping.
    I,
    /// r3, b2, R ⊂ B.
    II,
    /// r2, b2, R ⊄ B.
    III,
    /// r2, b2, R ⊂ B.
    IV,
    /// r2, b1, R ⊄ B: bang-bang both ways, high energy ratio and low damping (the paper's favourite).
    V,
    /// r2, b1, R ⊂ B.
    VI,
    /// r1, b1 (R ⊂ B).
    VII,
    /// r1, b2 (R ⊂ B).
    VIII,
}

impl DesignRegion {
    /// The combination (reaching case, braking case, R ⊂ B) the region stands for.
    pub fn describe(&self) -> &'static str {
        match self {
            Self::I => "r3, b2, R not a subset of B",
            Self::II => "r3, b2, R subset of B",
            Self::III => "r2, b2, R not a subset of B",
            Self::IV => "r2, b2, R subset of B",
            Self::V => "r2, b1, R not a subset of B",
            Self::VI => "r2, b1, R subset of B",
            Self::VII => "r1, b1, R subset of B",
            Self::VIII => "r1, b2, R subset of B",
        }
    }
}

impl ReachingCase {
    /// The paper's name: "r1", "r2", "r3".
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::R1 => "r1",
            Self::R2 => "r2",
            Self::R3 => "r3",
        }
    }
}

impl BrakingCase {
    /// The paper's name: "b1", "b2".
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::B1 => "b1",
            Self::B2 => "b2",
        }
    }
}

impl DesignRegion {
    /// The roman numeral of Fig. 10: "I" … "VIII".
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::I => "I",
            Self::II => "II",
            Self::III => "III",
            Self::IV => "IV",
            Self::V => "V",
            Self::VI => "VI",
            Self::VII => "VII",
            Self::VIII => "VIII",
        }
    }
}

macro_rules! display_as_str {
    ($($t:ty),*) => {$(
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }
    )*};
}
display_as_str!(ReachingCase, BrakingCase, DesignRegion);

impl ViscoElasticJoint {
    /// The reaching case from (25) and (27).
    pub fn reaching_case(&self) -> ReachingCase {
        let (e, d) = (self.sqrt_esl(), self.damping_ratio());
        if e > sqrt_esl_r12(d) {
            ReachingCase::R1
        } else if e < sqrt_esl_r23(d) {
            ReachingCase::R3
        } else {
            ReachingCase::R2
        }
    }

    /// The braking case from (28).
    pub fn braking_case(&self) -> BrakingCase {
        if self.sqrt_esl() >= sqrt_esl_b12(self.damping_ratio()) {
            BrakingCase::B1
        } else {
            BrakingCase::B2
        }
    }

    /// Whether the reachable set lies in the brakable set, R ⊂ B (paper 001 Sec. III-C, Fig. 9).
    ///
    /// The paper states the criterion through the point P where the boundary of R meets φ = −φmax and
    /// omits its analytic form. Computed here numerically: R ⊂ B when every point of R's boundary polyline
    /// (64 points per arc, exact flow) lies in B (exact membership test). In cases r2, r3 this agrees with
    /// the paper's criterion read as q̇(P) ≤ u_max — B's lower edge ends at x_ch⁻ = [u_max, −φmax] — which
    /// [`ViscoElasticJoint::reach_lower_corner_speed`] returns; the OCR text's "≥" is taken as garbled.
    pub fn reachable_subset_of_brakable(&self) -> bool {
        let unit = &self.unit;
        reach_polyline(unit, self.reaching_case(), 64).iter().all(|&p| unit.in_brakable(p))
    }

    /// The speed q̇(P) at which the boundary of R meets φ = −φmax (cases r2, r3; `None` in case r1, where
    /// R does not reach the deflection limit).
    pub fn reach_lower_corner_speed(&self) -> Option<f64> {
        match self.unit.reach_boundary(self.reaching_case()) {
            ReachBoundary::Deflection(_, a2) => Some(a2.end(&self.unit)[0] * self.u_max()),
            ReachBoundary::LimitCycle(_) => None,
        }
    }

    /// The design region of Fig. 10 (see [`DesignRegion`]).
    pub fn design_region(&self) -> DesignRegion {
        let subset = self.reachable_subset_of_brakable();
        match (self.reaching_case(), self.braking_case(), subset) {
            (ReachingCase::R3, _, false) => DesignRegion::I,
            (ReachingCase::R3, _, true) => DesignRegion::II,
            (ReachingCase::R2, BrakingCase::B2, false) => DesignRegion::III,
            (ReachingCase::R2, BrakingCase::B2, true) => DesignRegion::IV,
            (ReachingCase::R2, BrakingCase::B1, false) => DesignRegion::V,
            (ReachingCase::R2, BrakingCase::B1, true) => DesignRegion::VI,
            // r1 with R ⊄ B does not occur (the limit cycle lies in B); classified by the braking case.
            (ReachingCase::R1, BrakingCase::B1, _) => DesignRegion::VII,
            (ReachingCase::R1, BrakingCase::B2, _) => DesignRegion::VIII,
        }
    }
}
