//! `esg polytope`: vertices and facets of the rigid velocity polytope.

use std::io::Write;

use anyhow::{Context, Result};
use esg_core::{Hypothesis, Sense};
use serde_json::json;

use super::{analysis, load_robot};
use crate::args::{Format, OneSense, PolytopeArgs};
use crate::output::{csv_writer, fmt_vector, write_json};

pub fn run(args: &PolytopeArgs, out: &mut dyn Write) -> Result<()> {
    let robot = load_robot(&args.chain)?;
    let analysis = analysis(&robot, &args.state, None)?;
    let sense = match args.sense {
        OneSense::Weak => Sense::Weak,
        OneSense::Strong => Sense::Strong,
    };
    let polytope = analysis.velocity_set(Hypothesis::Tmp, sense)?.polytope()?.context("the rigid velocity set is always a polytope")?;
    let vertices = crate::output::ordered_vertices(&polytope.vertices);
    let h = &polytope.halfspaces;
    let rows =
        |m: &esg_core::geometry::Halfspaces| -> Vec<Vec<f64>> { m.normals.row_iter().map(|r| r.iter().copied().collect()).collect() };
    let equalities: Vec<Vec<f64>> = h.equalities.row_iter().map(|r| r.iter().copied().collect()).collect();
    match args.format {
        Format::Json => {
            let value = json!({
                "robot": robot.name(),
                "joints": robot.joint_names(),
                "q": analysis.q(),
                "axes": analysis.axes().to_string(),
                "sense": sense.name(),
                "vertices": vertices,
                "halfspaces": { "A": rows(h), "b": h.offsets.as_slice(), "equalities": equalities },
            });
            write_json(out, &value)?;
        }
        Format::Csv => {
            // kind,index,<one column per task axis>,b — b is empty for vertices, 0 for equalities.
            let record = |kind: &str, index: usize, values: &[f64], b: String| -> Vec<String> {
                let mut row = vec![kind.to_owned(), index.to_string()];
                row.extend(values.iter().map(f64::to_string));
                row.push(b);
                row
            };
            let mut csv = csv_writer(out);
            let mut header = vec!["kind".to_owned(), "index".to_owned()];
            header.extend(analysis.axes().to_string().chars().map(String::from));
            header.push("b".to_owned());
            csv.write_record(&header)?;
            for (i, v) in vertices.iter().enumerate() {
                csv.write_record(record("vertex", i, v, String::new()))?;
            }
            for (i, (a, b)) in rows(h).iter().zip(h.offsets.iter()).enumerate() {
                csv.write_record(record("halfspace", i, a, b.to_string()))?;
            }
            for (i, e) in equalities.iter().enumerate() {
                csv.write_record(record("equality", i, e, "0".to_owned()))?;
            }
            csv.flush()?;
        }
        Format::Table => {
            writeln!(out, "TMP ({} sense) of {} at q = {:?} rad, axes {}", sense, robot.name(), analysis.q(), analysis.axes())?;
            writeln!(out, "{} vertices [m/s]:", vertices.len())?;
            for v in &vertices {
                writeln!(out, "  {}", fmt_vector(v))?;
            }
            writeln!(out, "{} facets a·v <= b (unit normals a):", h.offsets.len())?;
            for (a, b) in rows(h).iter().zip(h.offsets.iter()) {
                writeln!(out, "  a = {}  b = {b:.6}", fmt_vector(a))?;
            }
            if !equalities.is_empty() {
                writeln!(out, "flat set: e·v = 0 for e in")?;
                for e in &equalities {
                    writeln!(out, "  {}", fmt_vector(e))?;
                }
            }
        }
    }
    Ok(())
}
