//! The one error type of esg-core, the typed outcomes of its numerical methods, and [`report`], the
//! one-line message of an error with its causes.

use std::fmt;
use std::path::PathBuf;

/// Everything that can go wrong in esg-core, with the facts needed to fix it.
///
/// Every variant prints as one self-contained line (no trailing period). Two variants keep their
/// cause as [`std::error::Error::source`] instead of copying its text: [`Error::UrdfRead`] (the
/// `std::io::Error`) and [`Error::UrdfParse`] (the URDF parser's error). [`report`] prints an error
/// with all its causes on one line, `error: cause: cause`, as the CLI and the Python bindings do.
///
/// Match on the variant to tell a caller's bad value (most variants) from a numerical method that did
/// not reach its tolerance ([`Error::NotConverged`], with a typed [`NumericalMethod`] and
/// [`SolverStatus`]) and from a defect of esg itself ([`Error::Internal`], [`Error::NonFiniteResult`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The URDF file could not be read. The operating system's error is the [`source`](std::error::Error::source).
    #[error("cannot read URDF file {path}")]
    UrdfRead {
        /// The file asked for.
        path: PathBuf,
        /// What the operating system said (e.g. [`std::io::ErrorKind::NotFound`]).
        #[source]
        source: std::io::Error,
    },
    /// The URDF text is not valid URDF (malformed XML, a missing required element or attribute, a value
    /// that is not a number). The parser's error is the [`source`](std::error::Error::source); its text
    /// may span several lines, which [`report`] folds into one.
    #[error("malformed URDF")]
    UrdfParse {
        /// What the parser said: a `urdf_rs::UrdfError` (boxed, so that esg's API does not depend on
        /// the parser's version; `downcast_ref` recovers it).
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// The URDF describes no tree (cycles, several roots, a joint naming a missing link, ...).
    #[error("invalid URDF tree: {reason}")]
    UrdfTree {
        /// What is wrong with the tree.
        reason: String,
    },
    /// A link named on the command line or in the API does not exist.
    #[error("unknown link '{}' (links: {available})", .name.escape_debug())]
    UnknownLink {
        /// The name asked for.
        name: String,
        /// The links the robot has, comma separated.
        available: String,
    },
    /// The TCP link is not below the base link.
    #[error("link '{}' is not a descendant of base link '{}'", .tcp.escape_debug(), .base.escape_debug())]
    NotADescendant {
        /// The base link.
        base: String,
        /// The TCP link.
        tcp: String,
    },
    /// Several leaf links could be the TCP and none was chosen.
    #[error("the robot has several leaf links ({leaves}); choose the TCP link")]
    AmbiguousTcp {
        /// The candidate leaves, comma separated.
        leaves: String,
    },
    /// There is no movable joint between base and TCP.
    #[error("no movable joint (revolute, continuous, prismatic) between '{base}' and '{tcp}'")]
    NoMovableJoints {
        /// The base link.
        base: String,
        /// The TCP link.
        tcp: String,
    },
    /// A joint type esg cannot model on the chain.
    #[error("joint '{joint}' has type {kind}, which esg does not support on the base-TCP chain")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A joint axis of zero length or with non-finite entries.
    #[error("joint '{joint}' has an invalid axis {axis:?}")]
    InvalidAxis {
        /// The joint.
        joint: String,
        /// The axis as written.
        axis: [f64; 3],
    },
    /// A link inertial that no physical body has.
    #[error("link '{link}' has an invalid inertial: {reason}")]
    InvalidInertial {
        /// The link.
        link: String,
        /// What is wrong (negative mass, inertia not positive semidefinite, non-finite value).
        reason: String,
    },
    /// A joint on the chain has no motor velocity limit and none was given.
    #[error("joint '{joint}' has no velocity limit in the URDF (<limit velocity=...>); give the motor velocity limits explicitly")]
    MissingVelocityLimit {
        /// The joint.
        joint: String,
    },
    /// A vector has the wrong number of entries.
    #[error("{what}: expected {expected} values, got {got}")]
    WrongLength {
        /// What the vector is (e.g. "joint positions q").
        what: String,
        /// How many entries were expected.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// A value that must be finite is NaN or infinite.
    #[error("{what} must be finite, got {value}")]
    NotFinite {
        /// What the value is.
        what: String,
        /// The value.
        value: f64,
    },
    /// A value outside the range it must lie in.
    #[error("{what} must be {requirement}, got {}", Readable(*.value))]
    OutOfRange {
        /// What the value is.
        what: String,
        /// The requirement, e.g. "positive" or "non-negative".
        requirement: String,
        /// The value.
        value: f64,
    },
    /// A finite value outside the magnitudes esg computes with (see [`crate::supported_range`]).
    #[error("{what} = {value:e} {unit} is outside the range esg supports ({range})")]
    UnsupportedMagnitude {
        /// What the value is.
        what: String,
        /// The value.
        value: f64,
        /// Its unit.
        unit: String,
        /// The supported range, e.g. "1e-6 to 1e6 rad/s".
        range: String,
    },
    /// A computed quantity came out NaN or infinite although every input was in range: a defect of
    /// esg, reported instead of printing the number (see also [`Error::Internal`]).
    #[error("internal numerical failure: {what} is {value} (please report this with the command line)")]
    NonFiniteResult {
        /// The quantity.
        what: String,
        /// The value (NaN or ±inf).
        value: f64,
    },
    /// A row of a joint-space path that is not a configuration of the robot.
    #[error("path row {row}: {source}")]
    PathRow {
        /// The row (0-based, header rows not counted).
        row: usize,
        /// What is wrong with it.
        #[source]
        source: Box<Error>,
    },
    /// A direction of zero length.
    #[error("direction {direction:?} has zero length")]
    ZeroDirection {
        /// The direction given.
        direction: Vec<f64>,
    },
    /// A task-axes string other than xyz, xy, xz, yz, x, y, z.
    #[error("invalid task axes '{axes}' (expected one of xyz, xy, xz, yz, x, y, z)")]
    InvalidAxes {
        /// The string given.
        axes: String,
    },
    /// An unknown hypothesis name.
    #[error("unknown hypothesis '{name}' (expected one of tmp, h1a, h1b, h2a, h2b, h2c, h2c-simple)")]
    UnknownHypothesis {
        /// The name given.
        name: String,
    },
    /// A sense or method name that esg does not know.
    #[error("unknown {what} '{name}' (expected one of {expected})")]
    UnknownName {
        /// What was named ("sense", "method").
        what: String,
        /// The name given.
        name: String,
        /// The accepted names, comma separated.
        expected: String,
    },
    /// A hypothesis that is not defined in the requested sense.
    #[error("hypothesis {hypothesis} is defined in the strong sense only")]
    StrongOnly {
        /// The hypothesis.
        hypothesis: String,
    },
    /// An elastic hypothesis was asked for without spring data.
    #[error("hypothesis {hypothesis} needs the spring energies (energy U, or stiffness K with maximum deflection phi_max)")]
    MissingElastic {
        /// The hypothesis.
        hypothesis: String,
    },
    /// The mass matrix is not positive definite at this configuration (a joint moves no mass).
    #[error("the mass matrix is not positive definite at this configuration (joint '{joint}' moves no inertia about its axis)")]
    SingularMassMatrix {
        /// The first joint whose pivot failed in the Cholesky factorization.
        joint: String,
    },
    /// A numerical method did not reach its tolerance on this input: its iteration cap, or a solver
    /// status other than solved. The computed value is withheld.
    #[error("{method} did not converge: {status}")]
    NotConverged {
        /// The method.
        method: NumericalMethod,
        /// How it stopped.
        status: SolverStatus,
    },
    /// The simulation of an optimal-control guess diverged: the springs' fastest vibration mode is
    /// too fast for the transcription's RK4 steps (RK4 is stable for ω h ≤ 2.8).
    #[error(
        "the springs' fastest vibration at this configuration (period {period:.3e} s) is too fast for the \
         optimal-control transcription's RK4 steps of {step:.3e} s: the initial guess diverged in \
         simulation (more intervals or RK4 sub-steps, or softer springs)"
    )]
    UnresolvedVibration {
        /// Period 2π/ω_max of the fastest mode at q_d (s).
        period: f64,
        /// The RK4 step t_f / (N S) of the guess (s).
        step: f64,
    },
    /// A converged optimal-control speed below the rigid robot's TMP speed along the same direction
    /// ([`crate::ocp::OcpSolution::rigid_speed`]): withheld.
    #[error(
        "the optimal-control speed {speed:e} m/s is below the rigid robot's TMP speed {rigid:e} m/s, which the \
         elastic robot can reach too: the weights (time weight, regularization; SI units, as paper 000 \
         poses them) outweigh this robot's speeds, so the weighted optimum moves slower than the rigid \
         robot, or the maximum time is short against its slowest vibration (withheld; scale the weights \
         with the robot's speeds or raise the maximum time)"
    )]
    BelowRigidSpeed {
        /// The OC speed (m/s).
        speed: f64,
        /// The rigid TMP speed (m/s).
        rigid: f64,
    },
    /// A computation whose size grows combinatorially was asked for a too large problem.
    #[error("{what} is too large: {detail}")]
    TooLarge {
        /// What was asked for.
        what: String,
        /// Why it is too large.
        detail: String,
    },
    /// An SRDF file (MoveIt's semantic robot description, read for its `<disable_collisions>` pairs)
    /// could not be read or is not well-formed XML.
    #[error("cannot use SRDF file {path}: {reason}")]
    InvalidSrdf {
        /// The file asked for.
        path: PathBuf,
        /// What went wrong (the operating system's or the XML parser's message).
        reason: String,
    },
    /// Collision geometry that the self-collision checker cannot use, when it was asked to require
    /// every link to be checked ([`crate::safety::self_collision::SelfCollisionBuilder::require_all_checked`]).
    #[error("collision geometry of link '{}': {reason}", .link.escape_debug())]
    CollisionGeometry {
        /// The link.
        link: String,
        /// Why its geometry cannot be checked.
        reason: String,
    },
    /// The URDF given to the self-collision checker does not describe the robot it was given with
    /// (another file, or other chain options).
    #[error("the URDF does not match the robot: {reason}")]
    RobotMismatch {
        /// What differs.
        reason: String,
    },
    /// A data file of an injury limit (a chest-model TOML file, a threshold-table CSV file) could not be
    /// read. The operating system's error is the [`source`](std::error::Error::source).
    #[error("cannot read {what} file {}", .path.display())]
    DataFileRead {
        /// What the file holds, e.g. "chest model".
        what: String,
        /// The file asked for.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// A file that esg writes as it goes (the journal of a verification sweep) could not be written.
    /// The operating system's error is the [`source`](std::error::Error::source).
    #[error("cannot write {what} file {}", .path.display())]
    FileWrite {
        /// What the file holds, e.g. "verification journal".
        what: String,
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// The text of an injury-limit data file is not what its format requires (TOML syntax, a missing or
    /// unknown key, a value of the wrong type, a CSV without rows).
    #[error("malformed {what}: {reason}")]
    MalformedData {
        /// What was read, e.g. "chest model TOML".
        what: String,
        /// What is wrong, naming the key or the line.
        reason: String,
    },
    /// A row of a user-supplied threshold table (CSV) that is not valid.
    #[error("{what}, line {line}: {reason}")]
    TableRow {
        /// The table, e.g. "threshold table 'chest.csv'".
        what: String,
        /// The line of the file (1-based, the header is line 1).
        line: u64,
        /// What is wrong with the row.
        reason: String,
    },
    /// A simulation of an injury model that did not reach its end criterion within its step budget; the
    /// result is withheld.
    #[error("{what} did not finish: {detail}")]
    SimulationUnfinished {
        /// The simulation.
        what: String,
        /// Why it stopped.
        detail: String,
    },
    /// An invariant of esg's own code does not hold (a defect of esg, never a consequence of the values
    /// given), or a low-level function of [`crate::geometry`] was called against its documented
    /// precondition.
    #[error("internal error: {what} (please report this as a bug of esg, with the input that caused it)")]
    Internal {
        /// What went wrong, e.g. "the cone program is malformed: A and b incompatible dimensions".
        what: String,
    },
}

/// A numerical method of esg-core that can stop without an answer ([`Error::NotConverged`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum NumericalMethod {
    /// The second-order cone program of the exact radial value, solved by Clarabel
    /// ([`crate::geometry::radial_socp`]).
    ConeProgram,
    /// The point–polytope distance by the Gilbert–Johnson–Keerthi algorithm.
    GjkDistance,
    /// Newton's iteration on the GJK distance for the radial value of a Minkowski sum
    /// ([`crate::geometry::MinkowskiSum::radial_by_distance`]).
    MinkowskiNewton,
    /// The singular value decomposition (implicit QR sweeps) of a range or null-space computation
    /// ([`crate::geometry::Subspace`]).
    SingularValueDecomposition,
    /// The vertex enumeration of a polytope given by halfspaces (the strong-sense slice of H2c-simple).
    VertexEnumeration,
    /// The sequential quadratic programming method for smooth nonlinear programs
    /// ([`crate::optim::SqpSolver`]).
    Sqp,
    /// A quadratic subproblem of the SQP method, solved by Clarabel ([`crate::optim::QpSubproblem`]).
    SqpSubproblem,
    /// The primal-dual interior-point method for smooth nonlinear programs
    /// ([`crate::optim::InteriorPointSolver`]).
    InteriorPoint,
    /// The RK4 integration with error control of a simulated robot ([`crate::control::simulate_braking`],
    /// [`crate::control::simulate_holding`]).
    Simulation,
}

impl fmt::Display for NumericalMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::ConeProgram => "the cone program (Clarabel)",
            Self::GjkDistance => "the GJK point-polytope distance",
            Self::MinkowskiNewton => "Newton's iteration for the Minkowski-sum radial value",
            Self::SingularValueDecomposition => "the singular value decomposition",
            Self::VertexEnumeration => "the vertex enumeration",
            Self::Sqp => "the SQP method",
            Self::SqpSubproblem => "the SQP method's QP subproblem (Clarabel)",
            Self::InteriorPoint => "the interior-point method",
            Self::Simulation => "the simulation of the robot (RK4 with error control)",
        })
    }
}

/// How a numerical method stopped without an answer ([`Error::NotConverged`]).
///
/// The Clarabel variants are the outcomes of `clarabel::solver::SolverStatus` other than `Solved`,
/// one to one; the others are esg's own iterations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SolverStatus {
    /// Clarabel: solved to reduced accuracy only (esg retries at Clarabel's default tolerances and then
    /// accepts nothing but `Solved`).
    AlmostSolved,
    /// Clarabel: the problem is primal infeasible.
    PrimalInfeasible,
    /// Clarabel: the problem is dual infeasible (unbounded).
    DualInfeasible,
    /// Clarabel: primal infeasible to reduced accuracy.
    AlmostPrimalInfeasible,
    /// Clarabel: dual infeasible to reduced accuracy.
    AlmostDualInfeasible,
    /// Clarabel: its iteration limit was reached.
    MaxIterations,
    /// Clarabel: its time limit was reached.
    MaxTime,
    /// Clarabel: a numerical error (e.g. in the KKT factorization).
    NumericalError,
    /// Clarabel: no sufficient progress between iterations.
    InsufficientProgress,
    /// Clarabel: stopped by a user callback.
    CallbackTerminated,
    /// Clarabel: the solver did not run.
    Unsolved,
    /// An iteration of esg (GJK, Newton, SVD sweeps) stopped at its cap.
    IterationLimit {
        /// The cap that was reached.
        iterations: usize,
    },
    /// The vertex enumeration of a polytope that contains the origin returned no vertex.
    NoVertex,
    /// The SQP method stopped at a point where no step reduces the constraint violation to first
    /// order although it is not zero: the nonlinear program is (locally) infeasible.
    LocallyInfeasible,
    /// The SQP line search found no step length with sufficient decrease of the merit function.
    LineSearchFailed,
    /// The SQP iterates or the function values at them became non-finite or unbounded.
    Diverged,
    /// An iteration of esg (the SQP method) reached the wall-clock limit of its settings.
    TimeLimit,
    /// A convex program reported as solved whose value is farther from esg's own weak-duality bound
    /// than its tolerances allow (the radial cone program, [`crate::geometry::radial_socp`]).
    UncertifiedGap,
    /// An integration with error control needed more steps per control period than its cap to meet
    /// its tolerance: the motion is faster than the period resolves.
    StepLimit {
        /// The cap on steps per control period.
        steps_per_period: usize,
    },
}

impl fmt::Display for SolverStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::AlmostSolved => f.write_str("solved to reduced accuracy only (AlmostSolved)"),
            Self::PrimalInfeasible => f.write_str("primal infeasible (PrimalInfeasible)"),
            Self::DualInfeasible => f.write_str("dual infeasible (DualInfeasible)"),
            Self::AlmostPrimalInfeasible => f.write_str("primal infeasible to reduced accuracy (AlmostPrimalInfeasible)"),
            Self::AlmostDualInfeasible => f.write_str("dual infeasible to reduced accuracy (AlmostDualInfeasible)"),
            Self::MaxIterations => f.write_str("iteration limit reached (MaxIterations)"),
            Self::MaxTime => f.write_str("time limit reached (MaxTime)"),
            Self::NumericalError => f.write_str("numerical error (NumericalError)"),
            Self::InsufficientProgress => f.write_str("insufficient progress (InsufficientProgress)"),
            Self::CallbackTerminated => f.write_str("stopped by a callback (CallbackTerminated)"),
            Self::Unsolved => f.write_str("the solver did not run (Unsolved)"),
            Self::IterationLimit { iterations } => write!(f, "stopped at its limit of {iterations} iterations"),
            Self::NoVertex => f.write_str("no vertex found"),
            Self::LocallyInfeasible => f.write_str("the constraints cannot be satisfied (locally infeasible)"),
            Self::LineSearchFailed => f.write_str("the line search found no acceptable step"),
            Self::Diverged => f.write_str("the iterates diverged"),
            Self::TimeLimit => f.write_str("time limit reached"),
            Self::UncertifiedGap => write!(
                f,
                "reported as solved, but its value and the weak-duality bound of its multipliers differ by more than {:e}: not certified",
                crate::geometry::CERTIFICATE_TOLERANCE
            ),
            Self::StepLimit { steps_per_period } => {
                write!(f, "its tolerance needs more than {steps_per_period} steps per control period (the motion is faster than the period resolves)")
            }
        }
    }
}

/// `error` and its chain of [`source`](std::error::Error::source)s on one line, joined by ": " —
/// the message the `esg` command line prints and `esg.EsgError` carries.
///
/// A message that spans several lines (some parsers' do) is folded into one, runs of whitespace
/// becoming one space; a cause whose text the message before it already ends with (a wrapper that
/// repeats its source) is not repeated.
pub fn report(error: &(dyn std::error::Error + 'static)) -> String {
    let mut line = String::new();
    let mut previous = String::new();
    let mut next = Some(error);
    while let Some(e) = next {
        let text = e.to_string();
        let text = if text.contains(['\n', '\r']) { text.split_whitespace().collect::<Vec<_>>().join(" ") } else { text };
        if !text.is_empty() && !previous.ends_with(&text) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&text);
        }
        previous = text;
        next = e.source();
    }
    line
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A number as a user reads it in a message: plain decimals from 1e-4 to 1e16 (`-1`, `0.25`,
/// `277`), scientific notation outside (`1.118e306`, not its 307 digits). Zero, NaN and ±inf as Rust
/// prints them.
struct Readable(f64);

impl fmt::Display for Readable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let magnitude = self.0.abs();
        if magnitude == 0.0 || !magnitude.is_finite() || (1e-4..1e16).contains(&magnitude) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// Checks that every entry of `values` is finite.
pub(crate) fn ensure_finite(what: &str, values: &[f64]) -> Result<()> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(Error::NotFinite { what: what.to_owned(), value }),
        None => Ok(()),
    }
}

/// Checks that a vector of `got` entries has `expected`.
pub(crate) fn ensure_count(what: &str, got: usize, expected: usize) -> Result<()> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::WrongLength { what: what.to_owned(), expected, got })
    }
}

/// Checks that `values` has `expected` entries.
pub(crate) fn ensure_len(what: &str, values: &[f64], expected: usize) -> Result<()> {
    if values.len() == expected {
        Ok(())
    } else {
        Err(Error::WrongLength { what: what.to_owned(), expected, got: values.len() })
    }
}
