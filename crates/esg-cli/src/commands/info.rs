//! `esg info`: the chain esg builds from a URDF.

use std::io::Write;

use anyhow::Result;
use serde_json::json;

use super::load_robot;
use crate::args::{Format, InfoArgs};
use crate::output::{csv_writer, write_json};

pub fn run(args: &InfoArgs, out: &mut dyn Write) -> Result<()> {
    let robot = load_robot(&args.chain)?;
    let joints: Vec<_> = robot
        .joints()
        .iter()
        .zip(robot.bodies())
        .map(|(j, b)| {
            json!({
                "name": j.name,
                "type": j.kind,
                "axis": [j.axis.x, j.axis.y, j.axis.z],
                "velocity_limit": j.velocity_limit,
                "position_limits": j.position_limits.map(|(lo, hi)| [lo, hi]),
                "body_links": b.links,
                "body_mass": b.inertia.mass,
            })
        })
        .collect();
    match args.format {
        Format::Json => {
            let value = json!({
                "robot": robot.name(),
                "base": robot.base_link(),
                "tcp": robot.tcp_link(),
                "tcp_offset": robot.tcp_offset(),
                "dof": robot.dof(),
                "moving_mass": robot.moving_mass(),
                "joints": joints,
            });
            write_json(out, &value)?;
        }
        Format::Csv => {
            let mut csv = csv_writer(out);
            csv.write_record([
                "joint",
                "type",
                "axis_x",
                "axis_y",
                "axis_z",
                "velocity_limit",
                "lower",
                "upper",
                "body_mass",
                "body_links",
            ])?;
            for (j, b) in robot.joints().iter().zip(robot.bodies()) {
                let (lo, hi) = j.position_limits.map_or((String::new(), String::new()), |(l, h)| (l.to_string(), h.to_string()));
                csv.write_record([
                    j.name.clone(),
                    j.kind.to_string(),
                    j.axis.x.to_string(),
                    j.axis.y.to_string(),
                    j.axis.z.to_string(),
                    j.velocity_limit.map_or(String::new(), |v| v.to_string()),
                    lo,
                    hi,
                    b.inertia.mass.to_string(),
                    b.links.join(" "),
                ])?;
            }
            csv.flush()?;
        }
        Format::Table => {
            writeln!(out, "robot  {}", robot.name())?;
            writeln!(
                out,
                "chain  {} -> {} ({} movable joints), TCP offset {:?} m",
                robot.base_link(),
                robot.tcp_link(),
                robot.dof(),
                robot.tcp_offset()
            )?;
            writeln!(out, "mass   {:.4} kg moved by the chain", robot.moving_mass())?;
            writeln!(out)?;
            writeln!(
                out,
                "{:<4} {:<20} {:<11} {:<26} {:>10} {:>22} {:>9}  body",
                "#", "joint", "type", "axis (joint frame)", "vel. limit", "position limits", "mass kg"
            )?;
            for (i, (j, b)) in robot.joints().iter().zip(robot.bodies()).enumerate() {
                let axis = format!("({:.3}, {:.3}, {:.3})", j.axis.x, j.axis.y, j.axis.z);
                let vel = j.velocity_limit.map_or("none".to_owned(), |v| format!("{v:.3}"));
                let pos = j.position_limits.map_or("none".to_owned(), |(lo, hi)| format!("[{lo:.3}, {hi:.3}]"));
                writeln!(
                    out,
                    "{:<4} {:<20} {:<11} {:<26} {:>10} {:>22} {:>9.4}  {}",
                    i + 1,
                    j.name,
                    j.kind,
                    axis,
                    vel,
                    pos,
                    b.inertia.mass,
                    b.links.join(", ")
                )?;
            }
        }
    }
    Ok(())
}
