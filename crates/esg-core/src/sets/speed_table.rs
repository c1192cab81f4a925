//! Maximum speeds of many sets over many directions.

use super::{Hypothesis, Method, Sense, VelocityAnalysis};
use crate::error::Result;
use crate::parallel::try_map;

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
/// not defined in a sense (H2c-simple in the weak sense) are skipped. With the `parallel` feature the
/// sets are built, and the (set, direction) pairs evaluated, on rayon's threads; the values are the
/// serial ones bit for bit.
pub fn max_speeds(
    analysis: &VelocityAnalysis,
    hypotheses: &[Hypothesis],
    senses: &[Sense],
    directions: &[Vec<f64>],
    method: Method,
) -> Result<SpeedTable> {
    let pairs: Vec<(Sense, Hypothesis)> =
        senses.iter().flat_map(|&s| hypotheses.iter().filter(move |h| h.is_defined_in(s)).map(move |&h| (s, h))).collect();
    let Some(&(first_sense, first_hypothesis)) = pairs.first() else {
        return Ok(SpeedTable { directions: directions.to_vec(), speeds: senses.iter().map(|&s| (s, Vec::new())).collect() });
    };
    // Checked and normalized once, shared by every set (all sets of an analysis share the task axes).
    let probe = analysis.velocity_set(first_hypothesis, first_sense)?;
    let unit: Vec<Vec<f64>> = directions.iter().map(|u| probe.unit_direction(u)).collect::<Result<_>>()?;
    let sets = try_map(&pairs, |&(s, h)| analysis.velocity_set(h, s))?;
    let jobs: Vec<(usize, usize)> = (0..sets.len()).flat_map(|i| (0..unit.len()).map(move |k| (i, k))).collect();
    let values = try_map(&jobs, |&(i, k)| sets[i].radial_speed_unit(&unit[k], method))?;
    // Job i·D + k is set i along direction k: set i's row is values[i·D .. (i+1)·D].
    let d = unit.len();
    let mut speeds: Vec<(Sense, SenseSpeeds)> = senses.iter().map(|&s| (s, Vec::new())).collect();
    for (i, &(sense, hypothesis)) in pairs.iter().enumerate() {
        let row = values[i * d..(i + 1) * d].to_vec();
        if let Some((_, per_sense)) = speeds.iter_mut().find(|(s, _)| *s == sense) {
            per_sense.push((hypothesis, row));
        }
    }
    Ok(SpeedTable { directions: unit, speeds })
}
