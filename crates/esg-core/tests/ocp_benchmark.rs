//! A measurement, not a check (ignored by default): the optimal-control verifier on the paper's 3R
//! (K = 500 Nm/rad, φmax = 8°, θ̇max = 2 rad/s, axes xy, default `OcpSettings`: N = 40, 6 RK4
//! sub-steps, R = 0.1 I, ε = 10⁻³) at `ESG_OCP_DIRECTIONS` (default 4) evenly spaced directions,
//! both senses, a chain of warm starts around the circle (`sweep_directions`, both orders).
//! Prints per solve the status, iterations, seconds, the OC speed beside every hypothesis, and the
//! median seconds and iterations.
//!
//! `cargo test --release -p esg-core --test ocp_benchmark -- --ignored --nocapture`
//! (`ESG_OCP_CONFIG=140,-100,-100` for another configuration, in degrees; `ESG_OCP_NODES_ONLY=1`
//! imposes the deflection bound at the nodes only, to see what the interior check points cost).

mod common;

use esg_core::ocp::{sweep_directions, OcpProblem, OcpSettings};
use esg_core::{AnalysisOptions, ElasticJoints, Hypothesis, Method, Sense, VelocityAnalysis};

#[test]
#[ignore]
fn planar3r_directions() {
    let robot = common::planar3r();
    let q_deg: Vec<f64> = std::env::var("ESG_OCP_CONFIG")
        .map(|s| s.split(',').map(|v| v.trim().parse().unwrap()).collect())
        .unwrap_or_else(|_| vec![110.0, -70.0, -70.0]);
    let q = common::deg(&q_deg);
    let count: usize = std::env::var("ESG_OCP_DIRECTIONS").ok().and_then(|v| v.parse().ok()).unwrap_or(4);
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let axes: esg_core::TaskAxes = "xy".parse().unwrap();
    let analysis =
        VelocityAnalysis::new(&robot, &q, &AnalysisOptions::builder().springs(springs.clone()).axes(axes.clone()).build()).unwrap();
    let settings = OcpSettings::builder().substep_deflection(std::env::var("ESG_OCP_NODES_ONLY").is_err()).build().unwrap();
    let directions: Vec<Vec<f64>> = (0..count)
        .map(|d| {
            let a = 2.0 * std::f64::consts::PI * d as f64 / count as f64;
            vec![a.cos(), a.sin()]
        })
        .collect();
    for sense in Sense::ALL {
        let template = OcpProblem::new(&robot, &q, &springs, &[2.0; 3], &axes, &[1.0, 0.0], sense).unwrap();
        let start = std::time::Instant::now();
        let solutions = sweep_directions(&template, &directions, &settings).unwrap();
        let total = start.elapsed().as_secs_f64();
        let hypotheses: Vec<Hypothesis> = Hypothesis::ALL.iter().copied().filter(|h| h.is_defined_in(sense)).collect();
        println!("{q_deg:?} {sense:?}: sweep of {count} directions in {total:.1} s (both orders); hypotheses {hypotheses:?}");
        let mut seconds = Vec::new();
        let mut iterations = Vec::new();
        let mut errors = vec![Vec::new(); hypotheses.len()];
        for (u, s) in directions.iter().zip(&solutions) {
            let speeds: Vec<f64> =
                hypotheses.iter().map(|&h| analysis.velocity_set(h, sense).unwrap().radial_speed(u, Method::Geometric).unwrap()).collect();
            seconds.push(s.seconds);
            iterations.push(s.iterations as f64);
            let oc = s.speed().ok();
            if let Some(oc) = oc {
                for (e, v) in errors.iter_mut().zip(&speeds) {
                    e.push(100.0 * (v - oc).abs() / oc);
                }
            }
            println!(
                "  {:6.1}°: {:?} {:3} it {:.3} s ({:.3} s evaluations, {} QPs, {} on the predicted active set, {} KKT factorizations) t_f {:.3} OC {} | {}",
                u[1].atan2(u[0]).to_degrees(),
                s.status,
                s.iterations,
                s.seconds,
                s.evaluation_seconds,
                s.counts.qp_solves,
                s.counts.qp_active_set_solves,
                s.counts.qp_iterations,
                s.final_time,
                oc.map_or("  --  ".into(), |v| format!("{v:.4}")),
                speeds.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(" ")
            );
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        println!("  median {:.3} s, {} iterations (of the kept solves)", median(&mut seconds), median(&mut iterations));
        for (h, e) in hypotheses.iter().zip(&errors) {
            println!("  MAPE {h:?}: {:.1} % over {} converged directions", e.iter().sum::<f64>() / e.len().max(1) as f64, e.len());
        }
    }
}

/// The 7-DOF arm of `data/arm7.urdf` (φmax = 8° on every joint, its URDF motor limits, axes xyz)
/// at a configuration away from singularities, one direction per sense: status, iterations,
/// seconds (a measurement; ignored by default). `ESG_OCP_STIFFNESS=500` (or a list) sets K.
///
/// The default stiffness is K = [500, 500, 500, 500, 20, 20, 1] Nm/rad, scaled down on the wrist:
/// with K = 500 Nm/rad on every joint the wrist's link inertias (M₇₇ = 7.6·10⁻⁴ kg m²) put a mode
/// at 832 rad/s (period 7.5 ms) at this configuration, shorter than two shooting intervals of
/// N = 40 over t_f ≈ 0.5 s, which piecewise-constant controls cannot resolve: the SQP crept
/// upwards without converging (300 iterations, last iterate 5.4 m/s). With the wrist scaled every
/// mode is below 40 rad/s. Measured (release, `esg verify` on the same problem, the 2-core machine
/// shared with one other job): weak sense converged, 4.311 m/s (TMP 1.203, H1a 4.932, H2c 6.481),
/// 120 SQP iterations, 44 s; strong sense converged, 1.944 m/s (TMP 0.706, H1a 2.598, H2c 2.855),
/// 58 iterations, 9.7 s.
#[test]
#[ignore]
fn arm7_one_direction() {
    let robot = common::arm7();
    let q = vec![0.3, 0.6, -0.2, -1.2, 0.4, 0.8, 0.1];
    let stiffness: Vec<f64> = std::env::var("ESG_OCP_STIFFNESS")
        .map(|s| s.split(',').map(|v| v.trim().parse().unwrap()).collect())
        .unwrap_or_else(|_| vec![500.0, 500.0, 500.0, 500.0, 20.0, 20.0, 1.0]);
    let springs = ElasticJoints::from_stiffness(&robot, &stiffness, &[8f64.to_radians()]).unwrap();
    let limits = robot.motor_velocity_limits(None).unwrap();
    let axes = esg_core::TaskAxes::xyz();
    let settings = OcpSettings::default();
    let analysis =
        VelocityAnalysis::new(&robot, &q, &AnalysisOptions::builder().springs(springs.clone()).axes(axes.clone()).build()).unwrap();
    let u = [0.6, 0.0, 0.8];
    for sense in Sense::ALL {
        let solution = esg_core::ocp::verify_direction(&robot, &q, &springs, &limits, &axes, &u, sense, &settings).unwrap();
        let tmp = analysis.velocity_set(Hypothesis::Tmp, sense).unwrap().radial_speed(&u, Method::Geometric).unwrap();
        let h2c = analysis.velocity_set(Hypothesis::H2c, sense).unwrap().radial_speed(&u, Method::Geometric).unwrap();
        println!(
            "arm7 {sense:?}: {:?}, {} iterations, {:.2} s ({:.2} s evaluations), t_f {:.3} s, speed {:.4} m/s (TMP {tmp:.4}, H2c {h2c:.4}), RK4 steps {}, discretization error {:.1e}",
            solution.status,
            solution.iterations,
            solution.seconds,
            solution.evaluation_seconds,
            solution.final_time,
            solution.speed_at_last_iterate(),
            solution.trajectory.substeps,
            solution.discretization_error
        );
    }
}
