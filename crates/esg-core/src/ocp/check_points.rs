//! The interior check points of the deflection bound: at which of the integrator's sub-step
//! deflections a shooting NLP imposes |θᵢ − qᵢ| ≤ φmax,ᵢ between the nodes.
//!
//! With S RK4 sub-steps of length h per interval, the integrator reports 2S − 1 deflections per
//! joint inside each interval ([`crate::ocp::IntervalSensitivities`]): at the instants
//! (j + 1) h/2 after the node, j = 0 … 2S − 2 (the Hermite midpoints and the step ends; the
//! interval's end is the next node, always imposed). Row b = j n + i of an interval's deflections
//! is joint i at instant j. Imposing all of them adds (2S − 1) n dense rows per interval to every
//! QP — about 10 000 rows on the 7-DOF arm at S = 24, of which a few dozen are active.
//! [`CheckPoints::impose_violated`] is the exchange method of semi-infinite programming (Hettich &
//! Kortanek, *Semi-infinite programming*, SIAM Review 35, 1993, §7), at the grain of
//! [`CheckPointGeneration`]: a whole interval once a solve has violated the bound in it, or only the
//! violated points with those that came near the bound. Its drop step,
//! [`CheckPoints::release_clear_intervals`], is for warm starts: the intervals their solution kept
//! clear of the bound start without points.

use serde::{Deserialize, Serialize};

use crate::error::Result;

/// A check point counts as violated when |θᵢ − qᵢ| exceeds φmax,ᵢ by more than this fraction.
pub const CHECK_POINT_SLACK: f64 = 1e-4;

/// A margin for [`CheckPointGeneration::Points`]: with a violated point, every point whose
/// deflection is within 2 % of φmax,ᵢ is imposed too — the neighbours of a peak, which the next
/// solve would otherwise push over the bound one round later.
pub const NEAR_BOUND: f64 = 2e-2;

/// The margin of [`CheckPoints::release_clear_intervals`]: a warm start keeps the points it
/// inherits on the intervals where its solution came within 10 % of the bound.
pub const INHERIT_MARGIN: f64 = 0.1;

/// What [`CheckPoints::impose_violated`] imposes where a solve violated the deflection bound
/// between the nodes ([`crate::ocp::OcpSettingsBuilder::check_point_generation`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CheckPointGeneration {
    /// Every point, all joints and sub-step instants, of each interval with a violated point: few
    /// rounds, but (2S − 1) n dense rows per such interval in every QP. The default.
    Intervals,
    /// The violated points and every point within `margin` φmax of the bound (e.g.
    /// [`NEAR_BOUND`]; 1 or more: every point of every interval). Far fewer rows — the 7-DOF arm
    /// touches the bound at a few dozen of its 10 000 points at S = 24 —, but the iterates are freer
    /// between the points, and a solve can take more rounds and reach another local optimum
    /// (docs/verify-performance.md, "Check points").
    Points {
        /// The margin, a fraction of φmax (≥ 0).
        margin: f64,
    },
}

/// Per shooting interval, the interior check points an NLP imposes (see the
/// [module documentation](self)), each as its row b = j n + i of the interval's sub-step
/// deflections, sorted.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CheckPoints {
    substeps: usize,
    dof: usize,
    rows: Vec<Vec<usize>>,
}

impl CheckPointGeneration {
    /// Points with the margin [`NEAR_BOUND`] (what `"points".parse()` gives).
    pub const POINTS: Self = Self::Points { margin: NEAR_BOUND };

    /// `"intervals"` or `"points"` (whatever the margin), for reports.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Intervals => "intervals",
            Self::Points { .. } => "points",
        }
    }
}

impl std::str::FromStr for CheckPointGeneration {
    type Err = crate::Error;

    /// `"intervals"` or `"points"` ([`CheckPointGeneration::POINTS`]), any case.
    fn from_str(s: &str) -> Result<Self> {
        [Self::Intervals, Self::POINTS].into_iter().find(|g| g.name().eq_ignore_ascii_case(s.trim())).ok_or_else(|| {
            crate::Error::UnknownName { what: "check-point generation".into(), name: s.into(), expected: "intervals, points".into() }
        })
    }
}

impl CheckPoints {
    /// No interior check point on any of `intervals` intervals (S = `substeps`, n = `dof`).
    pub fn none(intervals: usize, substeps: usize, dof: usize) -> Self {
        Self { substeps, dof, rows: vec![Vec::new(); intervals] }
    }

    /// Every interior check point of every interval.
    pub fn all(intervals: usize, substeps: usize, dof: usize) -> Self {
        let per_interval = (2 * substeps).saturating_sub(1) * dof;
        Self { substeps, dof, rows: vec![(0..per_interval).collect(); intervals] }
    }

    /// [`CheckPoints::all`] if `on`, else [`CheckPoints::none`].
    pub fn uniform(intervals: usize, substeps: usize, dof: usize, on: bool) -> Self {
        if on {
            Self::all(intervals, substeps, dof)
        } else {
            Self::none(intervals, substeps, dof)
        }
    }

    /// The shooting intervals N.
    pub fn intervals(&self) -> usize {
        self.rows.len()
    }
    /// The RK4 sub-steps S per interval whose instants the rows name.
    pub fn substeps(&self) -> usize {
        self.substeps
    }
    /// The joints n.
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// The sub-step deflections of one interval, (2S − 1) n: the rows a point can have.
    pub fn per_interval(&self) -> usize {
        (2 * self.substeps).saturating_sub(1) * self.dof
    }
    /// The imposed rows of interval k, sorted (empty for k ≥ N).
    pub fn of(&self, k: usize) -> &[usize] {
        self.rows.get(k).map_or(&[], Vec::as_slice)
    }
    /// How many points are imposed on all intervals together.
    pub fn count(&self) -> usize {
        self.rows.iter().map(Vec::len).sum()
    }
    /// Whether row b of interval k is imposed.
    pub fn contains(&self, k: usize, b: usize) -> bool {
        self.of(k).binary_search(&b).is_ok()
    }

    /// Imposes row b of interval k; whether it was new. A row outside the interval's
    /// (2S − 1) n, or an interval k ≥ N, is not a point and is ignored (false).
    pub fn insert(&mut self, k: usize, b: usize) -> bool {
        let per_interval = self.per_interval();
        match self.rows.get_mut(k) {
            Some(rows) if b < per_interval => match rows.binary_search(&b) {
                Ok(_) => false,
                Err(at) => {
                    rows.insert(at, b);
                    true
                }
            },
            _ => false,
        }
    }

    /// The same points with `substeps` sub-steps per interval: each at the instant of the new grid
    /// nearest to its own — the same instant when `substeps` is a multiple of S (the refinement of
    /// [`crate::ocp::solve`] doubles it), row j n + i → ((j + 1) m − 1) n + i with m = S′/S. An
    /// interval with every point imposed keeps every point.
    pub fn at_substeps(&self, substeps: usize) -> Self {
        let mut out = Self::none(self.intervals(), substeps, self.dof);
        let full = out.per_interval();
        for (k, rows) in self.rows.iter().enumerate() {
            if !rows.is_empty() && rows.len() == self.per_interval() {
                out.rows[k] = (0..full).collect();
                continue;
            }
            for &b in rows {
                if let Some(to) = nearest_instant(b / self.dof, self.substeps, substeps) {
                    out.insert(k, to * self.dof + b % self.dof);
                }
            }
        }
        out
    }

    /// Where interval k's point at the same instant as row `b` of a grid with `substeps` sub-steps
    /// sits among the interval's imposed rows ([`CheckPoints::of`]), if this grid imposes a point
    /// there: for carrying a multiplier over from one NLP to the next.
    pub fn same_instant(&self, k: usize, b: usize, substeps: usize) -> Option<usize> {
        let (j, i) = (b / self.dof, b % self.dof);
        // (j + 1) h′/2 = (j′ + 1) h/2 with h′/h = S/S′: j′ + 1 = (j + 1) S / S′.
        let scaled = (j + 1) * self.substeps;
        let row = (substeps > 0 && scaled.is_multiple_of(substeps)).then(|| (scaled / substeps - 1) * self.dof + i)?;
        self.of(k).binary_search(&row).ok()
    }

    /// The exchange step of the constraint generation. `ratios` holds, per interval, the
    /// deflection ratios |θᵢ − qᵢ| / φmax,ᵢ of a solve's re-simulated trajectory at all
    /// (2S − 1) n points (row b = j n + i, [`ratios_from_deflections`]). A point not yet imposed
    /// whose ratio exceeds 1 + [`CHECK_POINT_SLACK`] is violated. [`CheckPointGeneration::Intervals`]
    /// imposes every point of each interval with a violated point;
    /// [`CheckPointGeneration::Points`], if any point is violated, every point not yet imposed whose
    /// ratio is at least 1 − margin. Returns how many were imposed: 0 when the solve keeps the
    /// bound between the nodes.
    pub fn impose_violated(&mut self, ratios: &[Vec<f64>], generation: CheckPointGeneration) -> Result<usize> {
        crate::error::ensure_count("intervals of the deflection ratios", ratios.len(), self.intervals())?;
        for r in ratios {
            crate::error::ensure_count("deflection ratios of an interval", r.len(), self.per_interval())?;
        }
        let fresh = |cp: &Self, keep: &dyn Fn(f64) -> bool| -> Vec<(usize, usize)> {
            let points = ratios.iter().enumerate().flat_map(|(k, r)| r.iter().enumerate().map(move |(b, &v)| (k, b, v)));
            points.filter(|&(k, b, v)| keep(v) && !cp.contains(k, b)).map(|(k, b, _)| (k, b)).collect()
        };
        let violated = fresh(self, &|v| v > 1.0 + CHECK_POINT_SLACK);
        let margin = match generation {
            _ if violated.is_empty() => return Ok(0),
            CheckPointGeneration::Intervals => {
                let mut added = 0;
                for k in violated.iter().map(|&(k, _)| k) {
                    added += self.per_interval() - self.rows[k].len();
                    self.rows[k] = (0..self.per_interval()).collect();
                }
                return Ok(added);
            }
            CheckPointGeneration::Points { margin } => margin,
        };
        // ≥ so that a margin of 1 takes every point, deflection 0 included.
        let near = fresh(self, &|v| v >= 1.0 - margin);
        for &(k, b) in &near {
            self.insert(k, b);
        }
        Ok(near.len())
    }

    /// The drop step of the exchange method: releases the points of every interval whose
    /// `ratios` (per interval, |θᵢ − qᵢ| / φmax,ᵢ at all (2S′ − 1) n points of a trajectory on a grid
    /// of any S′, [`ratios_from_deflections`]) all stay below 1 − `margin`; returns how many.
    ///
    /// For a warm start, which inherits the points of a neighbouring direction's solution
    /// ([`CheckPoints::at_substeps`]): without the drop, the points accumulate along a chain of
    /// warm starts — on the paper's 3R at [70, 30, 30]°, 4089 of the 5640 rows at S = 24 by the
    /// eleventh direction of a chain. An interval released here and violated again is imposed again
    /// by [`CheckPoints::impose_violated`].
    pub fn release_clear_intervals(&mut self, ratios: &[Vec<f64>], margin: f64) -> Result<usize> {
        crate::error::ensure_count("intervals of the deflection ratios", ratios.len(), self.intervals())?;
        let mut released = 0;
        for (rows, r) in self.rows.iter_mut().zip(ratios) {
            if r.iter().all(|&v| v < 1.0 - margin) {
                released += rows.len();
                rows.clear();
            }
        }
        Ok(released)
    }
}

/// |s_b| / φmax,(b mod n) for the sub-step deflections `deflections` of one interval.
pub fn ratios_from_deflections(deflections: &[f64], max_deflection: &[f64]) -> Vec<f64> {
    let n = max_deflection.len();
    deflections.iter().enumerate().map(|(b, d)| d.abs() / max_deflection[b % n]).collect()
}

/// The instant of a grid with `to` sub-steps nearest to instant j of a grid with `from`: j′ with
/// (j′ + 1)/(2 `to`) nearest to (j + 1)/(2 `from`), within 0 … 2 `to` − 2 (None when `to` is 0).
fn nearest_instant(j: usize, from: usize, to: usize) -> Option<usize> {
    let last = (2 * to).checked_sub(2)?;
    // j′ + 1 = round((j + 1) to / from), in integers: ⌊(2 (j + 1) to + from) / (2 from)⌋.
    let rounded = (2 * (j + 1) * to + from) / (2 * from.max(1));
    Some(rounded.saturating_sub(1).min(last))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The instant of row b as a fraction of the interval: (j + 1) / (2S).
    fn instant(b: usize, substeps: usize, dof: usize) -> f64 {
        (b / dof + 1) as f64 / (2 * substeps) as f64
    }

    #[test]
    fn refined_points_sit_at_the_same_instants_and_coarsened_ones_at_the_nearest() {
        let mut cp = CheckPoints::none(3, 6, 7);
        for (k, b) in [(0, 0), (0, 76), (1, 36), (2, 20), (2, 21)] {
            assert!(cp.insert(k, b));
        }
        for (k, rows) in cp.at_substeps(24).rows.iter().enumerate() {
            let before: Vec<(f64, usize)> = cp.of(k).iter().map(|&b| (instant(b, 6, 7), b % 7)).collect();
            let after: Vec<(f64, usize)> = rows.iter().map(|&b| (instant(b, 24, 7), b % 7)).collect();
            assert_eq!(before, after, "interval {k}: the same instants and joints");
        }
        // Coarsening to S = 1 (one interior instant, the midpoint): every point lands there.
        let coarse = cp.at_substeps(1);
        assert_eq!(coarse.of(0), [0, 6]);
        assert_eq!(coarse.of(1), [1], "joint 1 of instant 5 (of 11)");
        assert_eq!(coarse.of(2), [0, 6]);
        // From S = 3 (instants 1/6 … 5/6) to S = 2 (1/4, 1/2, 3/4; no ties): the nearest of each.
        for j in 0..5 {
            let to = nearest_instant(j, 3, 2).unwrap();
            let best = (0..3).min_by(|&a, &b| {
                let d = |c: usize| ((c + 1) as f64 / 4.0 - (j + 1) as f64 / 6.0).abs();
                d(a).total_cmp(&d(b))
            });
            assert_eq!(Some(to), best, "instant {j}");
        }
    }

    #[test]
    fn a_multiplier_carries_over_only_to_a_point_at_the_same_instant() {
        let mut fine = CheckPoints::none(1, 12, 2);
        fine.insert(0, 2 * 5 + 1); // j = 5: instant 6/24 = 1/4
        fine.insert(0, 2 * 6 + 1); // j = 6: 7/24, no instant of S = 6
                                   // At S = 6, j = 2 is 3/12 = 1/4: it finds the fine point; j = 3 (1/3) has none imposed.
        let at = |cp: &CheckPoints, row: usize| cp.of(0).iter().position(|&r| r == row);
        assert_eq!(fine.same_instant(0, 2 * 2 + 1, 6), at(&fine, 2 * 5 + 1));
        assert!(at(&fine, 2 * 5 + 1).is_some());
        assert_eq!(fine.same_instant(0, 2 * 3 + 1, 6), None);
        assert_eq!(fine.same_instant(0, 2 * 2, 6), None, "another joint");
        let coarse = CheckPoints::all(1, 6, 2);
        assert_eq!(coarse.same_instant(0, 2 * 5 + 1, 12), at(&coarse, 2 * 2 + 1));
        assert!(at(&coarse, 2 * 2 + 1).is_some());
        assert_eq!(coarse.same_instant(0, 2 * 6 + 1, 12), None);
    }

    const POINTS: CheckPointGeneration = CheckPointGeneration::Points { margin: NEAR_BOUND };

    #[test]
    fn a_violation_imposes_it_with_the_points_near_the_bound_and_nothing_else() {
        let mut cp = CheckPoints::none(2, 1, 2);
        assert_eq!(cp.per_interval(), 2);
        // Within the slack and near the bound, but no violation: nothing is imposed.
        let quiet = vec![vec![1.0 + 0.5 * CHECK_POINT_SLACK, 0.99], vec![0.5, 1.0]];
        assert_eq!(cp.impose_violated(&quiet, POINTS).unwrap(), 0);
        assert_eq!(cp.count(), 0);
        let violated = vec![vec![1.0 + 2.0 * CHECK_POINT_SLACK, 0.5], vec![1.0 - 0.5 * NEAR_BOUND, 1.0 - 2.0 * NEAR_BOUND]];
        assert_eq!(cp.impose_violated(&violated, POINTS).unwrap(), 2);
        assert!(cp.contains(0, 0) && cp.contains(1, 0) && !cp.contains(0, 1) && !cp.contains(1, 1));
        // A violation at an imposed point is the NLP's tolerance, not a new point.
        assert_eq!(cp.impose_violated(&violated, POINTS).unwrap(), 0);
        assert!(cp.impose_violated(&violated[..1], POINTS).is_err());
        assert!(!cp.insert(0, 2) && !cp.insert(2, 0), "not points of this grid");
        // A margin of 1 imposes every point at the first violation, deflection 0 included.
        let mut every = CheckPoints::none(2, 1, 2);
        let one = vec![vec![0.0, 0.0], vec![0.0, 1.0 + 2.0 * CHECK_POINT_SLACK]];
        assert_eq!(every.impose_violated(&one, CheckPointGeneration::Points { margin: 1.0 }).unwrap(), 4);
        assert_eq!(every, CheckPoints::all(2, 1, 2));
        // By intervals: every point of the violated interval, none of the other.
        let mut intervals = CheckPoints::none(2, 2, 2);
        let ratios = vec![vec![0.0; 6], vec![0.0, 0.0, 0.0, 1.0 + 2.0 * CHECK_POINT_SLACK, 0.0, 0.0]];
        assert_eq!(intervals.impose_violated(&ratios, CheckPointGeneration::Intervals).unwrap(), 6);
        assert!(intervals.of(0).is_empty() && intervals.of(1) == [0, 1, 2, 3, 4, 5]);
        assert_eq!(intervals.at_substeps(4).of(1).len(), 7 * 2, "a full interval stays full when refined");
    }

    #[test]
    fn an_interval_is_released_only_when_all_its_points_stay_clear_of_the_bound() {
        let mut cp = CheckPoints::all(3, 2, 2);
        let below = 1.0 - INHERIT_MARGIN;
        // The ratios of another grid (S′ = 1: two per interval); interval 1 comes to the margin's
        // edge at one point, interval 2 violates the bound, interval 0 stays clear.
        let ratios = vec![vec![0.5 * below, 0.99 * below], vec![0.1, below], vec![1.2, 0.0]];
        assert_eq!(cp.release_clear_intervals(&ratios, INHERIT_MARGIN).unwrap(), cp.per_interval());
        assert!(cp.of(0).is_empty());
        assert_eq!(cp.of(1).len(), cp.per_interval());
        assert_eq!(cp.of(2).len(), cp.per_interval());
        assert!(cp.release_clear_intervals(&ratios[..2], INHERIT_MARGIN).is_err());
        // A margin of 0 keeps only what reaches the bound; nothing is left to release twice.
        assert_eq!(cp.release_clear_intervals(&ratios, 0.0).unwrap(), cp.per_interval());
        assert_eq!(cp.release_clear_intervals(&ratios, 0.0).unwrap(), 0);
        assert_eq!(cp.count(), cp.per_interval());
    }

    #[test]
    fn generations_parse_from_their_names() {
        for g in [CheckPointGeneration::Intervals, CheckPointGeneration::POINTS] {
            assert_eq!(g.name().parse::<CheckPointGeneration>().unwrap(), g);
        }
        assert_eq!(" Points ".parse::<CheckPointGeneration>().unwrap(), CheckPointGeneration::POINTS);
        assert!(matches!("point".parse::<CheckPointGeneration>(), Err(crate::Error::UnknownName { .. })));
    }
}
