//! The switching manifolds S_r (reaching from rest) and S_b (braking to rest) of the time-optimal
//! bang-bang control, paper 001 Sec. III-A-1 and III-B.
//!
//! **S_b** is built backward in time from the origin: the first curves are the trajectories of u = ±u_max
//! run backward for the half period t_s = π/ω_d; every further curve is the previous one run backward for
//! t_s with the other input. Because e^{−A t_s} = −(1/F₂) I, running a curve backward for t_s with input v
//! is the point reflection x ↦ [v, 0](1 + 1/F₂) − x/F₂, so the branch through the lower right quadrant
//! is a chain of positively homothetic copies of its first curve Γ₊ (the backward arc of u = +u_max
//! from the origin):
//!
//! ```text
//! L₁ = Γ₊,  L_{m+1} = [a₁, 0] + L_m / F₂,  a₁ = u_max (1 + 1/F₂)  (unit coordinates: a₁ = 1 + 1/F₂),
//! ```
//!
//! each a half turn of a logarithmic spiral from [a_{m−1}, 0] to [a_m, 0] below the q̇ axis; the upper
//! left branch is its mirror image −L_m. Above S_b the time-optimal braking input is −u_max, below it
//! +u_max. **S_r** is the same construction forward in time: ratio F₂ instead of 1/F₂, first curve the
//! forward arc of +u_max from the origin (above the axis), a₁ = 1 + F₂; its pieces accumulate at the
//! switching points ±a = ±(1 + F₂)/(1 − F₂) of the limit cycle. Above S_r the input is +u_max, below it
//! −u_max (run backward from the target: the input with which the state is entered).
//!
//! A state lies between the axis and piece m exactly when it is inside that piece's spiral, a comparison
//! of radii in the piece's spiral coordinates (spiral.rs) after mapping the state back to the first curve
//! with the inverse homothety — so the side of S is decided in closed form, with no curve tracing.
//! A point on piece m (angle δ travelled on it) reaches the origin by the bang-bang chain in
//! (m − 1) t_s + δ/ω_d.

use super::spiral::{Arc, Unit};
use super::ViscoElasticJoint;
use std::f64::consts::PI;

/// Which switching manifold.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SwitchingCurve {
    /// S_r: reaching a state from rest (paper 001 Fig. 2).
    Reaching,
    /// S_b: braking a state to rest (paper 001 Fig. 7).
    Braking,
}

/// The most pieces of S_r considered (they accumulate at the limit cycle; piece m is F₂^m of the first).
const MAX_PIECES: usize = 100_000;

/// The chain of pieces of one branch (lower right for S_b, upper right for S_r) in unit coordinates.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Chain {
    /// The first piece Γ₊: the arc of v = +1 from the origin, half a turn (backward for S_b).
    base: Arc,
    /// ln r of the homothety ratio r (1/F₂ for S_b, F₂ for S_r).
    ln_r: f64,
    /// r − 1, computed without cancellation.
    r_minus_1: f64,
    /// Length of the first piece's interval on the axis, a₁ = 1 + r.
    a1: f64,
}

/// Where a point lies relative to the chain: the piece m (1-based) that decides, ln(ρ/ρ_piece)
/// (negative: between the axis and the piece) and the angle travelled on the piece.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ChainSide {
    pub piece: usize,
    pub excess: f64,
    pub delta: f64,
}

impl Chain {
    pub fn new(unit: &Unit, which: SwitchingCurve) -> Self {
        let (dir, ln_r) = match which {
            SwitchingCurve::Braking => (-1.0, PI * unit.k),
            SwitchingCurve::Reaching => (1.0, -PI * unit.k),
        };
        let base = Arc::new(unit, 1.0, [0.0, 0.0], dir, PI);
        let r = ln_r.exp();
        Self { base, ln_r, r_minus_1: ln_r.exp_m1(), a1: 1.0 + r }
    }

    /// Start A_m = a₁ (r^m − 1)/(r − 1) of piece m + 1 on the axis and its scale r^m.
    fn offset(&self, m: usize) -> (f64, f64) {
        let scale = (self.ln_r * m as f64).exp();
        let start = if self.r_minus_1 == 0.0 { self.a1 * m as f64 } else { self.a1 * (self.ln_r * m as f64).exp_m1() / self.r_minus_1 };
        (start, scale)
    }

    /// The piece index (0-based) whose axis interval holds x₁, or `None` beyond the accumulation point.
    fn index(&self, x1: f64) -> Option<usize> {
        if x1 <= 0.0 {
            return Some(0);
        }
        let m = if self.r_minus_1 == 0.0 {
            x1 / self.a1
        } else {
            let arg = x1 * self.r_minus_1 / self.a1;
            if arg <= -1.0 {
                return None;
            }
            arg.ln_1p() / self.ln_r
        };
        (m.is_finite() && m < MAX_PIECES as f64).then(|| m.floor() as usize)
    }

    /// The side of x relative to this branch, for x in the branch's half plane (S_b: φ < 0, S_r: φ > 0);
    /// the nearest of the candidate pieces: the two around x₁'s interval on the axis and their neighbours,
    /// and the first three (a piece reaches slightly beyond its interval near its ends, and for strong
    /// damping the first piece of S_r reaches beyond the accumulation point of the tiny later ones).
    pub fn side(&self, unit: &Unit, x: [f64; 2]) -> Option<ChainSide> {
        // The first three pieces, then those around x₁'s interval not already tried.
        let near = self.index(x[0]).map(|m0| m0.saturating_sub(2).max(3)..=(m0 + 2).min(MAX_PIECES));
        let mut best: Option<ChainSide> = None;
        for m in (0..3).chain(near.into_iter().flatten()) {
            let (start, scale) = self.offset(m);
            let xb = [(x[0] - start) / scale, x[1] / scale];
            if let Some((excess, delta)) = self.base.excess(unit, xb) {
                if best.is_none_or(|b| excess < b.excess) {
                    best = Some(ChainSide { piece: m + 1, excess, delta });
                }
            }
        }
        best
    }

    /// `n` points of piece m (1-based) in unit coordinates.
    pub fn sample_piece(&self, unit: &Unit, m: usize, n: usize, out: &mut Vec<[f64; 2]>) {
        let (start, scale) = self.offset(m.saturating_sub(1));
        let from = out.len();
        self.base.sample(unit, n, out);
        for p in &mut out[from..] {
            *p = [start + scale * p[0], scale * p[1]];
        }
    }
}

/// The bang-bang input ±1 of the unconstrained time-optimal synthesis at x (unit coordinates) — for S_b
/// the braking input, for S_r the input with which x is entered — with the branch side that decided it
/// (`None` at the origin).
pub(crate) fn bang_input(unit: &Unit, chain: &Chain, which: SwitchingCurve, x: [f64; 2]) -> (f64, Option<ChainSide>) {
    if x[0] == 0.0 && x[1] == 0.0 {
        return (0.0, None);
    }
    // Lower half for S_b / upper half for S_r is the branch's own half plane; the positive q̇ axis
    // belongs to it (between two cusps the axis is between the axis and a piece, at a cusp on it).
    let own = match which {
        SwitchingCurve::Braking => x[1] < 0.0,
        SwitchingCurve::Reaching => x[1] > 0.0,
    } || (x[1] == 0.0 && x[0] > 0.0);
    // Between the axis and the branch through x's half plane: −1 in the own half plane (S_b: above the
    // lower branch; S_r: below the upper branch), +1 in the mirrored one.
    let (y, sign) = if own { (x, -1.0) } else { ([-x[0], -x[1]], 1.0) };
    match chain.side(unit, y) {
        Some(s) if s.excess < 0.0 => (sign, Some(s)),
        s => (-sign, s),
    }
}

impl ViscoElasticJoint {
    /// The switching manifold as two polylines (the branch through q̇ > 0 and its mirror image), each of
    /// `pieces` curves of `points_per_piece` points, in physical units [q̇, φ]. See the module
    /// documentation for the construction; for S_r the pieces shrink towards the limit cycle.
    pub fn switching_curve(&self, which: SwitchingCurve, pieces: usize, points_per_piece: usize) -> [Vec<[f64; 2]>; 2] {
        let unit = &self.unit;
        let chain = Chain::new(unit, which);
        let mut right = Vec::new();
        for m in 1..=pieces.min(MAX_PIECES) {
            chain.sample_piece(unit, m, points_per_piece, &mut right);
        }
        let left = right.iter().map(|p| self.from_unit([-p[0], -p[1]])).collect();
        let right = right.iter().map(|p| self.from_unit(*p)).collect();
        [right, left]
    }

    /// The bang-bang input (±u_max) of the unconstrained synthesis of `which` at the physical state x:
    /// for S_b, −u_max above and +u_max below; for S_r, +u_max above and −u_max below. The deflection
    /// constraint is not taken into account here (see [`ViscoElasticJoint::braking_control`]).
    pub fn switching_input(&self, which: SwitchingCurve, x: [f64; 2]) -> f64 {
        let unit = &self.unit;
        bang_input(unit, &Chain::new(unit, which), which, self.to_unit(x)).0 * self.u_max()
    }
}
