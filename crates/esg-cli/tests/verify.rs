//! `esg verify` through the real binary, on robots small enough for the test profile: one revolute
//! joint (its hand-derived maximum speed), and a Cartesian x-y robot of two prismatic joints (every
//! direction of the plane reachable, no rotation, so the strong sense is not degenerate). The
//! references are computed here: the hand formula, the MAPE from the JSON's own solves and speeds,
//! the speeds of `esg max-vel`, the trajectory's initial state.

use assert_cmd::Command;
use serde_json::Value;
use tempfile::TempDir;

fn esg() -> Command {
    Command::cargo_bin("esg").expect("the esg binary is built")
}

/// One revolute joint about z, a point mass m = 2 kg at l = 0.5 m, θ̇max = 2 rad/s (the URDF of
/// esg-core's `tests/ocp_one_joint.rs`).
const ONE_JOINT: &str = r#"<?xml version="1.0"?>
<robot name="one_joint">
  <link name="base"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" effort="100" velocity="2.0"/>
  </joint>
  <link name="arm">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="tcp_joint" type="fixed"><parent link="arm"/><child link="tcp"/><origin xyz="0.5 0 0" rpy="0 0 0"/></joint>
  <link name="tcp"/>
</robot>"#;

/// Two prismatic joints, x then y, 1 kg each (joint x moves 2 kg, joint y 1 kg), θ̇max = 1 m/s.
const CARTESIAN: &str = r#"<?xml version="1.0"?>
<robot name="cartesian_xy">
  <link name="base"/>
  <joint name="x" type="prismatic">
    <parent link="base"/><child link="carriage"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="100" velocity="1.0"/>
  </joint>
  <link name="carriage">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="y" type="prismatic">
    <parent link="carriage"/><child link="slider"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="100" velocity="1.0"/>
  </joint>
  <link name="slider">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="tcp_joint" type="fixed"><parent link="slider"/><child link="tcp"/></joint>
  <link name="tcp"/>
</robot>"#;

/// A temporary directory holding `robot.urdf`.
fn robot_file(urdf: &str) -> (TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("robot.urdf");
    std::fs::write(&path, urdf).unwrap();
    let path = path.to_str().unwrap().to_owned();
    (dir, path)
}

fn run(args: &[&str]) -> std::process::Output {
    esg().args(args).output().expect("esg runs")
}

fn run_json(args: &[&str]) -> Value {
    let out = esg().args(args).args(["--format", "json"]).output().expect("esg runs");
    assert!(out.status.success(), "esg {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

/// The one-joint robot at `q` degrees along +y (its TCP velocity at q = 0), weak sense, with `extra`.
fn one_joint_args<'a>(urdf: &'a str, q: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["verify", urdf, "--q", q, "--axes", "xy", "--stiffness", "500", "--phi-max", "8", "--deg"];
    args.extend(["--direction", "0,1", "--sense", "weak"]);
    args.extend_from_slice(extra);
    args
}

/// The Cartesian robot, K = 500 N/m, φmax = 0.1 m (U = 2.5 J per joint), both senses, with `extra`.
fn cartesian_args<'a>(urdf: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["verify", urdf, "--q", "0,0", "--axes", "xy", "--stiffness", "500", "--phi-max", "0.1"];
    args.extend_from_slice(extra);
    args
}

/// One undamped joint: in the frame of a motor at full speed the link is an oscillator holding at
/// most the spring energy U = ½ K φmax², so the TCP reaches l θ̇max + √(2U/m). R and ε small, so
/// that the objective's regularization does not move the optimum by more than the tolerance.
#[test]
fn one_joint_reaches_the_hand_derived_speed() {
    let (_dir, urdf) = robot_file(ONE_JOINT);
    let v = run_json(&one_joint_args(
        &urdf,
        "0",
        &["--regularization", "1e-4", "--time-weight", "1e-5", "--max-time", "2", "--intervals", "24", "--max-iterations", "150"],
    ));
    let (k, phi, theta_dot, m, l) = (500.0, 8f64.to_radians(), 2.0, 2.0, 0.5);
    let energy = 0.5 * k * phi * phi;
    let exact = l * theta_dot + (2.0 * energy / m).sqrt();
    let solve = &v["solves"]["weak"][0];
    assert_eq!(solve["status"], "converged", "{solve}");
    let speed = solve["speed"].as_f64().unwrap();
    assert!((speed - exact).abs() <= 5e-3 * exact, "OC speed {speed} vs hand-derived {exact} m/s");
    assert!(solve["max_deflection_ratio"].as_f64().unwrap() <= 1.0 + 1e-6, "{solve}");
    let settings = &v["settings"];
    assert_eq!(settings["intervals"], 24);
    assert_eq!(settings["regularization"], 1e-4);
    assert_eq!(settings["time_weight"], 1e-5);
    assert_eq!(settings["max_time"], 2.0);
    assert_eq!(settings["max_iterations"], 150);
    assert_eq!(settings["cold_starts"], false);
    assert_eq!(settings["check_points"], "intervals");
    assert!(v["solves"].get("strong").is_none(), "only the weak sense was asked for");
}

/// `--check-points points` on the one joint: the settings and the table say so, the speed is the
/// hand-derived one as with the default (`intervals`), and a value that is neither is refused
/// naming the flag and both values.
#[test]
fn check_points_by_point_are_a_flag() {
    let (_dir, urdf) = robot_file(ONE_JOINT);
    let weights = ["--regularization", "1e-4", "--time-weight", "1e-5", "--max-time", "2", "--intervals", "24"];
    let by_point: Vec<&str> = weights.iter().copied().chain(["--check-points", "points"]).collect();
    let v = run_json(&one_joint_args(&urdf, "0", &by_point));
    assert_eq!(v["settings"]["check_points"], "points");
    let (k, phi, theta_dot, m, l) = (500.0, 8f64.to_radians(), 2.0, 2.0, 0.5);
    let exact = l * theta_dot + (2.0 * (0.5 * k * phi * phi) / m).sqrt();
    let speed = v["solves"]["weak"][0]["speed"].as_f64().unwrap();
    assert!((speed - exact).abs() <= 5e-3 * exact, "OC speed {speed} vs hand-derived {exact} m/s");
    let table = run(&one_joint_args(&urdf, "0", &by_point));
    assert!(String::from_utf8_lossy(&table.stdout).contains("check points by point"));
    let out = run(&one_joint_args(&urdf, "0", &["--check-points", "nodes"]));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && stderr.contains("--check-points") && stderr.contains("intervals, points"), "{stderr}");
}

/// `--max-iterations 1`: no solve of the one-joint robot converges in one SQP iteration from its
/// pumping guess, so the solve ends at the limit — reported with the status `iteration_limit`, no
/// speed, and the command fails, saying how to raise the limit.
#[test]
fn the_iteration_limit_ends_a_solve_without_a_speed() {
    let (_dir, urdf) = robot_file(ONE_JOINT);
    let out = run(&one_joint_args(&urdf, "0", &["--max-iterations", "1", "--format", "json"]));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let v: Value = serde_json::from_slice(&out.stdout).expect("the report is written either way");
    let solve = &v["solves"]["weak"][0];
    assert_eq!(solve["status"], "iteration_limit", "{solve}");
    assert!(solve["speed"].is_null(), "{solve}");
    assert_eq!(v["settings"]["max_iterations"], 1);
    assert!(stderr.contains("gave no speed") && stderr.contains("iteration limit after 1 iterations"), "{stderr}");
    assert!(
        stderr.contains("iteration limit (1)") && stderr.contains("--max-iterations"),
        "the error says how to raise the limit: {stderr}"
    );
}

/// `--cold-starts` on the Cartesian robot (four directions, both senses): the settings say so, and
/// with a cold solve of every direction among the candidates no kept speed is below the one kept by
/// the two chains alone (the same deterministic chains are among the candidates; objective and speed
/// agree in order here, where the control effort is the same on both).
#[test]
fn cold_starts_keep_the_best_of_more_candidates() {
    let (_dir, urdf) = robot_file(CARTESIAN);
    let chains = run_json(&cartesian_args(&urdf, &["--directions", "4", "--intervals", "10"]));
    let cold = run_json(&cartesian_args(&urdf, &["--directions", "4", "--intervals", "10", "--cold-starts"]));
    assert_eq!((&chains["settings"]["cold_starts"], &cold["settings"]["cold_starts"]), (&Value::Bool(false), &Value::Bool(true)));
    for sense in ["weak", "strong"] {
        for (a, b) in chains["solves"][sense].as_array().unwrap().iter().zip(cold["solves"][sense].as_array().unwrap()) {
            assert_eq!(b["status"], "converged", "{sense}: {b}");
            let (a, b) = (a["speed"].as_f64().unwrap(), b["speed"].as_f64().unwrap());
            assert!(b >= a - 1e-6 * a, "{sense}: {b} m/s with cold starts, {a} m/s without");
        }
    }
}

/// `--journal` on the Cartesian robot (four directions, both senses, 16 solves of the chains): a
/// fresh journal gets a header and one line per solve, and the report equals the one without a
/// journal (but for the solves' seconds); a run stopped after six solves (the journal cut to them)
/// resumes — saying so — with the same report; a journal of other settings is refused, naming it.
#[test]
fn a_journal_resumes_a_stopped_sweep_with_the_same_report() {
    let (dir, urdf) = robot_file(CARTESIAN);
    let journal = dir.path().join("sweep.jsonl");
    let journal = journal.to_str().unwrap();
    let without_seconds = |mut v: Value| {
        for sense in ["weak", "strong"] {
            for solve in v["solves"][sense].as_array_mut().unwrap() {
                solve["seconds"] = Value::Null;
            }
        }
        v
    };
    let base = ["--directions", "4", "--intervals", "10"];
    let reference = without_seconds(run_json(&cartesian_args(&urdf, &base)));
    let with_journal = [&base[..], &["--journal", journal]].concat();
    assert_eq!(without_seconds(run_json(&cartesian_args(&urdf, &with_journal))), reference);
    let text = std::fs::read_to_string(journal).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 16, "header and one record per solve");
    let header: Value = serde_json::from_str(lines[0]).unwrap();
    assert_eq!(
        (&header["journal"], &header["robot"], &header["directions"]),
        (&Value::from("esg verify"), &Value::from("cartesian_xy"), &Value::from(4))
    );

    std::fs::write(journal, format!("{}\n", lines[..7].join("\n"))).unwrap();
    let out = esg().args(cartesian_args(&urdf, &with_journal)).args(["--format", "json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("resuming from") && String::from_utf8_lossy(&out.stderr).contains("6 solves done")
    );
    assert_eq!(without_seconds(serde_json::from_slice(&out.stdout).unwrap()), reference, "the resumed sweep's report");
    assert_eq!(std::fs::read_to_string(journal).unwrap().lines().count(), 1 + 16);

    let other = [&base[..2], &["--intervals", "12", "--journal", journal]].concat();
    let out = run(&cartesian_args(&urdf, &other));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("--journal") && stderr.contains("line 1") && stderr.contains("another verification"), "{stderr}");
}

/// The JSON document on the Cartesian robot: structure, speeds identical to `esg max-vel`'s block,
/// no null speed, the hand formula along x (2 kg) and y (1 kg), and the MAPE recomputed from the
/// document's own solves and speeds.
#[test]
fn json_report_carries_solves_speeds_and_their_mape() {
    let (_dir, urdf) = robot_file(CARTESIAN);
    let v = run_json(&cartesian_args(&urdf, &["--directions", "4", "--intervals", "10"]));
    for key in ["robot", "joints", "q", "axes", "directions", "settings", "solves", "speeds", "mape"] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(v["joints"], serde_json::json!(["x", "y"]));
    let directions = v["directions"].as_array().unwrap();
    assert_eq!(directions.len(), 4);
    let max_vel =
        run_json(&["max-vel", &urdf, "--q", "0,0", "--axes", "xy", "--stiffness", "500", "--phi-max", "0.1", "--directions", "4"]);
    assert_eq!(v["speeds"], max_vel["speeds"], "the speeds block is max-vel's");
    assert_eq!(v["directions"], max_vel["directions"]);
    let energy = 0.5 * 500.0 * 0.1f64 * 0.1;
    for sense in ["weak", "strong"] {
        let solves = v["solves"][sense].as_array().unwrap();
        assert_eq!(solves.len(), 4, "{sense}");
        for (k, s) in solves.iter().enumerate() {
            assert_eq!(s["direction"], k);
            assert_eq!(s["status"], "converged", "{sense} {k}: {s}");
            for key in
                ["speed", "final_time", "iterations", "qp_solves", "qp_iterations", "seconds", "max_deflection", "max_deflection_ratio"]
            {
                assert!(s[key].is_number(), "{sense} {k}: {key} in {s}");
            }
            // Every SQP iteration solves at least one QP, every QP takes at least one KKT factorization
            // (a Clarabel iteration or a try on the predicted active set).
            let count = |key: &str| s[key].as_u64().unwrap();
            assert!(count("qp_iterations") >= count("qp_solves") && count("qp_solves") >= count("iterations"), "{sense} {k}: {s}");
            assert!(count("qp_active_set_solves") <= count("qp_solves"), "{sense} {k}: {s}");
            assert!(count("feasibility_projections") <= count("iterations"), "{sense} {k}: {s}");
        }
        // Directions 0° (x, joint x carries 2 kg) and 90° (y, 1 kg): θ̇max + √(2U/m).
        for (k, mass) in [(0, 2.0), (1, 1.0)] {
            let exact = 1.0 + (2.0 * energy / mass).sqrt();
            let speed = solves[k]["speed"].as_f64().unwrap();
            assert!((speed - exact).abs() <= 5e-3 * exact, "{sense} {k}: {speed} vs {exact}");
        }
        let oc: Vec<f64> = solves.iter().map(|s| s["speed"].as_f64().unwrap()).collect();
        let speeds = v["speeds"][sense].as_object().unwrap();
        assert!(!speeds.is_empty());
        for (set, values) in speeds {
            let values: Vec<f64> = values.as_array().unwrap().iter().map(|x| x.as_f64().expect("no null speed")).collect();
            let mape = 100.0 * values.iter().zip(&oc).map(|(h, o)| (h - o).abs() / o).sum::<f64>() / oc.len() as f64;
            let over = values.iter().zip(&oc).filter(|(h, o)| h > o).count();
            let reported = &v["mape"][sense][set];
            let percent = reported["percent"].as_f64().unwrap();
            assert!((percent - mape).abs() <= 1e-9 * mape.max(1.0), "{sense} {set}: {percent} vs {mape}");
            assert_eq!(reported["directions"], 4);
            assert_eq!(reported["overestimates"], over, "{sense} {set}");
        }
    }
    assert!(v["speeds"]["strong"].get("h2c-simple").is_some() && v["speeds"]["weak"].get("h2c-simple").is_none());
}

/// `--trajectory`: a header of names, one row per node (N + 1) and 4 + 4n columns, the first node at
/// rest in equilibrium at q_d (θ = q = q_d, q̇ = 0 at t = 0), the motor velocity within θ̇max and
/// empty on the last node, the last node at t_f.
#[test]
fn trajectory_file_starts_at_rest_in_equilibrium() {
    let (dir, urdf) = robot_file(ONE_JOINT);
    let path = dir.path().join("traj.csv");
    let path = path.to_str().unwrap();
    let v = run_json(&one_joint_args(&urdf, "20", &["--intervals", "10", "--trajectory", path]));
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(str::to_owned).collect();
    assert_eq!(header, ["sense", "direction", "node", "t", "theta_joint1", "q_joint1", "qd_joint1", "w_joint1"]);
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 11, "N + 1 nodes");
    assert!(rows.iter().all(|r| r.len() == 8 && &r[0] == "weak" && &r[1] == "0"));
    let num = |r: &csv::StringRecord, i: usize| r[i].parse::<f64>().unwrap();
    let q_d = 20f64.to_radians();
    let first = &rows[0];
    assert_eq!(num(first, 3), 0.0);
    assert!((num(first, 4) - q_d).abs() <= 1e-6 && (num(first, 5) - q_d).abs() <= 1e-6, "{first:?}");
    assert!(num(first, 6).abs() <= 1e-6, "{first:?}");
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(num(r, 2), k as f64);
        if k < 10 {
            assert!(num(r, 7).abs() <= 2.0 + 1e-6, "{r:?}");
        }
    }
    let last = rows.last().unwrap();
    assert_eq!(&last[7], "", "no interval starts at the last node");
    let t_f = v["solves"]["weak"][0]["final_time"].as_f64().unwrap();
    assert!((num(last, 3) - t_f).abs() <= 1e-9 * t_f, "{last:?} vs t_f {t_f}");
    assert!((num(last, 5) - q_d).abs() <= 1e-5, "q(t_f) = q_d");
}

/// `--format csv` has one row per (sense, direction); `--plot` is an SVG with a panel per sense; the
/// table prints every direction and the MAPE.
#[test]
fn csv_rows_plot_panels_and_table() {
    let (dir, urdf) = robot_file(CARTESIAN);
    let plot = dir.path().join("verify.svg");
    let plot = plot.to_str().unwrap();
    let out = run(&cartesian_args(&urdf, &["--directions", "2", "--intervals", "8", "--format", "csv", "--plot", plot]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut reader = csv::Reader::from_reader(out.stdout.as_slice());
    let header: Vec<String> = reader.headers().unwrap().iter().map(str::to_owned).collect();
    assert_eq!(&header[..5], ["sense", "direction", "ux", "uy", "status"]);
    assert!(header.contains(&"speed".to_owned()) && header.contains(&"h2c".to_owned()));
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 4, "2 senses x 2 directions");
    assert_eq!(rows.iter().filter(|r| &r[0] == "strong").count(), 2);
    let svg = std::fs::read_to_string(plot).unwrap();
    assert!(svg.starts_with("<svg"), "an SVG document");
    assert!(svg.contains("weak sense") && svg.contains("strong sense"), "a panel per sense");
    assert!(svg.contains("optimal control") && svg.contains("h2c"), "the legend");

    let (_dir, one) = robot_file(ONE_JOINT);
    let out = run(&one_joint_args(&one, "0", &["--intervals", "10"]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.contains("90.0 deg") && table.contains("MAPE") && table.contains("h2c"), "{table}");
}

/// A solve that does not converge: the report is still written (its speed null, its status named),
/// then the command fails naming the solve. Which settings make the SQP fail is the solver's
/// business (t_f ≤ 10.1 ms, just above the 10 ms lower bound, ended `line_search_failed` when this
/// was written); if it converges, the report must say so and the command succeed.
#[test]
fn a_solve_that_does_not_converge_is_reported_then_an_error() {
    let (_dir, urdf) = robot_file(ONE_JOINT);
    let out = run(&one_joint_args(&urdf, "0", &["--max-time", "0.0101", "--format", "json"]));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let v: Value = serde_json::from_slice(&out.stdout).expect("the report is written either way");
    let solve = &v["solves"]["weak"][0];
    if out.status.success() {
        eprintln!("the solve converged this time ({solve}); the failure path was not exercised");
        assert_eq!(solve["status"], "converged");
        assert!(solve["speed"].is_number());
        return;
    }
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_ne!(solve["status"], "converged");
    assert!(solve["speed"].is_null() && solve["final_time"].is_null(), "no speed without convergence: {solve}");
    assert!(solve["iterations"].is_number() && solve["seconds"].is_number());
    assert!(v["mape"]["weak"]["h2c"]["percent"].is_null(), "no MAPE without a converged solve");
    assert!(stderr.contains("gave no speed") && stderr.contains("weak sense") && stderr.contains("90.0 deg"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
}

/// Bad input: exit status 1, nothing on standard output, one line on standard error naming the
/// problem; checked before any solve.
#[test]
fn bad_inputs_are_one_line_errors() {
    let (dir, urdf) = robot_file(ONE_JOINT);
    let missing_dir = dir.path().join("no/such/dir/out");
    let plot = format!("{}.svg", missing_dir.display());
    let trajectory = format!("{}.csv", missing_dir.display());
    let energy_file = dir.path().join("energy.toml");
    std::fs::write(&energy_file, "energy = 2\n").unwrap();
    let energy_file = energy_file.to_str().unwrap();
    let base = ["verify", urdf.as_str(), "--q", "0", "--axes", "xy"];
    let wrong_q = ["verify", urdf.as_str(), "--q", "0,1", "--axes", "xy", "--stiffness", "500", "--phi-max", "0.14"];
    let springs = ["--stiffness", "500", "--phi-max", "0.14"];
    // (arguments, with --stiffness/--phi-max, what the message must name)
    let cases: Vec<(Vec<&str>, bool, &str)> = vec![
        (vec!["--energy", "2"], false, "--stiffness K with --phi-max P instead of --energy"),
        (vec![], false, "needs the springs"),
        (vec!["--springs", energy_file], false, "energies only"),
        (vec!["--direction", "0,0"], true, "must not be zero"),
        (vec!["--direction", "1,0,0"], true, "--direction has 3 components"),
        (vec!["--direction", "nan,1"], true, "finite"),
        (vec!["--directions", "0"], true, "--directions must be at least 1"),
        (vec!["--intervals", "0"], true, "--intervals"),
        (vec!["--intervals", "1"], true, "--intervals"),
        (vec!["--regularization", "-1"], true, "--regularization"),
        (vec!["--regularization", "nan"], true, "--regularization"),
        (vec!["--time-weight", "inf"], true, "--time-weight"),
        (vec!["--max-time", "0"], true, "--max-time"),
        (vec!["--max-time", "-2"], true, "--max-time"),
        (vec!["--max-iterations", "0"], true, "--max-iterations"),
        (vec!["--hypothesis", "h9"], true, "--hypothesis"),
        (vec!["--stiffness", "0", "--phi-max", "0.14"], false, "--stiffness"),
        (vec!["--stiffness", "500", "--phi-max", "-0.1"], false, "--phi-max"),
        (vec!["--plot", plot.as_str()], true, "--plot"),
        (vec!["--trajectory", trajectory.as_str()], true, "--trajectory"),
    ];
    for (extra, with_springs, needle) in cases {
        let mut args: Vec<&str> = base.to_vec();
        if with_springs {
            args.extend(springs);
        }
        args.extend(&extra);
        let out = run(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{extra:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{extra:?}: stdout {}", String::from_utf8_lossy(&out.stdout));
        assert_eq!(stderr.lines().count(), 1, "{extra:?}: {stderr}");
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
    }
    let out = run(&wrong_q);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(out.stdout.is_empty() && stderr.lines().count() == 1, "{stderr}");
}

/// `--deg` converts φmax of revolute joints only: on the prismatic x-y robot `--phi-max 0.05` stays
/// 5 cm, so U = ½ K φmax² = ½ · 100 · 0.05² = 0.125 J per joint (hand formula), with or without
/// `--deg`.
#[test]
fn deg_leaves_the_deflection_of_prismatic_joints_in_metres() {
    let (_dir, urdf) = robot_file(CARTESIAN);
    for deg in [false, true] {
        let mut args = vec!["max-vel", urdf.as_str(), "--q", "0,0", "--stiffness", "100", "--phi-max", "0.05", "--directions", "1"];
        if deg {
            args.push("--deg");
        }
        let json = run_json(&args);
        for energy in json["spring_energy"].as_array().expect("spring_energy") {
            let u = energy.as_f64().unwrap();
            assert!((u - 0.125).abs() < 1e-12, "deg = {deg}: U = {u} J, expected 0.125 J");
        }
    }
}

/// The paper's 3R with links of half a millimetre (lengths times L = 2⁻¹⁰, written to a URDF here),
/// springs of 500 L² Nm/rad.
fn millimetre_planar3r(dir: &std::path::Path) -> String {
    let text = std::fs::read_to_string(format!("{}/../../data/planar3r.urdf", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let small = text.replace("xyz=\"0.5 0 0\"", &format!("xyz=\"{} 0 0\"", 0.5 / 1024.0));
    let path = dir.join("planar3r_mm.urdf");
    std::fs::write(&path, small).unwrap();
    path.to_string_lossy().into_owned()
}

/// The millimetre 3R with the metre robot's weights (R = 0.1, ε = 10⁻³, SI): the control effort
/// outweighs its speeds of 5·10⁻³ m/s, and the weighted optimum is far slower than the rigid robot,
/// which the elastic robot can match. The report shows the solve as `below_rigid` without a speed,
/// keeps it out of the MAPE, and the command fails naming the two speeds. Reference: `esg max-vel`'s
/// TMP speed.
#[test]
fn a_speed_below_the_rigid_speed_is_reported_without_a_number() {
    let dir = tempfile::tempdir().unwrap();
    let robot = millimetre_planar3r(dir.path());
    let k = format!("{}", 500.0 / 1024f64.powi(2));
    let common = ["--q=110,-70,-70", "--deg", "--axes", "xy", "--direction", "1,0", "--sense", "strong"];
    let mut args = vec!["verify", robot.as_str(), "--stiffness", k.as_str(), "--phi-max", "8"];
    args.extend(common);
    let out = run(&[args.as_slice(), &["--format", "json"]].concat());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let v: Value = serde_json::from_slice(&out.stdout).expect("the report is written either way");
    let solve = &v["solves"]["strong"][0];
    assert_eq!(solve["status"], "below_rigid", "{solve}");
    assert!(solve["speed"].is_null() && solve["final_time"].is_null(), "{solve}");
    assert!(v["mape"]["strong"]["h2c"]["percent"].is_null(), "a withheld speed must not enter the MAPE");
    let mut rigid_args = vec!["max-vel", robot.as_str(), "--energy", "0", "--hypothesis", "tmp"];
    rigid_args.extend(common);
    let rigid = run_json(&rigid_args);
    let tmp = rigid["speeds"]["strong"]["tmp"][0].as_f64().expect("a TMP speed");
    assert_eq!(v["speeds"]["strong"]["tmp"][0].as_f64(), Some(tmp), "the rigid speed of the report is max-vel's");
    assert!(stderr.contains("below the rigid robot's TMP speed") && stderr.contains("strong sense"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
}

/// The millimetre 3R with the weights scaled as its speeds (ε and R times L): the same program as the
/// metre robot's in the scaled NLP's units, so its OC speed is L times the metre robot's (the
/// length symmetry of the dynamics, derived by hand in esg-core's `tests/ocp_units.rs`) and t_f
/// and the iterations are the same.
#[test]
fn a_millimetre_robot_with_scaled_weights_is_the_metre_robot_scaled() {
    let dir = tempfile::tempdir().unwrap();
    let small = millimetre_planar3r(dir.path());
    let metre = format!("{}/../../data/planar3r.urdf", env!("CARGO_MANIFEST_DIR"));
    let common = ["--q=110,-70,-70", "--deg", "--axes", "xy", "--direction", "1,0", "--sense", "strong", "--phi-max", "8"];
    let l = 1.0 / 1024.0;
    let (k, eps, r) = (format!("{}", 500.0 * l * l), format!("{}", 1e-3 * l), format!("{}", 0.1 * l));
    let mut args = vec!["verify", small.as_str(), "--stiffness", k.as_str(), "--time-weight", eps.as_str(), "--regularization", r.as_str()];
    args.extend(common);
    let v = run_json(&args);
    let mut args = vec!["verify", metre.as_str(), "--stiffness", "500"];
    args.extend(common);
    let reference = run_json(&args);
    let (a, b) = (&v["solves"]["strong"][0], &reference["solves"]["strong"][0]);
    let (speed, speed_ref) = (a["speed"].as_f64().expect("a speed"), b["speed"].as_f64().expect("a speed"));
    assert!((speed - l * speed_ref).abs() <= 1e-9 * l * speed_ref, "{speed} vs {} m/s", l * speed_ref);
    let (tf, tf_ref) = (a["final_time"].as_f64().unwrap(), b["final_time"].as_f64().unwrap());
    assert!((tf - tf_ref).abs() <= 1e-9 * tf_ref, "t_f {tf} vs {tf_ref} s");
    assert_eq!(a["iterations"], b["iterations"]);
}
