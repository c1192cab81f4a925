//! `esg path-speed` through the real binary: each waypoint's speeds equal `esg max-vel --direction
//! <tangent>` at that waypoint (a second run of the binary, the documented way to get one speed); a
//! header row may reorder the joints; a bad row is one error naming its line.

use assert_cmd::Command;
use serde_json::Value;

fn data(name: &str) -> String {
    format!("{}/../../data/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn esg() -> Command {
    Command::cargo_bin("esg").expect("the esg binary is built")
}

fn run_json(args: &[String]) -> Value {
    let out = esg().args(args).args(["--format", "json"]).output().expect("esg runs");
    assert!(out.status.success(), "esg {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// A joint-space line of arm7 (radians), 6 rows, as CSV with the columns in reversed order under a header.
fn reversed_path_csv() -> (String, Vec<Vec<f64>>) {
    let rows: Vec<Vec<f64>> = (0..6)
        .map(|k| {
            let t = k as f64 / 5.0;
            vec![0.3 + 0.2 * t, -0.6 + 0.1 * t, 0.2, 0.9 - 0.3 * t, -0.4, 1.2 + 0.1 * t, 0.5]
        })
        .collect();
    let mut text = String::from("joint7,joint6,joint5,joint4,joint3,joint2,joint1\n");
    for q in &rows {
        let reversed: Vec<String> = q.iter().rev().map(|x| x.to_string()).collect();
        text += &(reversed.join(",") + "\n");
    }
    (text, rows)
}

#[test]
fn path_speeds_equal_max_vel_along_the_tangent() {
    let dir = tempfile::tempdir().unwrap();
    let (text, rows) = reversed_path_csv();
    let path = write(&dir, "path.csv", &text);
    let springs = ["--stiffness", "500", "--phi-max", "0.14"].map(String::from);
    let mut args: Vec<String> = ["path-speed", &data("arm7.urdf"), "--path", &path, "--hypothesis", "tmp,h2c"].map(String::from).to_vec();
    args.extend(springs.iter().cloned());
    let doc = run_json(&args);
    let waypoints = doc["waypoints"].as_array().unwrap();
    assert_eq!(waypoints.len(), rows.len());
    for (w, q) in waypoints.iter().zip(&rows) {
        assert_eq!(w["status"], "ok");
        let q_json: Vec<f64> = w["q"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert_eq!(&q_json, q, "the header reordered the columns back");
        let tangent: Vec<String> = w["tangent"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap().to_string()).collect();
        let q_arg: Vec<String> = q.iter().map(|x| x.to_string()).collect();
        let mut one: Vec<String> =
            ["max-vel", &data("arm7.urdf"), "--q", &q_arg.join(","), "--direction", &tangent.join(","), "--hypothesis", "tmp,h2c"]
                .map(String::from)
                .to_vec();
        one.extend(springs.iter().cloned());
        let reference = run_json(&one);
        for sense in ["weak", "strong"] {
            for h in ["tmp", "h2c"] {
                let got = w["speeds"][sense][h].as_f64().unwrap();
                let expected = reference["speeds"][sense][h][0].as_f64().unwrap();
                assert!((got - expected).abs() <= 1e-9 * expected, "waypoint {}: {sense} {h} {got} vs max-vel {expected}", w["index"]);
            }
        }
    }
}

#[test]
fn bad_rows_and_files_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text, needle) in [
        ("short.csv", "0,0,0,0,0,0,0\n0.1,0.2,0.3\n", "path row 1"),
        ("nan.csv", "0,0,0,0,0,0,0\nNaN,0,0,0,0,0,0\n", "path row 1"),
        ("text.csv", "0,0,0,0,0,0,0\n0,zero,0,0,0,0,0\n", "line 2"),
        ("header.csv", "a,b,c,d,e,f,g\n0,0,0,0,0,0,0\n", "joint 'joint1'"),
    ] {
        let path = write(&dir, name, text);
        let out = esg().args(["path-speed", &data("arm7.urdf"), "--path", &path, "--hypothesis", "tmp"]).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {stderr}");
        assert!(out.stdout.is_empty(), "{name}: stdout must stay empty");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{name}: {stderr}");
        assert!(stderr.contains(needle) && stderr.contains(name), "{name}: {stderr}");
    }
    let out = esg().args(["path-speed", &data("arm7.urdf"), "--path", "/nonexistent/path.csv", "--hypothesis", "tmp"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
}
