//! The filter of the filter line search (Fletcher & Leyffer, *Nonlinear programming without a
//! penalty function*, Math. Program. 91, 2002; the line-search form of Wächter & Biegler, *Line
//! search filter methods for nonlinear programming: motivation and global convergence*, SIAM J.
//! Optim. 16, 2005, which IPOPT uses; Nocedal & Wright, 2nd ed., §15.4).
//!
//! A trial point is judged by two numbers instead of one merit value: its constraint violation
//! θ = ‖viol‖₁ and its objective f. The filter holds pairs (θⱼ, fⱼ) of earlier iterates, and a trial
//! point is acceptable to it if for every pair it improves one of the two by a margin,
//! θ ≤ (1 − γ_θ)θⱼ or f ≤ fⱼ − γ_f θⱼ, and if θ ≤ θ_max. The iteration's own acceptance tests
//! (sufficient decrease of θ or f against the current iterate, or Armijo on f when the iterate is
//! nearly feasible and the step is a descent direction for f — the "switching condition") are in
//! [`crate::optim::SqpSolver`]'s line search.

/// γ_θ and γ_f of Wächter & Biegler (IPOPT's defaults).
pub(crate) const GAMMA_THETA: f64 = 1e-5;
/// See [`GAMMA_THETA`].
pub(crate) const GAMMA_F: f64 = 1e-5;

/// The filter: forbidden (θ, f) pairs.
#[derive(Clone, Debug, Default)]
pub(crate) struct Filter {
    entries: Vec<(f64, f64)>,
    theta_max: f64,
    theta_min: f64,
}

impl Filter {
    /// Empties the filter for a solve starting at violation θ₀: θ_max = 10⁴ max(1, θ₀),
    /// θ_min = 10⁻⁴ max(1, θ₀) (Wächter & Biegler's choices).
    pub(crate) fn reset(&mut self, theta0: f64) {
        self.entries.clear();
        self.theta_max = 1e4 * theta0.max(1.0);
        self.theta_min = 1e-4 * theta0.max(1.0);
    }

    /// Below this violation the switching condition may make a step f-type.
    pub(crate) fn theta_min(&self) -> f64 {
        self.theta_min
    }

    /// Whether (θ, f) is acceptable to the filter (and below θ_max).
    pub(crate) fn acceptable(&self, theta: f64, f: f64) -> bool {
        theta <= self.theta_max && self.entries.iter().all(|&(tj, fj)| theta <= tj || f <= fj)
    }

    /// Adds the iterate (θₖ, fₖ) with its margins, ((1 − γ_θ)θₖ, fₖ − γ_f θₖ), dropping the pairs
    /// it dominates.
    pub(crate) fn add(&mut self, theta: f64, f: f64) {
        let entry = ((1.0 - GAMMA_THETA) * theta, f - GAMMA_F * theta);
        self.entries.retain(|&(tj, fj)| !(tj >= entry.0 && fj >= entry.1));
        self.entries.push(entry);
    }
}
