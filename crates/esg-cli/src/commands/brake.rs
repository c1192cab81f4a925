//! `esg brake`: near-time-optimal braking of an elastic-joint robot (paper 001 Sec. IV), simulated on
//! the full dynamics, beside the same robot with its motors held still.

use std::io::Write;

use anyhow::{bail, Context, Result};
use esg_core::control::{proportional_damping, simulate_braking, simulate_holding, BrakingOutcome, SimulationSettings};
use esg_core::{ElasticJoints, Robot};
use serde_json::json;

use super::{angle_scale, joint_values_si, load_robot};
use crate::args::{BrakeArgs, Format};
use crate::joint_plot::render_braking;
use crate::output::{csv_writer, fmt_vector, write_json};
use crate::plot::PlotFile;

/// One value for every joint, or one per joint (the CLI needs the per-joint vector before esg-core
/// sees it: for the damping ratio's mapping and the plot's limits).
fn per_joint(what: &str, values: &[f64], n: usize) -> Result<Vec<f64>> {
    match values.len() {
        1 => Ok(vec![values[0]; n]),
        len if len == n => Ok(values.to_vec()),
        len => bail!("{what}: expected one value or {n} (one per joint), got {len}"),
    }
}

pub fn run(args: &BrakeArgs, out: &mut dyn Write) -> Result<()> {
    let robot = load_robot(&args.chain)?;
    let n = robot.dof();
    // Open the trajectory file first: a path that cannot be written fails before any output.
    let mut trajectory_file = match &args.trajectory {
        Some(path) => {
            Some((path, std::fs::File::create(path).with_context(|| format!("--trajectory {}: cannot create the file", path.display()))?))
        }
        None => None,
    };
    let mut plot = args.plot.as_deref().map(PlotFile::open).transpose()?;
    let q = joint_values_si(&robot, &args.q, args.deg);
    let qd = joint_values_si(&robot, &args.qd, args.deg);
    let theta = args.theta.as_deref().map_or_else(|| q.clone(), |t| joint_values_si(&robot, t, args.deg));
    let limits = robot.motor_velocity_limits(args.motor_velocity.as_deref()).context("--motor-velocity")?;
    let stiffness = per_joint("--stiffness", &args.stiffness, n)?;
    let phi_max: Vec<f64> = per_joint("--phi-max", &args.phi_max, n)?.iter().map(|p| p * angle_scale(args.deg)).collect();
    let springs = ElasticJoints::from_stiffness(&robot, &stiffness, &phi_max).context("--stiffness/--phi-max")?;
    let springs = match (&args.damping, args.damping_ratio) {
        (Some(d), _) => springs.with_damping(&robot, &per_joint("--damping", d, n)?).context("--damping")?,
        (None, Some(zeta)) => {
            let damping = proportional_damping(&robot, &q, &stiffness, zeta).context("--damping-ratio")?;
            springs.with_damping(&robot, &damping).context("--damping-ratio")?
        }
        (None, None) => springs,
    };
    let settings = SimulationSettings { dt: args.dt, max_time: args.max_time, ..SimulationSettings::default() };
    let braking = simulate_braking(&robot, &springs, &limits, &q, &qd, &theta, &settings).context("braking")?;
    let holding = simulate_holding(&robot, &springs, &q, &qd, &theta, &SimulationSettings { record_trajectory: false, ..settings })
        .context("holding the motors")?;
    if let Some(file) = plot.as_mut() {
        let names: Vec<String> = robot.joints().iter().map(|j| j.name.clone()).collect();
        file.write(&render_braking(&names, &braking, &phi_max, &limits)?)?;
    }
    if let Some((path, file)) = trajectory_file.as_mut() {
        write_trajectory(file, &robot, &braking).with_context(|| format!("writing {}", path.display()))?;
    }
    match args.format {
        Format::Json => write_json(
            out,
            &json!({
                "robot": robot.name(),
                "joints": robot.joints().iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
                "status": braking.status.as_str(),
                "braking_time": braking.braking_time,
                "holding_time": holding.braking_time,
                "holding_status": holding.status.as_str(),
                "max_deflection": braking.max_deflection,
                "max_deflection_ratio": braking.max_deflection_ratio,
                "max_motor_velocity": braking.max_motor_velocity,
                "max_motor_velocity_ratio": braking.max_motor_velocity_ratio,
                "damping": springs.damping(),
                "dt": settings.dt,
                "max_time": settings.max_time,
            }),
        ),
        Format::Table => {
            let time = |t: Option<f64>| t.map_or_else(|| format!("not stopped within {} s", settings.max_time), |t| format!("{t:.4} s"));
            writeln!(out, "{}: {} joints, braking from q = {} with qd = {}", robot.name(), n, fmt_vector(&q), fmt_vector(&qd))?;
            writeln!(out, "braking controller   {} ({})", time(braking.braking_time), braking.status.as_str())?;
            writeln!(out, "motors held still    {} ({})", time(holding.braking_time), holding.status.as_str())?;
            writeln!(
                out,
                "max deflection       {:.6} rad ({:.1} % of phi_max)",
                braking.max_deflection,
                100.0 * braking.max_deflection_ratio
            )?;
            writeln!(
                out,
                "max motor velocity   {:.6} rad/s ({:.1} % of the limit)",
                braking.max_motor_velocity,
                100.0 * braking.max_motor_velocity_ratio
            )?;
            Ok(())
        }
        Format::Csv => bail!("esg brake writes table or json; the trajectory as CSV with --trajectory"),
    }
}

fn write_trajectory(file: &mut std::fs::File, robot: &Robot, outcome: &BrakingOutcome) -> Result<()> {
    let mut csv = csv_writer(file);
    let names: Vec<&str> = robot.joints().iter().map(|j| j.name.as_str()).collect();
    let mut header = vec!["t".to_owned()];
    for prefix in ["q", "qd", "theta", "theta_dot"] {
        header.extend(names.iter().map(|j| format!("{prefix}_{j}")));
    }
    csv.write_record(&header)?;
    for s in &outcome.trajectory {
        let row: Vec<String> = std::iter::once(s.t)
            .chain(s.q.iter().chain(&s.qd).chain(&s.theta).chain(&s.theta_dot).copied())
            .map(|v| v.to_string())
            .collect();
        csv.write_record(&row)?;
    }
    csv.flush()?;
    Ok(())
}
