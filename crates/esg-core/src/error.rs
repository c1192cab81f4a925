//! The one error type of esg-core.

use std::path::PathBuf;

/// Everything that can go wrong in esg-core, with the facts needed to fix it.
///
/// Every variant prints as one self-contained line (no trailing period), so the CLI can show it as-is
/// and the Python bindings can raise it unchanged.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The URDF file could not be read.
    #[error("cannot read URDF file {path}: {reason}")]
    UrdfRead {
        /// The file asked for.
        path: PathBuf,
        /// What the operating system said.
        reason: String,
    },
    /// The URDF text is not valid URDF.
    #[error("malformed URDF: {reason}")]
    UrdfParse {
        /// What the parser said.
        reason: String,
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
    #[error("{what} must be {requirement}, got {value}")]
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
    /// esg, reported instead of printing the number.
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
    /// A numerical method did not reach its tolerance.
    #[error("{method} did not converge: {status}")]
    NotConverged {
        /// The method (e.g. "Clarabel SOCP", "GJK distance").
        method: String,
        /// The solver status or the reason.
        status: String,
    },
    /// A computation whose size grows combinatorially was asked for a too large problem.
    #[error("{what} is too large: {detail}")]
    TooLarge {
        /// What was asked for.
        what: String,
        /// Why it is too large.
        detail: String,
    },
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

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
