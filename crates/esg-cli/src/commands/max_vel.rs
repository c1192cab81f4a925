//! `esg max-vel`: maximum TCP speed along directions for every velocity set.

use std::io::Write;

use anyhow::{bail, Context, Result};
use esg_core::{directions, max_speeds, Hypothesis, Method, Sense, MAX_DIRECTIONS};

use super::{analysis, load_robot, springs};
use crate::args::{Format, MaxVelArgs, MethodArg, SenseArg};
use crate::output::{speeds_json, write_json, write_speeds_csv, write_speeds_table};
use crate::plot::{render_sets, PlotFile};

/// Directions used for the curves of `--plot`.
const PLOT_DIRECTIONS: usize = 720;

/// Checks every argument (and opens the `--plot` file) before computing, computes, writes the plot,
/// and only then the result on `out`: on error, nothing is written to standard output.
pub fn run(args: &MaxVelArgs, out: &mut dyn Write) -> Result<()> {
    let robot = load_robot(&args.chain)?;
    let springs = springs(&robot, &args.springs, args.state.deg)?;
    let (hypotheses, senses) = requested_sets(&args.hypothesis, args.sense, springs.is_some())?;
    let analysis = analysis(&robot, &args.state, springs)?;
    let d = analysis.axes().dim();
    let dirs = match &args.direction {
        Some(u) => {
            if u.len() != d {
                bail!("--direction has {} components, the task axes {} need {d}", u.len(), analysis.axes());
            }
            vec![u.clone()]
        }
        None if !(1..=MAX_DIRECTIONS).contains(&args.directions) => {
            bail!("--directions must be at least 1 and at most {MAX_DIRECTIONS}, got {}", args.directions)
        }
        None => directions(d, args.directions).context("--directions")?,
    };
    let method = match args.method {
        MethodArg::Geometric => Method::Geometric,
        MethodArg::Exact => Method::Exact,
    };
    let mut plot = match &args.plot {
        Some(_) if d != 2 => bail!("--plot draws the task plane: choose two task axes (--axes xy, xz or yz), not {}", analysis.axes()),
        Some(path) => Some(PlotFile::open(path)?),
        None => None,
    };
    let table = max_speeds(&analysis, &hypotheses, &senses, &dirs, method).context("computing the maximum speeds")?;
    if let Some(plot) = &mut plot {
        let curves = max_speeds(&analysis, &hypotheses, &senses, &directions(2, PLOT_DIRECTIONS)?, Method::Geometric)
            .context("computing the curves for --plot")?;
        let svg = render_sets(&analysis, &curves).with_context(|| format!("drawing {}", plot.path().display()))?;
        plot.write(&svg)?;
    }
    match args.format {
        Format::Json => write_json(out, &speeds_json(&analysis, &table, method))?,
        Format::Csv => write_speeds_csv(out, &analysis, &table)?,
        Format::Table => write_speeds_table(out, &analysis, &table, method)?,
    }
    if let Some(plot) = &plot {
        // A note only: if standard error is gone, there is no one to tell.
        let _ = writeln!(std::io::stderr(), "wrote {}", plot.path().display());
    }
    Ok(())
}

/// The (hypotheses, senses) asked for by `--hypothesis` and `--sense`, checked: elastic sets need
/// springs, and at least one pair must be defined.
pub(super) fn requested_sets(names: &[String], sense: SenseArg, have_springs: bool) -> Result<(Vec<Hypothesis>, Vec<Sense>)> {
    let hypotheses = parse_hypotheses(names)?;
    if !have_springs {
        if let Some(h) = hypotheses.iter().find(|h| h.is_elastic()) {
            bail!("hypothesis {h} needs spring data: give --energy U, or --stiffness K with --phi-max P (or ask for --hypothesis tmp)");
        }
    }
    let senses: Vec<Sense> = match sense {
        SenseArg::Weak => vec![Sense::Weak],
        SenseArg::Strong => vec![Sense::Strong],
        SenseArg::Both => Sense::ALL.to_vec(),
    };
    check_some_set_defined(&hypotheses, &senses)?;
    Ok((hypotheses, senses))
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

/// Refuses a request in which no (hypothesis, sense) pair is defined — `--hypothesis h2c-simple
/// --sense weak` — instead of printing an empty table. Pairs that are not defined are otherwise
/// skipped (h2c-simple among the weak sets of `--sense both`).
fn check_some_set_defined(hypotheses: &[Hypothesis], senses: &[Sense]) -> Result<()> {
    if hypotheses.iter().any(|h| senses.iter().any(|&s| h.is_defined_in(s))) {
        return Ok(());
    }
    let join = |senses: Vec<Sense>| senses.iter().map(|s| s.name()).collect::<Vec<_>>().join(" and ");
    let reasons: Vec<String> = hypotheses
        .iter()
        .map(|&h| format!("{h} is defined in the {} sense only", join(Sense::ALL.into_iter().filter(|&s| h.is_defined_in(s)).collect())))
        .collect();
    bail!("no requested set is defined in the {} sense: {} (choose another --sense)", join(senses.to_vec()), reasons.join(", "))
}
