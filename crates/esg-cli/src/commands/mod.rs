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

/// One value for every joint, or one per joint.
#[derive(Debug, serde::Deserialize)]
#[serde(untagged)]
enum PerJoint {
    One(f64),
    Each(Vec<f64>),
}

impl PerJoint {
    fn values(&self) -> Vec<f64> {
        match self {
            PerJoint::One(v) => vec![*v],
            PerJoint::Each(v) => v.clone(),
        }
    }
}

/// The `--springs` file.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SpringFile {
    energy: Option<PerJoint>,
    stiffness: Option<PerJoint>,
    phi_max: Option<PerJoint>,
    phi_max_deg: Option<PerJoint>,
}

fn springs_from_file(robot: &Robot, path: &std::path::Path) -> Result<ElasticJoints> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading spring file {}", path.display()))?;
    let file: SpringFile = toml::from_str(&text).with_context(|| format!("parsing spring file {}", path.display()))?;
    let phi = match (&file.phi_max, &file.phi_max_deg) {
        (Some(p), None) => Some(p.values()),
        (None, Some(p)) => Some(p.values().iter().map(|d| d.to_radians()).collect()),
        (None, None) => None,
        (Some(_), Some(_)) => anyhow::bail!("spring file {}: give phi_max or phi_max_deg, not both", path.display()),
    };
    let springs = match (&file.energy, &file.stiffness, phi) {
        (Some(u), None, None) => ElasticJoints::from_energy(robot, &u.values()),
        (None, Some(k), Some(phi)) => ElasticJoints::from_stiffness(robot, &k.values(), &phi),
        _ => anyhow::bail!("spring file {}: give either energy, or stiffness with phi_max", path.display()),
    };
    springs.with_context(|| format!("spring file {}", path.display()))
}

fn springs(robot: &Robot, springs: &SpringArgs, deg: bool) -> Result<Option<ElasticJoints>> {
    if let Some(path) = &springs.springs {
        return springs_from_file(robot, path).map(Some);
    }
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
