//! Fuzz-style property test of the command line's number parsing: random strings for every numeric
//! option of `esg max-vel` — floats formatted in many ways, signs, exponents, `nan`, `inf`, empty
//! items, spaces, huge exponents, flags and garbage — run through the real binary.
//!
//! Whatever the input, the process must not panic, must exit with 0 (result), 1 (refused input) or 2
//! (argument-parser error), and a result must hold only finite, non-negative speeds.
//!
//! Each case spawns a process, so the default is brief (48 cases); `ESG_FUZZ_CASES=2000 cargo test -p
//! esg-cli --test fuzz_numbers` runs longer.

use std::process::Command;

use proptest::prelude::*;
use serde_json::Value;

fn planar3r() -> String {
    format!("{}/../../data/planar3r.urdf", env!("CARGO_MANIFEST_DIR"))
}

fn cases() -> u32 {
    std::env::var("ESG_FUZZ_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(48)
}

/// Strings that are numbers, almost numbers, or something else that may turn up in a number's place.
const ODD_ITEMS: &[&str] = &[
    "nan",
    "NaN",
    "-nan",
    "+NaN",
    "inf",
    "-inf",
    "+inf",
    "infinity",
    "-Infinity",
    "INF",
    "1e400",
    "-1e400",
    "1e-400",
    "1e308",
    "-1.7976931348623157e308",
    "4.9e-324",
    "",
    " ",
    "--",
    "-",
    "+",
    "-+1",
    "+-1",
    "1e",
    "e5",
    ".",
    "-.5",
    "5.",
    "0x10",
    "0x1p3",
    "1_000",
    "1.2.3",
    "abc",
    "--help",
    "--version",
    "--deg",
    "-h",
    "-V",
    "−1",
    "１",
    "1;2",
    " 1 ",
    "\t2",
    "1 2",
    "0",
    "-0",
    "+0",
    "1e+2",
    "1E-2",
    "00012",
    "-000.5e-0",
];

/// A number of `range` written one of several valid ways (plain, rounded, exponent, explicit sign).
fn number(range: std::ops::Range<f64>) -> impl Strategy<Value = String> {
    (range, 0..6u8).prop_map(|(x, style)| match style {
        0 => format!("{x}"),
        1 => format!("{x:.2}"),
        2 => format!("{x:e}"),
        3 => format!("{x:E}"),
        4 => format!("{x:+}"),
        _ => format!("{x:.0}"),
    })
}

/// Any item: a valid number, any float (NaN, infinities, subnormals, 1e308) formatted one of several
/// ways — some of them invalid —, or an odd string.
fn item() -> impl Strategy<Value = String> {
    let any_float = (any::<f64>(), 0..6u8).prop_map(|(x, style)| match style {
        0 => format!("{x}"),
        1 => format!("{x:e}"),
        2 => format!("{x:+}"),
        3 => format!(" {x} "),
        4 => format!("{x:?}"),
        _ => format!("{x}e400"),
    });
    prop_oneof![2 => number(-10.0..10.0), 2 => any_float, 2 => prop::sample::select(ODD_ITEMS).prop_map(str::to_owned)]
}

/// A finite float of any magnitude and sign (subnormals, 1e308), for the range checks of esg-core.
fn extreme() -> impl Strategy<Value = String> {
    use prop::num::f64::{NEGATIVE, NORMAL, POSITIVE, SUBNORMAL, ZERO};
    (POSITIVE | NEGATIVE | NORMAL | SUBNORMAL | ZERO).prop_map(|x| format!("{x:e}"))
}

/// A value of an option: mostly `count` valid numbers of `range` (or one, which per-joint options
/// repeat for every joint), sometimes `count` finite numbers of any magnitude, else 0 to 4 items of
/// anything; separated by commas.
fn value(range: std::ops::Range<f64>, count: usize) -> impl Strategy<Value = String> {
    prop_oneof![
        4 => prop::collection::vec(number(range.clone()), count),
        1 => prop::collection::vec(number(range), 1),
        1 => prop::collection::vec(extreme(), count),
        2 => prop::collection::vec(item(), 0..=4),
    ]
    .prop_map(|items| items.join(","))
}

/// The spring data given on the command line.
#[derive(Clone, Debug)]
enum Springs {
    None,
    Energy(String),
    StiffnessPhi(String, String),
}

fn springs() -> impl Strategy<Value = Springs> {
    prop_oneof![
        1 => Just(Springs::None),
        3 => value(0.0..10.0, 3).prop_map(Springs::Energy),
        2 => (value(0.0..1000.0, 3), value(0.0..20.0, 3)).prop_map(|(k, p)| Springs::StiffnessPhi(k, p)),
    ]
}

/// The arguments of one run of `esg max-vel data/planar3r.urdf … --format json`.
#[derive(Clone, Debug)]
struct Case {
    q: String,
    deg: bool,
    springs: Springs,
    motor_velocity: Option<String>,
    tcp_offset: Option<String>,
    /// Two components for the task plane xy; without it, `--directions 2`.
    direction: Option<String>,
}

impl Case {
    fn args(&self) -> Vec<String> {
        let mut args =
            vec!["max-vel".to_owned(), planar3r(), "--axes".to_owned(), "xy".to_owned(), "--format".to_owned(), "json".to_owned()];
        let mut option = |name: &str, value: &str| args.extend([format!("--{name}"), value.to_owned()]);
        option("q", &self.q);
        match &self.springs {
            Springs::None => {}
            Springs::Energy(u) => option("energy", u),
            Springs::StiffnessPhi(k, p) => {
                option("stiffness", k);
                option("phi-max", p);
            }
        }
        if let Some(v) = &self.motor_velocity {
            option("motor-velocity", v);
        }
        if let Some(t) = &self.tcp_offset {
            option("tcp-offset", t);
        }
        match &self.direction {
            Some(u) => option("direction", u),
            None => option("directions", "2"),
        }
        if self.deg {
            args.push("--deg".to_owned());
        }
        args
    }
}

fn case() -> impl Strategy<Value = Case> {
    (
        value(-200.0..200.0, 3),
        any::<bool>(),
        springs(),
        prop::option::of(value(0.01..10.0, 3)),
        prop::option::weighted(0.3, value(-1.0..1.0, 3)),
        prop::option::of(value(-1.0..1.0, 2)),
    )
        .prop_map(|(q, deg, springs, motor_velocity, tcp_offset, direction)| Case {
            q,
            deg,
            springs,
            motor_velocity,
            tcp_offset,
            direction,
        })
}

/// Every speed of a successful run: a finite, non-negative number, one per direction.
fn check_speeds(json: &Value, directions: usize) -> Result<(), String> {
    let senses = json["speeds"].as_object().ok_or("no speeds object")?;
    for (sense, sets) in senses {
        for (set, values) in sets.as_object().ok_or("speeds of a sense are not an object")? {
            let values = values.as_array().ok_or("speeds of a set are not an array")?;
            if values.len() != directions {
                return Err(format!("{sense} {set}: {} speeds for {directions} directions", values.len()));
            }
            for v in values {
                match v.as_f64() {
                    Some(s) if s.is_finite() && s >= 0.0 => {}
                    _ => return Err(format!("{sense} {set}: speed {v} is not a finite non-negative number")),
                }
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn numeric_options_never_panic(case in case()) {
        let args = case.args();
        let out = Command::new(env!("CARGO_BIN_EXE_esg")).args(&args).output().expect("esg runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        prop_assert!(!stderr.contains("panicked"), "{:?} panicked: {}", args, stderr);
        let code = out.status.code();
        prop_assert!(matches!(code, Some(0..=2)), "{:?}: exit status {:?}: {}", args, out.status, stderr);
        if code == Some(0) {
            let json: Value = serde_json::from_slice(&out.stdout).map_err(|e| TestCaseError::fail(format!("{args:?}: stdout is not JSON ({e})")))?;
            let directions = if case.direction.is_some() { 1 } else { 2 };
            check_speeds(&json, directions).map_err(|e| TestCaseError::fail(format!("{args:?}: {e}")))?;
        } else {
            prop_assert!(out.stdout.is_empty(), "{:?} failed but wrote to stdout", args);
            prop_assert!(stderr.starts_with("error: "), "{:?}: {}", args, stderr);
        }
    }
}
