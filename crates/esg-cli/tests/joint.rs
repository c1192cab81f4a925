//! `esg joint` through the real binary: the undamped closed forms (hand-derived), the state report, the
//! degree convention, and one-line errors for bad parameters.

use assert_cmd::Command;
use serde_json::Value;

fn esg() -> Command {
    Command::cargo_bin("esg").expect("the esg binary is built")
}

fn run_json(args: &[&str]) -> Value {
    let out = esg().arg("joint").args(args).args(["--format", "json"]).output().expect("esg runs");
    assert!(out.status.success(), "esg joint {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs())
}

/// D = 0: the maximum speed is u_max + ω φmax = u_max + √(2U/M) (paper 000 eq. (2)), at zero
/// deflection (24); no limit cycle. From rest, u = u_max gives x(t) = [u_max (1 − cos ωt), (u_max/ω)
/// sin ωt]: the state [u_max, u_max/ω] lies on the first arc of the reaching switching curve, reached
/// by that single arc in π/(2ω) (hand-derived; the arc stays inside |φ| ≤ φmax since u_max/ω < φmax).
#[test]
fn undamped_joint_matches_the_closed_forms() {
    let (m, k, phi_max, u_max) = (1.0_f64, 500.0_f64, 0.14_f64, 2.0_f64);
    let omega = (k / m).sqrt();
    let state = format!("{u_max},{}", u_max / omega);
    let v = run_json(&["--inertia", "1", "--stiffness", "500", "--phi-max", "0.14", "--motor-velocity", "2", "--state", &state]);
    let energy = 0.5 * k * phi_max * phi_max;
    assert!(close(v["max_speed"].as_f64().unwrap(), u_max + (2.0 * energy / m).sqrt(), 1e-12), "{v}");
    assert_eq!(v["max_speed_bound"], "deflection");
    assert!(v["max_speed_limit_cycle"].is_null());
    assert!(v["deflection_at_max_speed"].as_f64().unwrap().abs() <= 1e-15);
    assert!(close(v["omega"].as_f64().unwrap(), omega, 1e-15));
    assert!(close(v["sqrt_esl"].as_f64().unwrap(), omega * phi_max / u_max, 1e-15));
    assert_eq!(v["reach"]["reachable"], true);
    let t = v["reach"]["min_time"].as_f64().unwrap();
    assert!(close(t, std::f64::consts::FRAC_PI_2 / omega, 1e-6), "reach time {t} vs π/(2ω) = {}", std::f64::consts::FRAC_PI_2 / omega);
    for key in ["reaching_case", "braking_case", "region"] {
        assert!(v[key].is_string(), "{key}: {v}");
    }
}

/// A state beyond the maximum speed is neither reachable nor brakable: no minimum time.
#[test]
fn a_state_outside_both_sets_has_no_minimum_time() {
    let v = run_json(&["--inertia", "1", "--stiffness", "500", "--damping-ratio", "0.1", "--phi-max", "0.14", "--motor-velocity", "2"]);
    let beyond = 2.0 * v["max_speed"].as_f64().unwrap();
    let state = format!("{beyond},0");
    let v = run_json(&[
        "--inertia",
        "1",
        "--stiffness",
        "500",
        "--damping-ratio",
        "0.1",
        "--phi-max",
        "0.14",
        "--motor-velocity",
        "2",
        "--state",
        &state,
    ]);
    assert_eq!(v["reach"]["reachable"], false);
    assert!(v["reach"]["min_time"].is_null());
    assert_eq!(v["brake"]["brakable"], false);
    assert!(v["brake"]["min_time"].is_null());
}

/// --deg: φmax and the state's deflection in degrees give the same joint as radians.
#[test]
fn degrees_are_converted() {
    let common = ["--inertia", "0.5", "--stiffness", "300", "--damping-ratio", "0.05", "--motor-velocity", "1.5"];
    let rad =
        run_json(&[&common[..], &["--phi-max", &8f64.to_radians().to_string(), "--state", &format!("1,{}", 3f64.to_radians())]].concat());
    let deg = run_json(&[&common[..], &["--phi-max", "8", "--deg", "--state", "1,3"]].concat());
    for key in ["max_speed", "sqrt_esl", "phi_max"] {
        assert!(close(rad[key].as_f64().unwrap(), deg[key].as_f64().unwrap(), 1e-14), "{key}");
    }
    assert_eq!(rad["reach"], deg["reach"]);
    assert_eq!(rad["brake"], deg["brake"]);
}

/// Bad parameters: exit status 1 and one line naming the value.
#[test]
fn bad_parameters_are_one_line_errors() {
    let cases: [(&[&str], &str); 5] = [
        (&["--inertia", "1", "--stiffness", "-5", "--phi-max", "0.1", "--motor-velocity", "2"], "stiffness"),
        (&["--inertia", "1", "--stiffness", "5", "--damping-ratio", "1.5", "--phi-max", "0.1", "--motor-velocity", "2"], "damping ratio"),
        (&["--inertia", "nan", "--stiffness", "5", "--phi-max", "0.1", "--motor-velocity", "2"], "inertia"),
        (&["--inertia", "1", "--stiffness", "5", "--phi-max", "0.1", "--motor-velocity", "2", "--state", "1,2,3"], "--state"),
        (&["--inertia", "1", "--stiffness", "5", "--phi-max", "0.1", "--motor-velocity", "0"], "motor velocity"),
    ];
    for (args, needle) in cases {
        let out = esg().arg("joint").args(args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty());
    }
}

/// --plot and --plot-design write SVG drawings (checked to parse as SVG with the sets' legend); a plot
/// path in a missing directory fails before anything is printed.
#[test]
fn plots_are_written_and_bad_plot_paths_fail_first() {
    let dir = tempfile::tempdir().unwrap();
    let phase = dir.path().join("phase.svg");
    let design = dir.path().join("design.svg");
    let joint = ["--inertia", "1", "--stiffness", "500", "--damping-ratio", "0.1", "--phi-max", "8", "--deg", "--motor-velocity", "2"];
    let out = esg()
        .arg("joint")
        .args(joint)
        .args(["--state", "3,4", "--plot", phase.to_str().unwrap(), "--plot-design", design.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let phase = std::fs::read_to_string(&phase).unwrap();
    assert!(phase.starts_with("<svg") && phase.contains("boundary of R") && phase.contains("time-optimal braking"));
    let design = std::fs::read_to_string(&design).unwrap();
    assert!(design.starts_with("<svg") && design.contains("(28) b1 | b2") && design.contains("region V"));
    let missing = dir.path().join("no/such/dir/p.svg");
    let out = esg().arg("joint").args(joint).args(["--plot", missing.to_str().unwrap()]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    assert!(String::from_utf8_lossy(&out.stderr).contains("does not exist"));
}
