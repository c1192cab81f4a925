//! The journal of a verification sweep: every finished solve appended to a file as one JSON line, so
//! that a sweep stopped part-way (a session that ends, a machine that reboots) resumes where it
//! stopped instead of starting again — arm7's 100-direction strong sphere takes several CPU-hours.
//!
//! **Resuming gives the sweep that was not interrupted.** A chain of warm starts
//! ([`crate::ocp::sweep_directions`]) starts each solve from the previous converged solution of the
//! same chain. The journal stores every solution whole — trajectory, statistics and the warm-start
//! data (the NLP's variables and multipliers, the imposed check points), every `f64` bit for bit
//! (`lossless_json`) — so a resumed chain continues from the same point as the uninterrupted one, and
//! the solves are deterministic: the same solutions but for their `seconds`
//! (`tests/ocp_journal.rs` checks this by cutting a journal short and resuming it).
//!
//! **Format** (JSON lines, one object per line): first a header
//! `{"journal": "esg verify", "format": 2, "esg": version, "fingerprint": "…", "robot": name,
//! "joints": n, "senses": […], "directions": D}`, then one record per finished solve:
//! `{"sense": "strong", "pass": "forward" | "reverse" | "cold", "direction": index, "solution": {…}}`
//! in the order solved (the passes run in parallel, so their records interleave). The fingerprint
//! is a 64-bit FNV-1a hash of everything the solves depend on: the robot model, the configuration,
//! the springs, the motor limits, the task axes, the senses, the directions and the optimal-control
//! settings, and esg's version. A journal whose fingerprint differs is refused, not mixed in.
//!
//! The weak solves re-solved from the strong solution ([`crate::ocp::sense_relaxation`]) run after
//! the chains and are not journaled: a resumed sweep runs them again (they are a few solves).
//!
//! A line cut short by a kill (no final newline) is dropped and rewritten; any other line that does
//! not parse is an error naming its line. The file is locked while open (advisory, `File::try_lock`):
//! a second sweep on the same journal is refused rather than interleaved with the first.

use std::fmt::Write as _;
use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::settings::OcpSettings;
use super::solution::OcpSolution;
use crate::error::{Error, Result};
use crate::sets::{Sense, VelocityAnalysis};

/// The version of the journal's format; a journal of another version is refused.
const FORMAT: u32 = 2;

/// How the header line of every journal begins (serde writes the fields in their order).
const HEADER_START: &str = r#"{"journal":"esg verify","#;

/// How a pass of the sweep starts its solves (see [`crate::ocp::sweep_directions`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Pass {
    /// Warm starts from the previous direction, in the order given.
    Forward,
    /// Warm starts from the previous direction, in reverse order.
    Reverse,
    /// Every direction from the pumping guess ([`OcpSettings::cold_starts`]).
    Cold,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    journal: String,
    format: u32,
    esg: String,
    fingerprint: String,
    robot: String,
    joints: usize,
    senses: Vec<Sense>,
    directions: usize,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Record {
    sense: Sense,
    pass: Pass,
    direction: usize,
    solution: OcpSolution,
}

/// The journal file of one verification ([`crate::ocp::verify_directions_with_journal`]): opened
/// (or created) for the robot, configuration, springs, senses, directions and settings of that
/// verification, it holds the solves already finished, and records each new one as it finishes.
#[derive(Debug)]
pub struct VerificationJournal {
    path: PathBuf,
    fingerprint: u64,
    file: Mutex<File>,
    /// The records read at opening: (sense, pass, direction, solution), in the order solved.
    restored: Vec<(Sense, Pass, usize, OcpSolution)>,
}

impl VerificationJournal {
    /// Opens the journal at `path` for the verification of `analysis` in `senses` along
    /// `directions` with `settings` (the arguments to be given to
    /// [`crate::ocp::verify_directions_with_journal`]): creates it if it does not exist or is
    /// empty, else reads the solves it holds.
    ///
    /// # Errors
    /// [`Error::DataFileRead`] / [`Error::FileWrite`] if the file cannot be read or written, or is
    /// locked by another open journal (another sweep);
    /// [`Error::TableRow`] naming the line if it is not a journal of esg verify, was written for
    /// another verification (another robot, configuration, springs, limits, axes, senses, directions,
    /// settings or esg version), or holds a line that does not parse.
    pub fn open(
        path: impl AsRef<Path>,
        analysis: &VelocityAnalysis,
        senses: &[Sense],
        directions: &[Vec<f64>],
        settings: &OcpSettings,
    ) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let fingerprint = fingerprint(analysis, senses, directions, settings);
        let read_error = |source| Error::DataFileRead { what: "verification journal".into(), path: path.clone(), source };
        let write_error = |source| Error::FileWrite { what: "verification journal".into(), path: path.clone(), source };
        let mut file = OpenOptions::new().read(true).append(true).create(true).open(&path).map_err(write_error)?;
        // One writer at a time: two sweeps appending to one journal would interleave their chains.
        // The lock is advisory (flock on Unix) and goes with the file; where the file system has
        // no locks, the journal works without.
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(write_error(std::io::Error::new(
                    std::io::ErrorKind::WouldBlock,
                    "it is locked by another process (another esg verify with the same journal?)",
                )))
            }
            Err(std::fs::TryLockError::Error(e)) if e.kind() == std::io::ErrorKind::Unsupported => {}
            Err(std::fs::TryLockError::Error(e)) => return Err(write_error(e)),
        }
        let mut text = String::new();
        file.read_to_string(&mut text).map_err(read_error)?;
        // Lines end with '\n'; what follows the last one was cut short by a kill: dropped, once the
        // rest has been read as this verification's journal (never from another one's).
        let complete = text.rfind('\n').map_or(0, |i| i + 1);
        let row = |line: usize, reason: String| Error::TableRow {
            what: format!("verification journal '{}'", path.display()),
            line: line as u64,
            reason,
        };
        let mut lines = text[..complete].lines();
        let mut restored = Vec::new();
        match lines.next() {
            None => {
                // An empty file, or a header cut short: anything else is some other file, kept.
                let partial = &text[complete..];
                if !(HEADER_START.starts_with(partial) || partial.starts_with(HEADER_START)) {
                    return Err(row(1, "not a journal of esg verify (it does not begin with its header); name a new file".into()));
                }
                file.set_len(0).map_err(write_error)?;
                let header = Header {
                    journal: "esg verify".into(),
                    format: FORMAT,
                    esg: env!("CARGO_PKG_VERSION").into(),
                    fingerprint: format!("{fingerprint:016x}"),
                    robot: analysis.robot().name().to_owned(),
                    joints: analysis.robot().dof(),
                    senses: senses.to_vec(),
                    directions: directions.len(),
                };
                let mut line = serde_json::to_string(&header).map_err(|e| Error::Internal { what: format!("journal header: {e}") })?;
                line.push('\n');
                file.write_all(line.as_bytes()).and_then(|()| file.flush()).map_err(write_error)?;
            }
            Some(first) => {
                let header: Header =
                    serde_json::from_str(first).map_err(|e| row(1, format!("not the header of a journal of esg verify ({e})")))?;
                if header.journal != "esg verify" || header.format != FORMAT {
                    return Err(row(
                        1,
                        format!("a journal of '{}' in format {}, not of esg verify in format {FORMAT}", header.journal, header.format),
                    ));
                }
                if header.fingerprint != format!("{fingerprint:016x}") {
                    return Err(another_verification(
                        &path,
                        format!(
                            "written for another verification (of {} with {} directions in {:?} by esg {}; the robot, \
                             configuration, springs, limits, axes, senses, directions, settings or esg version differ): \
                             name a new journal file or remove this one",
                            header.robot, header.directions, header.senses, header.esg
                        ),
                    ));
                }
                for (k, line) in lines.enumerate() {
                    let record: Record = serde_json::from_str(line).map_err(|e| row(k + 2, format!("not a solve record ({e})")))?;
                    if !senses.contains(&record.sense) || record.direction >= directions.len() {
                        return Err(row(
                            k + 2,
                            format!("a solve of direction {} in the {:?} sense, not of this verification", record.direction, record.sense),
                        ));
                    }
                    restored.push((record.sense, record.pass, record.direction, record.solution));
                }
                if complete < text.len() {
                    file.set_len(complete as u64).map_err(write_error)?;
                }
            }
        }
        Ok(Self { path, fingerprint, file: Mutex::new(file), restored })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// How many finished solves the journal held when it was opened (a resumed sweep skips them).
    pub fn restored_solves(&self) -> usize {
        self.restored.len()
    }

    /// Ok if the journal was opened for this verification (the arguments of
    /// [`VerificationJournal::open`]), else the error of a journal of another verification.
    pub(crate) fn ensure_for(
        &self,
        analysis: &VelocityAnalysis,
        senses: &[Sense],
        directions: &[Vec<f64>],
        settings: &OcpSettings,
    ) -> Result<()> {
        if self.fingerprint == fingerprint(analysis, senses, directions, settings) {
            return Ok(());
        }
        Err(another_verification(&self.path, "opened for another verification than the one asked to run: the robot, configuration, springs, limits, axes, senses, directions or settings differ".into()))
    }

    /// The restored solves of one pass of one sense, (direction, solution) in the order solved.
    pub(crate) fn restored(&self, sense: Sense, pass: Pass) -> Vec<(usize, OcpSolution)> {
        self.restored.iter().filter(|(s, p, _, _)| *s == sense && *p == pass).map(|(_, _, i, solution)| (*i, solution.clone())).collect()
    }

    /// Appends the finished solve of `direction` in `sense` by `pass` (one line, flushed).
    pub(crate) fn record(&self, sense: Sense, pass: Pass, direction: usize, solution: &OcpSolution) -> Result<()> {
        let record = Record { sense, pass, direction, solution: solution.clone() };
        let mut line = serde_json::to_string(&record).map_err(|e| Error::Internal { what: format!("journal record: {e}") })?;
        line.push('\n');
        let mut file = self.file.lock().map_err(|_| Error::Internal { what: "the journal's lock is poisoned".into() })?;
        file.write_all(line.as_bytes()).and_then(|()| file.flush()).map_err(|source| Error::FileWrite {
            what: "verification journal".into(),
            path: self.path.clone(),
            source,
        })
    }
}

/// The error of a journal that belongs to another verification: its header (line 1) does not match.
fn another_verification(path: &Path, reason: String) -> Error {
    Error::TableRow { what: format!("verification journal '{}'", path.display()), line: 1, reason }
}

/// FNV-1a (64 bit) of the `Debug` text of everything the solves depend on, and of esg's version.
/// Written here because it is six lines: a hash that is the same in every run and on every
/// machine (the standard library's `DefaultHasher` promises neither), over text that `Debug`
/// prints exactly (`f64` as its shortest round-trip decimal).
fn fingerprint(analysis: &VelocityAnalysis, senses: &[Sense], directions: &[Vec<f64>], settings: &OcpSettings) -> u64 {
    struct Fnv(u64);
    impl std::fmt::Write for Fnv {
        fn write_str(&mut self, s: &str) -> std::fmt::Result {
            for &b in s.as_bytes() {
                self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
            }
            Ok(())
        }
    }
    let mut hash = Fnv(0xcbf2_9ce4_8422_2325);
    // Writing into a hash cannot fail.
    let _ = write!(
        hash,
        "{}|{FORMAT}|{:?}|{:?}|{:?}|{:?}|{:?}|{senses:?}|{directions:?}|{settings:?}",
        env!("CARGO_PKG_VERSION"),
        analysis.robot(),
        analysis.q(),
        analysis.elastic(),
        analysis.motor_limits(),
        analysis.axes(),
    );
    hash.0
}
