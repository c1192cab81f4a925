//! The verifier with Newton's step on the QP's active set (`OcpSettingsBuilder::eqp_step`,
//! `optim::eqp`) against the default solve (QP steps on the Euler-model Hessian) on the paper's 3R
//! (K = 500 Nm/rad, φmax = 8°, θ̇max = 2 rad/s, [110, −70, −70]°, strong sense, direction 90°): the
//! same OC speed, in fewer SQP iterations; and the settings refuse the EQP step without the exact
//! Hessian.

mod common;

use esg_core::ocp::{verify_direction, NlpMethod, OcpHessian, OcpSettings};
use esg_core::{ElasticJoints, Sense};

#[test]
fn eqp_steps_reach_the_same_speed_in_fewer_iterations() {
    let robot = common::planar3r();
    let q_d = common::deg(&[110.0, -70.0, -70.0]);
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let (limits, axes, u) = ([2.0; 3], "xy".parse().unwrap(), [0.0, 1.0]);
    let solve = |settings: &OcpSettings| verify_direction(&robot, &q_d, &springs, &limits, &axes, &u, Sense::Strong, settings).unwrap();
    let default = solve(&OcpSettings::default());
    let newton = solve(&OcpSettings::builder().hessian(OcpHessian::Exact).eqp_step(true).build().unwrap());
    println!(
        "default: {} iterations, {:.6} m/s, {:.2} s; EQP steps: {} iterations ({} Newton, {} curvature steps in the last solve), {:.6} m/s, {:.2} s",
        default.iterations,
        default.speed().unwrap(),
        default.seconds,
        newton.iterations,
        newton.counts.eqp_steps,
        newton.counts.curvature_steps,
        newton.speed().unwrap(),
        newton.seconds
    );
    let (a, b) = (default.speed().unwrap(), newton.speed().unwrap());
    // The two solves stop at tolerance 10⁻⁴ on stationarity, with Hessians of different
    // discretizations: the speeds agree to 10⁻⁵ relative (6·10⁻⁶ when written).
    assert!((a - b).abs() < 1e-4 * a, "{a} vs {b}");
    assert!(newton.iterations < default.iterations, "{} iterations with EQP steps, {} without", newton.iterations, default.iterations);
}

#[test]
fn eqp_step_needs_the_exact_hessian() {
    assert!(OcpSettings::builder().eqp_step(true).build().is_err());
    assert!(OcpSettings::builder().hessian(OcpHessian::GaussNewton).eqp_step(true).build().is_err());
    assert!(OcpSettings::builder().hessian(OcpHessian::Exact).eqp_step(true).build().unwrap().eqp_step());
}

/// A measurement, not a check (ignored by default): cold solves of the 3R at [110, −70, −70]°,
/// directions 0°, 90°, 180°, 270°, both senses, default settings against the exact Hessian with EQP
/// steps and against the interior-point method (`NlpMethod::InteriorPoint`, exact Hessian) —
/// iterations (all solves of a direction: check-point rounds, refinements, polish) and seconds, one
/// after the other on one thread.
///
/// `cargo test --release -p esg-core --test ocp_eqp_step -- --ignored --nocapture`
#[test]
#[ignore]
fn four_directions_both_senses() {
    let robot = common::planar3r();
    let q_d = common::deg(&[110.0, -70.0, -70.0]);
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let (limits, axes) = ([2.0; 3], "xy".parse().unwrap());
    let variants = [
        ("default (Euler-model Hessian, QP steps)", OcpSettings::default()),
        ("exact Hessian, QP steps", OcpSettings::builder().hessian(OcpHessian::Exact).build().unwrap()),
        ("exact Hessian, EQP steps", OcpSettings::builder().hessian(OcpHessian::Exact).eqp_step(true).build().unwrap()),
        (
            "interior point, exact Hessian",
            OcpSettings::builder().hessian(OcpHessian::Exact).nlp_method(NlpMethod::InteriorPoint).build().unwrap(),
        ),
    ];
    println!("| sense | direction | {} |", variants.iter().map(|(name, _)| *name).collect::<Vec<_>>().join(" | "));
    let mut totals = [(0usize, 0.0f64); 4];
    for sense in [Sense::Weak, Sense::Strong] {
        for degrees in [0.0f64, 90.0, 180.0, 270.0] {
            let u = [degrees.to_radians().cos(), degrees.to_radians().sin()];
            let mut cells = Vec::new();
            for (v, (_, settings)) in variants.iter().enumerate() {
                let s = verify_direction(&robot, &q_d, &springs, &limits, &axes, &u, sense, settings).unwrap();
                let speed = s.speed().map_or("not converged".to_owned(), |v| format!("{v:.5} m/s"));
                cells.push(format!("{} it, {:.2} s, {speed}", s.iterations, s.seconds));
                totals[v].0 += s.iterations;
                totals[v].1 += s.seconds;
            }
            println!("| {sense:?} | {degrees}° | {} |", cells.join(" | "));
        }
    }
    println!("| total | | {} |", totals.map(|(it, s)| format!("{it} it, {s:.1} s")).join(" | "));
}
