//! `esg joint --plot` and `--plot-design`: the phase plane of a visco-elastic joint (paper 001 Figs. 2,
//! 4, 5, 7, 8) and the design chart in the (√e_SL, D) plane (Figs. 3 and 10).

use anyhow::{anyhow, Result};
use esg_core::joint::{sqrt_esl_b12, sqrt_esl_r12, sqrt_esl_r23, sqrt_esl_subset_boundary, SwitchingCurve, ViscoElasticJoint};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

const REACHABLE: RGBColor = RGBColor(31, 119, 180);
const BRAKABLE: RGBColor = RGBColor(214, 39, 40);
const TRAJECTORY: RGBColor = RGBColor(44, 160, 44);
const BRAKING_TRAJECTORY: RGBColor = RGBColor(255, 127, 14);

/// √e_SL of a case boundary as a function of the damping ratio D (`None` where it does not exist).
type BoundaryCurve = Box<dyn Fn(f64) -> Option<f64>>;

fn plot_error(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("drawing the plot: {e}")
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A legend entry: a short line in the series' style.
fn legend_line(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
}

/// The legend box of every panel: white, framed, at `position`.
fn draw_legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, position: SeriesLabelPosition) -> Result<()> {
    chart.configure_series_labels().position(position).background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(plot_error)
}

/// The phase plane (q̇, φ): the boundaries of the reachable set R (from rest) and of the brakable set B
/// (to rest), the switching curves S_r and S_b (dashed), the deflection limits, and — for a state —
/// the time-optimal trajectories from rest to it and from it to rest.
pub fn render_phase_plane(joint: &ViscoElasticJoint, state: Option<[f64; 2]>, deg: bool) -> Result<String> {
    let phi_scale = if deg { 180.0 / std::f64::consts::PI } else { 1.0 };
    let scaled = |p: &[f64; 2]| (p[0], p[1] * phi_scale);
    let reachable: Vec<(f64, f64)> = joint.reachable_boundary(400).iter().map(scaled).collect();
    let brakable: Vec<(f64, f64)> = joint.brakable_boundary(400).iter().map(scaled).collect();
    let (mut x_max, mut y_max) = (joint.max_speed().speed, joint.phi_max() * phi_scale);
    for &(x, y) in reachable.iter().chain(&brakable) {
        x_max = x_max.max(x.abs());
        y_max = y_max.max(y.abs());
    }
    if let Some(s) = state {
        x_max = x_max.max(s[0].abs());
        y_max = y_max.max((s[1] * phi_scale).abs());
    }
    // Room above the deflection limit for the legend.
    let (x_max, y_max) = (x_max * 1.15, y_max * 1.9);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let caption = format!(
            "joint: D = {:.3}, √e_SL = {:.3} — {} / {} (region {})",
            joint.damping_ratio(),
            joint.sqrt_esl(),
            joint.reaching_case(),
            joint.braking_case(),
            joint.design_region()
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(-x_max..x_max, -y_max..y_max)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc("link speed q̇ [rad/s]")
            .y_desc(if deg { "deflection φ [deg]" } else { "deflection φ [rad]" })
            .draw()
            .map_err(plot_error)?;
        let limit = joint.phi_max() * phi_scale;
        for y in [limit, -limit] {
            chart.draw_series(LineSeries::new([(-x_max, y), (x_max, y)], BLACK.mix(0.4))).map_err(plot_error)?;
        }
        let closed = |mut p: Vec<(f64, f64)>| {
            if let Some(&first) = p.first() {
                p.push(first);
            }
            p
        };
        let reach_style = ShapeStyle::from(&REACHABLE).stroke_width(2);
        chart
            .draw_series(LineSeries::new(closed(reachable), reach_style))
            .map_err(plot_error)?
            .label("boundary of R (reachable from rest)")
            .legend(legend_line(reach_style));
        let brake_style = ShapeStyle::from(&BRAKABLE).stroke_width(2);
        chart
            .draw_series(LineSeries::new(closed(brakable), brake_style))
            .map_err(plot_error)?
            .label("boundary of B (brakable to rest)")
            .legend(legend_line(brake_style));
        for (which, colour, name) in [(SwitchingCurve::Reaching, REACHABLE, "S_r"), (SwitchingCurve::Braking, BRAKABLE, "S_b")] {
            let style = ShapeStyle::from(&colour.mix(0.7)).stroke_width(1);
            for (k, branch) in joint.switching_curve(which, 6, 80).iter().enumerate() {
                let points: Vec<(f64, f64)> = branch.iter().map(scaled).filter(|(x, y)| x.abs() <= x_max && y.abs() <= y_max).collect();
                let series = chart.draw_series(DashedLineSeries::new(points, 6, 4, style)).map_err(plot_error)?;
                if k == 0 {
                    series.label(format!("switching curve {name}")).legend(legend_line(style));
                }
            }
        }
        if let Some(s) = state {
            let mark = scaled(&s);
            chart.draw_series([Circle::new(mark, 5, BLACK.filled())]).map_err(plot_error)?;
            let trajectories = [
                (joint.simulate_reaching(s), TRAJECTORY, "time-optimal reach from rest"),
                (joint.simulate_braking(s), BRAKING_TRAJECTORY, "time-optimal braking to rest"),
            ];
            for (trajectory, colour, name) in trajectories {
                let Some(trajectory) = trajectory else { continue };
                let points: Vec<(f64, f64)> = trajectory.sample(joint, 600).iter().map(|(_, x, _)| scaled(x)).collect();
                let style = ShapeStyle::from(&colour).stroke_width(2);
                chart
                    .draw_series(LineSeries::new(points, style))
                    .map_err(plot_error)?
                    .label(format!("{name} ({:.4} s)", trajectory.time))
                    .legend(legend_line(style));
            }
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        root.present().map_err(plot_error)?;
    }
    Ok(svg)
}

/// The design chart: the case boundaries (25) r1|r2, (27) r2|r3, (28) b1|b2 and the R ⊂ B boundary over
/// the damping ratio, with this joint marked.
pub fn render_design_chart(joint: &ViscoElasticJoint) -> Result<String> {
    let e_max = (joint.sqrt_esl() * 1.3).max(4.0);
    let damping: Vec<f64> = (0..=400).map(|k| k as f64 / 400.0 * 0.995).collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let mut chart = ChartBuilder::on(&root)
            .caption("design regions of a visco-elastic joint (paper 001, Figs. 3 and 10)", ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..e_max, 0.0..1.0)
            .map_err(plot_error)?;
        chart.configure_mesh().x_desc("√e_SL = ω φmax / u_max").y_desc("damping ratio D").draw().map_err(plot_error)?;
        let curves: [(&str, RGBColor, BoundaryCurve); 4] = [
            ("(25) r1 | r2", RGBColor(31, 119, 180), Box::new(|d| Some(sqrt_esl_r12(d)))),
            ("(27) r2 | r3", RGBColor(44, 160, 44), Box::new(|d| Some(sqrt_esl_r23(d)))),
            ("(28) b1 | b2", RGBColor(214, 39, 40), Box::new(|d| Some(sqrt_esl_b12(d)))),
            // Where R ⊂ B holds for every √e_SL the bisection ends at its lower end (1e-6): no boundary.
            ("R ⊂ B boundary (numerical)", RGBColor(148, 103, 189), Box::new(|d| sqrt_esl_subset_boundary(d).filter(|&e| e > 1e-5))),
        ];
        for (name, colour, curve) in curves {
            let points: Vec<(f64, f64)> =
                damping.iter().filter_map(|&d| curve(d).filter(|e| e.is_finite() && *e <= e_max).map(|e| (e, d))).collect();
            let style = ShapeStyle::from(&colour).stroke_width(2);
            chart.draw_series(LineSeries::new(points, style)).map_err(plot_error)?.label(name).legend(legend_line(style));
        }
        let mark = (joint.sqrt_esl(), joint.damping_ratio());
        chart
            .draw_series([Circle::new(mark, 6, BLACK.filled())])
            .map_err(plot_error)?
            .label(format!("this joint (region {})", joint.design_region()))
            .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.filled()));
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        root.present().map_err(plot_error)?;
    }
    Ok(svg)
}

/// `esg brake --plot`: joint speeds q̇_i(t), deflections φ_i(t) = θ_i − q_i and motor velocities θ̇_i(t)
/// of the braking run, one panel each, with the limits ±θ̇max_i and ±φmax_i dashed.
pub fn render_braking(
    joint_names: &[String],
    outcome: &esg_core::control::BrakingOutcome,
    phi_max: &[f64],
    motor_limits: &[f64],
) -> Result<String> {
    let samples = &outcome.trajectory;
    let t_end = samples.last().map_or(1e-3, |s| s.t).max(1e-3);
    let palette = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(23, 190, 207),
    ];
    type Series = fn(&esg_core::control::TrajectorySample, usize) -> f64;
    let panels: [(&str, Series, &[f64]); 3] = [
        ("joint speed q̇ [rad/s]", |s, i| s.qd[i], &[]),
        ("deflection φ = θ − q [rad]", |s, i| s.theta[i] - s.q[i], phi_max),
        ("motor velocity θ̇ [rad/s]", |s, i| s.theta_dot[i], motor_limits),
    ];
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 900)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        for ((label, value, limits), area) in panels.into_iter().zip(root.split_evenly((3, 1))) {
            let extent = samples
                .iter()
                .flat_map(|s| (0..joint_names.len()).map(move |i| value(s, i).abs()))
                .chain(limits.iter().copied())
                .fold(1e-9, f64::max)
                * 1.1;
            let mut chart = ChartBuilder::on(&area)
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..t_end, -extent..extent)
                .map_err(plot_error)?;
            chart.configure_mesh().x_desc("t [s]").y_desc(label).draw().map_err(plot_error)?;
            for (i, name) in joint_names.iter().enumerate() {
                let colour = palette[i % palette.len()];
                let style = ShapeStyle::from(&colour).stroke_width(2);
                let points: Vec<(f64, f64)> = samples.iter().map(|s| (s.t, value(s, i))).collect();
                chart.draw_series(LineSeries::new(points, style)).map_err(plot_error)?.label(name.clone()).legend(legend_line(style));
                if let Some(&limit) = limits.get(i) {
                    for y in [limit, -limit] {
                        chart
                            .draw_series(DashedLineSeries::new([(0.0, y), (t_end, y)], 5, 4, colour.mix(0.5).into()))
                            .map_err(plot_error)?;
                    }
                }
            }
            draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        root.present().map_err(plot_error)?;
    }
    Ok(svg)
}
