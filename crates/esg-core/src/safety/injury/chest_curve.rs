//! The threshold curve of a chest model, tabulated once so that evaluating it for thousands of masses
//! costs no simulation.
//!
//! [`ChestThresholdCurve::new`] simulates the model ([`ChestModel::threshold_speed`]) at
//! [`POINTS_PER_DECADE`] log-spaced masses per decade from [`TABLE_MIN_MASS`] to [`TABLE_MAX_MASS`] and
//! at m = +∞, all at construction (nothing is computed lazily). [`ChestThresholdCurve::speed`] then
//! interpolates:
//!
//! * inside [`TABLE_MIN_MASS`, `TABLE_MAX_MASS`]: linearly in log–log coordinates (ln v against ln m);
//! * above [`TABLE_MAX_MASS`] up to +∞: linearly in 1/m between the last tabulated mass and m = +∞
//!   (1/m = 0), where the curve is smooth;
//! * below [`TABLE_MIN_MASS`]: no table — one simulation per call ([`ChestModel::threshold_speed`]).
//!
//! Interpolation error: for the Lobdell parameters the interpolated speed differs from the simulated
//! one by at most [`INTERPOLATION_ERROR`] (relative), measured at the midpoints of all table intervals
//! (test `chest_curve_interpolation_error` in crates/esg-core/tests/safety_injury.rs).

use std::fmt;

use crate::error::Result;

use super::chest_model::ChestModel;
use super::injury_limit::check_reflected_mass;

/// The smallest tabulated mass \[kg\].
pub const TABLE_MIN_MASS: f64 = 1e-3;
/// The largest tabulated finite mass \[kg\].
pub const TABLE_MAX_MASS: f64 = 1e5;
/// Tabulated masses per decade.
pub const POINTS_PER_DECADE: usize = 24;
/// The largest relative interpolation error measured for the Lobdell parameters (module documentation).
pub const INTERPOLATION_ERROR: f64 = 5e-4;

/// The tabulated threshold speed v_thr(m) of a chest model (module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct ChestThresholdCurve {
    model: ChestModel,
    ln_masses: Vec<f64>,
    ln_speeds: Vec<f64>,
    speed_at_infinity: f64,
}

impl ChestThresholdCurve {
    /// Tabulates the threshold curve of `model` (about two hundred simulations, some 25 ms).
    ///
    /// # Errors
    /// The model's validation errors; [`crate::Error::SimulationUnfinished`] if a simulation does not end.
    pub fn new(model: ChestModel) -> Result<Self> {
        model.validate()?;
        let decades = (TABLE_MAX_MASS / TABLE_MIN_MASS).log10().round() as usize;
        let n = decades * POINTS_PER_DECADE + 1;
        let (lo, hi) = (TABLE_MIN_MASS.ln(), TABLE_MAX_MASS.ln());
        let ln_masses: Vec<f64> = (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect();
        let ln_speeds = ln_masses.iter().map(|&ln_m| model.threshold_speed(ln_m.exp()).map(f64::ln)).collect::<Result<Vec<_>>>()?;
        let speed_at_infinity = model.threshold_speed(f64::INFINITY)?;
        Ok(Self { model, ln_masses, ln_speeds, speed_at_infinity })
    }

    /// The curve of Lobdell's chest model with the Compression Criterion ([`ChestModel::lobdell`]).
    ///
    /// # Errors
    /// As [`ChestThresholdCurve::new`] (not for the shipped parameters: tested).
    pub fn lobdell() -> Result<Self> {
        Self::new(ChestModel::lobdell())
    }

    /// The model tabulated.
    pub fn model(&self) -> &ChestModel {
        &self.model
    }

    /// The tabulated masses \[kg\] and threshold speeds [m/s] (without m = +∞).
    pub fn points(&self) -> Vec<(f64, f64)> {
        self.ln_masses.iter().zip(&self.ln_speeds).map(|(m, v)| (m.exp(), v.exp())).collect()
    }

    /// The threshold speed for an infinite impactor mass [m/s].
    pub fn speed_at_infinity(&self) -> f64 {
        self.speed_at_infinity
    }

    /// The threshold speed [m/s] at `mass` \[kg\] (+∞ allowed), interpolated (module documentation).
    ///
    /// # Errors
    /// As [`super::InjuryLimit::permissible_speed`]; below [`TABLE_MIN_MASS`] those of
    /// [`ChestModel::threshold_speed`].
    pub fn speed(&self, mass: f64) -> Result<f64> {
        check_reflected_mass(mass)?;
        if mass < TABLE_MIN_MASS {
            return self.model.threshold_speed(mass);
        }
        let last = self.ln_masses.len() - 1;
        if mass >= TABLE_MAX_MASS {
            // Linear in 1/m between (1/m_max, v(m_max)) and (0, v(inf)).
            let v_max = self.ln_speeds[last].exp();
            let s = TABLE_MAX_MASS / mass; // 1 at m_max, 0 at infinity
            return Ok(self.speed_at_infinity + s * (v_max - self.speed_at_infinity));
        }
        let ln_m = mass.ln();
        let i = self.ln_masses.partition_point(|&x| x <= ln_m).saturating_sub(1).min(last - 1);
        let (x0, x1, y0, y1) = (self.ln_masses[i], self.ln_masses[i + 1], self.ln_speeds[i], self.ln_speeds[i + 1]);
        let s = ((ln_m - x0) / (x1 - x0)).clamp(0.0, 1.0);
        Ok((y0 + s * (y1 - y0)).exp())
    }

    /// A one-line description for reports.
    pub fn describe(&self) -> String {
        format!(
            "chest model threshold (peak deflection {} mm), {}; tabulated {:e} to {:e} kg, {} points per decade, log-log interpolation (error < {:e})",
            self.model.deflection_threshold_m * 1e3,
            self.model.describe(),
            TABLE_MIN_MASS,
            TABLE_MAX_MASS,
            POINTS_PER_DECADE,
            INTERPOLATION_ERROR
        )
    }
}

impl fmt::Display for ChestThresholdCurve {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.describe())
    }
}
