//! `esg max-vel`: maximum TCP speed along directions for every velocity set.

use anyhow::{bail, Context, Result};
use esg_core::{directions, max_speeds, Hypothesis, Method, Sense};

use super::{analysis, load_robot, springs};
use crate::args::{Format, MaxVelArgs, MethodArg, SenseArg};

/// Directions used for the curves of `--plot`.
const PLOT_DIRECTIONS: usize = 720;

pub fn run(args: &MaxVelArgs) -> Result<()> {
    let robot = load_robot(&args.chain)?;
    let springs = springs(&robot, &args.springs, args.state.deg)?;
    let hypotheses = parse_hypotheses(&args.hypothesis)?;
    if springs.is_none() {
        if let Some(h) = hypotheses.iter().find(|h| h.is_elastic()) {
            bail!("hypothesis {h} needs spring data: give --energy U, or --stiffness K with --phi-max P (or ask for --hypothesis tmp)");
        }
    }
    let analysis = analysis(&robot, &args.state, springs)?;
    let senses: Vec<Sense> = match args.sense {
        SenseArg::Weak => vec![Sense::Weak],
        SenseArg::Strong => vec![Sense::Strong],
        SenseArg::Both => Sense::ALL.to_vec(),
    };
    let d = analysis.axes().dim();
    let dirs = match &args.direction {
        Some(u) => {
            if u.len() != d {
                bail!("--direction has {} components, the task axes {} need {d}", u.len(), analysis.axes());
            }
            vec![u.clone()]
        }
        None if args.directions == 0 => bail!("--directions must be at least 1"),
        None => directions(d, args.directions)?,
    };
    let method = match args.method {
        MethodArg::Geometric => Method::Geometric,
        MethodArg::Exact => Method::Exact,
    };
    let table = max_speeds(&analysis, &hypotheses, &senses, &dirs, method).context("computing the maximum speeds")?;
    match args.format {
        Format::Json => println!("{}", serde_json::to_string_pretty(&crate::output::speeds_json(&analysis, &table, method))?),
        Format::Csv => print!("{}", crate::output::speeds_csv(&analysis, &table)),
        Format::Table => print!("{}", crate::output::speeds_table(&analysis, &table, method)),
    }
    if let Some(path) = &args.plot {
        if d != 2 {
            bail!("--plot draws the task plane: choose two task axes (--axes xy, xz or yz), not {}", analysis.axes());
        }
        let curves = max_speeds(&analysis, &hypotheses, &senses, &directions(2, PLOT_DIRECTIONS)?, Method::Geometric)
            .context("computing the curves for --plot")?;
        crate::plot::draw_sets(path, &analysis, &curves).with_context(|| format!("writing {}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

fn parse_hypotheses(names: &[String]) -> Result<Vec<Hypothesis>> {
    if names.iter().any(|n| n.trim().eq_ignore_ascii_case("all")) {
        return Ok(Hypothesis::ALL.to_vec());
    }
    let mut out: Vec<Hypothesis> = Vec::new();
    for name in names {
        let h: Hypothesis = name.parse().context("--hypothesis")?;
        if !out.contains(&h) {
            out.push(h);
        }
    }
    Ok(out)
}
