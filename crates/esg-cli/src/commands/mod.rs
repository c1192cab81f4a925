//! The subcommands, and what they share: loading the robot and evaluating it at a configuration.

mod info;
mod max_vel;
mod polytope;

use anyhow::{Context, Result};
use esg_core::{ChainOptions, ElasticJoints, Robot, TaskAxes, VelocityAnalysis};

use crate::args::{ChainArgs, Cli, Command, SpringArgs, StateArgs};

/// Runs one subcommand, printing its result on standard output.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Info(args) => info::run(&args),
        Command::MaxVel(args) => max_vel::run(&args),
        Command::Polytope(args) => polytope::run(&args),
    }
}

fn load_robot(chain: &ChainArgs) -> Result<Robot> {
    let tcp_offset = match chain.tcp_offset.as_deref() {
        None => None,
        Some(&[x, y, z]) => Some([x, y, z]),
        Some(other) => anyhow::bail!("--tcp-offset needs three values x,y,z, got {}", other.len()),
    };
    let options = ChainOptions { base: chain.base.clone(), tcp: chain.tcp.clone(), tcp_offset };
    Robot::from_urdf_file(&chain.robot, &options).with_context(|| format!("loading robot {}", chain.robot.display()))
}

fn angle_scale(deg: bool) -> f64 {
    if deg {
        std::f64::consts::PI / 180.0
    } else {
        1.0
    }
}

/// Joint positions in SI units: degrees converted for rotational joints only.
fn configuration(robot: &Robot, state: &StateArgs) -> Vec<f64> {
    let scale = angle_scale(state.deg);
    state
        .q
        .iter()
        .enumerate()
        .map(|(i, &q)| match robot.joints().get(i) {
            Some(j) if !j.kind.is_rotational() => q,
            _ => q * scale,
        })
        .collect()
}

fn springs(robot: &Robot, springs: &SpringArgs, deg: bool) -> Result<Option<ElasticJoints>> {
    Ok(match (&springs.energy, &springs.stiffness, &springs.phi_max) {
        (Some(energy), _, _) => Some(ElasticJoints::from_energy(robot, energy).context("--energy")?),
        (None, Some(k), Some(phi)) => {
            let scale = angle_scale(deg);
            let phi: Vec<f64> = phi.iter().map(|p| p * scale).collect();
            Some(ElasticJoints::from_stiffness(robot, k, &phi).context("--stiffness/--phi-max")?)
        }
        _ => None,
    })
}

fn analysis<'r>(robot: &'r Robot, state: &StateArgs, springs: Option<ElasticJoints>) -> Result<VelocityAnalysis<'r>> {
    let axes: TaskAxes = state.axes.parse().context("--axes")?;
    let q = configuration(robot, state);
    VelocityAnalysis::new(robot, &q, state.motor_velocity.as_deref(), springs, axes)
        .with_context(|| format!("evaluating {} at q = {:?}", robot.name(), q))
}
