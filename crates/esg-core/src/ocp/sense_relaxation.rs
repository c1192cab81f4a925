//! The weak problem relaxes the strong one: the same objective and dynamics, and the strong sense's
//! terminal rows without J_ω(q_d) q̇(t_f) = 0 (paper 000, Sec. II: V_strong ⊆ V_weak). A strong
//! solution is therefore feasible for the weak problem, and a weak optimum's objective is at most the
//! strong one's. A weak solve above it has stopped at a worse local optimum of the non-convex problem;
//! it is solved again from the strong solution, and the better of the two kept. Measured on paper
//! 000's Fig. 5 (README): 4 of the 100 weak solves at [140, −100, −100]° were replaced, none at
//! [110, −70, −70]°. The fact is about objectives, not speeds: in 3 of the 300 directions the weak
//! speed stays up to 0.18 % below the strong one at a lower weak objective (the weights ε t_f and
//! ∫ ½ wᵀRw trade speed for time and motor effort).

use super::problem::OcpProblem;
use super::settings::OcpSettings;
use super::solution::OcpSolution;
use super::solve::solve;
use crate::error::Result;
use crate::parallel::try_map;

/// A weak objective counts as above the strong one when it exceeds it by more than this fraction of
/// the problem's speed unit ([`OcpProblem::speed_scale`]; the objective is a speed plus the weights'
/// terms).
pub(crate) const RELAXATION_SLACK: f64 = 1e-6;

/// Per direction i, re-solves `weak_problems[i]` from `strong[i]` where that converged and `weak[i]`
/// did not, or converged to an objective above the strong one's (by more than
/// [`RELAXATION_SLACK`]); replaces `weak[i]` by the re-solve if it converged to a lower objective.
/// Returns the number of re-solves.
pub(crate) fn resolve_weak_from_strong(
    weak_problems: &[OcpProblem],
    weak: &mut [OcpSolution],
    strong: &[OcpSolution],
    settings: &OcpSettings,
) -> Result<usize> {
    let above = |i: usize| {
        let (w, s) = (&weak[i], &strong[i]);
        s.is_converged() && (!w.is_converged() || w.objective > s.objective + RELAXATION_SLACK * weak_problems[i].speed_scale())
    };
    let indices: Vec<usize> = (0..weak.len().min(strong.len())).filter(|&i| above(i)).collect();
    let resolved = try_map(&indices, |&i| solve(weak_problems[i].clone(), settings, Some(&strong[i])))?;
    for (&i, solution) in indices.iter().zip(resolved) {
        if solution.is_converged() && (!weak[i].is_converged() || solution.objective < weak[i].objective) {
            weak[i] = solution;
        }
    }
    Ok(indices.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{ChainOptions, Robot};
    use crate::sets::Sense;
    use crate::ElasticJoints;

    /// A weak solve stopped by its iteration limit, beside a converged strong one: it is solved again
    /// from the strong solution and ends at an objective no higher than the strong one's (the
    /// relaxation fact of the module documentation); a weak solve already below is left alone.
    #[test]
    fn a_weak_solve_above_the_strong_one_is_solved_again_from_it() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/planar3r.urdf");
        let robot = Robot::from_urdf_file(path, &ChainOptions::default()).unwrap();
        let q: Vec<f64> = [110f64, -70.0, -70.0].iter().map(|d| d.to_radians()).collect();
        let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
        let axes = "xy".parse().unwrap();
        let problem = |sense| OcpProblem::new(&robot, &q, &springs, &[2.0; 3], &axes, &[1.0, 0.0], sense).unwrap();
        let settings = OcpSettings::default();
        let strong = solve(problem(Sense::Strong), &settings, None).unwrap();
        assert!(strong.is_converged());
        let short = OcpSettings::builder().max_iterations(2).build().unwrap();
        let stopped = solve(problem(Sense::Weak), &short, None).unwrap();
        assert!(!stopped.is_converged());
        let weak_problems = [problem(Sense::Weak)];
        let mut weak = [stopped];
        let resolves = resolve_weak_from_strong(&weak_problems, &mut weak, std::slice::from_ref(&strong), &settings).unwrap();
        assert_eq!(resolves, 1);
        assert!(weak[0].is_converged(), "{:?}", weak[0].status);
        let slack = RELAXATION_SLACK * weak_problems[0].speed_scale();
        assert!(weak[0].objective <= strong.objective + slack, "weak {} vs strong {}", weak[0].objective, strong.objective);
        assert!(weak[0].speed_at_last_iterate() >= strong.speed_at_last_iterate() - 1e-6);
        let kept = weak[0].clone();
        assert_eq!(resolve_weak_from_strong(&weak_problems, &mut weak, std::slice::from_ref(&strong), &settings).unwrap(), 0);
        assert_eq!(weak[0].objective, kept.objective);
    }
}
