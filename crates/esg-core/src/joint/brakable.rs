//! The brakable set B: the states from which a joint can be brought to rest, q̇ = 0 and φ = 0, without
//! violating |u| ≤ u_max and |φ| ≤ φmax (paper 001 Sec. III-B, Figs. 7, 8).
//!
//! On φ = −φmax a state must not decrease φ further, φ̇ = u − q̇ ≥ 0, which needs q̇ ≤ u_max: the corner
//! x_ch⁻ = [u_max, −φmax] is the last point of the lower edge. The boundary runs backward in time from
//! x_ch⁻: the arc of +u_max up to φ = 0 (at q̇ = u_max + ω φmax / F₃(D)), then the arc of −u_max up to
//! φ = φmax at Q; then the edge φ = φmax from Q to −x_ch⁻ = [−u_max, φmax] and the mirror images. The
//! construction is the same in cases b1 and b2.

use super::reachable::{close_symmetric, MEMBERSHIP_TOL};
use super::spiral::{first_extremum, first_level_crossing, Arc, Unit};
use super::ViscoElasticJoint;
use std::f64::consts::PI;

impl Unit {
    /// The arc of +1 backward from x_ch⁻ to the axis and the arc of −1 backward from there to φ = e.
    pub(crate) fn brake_boundary(&self) -> (Arc, Arc) {
        // The spiral angle of x_ch⁻ about [1, 0] is −π + ψ, ψ = atan(D/ω_d); φ = 0 on the right is −π/2.
        let first = Arc::new(self, 1.0, [1.0, -self.e], -1.0, PI / 2.0 - self.k.atan());
        let q2 = first.end(self);
        let q2 = [q2[0], 0.0];
        // Always reaches e before its first maximum: the backward spiral grows (see the tests).
        let maximum = first_extremum(self, -1.0, q2, -1.0);
        let sweep = first_level_crossing(self, -1.0, q2, -1.0, self.e, maximum).unwrap_or(maximum);
        (first, Arc::new(self, -1.0, q2, -1.0, sweep))
    }

    pub(crate) fn in_brakable(&self, x: [f64; 2]) -> bool {
        if x[1].abs() > self.e * (1.0 + MEMBERSHIP_TOL) {
            return false;
        }
        let (b1, b2) = self.brake_boundary();
        let outside = |arc: &Arc, y: [f64; 2]| arc.excess(self, y).is_some_and(|(ex, _)| ex > MEMBERSHIP_TOL);
        let mirror = [-x[0], -x[1]];
        !(outside(&b1, x) || outside(&b2, x) || outside(&b1, mirror) || outside(&b2, mirror))
    }
}

/// The closed boundary polyline of B in unit coordinates, `n` points per arc.
pub(crate) fn brake_polyline(unit: &Unit, n: usize) -> Vec<[f64; 2]> {
    let (b1, b2) = unit.brake_boundary();
    let mut half = Vec::new();
    b1.sample(unit, n, &mut half);
    // The second arc starts where the first ends: one point for the junction.
    half.pop();
    b2.sample(unit, n, &mut half);
    close_symmetric(half)
}

impl ViscoElasticJoint {
    /// The boundary of the brakable set B as a closed polyline [q̇, φ] (physical units; the first point is
    /// repeated at the end), `n_points` points per arc (at least 2), counterclockwise from
    /// x_ch⁻ = [u_max, −φmax].
    pub fn brakable_boundary(&self, n_points: usize) -> Vec<[f64; 2]> {
        brake_polyline(&self.unit, n_points).into_iter().map(|p| self.from_unit(p)).collect()
    }

    /// Whether the state x = [q̇, φ] lies in the brakable set B (closed, to a relative tolerance of 1e-9).
    pub fn is_brakable(&self, x: [f64; 2]) -> bool {
        x.iter().all(|v| v.is_finite()) && self.unit.in_brakable(self.to_unit(x))
    }
}
