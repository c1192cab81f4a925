//! Re-simulating a solved trajectory from its controls, shared by the speed and the braking solvers:
//! which intervals break the deflection bound between the nodes, and how far the terminal state moves
//! when the integrator is refined.

use super::integrator::ElasticDynamics;
use super::solution::Trajectory;
use crate::error::Result;

/// A check point counts as violated when |θᵢ − qᵢ| exceeds φmax,ᵢ by more than this fraction.
pub(crate) const CHECK_POINT_SLACK: f64 = 1e-4;

/// The intervals of `trajectory` (final time `final_time`) whose interior check points — the
/// integrator's sub-step deflections with `substeps` RK4 steps — exceed (1 + [`CHECK_POINT_SLACK`])
/// φmax,ᵢ somewhere.
pub(crate) fn violated_intervals(
    dynamics: &mut ElasticDynamics,
    max_deflection: &[f64],
    trajectory: &Trajectory,
    final_time: f64,
    substeps: usize,
) -> Result<Vec<usize>> {
    let n = max_deflection.len();
    let tr = trajectory;
    let mut out = Vec::new();
    for k in 0..tr.w.len() {
        let x: Vec<f64> = tr.theta[k].iter().chain(&tr.q[k]).chain(&tr.qd[k]).copied().collect();
        let (_, sub) = dynamics.interval(&x, &tr.w[k], final_time, tr.w.len(), substeps)?;
        if sub.iter().enumerate().any(|(b, d)| d.abs() > (1.0 + CHECK_POINT_SLACK) * max_deflection[b % n]) {
            out.push(k);
        }
    }
    Ok(out)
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
