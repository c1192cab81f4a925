//! Re-simulating a solved trajectory from its controls, shared by the speed and the braking solvers:
//! how close it comes to the deflection bound between the nodes, and how far the terminal state moves
//! when the integrator is refined.

use super::check_points::ratios_from_deflections;
use super::integrator::ElasticDynamics;
use super::settings::OcpSettings;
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

/// The sub-steps of the next refinement of a converged solve on `substeps` sub-steps whose
/// discretization error is `error`, after `refinements` refinements ([`refined_substeps`]); `None`
/// when the error meets [`OcpSettings::discretization_tolerance`], when
/// [`OcpSettings::max_refinements`] are used up, or when the grid is already
/// [`OcpSettings::finest_substeps`]. Shared by the speed and the braking solvers.
pub(crate) fn refinement(settings: &OcpSettings, substeps: usize, refinements: usize, error: f64) -> Option<usize> {
    let (tolerance, finest) = (settings.discretization_tolerance(), settings.finest_substeps());
    let accurate = error <= tolerance || refinements == settings.max_refinements() || substeps >= finest;
    (!accurate).then(|| refined_substeps(substeps, error, tolerance, finest))
}

/// The sub-steps per interval at which the RK4 error model predicts the discretization error
/// `error` of S = `substeps` steps to fall to half of `tolerance`:
///
/// S′ = ⌈S (2 e / tol)^¼⌉, since RK4's global error falls as S⁻⁴,
///
/// at least S + 1 and at most `finest`. The factor 2 is the margin for the controls, which move
/// when the problem is solved again on the new grid. Doubling instead (S′ = 2S, the rule before
/// this one) took the paper's 3R at [70, 30, 30]° to 24 sub-steps where 15 to 22 met the
/// tolerance; with this rule its 20-direction sweep took 0.92× the time, Fig. 5 0.67× and 0.91× in
/// two pairs of runs (docs/verify-performance.md, "Sub-steps as many as the error needs").
pub(crate) fn refined_substeps(substeps: usize, error: f64, tolerance: f64, finest: usize) -> usize {
    let predicted = substeps as f64 * (2.0 * error / tolerance).powf(0.25);
    // A NaN or infinite estimate asks for the finest grid (`as` saturates: +∞ → usize::MAX).
    let predicted = if predicted.is_nan() { usize::MAX } else { predicted.ceil() as usize };
    predicted.clamp(substeps + 1, finest.max(substeps + 1))
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::robot::{ChainOptions, Robot};

    /// The predicted sub-steps meet the tolerance when the controls stay fixed: the paper's 3R
    /// from rest at [110, −70, −70]°, 40 intervals of motor velocities alternating ±2 rad/s over
    /// 1.2 s, the tolerance 1/20 of the error at 6 steps — a difference of RK4's own simulations,
    /// so this checks the fourth-order rate the prediction assumes.
    #[test]
    fn predicted_substeps_meet_the_tolerance_with_fixed_controls() {
        let urdf = format!("{}/../../data/planar3r.urdf", env!("CARGO_MANIFEST_DIR"));
        let robot = Arc::new(Robot::from_urdf_file(&urdf, &ChainOptions::default()).unwrap());
        let mut dynamics = ElasticDynamics::new(robot, &[500.0; 3], &[0.0; 3]).unwrap();
        let q: Vec<f64> = [110.0f64, -70.0, -70.0].iter().map(|d| d.to_radians()).collect();
        let start: Vec<f64> = q.iter().chain(&q).copied().chain([0.0; 3]).collect();
        let controls: Vec<Vec<f64>> = (0..40).map(|k| vec![if k % 4 < 2 { 2.0 } else { -2.0 }, 2.0 - 0.1 * k as f64, -1.5]).collect();
        let mut error = |steps| discretization_error(&mut dynamics, &start, &controls, 1.2, steps, &[1.0; 9]).unwrap();
        let coarse = error(6);
        let tolerance = coarse / 20.0;
        let refined = refined_substeps(6, coarse, tolerance, 1000);
        // (2 · 20)^¼ · 6 = 15.1: more than one doubling, less than two.
        assert!(refined > 12 && refined < 24, "{refined} sub-steps");
        let at_refined = error(refined);
        assert!(at_refined <= tolerance, "error {at_refined:e} at {refined} sub-steps, tolerance {tolerance:e}");
        // One doubling would not have met it: the prediction is needed, not a lucky margin.
        assert!(error(12) > tolerance, "12 sub-steps already meet the tolerance");
    }

    #[test]
    fn predicted_substeps_stay_between_one_more_and_the_finest() {
        assert_eq!(refined_substeps(6, 2.01e-4, 2e-4, 24), 8, "⌈6 · 2.01^¼⌉ = ⌈7.14⌉");
        assert_eq!(refined_substeps(6, 1e-9, 2e-4, 24), 7, "at least one more sub-step");
        assert_eq!(refined_substeps(6, 1.0, 2e-4, 24), 24, "at most the finest grid");
        assert_eq!(refined_substeps(6, f64::NAN, 2e-4, 24), 24, "an estimate that is not a number asks for the finest grid");
        assert_eq!(refined_substeps(6, f64::INFINITY, 2e-4, 24), 24);
        assert_eq!(refined_substeps(24, 1.0, 2e-4, 24), 25, "a finest grid already reached still adds one");
    }
}
