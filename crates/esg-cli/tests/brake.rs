//! `esg brake` through the real binary: the written trajectory (read back here) comes to rest within
//! the motor bound and near the deflection bound; a one-joint robot brakes in the 1-DOF minimum time of
//! `esg joint` (a second run of the binary, the time-optimal theory of paper 001); errors are one line.

use assert_cmd::Command;
use serde_json::Value;

fn esg() -> Command {
    Command::cargo_bin("esg").expect("the esg binary is built")
}

fn data(name: &str) -> String {
    format!("{}/../../data/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn run_json(args: &[&str]) -> Value {
    let out = esg().args(args).args(["--format", "json"]).output().expect("esg runs");
    assert!(out.status.success(), "esg {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

/// The paper's 3R, damped: the trajectory file's last row is at rest with relaxed springs, every
/// row's motor velocity is within 2 rad/s and its deflection within φmax (+1 %, the law's sampled
/// deflection clamp); the reported maxima are those of the file; --plot writes the three panels.
#[test]
fn planar3r_brakes_within_its_limits() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("traj.csv");
    let plot = dir.path().join("brake.svg");
    let robot = data("planar3r.urdf");
    let v = run_json(&[
        "brake",
        &robot,
        "--q",
        "110,-70,-70",
        "--qd",
        "57.3,-30,20",
        "--deg",
        "--stiffness",
        "500",
        "--phi-max",
        "8",
        "--motor-velocity",
        "2",
        "--damping-ratio",
        "0.1",
        "--trajectory",
        path.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("motor velocity") && svg.contains("joint3"), "the plot has its panels and legend");
    assert_eq!(v["status"], "stopped", "{v}");
    let braking = v["braking_time"].as_f64().unwrap();
    let mut reader = csv::Reader::from_path(&path).unwrap();
    let rows: Vec<Vec<f64>> = reader.records().map(|r| r.unwrap().iter().map(|x| x.parse().unwrap()).collect()).collect();
    let n = 3;
    let phi_max = 8f64.to_radians();
    let (mut max_motor, mut max_phi) = (0.0f64, 0.0f64);
    for row in &rows {
        let (q, theta, theta_dot) = (&row[1..1 + n], &row[1 + 2 * n..1 + 3 * n], &row[1 + 3 * n..1 + 4 * n]);
        for i in 0..n {
            max_motor = max_motor.max(theta_dot[i].abs());
            max_phi = max_phi.max((theta[i] - q[i]).abs());
        }
    }
    assert!(max_motor <= 2.0 * (1.0 + 1e-12), "motor velocity {max_motor}");
    assert!(max_phi <= phi_max * 1.01, "deflection {max_phi} vs {phi_max}");
    assert!((max_motor - v["max_motor_velocity"].as_f64().unwrap()).abs() <= 1e-9);
    let last = rows.last().unwrap();
    assert!(last[1 + n..1 + 2 * n].iter().all(|qd| qd.abs() <= 1e-3), "final speeds {:?}", &last[1 + n..1 + 2 * n]);
    assert!(last[0] >= braking - 1e-9, "the file ends at or after the braking time");
    if let Some(holding) = v["holding_time"].as_f64() {
        assert!(braking <= holding, "braking {braking} s, holding {holding} s");
    }
}

/// One undamped joint (inertia 0.5 kg m² about its axis): the n-DOF controller's braking time equals
/// the 1-DOF minimum time `esg joint --state` gives for the same joint, to within two control steps
/// (the sampled law's switch instants fall on the 1 ms grid).
#[test]
fn one_joint_brakes_in_the_one_dof_minimum_time() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("one.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="one"><link name="base"/><link name="arm"><inertial><origin xyz="0 0 0"/><mass value="1"/>
           <inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial></link>
           <joint name="j" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
           <limit effort="10" velocity="2"/></joint></robot>"#,
    )
    .unwrap();
    let urdf = urdf.to_str().unwrap();
    for qd in ["1.0", "2.5", "-3.0"] {
        let brake = run_json(&["brake", urdf, "--q", "0", "--qd", qd, "--stiffness", "500", "--phi-max", "0.14"]);
        let joint = run_json(&[
            "joint",
            "--inertia",
            "0.5",
            "--stiffness",
            "500",
            "--phi-max",
            "0.14",
            "--motor-velocity",
            "2",
            "--state",
            &format!("{qd},0"),
        ]);
        let t_min = joint["brake"]["min_time"].as_f64().unwrap();
        let t = brake["braking_time"].as_f64().unwrap();
        assert!(t >= t_min - 1e-3 && t <= t_min + 2e-3, "qd = {qd}: braking {t} s vs minimum {t_min} s");
        assert!(brake["holding_time"].is_null(), "an undamped joint held still never stops");
    }
}

#[test]
fn bad_inputs_are_one_line_errors() {
    let robot = data("planar3r.urdf");
    let base = ["brake", robot.as_str(), "--q", "110,-70,-70", "--deg", "--stiffness", "500", "--phi-max", "8", "--motor-velocity", "2"];
    for (extra, needle) in [
        (&["--qd", "1,2"][..], "joint velocities"),
        (&["--qd", "1,0,0", "--damping-ratio", "1.5"][..], "--damping-ratio"),
        (&["--qd", "nan,0,0"][..], "finite"),
        (&["--qd", "1,0,0", "--dt", "0"][..], "control period"),
    ] {
        let out = esg().args(base).args(extra).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{extra:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
    }
}
