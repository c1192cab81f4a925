//! A user-supplied injury threshold: a table of (reflected mass, permissible speed) points, read from CSV.
//!
//! # File format
//!
//! ```text
//! # lines starting with '#' are comments (name the source of the data here)
//! mass_kg,speed_m_per_s
//! 1,4.0
//! 10,2.0
//! 100,1.0
//! ```
//!
//! The first non-comment line is a header (its text is free, it must have two columns); every further
//! line is one point: the mass \[kg\] and the permissible speed [m/s], both finite and positive, the masses
//! strictly increasing; at least two points.
//!
//! # Interpolation
//!
//! Between two neighbouring points (m_i, v_i), (m_{i+1}, v_{i+1}) the speed is interpolated linearly in
//! log–log coordinates — a power law through both points:
//!
//! > ln v = ln v_i + (ln m − ln m_i) / (ln m_{i+1} − ln m_i) · (ln v_{i+1} − ln v_i),
//!
//! because injury thresholds over masses spanning decades are close to power laws (an energy criterion
//! gives v ∝ m^(-1/2)), which a log–log segment reproduces exactly. At a tabulated mass the tabulated
//! speed is returned. Masses outside [m_first, m_last] (including +∞) are **not extrapolated**:
//! [`ThresholdTable::speed`] answers `None`, "outside the table".

use std::fmt;
use std::path::Path;

use crate::error::{Error, Result};

use super::injury_limit::check_reflected_mass;

/// A threshold curve given as points, interpolated log–log (module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct ThresholdTable {
    masses: Vec<f64>,
    speeds: Vec<f64>,
    source: String,
}

impl ThresholdTable {
    /// A table from points (mass \[kg\], speed [m/s]); `source` names where they come from (for reports).
    ///
    /// # Errors
    /// [`Error::TableRow`] naming the point (as "line" = its 1-based index + 1, as if line 1 were a
    /// header) for a non-finite or non-positive value or a mass not above the previous one;
    /// [`Error::MalformedData`] for fewer than two points.
    pub fn from_points(points: &[(f64, f64)], source: &str) -> Result<Self> {
        let what = format!("threshold table '{source}'");
        let mut table =
            Self { masses: Vec::with_capacity(points.len()), speeds: Vec::with_capacity(points.len()), source: source.to_owned() };
        for (i, &(m, v)) in points.iter().enumerate() {
            table.push(&what, i as u64 + 2, m, v)?;
        }
        table.finish(&what)
    }

    /// Reads a table from CSV text (format: module documentation); `source` names it in errors and reports.
    ///
    /// # Errors
    /// [`Error::TableRow`] naming the line for a row with other than two columns, a value that is not a
    /// number, NaN or infinite, not positive, or a mass not above the previous row's;
    /// [`Error::MalformedData`] for a file without header or with fewer than two rows.
    pub fn from_csv_str(text: &str, source: &str) -> Result<Self> {
        let what = format!("threshold table '{source}'");
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let header = reader.headers().map_err(|e| Error::MalformedData { what: what.clone(), reason: e.to_string() })?.clone();
        if header.is_empty() {
            return Err(Error::MalformedData { what, reason: "no header line (expected e.g. 'mass_kg,speed_m_per_s')".to_owned() });
        }
        if header.len() != 2 {
            let line = header.position().map_or(1, |p| p.line());
            return Err(Error::TableRow {
                what,
                line,
                reason: format!("the header has {} columns, expected 2 (mass kg, speed m/s)", header.len()),
            });
        }
        let mut table = Self { masses: Vec::new(), speeds: Vec::new(), source: source.to_owned() };
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line());
                Error::TableRow { what: what.clone(), line, reason: e.to_string() }
            })?;
            let line = record.position().map_or(0, |p| p.line());
            if record.len() != 2 {
                return Err(Error::TableRow { what, line, reason: format!("{} columns, expected 2 (mass kg, speed m/s)", record.len()) });
            }
            let parse = |column: &str, text: &str| {
                text.parse::<f64>().map_err(|_| Error::TableRow {
                    what: what.clone(),
                    line,
                    reason: format!("{column} '{text}' is not a number"),
                })
            };
            let mass = parse("mass", &record[0])?;
            let speed = parse("speed", &record[1])?;
            table.push(&what, line, mass, speed)?;
        }
        table.finish(&what)
    }

    /// Reads a table from a CSV file (format: module documentation); the file name is its source.
    ///
    /// # Errors
    /// [`Error::DataFileRead`] if the file cannot be read, otherwise as [`ThresholdTable::from_csv_str`].
    pub fn from_csv_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::DataFileRead {
            what: "threshold table".to_owned(),
            path: path.to_owned(),
            source,
        })?;
        Self::from_csv_str(&text, &path.display().to_string())
    }

    fn push(&mut self, what: &str, line: u64, mass: f64, speed: f64) -> Result<()> {
        let bad = |reason: String| Err(Error::TableRow { what: what.to_owned(), line, reason });
        if !mass.is_finite() || mass <= 0.0 {
            return bad(format!("mass {mass} kg must be finite and positive"));
        }
        if !speed.is_finite() || speed <= 0.0 {
            return bad(format!("speed {speed} m/s must be finite and positive"));
        }
        if let Some(&previous) = self.masses.last() {
            if mass <= previous {
                return bad(format!("mass {mass} kg is not above the previous row's {previous} kg (masses must increase strictly)"));
            }
        }
        self.masses.push(mass);
        self.speeds.push(speed);
        Ok(())
    }

    fn finish(self, what: &str) -> Result<Self> {
        if self.masses.len() < 2 {
            return Err(Error::MalformedData {
                what: what.to_owned(),
                reason: format!("{} data rows, at least 2 are needed", self.masses.len()),
            });
        }
        Ok(self)
    }

    /// The tabulated masses \[kg\], increasing.
    pub fn masses(&self) -> &[f64] {
        &self.masses
    }

    /// The tabulated speeds [m/s].
    pub fn speeds(&self) -> &[f64] {
        &self.speeds
    }

    /// Where the table comes from (the file name or the `source` given).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The permissible speed [m/s] at `mass` \[kg\], interpolated log–log; `None` outside the table's mass
    /// range (no extrapolation; +∞ is outside).
    ///
    /// # Errors
    /// As [`super::InjuryLimit::permissible_speed`]: NaN, non-positive masses.
    pub fn speed(&self, mass: f64) -> Result<Option<f64>> {
        check_reflected_mass(mass)?;
        let (first, last) = (self.masses[0], self.masses[self.masses.len() - 1]);
        if !(first..=last).contains(&mass) {
            return Ok(None);
        }
        // The segment [m_i, m_{i+1}] holding the mass: i = the number of masses <= mass, minus one.
        let i = self.masses.partition_point(|&m| m <= mass).saturating_sub(1).min(self.masses.len() - 2);
        let (m0, m1, v0, v1) = (self.masses[i], self.masses[i + 1], self.speeds[i], self.speeds[i + 1]);
        if mass == m0 {
            return Ok(Some(v0));
        }
        if mass == m1 {
            return Ok(Some(v1));
        }
        let s = (mass.ln() - m0.ln()) / (m1.ln() - m0.ln());
        Ok(Some((v0.ln() + s * (v1.ln() - v0.ln())).exp()))
    }

    /// A one-line description for reports.
    pub fn describe(&self) -> String {
        format!(
            "threshold table '{}' ({} points, {} to {} kg, log-log interpolation, none outside)",
            self.source,
            self.masses.len(),
            self.masses[0],
            self.masses[self.masses.len() - 1]
        )
    }
}

impl fmt::Display for ThresholdTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.describe())
    }
}
