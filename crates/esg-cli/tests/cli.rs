//! Tests that run the real `esg` binary.

use assert_cmd::Command;
use predicates::prelude::*;
use serde_json::Value;

fn data(name: &str) -> String {
    format!("{}/../../data/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn esg() -> Command {
    Command::cargo_bin("esg").expect("the esg binary is built")
}

fn json_of(args: &[&str]) -> Value {
    let out = esg().args(args).arg("--format").arg("json").output().expect("esg runs");
    assert!(out.status.success(), "esg {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn planar(extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = ["max-vel", &data("planar3r.urdf"), "--q", "110,-70,-70", "--deg", "--energy", "2", "--axes", "xy"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

#[test]
fn every_subcommand_has_help() {
    for sub in [vec!["--help"], vec!["info", "--help"], vec!["max-vel", "--help"], vec!["polytope", "--help"], vec!["path-speed", "--help"]]
    {
        esg().args(&sub).assert().success().stdout(predicate::str::contains("Usage"));
    }
}

/// The JSON has the documented keys, one speed per direction per set and the 2-D circle directions;
/// the weak tmp speeds equal the radial function of the hexagon computed here by hand from the 3R
/// Jacobian: edge normals perpendicular to the generators, support values from the 8 box-corner images.
#[test]
fn max_vel_json_shape_and_rigid_speed_from_box_corners() {
    let args = planar(&["--directions", "12"]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let v = json_of(&args);
    assert_eq!(v["joints"], serde_json::json!(["joint1", "joint2", "joint3"]));
    assert_eq!(v["axes"], "xy");
    let q: Vec<f64> = v["q"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!((q[0] - 110f64.to_radians()).abs() < 1e-12);
    let dirs = v["directions"].as_array().unwrap();
    assert_eq!(dirs.len(), 12);
    for (k, u) in dirs.iter().enumerate() {
        let a = 2.0 * std::f64::consts::PI * k as f64 / 12.0;
        assert!((u[0].as_f64().unwrap() - a.cos()).abs() < 1e-12 && (u[1].as_f64().unwrap() - a.sin()).abs() < 1e-12);
    }
    let weak = v["speeds"]["weak"].as_object().unwrap();
    let strong = v["speeds"]["strong"].as_object().unwrap();
    assert_eq!(weak.keys().collect::<Vec<_>>(), ["tmp", "h1a", "h1b", "h2a", "h2b", "h2c"]);
    assert_eq!(strong.keys().collect::<Vec<_>>(), ["tmp", "h1a", "h1b", "h2a", "h2b", "h2c", "h2c-simple"]);
    for set in weak.values().chain(strong.values()) {
        assert_eq!(set.as_array().unwrap().len(), 12);
    }
    // Independent reference: the 3R Jacobian by hand and the polygon of the 8 box-corner images.
    let (q1, q12, q123) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
    let jx = [-0.5 * (q1.sin() + q12.sin() + q123.sin()), -0.5 * (q12.sin() + q123.sin()), -0.5 * q123.sin()];
    let jy = [0.5 * (q1.cos() + q12.cos() + q123.cos()), 0.5 * (q12.cos() + q123.cos()), 0.5 * q123.cos()];
    let corners: Vec<(f64, f64)> = (0..8)
        .map(|m| {
            let s: Vec<f64> = (0..3).map(|i| if m & (1 << i) != 0 { 2.0 } else { -2.0 }).collect();
            ((0..3).map(|i| jx[i] * s[i]).sum(), (0..3).map(|i| jy[i] * s[i]).sum())
        })
        .collect();
    for (u, speed) in dirs.iter().zip(weak["tmp"].as_array().unwrap()) {
        let (ux, uy) = (u[0].as_f64().unwrap(), u[1].as_f64().unwrap());
        // ρ(u) = min over support lines: for a centrally symmetric polygon, ρ(u) = min_d h(d)/(d·u) over
        // edge normals d; the edge normals are perpendicular to the generators.
        let mut rho = f64::INFINITY;
        for i in 0..3 {
            let d = (-jy[i], jx[i]);
            for sign in [1.0, -1.0] {
                let d = (d.0 * sign, d.1 * sign);
                let du = d.0 * ux + d.1 * uy;
                if du > 1e-12 {
                    let h = corners.iter().map(|c| c.0 * d.0 + c.1 * d.1).fold(f64::NEG_INFINITY, f64::max);
                    rho = rho.min(h / du);
                }
            }
        }
        assert!((speed.as_f64().unwrap() - rho).abs() < 1e-9 * rho.max(1.0), "u = ({ux}, {uy}): esg {speed} vs {rho}");
    }
}

#[test]
fn geometric_and_exact_methods_agree_through_the_cli() {
    let geo = planar(&["--directions", "6"]);
    let exact = planar(&["--directions", "6", "--method", "exact"]);
    let g = json_of(&geo.iter().map(String::as_str).collect::<Vec<_>>());
    let e = json_of(&exact.iter().map(String::as_str).collect::<Vec<_>>());
    for sense in ["weak", "strong"] {
        for (name, values) in g["speeds"][sense].as_object().unwrap() {
            for (a, b) in values.as_array().unwrap().iter().zip(e["speeds"][sense][name].as_array().unwrap()) {
                let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
                assert!((a - b).abs() <= 1e-6 * b.abs().max(1e-3), "{sense} {name}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn table_csv_and_single_direction() {
    let args = planar(&["--direction", "0,1", "--hypothesis", "tmp,h2c", "--sense", "weak"]);
    esg()
        .args(&args)
        .assert()
        .success()
        .stdout(predicate::str::contains("weak    tmp").and(predicate::str::contains("h2c")).and(predicate::str::contains("h1a").not()));
    let args = planar(&["--directions", "4", "--format", "csv"]);
    let out = esg().args(&args).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("sense,hypothesis,direction,ux,uy,speed"));
    // 6 weak sets and 7 strong sets, 4 directions each.
    assert_eq!(lines.count(), (6 + 7) * 4);
}

#[test]
fn stiffness_and_deflection_give_the_same_speeds_as_the_energy() {
    // U = ½ K φ² with K = 500 Nm/rad and φ = 8° — the paper's setup; compare with --energy of that value.
    let energy = (0.5 * 500.0 * 8f64.to_radians().powi(2)).to_string();
    let common = ["max-vel", &data("planar3r.urdf"), "--q", "110,-70,-70", "--deg", "--axes", "xy", "--directions", "5"].map(String::from);
    let mut by_energy = common.to_vec();
    by_energy.extend(["--energy".to_owned(), energy]);
    let mut by_stiffness_args = common.to_vec();
    by_stiffness_args.extend(["--stiffness", "500", "--phi-max", "8"].map(String::from));
    let a = json_of(&by_energy.iter().map(String::as_str).collect::<Vec<_>>());
    let b = json_of(&by_stiffness_args.iter().map(String::as_str).collect::<Vec<_>>());
    let h2c_a = a["speeds"]["weak"]["h2c"].as_array().unwrap();
    let h2c_b = b["speeds"]["weak"]["h2c"].as_array().unwrap();
    for (x, y) in h2c_a.iter().zip(h2c_b) {
        assert!((x.as_f64().unwrap() - y.as_f64().unwrap()).abs() < 1e-9);
    }
}

#[test]
fn spring_file_gives_the_same_speeds_as_the_flags() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("springs.toml");
    std::fs::write(&file, "stiffness = 500.0\nphi_max_deg = [8.0, 8.0, 8.0]\n").unwrap();
    let common = ["max-vel", &data("planar3r.urdf"), "--q", "110,-70,-70", "--deg", "--axes", "xy", "--directions", "5"].map(String::from);
    let mut from_file = common.to_vec();
    from_file.extend(["--springs".to_owned(), file.to_str().unwrap().to_owned()]);
    let mut from_flags = common.to_vec();
    from_flags.extend(["--stiffness", "500", "--phi-max", "8"].map(String::from));
    let a = json_of(&from_file.iter().map(String::as_str).collect::<Vec<_>>());
    let b = json_of(&from_flags.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(a["speeds"], b["speeds"]);
    std::fs::write(&file, "energy = 2.0\nstiffness = 1.0\n").unwrap();
    let mut bad = common.to_vec();
    bad.extend(["--springs".to_owned(), file.to_str().unwrap().to_owned()]);
    esg().args(&bad).assert().failure().stderr(predicate::str::contains("either energy, or stiffness"));
}

#[test]
fn plot_writes_an_svg_with_one_curve_per_set() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sets.svg");
    let args = planar(&["--directions", "4", "--plot", path.to_str().unwrap()]);
    esg().args(&args).assert().success();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.starts_with("<svg"));
    // 6 weak + 7 strong curves, each a polyline (legend samples are polylines too).
    assert!(svg.matches("<polyline").count() >= 13, "{} polylines", svg.matches("<polyline").count());
    let args = ["max-vel", &data("arm7.urdf"), "--q", "0,0.5,0,-1,0,1,0", "--energy", "1", "--plot", path.to_str().unwrap()];
    esg().args(args).assert().failure().stderr(predicate::str::contains("two task axes"));
}

#[test]
fn info_and_polytope() {
    esg()
        .args(["info", &data("arm7.urdf")])
        .assert()
        .success()
        .stdout(predicate::str::contains("joint7").and(predicate::str::contains("7 movable joints")));
    let info = json_of(&["info", &data("planar3r.urdf")]);
    assert_eq!(info["dof"], 3);
    assert!((info["moving_mass"].as_f64().unwrap() - 6.0).abs() < 1e-12);
    let poly = json_of(&["polytope", &data("planar3r.urdf"), "--q", "110,-70,-70", "--deg", "--axes", "xy"]);
    let vertices = poly["vertices"].as_array().unwrap();
    assert_eq!(vertices.len(), 6, "a 3R planar TMP is a hexagon");
    let a = poly["halfspaces"]["A"].as_array().unwrap();
    let b = poly["halfspaces"]["b"].as_array().unwrap();
    for v in vertices {
        let active = a.iter().zip(b).filter(|(row, b)| {
            let dot: f64 =
                row.as_array().unwrap().iter().zip(v.as_array().unwrap()).map(|(x, y)| x.as_f64().unwrap() * y.as_f64().unwrap()).sum();
            assert!(dot <= b.as_f64().unwrap() + 1e-9);
            (dot - b.as_f64().unwrap()).abs() < 1e-9
        });
        assert_eq!(active.count(), 2, "each hexagon vertex lies on two edges");
    }
}

/// Bad input: a clear one-line error on stderr and a non-zero exit, never a panic.
#[test]
fn bad_input_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let malformed = dir.path().join("bad.urdf");
    std::fs::write(&malformed, "<robot name='x'><link name='a'></robot>").unwrap();
    let no_limit = dir.path().join("nolimit.urdf");
    std::fs::write(
        &no_limit,
        r#"<robot name="r"><link name="a"/><link name="b"><inertial><mass value="1"/><origin xyz="1 0 0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
        <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"#,
    )
    .unwrap();
    let planar = data("planar3r.urdf");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["max-vel", "/nonexistent.urdf", "--q", "0", "--hypothesis", "tmp"], "cannot read URDF"),
        (vec!["max-vel", malformed.to_str().unwrap(), "--q", "0", "--hypothesis", "tmp"], "malformed URDF"),
        (vec!["max-vel", &planar, "--q", "0,0", "--hypothesis", "tmp"], "expected 3 values, got 2"),
        (vec!["max-vel", &planar, "--q", "0,NaN,0", "--hypothesis", "tmp"], "must be finite"),
        (vec!["max-vel", &planar, "--q", "0,1,0", "--tcp", "hand", "--hypothesis", "tmp"], "unknown link 'hand'"),
        (vec!["max-vel", &planar, "--q", "0,1,0", "--base", "link2", "--tcp", "link1", "--hypothesis", "tmp"], "not a descendant"),
        (vec!["max-vel", &planar, "--q", "0,1,0", "--base", "link3", "--hypothesis", "tmp"], "no movable joint"),
        (vec!["max-vel", &planar, "--q", "0,1,0", "--axes", "xy", "--direction", "0,0", "--hypothesis", "tmp"], "zero length"),
        (vec!["max-vel", &planar, "--q", "0,1,0", "--axes", "xw", "--hypothesis", "tmp"], "invalid task axes"),
        (vec!["max-vel", &planar, "--q", "0,1,0", "--hypothesis", "h3"], "unknown hypothesis"),
        (vec!["max-vel", &planar, "--q", "0,1,0", "--hypothesis", "h2c"], "needs spring data"),
        (vec!["max-vel", &planar, "--q", "0,1,0", "--energy", "-1"], "non-negative"),
        (vec!["max-vel", &planar, "--q", "0,1,0", "--motor-velocity", "1,2", "--hypothesis", "tmp"], "expected 3 values, got 2"),
        (vec!["max-vel", &planar, "--q", "0,1,0", "--motor-velocity", "0", "--hypothesis", "tmp"], "must be positive"),
        (vec!["max-vel", no_limit.to_str().unwrap(), "--q", "0", "--hypothesis", "tmp"], "no velocity limit"),
        (vec!["max-vel", &planar, "--q", "0,1,0", "--directions", "0", "--hypothesis", "tmp"], "at least 1"),
        (vec!["polytope", &planar, "--q", "0,1,0", "--axes", "xy", "--tcp-offset", "1,2"], "three values"),
    ];
    for (args, message) in cases {
        let out = esg().args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} should fail");
        assert!(stderr.contains(message), "{args:?}: expected '{message}' in: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: error is not one line: {stderr}");
    }
    // The missing velocity limit can be overridden.
    esg()
        .args(["max-vel", no_limit.to_str().unwrap(), "--q", "0", "--hypothesis", "tmp", "--motor-velocity", "2", "--axes", "xy"])
        .assert()
        .success();
}

#[test]
fn singular_configuration_gives_finite_speeds() {
    let v = json_of(&["max-vel", &data("planar3r.urdf"), "--q", "0,0,0", "--energy", "2", "--axes", "xy", "--directions", "8"]);
    for sense in ["weak", "strong"] {
        for (name, values) in v["speeds"][sense].as_object().unwrap() {
            for s in values.as_array().unwrap() {
                let s = s.as_f64().unwrap_or(f64::NAN);
                assert!(s.is_finite() && s >= 0.0, "{sense} {name}: {s}");
            }
        }
    }
    // Stretched along x: the rigid arm cannot move its tip along x at all.
    assert!(v["speeds"]["weak"]["tmp"][0].as_f64().unwrap().abs() < 1e-9);
}
