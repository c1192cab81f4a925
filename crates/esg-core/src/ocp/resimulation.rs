//! Re-simulating a solved trajectory from its controls, shared by the speed and the braking solvers:
//! how close it comes to the deflection bound between the nodes, and how far the terminal state moves
//! when the integrator is refined.

use super::check_points::ratios_from_deflections;
use super::integrator::ElasticDynamics;
use super::solution::Trajectory;
use crate::error::Result;

/// Per interval of `trajectory` (final time `final_time`), the deflections θᵢ − qᵢ at every
/// interior check point (row b = j n + i) — the integrator's sub-step deflections with `substeps`
/// RK4 steps, each interval integrated from its node — or the integrator's error where it cannot
/// integrate the interval. A solve re-simulates its trajectory once, for both
/// [`largest_deflection`] and [`deflection_ratios`].
pub(crate) fn substep_deflections(
    dynamics: &mut ElasticDynamics,
    trajectory: &Trajectory,
    final_time: f64,
    substeps: usize,
) -> Vec<Result<Vec<f64>>> {
    let tr = trajectory;
    (0..tr.w.len())
        .map(|k| {
            let x: Vec<f64> = tr.theta[k].iter().chain(&tr.q[k]).chain(&tr.qd[k]).copied().collect();
            dynamics.interval(&x, &tr.w[k], final_time, tr.w.len(), substeps).map(|(_, sub)| sub)
        })
        .collect()
}

/// The largest |θᵢ − qᵢ| and the largest |θᵢ − qᵢ| / φmax,ᵢ (φmax = `max_deflection`) over the
/// nodes of `trajectory` and the sub-step deflections `between` ([`substep_deflections`]; an
/// interval that could not be integrated counts with its nodes only).
pub(crate) fn largest_deflection(trajectory: &Trajectory, between: &[Result<Vec<f64>>], max_deflection: &[f64]) -> (f64, f64) {
    let n = max_deflection.len();
    let nodes = trajectory.theta.iter().zip(&trajectory.q).flat_map(|(t, q)| t.iter().zip(q).enumerate().map(|(i, (t, q))| (i, t - q)));
    let interior = between.iter().flatten().flat_map(|sub| sub.iter().enumerate().map(|(b, d)| (b % n, *d)));
    nodes.chain(interior).fold((0.0f64, 0.0f64), |(abs, ratio), (i, d)| (abs.max(d.abs()), ratio.max(d.abs() / max_deflection[i])))
}

/// Per interval, |θᵢ − qᵢ| / φmax,ᵢ at every interior check point of the sub-step deflections
/// `between` ([`substep_deflections`]), for [`super::check_points::CheckPoints::impose_violated`];
/// the integrator's error if an interval could not be integrated.
pub(crate) fn deflection_ratios(between: Vec<Result<Vec<f64>>>, max_deflection: &[f64]) -> Result<Vec<Vec<f64>>> {
    between.into_iter().map(|sub| Ok(ratios_from_deflections(&sub?, max_deflection))).collect()
}

/// maxᵢ |x_N,i^(S) − x_N,i^(2S)| / sᵢ: the terminal states simulated from `start` = [θ₀, q₀, q̇₀]
/// with the piecewise-constant `controls` over `final_time`, with S = `substeps` and 2S RK4 steps
/// per interval, compared in the units `scales` (3n) of the state.
pub(crate) fn discretization_error(
    dynamics: &mut ElasticDynamics,
    start: &[f64],
    controls: &[Vec<f64>],
    final_time: f64,
    substeps: usize,
    scales: &[f64],
) -> Result<f64> {
    let mut simulate = |steps: usize| -> Result<Vec<f64>> {
        let mut x = start.to_vec();
        for w in controls {
            x = dynamics.interval(&x, w, final_time, controls.len(), steps)?.0;
        }
        Ok(x)
    };
    let coarse = simulate(substeps)?;
    let fine = simulate(2 * substeps)?;
    Ok(coarse.iter().zip(&fine).zip(scales).map(|((a, b), s)| (a - b).abs() / s).fold(0.0, f64::max))
}
