//! Maximum speeds of many sets over many directions.

use super::{Hypothesis, Method, Sense, VelocityAnalysis};
use crate::error::Result;

/// The speeds of the sets of one sense: per hypothesis, one speed per direction.
pub type SenseSpeeds = Vec<(Hypothesis, Vec<f64>)>;

/// Radial speeds of every requested (sense, hypothesis) pair over a list of directions.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedTable {
    /// The unit directions, in task coordinates.
    pub directions: Vec<Vec<f64>>,
    /// Per sense, per hypothesis, one speed per direction [m/s], in the order asked for.
    pub speeds: Vec<(Sense, SenseSpeeds)>,
}

impl SpeedTable {
    /// The speeds of one set, if it was computed.
    pub fn get(&self, sense: Sense, hypothesis: Hypothesis) -> Option<&[f64]> {
        self.speeds
            .iter()
            .find(|(s, _)| *s == sense)
            .and_then(|(_, sets)| sets.iter().find(|(h, _)| *h == hypothesis))
            .map(|(_, v)| v.as_slice())
    }
}

/// Builds each set once and evaluates its radial speed along every direction (normalized). Hypotheses
/// not defined in a sense (H2c-simple in the weak sense) are skipped.
pub fn max_speeds(
    analysis: &VelocityAnalysis,
    hypotheses: &[Hypothesis],
    senses: &[Sense],
    directions: &[Vec<f64>],
    method: Method,
) -> Result<SpeedTable> {
    let mut speeds = Vec::new();
    // Checked and normalized once, shared by every set.
    let mut unit: Option<Vec<Vec<f64>>> = None;
    for &sense in senses {
        let mut sets = Vec::new();
        for &hypothesis in hypotheses.iter().filter(|h| h.is_defined_in(sense)) {
            let set = analysis.velocity_set(hypothesis, sense)?;
            if unit.is_none() {
                unit = Some(directions.iter().map(|u| set.unit_direction(u)).collect::<Result<_>>()?);
            }
            let values = unit.iter().flatten().map(|u| set.radial_speed_unit(u, method)).collect::<Result<Vec<_>>>()?;
            sets.push((hypothesis, values));
        }
        speeds.push((sense, sets));
    }
    let directions = match unit {
        Some(unit) => unit,
        None => directions.to_vec(),
    };
    Ok(SpeedTable { directions, speeds })
}
