//! Speed limits along a joint-space path: how fast may the TCP move along the path at each waypoint?

use std::fmt;
use std::sync::Arc;

use nalgebra::Vector3;

use super::{AnalysisOptions, Hypothesis, Method, Sense, VelocityAnalysis};
use crate::error::{Error, Result};
use crate::kinematics::forward::joint_frames_into;
use crate::parallel::try_map_init;
use crate::robot::{Pose, Robot};

/// A TCP displacement between the neighbouring waypoints shorter than this fraction of the robot's
/// reach (the sum of its joint offsets, at least 1 mm) is no motion: the tangent is undefined there.
pub const STATIONARY_TOLERANCE: f64 = 1e-12;

/// What became of one waypoint.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum WaypointStatus {
    /// Tangent and speeds computed.
    Ok,
    /// The TCP does not move (in the task axes) between the neighbouring waypoints: no tangent, no
    /// speed.
    Stationary,
    /// The analysis failed at this configuration (e.g. [`Error::SingularMassMatrix`]): the error, to
    /// match on (shared, so that the waypoint stays `Clone`).
    Failed(Arc<Error>),
}

impl PartialEq for WaypointStatus {
    /// Failures are equal when their errors print the same (`Error` has no `PartialEq`: it carries
    /// I/O causes).
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Self::Ok, Self::Ok) | (Self::Stationary, Self::Stationary) => true,
            (Self::Failed(a), Self::Failed(b)) => a.to_string() == b.to_string(),
            _ => false,
        }
    }
}

impl fmt::Display for WaypointStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WaypointStatus::Ok => f.write_str("ok"),
            WaypointStatus::Stationary => f.write_str("stationary: the TCP does not move here"),
            WaypointStatus::Failed(error) => write!(f, "failed: {}", crate::error::report(error.as_ref())),
        }
    }
}

/// One waypoint of a path: its configuration, the unit TCP tangent in task coordinates, and the
/// maximum speed along the tangent of every requested set.
#[derive(Clone, Debug, PartialEq)]
pub struct Waypoint {
    /// Row index in the path (0-based).
    pub index: usize,
    /// Joint positions [rad, m].
    pub q: Vec<f64>,
    /// Unit tangent of the TCP path in the task axes; `None` where the status is not `Ok`.
    pub tangent: Option<Vec<f64>>,
    /// What became of the waypoint.
    pub status: WaypointStatus,
    /// Per sense, per hypothesis, the radial speed ρ(tangent) [m/s] (empty unless the status is `Ok`).
    pub speeds: Vec<(Sense, Vec<(Hypothesis, f64)>)>,
}

impl Waypoint {
    /// The speed of one set, if computed.
    pub fn speed(&self, sense: Sense, hypothesis: Hypothesis) -> Option<f64> {
        self.speeds.iter().find(|(s, _)| *s == sense)?.1.iter().find(|(h, _)| *h == hypothesis).map(|(_, v)| *v)
    }
}

/// The maximum TCP speed along the path at every waypoint: for each configuration `path[k]`, the unit
/// tangent t_k of the TCP path (central difference p_{k+1} − p_{k−1} of the TCP positions, one-sided
/// at the ends, projected on the task axes) and ρ(t_k) of every requested hypothesis and sense.
///
/// One analysis per work split of the chunks of waypoints is built and moved along them
/// ([`VelocityAnalysis::update`]); the
/// joint frames of each row are computed once, for its TCP position and its analysis. A row with the wrong number of values or a non-finite value is an error
/// naming the row; a waypoint where the TCP does not move, or where the analysis fails, gets its
/// [`WaypointStatus`] and no speeds.
pub fn path_speed_limits(
    robot: &Robot,
    path: &[Vec<f64>],
    options: &AnalysisOptions,
    hypotheses: &[Hypothesis],
    senses: &[Sense],
) -> Result<Vec<Waypoint>> {
    for (k, q) in path.iter().enumerate() {
        robot.check_configuration(q).map_err(|e| with_row(e, k))?;
    }
    if path.is_empty() {
        return Ok(Vec::new());
    }
    let reach = robot.joints().iter().map(|j| j.origin.translation.norm()).sum::<f64>().max(1e-3);
    let rows = options.axes().rows();
    // One copy of the model, shared by the analyses of every chunk.
    let shared = Arc::new(robot.clone());
    // Contiguous chunks of waypoints, in parallel with the `parallel` feature; an updated analysis
    // equals a fresh one bit for bit, so neither the chunking nor the splits change a number.
    let chunk = path.len().div_ceil(CHUNKS).max(1);
    let starts: Vec<usize> = (0..path.len()).step_by(chunk).collect();
    // The analysis is moved along each chunk, and on to the next chunk of the same work split.
    let chunks = try_map_init(
        &starts,
        || None::<VelocityAnalysis>,
        |analysis, &start| {
            // The joint frames at k (for the analysis) and at k + 1 (for the TCP position ahead): each
            // computed once, the TCP positions read off them.
            let dof = robot.dof();
            let mut frames_here = vec![Pose::identity(); dof];
            let mut frames_ahead = vec![Pose::identity(); dof];
            joint_frames_into(robot, &path[start], &mut frames_here);
            let mut here = tcp_position(robot, &frames_here);
            let mut before = if start > 0 { robot.forward_kinematics(&path[start - 1])?.translation } else { here };
            let mut waypoints = Vec::with_capacity(chunk);
            for k in start..(start + chunk).min(path.len()) {
                let after = match path.get(k + 1) {
                    Some(q) => {
                        joint_frames_into(robot, q, &mut frames_ahead);
                        tcp_position(robot, &frames_ahead)
                    }
                    None => here,
                };
                let tangent = unit_tangent(&(after - before), rows, reach);
                waypoints.push(waypoint(&shared, k, &path[k], &frames_here, tangent, options, hypotheses, senses, analysis)?);
                (before, here) = (here, after);
                std::mem::swap(&mut frames_here, &mut frames_ahead);
            }
            Ok(waypoints)
        },
    )?;
    Ok(chunks.into_iter().flatten().collect())
}

/// The unit tangent of the TCP displacement `delta` = p_{k+1} − p_{k−1} projected on the task
/// `rows`; `None` when its length is at most [`STATIONARY_TOLERANCE`] · `reach`.
fn unit_tangent(delta: &Vector3<f64>, rows: &[usize], reach: f64) -> Option<Vec<f64>> {
    let mut projected = [0.0; 3];
    for (p, &r) in projected.iter_mut().zip(rows) {
        *p = delta[r];
    }
    let projected = &projected[..rows.len()];
    let length = projected.iter().map(|x| x * x).sum::<f64>().sqrt();
    (length > STATIONARY_TOLERANCE * reach).then(|| projected.iter().map(|x| x / length).collect())
}

/// The TCP position from the joint frames ([`Robot::forward_kinematics`] from the same frames).
fn tcp_position(robot: &Robot, frames: &[Pose<f64>]) -> Vector3<f64> {
    robot.tcp_pose(frames.last().unwrap_or(&Pose::identity())).translation
}

/// Chunks of a path evaluated in parallel (enough for load balance on a few cores; an analysis is
/// built per work split, not per chunk).
const CHUNKS: usize = 64;

/// One waypoint: the speeds along `tangent` (`None`: stationary) with `analysis` moved to `q`, whose
/// joint frames are `frames`.
#[allow(clippy::too_many_arguments)]
fn waypoint(
    robot: &Arc<Robot>,
    k: usize,
    q: &[f64],
    frames: &[Pose<f64>],
    tangent: Option<Vec<f64>>,
    options: &AnalysisOptions,
    hypotheses: &[Hypothesis],
    senses: &[Sense],
    analysis: &mut Option<VelocityAnalysis>,
) -> Result<Waypoint> {
    let mut waypoint = Waypoint { index: k, q: q.to_vec(), tangent: None, status: WaypointStatus::Ok, speeds: Vec::new() };
    let Some(tangent) = tangent else {
        waypoint.status = WaypointStatus::Stationary;
        return Ok(waypoint);
    };
    let evaluated = match analysis.take() {
        Some(mut a) => a.update_with_frames(q, Some(frames)).map(|()| a),
        None => VelocityAnalysis::with_shared_robot(Arc::clone(robot), q, options),
    };
    let speeds = evaluated.and_then(|a| {
        let analysis = &*analysis.insert(a);
        senses
            .iter()
            .map(|&sense| {
                let per_set = hypotheses
                    .iter()
                    .filter(|h| h.is_defined_in(sense))
                    .map(|&h| Ok((h, analysis.velocity_set(h, sense)?.radial_speed(&tangent, Method::Geometric)?)))
                    .collect::<Result<Vec<_>>>()?;
                Ok((sense, per_set))
            })
            .collect::<Result<Vec<_>>>()
    });
    match speeds {
        Ok(speeds) => {
            waypoint.tangent = Some(tangent);
            waypoint.speeds = speeds;
        }
        // Errors of the user's request (a hypothesis without springs) concern every row.
        Err(e @ (Error::MissingElastic { .. } | Error::WrongLength { .. } | Error::UnsupportedMagnitude { .. })) => {
            return Err(with_row(e, k))
        }
        Err(e) => waypoint.status = WaypointStatus::Failed(Arc::new(e)),
    }
    Ok(waypoint)
}

/// `error` with "path row k" in front of what it names.
fn with_row(error: Error, row: usize) -> Error {
    Error::PathRow { row, source: Box::new(error) }
}
