//! The reachable set R: the states a joint at rest can be brought to (paper 001 Sec. III-A, Figs. 2, 4, 5).
//!
//! - Case r1 (the limit cycle lies inside |φ| < φmax): R is enclosed by the bang-bang limit cycle, two
//!   half turns between its switching points [±a, 0], a = u_max (1 + F₂)/(1 − F₂): the arc of +u_max
//!   from [−a, 0] above the axis and its mirror image. Its points are approached only asymptotically.
//! - Cases r2, r3: the charged state x_ch = [u_max, φmax] is reachable (bang-bang in r2, with the boundary
//!   control u_b = q̇ on φ = φmax in r3); from it the arc of +u_max runs through the maximum speed (22)
//!   to φ = 0, then the arc of −u_max to φ = −φmax at P (both arcs switch on the axis, where the normal of
//!   the boundary is orthogonal to b). The boundary is: those two arcs, the edge φ = −φmax from P to
//!   −x_ch, the mirror images of the arcs (from −x_ch), and the edge φ = φmax from −P to x_ch.
//!
//! The arcs are computed with the exact flow; membership is exact (spiral coordinates, spiral.rs).

use super::spiral::{first_extremum, first_level_crossing, Arc, Unit};
use super::{ReachingCase, ViscoElasticJoint};
use std::f64::consts::PI;

/// The curved parts of the boundary of R in unit coordinates (the rest follows by symmetry).
#[derive(Clone, Copy, Debug)]
pub(crate) enum ReachBoundary {
    /// Case r1: the upper arc of the limit cycle (the lower one is its mirror image).
    LimitCycle(Arc),
    /// Cases r2, r3: the arc of +1 from x_ch to the axis and the arc of −1 from there to φ = −e.
    Deflection(Arc, Arc),
}

/// Relative tolerance of the membership tests (ln ρ / ρ_arc and |φ| / φmax).
pub(crate) const MEMBERSHIP_TOL: f64 = 1e-9;

impl Unit {
    pub(crate) fn reach_boundary(&self, case: ReachingCase) -> ReachBoundary {
        match case {
            ReachingCase::R1 => {
                let a = (1.0 + self.f2) / (1.0 - self.f2);
                ReachBoundary::LimitCycle(Arc::new(self, 1.0, [-a, 0.0], 1.0, PI))
            }
            ReachingCase::R2 | ReachingCase::R3 => {
                // From x_ch the spiral angle about [1, 0] is ψ = atan(D/ω_d); φ = 0 on the right is −π/2.
                let first = Arc::new(self, 1.0, [1.0, self.e], 1.0, self.k.atan() + PI / 2.0);
                let q1 = first.end(self);
                let q1 = [q1[0], 0.0];
                // Reaches −e before its first minimum in r2 and r3 (paper 001 (25): √e_SL < 2F₃/(1−F₂)); at
                // the boundary (25) it touches −e at the minimum, where rounding may leave it just short.
                let minimum = first_extremum(self, -1.0, q1, 1.0);
                let sweep = first_level_crossing(self, -1.0, q1, 1.0, -self.e, minimum).unwrap_or(minimum);
                ReachBoundary::Deflection(first, Arc::new(self, -1.0, q1, 1.0, sweep))
            }
        }
    }

    pub(crate) fn in_reachable(&self, case: ReachingCase, x: [f64; 2]) -> bool {
        if x[1].abs() > self.e * (1.0 + MEMBERSHIP_TOL) {
            return false;
        }
        let outside = |arc: &Arc, y: [f64; 2]| arc.excess(self, y).is_some_and(|(ex, _)| ex > MEMBERSHIP_TOL);
        let mirror = [-x[0], -x[1]];
        match self.reach_boundary(case) {
            ReachBoundary::LimitCycle(upper) => !(outside(&upper, x) || outside(&upper, mirror)),
            ReachBoundary::Deflection(a1, a2) => !(outside(&a1, x) || outside(&a2, x) || outside(&a1, mirror) || outside(&a2, mirror)),
        }
    }
}

/// The closed boundary polyline in unit coordinates, `n` points per arc.
pub(crate) fn reach_polyline(unit: &Unit, case: ReachingCase, n: usize) -> Vec<[f64; 2]> {
    let mut half = Vec::new();
    match unit.reach_boundary(case) {
        ReachBoundary::LimitCycle(upper) => upper.sample(unit, n, &mut half),
        ReachBoundary::Deflection(a1, a2) => {
            a1.sample(unit, n, &mut half);
            // The second arc starts where the first ends: one point for the junction.
            half.pop();
            a2.sample(unit, n, &mut half);
        }
    }
    close_symmetric(half)
}

/// The closed polyline of a point-symmetric boundary from its first half: the half, its mirror image, the
/// first point again; points that coincide with their predecessor (the junctions of the limit cycle's
/// arcs) are dropped.
pub(crate) fn close_symmetric(half: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let scale = half.iter().fold(0.0f64, |m, p| m.max(p[0].abs()).max(p[1].abs()));
    let mut all: Vec<[f64; 2]> = Vec::with_capacity(2 * half.len() + 1);
    let mirror: Vec<[f64; 2]> = half.iter().map(|p| [-p[0], -p[1]]).collect();
    for p in half.into_iter().chain(mirror) {
        if all.last().is_none_or(|q| (p[0] - q[0]).hypot(p[1] - q[1]) > 1e-12 * scale) {
            all.push(p);
        }
    }
    if let (Some(&first), Some(&last)) = (all.first(), all.last()) {
        if (first[0] - last[0]).hypot(first[1] - last[1]) <= 1e-12 * scale {
            all.pop();
        }
        all.push(first);
    }
    all
}

impl ViscoElasticJoint {
    /// The boundary of the reachable set R as a closed polyline [q̇, φ] (physical units; the first point is
    /// repeated at the end), `n_points` points per arc (at least 2): clockwise from x_ch = [u_max, φmax]
    /// in cases r2, r3 (from [−a, 0] along the limit cycle in case r1).
    pub fn reachable_boundary(&self, n_points: usize) -> Vec<[f64; 2]> {
        reach_polyline(&self.unit, self.reaching_case(), n_points).into_iter().map(|p| self.from_unit(p)).collect()
    }

    /// Whether the state x = [q̇, φ] lies in the reachable set R (closed, to a relative tolerance of 1e-9;
    /// in case r1 the limit cycle itself is approached only as t → ∞).
    pub fn is_reachable(&self, x: [f64; 2]) -> bool {
        x.iter().all(|v| v.is_finite()) && self.unit.in_reachable(self.reaching_case(), self.to_unit(x))
    }
}
