//! Re-simulating a solved trajectory from its controls, shared by the speed and the braking solvers:
//! how close it comes to the deflection bound between the nodes, and how far the terminal state moves
//! when the integrator is refined.

use super::check_points::ratios_from_deflections;
use super::integrator::ElasticDynamics;
use super::solution::Trajectory;
use crate::error::Result;

/// Per interval of `trajectory` (final time `final_time`), |θᵢ − qᵢ| / φmax,ᵢ at every interior
/// check point — the integrator's sub-step deflections with `substeps` RK4 steps, each interval
/// integrated from its node — for [`super::check_points::CheckPoints::impose_violated`].
pub(crate) fn deflection_ratios(
    dynamics: &mut ElasticDynamics,
    max_deflection: &[f64],
    trajectory: &Trajectory,
    final_time: f64,
    substeps: usize,
) -> Result<Vec<Vec<f64>>> {
    let tr = trajectory;
    (0..tr.w.len())
        .map(|k| {
            let x: Vec<f64> = tr.theta[k].iter().chain(&tr.q[k]).chain(&tr.qd[k]).copied().collect();
            let (_, sub) = dynamics.interval(&x, &tr.w[k], final_time, tr.w.len(), substeps)?;
            Ok(ratios_from_deflections(&sub, max_deflection))
        })
        .collect()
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
