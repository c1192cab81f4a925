//! `esg joint`: the 1-DOF visco-elastic joint of paper 001 — maximum speeds, cases, design region, and
//! the reachability and brakability of a state with their minimum times.

use std::io::Write;

use anyhow::{bail, Context, Result};
use esg_core::joint::{JointDamping, MaxSpeedBound, ViscoElasticJoint};
use serde_json::{json, Value};

use super::angle_scale;
use crate::args::{Format, JointArgs};
use crate::joint_plot::{render_design_chart, render_phase_plane};
use crate::output::{fmt_number, write_json};
use crate::plot::PlotFile;

pub fn run(args: &JointArgs, out: &mut dyn Write) -> Result<()> {
    // Plot files are opened first, so that a path that cannot be written fails before any output.
    let mut plot = args.plot.as_deref().map(PlotFile::open).transpose()?;
    let mut plot_design = args.plot_design.as_deref().map(PlotFile::open).transpose()?;
    let scale = angle_scale(args.deg);
    let damping = match (args.damping_ratio, args.damping) {
        (_, Some(dj)) => JointDamping::Coefficient(dj),
        (Some(d), None) => JointDamping::Ratio(d),
        (None, None) => JointDamping::Ratio(0.0),
    };
    let joint = ViscoElasticJoint::new(args.inertia, args.stiffness, damping, args.phi_max * scale, args.motor_velocity)
        .context("the joint's parameters")?;
    let state = match args.state.as_deref() {
        None => None,
        Some(&[qd, phi]) => {
            if !(qd.is_finite() && phi.is_finite()) {
                bail!("--state must be finite, got {qd},{phi}");
            }
            Some([qd, phi * scale])
        }
        Some(other) => bail!("--state needs two values QD,PHI, got {}", other.len()),
    };
    if args.format == Format::Csv {
        bail!("esg joint writes table or json, not csv");
    }
    if let Some(file) = plot.as_mut() {
        file.write(&render_phase_plane(&joint, state, args.deg)?)?;
    }
    if let Some(file) = plot_design.as_mut() {
        file.write(&render_design_chart(&joint)?)?;
    }
    match args.format {
        Format::Json => write_json(out, &report_json(&joint, state)),
        _ => write_table(out, &joint, state, args.deg),
    }
}

fn bound_name(bound: MaxSpeedBound) -> &'static str {
    match bound {
        MaxSpeedBound::LimitCycle => "limit_cycle",
        MaxSpeedBound::Deflection => "deflection",
    }
}

/// The JSON report (field names as in the README).
fn report_json(joint: &ViscoElasticJoint, state: Option<[f64; 2]>) -> Value {
    let max = joint.max_speed();
    let mut value = json!({
        "inertia": joint.inertia(),
        "stiffness": joint.stiffness(),
        "damping_ratio": joint.damping_ratio(),
        "damping": joint.damping_coefficient(),
        "phi_max": joint.phi_max(),
        "motor_velocity": joint.u_max(),
        "omega": joint.omega(),
        "omega_d": joint.omega_d(),
        "sqrt_esl": joint.sqrt_esl(),
        "max_speed": max.speed,
        "max_speed_bound": bound_name(max.bound),
        "max_speed_limit_cycle": joint.max_speed_limit_cycle(),
        "max_speed_deflection": joint.max_speed_deflection_bounded(),
        "deflection_at_max_speed": joint.deflection_at_max_speed(),
        "reaching_case": joint.reaching_case().as_str(),
        "braking_case": joint.braking_case().as_str(),
        "region": joint.design_region().as_str(),
        "reachable_subset_of_brakable": joint.reachable_subset_of_brakable(),
    });
    if let Some(x) = state {
        let reachable = joint.is_reachable(x);
        let brakable = joint.is_brakable(x);
        value["state"] = json!({ "qd": x[0], "phi": x[1] });
        value["reach"] = json!({ "reachable": reachable, "min_time": if reachable { joint.min_time_to_reach(x) } else { None } });
        value["brake"] = json!({ "brakable": brakable, "min_time": if brakable { joint.min_time_to_brake(x) } else { None } });
    }
    value
}

fn write_table(out: &mut dyn Write, joint: &ViscoElasticJoint, state: Option<[f64; 2]>, deg: bool) -> Result<()> {
    let (angle, unit) = if deg { (joint.phi_max().to_degrees(), "deg") } else { (joint.phi_max(), "rad") };
    writeln!(
        out,
        "joint  M = {} kg m², K = {} Nm/rad, D = {:.6} (D_J = {} Nms/rad), phi_max = {} {unit}, u_max = {} rad/s",
        fmt_number(joint.inertia(), None),
        fmt_number(joint.stiffness(), None),
        joint.damping_ratio(),
        fmt_number(joint.damping_coefficient(), Some(6)),
        fmt_number(angle, None),
        fmt_number(joint.u_max(), None)
    )?;
    let six = |x: f64| fmt_number(x, Some(6));
    writeln!(
        out,
        "omega = {} rad/s, omega_d = {} rad/s, sqrt(e_SL) = {}",
        six(joint.omega()),
        six(joint.omega_d()),
        six(joint.sqrt_esl())
    )?;
    let max = joint.max_speed();
    let limit_cycle = joint.max_speed_limit_cycle().map_or("none (D = 0)".to_owned(), |v| format!("{} rad/s", six(v)));
    writeln!(out, "max speed              {} rad/s (binding: {})", six(max.speed), bound_name(max.bound).replace('_', " "))?;
    writeln!(out, "  limit cycle (19)     {limit_cycle}")?;
    writeln!(out, "  deflection (22)      {} rad/s", six(joint.max_speed_deflection_bounded()))?;
    let at_max = joint.deflection_at_max_speed();
    writeln!(out, "deflection at max (24) {} {unit}", six(if deg { at_max.to_degrees() } else { at_max }))?;
    writeln!(out, "reaching case          {}", joint.reaching_case())?;
    writeln!(out, "braking case           {}", joint.braking_case())?;
    writeln!(out, "design region          {} ({})", joint.design_region(), joint.design_region().describe())?;
    if let Some(x) = state {
        let phi = if deg { x[1].to_degrees() } else { x[1] };
        let time = |t: Option<f64>| t.map_or("-".to_owned(), |t| format!("{} s", six(t)));
        let reachable = joint.is_reachable(x);
        let brakable = joint.is_brakable(x);
        writeln!(out, "state  qd = {} rad/s, phi = {} {unit}", fmt_number(x[0], None), fmt_number(phi, None))?;
        let reach = if reachable { format!("yes, minimum time {}", time(joint.min_time_to_reach(x))) } else { "no".to_owned() };
        let brake = if brakable { format!("yes, minimum time {}", time(joint.min_time_to_brake(x))) } else { "no".to_owned() };
        writeln!(out, "  reachable from rest  {reach}")?;
        writeln!(out, "  brakable to rest     {brake}")?;
    }
    Ok(())
}
