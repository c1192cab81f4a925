//! `esg path-speed`: the maximum TCP speed along a joint-space path, waypoint by waypoint.

use std::io::Write;
use std::path::Path;

use anyhow::{bail, Context, Result};
use esg_core::{path_speed_limits, AnalysisOptions, Robot, Sense, TaskAxes, Waypoint, WaypointStatus};
use serde_json::{json, Map, Value};

use super::max_vel::requested_sets;
use super::{angle_scale, load_robot, springs};
use crate::args::{Format, PathSpeedArgs};
use crate::output::{csv_writer, fmt_vector, write_json};

pub fn run(args: &PathSpeedArgs, out: &mut dyn Write) -> Result<()> {
    let robot = load_robot(&args.chain)?;
    let springs = springs(&robot, &args.springs, args.deg)?;
    let (hypotheses, senses) = requested_sets(&args.hypothesis, args.sense, springs.is_some())?;
    let axes: TaskAxes = args.axes.parse().context("--axes")?;
    let path = read_path(&robot, &args.path, args.deg).with_context(|| format!("reading the path {}", args.path.display()))?;
    let options =
        AnalysisOptions::builder().motor_velocity_if(args.motor_velocity.as_deref()).springs_if(springs).axes(axes.clone()).build();
    let waypoints = path_speed_limits(&robot, &path, &options, &hypotheses, &senses)
        .with_context(|| format!("speed limits along {}", args.path.display()))?;
    match args.format {
        Format::Json => write_json(
            out,
            &json!({ "joints": robot.joint_names(), "axes": axes.to_string(), "waypoints": waypoints.iter().map(waypoint_json).collect::<Vec<_>>() }),
        ),
        Format::Csv => write_csv(out, &axes, &waypoints),
        Format::Table => write_table(out, &robot, &axes, &waypoints),
    }
}

/// The configurations of the CSV file, in SI units. A first row that does not parse as numbers is a
/// header of joint names, which may list the joints in any order.
fn read_path(robot: &Robot, file: &Path, deg: bool) -> Result<Vec<Vec<f64>>> {
    let mut reader = csv::ReaderBuilder::new().has_headers(false).flexible(true).trim(csv::Trim::All).from_path(file)?;
    let names = robot.joint_names();
    let mut columns: Option<Vec<usize>> = None;
    let mut rows = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("line {}", line + 1))?;
        if line == 0 && record.iter().any(|f| f.parse::<f64>().is_err()) {
            let order = names
                .iter()
                .map(|name| {
                    record.iter().position(|h| h == name).with_context(|| format!("line 1: the header has no column for joint '{name}'"))
                })
                .collect::<Result<Vec<_>>>()?;
            if record.len() != names.len() {
                bail!("line 1: the header has {} columns, the robot {} joints ({})", record.len(), names.len(), names.join(", "));
            }
            columns = Some(order);
            continue;
        }
        let values = record
            .iter()
            .map(|f| f.parse::<f64>().with_context(|| format!("line {}: '{f}' is not a number", line + 1)))
            .collect::<Result<Vec<f64>>>()?;
        let q: Vec<f64> = match &columns {
            Some(order) if values.len() == order.len() => order.iter().map(|&c| values[c]).collect(),
            _ => values,
        };
        let scale = angle_scale(deg);
        rows.push(
            q.iter()
                .enumerate()
                .map(|(i, &v)| if robot.joints().get(i).is_some_and(|j| !j.kind.is_rotational()) { v } else { v * scale })
                .collect(),
        );
    }
    Ok(rows)
}

fn waypoint_json(w: &Waypoint) -> Value {
    let mut speeds = Map::new();
    for (sense, sets) in &w.speeds {
        let per_set: Map<String, Value> = sets.iter().map(|(h, v)| (h.name().to_owned(), json!(v))).collect();
        speeds.insert(sense.name().to_owned(), Value::Object(per_set));
    }
    let status = match &w.status {
        WaypointStatus::Ok => "ok".to_owned(),
        other => other.to_string(),
    };
    json!({ "index": w.index, "q": w.q, "tangent": w.tangent, "status": status, "speeds": Value::Object(speeds) })
}

/// One row per (waypoint, sense, set); waypoints without speeds get one row with their status.
fn write_csv(out: &mut dyn Write, axes: &TaskAxes, waypoints: &[Waypoint]) -> Result<()> {
    let mut csv = csv_writer(out);
    let mut header = vec!["index".to_owned(), "status".to_owned()];
    header.extend(axes.to_string().chars().map(|c| format!("t{c}")));
    header.extend(["sense", "hypothesis", "speed"].map(String::from));
    csv.write_record(&header)?;
    for w in waypoints {
        let tangent: Vec<String> = match &w.tangent {
            Some(t) => t.iter().map(|x| x.to_string()).collect(),
            None => vec![String::new(); axes.dim()],
        };
        let mut row = |sense: &str, hypothesis: &str, speed: String| -> Result<()> {
            let mut record = vec![w.index.to_string(), w.status.to_string()];
            record.extend(tangent.iter().cloned());
            record.extend([sense.to_owned(), hypothesis.to_owned(), speed]);
            csv.write_record(&record)?;
            Ok(())
        };
        if w.speeds.is_empty() {
            row("", "", String::new())?;
        }
        for (sense, sets) in &w.speeds {
            for (h, v) in sets {
                row(sense.name(), h.name(), v.to_string())?;
            }
        }
    }
    csv.flush()?;
    Ok(())
}

fn write_table(out: &mut dyn Write, robot: &Robot, axes: &TaskAxes, waypoints: &[Waypoint]) -> Result<()> {
    writeln!(out, "{}: {} joints, TCP {}, {} waypoints, task axes {axes}", robot.name(), robot.dof(), robot.tcp_link(), waypoints.len())?;
    writeln!(out, "maximum TCP speed [m/s] along the path tangent (geometric method)")?;
    writeln!(out)?;
    let columns: Vec<(Sense, esg_core::Hypothesis)> = waypoints
        .iter()
        .find(|w| !w.speeds.is_empty())
        .map(|w| w.speeds.iter().flat_map(|(s, sets)| sets.iter().map(|(h, _)| (*s, *h))).collect())
        .unwrap_or_default();
    let mut header = format!("{:>5}  {:<24}", "#", "tangent");
    for (s, h) in &columns {
        header += &format!(" {:>17}", format!("{s} {h}"));
    }
    writeln!(out, "{header}")?;
    for w in waypoints {
        let mut line = format!("{:>5}  {:<24}", w.index, w.tangent.as_deref().map_or_else(|| "—".to_owned(), fmt_vector));
        if w.status == WaypointStatus::Ok {
            for (s, h) in &columns {
                line += &format!(" {:>17.6}", w.speed(*s, *h).unwrap_or(f64::NAN));
            }
        } else {
            line += &format!(" {}", w.status);
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
}
