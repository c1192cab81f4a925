//! Errors a caller can match on: a numerical method's outcome is a typed [`NumericalMethod`] and
//! [`SolverStatus`], not a string; the operating system's and the URDF parser's errors are kept as
//! `std::error::Error::source`; [`esg_core::error::report`] prints an error with its causes on one line.

use std::error::Error as _;

use esg_core::error::{report, NumericalMethod, SolverStatus};
use esg_core::geometry::{radial_socp, RadialProgram};
use esg_core::{ChainOptions, Error, Robot};
use nalgebra::{DMatrix, DVector};

fn planar_task() -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0])
}

/// Negative box half-widths make |a| ≤ l empty: Clarabel proves the program primal infeasible, and
/// esg reports exactly that status, typed.
#[test]
fn infeasible_cone_program_is_a_typed_clarabel_status() {
    let task = planar_task();
    let limits = [-1.0, -1.0];
    let program = RadialProgram { task: &task, box_limits: Some(&limits), ellipsoid: None, null_a: None, null_b: None };
    let e = radial_socp(&program, &DVector::from_column_slice(&[1.0, 0.0])).unwrap_err();
    assert!(matches!(e, Error::NotConverged { method: NumericalMethod::ConeProgram, status: SolverStatus::PrimalInfeasible }), "{e:?}");
    assert_eq!(e.to_string(), "the cone program (Clarabel) did not converge: primal infeasible (PrimalInfeasible)");
}

/// The zero direction leaves s unconstrained (s·0 = T a): the maximum is unbounded, which Clarabel
/// reports as dual infeasibility.
#[test]
fn unbounded_cone_program_is_dual_infeasible() {
    let task = planar_task();
    let limits = [1.0, 2.0];
    let program = RadialProgram { task: &task, box_limits: Some(&limits), ellipsoid: None, null_a: None, null_b: None };
    let e = radial_socp(&program, &DVector::zeros(2)).unwrap_err();
    match e {
        Error::NotConverged { method: NumericalMethod::ConeProgram, status } => {
            assert!(matches!(status, SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible), "{status:?}")
        }
        other => panic!("expected a cone-program status, got {other:?}"),
    }
}

/// The same programs, feasible and bounded, are solved (the failures above are the data's, not the
/// solver set-up's).
#[test]
fn feasible_cone_program_is_solved() {
    let task = planar_task();
    let limits = [1.0, 2.0];
    let program = RadialProgram { task: &task, box_limits: Some(&limits), ellipsoid: None, null_a: None, null_b: None };
    // Along +y only a₂ moves y (|a₂| ≤ 2) while x = a₁ + a₂/2 = 0 needs |a₁| = 1: ρ = 2.
    let s = radial_socp(&program, &DVector::from_column_slice(&[0.0, 1.0])).unwrap();
    assert!((s - 2.0).abs() < 1e-6, "{s}");
}

#[test]
fn missing_file_keeps_the_io_error_as_source() {
    let path = "/nonexistent/dir/robot.urdf";
    let e = Robot::from_urdf_file(path, &ChainOptions::default()).unwrap_err();
    let Error::UrdfRead { path: ref asked, ref source } = e else { panic!("expected UrdfRead, got {e:?}") };
    assert_eq!(asked.to_str(), Some(path));
    assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
    let cause = e.source().expect("UrdfRead has a source");
    let io = cause.downcast_ref::<std::io::Error>().expect("the source is the io::Error");
    assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
    // The variant's own line names the file; the report adds the operating system's reason.
    assert_eq!(e.to_string(), format!("cannot read URDF file {path}"));
    let line = report(&e);
    assert!(line.starts_with(&format!("cannot read URDF file {path}: ")), "{line}");
    assert!(line.ends_with(&io.to_string()) && !line.contains('\n'), "{line}");
}

/// A directory is not a readable file: another OS error, kept the same way.
#[test]
fn directory_is_urdf_read_with_its_own_reason() {
    let dir = std::env::temp_dir();
    let e = Robot::from_urdf_file(&dir, &ChainOptions::default()).unwrap_err();
    assert!(matches!(e, Error::UrdfRead { .. }), "{e:?}");
    let io = e.source().and_then(|s| s.downcast_ref::<std::io::Error>()).expect("an io::Error source");
    assert_ne!(io.kind(), std::io::ErrorKind::NotFound);
    assert!(report(&e).ends_with(&io.to_string()));
}

#[test]
fn malformed_xml_keeps_the_parser_error_as_source() {
    for text in [
        "<robot name=\"x\"><link name=\"a\">",
        "not xml at all",
        "<robot name=\"x\"><joint name=\"j\" type=\"revolute\"></robot>",
        "<robot name=\"x\">\n<link name=\"a\">\n\n",
        "<robot name=\"x\"><link name=\"a\"/><joint name=\"j\" type=\"revolute\"><parent link=\"a\"/></joint></robot>",
    ] {
        let e = Robot::from_urdf_str(text, &ChainOptions::default()).unwrap_err();
        assert!(matches!(e, Error::UrdfParse { .. }), "{text:?}: {e:?}");
        assert_eq!(e.to_string(), "malformed URDF");
        let cause = e.source().unwrap_or_else(|| panic!("{text:?}: UrdfParse has no source"));
        assert!(cause.downcast_ref::<urdf_rs::UrdfError>().is_some(), "{text:?}: the source is not urdf-rs's error: {cause:?}");
        let line = report(&e);
        assert!(line.starts_with("malformed URDF: ") && line.len() > "malformed URDF: ".len(), "{text:?}: {line:?}");
        assert!(!line.contains('\n') && !line.contains('\r'), "{text:?}: report is not one line: {line:?}");
    }
}

/// `report` joins a chain with ": ", folds multi-line messages and does not repeat a cause that its
/// wrapper already ends with.
#[test]
fn report_is_one_line_without_repetition() {
    #[derive(Debug)]
    struct Wrapper(&'static str, Option<Box<Wrapper>>);
    impl std::fmt::Display for Wrapper {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str(self.0)
        }
    }
    impl std::error::Error for Wrapper {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            self.1.as_deref().map(|w| w as _)
        }
    }
    let chain =
        Wrapper("loading robot r.urdf", Some(Box::new(Wrapper("xml: unexpected end", Some(Box::new(Wrapper("unexpected end", None)))))));
    assert_eq!(report(&chain), "loading robot r.urdf: xml: unexpected end");
    let multi = Wrapper("outer", Some(Box::new(Wrapper("line one\n  line two\n", None))));
    assert_eq!(report(&multi), "outer: line one line two");
    // esg's own wrapper that repeats its source: once.
    let row = Error::PathRow { row: 2, source: Box::new(Error::NotFinite { what: "q".into(), value: f64::NAN }) };
    assert_eq!(report(&row), "path row 2: q must be finite, got NaN");
}

/// Every status and method displays on one line, and the statuses are distinct values a caller can
/// match on.
#[test]
fn every_status_displays_on_one_line() {
    let statuses = [
        SolverStatus::AlmostSolved,
        SolverStatus::PrimalInfeasible,
        SolverStatus::DualInfeasible,
        SolverStatus::AlmostPrimalInfeasible,
        SolverStatus::AlmostDualInfeasible,
        SolverStatus::MaxIterations,
        SolverStatus::MaxTime,
        SolverStatus::NumericalError,
        SolverStatus::InsufficientProgress,
        SolverStatus::CallbackTerminated,
        SolverStatus::Unsolved,
        SolverStatus::IterationLimit { iterations: 200 },
        SolverStatus::NoVertex,
    ];
    let methods = [
        NumericalMethod::ConeProgram,
        NumericalMethod::GjkDistance,
        NumericalMethod::MinkowskiNewton,
        NumericalMethod::SingularValueDecomposition,
        NumericalMethod::VertexEnumeration,
    ];
    for method in methods {
        for status in statuses {
            let text = Error::NotConverged { method, status }.to_string();
            assert!(!text.contains('\n') && text.contains(" did not converge: "), "{text:?}");
        }
    }
    let texts: std::collections::HashSet<String> = statuses.iter().map(ToString::to_string).collect();
    assert_eq!(texts.len(), statuses.len(), "two statuses display alike");
    assert!(SolverStatus::IterationLimit { iterations: 200 }.to_string().contains("200"));
}
