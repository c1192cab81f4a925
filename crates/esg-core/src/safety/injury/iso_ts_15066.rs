//! The body model of ISO/TS 15066:2016 Annex A for transient (free, unconstrained) contact: per body
//! region the effective human mass, the effective spring constant and the maximum permissible force.
//!
//! # The formula (ISO/TS 15066:2016, Annex A.3–A.5)
//!
//! The contact is modelled as two masses, the robot's effective (reflected) mass m_R and the body
//! region's effective mass m_H, colliding through one linear spring K (the body region's effective
//! spring constant). With the reduced mass μ = (1/m_H + 1/m_R)⁻¹ the whole relative kinetic energy
//! ½ μ v² is stored in the spring at the instant of maximum force F = K·x, so ½ μ v² = F²/(2K), and the
//! highest permissible relative speed is
//!
//! > v_max = F_T / sqrt(μ K),  F_T = 2 · F_quasi-static (Table A.2: the transient limit is twice the
//! > quasi-static one), K in N/m.
//!
//! For m_R = +∞ (a robot that does not slow down) μ = m_H and v_max = F_T / sqrt(m_H K).
//!
//! # The table and its sources
//!
//! The values below are ISO/TS 15066:2016 Table A.2 (maximum permissible quasi-static force F per body
//! region) and Table A.3 (effective mass m_H and effective spring constant K per body region). The
//! standard itself is sold by ISO and was not available to us; the values were checked against two
//! independent public reproductions of those tables (in public GitHub repositories found by exact-text
//! search: one a JavaScript playground listing `[region, F_qs N, K N/mm, m_H kg]` for all twelve
//! regions, the other a markdown table "ISO/TS 15066 Table 1 as reproduced in …" with the same three
//! columns) and against the public calculator at <https://safety.stimba.sk/en/pfl> (back/shoulders:
//! m_H = 40 kg, F_qs = 210 N, transient factor 2, K = 35 N/mm; chest 2 × 140 N, abdomen 2 × 110 N, pelvis
//! 2 × 180 N, upper arm 2 × 150 N, lower arm 2 × 160 N, hand 2 × 140 N) and the spring-constant table of
//! <https://inmotion-v2-preview.pages.dev/resources/cobot-safety/iso-ts-15066-body-region-force-limits/>
//! (skull/forehead 150, face 75, neck 50, back/shoulders 35, chest 25, abdomen 10 N/mm). Every value
//! agreed with the value we started from; none is confirmed from the standard's own text.
//!
//! # Regions without transient contact
//!
//! For the skull/forehead and the face, Table A.2 gives no transient value: transient contact with the
//! head is not permitted (reported by public secondary sources, e.g. a planner that refuses any layout
//! where the robot path enters "the head or face" zone, and the calculator above, which offers only the
//! seven regions from back/shoulders to hand; not confirmed from the standard's own text). esg models
//! this honestly: [`BodyRegion::transient_contact_permitted`] is `false`,
//! [`BodyRegion::transient_force`] is `None`, and [`BodyRegion::permissible_speed`] is 0 m/s for every
//! reflected mass — no impact speed is permissible — rather than an error, so that a Safety Map over
//! all regions still draws (as a line on the mass axis). The neck keeps its transient factor 2.

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};

use super::injury_limit::check_reflected_mass;

/// A body region of ISO/TS 15066:2016 Annex A (the twelve regions of Tables A.2 and A.3).
///
/// Parsed from and printed as kebab-case names: `skull-forehead`, `face`, `neck`, `back-shoulders`,
/// `chest`, `abdomen`, `pelvis`, `upper-arm`, `lower-arm`, `hand`, `thigh`, `lower-leg` (parsing also
/// accepts upper case and `_` or spaces for `-`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BodyRegion {
    /// Skull and forehead.
    SkullForehead,
    /// Face.
    Face,
    /// Neck.
    Neck,
    /// Back and shoulders.
    BackShoulders,
    /// Chest.
    Chest,
    /// Abdomen.
    Abdomen,
    /// Pelvis.
    Pelvis,
    /// Upper arms and elbow joints.
    UpperArm,
    /// Lower arms and wrist joints.
    LowerArm,
    /// Hands and fingers.
    Hand,
    /// Thighs and knees.
    Thigh,
    /// Lower legs.
    LowerLeg,
}

/// One row of the ISO/TS 15066:2016 Annex A body model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RegionValues {
    /// The kebab-case name.
    pub name: &'static str,
    /// The region as the standard names it.
    pub label: &'static str,
    /// Effective mass m_H \[kg\] (Table A.3).
    pub effective_mass_kg: f64,
    /// Effective spring constant K [N/mm] (Table A.3; the standard's unit, 1 N/mm = 1000 N/m).
    pub spring_constant_n_per_mm: f64,
    /// Maximum permissible quasi-static force F \[N\] (Table A.2).
    pub quasi_static_force_n: f64,
    /// Whether Table A.2 permits transient contact (factor 2 on the force); `false` for the head.
    pub transient_permitted: bool,
}

/// ISO/TS 15066:2016 Annex A, Tables A.2 (F) and A.3 (m_H, K), in the order of [`BodyRegion::ALL`].
/// Sources and how far each value is confirmed: the module documentation.
const TABLE: [RegionValues; 12] = [
    row("skull-forehead", "skull and forehead", 4.4, 150.0, 130.0, false),
    row("face", "face", 4.4, 75.0, 65.0, false),
    row("neck", "neck", 1.2, 50.0, 150.0, true),
    row("back-shoulders", "back and shoulders", 40.0, 35.0, 210.0, true),
    row("chest", "chest", 40.0, 25.0, 140.0, true),
    row("abdomen", "abdomen", 40.0, 10.0, 110.0, true),
    row("pelvis", "pelvis", 40.0, 25.0, 180.0, true),
    row("upper-arm", "upper arms and elbow joints", 3.0, 30.0, 150.0, true),
    row("lower-arm", "lower arms and wrist joints", 2.0, 40.0, 160.0, true),
    row("hand", "hands and fingers", 0.6, 75.0, 140.0, true),
    row("thigh", "thighs and knees", 75.0, 50.0, 220.0, true),
    row("lower-leg", "lower legs", 75.0, 60.0, 130.0, true),
];

const fn row(name: &'static str, label: &'static str, m: f64, k: f64, f: f64, transient: bool) -> RegionValues {
    RegionValues { name, label, effective_mass_kg: m, spring_constant_n_per_mm: k, quasi_static_force_n: f, transient_permitted: transient }
}

/// The factor from the quasi-static to the transient maximum permissible force (ISO/TS 15066:2016
/// Table A.2).
pub const TRANSIENT_FACTOR: f64 = 2.0;

impl BodyRegion {
    /// All twelve regions, head to foot.
    pub const ALL: [BodyRegion; 12] = [
        Self::SkullForehead,
        Self::Face,
        Self::Neck,
        Self::BackShoulders,
        Self::Chest,
        Self::Abdomen,
        Self::Pelvis,
        Self::UpperArm,
        Self::LowerArm,
        Self::Hand,
        Self::Thigh,
        Self::LowerLeg,
    ];

    /// The region's row of the table.
    pub fn values(self) -> RegionValues {
        TABLE[self as usize]
    }

    /// The kebab-case name (`"skull-forehead"`, ...).
    pub fn name(self) -> &'static str {
        self.values().name
    }

    /// Effective mass m_H \[kg\].
    pub fn effective_mass(self) -> f64 {
        self.values().effective_mass_kg
    }

    /// Effective spring constant K [N/m] (the table's N/mm × 1000).
    pub fn spring_constant(self) -> f64 {
        self.values().spring_constant_n_per_mm * 1000.0
    }

    /// Maximum permissible quasi-static force F \[N\].
    pub fn quasi_static_force(self) -> f64 {
        self.values().quasi_static_force_n
    }

    /// Whether ISO/TS 15066 permits transient contact with this region (not for skull/forehead, face).
    pub fn transient_contact_permitted(self) -> bool {
        self.values().transient_permitted
    }

    /// Maximum permissible transient force F_T = 2 F \[N\], `None` where transient contact is not
    /// permitted.
    pub fn transient_force(self) -> Option<f64> {
        self.transient_contact_permitted().then(|| TRANSIENT_FACTOR * self.quasi_static_force())
    }

    /// The highest permissible energy transferred to the region, E = F_T² / (2K) \[J\] (ISO/TS 15066
    /// Annex A.5), `None` where transient contact is not permitted.
    pub fn transferable_energy(self) -> Option<f64> {
        self.transient_force().map(|f| f * f / (2.0 * self.spring_constant()))
    }

    /// The highest permissible relative impact speed [m/s] for a robot of effective mass
    /// `reflected_mass` \[kg\]: v = F_T / sqrt(μ K) with μ = (1/m_H + 1/m_R)⁻¹; `f64::INFINITY` is allowed
    /// (μ = m_H). 0 where transient contact is not permitted.
    ///
    /// # Errors
    /// [`Error::NotFinite`] for NaN, [`Error::OutOfRange`] for a mass that is not positive or below
    /// [`super::MIN_REFLECTED_MASS`].
    pub fn permissible_speed(self, reflected_mass: f64) -> Result<f64> {
        check_reflected_mass(reflected_mass)?;
        let Some(force) = self.transient_force() else { return Ok(0.0) };
        // 1/μ = 1/m_H + 1/m_R (1/∞ = 0); v = F_T sqrt((1/μ) / K).
        let inverse_mu = 1.0 / self.effective_mass() + 1.0 / reflected_mass;
        Ok(force * (inverse_mu / self.spring_constant()).sqrt())
    }

    /// A one-line description with the values used and the source.
    pub fn describe(self) -> String {
        let v = self.values();
        let transient = match self.transient_force() {
            Some(f) => format!("F_T = 2 x {} N = {f} N", v.quasi_static_force_n),
            None => "transient contact not permitted (speed limit 0)".to_owned(),
        };
        format!(
            "ISO/TS 15066:2016 Annex A transient contact, {}: m_H = {} kg, K = {} N/mm, {transient}; v = F_T / sqrt(mu K), mu = (1/m_H + 1/m_R)^-1",
            v.label, v.effective_mass_kg, v.spring_constant_n_per_mm
        )
    }
}

impl fmt::Display for BodyRegion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for BodyRegion {
    type Err = Error;

    /// Parses a kebab-case region name (case-insensitive, `_` or space for `-`).
    ///
    /// # Errors
    /// [`Error::UnknownName`] listing the twelve names.
    fn from_str(s: &str) -> Result<Self> {
        let key: String = s.trim().chars().map(|c| if c == '_' || c == ' ' { '-' } else { c.to_ascii_lowercase() }).collect();
        Self::ALL.into_iter().find(|r| r.name() == key).ok_or_else(|| Error::UnknownName {
            what: "ISO/TS 15066 body region".to_owned(),
            name: s.to_owned(),
            expected: Self::ALL.map(|r| r.name()).join(", "),
        })
    }
}
