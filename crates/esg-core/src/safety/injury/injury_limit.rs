//! The pluggable injury limit of the Safety Map: "what is the highest permissible impact speed for a
//! robot of effective (reflected) mass m_R?", answered by one of the body models of this module.

use std::fmt;

use crate::error::{Error, Result};

use super::chest_curve::ChestThresholdCurve;
use super::iso_ts_15066::BodyRegion;
use super::threshold_table::ThresholdTable;

/// The smallest reflected mass \[kg\] an injury limit accepts (1 mg). Below it the ISO formula's speed and
/// the chest model's time step leave the range esg computes in; no robot has a smaller reflected mass.
pub const MIN_REFLECTED_MASS: f64 = 1e-6;

/// Checks a reflected mass: not NaN, positive and at least [`MIN_REFLECTED_MASS`], `+∞` allowed.
pub(crate) fn check_reflected_mass(mass: f64) -> Result<()> {
    if mass.is_nan() {
        return Err(Error::NotFinite { what: "reflected mass m_R [kg]".to_owned(), value: mass });
    }
    if mass < MIN_REFLECTED_MASS {
        return Err(Error::OutOfRange {
            what: "reflected mass m_R [kg]".to_owned(),
            requirement: format!("at least {MIN_REFLECTED_MASS:e} kg (or +inf)"),
            value: mass,
        });
    }
    Ok(())
}

/// A human injury limit: the permissible impact speed as a function of the robot's reflected mass.
///
/// * [`InjuryLimit::IsoTs15066`]: ISO/TS 15066:2016 Annex A transient contact for one body region,
///   v = F_T / sqrt(μ K) ([`BodyRegion::permissible_speed`]).
/// * [`InjuryLimit::ChestModel`]: the speed at which Lobdell's chest model (or a user's parameters)
///   reaches the Compression Criterion's deflection, tabulated ([`ChestThresholdCurve`]) — the curve
///   of paper 000 Fig. 7.
/// * [`InjuryLimit::Table`]: a user's (mass, speed) table, log–log interpolated, `None` outside it.
///
/// Cheap to evaluate for thousands of masses (no simulation per call for the chest model inside its
/// tabulated range), `Send + Sync + Clone`.
#[derive(Clone, Debug)]
pub enum InjuryLimit {
    /// ISO/TS 15066:2016 Annex A transient contact with one body region.
    IsoTs15066(BodyRegion),
    /// The threshold speed of a lumped-parameter chest model under the Compression Criterion.
    ChestModel(ChestThresholdCurve),
    /// A user-supplied threshold table.
    Table(ThresholdTable),
}

impl InjuryLimit {
    /// The default chest limit of paper 000 Fig. 7: Lobdell's chest model with the Compression Criterion
    /// (22 mm), tabulated ([`ChestThresholdCurve::lobdell`]).
    ///
    /// # Errors
    /// Only if a simulation of the tabulation fails ([`Error::SimulationUnfinished`]); not for the
    /// shipped parameters (tested).
    pub fn chest_lobdell() -> Result<Self> {
        Ok(Self::ChestModel(ChestThresholdCurve::lobdell()?))
    }

    /// The highest permissible impact speed [m/s] for a robot of reflected mass `reflected_mass` \[kg\]
    /// (`f64::INFINITY` allowed); `None` when the limit has no answer there (a table outside its mass
    /// range).
    ///
    /// # Errors
    /// [`Error::NotFinite`] for NaN, [`Error::OutOfRange`] for a mass below [`MIN_REFLECTED_MASS`] (zero,
    /// negative, −∞); for the chest model below its tabulated range, the errors of the simulation.
    pub fn permissible_speed(&self, reflected_mass: f64) -> Result<Option<f64>> {
        match self {
            Self::IsoTs15066(region) => region.permissible_speed(reflected_mass).map(Some),
            Self::ChestModel(curve) => curve.speed(reflected_mass).map(Some),
            Self::Table(table) => table.speed(reflected_mass),
        }
    }

    /// A one-line, human-readable description naming the model, its parameters' source and the formula
    /// or interpolation (for reports).
    pub fn describe(&self) -> String {
        match self {
            Self::IsoTs15066(region) => region.describe(),
            Self::ChestModel(curve) => curve.describe(),
            Self::Table(table) => table.describe(),
        }
    }
}

impl fmt::Display for InjuryLimit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.describe())
    }
}
