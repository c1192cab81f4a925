//! The joint in dimensionless units, and its trajectories as logarithmic spirals.
//!
//! In units where ω = 1 and u_max = 1 (speed q̇/u_max, deflection φω/u_max, time ωt) the joint has the
//! single parameters D and e = √e_SL = φmax in these units. For a constant input v the state
//! y = x − [v, 0] relative to the equilibrium obeys ẏ = A y, and in the coordinates
//!
//! ```text
//! z = [y₂, (−y₁ + D y₂) / ω_d],   ω_d = √(1 − D²),
//! ```
//!
//! the flow is a shrinking rotation, z(τ) = e^{−Dτ} R(−ω_d τ) z(0) (y₂ = φ is a damped oscillator with
//! y₂' = −y₁). In polar coordinates z = ρ [cos α, sin α] every trajectory is a logarithmic spiral: the angle
//! α decreases at rate ω_d and ln ρ + D τ is constant, i.e. ρ = ρ₀ e^{−k δ} after the angle has decreased by
//! δ, k = D/ω_d. Spirals about the same centre never cross, so "which side of a trajectory arc is a point
//! on" is a comparison of ρ with the arc's radius at the point's angle — exact, and with no root finding.
//! The sets and switching curves of paper 001 are built from such arcs.

use super::ExactFlow;
use std::f64::consts::{PI, TAU};

/// The joint in dimensionless units: damping ratio D, ω_d = √(1 − D²), k = D/ω_d, e = √e_SL,
/// F₂ = e^{−πk}, half period t_s = π/ω_d.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Unit {
    pub d: f64,
    pub wd: f64,
    pub k: f64,
    pub e: f64,
    pub f2: f64,
    pub ts: f64,
}

impl Unit {
    pub fn new(d: f64, e: f64) -> Self {
        let wd = (1.0 - d * d).sqrt();
        let k = d / wd;
        Self { d, wd, k, e, f2: (-PI * k).exp(), ts: PI / wd }
    }

    /// The state after time τ (negative: backward) under the constant input v.
    pub fn flow(&self, x: [f64; 2], v: f64, tau: f64) -> [f64; 2] {
        ExactFlow { omega: 1.0, damping_ratio: self.d }.state_at(x, v, tau)
    }

    /// The spiral coordinates z of x about the equilibrium [v, 0].
    pub fn z(&self, x: [f64; 2], v: f64) -> [f64; 2] {
        [x[1], (-(x[0] - v) + self.d * x[1]) / self.wd]
    }

    /// (ρ, α) of x about the equilibrium [v, 0]; α in (−π, π].
    pub fn polar(&self, x: [f64; 2], v: f64) -> (f64, f64) {
        let z = self.z(x, v);
        (z[0].hypot(z[1]), z[1].atan2(z[0]))
    }
}

/// An arc of the trajectory of the constant input `v` through `start`, followed forward (`dir` = +1) or
/// backward (`dir` = −1) in time while its spiral angle changes by `sweep` ∈ (0, 2π].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Arc {
    pub v: f64,
    pub start: [f64; 2],
    pub dir: f64,
    pub sweep: f64,
    rho0: f64,
    alpha0: f64,
}

impl Arc {
    pub fn new(unit: &Unit, v: f64, start: [f64; 2], dir: f64, sweep: f64) -> Self {
        let (rho0, alpha0) = unit.polar(start, v);
        Self { v, start, dir, sweep, rho0, alpha0 }
    }

    /// The angle δ ∈ [0, 2π) travelled from the start to reach the angle of x.
    fn travel(&self, unit: &Unit, x: [f64; 2]) -> (f64, f64) {
        let (rho, alpha) = unit.polar(x, self.v);
        ((self.dir * (self.alpha0 - alpha)).rem_euclid(TAU), rho)
    }

    /// The point after travelling the angle δ (time δ/ω_d).
    pub fn point(&self, unit: &Unit, delta: f64) -> [f64; 2] {
        unit.flow(self.start, self.v, self.dir * delta / unit.wd)
    }

    /// The end point.
    pub fn end(&self, unit: &Unit) -> [f64; 2] {
        self.point(unit, self.sweep)
    }

    /// For x in the arc's sector (its angle is passed within the sweep): ln(ρ(x) / ρ_arc) at that angle
    /// (> 0: x lies outside the arc, farther from the centre [v, 0]) and the angle travelled δ. `None`
    /// outside the sector.
    pub fn excess(&self, unit: &Unit, x: [f64; 2]) -> Option<(f64, f64)> {
        let (delta, rho) = self.travel(unit, x);
        if rho == 0.0 {
            // The centre is inside every arc about it.
            return Some((f64::NEG_INFINITY, 0.0));
        }
        if delta > self.sweep {
            return None;
        }
        // ρ_arc = ρ₀ e^{−dir k δ}; compared in logarithms (ρ may be 0 at the centre).
        Some(((rho / self.rho0).ln() + self.dir * unit.k * delta, delta))
    }

    /// `n` points along the arc, the start and the end included, equally spaced in arc length of the
    /// spiral (ρ = ρ₀ e^{−κδ}, κ = dir k: arc length ∝ (1 − e^{−κδ})/κ), so that a strongly damped arc is
    /// not sampled coarsely where it is large.
    pub fn sample(&self, unit: &Unit, n: usize, out: &mut Vec<[f64; 2]>) {
        let n = n.max(2);
        let kappa = self.dir * unit.k;
        let length = |d: f64| if kappa.abs() < 1e-12 { d } else { -(-kappa * d).exp_m1() / kappa };
        let angle = |s: f64| if kappa.abs() < 1e-12 { s } else { -(-kappa * s).ln_1p() / kappa };
        let total = length(self.sweep);
        for i in 0..n {
            let delta = if i + 1 == n { self.sweep } else { angle(total * i as f64 / (n - 1) as f64) };
            out.push(self.point(unit, delta));
        }
    }
}

/// The angle δ > 0 of the first extremum of φ along the trajectory of input v through `start` (direction
/// `dir`): α₀ − dir δ = atan k (mod π).
pub(crate) fn first_extremum(unit: &Unit, v: f64, start: [f64; 2], dir: f64) -> f64 {
    let (_, alpha0) = unit.polar(start, v);
    let first = (dir * (alpha0 - unit.k.atan())).rem_euclid(PI);
    if first > 0.0 {
        first
    } else {
        PI
    }
}

/// The angle δ ∈ (0, max_delta] at which the trajectory of input v through `start` (direction `dir`) first
/// reaches the deflection φ = `level` (unit coordinates); `None` if it does not within max_delta.
///
/// Closed form along the spiral: φ = z₁ = ρ₀ e^{−dir k δ} cos(α₀ − dir δ), monotone between its extrema at
/// α₀ − dir δ = atan k + nπ; the first monotone piece whose ends straddle the level is solved by Newton's
/// method safeguarded by bisection (a few iterations, no flow evaluations).
pub(crate) fn first_level_crossing(unit: &Unit, v: f64, start: [f64; 2], dir: f64, level: f64, max_delta: f64) -> Option<f64> {
    let (rho0, alpha0) = unit.polar(start, v);
    let k = unit.k;
    let g = |d: f64| rho0 * (-dir * k * d).exp() * (alpha0 - dir * d).cos() - level;
    let dg = |d: f64| {
        let th = alpha0 - dir * d;
        dir * rho0 * (-dir * k * d).exp() * (th.sin() - k * th.cos())
    };
    let first = (dir * (alpha0 - k.atan())).rem_euclid(PI);
    let mut a = 0.0;
    let mut b = if first > 0.0 { first } else { PI };
    while a < max_delta {
        let bb = b.min(max_delta);
        let (ga, gb) = (g(a), g(bb));
        if ga == 0.0 && a > 0.0 {
            return Some(a);
        }
        if gb == 0.0 || (ga < 0.0) != (gb < 0.0) {
            let (mut lo, mut hi) = (a, bb);
            let neg_lo = ga < 0.0;
            let mut d = 0.5 * (lo + hi);
            for _ in 0..100 {
                let gd = g(d);
                if gd == 0.0 {
                    return Some(d);
                }
                if (gd < 0.0) == neg_lo {
                    lo = d;
                } else {
                    hi = d;
                }
                if hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(1.0) {
                    break;
                }
                // Newton step, or bisection when it leaves the bracket.
                let newton = d - gd / dg(d);
                d = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
            }
            return Some(hi);
        }
        a = b;
        b += PI;
    }
    None
}
