//! `esg safety-map`: the Safety Map of a workspace box (paper 000 Sec. V, Fig. 7). The configurations
//! that put the TCP in the box (IK toward a grid, or joint-space samples), minus those in
//! self-collision, and per direction the pairs (reflected mass, maximum speed) of the elastic robot
//! (its hypothesis) and of its rigid counterpart (TMP, rotors on the links), judged by a human injury
//! limit (default: Lobdell's chest model with the Compression Criterion 22 mm, as in the paper).
//!
//! Every argument is checked, and the `--plot` file opened, before the search; a spinner on standard
//! error names the stage `esg_core::safety::RegionSafetyMap::compute_with_progress` is in. A box
//! in which no configuration is found still gives the report (saying so), then exit status 1.
//!
//! Infinite reflected masses (the TCP cannot move along the direction) are `null` in JSON (the
//! document says so under `infinite_mass`) and `inf` in CSV.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use anyhow::{bail, Context, Result};
use esg_core::safety::injury::{BodyRegion, ChestModel, ChestThresholdCurve, InjuryLimit, ThresholdTable};
use esg_core::safety::{
    Assessment, CollisionPolicy, RegionSafetyMap, RegionSampling, RegionSettings, RotorInertia, SafetyMap, SafetyMapSettings,
    SelfCollision, WorkspaceBox,
};
use esg_core::{AnalysisOptions, Hypothesis, Robot, Sense};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::{json, Map, Value};

use super::{load_robot, springs};
use crate::args::{Format, OneSense, SafetyMapArgs};
use crate::output::{csv_writer, write_json};
use crate::plot::PlotFile;
use crate::safety_plot::render_safety_map;

/// Said wherever the default chest model is the limit.
pub const LOBDELL_CAVEAT: &str = "the default Lobdell chest-model parameters are NOT verified against the primary source (Lobdell et al. 1973); see esg-core data/chest_lobdell.toml before relying on the threshold";

/// What the report says about infinite masses in JSON.
const INFINITE_MASS_NOTE: &str =
    "a mass is null where it is infinite: the TCP cannot move along the direction at that configuration (no finite reflected mass)";

/// The injury limit with what the report says about its source.
pub struct Limit {
    pub limit: InjuryLimit,
    /// `chest-model-default`, `chest-model`, `iso-ts-15066`, `table`.
    pub kind: &'static str,
    /// A caveat about the parameters' source, if any.
    pub caveat: Option<&'static str>,
}

/// Everything the outputs need.
struct Report {
    robot: Arc<Robot>,
    motor_limits: Vec<f64>,
    spring_energy: Vec<f64>,
    rotor: RotorInertia,
    region: WorkspaceBox,
    search: RegionSettings,
    settings: SafetyMapSettings,
    limit: Limit,
    keep_colliding: bool,
    checker: SelfCollision,
    result: RegionSafetyMap,
}

impl Report {
    fn assessment(&self) -> &Assessment {
        self.result.assessment.as_ref().expect("the map is always assessed")
    }
}

pub fn run(args: &SafetyMapArgs, out: &mut dyn Write) -> Result<()> {
    let robot = Arc::new(load_robot(&args.chain)?);
    let region = workspace_box(args)?;
    let search = region_settings(args)?;
    let directions = parse_directions(&args.directions)?;
    let hypothesis: Hypothesis = args.hypothesis.parse().context("--hypothesis")?;
    let sense = match args.sense {
        OneSense::Weak => Sense::Weak,
        OneSense::Strong => Sense::Strong,
    };
    let settings = SafetyMapSettings::builder()
        .hypothesis(hypothesis)
        .sense(sense)
        .directions(directions)
        .build()
        .context("--hypothesis/--sense/--directions")?;
    let Some(springs) = springs(&robot, &args.springs, args.deg)? else {
        bail!(
            "the elastic robot's set {hypothesis} needs spring data: give --energy U, or --stiffness K with --phi-max P, or --springs FILE.toml"
        );
    };
    let motor_limits = robot.motor_velocity_limits(args.motor_velocity.as_deref()).context("--motor-velocity")?;
    let spring_energy = springs.energy().to_vec();
    let options = AnalysisOptions::builder().motor_velocity_if(args.motor_velocity.as_deref()).springs_if(Some(springs)).build();
    let rotor = match &args.rotor_inertia {
        Some(values) => RotorInertia::new(&robot, values).context("--rotor-inertia")?,
        None => RotorInertia::zero(&robot),
    };
    let checker = self_collision(args, &robot)?;
    let limit = {
        let spinner = spinner("injury limit");
        let limit = injury_limit(args);
        spinner.finish_and_clear();
        limit?
    };
    let mut plot = args.plot.as_deref().map(PlotFile::open).transpose()?;

    let collisions = if args.keep_colliding { CollisionPolicy::Keep(&checker) } else { CollisionPolicy::Drop(&checker) };
    let progress = spinner("");
    let result = RegionSafetyMap::compute_with_progress(
        robot.clone(),
        &region,
        &search,
        collisions,
        &options,
        &rotor,
        &settings,
        Some(&limit.limit),
        &|stage| progress.set_message(stage.describe()),
    );
    progress.finish_and_clear();
    let result = result.context("computing the Safety Map")?;
    let report = Report {
        robot,
        motor_limits,
        spring_energy,
        rotor,
        region,
        search,
        settings,
        limit,
        keep_colliding: args.keep_colliding,
        checker,
        result,
    };

    let mut left_out = 0;
    if let Some(file) = plot.as_mut() {
        let (svg, infinite) =
            render_safety_map(&report.result.map, &report.limit.limit, &plot_title(&report), report.limit.caveat.is_some())
                .with_context(|| format!("drawing {}", file.path().display()))?;
        left_out = infinite;
        file.write(&svg)?;
    }
    match args.format {
        Format::Json => write_json(out, &report_json(&report))?,
        Format::Csv => write_csv(out, &report)?,
        Format::Table => write_table(out, &report)?,
    }
    out.flush()?;
    if let Some(path) = &args.plot {
        let note = if left_out > 0 { format!("; {left_out} pairs of infinite mass not drawn") } else { String::new() };
        // A note only: if standard error is gone, there is no one to tell.
        let _ = writeln!(std::io::stderr(), "wrote {} (--plot{note})", path.display());
    }
    if report.result.used.is_empty() {
        bail!("{}", empty_reason(&report));
    }
    Ok(())
}

/// Why the map is empty, with a hint.
fn empty_reason(report: &Report) -> String {
    let found = report.result.region.configurations.len();
    if found == 0 {
        format!(
            "no configuration puts the TCP in the box (centre {:?} m, size {:?} m) in {} attempts: the box may be out of reach; check it against `esg info`, enlarge it, or use more --seeds / --samples",
            report.region.center(),
            report.region.size(),
            report.result.region.attempts
        )
    } else {
        format!(
            "all {found} configurations found in the box are in self-collision: the map is empty (--keep-colliding keeps them, --srdf disables pairs that touch by design)"
        )
    }
}

/// `--box-center`, `--box-size` (one value: a cube).
fn workspace_box(args: &SafetyMapArgs) -> Result<WorkspaceBox> {
    let center: [f64; 3] = match args.box_center.as_slice() {
        &[x, y, z] => [x, y, z],
        other => bail!("--box-center needs three values x,y,z [m], got {}", other.len()),
    };
    let size: [f64; 3] = match args.box_size.as_slice() {
        &[a] => [a; 3],
        &[a, b, c] => [a, b, c],
        other => bail!("--box-size needs one value (a cube) or three a,b,c [m], got {}", other.len()),
    };
    WorkspaceBox::new(center, size).context("--box-center/--box-size")
}

/// `--grid`/`--seeds` or `--samples`, `--seed`.
fn region_settings(args: &SafetyMapArgs) -> Result<RegionSettings> {
    let builder = RegionSettings::builder().seed(args.seed);
    let builder = match args.samples {
        Some(n) => builder.samples(n),
        None => builder.grid(args.grid.unwrap_or(5), args.seeds.unwrap_or(4)),
    };
    let flags = if args.samples.is_some() { "--samples" } else { "--grid/--seeds" };
    builder.build().context(flags)
}

/// The directions of `--directions`: ';'-separated items (and repeated flags), each a comma-separated
/// list of axis names or one vector of three numbers. Labels: `+x`, …, or the vector as given.
pub fn parse_directions(values: &[String]) -> Result<Vec<(String, Vec<f64>)>> {
    let mut out = Vec::new();
    for item in values.iter().flat_map(|v| v.split(';')).map(str::trim) {
        if item.is_empty() {
            bail!("--directions: empty item in {values:?} (items are separated by ';')");
        }
        let tokens: Vec<&str> = item.split(',').map(str::trim).collect();
        let axis = |t: &str| -> Option<(String, Vec<f64>)> {
            let (sign, name) = match t.as_bytes().first() {
                Some(b'-') => (-1.0, &t[1..]),
                Some(b'+') => (1.0, &t[1..]),
                _ => (1.0, t),
            };
            let k = ["x", "y", "z"].iter().position(|a| a.eq_ignore_ascii_case(name))?;
            let mut u = vec![0.0; 3];
            u[k] = sign;
            Some((format!("{}{}", if sign < 0.0 { '-' } else { '+' }, ["x", "y", "z"][k]), u))
        };
        if tokens.iter().all(|t| axis(t).is_some()) {
            out.extend(tokens.iter().filter_map(|t| axis(t)));
            continue;
        }
        let numbers: Vec<Option<f64>> = tokens.iter().map(|t| t.parse::<f64>().ok()).collect();
        if numbers.iter().all(Option::is_some) {
            let u: Vec<f64> = numbers.into_iter().flatten().collect();
            if u.len() != 3 {
                bail!("--directions: the vector '{item}' has {} components, a direction needs three (x,y,z)", u.len());
            }
            if u.iter().any(|x| !x.is_finite()) {
                bail!("--directions: the vector '{item}' is not finite");
            }
            if u.iter().all(|&x| x == 0.0) {
                bail!("--directions: the vector '{item}' is zero");
            }
            out.push((format!("({item})").replace(' ', ""), u));
            continue;
        }
        let bad = tokens.iter().find(|t| axis(t).is_none() && t.parse::<f64>().is_err()).copied().unwrap_or(item);
        bail!("--directions: unknown direction '{bad}' in '{item}': use axis names x, +x, -x, y, -y, z, -z or one vector of three numbers such as 1,1,0 (items separated by ';')");
    }
    Ok(out)
}

/// The self-collision checker of the robot's URDF with `--srdf`, `--package-dir`, `--collision-margin`.
fn self_collision(args: &SafetyMapArgs, robot: &Robot) -> Result<SelfCollision> {
    let mut builder = SelfCollision::builder_from_file(&args.chain.robot)
        .with_context(|| format!("reading {} for its collision geometry", args.chain.robot.display()))?
        .margin(args.collision_margin);
    for path in &args.srdf {
        if !path.is_file() {
            bail!("--srdf {}: no such file", path.display());
        }
        builder = builder.srdf_file(path);
    }
    for value in &args.package_dir {
        builder = match package_dir(value)? {
            (Some(name), dir) => builder.package(name, dir),
            (None, dir) => builder.package_dir(dir),
        };
    }
    builder.build(robot).context("self-collision geometry (--srdf, --package-dir, --collision-margin)")
}

/// One `--package-dir`: `NAME=DIR` (package NAME is DIR, whatever DIR is called) or `DIR` (a package
/// directory named like its package, or a directory holding packages).
fn package_dir(value: &str) -> Result<(Option<String>, PathBuf)> {
    let (name, dir) = match value.split_once('=') {
        Some((name, dir)) => (Some(name.trim()), PathBuf::from(dir)),
        None => (None, PathBuf::from(value)),
    };
    if !dir.is_dir() {
        bail!("--package-dir {value}: {} is not a directory", dir.display());
    }
    if name.is_some_and(str::is_empty) {
        bail!("--package-dir {value}: empty package name before '='");
    }
    Ok((name.map(str::to_owned), dir))
}

/// `--body-region`, `--chest-model`, `--threshold`, or the default chest model.
fn injury_limit(args: &SafetyMapArgs) -> Result<Limit> {
    if let Some(name) = &args.body_region {
        let region: BodyRegion = name.parse().context("--body-region")?;
        return Ok(Limit { limit: InjuryLimit::IsoTs15066(region), kind: "iso-ts-15066", caveat: None });
    }
    if let Some(path) = &args.chest_model {
        let model = ChestModel::from_toml_file(path).with_context(|| format!("--chest-model {}", path.display()))?;
        let curve =
            ChestThresholdCurve::new(model).with_context(|| format!("--chest-model {}: tabulating the threshold", path.display()))?;
        return Ok(Limit { limit: InjuryLimit::ChestModel(curve), kind: "chest-model", caveat: None });
    }
    if let Some(path) = &args.threshold {
        let table = ThresholdTable::from_csv_file(path).with_context(|| format!("--threshold {}", path.display()))?;
        return Ok(Limit { limit: InjuryLimit::Table(table), kind: "table", caveat: None });
    }
    let limit = InjuryLimit::chest_lobdell().context("tabulating the default chest model")?;
    Ok(Limit { limit, kind: "chest-model-default", caveat: Some(LOBDELL_CAVEAT) })
}

/// A spinner on standard error for one stage; hidden when standard error is not a terminal.
fn spinner(stage: &'static str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
        bar.set_style(style);
    }
    bar.set_message(stage);
    bar.enable_steady_tick(Duration::from_millis(120));
    bar
}

fn plot_title(report: &Report) -> String {
    let c = report.region.center();
    let s = report.region.size();
    format!(
        "{}: Safety Map of the box centre ({}, {}, {}) m, size {} x {} x {} m — elastic {} vs rigid tmp, {} sense",
        report.robot.name(),
        c[0],
        c[1],
        c[2],
        s[0],
        s[1],
        s[2],
        report.settings.hypothesis(),
        report.settings.sense()
    )
}

/// A mass for JSON: null when infinite.
fn mass(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

/// min / median / max and the number of zeros of a count per grid point (IK sampling), or null.
fn count_stats(counts: &[usize]) -> Option<(usize, f64, usize, usize)> {
    if counts.is_empty() {
        return None;
    }
    let mut sorted = counts.to_vec();
    sorted.sort_unstable();
    let n = sorted.len();
    let median = if n % 2 == 1 { sorted[n / 2] as f64 } else { 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]) as f64 };
    Some((sorted[0], median, sorted[n - 1], sorted.iter().filter(|&&c| c == 0).count()))
}

fn count_stats_json(counts: &[usize]) -> Value {
    match count_stats(counts) {
        Some((min, median, max, none)) => json!({ "min": min, "median": median, "max": max, "grid_points_without_any": none }),
        None => Value::Null,
    }
}

fn sampling_json(sampling: RegionSampling) -> Value {
    match sampling {
        RegionSampling::InverseKinematics { points_per_axis, seeds } => {
            json!({ "method": "inverse_kinematics", "points_per_axis": points_per_axis, "seeds": seeds })
        }
        RegionSampling::JointSpace { samples } => json!({ "method": "joint_space", "samples": samples }),
    }
}

fn sampling_text(sampling: RegionSampling) -> String {
    match sampling {
        RegionSampling::InverseKinematics { points_per_axis: n, seeds } => {
            format!("IK toward the {n} x {n} x {n} = {} cell centres of the box, {seeds} random starts each", n * n * n)
        }
        RegionSampling::JointSpace { samples } => format!("{samples} uniform joint-space samples within the joint limits"),
    }
}

/// Per direction: the pairs with an infinite mass (elastic, rigid).
fn infinite_counts(map: &SafetyMap, d: usize) -> (usize, usize) {
    map.direction_points(d)
        .fold((0, 0), |(e, r), p| (e + usize::from(!p.elastic_mass.is_finite()), r + usize::from(!p.rigid_mass.is_finite())))
}

fn report_json(report: &Report) -> Value {
    let robot = &report.robot;
    let region = &report.result.region;
    let map = &report.result.map;
    let assessment = report.assessment();
    let labels = report.settings.labels();
    let units = report.settings.directions();
    let directions: Vec<Value> = labels
        .iter()
        .zip(units)
        .enumerate()
        .map(|(d, (label, u))| {
            let counts = &assessment.directions[d];
            let (inf_e, inf_r) = infinite_counts(map, d);
            let ranges = map.ranges(d);
            let range = |f: fn(&esg_core::safety::DirectionRanges) -> esg_core::safety::Range, is_mass: bool| match &ranges {
                Some(r) => {
                    let r = f(r);
                    if is_mass {
                        json!({ "min": mass(r.min), "max": mass(r.max) })
                    } else {
                        json!({ "min": r.min, "max": r.max })
                    }
                }
                None => Value::Null,
            };
            json!({
                "label": label,
                "u": u,
                "elastic_mass": range(|r| r.elastic_mass, true),
                "elastic_speed": range(|r| r.elastic_speed, false),
                "rigid_mass": range(|r| r.rigid_mass, true),
                "rigid_speed": range(|r| r.rigid_speed, false),
                "infinite_mass_pairs": { "elastic": inf_e, "rigid": inf_r },
                "pairs": counts.configurations,
                "elastic_assessed": counts.elastic_assessed,
                "elastic_not_assessed": counts.configurations - counts.elastic_assessed,
                "elastic_above": counts.elastic_above,
                "elastic_fraction_above": counts.elastic_fraction_above(),
                "rigid_assessed": counts.rigid_assessed,
                "rigid_not_assessed": counts.configurations - counts.rigid_assessed,
                "rigid_above": counts.rigid_above,
                "rigid_fraction_above": counts.rigid_fraction_above(),
            })
        })
        .collect();
    let configurations: Vec<Value> = region
        .configurations
        .iter()
        .enumerate()
        .map(|(i, c)| {
            json!({
                "index": i,
                "grid_point": c.grid_point,
                "q": c.q,
                "tcp": c.tcp,
                "self_collision": c.self_collision,
                "used": report.result.used.binary_search(&i).is_ok(),
            })
        })
        .collect();
    let mut pairs = Vec::new();
    for (c, &i) in report.result.used.iter().enumerate() {
        let config = &region.configurations[i];
        for (d, label) in labels.iter().enumerate() {
            let p = map.point(c, d);
            let a = &assessment.points[c * labels.len() + d];
            pairs.push(json!({
                "configuration": i,
                "grid_point": config.grid_point,
                "q": config.q,
                "tcp": config.tcp,
                "self_collision": config.self_collision,
                "direction": d,
                "label": label,
                "elastic_mass": mass(p.elastic_mass),
                "elastic_speed": p.elastic_speed,
                "rigid_mass": mass(p.rigid_mass),
                "rigid_speed": p.rigid_speed,
                "elastic_permissible_speed": a.elastic_limit,
                "rigid_permissible_speed": a.rigid_limit,
                "elastic_above": a.elastic_limit.map(|v| p.elastic_speed > v),
                "rigid_above": a.rigid_limit.map(|v| p.rigid_speed > v),
            }));
        }
    }
    let unchecked: Vec<Value> =
        report.checker.unchecked().iter().map(|u| json!({ "link": u.link, "element": u.element, "reason": u.reason })).collect();
    let colliding = region.colliding_count();
    let mut doc = Map::new();
    doc.insert("robot".into(), json!(robot.name()));
    doc.insert("base".into(), json!(robot.base_link()));
    doc.insert("tcp".into(), json!(robot.tcp_link()));
    doc.insert("joints".into(), json!(robot.joint_names()));
    doc.insert("motor_velocity".into(), json!(report.motor_limits));
    doc.insert("spring_energy".into(), json!(report.spring_energy));
    doc.insert("rotor_inertia".into(), json!(report.rotor.values()));
    doc.insert(
        "settings".into(),
        json!({
            "box": { "center": report.region.center(), "size": report.region.size() },
            "sampling": sampling_json(report.search.sampling()),
            "seed": report.search.seed(),
            "hypothesis": report.settings.hypothesis().name(),
            "rigid_set": Hypothesis::Tmp.name(),
            "sense": report.settings.sense().name(),
            "method": report.settings.method().name(),
            "directions": labels.iter().zip(units).map(|(l, u)| json!({ "label": l, "u": u })).collect::<Vec<_>>(),
            "injury_limit": { "kind": report.limit.kind, "description": assessment.limit, "caveat": report.limit.caveat },
            "keep_colliding": report.keep_colliding,
            "collision_margin": report.checker.margin(),
        }),
    );
    doc.insert(
        "search".into(),
        json!({
            "grid_points": region.grid_points.len(),
            "attempts": region.attempts,
            "configurations_found": region.configurations.len(),
            "found_per_grid_point": count_stats_json(&region.found_per_grid_point),
            "collision_free_per_grid_point": count_stats_json(&region.collision_free_per_grid_point()),
            "self_collision": {
                "checked_links": report.checker.checked_links().collect::<Vec<_>>(),
                "unchecked": unchecked,
                "colliding": colliding,
                "colliding_dropped": if report.keep_colliding { 0 } else { colliding },
            },
            "configurations_used": report.result.used.len(),
        }),
    );
    doc.insert("infinite_mass".into(), json!(INFINITE_MASS_NOTE));
    doc.insert("directions".into(), Value::Array(directions));
    doc.insert("configurations".into(), Value::Array(configurations));
    doc.insert("pairs".into(), Value::Array(pairs));
    Value::Object(doc)
}

/// One row per (configuration, direction) pair of the map; infinite masses `inf`, unassessed limits
/// and flags empty.
fn write_csv(out: &mut dyn Write, report: &Report) -> Result<()> {
    let mut csv = csv_writer(out);
    let robot = &report.robot;
    let mut header: Vec<String> = vec!["configuration".into(), "grid_point".into()];
    header.extend(robot.joints().iter().map(|j| format!("q_{}", j.name)));
    header.extend(["tcp_x", "tcp_y", "tcp_z", "self_collision", "direction", "label", "ux", "uy", "uz"].map(str::to_owned));
    header.extend(
        [
            "elastic_mass",
            "elastic_speed",
            "rigid_mass",
            "rigid_speed",
            "elastic_permissible_speed",
            "rigid_permissible_speed",
            "elastic_above",
            "rigid_above",
        ]
        .map(str::to_owned),
    );
    csv.write_record(&header)?;
    let assessment = report.assessment();
    let labels = report.settings.labels();
    let units = report.settings.directions();
    let opt = |v: Option<f64>| v.map_or_else(String::new, |v| v.to_string());
    for (c, &i) in report.result.used.iter().enumerate() {
        let config = &report.result.region.configurations[i];
        for (d, label) in labels.iter().enumerate() {
            let p = report.result.map.point(c, d);
            let a = &assessment.points[c * labels.len() + d];
            let mut row = vec![i.to_string(), config.grid_point.map_or_else(String::new, |g| g.to_string())];
            row.extend(config.q.iter().map(f64::to_string));
            row.extend(config.tcp.iter().map(f64::to_string));
            row.push(config.self_collision.as_ref().map_or_else(String::new, |[a, b]| format!("{a}/{b}")));
            row.push(d.to_string());
            row.push(label.clone());
            row.extend(units[d].iter().map(f64::to_string));
            row.extend([p.elastic_mass, p.elastic_speed, p.rigid_mass, p.rigid_speed].map(|x| x.to_string()));
            row.push(opt(a.elastic_limit));
            row.push(opt(a.rigid_limit));
            row.push(a.elastic_limit.map_or_else(String::new, |v| (p.elastic_speed > v).to_string()));
            row.push(a.rigid_limit.map_or_else(String::new, |v| (p.rigid_speed > v).to_string()));
            csv.write_record(&row)?;
        }
    }
    csv.flush()?;
    Ok(())
}

/// `1.234` or `inf`.
fn fmt_mass(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3}")
    } else {
        "inf".to_owned()
    }
}

fn fmt_fraction(above: usize, assessed: usize) -> String {
    if assessed == 0 {
        "none assessed".to_owned()
    } else {
        format!("{:.1}% ({above}/{assessed})", 100.0 * above as f64 / assessed as f64)
    }
}

fn write_table(out: &mut dyn Write, report: &Report) -> Result<()> {
    let robot = &report.robot;
    let region = &report.result.region;
    let map = &report.result.map;
    let assessment = report.assessment();
    writeln!(out, "{}: {} joints, base {}, TCP {}", robot.name(), robot.dof(), robot.base_link(), robot.tcp_link())?;
    writeln!(out, "motor limits [rad/s]: {:?}", report.motor_limits)?;
    writeln!(out, "spring energy [J]:    {:?} (total {:.4} J)", report.spring_energy, report.spring_energy.iter().sum::<f64>())?;
    if report.rotor.values().iter().all(|&b| b == 0.0) {
        writeln!(out, "rotor inertia:        none given (--rotor-inertia): the rigid robot has the elastic robot's masses")?;
    } else {
        writeln!(out, "rotor inertia B r^2 [kg m^2]: {:?} (added to M for the rigid robot)", report.rotor.values())?;
    }
    let (c, s) = (report.region.center(), report.region.size());
    writeln!(out, "box:      centre ({}, {}, {}) m, size {} x {} x {} m (base frame)", c[0], c[1], c[2], s[0], s[1], s[2])?;
    writeln!(out, "search:   {}, seed {}", sampling_text(report.search.sampling()), report.search.seed())?;
    writeln!(
        out,
        "sets:     elastic {}, rigid {}, {} sense, {} radial speeds",
        report.settings.hypothesis(),
        Hypothesis::Tmp,
        report.settings.sense(),
        report.settings.method().name()
    )?;
    writeln!(out, "injury limit: {}", assessment.limit)?;
    if let Some(caveat) = report.limit.caveat {
        writeln!(out, "  CAVEAT: {caveat}")?;
    }
    writeln!(out)?;
    writeln!(
        out,
        "found:    {} configurations in {} attempts{}",
        region.configurations.len(),
        region.attempts,
        if region.grid_points.is_empty() {
            format!(" (acceptance {:.2}%)", 100.0 * region.configurations.len() as f64 / region.attempts.max(1) as f64)
        } else {
            format!(" ({} grid points)", region.grid_points.len())
        }
    )?;
    for (what, counts) in [("found", region.found_per_grid_point.clone()), ("collision-free", region.collision_free_per_grid_point())] {
        if let Some((min, median, max, none)) = count_stats(&counts) {
            writeln!(out, "          {what} per grid point: min {min}, median {median}, max {max}; {none} grid points without any")?;
        }
    }
    let colliding = region.colliding_count();
    let checked: Vec<&str> = report.checker.checked_links().collect();
    if checked.is_empty() {
        writeln!(out, "self-collision: not checked (no usable collision geometry in the URDF)")?;
    } else {
        let fate = if report.keep_colliding { "kept (marked)" } else { "dropped" };
        writeln!(
            out,
            "self-collision: {colliding} configurations in collision, {fate}; {} links checked, margin {} m",
            checked.len(),
            report.checker.margin()
        )?;
    }
    for u in report.checker.unchecked() {
        writeln!(out, "          not checked: link {} element {}: {}", u.link, u.element, u.reason)?;
    }
    let n = report.result.used.len();
    writeln!(out, "map:      {n} configurations x {} directions", report.settings.labels().len())?;
    if n == 0 {
        writeln!(out)?;
        writeln!(out, "EMPTY MAP: {}", empty_reason(report))?;
        return Ok(());
    }
    writeln!(out)?;
    writeln!(out, "per direction: ranges over the configurations, and the pairs above the injury limit")?;
    writeln!(
        out,
        "{:<12} {:>21} {:>19} {:>21} {:>19} {:>20} {:>20}",
        "direction", "elastic mass [kg]", "elastic v [m/s]", "rigid mass [kg]", "rigid v [m/s]", "elastic above", "rigid above"
    )?;
    for (d, label) in report.settings.labels().iter().enumerate() {
        let Some(r) = map.ranges(d) else { continue };
        let counts = &assessment.directions[d];
        writeln!(
            out,
            "{label:<12} {:>21} {:>19} {:>21} {:>19} {:>20} {:>20}",
            format!("{} - {}", fmt_mass(r.elastic_mass.min), fmt_mass(r.elastic_mass.max)),
            format!("{:.3} - {:.3}", r.elastic_speed.min, r.elastic_speed.max),
            format!("{} - {}", fmt_mass(r.rigid_mass.min), fmt_mass(r.rigid_mass.max)),
            format!("{:.3} - {:.3}", r.rigid_speed.min, r.rigid_speed.max),
            fmt_fraction(counts.elastic_above, counts.elastic_assessed),
            fmt_fraction(counts.rigid_above, counts.rigid_assessed),
        )?;
    }
    let not_assessed: usize =
        assessment.directions.iter().map(|c| 2 * c.configurations - c.elastic_assessed - c.rigid_assessed).sum::<usize>();
    if not_assessed > 0 {
        writeln!(out, "{not_assessed} pairs (elastic and rigid) not assessed: the limit has no value at their mass (outside the table)")?;
    }
    let infinite: usize = (0..report.settings.labels().len()).map(|d| infinite_counts(map, d)).map(|(e, r)| e + r).sum();
    if infinite > 0 {
        writeln!(out, "{infinite} pairs with infinite reflected mass (the TCP cannot move along the direction)")?;
    }
    Ok(())
}
