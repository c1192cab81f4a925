//! The journal of a verification sweep (`esg_core::ocp::journal`): a sweep stopped part-way and
//! resumed from its journal gives the result of the sweep that was never stopped.
//!
//! The reference is that uninterrupted sweep, run without a journal: every solve's record (status,
//! iterations, objective, trajectory, the warm-start data, every `f64` by its bits) must be equal,
//! but for its wall-clock `seconds`. It could fail if a record lost a bit of a float (the next
//! warm start would begin elsewhere and, over the SQP's iterations, end elsewhere), if a chain
//! resumed from another solve than its last, or if the restored solves were not the ones kept.
//! The robot is the one-joint robot of the optimal-control tests (K = 500 Nm/rad, φmax = 8°,
//! θ̇max = 2 rad/s), both senses, three directions: 2 senses × 2 chains × 3 = 12 journaled solves, 18
//! with the cold pass.

mod common;

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use esg_core::ocp::{verify_directions, verify_directions_with_journal, OcpSettings, Verification, VerificationJournal};
use esg_core::{AnalysisOptions, ChainOptions, ElasticJoints, Error, Hypothesis, Robot, Sense, VelocityAnalysis};

const DIRECTIONS: [[f64; 2]; 3] = [[0.0, 1.0], [-0.6, 0.8], [0.0, -1.0]];

fn analysis() -> VelocityAnalysis {
    let robot = Robot::from_urdf_str(common::ONE_JOINT_URDF, &ChainOptions::default()).unwrap();
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let options = AnalysisOptions::builder().springs(springs).axes("xy".parse().unwrap()).build();
    VelocityAnalysis::new(&robot, &[0.3], &options).unwrap()
}

fn directions() -> Vec<Vec<f64>> {
    DIRECTIONS.iter().map(|d| d.to_vec()).collect()
}

fn settings() -> OcpSettings {
    OcpSettings::builder().intervals(20).build().unwrap()
}

fn journal_path(name: &str) -> PathBuf {
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("ocp_journal_{name}.jsonl"));
    let _ = std::fs::remove_file(&path);
    path
}

/// Every solve as JSON with its wall-clock figures zeroed: equal texts are equal bits.
fn fingerprint_of(report: &Verification) -> Vec<String> {
    report
        .solves
        .iter()
        .flat_map(|(_, solves)| solves.iter())
        .map(|s| {
            let mut s = s.clone();
            s.seconds = 0.0;
            s.evaluation_seconds = 0.0;
            serde_json::to_string(&s).unwrap()
        })
        .collect()
}

/// Runs the journaled sweep, counting the progress calls.
fn run(analysis: &VelocityAnalysis, settings: &OcpSettings, journal: &VerificationJournal) -> (Verification, usize) {
    let calls = AtomicUsize::new(0);
    let report = verify_directions_with_journal(analysis, &Sense::ALL, &directions(), &[Hypothesis::Tmp], settings, journal, &|| {
        calls.fetch_add(1, Ordering::Relaxed);
    })
    .unwrap();
    (report, calls.into_inner())
}

fn open(analysis: &VelocityAnalysis, path: &PathBuf) -> esg_core::Result<VerificationJournal> {
    open_with(analysis, &settings(), path)
}

fn open_with(analysis: &VelocityAnalysis, settings: &OcpSettings, path: &PathBuf) -> esg_core::Result<VerificationJournal> {
    VerificationJournal::open(path, analysis, &Sense::ALL, &directions(), settings)
}

#[test]
fn a_resumed_sweep_equals_the_uninterrupted_one() {
    resume_case("resume", &settings(), 12);
}

/// The same with the cold pass ([`OcpSettings::cold_starts`]): three passes per sense, 18 solves.
#[test]
fn a_resumed_sweep_with_the_cold_pass_equals_the_uninterrupted_one() {
    resume_case("resume_cold", &OcpSettings::builder().intervals(20).cold_starts(true).build().unwrap(), 18);
}

/// Sweeps with a fresh journal (`solves` records), then cut after five records and mid-line in the
/// sixth, then complete; each against the sweep without a journal.
fn resume_case(name: &str, settings: &OcpSettings, solves: usize) {
    let analysis = analysis();
    let reference = verify_directions(&analysis, &Sense::ALL, &directions(), &[Hypothesis::Tmp], settings, &|| {}).unwrap();
    let expected = fingerprint_of(&reference);
    assert!(reference.solves.iter().all(|(_, s)| s.iter().all(|s| s.is_converged())), "every reference solve converges");

    // A fresh journal: every solve recorded, the result that of the sweep without a journal.
    let path = journal_path(name);
    let journal = open_with(&analysis, settings, &path).unwrap();
    assert_eq!(journal.restored_solves(), 0);
    let (fresh, calls) = run(&analysis, settings, &journal);
    drop(journal);
    assert_eq!(calls, solves);
    assert_eq!(fingerprint_of(&fresh), expected);
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + solves, "a header and one record per solve of the chains");

    // Stopped after five solves, in the middle of writing the sixth (no final newline).
    let cut = format!("{}\n{}", lines[..6].join("\n"), &lines[6][..lines[6].len() / 2]);
    std::fs::write(&path, cut).unwrap();
    let journal = open_with(&analysis, settings, &path).unwrap();
    assert_eq!(journal.restored_solves(), 5, "the half-written line is dropped");
    let (resumed, calls) = run(&analysis, settings, &journal);
    drop(journal);
    assert_eq!(calls, solves, "progress counts the restored solves too");
    assert_eq!(fingerprint_of(&resumed), expected, "the resumed sweep is the uninterrupted one");
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().count(), 1 + solves);
    assert!(text.ends_with('\n'));

    // A complete journal: nothing is solved again (every chain restored, only the weak re-solves run).
    let journal = open_with(&analysis, settings, &path).unwrap();
    assert_eq!(journal.restored_solves(), solves);
    let (again, _) = run(&analysis, settings, &journal);
    assert_eq!(fingerprint_of(&again), expected);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), text, "nothing new recorded");
}

#[test]
fn a_journal_of_another_verification_or_a_broken_line_is_refused() {
    let analysis = analysis();
    let path = journal_path("refuse");
    let journal = open(&analysis, &path).unwrap();
    // Run one sweep with a single direction to have a record to break.
    let one = vec![vec![0.0, 1.0]];
    let wrong_call =
        verify_directions_with_journal(&analysis, &Sense::ALL, &one, &[Hypothesis::Tmp], &settings(), &journal, &|| {}).unwrap_err();
    assert!(matches!(&wrong_call, Error::TableRow { line: 1, reason, .. } if reason.contains("another verification")), "{wrong_call}");
    // A second open of the same file (a second sweep) while the first holds it: refused.
    let busy = open(&analysis, &path).unwrap_err();
    assert!(matches!(&busy, Error::FileWrite { .. }) && esg_core::error::report(&busy).contains("locked by another process"), "{busy}");
    drop(journal);

    // Other settings: the fingerprint differs.
    let other = OcpSettings::builder().intervals(21).build().unwrap();
    let before = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, format!("{before}{{\"sense\"")).unwrap();
    let err = VerificationJournal::open(&path, &analysis, &Sense::ALL, &directions(), &other).unwrap_err();
    assert!(matches!(&err, Error::TableRow { line: 1, reason, .. } if reason.contains("another verification")), "{err}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), format!("{before}{{\"sense\""), "another verification's journal is not touched");
    std::fs::write(&path, &before).unwrap();
    // Another configuration.
    let robot = Robot::from_urdf_str(common::ONE_JOINT_URDF, &ChainOptions::default()).unwrap();
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let moved =
        VelocityAnalysis::new(&robot, &[0.3 + 1e-12], &AnalysisOptions::builder().springs(springs).axes("xy".parse().unwrap()).build())
            .unwrap();
    assert!(VerificationJournal::open(&path, &moved, &Sense::ALL, &directions(), &settings()).is_err());

    // A record that does not parse, followed by a complete line: an error naming line 2.
    let header = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, format!("{header}{{\"sense\": \"weak\"}}\n{{}}\n")).unwrap();
    let err = open(&analysis, &path).unwrap_err();
    assert!(matches!(&err, Error::TableRow { line: 2, reason, .. } if reason.starts_with("not a solve record")), "{err}");
    // Not a journal at all, with and without a final newline: refused, and the file left as it was.
    for other in ["sense,direction\n", "sense,direction"] {
        std::fs::write(&path, other).unwrap();
        let err = open(&analysis, &path).unwrap_err();
        assert!(matches!(&err, Error::TableRow { line: 1, .. }), "{err}");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), other);
    }
    // A header cut short (killed while writing it): a fresh journal.
    std::fs::write(&path, &header[..header.len() / 2]).unwrap();
    let journal = open(&analysis, &path).unwrap();
    assert_eq!(journal.restored_solves(), 0);
    drop(journal);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), header);
    let _ = std::fs::remove_file(&path);
}
