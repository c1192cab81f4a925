//! `esg polytope`: vertices and facets of the rigid velocity polytope.

use anyhow::{Context, Result};
use esg_core::{Hypothesis, Sense};
use serde_json::json;

use super::{analysis, load_robot};
use crate::args::{Format, OneSense, PolytopeArgs};

pub fn run(args: &PolytopeArgs) -> Result<()> {
    let robot = load_robot(&args.chain)?;
    let analysis = analysis(&robot, &args.state, None)?;
    let sense = match args.sense {
        OneSense::Weak => Sense::Weak,
        OneSense::Strong => Sense::Strong,
    };
    let polytope = analysis
        .velocity_set(Hypothesis::Tmp, sense)?
        .polytope()?
        .context("the rigid velocity set is always a polytope")?;
    let vertices = crate::output::ordered_vertices(&polytope.vertices);
    let h = &polytope.halfspaces;
    let rows = |m: &esg_core::geometry::Halfspaces| -> Vec<Vec<f64>> { m.normals.row_iter().map(|r| r.iter().copied().collect()).collect() };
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
            println!("{}", serde_json::to_string_pretty(&value)?);
        }
        Format::Csv => {
            let axes = analysis.axes().to_string();
            println!("kind,index,{},b", axes.chars().map(|c| format!("{c}")).collect::<Vec<_>>().join(","));
            for (i, v) in vertices.iter().enumerate() {
                println!("vertex,{i},{},", v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(","));
            }
            for (i, (a, b)) in rows(h).iter().zip(h.offsets.iter()).enumerate() {
                println!("halfspace,{i},{},{b}", a.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(","));
            }
            for (i, e) in equalities.iter().enumerate() {
                println!("equality,{i},{},0", e.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(","));
            }
        }
        Format::Table => {
            println!("TMP ({} sense) of {} at q = {:?} rad, axes {}", sense, robot.name(), analysis.q(), analysis.axes());
            println!("{} vertices [m/s]:", vertices.len());
            for v in &vertices {
                println!("  {}", crate::output::fmt_vector(v));
            }
            println!("{} facets a·v <= b (unit normals a):", h.offsets.len());
            for (a, b) in rows(h).iter().zip(h.offsets.iter()) {
                println!("  a = {}  b = {b:.6}", crate::output::fmt_vector(a));
            }
            if !equalities.is_empty() {
                println!("flat set: e·v = 0 for e in");
                for e in &equalities {
                    println!("  {}", crate::output::fmt_vector(e));
                }
            }
        }
    }
    Ok(())
}
