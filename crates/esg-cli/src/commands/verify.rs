//! `esg verify`: the hypotheses checked against the optimal-control speed (paper 000 Sec. IV,
//! `esg_core::ocp::verify_directions`): per sense and direction the largest TCP speed reached from
//! rest by direct multiple shooting, the hypotheses' speeds at the same directions, and the MAPE of
//! each hypothesis against the converged solves.
//!
//! Every argument is checked, and the `--plot`, `--trajectory` and `--journal` files opened, before
//! the first solve. The report is always written; if a solve did not converge the command then fails with the
//! list of those solves and their status (exit status 1).

use std::io::{IsTerminal, Write};

use anyhow::{bail, Context, Result};
use esg_core::ocp::{
    solves_per_direction, verify_directions, verify_directions_with_journal, CheckPointGeneration, Mape, OcpSettings, OcpSettingsBuilder,
    OcpSolution, Verification, VerificationJournal,
};
use esg_core::optim::SqpStatus;
use esg_core::{directions, ElasticJoints, Hypothesis, Method, Robot, VelocityAnalysis, MAX_DIRECTIONS};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::{json, Map, Value};

use super::max_vel::requested_sets;
use super::{analysis, load_robot, springs};
use crate::args::{Format, VerifyArgs};
use crate::output::{csv_writer, robot_fields, speeds_block, write_json, write_robot_header};
use crate::plot::PlotFile;
use crate::verify_plot::{angle_deg, render_verification, CURVE_DIRECTIONS};

pub fn run(args: &VerifyArgs, out: &mut dyn Write) -> Result<()> {
    let robot = load_robot(&args.chain)?;
    let springs = linear_springs(&robot, args)?;
    let (hypotheses, senses) = requested_sets(&args.hypothesis, args.sense, true)?;
    let settings = settings(args)?;
    let analysis = analysis(&robot, &args.state, Some(springs))?;
    let dirs = requested_directions(args, &analysis)?;
    // Open the output files first: a path that cannot be written fails before any solve.
    let mut plot = args.plot.as_deref().map(PlotFile::open).transpose()?;
    let mut trajectory_file = match &args.trajectory {
        Some(path) => {
            Some((path, std::fs::File::create(path).with_context(|| format!("--trajectory {}: cannot create the file", path.display()))?))
        }
        None => None,
    };

    let journal = match &args.journal {
        Some(path) => {
            let journal = VerificationJournal::open(path, &analysis, &senses, &dirs, &settings).context("--journal")?;
            if journal.restored_solves() > 0 {
                // A note only: if standard error is gone, there is no one to tell.
                let _ = writeln!(std::io::stderr(), "resuming from {}: {} solves done", path.display(), journal.restored_solves());
            }
            Some(journal)
        }
        None => None,
    };

    let bar = progress_bar((senses.len() * solves_per_direction(dirs.len(), &settings) * dirs.len()) as u64);
    let report = match &journal {
        Some(journal) => verify_directions_with_journal(&analysis, &senses, &dirs, &hypotheses, &settings, journal, &|| bar.inc(1)),
        None => verify_directions(&analysis, &senses, &dirs, &hypotheses, &settings, &|| bar.inc(1)),
    };
    bar.finish_and_clear();
    let report = report.context("optimal-control verification")?;

    if let Some(file) = plot.as_mut() {
        let curves = if analysis.axes().dim() == 2 && dirs.len() > 1 {
            Some(
                esg_core::max_speeds(&analysis, &hypotheses, &senses, &directions(2, CURVE_DIRECTIONS)?, Method::Geometric)
                    .context("computing the curves for --plot")?,
            )
        } else {
            None
        };
        let svg = render_verification(&analysis, &report, curves.as_ref(), &settings)
            .with_context(|| format!("drawing {}", file.path().display()))?;
        file.write(&svg)?;
    }
    if let Some((path, file)) = trajectory_file.as_mut() {
        write_trajectories(file, &robot, &report).with_context(|| format!("writing {}", path.display()))?;
    }
    match args.format {
        Format::Json => write_json(out, &report_json(&analysis, &report, &settings))?,
        Format::Csv => write_csv(out, &analysis, &report)?,
        Format::Table => write_table(out, &analysis, &report, &settings)?,
    }
    out.flush()?;
    for (flag, path) in [("--plot", args.plot.as_ref()), ("--trajectory", args.trajectory.as_ref())] {
        if let Some(path) = path {
            // A note only: if standard error is gone, there is no one to tell.
            let _ = writeln!(std::io::stderr(), "wrote {} ({flag})", path.display());
        }
    }
    check_converged(&report, &settings)
}

/// The springs of `args`, which must be linear: the problem needs the stiffness and φmax.
fn linear_springs(robot: &Robot, args: &VerifyArgs) -> Result<ElasticJoints> {
    if args.springs.energy.is_some() {
        bail!("esg verify needs linear springs: give --stiffness K with --phi-max P instead of --energy (the optimal-control problem needs the stiffness and the maximum deflection, not the energy alone)");
    }
    let Some(springs) = springs(robot, &args.springs, args.state.deg)? else {
        bail!("esg verify needs the springs: give --stiffness K with --phi-max P (or a --springs file with stiffness and phi_max)");
    };
    let (Some(stiffness), Some(phi_max)) = (springs.stiffness(), springs.max_deflection()) else {
        bail!("esg verify needs linear springs: the --springs file gives energies only; give stiffness with phi_max");
    };
    // A joint without spring (or without room to deflect) cannot be driven by its motor.
    for (flag, values) in [("--stiffness", stiffness), ("--phi-max", phi_max)] {
        if let Some(v) = values.iter().find(|&&v| v.is_nan() || v <= 0.0) {
            bail!("{flag} must be positive for every joint in esg verify (the motor drives the link through the spring), got {v}");
        }
    }
    Ok(springs)
}

/// The solver settings, each value checked with the flag that gave it named.
fn settings(args: &VerifyArgs) -> Result<OcpSettings> {
    let checks: [(&str, OcpSettingsBuilder); 5] = [
        ("--intervals", OcpSettings::builder().intervals(args.intervals)),
        ("--regularization", OcpSettings::builder().regularization(args.regularization)),
        ("--time-weight", OcpSettings::builder().time_weight(args.time_weight)),
        ("--max-time", OcpSettings::builder().max_time(args.max_time)),
        ("--max-iterations", OcpSettings::builder().max_iterations(args.max_iterations)),
    ];
    for (flag, builder) in checks {
        builder.build().context(flag)?;
    }
    OcpSettings::builder()
        .intervals(args.intervals)
        .regularization(args.regularization)
        .time_weight(args.time_weight)
        .max_time(args.max_time)
        .max_iterations(args.max_iterations)
        .cold_starts(args.cold_starts)
        .check_point_generation(args.check_points)
        .build()
        .context("--intervals/--regularization/--time-weight/--max-time/--max-iterations")
}

/// `--direction` (checked: one finite component per task axis, not zero) or `--directions N`.
fn requested_directions(args: &VerifyArgs, analysis: &VelocityAnalysis) -> Result<Vec<Vec<f64>>> {
    let d = analysis.axes().dim();
    match &args.direction {
        Some(u) => {
            if u.len() != d {
                bail!("--direction has {} components, the task axes {} need {d}", u.len(), analysis.axes());
            }
            if u.iter().any(|x| !x.is_finite()) {
                bail!("--direction must be finite, got {u:?}");
            }
            if u.iter().all(|&x| x == 0.0) {
                bail!("--direction must not be zero");
            }
            Ok(vec![u.clone()])
        }
        None if !(1..=MAX_DIRECTIONS).contains(&args.directions) => {
            bail!("--directions must be at least 1 and at most {MAX_DIRECTIONS}, got {}", args.directions)
        }
        None => directions(d, args.directions).context("--directions"),
    }
}

/// One tick per solve on standard error; hidden when standard error is not a terminal.
fn progress_bar(total: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("optimal control [{wide_bar}] {pos}/{len} solves, {elapsed}, ETA {eta}") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.tick();
    bar
}

/// Fails, naming every solve that gave no speed (not converged, or converged below the rigid TMP
/// speed) and why; where one stopped at the iteration limit, says how to raise it.
fn check_converged(report: &Verification, settings: &OcpSettings) -> Result<()> {
    let failed: Vec<String> = report
        .solves
        .iter()
        .flat_map(|(sense, solves)| {
            solves.iter().enumerate().filter(|(_, s)| !s.has_speed()).map(move |(k, s)| match s.speed() {
                Err(e) if s.is_below_rigid() => format!("{sense} sense, direction {k} {}: {e}", fmt_direction(&s.direction)),
                _ => {
                    format!("{sense} sense, direction {k} {}: {} after {} iterations", fmt_direction(&s.direction), s.status, s.iterations)
                }
            })
        })
        .collect();
    let total: usize = report.solves.iter().map(|(_, s)| s.len()).sum();
    // A solve stopped by the iteration limit was still making progress; say how to let it go on.
    let at_limit = report.solves.iter().flat_map(|(_, s)| s).any(|s| s.status == SqpStatus::IterationLimit);
    let hint = if at_limit {
        format!(
            "; a solve that reached the iteration limit ({}) may converge with a larger --max-iterations \
             (the limit is per SQP solve; a direction runs several)",
            settings.max_iterations()
        )
    } else {
        String::new()
    };
    match failed.len() {
        0 => Ok(()),
        1 if total == 1 => bail!("the optimal-control solve gave no speed ({}){hint}", failed[0]),
        n => bail!("{n} of {total} optimal-control solves gave no speed: {}{hint}", failed.join("; ")),
    }
}

/// `90.0 deg` for two task axes, `(0.577, 0.577, 0.577)` for three.
fn fmt_direction(u: &[f64]) -> String {
    if u.len() == 2 {
        format!("{:.1} deg", angle_deg(u))
    } else {
        format!("({})", u.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(", "))
    }
}

/// A number, or JSON null when it is not finite.
fn number(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

/// One solve: status, iterations (SQP; the QP solves and Clarabel's iterations in them) and seconds
/// always; the speed and what describes the trajectory only when it converged (null otherwise).
fn solve_json(k: usize, s: &OcpSolution) -> Value {
    let converged = |x: f64| if s.has_speed() { number(x) } else { Value::Null };
    json!({
        "direction": k,
        "speed": s.speed().ok(),
        "status": s.status_name(),
        "iterations": s.iterations,
        "qp_solves": s.counts.qp_solves,
        "qp_iterations": s.counts.qp_iterations,
        "qp_active_set_solves": s.counts.qp_active_set_solves,
        "feasibility_projections": s.counts.feasibility_projections,
        "seconds": s.seconds,
        "final_time": converged(s.final_time),
        "substeps": s.trajectory.substeps,
        "max_deflection": converged(s.max_deflection),
        "max_deflection_ratio": converged(s.max_deflection_ratio),
        "discretization_error": converged(s.discretization_error),
    })
}

fn mape_json(m: &Mape) -> Value {
    json!({ "percent": m.percent, "directions": m.directions, "overestimates": m.overestimates, "zero_speed": m.zero_speed })
}

/// The `--format json` document (keys as documented in the README).
fn report_json(analysis: &VelocityAnalysis, report: &Verification, settings: &OcpSettings) -> Value {
    let mut solves = Map::new();
    for (sense, list) in &report.solves {
        solves.insert(sense.name().to_owned(), Value::Array(list.iter().enumerate().map(|(k, s)| solve_json(k, s)).collect()));
    }
    let mut mape = Map::new();
    for (sense, sets) in report.mape() {
        let per_set: Map<String, Value> = sets.iter().map(|(h, m)| (h.name().to_owned(), mape_json(m))).collect();
        mape.insert(sense.name().to_owned(), Value::Object(per_set));
    }
    let springs = analysis.elastic();
    let mut doc = robot_fields(analysis);
    let rest = json!({
        "stiffness": springs.and_then(|e| e.stiffness().map(<[f64]>::to_vec)),
        "phi_max": springs.and_then(|e| e.max_deflection().map(<[f64]>::to_vec)),
        "spring_energy": springs.map(|e| e.energy().to_vec()),
        "method": Method::Geometric.name(),
        "directions": report.directions,
        "settings": {
            "intervals": settings.intervals(),
            "substeps": settings.substeps(),
            "regularization": settings.regularization(),
            "time_weight": settings.time_weight(),
            "max_time": settings.max_time(),
            "max_iterations": settings.max_iterations(),
            "cold_starts": settings.cold_starts(),
            "check_points": settings.check_point_generation().name(),
        },
        "solves": Value::Object(solves),
        "speeds": speeds_block(&report.speeds),
        "mape": Value::Object(mape),
    });
    if let Value::Object(rest) = rest {
        doc.extend(rest);
    }
    Value::Object(doc)
}

/// The hypotheses compared in any sense, in the order of the speed table.
fn all_hypotheses(report: &Verification) -> Vec<Hypothesis> {
    let mut out: Vec<Hypothesis> = Vec::new();
    for (_, sets) in &report.speeds.speeds {
        for (h, _) in sets {
            if !out.contains(h) {
                out.push(*h);
            }
        }
    }
    out
}

/// One row per (sense, direction): the OC result and every hypothesis' speed (empty where a
/// hypothesis is not defined in the sense, or the solve did not converge).
fn write_csv(out: &mut dyn Write, analysis: &VelocityAnalysis, report: &Verification) -> Result<()> {
    let mut csv = csv_writer(out);
    let hypotheses = all_hypotheses(report);
    let mut header = vec!["sense".to_owned(), "direction".to_owned()];
    header.extend(analysis.axes().to_string().chars().map(|c| format!("u{c}")));
    header.extend(["status", "speed", "final_time", "iterations", "seconds", "max_deflection_ratio"].map(str::to_owned));
    header.extend(hypotheses.iter().map(|h| h.name().to_owned()));
    csv.write_record(&header)?;
    for (sense, solves) in &report.solves {
        for (k, s) in solves.iter().enumerate() {
            let converged = |x: f64| if s.has_speed() { x.to_string() } else { String::new() };
            let mut row = vec![sense.name().to_owned(), k.to_string()];
            row.extend(report.directions[k].iter().map(f64::to_string));
            row.push(s.status_name().to_owned());
            row.push(s.speed().map_or_else(|_| String::new(), |v| v.to_string()));
            row.push(converged(s.final_time));
            row.push(s.iterations.to_string());
            row.push(s.seconds.to_string());
            row.push(converged(s.max_deflection_ratio));
            row.extend(hypotheses.iter().map(|&h| report.speeds.get(*sense, h).map_or_else(String::new, |v| v[k].to_string())));
            csv.write_record(&row)?;
        }
    }
    csv.flush()?;
    Ok(())
}

/// The human-readable report: per sense a row per direction, then the MAPE of every set.
fn write_table(out: &mut dyn Write, analysis: &VelocityAnalysis, report: &Verification, settings: &OcpSettings) -> Result<()> {
    write_robot_header(out, analysis)?;
    let robot = analysis.robot();
    if let Some(e) = analysis.elastic() {
        // φmax in degrees for rotational joints, metres for prismatic ones.
        let phi: Vec<String> = e
            .max_deflection()
            .unwrap_or_default()
            .iter()
            .zip(robot.joints())
            .map(|(p, j)| if j.kind.is_rotational() { format!("{} deg", p.to_degrees()) } else { format!("{p} m") })
            .collect();
        writeln!(
            out,
            "springs: K = {:?}, phi_max = [{}] (total energy {:.4} J)",
            e.stiffness().unwrap_or_default(),
            phi.join(", "),
            e.total_energy()
        )?;
    }
    writeln!(
        out,
        "optimal control: {} intervals x {} RK4 steps, R = {} I, epsilon = {}, t_f <= {} s{}",
        settings.intervals(),
        settings.substeps(),
        settings.regularization(),
        settings.time_weight(),
        settings.max_time(),
        match settings.check_point_generation() {
            CheckPointGeneration::Intervals => "",
            CheckPointGeneration::Points { .. } => ", check points by point",
        }
    )?;
    writeln!(out, "maximum TCP speed [m/s]: optimal control (OC) and the sets ({} method)", Method::Geometric.name())?;
    let dim = analysis.axes().dim();
    let dir_width = if dim == 2 { 10 } else { 24 };
    for (sense, solves) in &report.solves {
        let sets = report.speeds.speeds.iter().find(|(s, _)| s == sense).map(|(_, v)| v.as_slice()).unwrap_or_default();
        writeln!(out)?;
        writeln!(out, "{sense} sense")?;
        write!(out, "{:>4}  {:<dir_width$} {:>18} {:>8} {:>5}", "#", "direction", "OC", "t_f [s]", "iter")?;
        for (h, _) in sets {
            write!(out, " {:>10}", h.name())?;
        }
        writeln!(out)?;
        for (k, s) in solves.iter().enumerate() {
            let (speed, tf) = match s.speed() {
                Ok(v) => (format!("{v:.6}"), format!("{:.4}", s.final_time)),
                Err(_) => (s.status_name().to_owned(), "-".to_owned()),
            };
            write!(out, "{k:>4}  {:<dir_width$} {speed:>18} {tf:>8} {:>5}", fmt_direction(&report.directions[k]), s.iterations)?;
            for (_, v) in sets {
                write!(out, " {:>10.6}", v[k])?;
            }
            writeln!(out)?;
        }
    }
    writeln!(out)?;
    writeln!(out, "MAPE [%] against the converged OC speeds (overestimated / directions)")?;
    let zero: usize = report.mape().iter().filter_map(|(_, sets)| sets.first().map(|(_, m)| m.zero_speed)).sum();
    if zero > 0 {
        writeln!(out, "({zero} converged solve{} with OC speed 0 left out: no percentage of zero)", if zero == 1 { "" } else { "s" })?;
    }
    let mape = report.mape();
    write!(out, "{:<11}", "set")?;
    for (sense, _) in &mape {
        write!(out, " {:>20}", sense.name())?;
    }
    writeln!(out)?;
    for h in all_hypotheses(report) {
        write!(out, "{:<11}", h.name())?;
        for (_, sets) in &mape {
            let cell = match sets.iter().find(|(g, _)| *g == h).map(|(_, m)| m) {
                None => "-".to_owned(),
                Some(Mape { percent: None, .. }) => "no converged solve".to_owned(),
                Some(Mape { percent: Some(p), directions, overestimates, .. }) => format!("{p:.2} ({overestimates}/{directions})"),
            };
            write!(out, " {cell:>20}")?;
        }
        writeln!(out)?;
    }
    Ok(())
}

/// The converged solves' trajectories: one row per (sense, direction, node) with t, θ, q, q̇ and the
/// motor velocity w of the interval starting at the node (empty on the last node).
fn write_trajectories(file: &mut std::fs::File, robot: &Robot, report: &Verification) -> Result<()> {
    let mut csv = csv_writer(file);
    let names: Vec<&str> = robot.joints().iter().map(|j| j.name.as_str()).collect();
    let mut header: Vec<String> = ["sense", "direction", "node", "t"].map(str::to_owned).to_vec();
    for prefix in ["theta", "q", "qd", "w"] {
        header.extend(names.iter().map(|j| format!("{prefix}_{j}")));
    }
    csv.write_record(&header)?;
    let n = names.len();
    for (sense, solves) in &report.solves {
        for (k, s) in solves.iter().enumerate().filter(|(_, s)| s.has_speed()) {
            let tr = &s.trajectory;
            for (node, &t) in tr.t.iter().enumerate() {
                let mut row = vec![sense.name().to_owned(), k.to_string(), node.to_string(), t.to_string()];
                row.extend(tr.theta[node].iter().chain(&tr.q[node]).chain(&tr.qd[node]).map(f64::to_string));
                match tr.w.get(node) {
                    Some(w) => row.extend(w.iter().map(f64::to_string)),
                    None => row.extend(std::iter::repeat_n(String::new(), n)),
                }
                csv.write_record(&row)?;
            }
        }
    }
    csv.flush()?;
    Ok(())
}
