//! Initial guesses for the shooting NLP: motor velocities that pump the springs, and the node
//! states simulated from them (so that the guess satisfies the continuity constraints exactly).
//!
//! The guess: the joint direction v = M(q_d)⁻¹ J_vᵀ u (the joint velocity of least kinetic energy
//! for a unit TCP speed along u, the direction along which the springs' energy buys the most speed),
//! scaled so that maxᵢ |vᵢ| / θ̇max,ᵢ = 1, and
//!
//! ```text
//!   w(t) = a · v · cos(2π t / t_f),      t_f = 2π / ω,   ω² = vᵀKv / vᵀM(q_d)v
//! ```
//!
//! one period of the motor at the natural frequency of the springs along v (clamped to
//! [t_min, T_max]): the motor swings back and forth, resonance winds the springs up, and the link
//! arrives at q_d moving along +v (θ(t_f) = θ(0) for this w). The amplitude a = ½ keeps the
//! deflection of the guess moderate.

use nalgebra::DVector;

use super::shooting::ShootingNlp;
use crate::error::Result;

/// The variables of the pumping guess (see the [module documentation](self)) for `nlp`.
pub fn pumping_guess(nlp: &mut ShootingNlp) -> Result<Vec<f64>> {
    let problem = nlp.problem().clone();
    let settings = nlp.settings().clone();
    let n = problem.dof();
    let mass = problem.robot().mass_matrix(problem.configuration())?;
    let c = &problem.speed_row;
    let mut v = mass.clone().cholesky().map_or_else(|| c.clone(), |ch| ch.solve(c));
    let scale = v.iter().zip(problem.motor_limits()).map(|(vi, l)| vi.abs() / l).fold(0.0, f64::max);
    if scale > 0.0 {
        v /= scale;
    } else {
        v = DVector::from_element(n, 0.0);
    }
    let kinetic = v.dot(&(&mass * &v));
    let spring: f64 = v.iter().zip(problem.stiffness()).map(|(vi, k)| k * vi * vi).sum();
    let period = if kinetic > 0.0 && spring > 0.0 { 2.0 * std::f64::consts::PI * (kinetic / spring).sqrt() } else { settings.max_time };
    let tf = period.clamp(settings.min_time, settings.max_time);
    let n_int = settings.intervals;
    let controls: Vec<Vec<f64>> = (0..n_int)
        .map(|k| {
            let tau = (k as f64 + 0.5) / n_int as f64;
            let a = 0.5 * (2.0 * std::f64::consts::PI * tau).cos();
            v.iter().map(|vi| a * vi).collect()
        })
        .collect();
    from_controls(nlp, &controls, tf)
}

/// The variables for the controls `controls` (N rows of n, clipped to the motor limits) and final
/// time `tf`: the node states by simulating from the start state with the transcription's own
/// integrator (continuity holds exactly).
pub fn from_controls(nlp: &mut ShootingNlp, controls: &[Vec<f64>], tf: f64) -> Result<Vec<f64>> {
    let problem = nlp.problem().clone();
    let n = problem.dof();
    let start: Vec<f64> =
        problem.configuration().iter().chain(problem.configuration()).copied().chain(std::iter::repeat_n(0.0, n)).collect();
    nlp.grid_mut().simulate_controls(&start, controls, problem.motor_limits(), tf)
}
