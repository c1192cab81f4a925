//! The command line under hostile conditions (issue 6): closed pipes and full disks, failures that must
//! happen before anything is printed, one-line errors, CSV quoting, negative values, huge counts.
//! Every test runs the real `esg` binary.

use std::io::{BufRead, BufReader};
use std::process::{Command as StdCommand, Output, Stdio};

use assert_cmd::Command;
use serde_json::Value;

fn data(name: &str) -> String {
    format!("{}/../../data/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn esg() -> Command {
    Command::cargo_bin("esg").expect("the esg binary is built")
}

/// The binary as a plain process, for tests that need control over its standard streams.
fn esg_process(args: &[&str]) -> StdCommand {
    let mut command = StdCommand::new(env!("CARGO_BIN_EXE_esg"));
    command.args(args);
    command
}

/// `max-vel` on the paper's 3R robot (energy 2 J, task plane xy) with `extra` arguments.
fn planar(extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = ["max-vel", &data("planar3r.urdf"), "--q", "110,-70,-70", "--deg", "--energy", "2", "--axes", "xy"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

fn run(args: &[String]) -> Output {
    esg().args(args).output().expect("esg runs")
}

fn stderr_of(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Exit status 1, nothing on stdout, one line on stderr that starts with `error:` and contains
/// `message`, no panic.
fn assert_one_line_error(args: &[String], message: &str) -> String {
    let out = run(args);
    let stderr = stderr_of(&out);
    assert_eq!(out.status.code(), Some(1), "{args:?}: exit status {:?}, stderr: {stderr}", out.status);
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?} wrote to stdout: {}", String::from_utf8_lossy(&out.stdout));
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: error is not one line: {stderr}");
    assert!(stderr.starts_with("error: "), "{args:?}: {stderr}");
    assert!(stderr.contains(message), "{args:?}: expected '{message}' in: {stderr}");
    stderr
}

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}

// 1. Closed pipes and full disks.

/// The reader takes one line of a large CSV (several MB, far beyond a pipe buffer) and goes away:
/// esg must stop quietly with exit status 0, not panic with "failed printing to stdout".
#[test]
fn closed_pipe_after_one_line_ends_quietly() {
    let args = planar(&["--directions", "5000", "--format", "csv"]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let mut child = esg_process(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("esg starts");
    let mut first = String::new();
    BufReader::new(child.stdout.take().expect("piped stdout")).read_line(&mut first).expect("one line");
    assert_eq!(first, "sense,hypothesis,direction,ux,uy,speed\n");
    // The reader was dropped with the BufReader: the pipe is closed.
    let out = child.wait_with_output().expect("esg ends");
    let stderr = stderr_of(&out);
    assert!(!stderr.contains("panicked"), "panicked: {stderr}");
    assert!(stderr.is_empty(), "a closed pipe is not an error: {stderr}");
    assert_eq!(out.status.code(), Some(0), "stderr: {stderr}");
}

/// A pipe closed before esg writes anything (`esg info … | true`), for every subcommand and format.
#[test]
fn pipe_closed_before_any_output_ends_quietly() {
    let planar = data("planar3r.urdf");
    let cases: Vec<Vec<&str>> = vec![
        vec!["info", &planar],
        vec!["info", &planar, "--format", "json"],
        vec!["info", &planar, "--format", "csv"],
        vec!["polytope", &planar, "--q", "1,1,1", "--axes", "xy"],
        vec!["max-vel", &planar, "--q", "1,1,1", "--energy", "1", "--axes", "xy", "--format", "json", "--directions", "2000"],
    ];
    for args in cases {
        let mut child = esg_process(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("esg starts");
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("esg ends");
        let stderr = stderr_of(&out);
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
    }
}

/// `> /dev/full`: one line "error: writing to standard output: No space left on device", exit 1.
#[test]
fn full_disk_is_a_one_line_error() {
    if !std::path::Path::new("/dev/full").exists() {
        eprintln!("no /dev/full on this system; skipped");
        return;
    }
    let planar = data("planar3r.urdf");
    let cases: Vec<Vec<&str>> = vec![
        vec!["info", &planar],
        vec!["info", &planar, "--format", "csv"],
        vec!["polytope", &planar, "--q", "1,1,1", "--format", "json"],
        vec!["max-vel", &planar, "--q", "1,1,1", "--energy", "1", "--axes", "xy", "--directions", "3"],
        vec!["max-vel", &planar, "--q", "1,1,1", "--energy", "1", "--axes", "xy", "--format", "csv", "--directions", "3000"],
    ];
    for args in cases {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").expect("/dev/full opens");
        let out = esg_process(&args).stdout(full).output().expect("esg runs");
        let stderr = stderr_of(&out);
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.starts_with("error: writing to standard output: No space left on device"), "{args:?}: {stderr}");
    }
}

// 2. --plot problems are found before anything is computed or printed.

#[test]
fn plot_to_a_missing_directory_fails_before_printing() {
    assert_one_line_error(&planar(&["--directions", "4", "--plot", "/nonexistent-dir/x.svg"]), "/nonexistent-dir does not exist");
}

#[test]
fn plot_to_a_directory_fails_before_printing() {
    let dir = tempfile::tempdir().unwrap();
    assert_one_line_error(&planar(&["--directions", "4", "--plot", dir.path().to_str().unwrap()]), "cannot create");
}

#[test]
fn plot_with_three_task_axes_fails_before_printing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sets.svg");
    let args = strings(&[
        "max-vel",
        &data("arm7.urdf"),
        "--q",
        "0,0.5,0,-1,0,1,0",
        "--energy",
        "1",
        "--directions",
        "4",
        "--plot",
        path.to_str().unwrap(),
    ]);
    assert_one_line_error(&args, "two task axes");
    assert!(!path.exists(), "no file is left behind");
}

/// A failure after the plot file was opened (here: the direction has the wrong length) leaves no new
/// file behind and keeps an existing one.
#[test]
fn failed_run_leaves_the_plot_path_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sets.svg");
    assert_one_line_error(&planar(&["--direction", "1,0,0", "--plot", path.to_str().unwrap()]), "--direction has 3 components");
    assert!(!path.exists());
    std::fs::write(&path, "old").unwrap();
    assert_one_line_error(&planar(&["--direction", "1,0,0", "--plot", path.to_str().unwrap()]), "--direction has 3 components");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
    // And a successful run replaces it.
    esg().args(planar(&["--directions", "4", "--plot", path.to_str().unwrap()])).assert().success();
    assert!(std::fs::read_to_string(&path).unwrap().starts_with("<svg"));
}

// 3. A request in which no set is defined.

#[test]
fn h2c_simple_in_the_weak_sense_is_an_error() {
    assert_one_line_error(&planar(&["--hypothesis", "h2c-simple", "--sense", "weak"]), "h2c-simple is defined in the strong sense only");
    // With a set that is defined, the undefined pair is skipped as before.
    let out = run(&planar(&["--hypothesis", "tmp,h2c-simple", "--sense", "weak", "--directions", "2", "--format", "json"]));
    assert!(out.status.success(), "{}", stderr_of(&out));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["speeds"]["weak"].as_object().unwrap().keys().collect::<Vec<_>>(), ["tmp"]);
}

// 4. Spring files: one line with the file, the line and the key.

#[test]
fn bad_spring_files_give_one_line_with_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("malformed.toml", "energy = [1.0,\nstiffness = 'x\n", "line 2"),
        ("unknown_key.toml", "energy = 2.0\nenergie = 1.0\n", "line 2: unknown field `energie`"),
        (
            "wrong_type.toml",
            "# the spring data\nstiffness = 500.0\nphi_max = \"eight\"\n",
            "line 3: `phi_max` must be a number or an array of numbers, not a string",
        ),
        (
            "wrong_item.toml",
            "energy = [1.0, true, 2.0]\n",
            "line 1: `energy` must be a number or an array of numbers, not an array with a boolean",
        ),
        ("table.toml", "[energy]\nvalue = 1\n", "line 1: `energy` must be a number or an array of numbers, not a table"),
        ("duplicate.toml", "energy = 1\nenergy = 2\n", "line 2"),
    ];
    for (name, text, message) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let args = strings(&["max-vel", &data("planar3r.urdf"), "--q", "1,1,1", "--axes", "xy", "--springs", path.to_str().unwrap()]);
        let stderr = assert_one_line_error(&args, message);
        assert!(stderr.contains(&format!("spring file {}", path.display())), "{name}: {stderr}");
    }
}

// 5. Argument-parser errors keep clap's convention.

#[test]
fn argument_parser_errors_exit_with_status_2() {
    let planar = data("planar3r.urdf");
    for args in [
        vec!["info", &planar, "--bogus"],
        vec!["frobnicate"],
        vec!["max-vel", &planar],
        vec!["max-vel", &planar, "--q", "1,1,1", "--format", "xml"],
        vec!["max-vel", &planar, "--q", "1,1,1", "--directions", "many"],
    ] {
        let out = esg().args(&args).output().unwrap();
        let stderr = stderr_of(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.starts_with("error: "), "{args:?}: {stderr}");
        assert!(stderr.contains("Usage") || stderr.contains("--help"), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty());
    }
}

// 6. CSV quoting.

/// A one-joint URDF whose moving link and joint are both named `a,b"c`.
const AWKWARD_URDF: &str = r#"<robot name="awkward">
  <link name="base"/>
  <link name="a,b&quot;c">
    <inertial><mass value="1.5"/><origin xyz="0.5 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="a,b&quot;c" type="revolute">
    <parent link="base"/><child link="a,b&quot;c"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="2" effort="10"/>
  </joint>
</robot>"#;

fn parse_csv(bytes: &[u8]) -> (csv::StringRecord, Vec<csv::StringRecord>) {
    let mut reader = csv::Reader::from_reader(bytes);
    let header = reader.headers().expect("a header").clone();
    // The reader refuses rows whose length differs from the header's.
    let rows = reader.records().collect::<Result<Vec<_>, _>>().expect("well-formed CSV");
    (header, rows)
}

#[test]
fn info_csv_quotes_awkward_names() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("awkward.urdf");
    std::fs::write(&urdf, AWKWARD_URDF).unwrap();
    let out = esg().args(["info", urdf.to_str().unwrap(), "--format", "csv"]).output().unwrap();
    assert!(out.status.success(), "{}", stderr_of(&out));
    let (header, rows) = parse_csv(&out.stdout);
    assert_eq!(header.len(), 10);
    assert_eq!(&header[0], "joint");
    assert_eq!(&header[9], "body_links");
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0].len(), 10);
    assert_eq!(&rows[0][0], "a,b\"c");
    assert_eq!(&rows[0][9], "a,b\"c");
    assert_eq!(&rows[0][5], "2");
    assert_eq!(&rows[0][8], "1.5");
}

#[test]
fn max_vel_and_polytope_csv_parse_back() {
    let out = run(&planar(&["--directions", "3", "--format", "csv"]));
    assert!(out.status.success(), "{}", stderr_of(&out));
    let (header, rows) = parse_csv(&out.stdout);
    assert_eq!(header.iter().collect::<Vec<_>>(), ["sense", "hypothesis", "direction", "ux", "uy", "speed"]);
    assert_eq!(rows.len(), (6 + 7) * 3);
    assert!(rows.iter().all(|r| r[5].parse::<f64>().is_ok_and(|s| s.is_finite() && s >= 0.0)));
    let out = esg()
        .args(["polytope", &data("planar3r.urdf"), "--q", "110,-70,-70", "--deg", "--axes", "xy", "--format", "csv"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr_of(&out));
    let (header, rows) = parse_csv(&out.stdout);
    assert_eq!(header.iter().collect::<Vec<_>>(), ["kind", "index", "x", "y", "b"]);
    assert_eq!(rows.iter().filter(|r| &r[0] == "vertex").count(), 6);
    assert_eq!(rows.iter().filter(|r| &r[0] == "halfspace").count(), 6);
}

// 7. Values with a leading minus sign.

fn assert_not_a_parser_error(args: &[String], out: &Output) {
    let stderr = stderr_of(out);
    assert!(!stderr.contains("unexpected argument"), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
}

fn json_ok(args: &[String]) -> Value {
    let out = run(args);
    assert_not_a_parser_error(args, &out);
    assert!(out.status.success(), "{args:?}: {}", stderr_of(&out));
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

#[test]
fn negative_q() {
    let args = strings(&[
        "max-vel",
        &data("planar3r.urdf"),
        "--q",
        "-110,70,70",
        "--deg",
        "--energy",
        "2",
        "--axes",
        "xy",
        "--directions",
        "4",
        "--format",
        "json",
    ]);
    let v = json_ok(&args);
    assert!((v["q"][0].as_f64().unwrap() + 110f64.to_radians()).abs() < 1e-12);
    let args = strings(&["polytope", &data("planar3r.urdf"), "--q", "-1.5,0.5,0.5", "--axes", "xy", "--format", "json"]);
    assert_eq!(json_ok(&args)["q"][0].as_f64(), Some(-1.5));
}

#[test]
fn negative_direction() {
    let v = json_ok(&planar(&["--direction", "-1,0", "--format", "json"]));
    assert_eq!(v["directions"], serde_json::json!([[-1.0, 0.0]]));
    let v = json_ok(&planar(&["--direction", "-3,-4", "--format", "json"]));
    assert!((v["directions"][0][0].as_f64().unwrap() + 0.6).abs() < 1e-12);
}

#[test]
fn negative_tcp_offset() {
    let v = json_ok(&strings(&["info", &data("planar3r.urdf"), "--tcp-offset", "-0.1,0,-0.25", "--format", "json"]));
    assert_eq!(v["tcp_offset"], serde_json::json!([-0.1, 0.0, -0.25]));
    let args = strings(&[
        "max-vel",
        &data("planar3r.urdf"),
        "--q",
        "1,1,1",
        "--tcp-offset",
        "-0.1,0,0",
        "--hypothesis",
        "tmp",
        "--axes",
        "xy",
        "--directions",
        "2",
        "--format",
        "json",
    ]);
    json_ok(&args);
}

/// Negative limits and spring data reach the checks of esg-core: a clear one-line error, exit 1.
fn assert_refused(args: Vec<String>, message: &str) {
    let out = run(&args);
    assert_not_a_parser_error(&args, &out);
    assert_one_line_error(&args, message);
}

#[test]
fn negative_motor_velocity() {
    let base = ["max-vel", &data("planar3r.urdf"), "--q", "1,1,1", "--hypothesis", "tmp", "--axes", "xy"];
    let mut args = strings(&base);
    args.extend(strings(&["--motor-velocity", "-2"]));
    assert_refused(args, "must be positive");
    let mut args = strings(&base);
    args.extend(strings(&["--motor-velocity", "-2,1,1"]));
    assert_refused(args, "must be positive");
}

#[test]
fn negative_energy() {
    let base = ["max-vel", &data("planar3r.urdf"), "--q", "1,1,1", "--axes", "xy"];
    for value in ["-2", "-1,2,2", "-0.5e1"] {
        let mut args = strings(&base);
        args.extend(strings(&["--energy", value]));
        assert_refused(args, "non-negative");
    }
}

#[test]
fn negative_stiffness() {
    let base = ["max-vel", &data("planar3r.urdf"), "--q", "1,1,1", "--axes", "xy", "--deg"];
    for value in ["-500", "-500,500,500"] {
        let mut args = strings(&base);
        args.extend(strings(&["--stiffness", value, "--phi-max", "8"]));
        assert_refused(args, "stiffness must be non-negative");
    }
}

#[test]
fn negative_phi_max() {
    let base = ["max-vel", &data("planar3r.urdf"), "--q", "1,1,1", "--axes", "xy", "--deg"];
    for value in ["-8", "-8,8,8"] {
        let mut args = strings(&base);
        args.extend(strings(&["--stiffness", "500", "--phi-max", value]));
        assert_refused(args, "deflection must be non-negative");
    }
}

/// A negative count is an invalid value of `--directions` (a parser error naming the option, exit 2),
/// not an "unexpected argument".
#[test]
fn negative_directions() {
    let args = planar(&["--directions", "-5"]);
    let out = run(&args);
    assert_not_a_parser_error(&args, &out);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr_of(&out).contains("invalid value '-5' for '--directions <N>'"), "{}", stderr_of(&out));
}

// 8. Counts of directions out of range.

#[test]
fn direction_counts_out_of_range() {
    for count in ["18446744073709551615", "100000000", "1000001", "0"] {
        let stderr = assert_one_line_error(&planar(&["--directions", count]), "--directions must be at least 1 and at most 1000000");
        assert!(stderr.contains(&format!("got {count}")), "{stderr}");
    }
    // The limit itself is allowed (checked here with the cheap rigid set only).
    let out = esg()
        .args([
            "max-vel",
            &data("planar3r.urdf"),
            "--q",
            "1,1,1",
            "--axes",
            "xy",
            "--hypothesis",
            "tmp",
            "--sense",
            "weak",
            "--directions",
            "1000000",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr_of(&out));
}
