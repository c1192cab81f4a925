//! Table, JSON and CSV renderings, written to any [`Write`] (standard output in practice).

use std::io::Write;

use anyhow::Result;
use esg_core::{Method, SpeedTable, VelocityAnalysis};
use nalgebra::DMatrix;
use serde_json::{json, Map, Value};

/// Up to this many directions the table lists every speed; beyond, min / mean / max.
const LIST_LIMIT: usize = 8;

/// `(  1.00000,  -2.50000)`: fixed width, five decimals.
pub fn fmt_vector(v: &[f64]) -> String {
    format!("({})", v.iter().map(|x| format!("{x:>9.5}")).collect::<Vec<_>>().join(", "))
}

/// A number for a table: `decimals` fixed decimals from 1e-4 to 1e9 (`4.472136`), scientific
/// notation with as many outside (`1.000000e300`, not 301 digits; `2.500000e-7`, not `0.000000`);
/// `None` decimals: Rust's shortest round-trip form (`500`, `0.25`; `1e300`). Zero, NaN and ±inf
/// as Rust prints them.
pub fn fmt_number(x: f64, decimals: Option<usize>) -> String {
    let plain = x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&x.abs());
    match (plain, decimals) {
        (true, Some(d)) => format!("{x:.d$}"),
        (true, None) => format!("{x}"),
        (false, Some(d)) => format!("{x:.d$e}"),
        (false, None) => format!("{x:e}"),
    }
}

/// Vertices as rows; in 2-D ordered counter-clockwise so that they draw the polygon.
pub fn ordered_vertices(vertices: &DMatrix<f64>) -> Vec<Vec<f64>> {
    let mut rows: Vec<Vec<f64>> = vertices.column_iter().map(|c| c.iter().copied().collect()).collect();
    if vertices.nrows() == 2 {
        rows.sort_by(|a, b| a[1].atan2(a[0]).total_cmp(&b[1].atan2(b[0])));
    }
    rows
}

/// The `"speeds"` block of `max-vel` and `verify`: `{"weak": {"tmp": [...], ...}, "strong": {...}}`,
/// one speed per direction in m/s.
pub fn speeds_block(table: &SpeedTable) -> Value {
    let mut speeds = Map::new();
    for (sense, sets) in &table.speeds {
        let mut per_set = Map::new();
        for (h, values) in sets {
            per_set.insert(h.name().to_owned(), json!(values));
        }
        speeds.insert(sense.name().to_owned(), Value::Object(per_set));
    }
    Value::Object(speeds)
}

/// The `--format json` document of `max-vel` (keys as documented in the README).
pub fn speeds_json(analysis: &VelocityAnalysis, table: &SpeedTable, method: Method) -> Value {
    let mut doc = robot_fields(analysis);
    doc.insert("spring_energy".into(), json!(analysis.elastic().map(|e| e.energy().to_vec())));
    doc.insert("method".into(), json!(method.name()));
    doc.insert("directions".into(), json!(table.directions));
    doc.insert("speeds".into(), speeds_block(table));
    Value::Object(doc)
}

/// The first keys of a JSON report: `robot`, `tcp`, `joints`, `q` (radians), `axes`, `motor_velocity`.
pub fn robot_fields(analysis: &VelocityAnalysis) -> Map<String, Value> {
    let robot = analysis.robot();
    let mut doc = Map::new();
    doc.insert("robot".into(), json!(robot.name()));
    doc.insert("tcp".into(), json!(robot.tcp_link()));
    doc.insert("joints".into(), json!(robot.joint_names()));
    doc.insert("q".into(), json!(analysis.q()));
    doc.insert("axes".into(), json!(analysis.axes().to_string()));
    doc.insert("motor_velocity".into(), json!(analysis.motor_limits()));
    doc
}

/// One CSV row per (sense, set, direction): `sense,hypothesis,direction,u<axis>…,speed`.
pub fn write_speeds_csv(out: &mut dyn Write, analysis: &VelocityAnalysis, table: &SpeedTable) -> Result<()> {
    let mut csv = csv_writer(out);
    let axes = analysis.axes().to_string();
    let mut header = vec!["sense".to_owned(), "hypothesis".to_owned(), "direction".to_owned()];
    header.extend(axes.chars().map(|c| format!("u{c}")));
    header.push("speed".to_owned());
    csv.write_record(&header)?;
    for (sense, sets) in &table.speeds {
        for (h, values) in sets {
            for (k, (u, s)) in table.directions.iter().zip(values).enumerate() {
                let mut row = vec![sense.name().to_owned(), h.name().to_owned(), k.to_string()];
                row.extend(u.iter().map(f64::to_string));
                row.push(s.to_string());
                csv.write_record(&row)?;
            }
        }
    }
    csv.flush()?;
    Ok(())
}

/// A CSV writer onto `out`: fields quoted where needed (RFC 4180: commas, quotes, line breaks), `\n`
/// line ends. The caller must `flush` it to see write errors (dropping it flushes too, but silently).
pub fn csv_writer(out: &mut dyn Write) -> csv::Writer<&mut dyn Write> {
    csv::Writer::from_writer(out)
}

/// Pretty JSON and a final newline.
pub fn write_json(out: &mut dyn Write, value: &Value) -> Result<()> {
    serde_json::to_writer_pretty(&mut *out, value)?;
    writeln!(out)?;
    Ok(())
}

/// The first lines of a human-readable report: robot, joints, TCP, configuration (degrees), task
/// axes, and the motor velocity limits.
pub fn write_robot_header(out: &mut dyn Write, analysis: &VelocityAnalysis) -> Result<()> {
    let robot = analysis.robot();
    let q_deg: Vec<String> = analysis.q().iter().map(|q| format!("{:.2}", q.to_degrees())).collect();
    writeln!(
        out,
        "{}: {} joints, TCP {}, q = [{}] deg, task axes {}",
        robot.name(),
        robot.dof(),
        robot.tcp_link(),
        q_deg.join(", "),
        analysis.axes()
    )?;
    writeln!(out, "motor limits [rad/s]: {:?}", analysis.motor_limits())?;
    Ok(())
}

/// The human-readable table: every speed up to [`LIST_LIMIT`] directions, else min / mean / max per set.
pub fn write_speeds_table(out: &mut dyn Write, analysis: &VelocityAnalysis, table: &SpeedTable, method: Method) -> Result<()> {
    write_robot_header(out, analysis)?;
    if let Some(e) = analysis.elastic() {
        writeln!(out, "spring energy [J]:    {:?} (total {:.4} J)", e.energy(), e.total_energy())?;
    }
    let n = table.directions.len();
    writeln!(out, "maximum TCP speed [m/s] along {n} direction{} ({} method)", if n == 1 { "" } else { "s" }, method.name())?;
    writeln!(out)?;
    if n <= LIST_LIMIT {
        write!(out, "{:<7} {:<11}", "sense", "set")?;
        for u in &table.directions {
            let label = u.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(",");
            write!(out, " {:>14}", format!("u=({label})"))?;
        }
        writeln!(out)?;
        for (sense, sets) in &table.speeds {
            for (h, values) in sets {
                write!(out, "{:<7} {:<11}", sense.name(), h.name())?;
                for s in values {
                    write!(out, " {s:>14.6}")?;
                }
                writeln!(out)?;
            }
        }
    } else {
        writeln!(out, "{:<7} {:<11} {:>10} {:>10} {:>10}   fastest direction", "sense", "set", "min", "mean", "max")?;
        for (sense, sets) in &table.speeds {
            for (h, values) in sets {
                let (imax, max) =
                    values.iter().copied().enumerate().fold((0, f64::NEG_INFINITY), |acc, (i, v)| if v > acc.1 { (i, v) } else { acc });
                let min = values.iter().copied().fold(f64::INFINITY, f64::min);
                let mean = values.iter().sum::<f64>() / values.len() as f64;
                let u = table.directions[imax].iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(", ");
                writeln!(out, "{:<7} {:<11} {min:>10.5} {mean:>10.5} {max:>10.5}   ({u})", sense.name(), h.name())?;
            }
        }
    }
    Ok(())
}
