//! Verifying the hypotheses over many directions (paper 000, Sec. IV, Fig. 5): the optimal-control
//! speed per direction and sense, the hypotheses' radial speeds at the same directions, and the
//! mean absolute percentage error (MAPE) of every hypothesis against the converged OC speeds.
//!
//! ```no_run
//! use esg_core::ocp::{verify_directions, OcpSettings};
//! use esg_core::{directions, AnalysisOptions, ChainOptions, ElasticJoints, Hypothesis, Robot, Sense, VelocityAnalysis};
//!
//! let robot = Robot::from_urdf_file("data/planar3r.urdf", &ChainOptions::default())?;
//! let q = [110f64.to_radians(), -70f64.to_radians(), -70f64.to_radians()];
//! let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()])?;
//! let options = AnalysisOptions::builder().springs(springs).axes("xy".parse()?).build();
//! let analysis = VelocityAnalysis::new(&robot, &q, &options)?;
//! let report = verify_directions(&analysis, &Sense::ALL, &directions(2, 8)?, &Hypothesis::ALL, &OcpSettings::default(), &|| {})?;
//! for (sense, errors) in report.mape() {
//!     println!("{sense:?}: {errors:?}");
//! }
//! # Ok::<(), esg_core::Error>(())
//! ```

use super::journal::{Pass, VerificationJournal};
use super::problem::OcpProblem;
use super::sense_relaxation::resolve_weak_from_strong;
use super::settings::OcpSettings;
use super::solution::OcpSolution;
use super::solve::solve;
use crate::error::{Error, Result};
use crate::parallel::try_map;
use crate::sets::{max_speeds, Hypothesis, Method, Sense, SpeedTable, VelocityAnalysis};

/// Rigid speeds below this fraction of the largest one of their sweep and sense are not compared
/// with ([`OcpSolution::rigid_speed`] is `None` there): they are zero up to rounding.
const RIGID_SPEED_FLOOR: f64 = 1e-9;

/// The mean absolute percentage error of one hypothesis against the optimal-control speeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mape {
    /// 100 / D · Σ_d |ρ_h(u_d) − v_OC(u_d)| / v_OC(u_d) over the D directions whose solve converged
    /// to a non-zero speed (percent); `None` when there are none.
    pub percent: Option<f64>,
    /// The number D of directions it averages over.
    pub directions: usize,
    /// Converged directions left out because their OC speed is zero (at most 10⁻⁹ of the largest
    /// OC speed of the sweep or of the problem's speed unit Σ_j |J_v e_j| θ̇max,j, whichever is
    /// larger — the unit for a sweep whose every speed is zero, e.g. a TCP that cannot move along
    /// any u in the strong sense, whose speeds are rounding of either sign): a percentage of zero
    /// is undefined.
    pub zero_speed: usize,
    /// How many of them the hypothesis overestimates (ρ_h > v_OC): a hypothesis is conservative
    /// for safety when it never underestimates (`overestimates == directions`).
    pub overestimates: usize,
}

/// The result of [`verify_directions`].
#[derive(Clone, Debug)]
pub struct Verification {
    /// The unit task directions, in the order asked for.
    pub directions: Vec<Vec<f64>>,
    /// Per sense, one solve per direction (in the order of `directions`): the better of the two
    /// warm-started sweeps of [`sweep_directions`].
    pub solves: Vec<(Sense, Vec<OcpSolution>)>,
    /// The hypotheses' radial speeds at the same directions ([`Method::Geometric`]).
    pub speeds: SpeedTable,
}

impl Verification {
    /// The solves of one sense, if it was asked for.
    pub fn solves(&self, sense: Sense) -> Option<&[OcpSolution]> {
        self.solves.iter().find(|(s, _)| *s == sense).map(|(_, v)| v.as_slice())
    }

    /// The MAPE of `hypothesis` in `sense` against the converged OC speeds (`None` if either was not
    /// computed).
    pub fn mape_of(&self, sense: Sense, hypothesis: Hypothesis) -> Option<Mape> {
        let solves = self.solves(sense)?;
        let speeds = self.speeds.get(sense, hypothesis)?;
        Some(mean_absolute_percentage_error(solves, speeds))
    }

    /// Per sense, per hypothesis (in the order of [`Verification::speeds`]), its [`Mape`].
    pub fn mape(&self) -> Vec<(Sense, Vec<(Hypothesis, Mape)>)> {
        self.speeds
            .speeds
            .iter()
            .filter_map(|(sense, sets)| {
                let solves = self.solves(*sense)?;
                Some((*sense, sets.iter().map(|(h, v)| (*h, mean_absolute_percentage_error(solves, v))).collect()))
            })
            .collect()
    }
}

/// The [`Mape`] of the estimates `speeds` (one per solve) against the solves that converged.
pub fn mean_absolute_percentage_error(solves: &[OcpSolution], speeds: &[f64]) -> Mape {
    let converged: Vec<(f64, f64, f64)> =
        solves.iter().zip(speeds).filter_map(|(s, &h)| s.speed().ok().map(|oc| (h, oc, s.speed_unit))).collect();
    // The largest OC speed or speed unit of the sweep: speeds at most 10⁻⁹ of it are zero.
    let scale = converged.iter().fold(0.0f64, |a, &(_, oc, unit)| a.max(oc.abs()).max(unit));
    let pairs: Vec<(f64, f64)> = converged.iter().filter(|&&(_, oc, _)| oc > 1e-9 * scale && oc > 0.0).map(|&(h, oc, _)| (h, oc)).collect();
    let percent = (!pairs.is_empty()).then(|| 100.0 * pairs.iter().map(|(h, oc)| (h - oc).abs() / oc).sum::<f64>() / pairs.len() as f64);
    Mape {
        percent,
        directions: pairs.len(),
        zero_speed: converged.len() - pairs.len(),
        overestimates: pairs.iter().filter(|(h, oc)| h > oc).count(),
    }
}

/// The optimal-control speed along every direction of `directions`, in every sense of `senses`,
/// for the robot, configuration, springs, motor limits and task axes of `analysis`, beside the
/// radial speeds of `hypotheses` (those defined in a sense) at the same directions.
///
/// Per sense, [`sweep_directions`]: two chains of warm starts, one in the given order and one in
/// the reverse order (and the cold pass of [`OcpSettings::cold_starts`]); the passes of all senses
/// run in parallel (rayon, `parallel` feature).
/// With both senses, a weak solve whose objective is above the strong one's in the same direction
/// (a worse local optimum: the weak problem relaxes the strong one) is solved again from the strong
/// solution ([`crate::ocp::sense_relaxation`]), the better kept.
/// Every solve carries the rigid TMP speed of its direction ([`OcpSolution::rigid_speed`]); one that
/// converged below it is withheld ([`OcpSolution::speed`] is an error, the MAPE leaves it out).
/// `progress` is called once after every solve ([`solves_per_direction`] × |senses| × |directions|
/// calls). The springs of `analysis` must be linear (stiffness and maximum deflection).
pub fn verify_directions(
    analysis: &VelocityAnalysis,
    senses: &[Sense],
    directions: &[Vec<f64>],
    hypotheses: &[Hypothesis],
    settings: &OcpSettings,
    progress: &(dyn Fn() + Sync),
) -> Result<Verification> {
    verify(analysis, senses, directions, hypotheses, settings, None, progress)
}

/// [`verify_directions`] with a journal: the solves `journal` already holds are not solved again
/// (each chain of warm starts continues from its last journaled solve), and every new solve of the
/// chains is appended to it as it finishes — a sweep stopped part-way resumes where it stopped, with
/// the same result as one that was not stopped (but for the solves' `seconds`; see
/// [`crate::ocp::journal`]). `progress` is called for the restored solves too.
///
/// # Errors
/// Those of [`verify_directions`]; [`Error::TableRow`] (line 1) if `journal` was opened for another
/// verification (other arguments); [`Error::FileWrite`] if a record cannot be written.
pub fn verify_directions_with_journal(
    analysis: &VelocityAnalysis,
    senses: &[Sense],
    directions: &[Vec<f64>],
    hypotheses: &[Hypothesis],
    settings: &OcpSettings,
    journal: &VerificationJournal,
    progress: &(dyn Fn() + Sync),
) -> Result<Verification> {
    journal.ensure_for(analysis, senses, directions, settings)?;
    verify(analysis, senses, directions, hypotheses, settings, Some(journal), progress)
}

fn verify(
    analysis: &VelocityAnalysis,
    senses: &[Sense],
    directions: &[Vec<f64>],
    hypotheses: &[Hypothesis],
    settings: &OcpSettings,
    journal: Option<&VerificationJournal>,
    progress: &(dyn Fn() + Sync),
) -> Result<Verification> {
    let springs = analysis.elastic().ok_or_else(|| Error::OutOfRange {
        what: "springs of the optimal-control problem".into(),
        requirement: "given (stiffness and maximum deflection)".into(),
        value: f64::NAN,
    })?;
    let Some(first) = directions.first() else {
        return Err(Error::OutOfRange { what: "number of directions to verify".into(), requirement: "at least one".into(), value: 0.0 });
    };
    let template = |sense: Sense| {
        OcpProblem::with_shared_robot(
            analysis.shared_robot().clone(),
            analysis.q(),
            springs,
            analysis.motor_limits(),
            analysis.axes(),
            first,
            sense,
        )
    };
    let templates = senses.iter().map(|&s| template(s)).collect::<Result<Vec<_>>>()?;
    let problems: Vec<Vec<OcpProblem>> =
        templates.iter().map(|t| directions.iter().map(|u| t.with_direction(u)).collect::<Result<Vec<_>>>()).collect::<Result<_>>()?;
    let unit: Vec<Vec<f64>> = problems[0].iter().map(|p| p.direction().to_vec()).collect();
    let sense_passes = passes(directions.len(), settings);
    let jobs: Vec<(usize, Pass)> = (0..senses.len()).flat_map(|s| sense_passes.iter().map(move |&p| (s, p))).collect();
    let chains = try_map(&jobs, |&(s, pass)| sweep_pass(&problems[s], pass, settings, journal.map(|j| (j, senses[s])), progress))?;
    let mut solves = Vec::with_capacity(senses.len());
    for (s, &sense) in senses.iter().enumerate() {
        let mine = jobs.iter().zip(&chains).filter(|((js, _), _)| *js == s).flat_map(|(_, c)| c.iter().cloned());
        solves.push((sense, keep_best(directions.len(), mine)));
    }
    let index = |sense: Sense| senses.iter().position(|&s| s == sense);
    if let (Some(w), Some(st)) = (index(Sense::Weak), index(Sense::Strong)) {
        let strong = solves[st].1.clone();
        resolve_weak_from_strong(&problems[w], &mut solves[w].1, &strong, settings)?;
    }
    let speeds = max_speeds(analysis, hypotheses, senses, &unit, Method::Geometric)?;
    // The rigid speeds: those of the table when TMP is among the hypotheses. Rigid speeds at the
    // rounding level of the sweep's largest (a TCP that cannot move along u) compare with nothing:
    // an OC speed of −1e-13 there is zero too.
    let rigid_only;
    let rigid = if hypotheses.contains(&Hypothesis::Tmp) {
        &speeds
    } else {
        rigid_only = max_speeds(analysis, &[Hypothesis::Tmp], senses, &unit, Method::Geometric)?;
        &rigid_only
    };
    for (sense, sense_solves) in &mut solves {
        if let Some(tmp) = rigid.get(*sense, Hypothesis::Tmp) {
            let largest = tmp.iter().fold(0.0f64, |a, v| a.max(*v));
            for (solution, &v) in sense_solves.iter_mut().zip(tmp) {
                solution.rigid_speed = (v > RIGID_SPEED_FLOOR * largest).then_some(v);
            }
        }
    }
    Ok(Verification { directions: unit, solves, speeds })
}

/// Solves every direction of `directions` (unit or not; in the order given, e.g. evenly around
/// the circle) with warm starts from the neighbour, in both orders, and keeps per direction the
/// better converged solve (lower objective). The problem is non-convex (the motor can pump once
/// or several times, DESIGN.md §3), so one pass can stay on a worse branch; the reverse pass
/// reaches each direction from its other neighbour. On the Fibonacci sphere of [`crate::directions`]
/// consecutive directions are far apart (137.5° in azimuth), and this order is kept on purpose: on
/// the 7-DOF arm its far warm starts found better optima than a nearest-neighbour tour (README,
/// "The order of the warm starts on the sphere"). The first direction of each pass starts from
/// the pumping guess, and a direction whose warm start does not converge is retried cold. With
/// [`OcpSettings::cold_starts`] a third pass solves every direction from the pumping guess alone, for
/// sparse directions whose neighbours are too far to be good starts. The passes run in parallel
/// (rayon, `parallel` feature).
///
/// `template` gives the robot, configuration, springs, limits and sense; its own direction is
/// ignored. Costs about [`solves_per_direction`] solves per direction (warm solves are the cheaper
/// ones).
pub fn sweep_directions(template: &OcpProblem, directions: &[Vec<f64>], settings: &OcpSettings) -> Result<Vec<OcpSolution>> {
    let problems = directions.iter().map(|u| template.with_direction(u)).collect::<Result<Vec<_>>>()?;
    let chains = try_map(passes(problems.len(), settings), |&pass| sweep_pass(&problems, pass, settings, None, &|| {}))?;
    Ok(keep_best(problems.len(), chains.into_iter().flatten()))
}

/// The passes of a sweep over `count` directions: one chain for a single direction, both orders
/// otherwise, and the cold pass where the settings ask for it and it solves something new (with
/// two directions each chain already starts one of them cold).
fn passes(count: usize, settings: &OcpSettings) -> &'static [Pass] {
    match count {
        0 | 1 => &[Pass::Forward],
        2 => &[Pass::Forward, Pass::Reverse],
        _ if settings.cold_starts() => &[Pass::Forward, Pass::Reverse, Pass::Cold],
        _ => &[Pass::Forward, Pass::Reverse],
    }
}

/// The solves [`verify_directions`] and [`sweep_directions`] run per direction and sense (not
/// counting retries): 1 for a single direction, else 2, or 3 with [`OcpSettings::cold_starts`] and
/// more than two directions — the length of a progress bar.
pub fn solves_per_direction(direction_count: usize, settings: &OcpSettings) -> usize {
    passes(direction_count, settings).len()
}

/// One pass over `problems`: a chain of warm starts forwards or in reverse, or every direction
/// cold; (index, solution) pairs in the order solved. With a journal (and the sense of `problems`),
/// the pass begins with the solves it holds for this pass and records each new one.
fn sweep_pass(
    problems: &[OcpProblem],
    pass: Pass,
    settings: &OcpSettings,
    journal: Option<(&VerificationJournal, Sense)>,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<(usize, OcpSolution)>> {
    let count = problems.len();
    let order = |k: usize| if pass == Pass::Reverse { count - 1 - k } else { k };
    let mut out: Vec<(usize, OcpSolution)> = Vec::with_capacity(count);
    if let Some((journal, sense)) = journal {
        for (k, (i, solution)) in journal.restored(sense, pass).into_iter().enumerate() {
            if k >= count || i != order(k) {
                return Err(Error::OutOfRange {
                    what: format!("journaled solve {} of the {pass:?} pass, {sense:?} sense, in '{}'", k + 1, journal.path().display()),
                    requirement: format!("of direction {} (the pass's order)", if k < count { order(k) } else { count }),
                    value: i as f64,
                });
            }
            out.push((i, solution));
            progress();
        }
    }
    for k in out.len()..count {
        let i = order(k);
        let previous = out.last().map(|(_, s)| s).filter(|s| pass != Pass::Cold && s.is_converged());
        let mut solution = solve(problems[i].clone(), settings, previous)?;
        if !solution.is_converged() && previous.is_some() {
            solution = solve(problems[i].clone(), settings, None)?;
        }
        if let Some((journal, sense)) = journal {
            journal.record(sense, pass, i, &solution)?;
        }
        out.push((i, solution));
        progress();
    }
    Ok(out)
}

/// Per index in 0..count, the best of the candidate solves: converged before not converged, then
/// the lower objective.
fn keep_best(count: usize, candidates: impl Iterator<Item = (usize, OcpSolution)>) -> Vec<OcpSolution> {
    let mut best: Vec<Option<OcpSolution>> = vec![None; count];
    for (i, solution) in candidates {
        let better = match &best[i] {
            None => true,
            Some(b) => {
                (solution.is_converged() && !b.is_converged())
                    || (solution.is_converged() == b.is_converged() && solution.objective < b.objective)
            }
        };
        if better {
            best[i] = Some(solution);
        }
    }
    best.into_iter().flatten().collect()
}
