//! `esg verify --plot`: the optimal-control speed against the hypotheses over the direction, one panel
//! per sense (like paper 000, Fig. 5). Two task axes: over the direction angle, the hypotheses as
//! smooth curves; three: over the direction index. Directions whose solve did not converge are left
//! out of the OC curve and marked by a red cross on the axis.

use anyhow::{anyhow, Result};
use esg_core::ocp::{OcpSettings, Verification};
use esg_core::{Hypothesis, Sense, SpeedTable, VelocityAnalysis};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::colour;

/// Directions of the hypotheses' curves over the angle (two task axes).
pub const CURVE_DIRECTIONS: usize = 360;

const PANEL_WIDTH: u32 = 1000;
const PANEL_HEIGHT: u32 = 430;
const LEGEND_WIDTH: u32 = 200;
const NOT_CONVERGED: RGBColor = RGBColor(214, 39, 40);
const RIGID: RGBColor = RGBColor(128, 128, 128);

/// The angle of a 2-D direction in degrees, in [0, 360).
pub fn angle_deg(u: &[f64]) -> f64 {
    let a = u[1].atan2(u[0]).to_degrees();
    let a = if a < 0.0 { a + 360.0 } else { a };
    if a >= 360.0 - 1e-9 {
        0.0
    } else {
        a + 0.0
    }
}

fn plot_error(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("drawing the plot: {e}")
}

/// A legend entry: a line in the series' style, or a marker.
enum Key {
    Line(ShapeStyle),
    Marker,
    Cross,
}

/// The SVG drawing of a [`Verification`]. `curves` (two task axes only) holds the hypotheses' speeds
/// on a fine circle of directions; without it they are drawn at the verified directions.
pub fn render_verification(
    analysis: &VelocityAnalysis,
    report: &Verification,
    curves: Option<&SpeedTable>,
    settings: &OcpSettings,
) -> Result<String> {
    let mut svg = String::new();
    {
        let panels = report.solves.len().max(1);
        let root = SVGBackend::with_string(&mut svg, (PANEL_WIDTH, PANEL_HEIGHT * panels as u32)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        for ((sense, _), area) in report.solves.iter().zip(root.split_evenly((panels, 1))) {
            draw_panel(&area, analysis, report, *sense, curves, settings)?;
        }
        root.present().map_err(plot_error)?;
    }
    Ok(svg)
}

fn draw_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    analysis: &VelocityAnalysis,
    report: &Verification,
    sense: Sense,
    curves: Option<&SpeedTable>,
    settings: &OcpSettings,
) -> Result<()> {
    let solves = report.solves(sense).unwrap_or_default();
    let planar = analysis.axes().dim() == 2;
    let x_of = |k: usize, u: &[f64]| if planar { angle_deg(u) } else { k as f64 };
    // The hypotheses: (hypothesis, points sorted by x).
    let table = curves.unwrap_or(&report.speeds);
    let sets: Vec<(Hypothesis, Vec<(f64, f64)>)> = table
        .speeds
        .iter()
        .filter(|(s, _)| *s == sense)
        .flat_map(|(_, sets)| sets.iter())
        .map(|(h, speeds)| {
            let mut points: Vec<(f64, f64)> = table.directions.iter().zip(speeds).enumerate().map(|(k, (u, &s))| (x_of(k, u), s)).collect();
            close_circle(&mut points, planar && curves.is_some());
            (*h, points)
        })
        .collect();
    let mut oc: Vec<(f64, Option<f64>)> =
        solves.iter().enumerate().map(|(k, s)| (x_of(k, &report.directions[k]), s.speed().ok())).collect();
    oc.sort_by(|a, b| a.0.total_cmp(&b.0));
    let y_max = sets
        .iter()
        .flat_map(|(_, p)| p.iter().map(|&(_, y)| y))
        .chain(oc.iter().filter_map(|&(_, y)| y))
        .filter(|y| y.is_finite())
        .fold(1e-6, f64::max)
        * 1.08;
    // Over the angle, a key point every 45°; over the index, every integer.
    let x_range = if planar { (0.0..360.0).step(45.0) } else { (-1.0..report.directions.len() as f64).step(1.0) };

    let (plot_area, legend_area) = area.split_horizontally(PANEL_WIDTH - LEGEND_WIDTH);
    let caption = format!(
        "{} — {} sense: optimal control (R = {} I, ε = {}) and the hypotheses",
        analysis.robot().name(),
        sense,
        settings.regularization(),
        settings.time_weight()
    );
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(x_range, 0.0..y_max)
        .map_err(plot_error)?;
    let axes: Vec<char> = analysis.axes().to_string().chars().collect();
    let count = report.directions.len() as f64;
    let x_desc =
        if planar { format!("direction angle from +{} towards +{} [deg]", axes[0], axes[1]) } else { "direction index".to_owned() };
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("maximum TCP speed [m/s]")
        .x_label_formatter(&|&x| if planar || (0.0..count).contains(&x) { format!("{x:.0}") } else { String::new() })
        // Over the index, a label on every direction while they fit (else plotters labels every
        // other one and skips 0).
        .x_labels(if planar { 10 } else { (report.directions.len() + 1).min(26) })
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(plot_error)?;

    let mut keys: Vec<(String, Key)> = Vec::new();
    for (h, points) in &sets {
        let width = if *h == Hypothesis::Tmp { 3 } else { 2 };
        // The rigid TMP grey here: black is the optimal control.
        let rgb = if *h == Hypothesis::Tmp { RIGID } else { colour(*h) };
        let style = ShapeStyle::from(&rgb).stroke_width(width);
        chart.draw_series(LineSeries::new(points.iter().copied(), style)).map_err(plot_error)?;
        if curves.is_none() {
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 3, style.filled()))).map_err(plot_error)?;
        }
        keys.push((if *h == Hypothesis::Tmp { "tmp (rigid)".to_owned() } else { h.name().to_owned() }, Key::Line(style)));
    }
    // The OC curve: runs of consecutive converged directions (closed around the circle when all are).
    let oc_style = ShapeStyle::from(&BLACK).stroke_width(3);
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for &(x, y) in &oc {
        match y {
            Some(y) => runs.last_mut().expect("a run").push((x, y)),
            None => runs.push(Vec::new()),
        }
    }
    if planar && oc.len() > 2 && oc.iter().all(|(_, y)| y.is_some()) {
        close_circle(&mut runs[0], true);
    }
    for run in runs.iter().filter(|r| r.len() > 1) {
        chart.draw_series(LineSeries::new(run.iter().copied(), oc_style)).map_err(plot_error)?;
    }
    chart.draw_series(oc.iter().filter_map(|&(x, y)| y.map(|y| Circle::new((x, y), 5, BLACK.filled())))).map_err(plot_error)?;
    keys.push(("optimal control".to_owned(), Key::Marker));
    let failed: Vec<f64> = oc.iter().filter(|(_, y)| y.is_none()).map(|&(x, _)| x).collect();
    if !failed.is_empty() {
        let style = ShapeStyle::from(&NOT_CONVERGED).stroke_width(3);
        chart.draw_series(failed.iter().map(|&x| Cross::new((x, 0.0), 8, style))).map_err(plot_error)?;
        keys.push((format!("OC not converged ({})", failed.len()), Key::Cross));
    }
    draw_keys(&legend_area, &keys)
}

/// Appends the first point again one turn later, so that a curve over the angle closes at 360°.
fn close_circle(points: &mut Vec<(f64, f64)>, closed: bool) {
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    if closed {
        if let Some(&(x, y)) = points.first() {
            points.push((x + 360.0, y));
        }
    }
}

/// The legend in the strip right of the chart: one entry per line, framed.
fn draw_keys(area: &DrawingArea<SVGBackend<'_>, Shift>, keys: &[(String, Key)]) -> Result<()> {
    let (left, top, row) = (8, 50, 24);
    let height = row * keys.len() as i32 + 12;
    area.draw(&Rectangle::new([(left - 4, top - 16), (LEGEND_WIDTH as i32 - 8, top - 16 + height)], BLACK.stroke_width(1)))
        .map_err(plot_error)?;
    for (i, (label, key)) in keys.iter().enumerate() {
        let y = top + row * i as i32;
        match key {
            Key::Line(style) => area.draw(&PathElement::new(vec![(left + 2, y), (left + 30, y)], *style)).map_err(plot_error)?,
            Key::Marker => {
                area.draw(&PathElement::new(vec![(left + 2, y), (left + 30, y)], BLACK.stroke_width(3))).map_err(plot_error)?;
                area.draw(&Circle::new((left + 16, y), 5, BLACK.filled())).map_err(plot_error)?;
            }
            Key::Cross => area.draw(&Cross::new((left + 16, y), 8, NOT_CONVERGED.stroke_width(3))).map_err(plot_error)?,
        }
        area.draw(&Text::new(label.clone(), (left + 40, y - 8), ("sans-serif", 15).into_font())).map_err(plot_error)?;
    }
    Ok(())
}
