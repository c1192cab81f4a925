//! The radial function of P ⊕ ball from support functions, by exact enumeration in up to 3 dimensions.
//!
//! For a convex body S with the origin inside, ρ(e) = min { h_S(d) : dᵀe = 1 }, and support functions
//! add under Minkowski sums: h_{P⊕B}(d) = h_P(d) + ‖d‖ (docs/design.md §2). On the plane dᵀe = 1, written
//! d = e + Y y with Y an orthonormal basis of e^⊥ (y has p = r − 1 ≤ 2 coordinates), the objective
//! f(y) = h_P(e + Y y) + √(1 + |y|²) is convex and piecewise smooth: h_P is linear where one support
//! point of P stays optimal, with kinks where two tie. Its minimizer is therefore, for some piece
//! c (a vertex of P, or a sign pattern of the zonotope generators) and some flat F of kinks (none,
//! a kink line, or a kink point), the minimizer of the smooth cᵀY y + √(1 + |y|²) over F — which has a
//! closed form: over y = y₀ + Z z (y₀ ⊥ Z, δ² = 1 + |y₀|², β = ZᵀYᵀc, |β| < 1) it is z = −δβ/√(1 − |β|²).
//! Evaluating the true f at every such candidate and taking the minimum is exact; a candidate of a
//! piece that is not active there only gives a larger value.

use nalgebra::Vector3;

use super::nalgebra_sums::norm_squared;
use super::ConvexPolytope;

/// Enumerations above this many candidates are left to the GJK–Newton method.
const MAX_CANDIDATES: usize = 20_000;
/// Steps of the certified fast path before the full enumeration (each O(m) for a zonotope; the
/// enumeration is O(2^m m)).
const FAST_PATH_STEPS: usize = 8;
/// Generators or vertices handled on the stack.
const MAX_POINTS: usize = 24;

/// A point or direction in plane coordinates (p ≤ 2; unused entries zero).
type P2 = [f64; 2];

fn dot(a: P2, b: P2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// The polytope of a sum P ⊕ ball, prepared for exact radial values in r ≤ 3 whitened dimensions.
#[derive(Clone, Debug)]
pub(crate) struct LowDimensionalSum {
    r: usize,
    /// Generators (zero ones dropped) or vertices, zero-padded to three coordinates.
    points: Vec<Vector3<f64>>,
    zonotope: bool,
}

impl LowDimensionalSum {
    /// `None` when the dimension exceeds 3 or the enumeration would be too large.
    pub(crate) fn new(polytope: &ConvexPolytope) -> Option<Self> {
        let r = polytope.dim();
        let (columns, zonotope) = match polytope {
            ConvexPolytope::Zonotope(z) => (&z.generators, true),
            ConvexPolytope::Vertices(v) => (v, false),
        };
        if r == 0 || r > 3 {
            return None;
        }
        // The columns as slices of the storage, their squared norms summed as nalgebra's
        // `norm_squared` sums them (`nalgebra_sums`), and the points sized up front: generic column
        // views and a filtered `collect` (which starts small and reallocates) cost several times the
        // arithmetic here.
        let column_slices = || columns.as_slice().chunks_exact(r);
        let scale = column_slices().map(norm_squared).fold(0.0, f64::max);
        let mut points: Vec<Vector3<f64>> = Vec::with_capacity(columns.ncols());
        for c in column_slices() {
            if !zonotope || norm_squared(c) > 1e-28 * scale {
                // A zero generator adds nothing.
                points.push(Vector3::from_fn(|i, _| if i < r { c[i] } else { 0.0 }));
            }
        }
        let m = points.len();
        let candidates = if zonotope {
            1usize.checked_shl(m as u32).map_or(usize::MAX, |p| p.saturating_mul(1 + m))
        } else {
            m + m * m / 2 + m * m * m / 6
        };
        (m <= MAX_POINTS && candidates <= MAX_CANDIDATES).then_some(Self { r, points, zonotope })
    }

    /// ρ(e) of P ⊕ unit ball along the unit vector `e` (first r coordinates used).
    pub(crate) fn radial(&self, e: &Vector3<f64>) -> f64 {
        let r = self.r;
        if r == 1 {
            // The "plane" dᵀe = 1 is the single point d = e.
            let support: f64 = if self.zonotope {
                self.points.iter().map(|g| (g.x * e.x).abs()).sum()
            } else {
                self.points.iter().map(|v| v.x * e.x).fold(f64::NEG_INFINITY, f64::max)
            };
            return support + 1.0;
        }
        let p = r - 1;
        let (y1, y2) = orthonormal_complement(e, r);
        let m = self.points.len();
        let mut alpha = [0.0; MAX_POINTS];
        let mut beta = [[0.0; 2]; MAX_POINTS];
        for (k, x) in self.points.iter().enumerate() {
            alpha[k] = x.dot(e);
            beta[k] = [x.dot(&y1), x.dot(&y2)];
        }
        let (alpha, beta) = (&alpha[..m], &beta[..m]);
        let objective = |y: P2| -> f64 {
            let support: f64 = if self.zonotope {
                (0..m).map(|i| (alpha[i] + dot(beta[i], y)).abs()).sum()
            } else {
                (0..m).map(|i| alpha[i] + dot(beta[i], y)).fold(f64::NEG_INFINITY, f64::max)
            };
            support.max(0.0) + (1.0 + dot(y, y)).sqrt()
        };
        if let Some(value) = self.certified_cell_minimum(alpha, beta, &objective) {
            return value;
        }
        let mut best = objective([0.0; 2]);
        let mut consider = |y: P2| {
            if y[0].is_finite() && y[1].is_finite() {
                best = best.min(objective(y));
            }
        };
        if self.zonotope {
            let patterns = 1usize << m;
            // Cells: every sign pattern σ gives the piece Σ σᵢ (αᵢ + βᵢᵀy).
            for mask in 0..patterns {
                consider(stationary_in_flat([0.0; 2], None, signed_sum(beta, mask, usize::MAX)));
            }
            // Kink lines (p = 2) and kink points.
            for i in 0..m {
                let Some((y0, dir)) = kink_flat(alpha[i], beta[i], p) else { continue };
                match dir {
                    None => consider(y0),
                    Some(z) => {
                        // Sign patterns of the other generators (generator i vanishes on the line).
                        for mask in 0..patterns / 2 {
                            let c = signed_sum(beta, insert_zero_bit(mask, i), i);
                            consider(stationary_in_flat(y0, Some(z), c));
                        }
                        for j in i + 1..m {
                            if let Some(y) = solve2(beta[i], beta[j], -alpha[i], -alpha[j]) {
                                consider(y);
                            }
                        }
                    }
                }
            }
        } else {
            for j in 0..m {
                consider(stationary_in_flat([0.0; 2], None, beta[j]));
                for l in j + 1..m {
                    let (da, db) = (alpha[j] - alpha[l], sub(beta[j], beta[l]));
                    let Some((y0, dir)) = kink_flat(da, db, p) else { continue };
                    match dir {
                        None => consider(y0),
                        Some(z) => {
                            consider(stationary_in_flat(y0, Some(z), beta[j]));
                            for k in l + 1..m {
                                let (ea, eb) = (alpha[j] - alpha[k], sub(beta[j], beta[k]));
                                if let Some(y) = solve2(db, eb, -da, -ea) {
                                    consider(y);
                                }
                            }
                        }
                    }
                }
            }
        }
        best
    }
}

impl LowDimensionalSum {
    /// The fast path: from y = 0, jump towards the stationary point of the piece active at the current
    /// point (a descent step along that segment, `descent_step`), and try each stationary point, and
    /// the kink flats crossed on the way, as the minimizer. A
    /// candidate is accepted only with the optimality certificate 0 ∈ ∂f(y) ([`Self::is_minimizer`]),
    /// so the answer is exact; without one the caller enumerates.
    fn certified_cell_minimum(&self, alpha: &[f64], beta: &[P2], objective: &impl Fn(P2) -> f64) -> Option<f64> {
        let p = self.r - 1;
        let margins = CertificateMargins::new(alpha, beta);
        let accept = |y: P2| (y[0].is_finite() && y[1].is_finite() && self.is_minimizer(alpha, beta, &margins, y)).then(|| objective(y));
        let mut y = [0.0; 2];
        for _ in 0..FAST_PATH_STEPS {
            let (c, id) = self.active_piece(alpha, beta, y);
            let next = stationary_in_flat([0.0; 2], None, c);
            if let Some(value) = accept(next) {
                return Some(value);
            }
            if !(next[0].is_finite() && next[1].is_finite()) {
                return None;
            }
            let (_, id_next) = self.active_piece(alpha, beta, next);
            // The kink flats between the two pieces.
            if self.zonotope {
                let changed = |i: &usize| (id ^ id_next) & (1 << i) != 0;
                for i in (0..alpha.len()).filter(changed) {
                    if let Some((y0, dir)) = kink_flat(alpha[i], beta[i], p) {
                        let candidate = if dir.is_some() { stationary_in_flat(y0, dir, signed_sum(beta, id, i)) } else { y0 };
                        if let Some(value) = accept(candidate) {
                            return Some(value);
                        }
                    }
                }
                if p == 2 {
                    for i in (0..alpha.len()).filter(changed) {
                        for j in (i + 1..alpha.len()).filter(changed) {
                            if let Some(value) = solve2(beta[i], beta[j], -alpha[i], -alpha[j]).and_then(accept) {
                                return Some(value);
                            }
                        }
                    }
                }
            } else if id != id_next {
                let (da, db) = (alpha[id] - alpha[id_next], sub(beta[id], beta[id_next]));
                if let Some((y0, dir)) = kink_flat(da, db, p) {
                    let candidate = if dir.is_some() { stationary_in_flat(y0, dir, beta[id]) } else { y0 };
                    if let Some(value) = accept(candidate) {
                        return Some(value);
                    }
                }
            }
            y = self.descent_step(alpha, beta, objective, y, next);
        }
        None
    }

    /// The best point of the segment from `y` to `next` among `next` and the kinks the segment
    /// crosses (f is convex along it, smooth between kinks): a descent step, so that the iteration
    /// does not cycle between neighbouring cells as the bare jump to the stationary point can.
    fn descent_step(&self, alpha: &[f64], beta: &[P2], objective: &impl Fn(P2) -> f64, y: P2, next: P2) -> P2 {
        let d = sub(next, y);
        let at = |t: f64| [y[0] + t * d[0], y[1] + t * d[1]];
        let mut best = (objective(next), next);
        let mut consider = |t: f64| {
            if t > 0.0 && t < 1.0 {
                let point = at(t);
                let value = objective(point);
                if value < best.0 {
                    best = (value, point);
                }
            }
        };
        if self.zonotope {
            for (a, b) in alpha.iter().zip(beta) {
                let slope = dot(*b, d);
                if slope != 0.0 {
                    consider(-(a + dot(*b, y)) / slope);
                }
            }
        } else {
            for j in 0..alpha.len() {
                for l in j + 1..alpha.len() {
                    let (da, db) = (alpha[j] - alpha[l], sub(beta[j], beta[l]));
                    let slope = dot(db, d);
                    if slope != 0.0 {
                        consider(-(da + dot(db, y)) / slope);
                    }
                }
            }
        }
        best.1
    }

    /// The piece of h_P active at y: its gradient and an identifier (sign mask, or vertex index).
    fn active_piece(&self, alpha: &[f64], beta: &[P2], y: P2) -> (P2, usize) {
        if self.zonotope {
            let mut mask = 0usize;
            for (i, (a, b)) in alpha.iter().zip(beta).enumerate() {
                if a + dot(*b, y) > 0.0 {
                    mask |= 1 << i;
                }
            }
            (signed_sum(beta, mask, usize::MAX), mask)
        } else {
            let best =
                (0..alpha.len()).fold(0, |best, i| if alpha[i] + dot(beta[i], y) > alpha[best] + dot(beta[best], y) { i } else { best });
            (beta[best], best)
        }
    }

    /// The optimality certificate 0 ∈ ∂f(y), f(y) = h_P(e + Y y) + √(1 + |y|²) convex. With g the
    /// gradient y/√(1 + |y|²) of the ball term and K the kinks through y: for a zonotope
    /// ∂h_P = Σ_{i∉K} σᵢβᵢ + Σ_{i∈K} [−1, 1] βᵢ; for a vertex list ∂h_P = conv{βⱼ : j ∈ K}. Up to two
    /// kinks are checked exactly (a small linear system); more give no certificate.
    fn is_minimizer(&self, alpha: &[f64], beta: &[P2], margins: &CertificateMargins, y: P2) -> bool {
        let CertificateMargins { margin, tol } = *margins;
        let s = (1.0 + dot(y, y)).sqrt();
        let ball = [y[0] / s, y[1] / s];
        let value = |i: usize| alpha[i] + dot(beta[i], y);
        let mut near = Few::default();
        if self.zonotope {
            // g0 = smooth part; need g0 + Σ_K tᵢβᵢ = 0 with |tᵢ| ≤ 1.
            let mut g0 = ball;
            for (i, b) in beta.iter().enumerate() {
                let v = value(i);
                if v.abs() <= margin {
                    near.push(i);
                } else {
                    g0[0] += v.signum() * b[0];
                    g0[1] += v.signum() * b[1];
                }
            }
            let [i, j, _] = near.idx;
            match near.len {
                0 => dot(g0, g0).sqrt() <= tol,
                1 => {
                    let bb = dot(beta[i], beta[i]);
                    let t = if bb > 0.0 { -dot(g0, beta[i]) / bb } else { f64::INFINITY };
                    let residual = [g0[0] + t * beta[i][0], g0[1] + t * beta[i][1]];
                    t.abs() <= 1.0 + tol && dot(residual, residual).sqrt() <= tol
                }
                2 if self.r == 3 => {
                    solve_columns(beta[i], beta[j], [-g0[0], -g0[1]]).is_some_and(|t| t[0].abs() <= 1.0 + tol && t[1].abs() <= 1.0 + tol)
                }
                _ if self.r == 2 => {
                    let width: f64 = (0..alpha.len()).filter(|&k| value(k).abs() <= margin).map(|k| beta[k][0].abs()).sum();
                    g0[0].abs() <= width + tol
                }
                _ => false,
            }
        } else {
            // −g ∈ conv{βⱼ : j maximizing}.
            let top = (0..alpha.len()).map(value).fold(f64::NEG_INFINITY, f64::max);
            for j in 0..alpha.len() {
                if value(j) >= top - margin {
                    near.push(j);
                }
            }
            let target = [-ball[0], -ball[1]];
            let [j, l, k] = near.idx;
            match near.len {
                1 => dot(sub(beta[j], target), sub(beta[j], target)).sqrt() <= tol,
                2 => {
                    let d = sub(beta[l], beta[j]);
                    let dd = dot(d, d);
                    let t = if dd > 0.0 { dot(sub(target, beta[j]), d) / dd } else { f64::INFINITY };
                    let residual = sub(sub(target, beta[j]), [t * d[0], t * d[1]]);
                    (-tol..=1.0 + tol).contains(&t) && dot(residual, residual).sqrt() <= tol
                }
                3 if self.r == 3 => solve_columns(sub(beta[l], beta[j]), sub(beta[k], beta[j]), sub(target, beta[j]))
                    .is_some_and(|t| t[0] >= -tol && t[1] >= -tol && t[0] + t[1] <= 1.0 + tol),
                _ if self.r == 2 => {
                    let (lo, hi) = (0..alpha.len())
                        .filter(|&i| value(i) >= top - margin)
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), i| (lo.min(beta[i][0]), hi.max(beta[i][0])));
                    target[0] >= lo - tol && target[0] <= hi + tol
                }
                _ => false,
            }
        }
    }
}

/// The margins of the optimality certificate, fixed by the piece data (α, β) of one radial value:
/// a kink is active where |αᵢ + βᵢᵀy| ≤ `margin` = 1e-10 maxᵢ|αᵢ|, and the subgradient condition holds
/// to `tol` = 1e-10 (1 + Σᵢ |βᵢ|).
#[derive(Clone, Copy)]
struct CertificateMargins {
    margin: f64,
    tol: f64,
}

impl CertificateMargins {
    fn new(alpha: &[f64], beta: &[P2]) -> Self {
        let scale = alpha.iter().fold(0.0_f64, |s, a| s.max(a.abs())).max(f64::MIN_POSITIVE);
        Self { margin: 1e-10 * scale, tol: 1e-10 * (1.0 + beta.iter().map(|b| dot(*b, *b).sqrt()).sum::<f64>()) }
    }
}

/// Up to three indices, and how many were pushed in all.
#[derive(Default)]
struct Few {
    idx: [usize; 3],
    len: usize,
}

impl Few {
    fn push(&mut self, i: usize) {
        if self.len < 3 {
            self.idx[self.len] = i;
        }
        self.len += 1;
    }
}

/// Solves t₁ a + t₂ b = c for 2-vectors (columns a, b), if well conditioned.
fn solve_columns(a: P2, b: P2, c: P2) -> Option<P2> {
    solve2([a[0], b[0]], [a[1], b[1]], c[0], c[1])
}

fn sub(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}

/// Σᵢ σᵢ βᵢ over i ≠ `skip`, with σᵢ = +1 where bit i of `mask` is set, −1 otherwise.
fn signed_sum(beta: &[P2], mask: usize, skip: usize) -> P2 {
    let mut c = [0.0; 2];
    for (i, b) in beta.iter().enumerate() {
        if i == skip {
            continue;
        }
        let s = if mask & (1 << i) != 0 { 1.0 } else { -1.0 };
        c[0] += s * b[0];
        c[1] += s * b[1];
    }
    c
}

/// Inserts a zero bit at position `i` of `mask`.
fn insert_zero_bit(mask: usize, i: usize) -> usize {
    let low = mask & ((1 << i) - 1);
    let high = (mask >> i) << (i + 1);
    high | low
}

/// The kink flat { y : α + βᵀy = 0 }: its point nearest the origin, and for p = 2 its unit direction.
fn kink_flat(alpha: f64, beta: P2, p: usize) -> Option<(P2, Option<P2>)> {
    let bb = dot(beta, beta);
    if bb <= 1e-24 {
        return None;
    }
    let y0 = [-alpha * beta[0] / bb, -alpha * beta[1] / bb];
    if p == 1 {
        Some((y0, None))
    } else {
        let n = bb.sqrt();
        Some((y0, Some([-beta[1] / n, beta[0] / n])))
    }
}

/// Minimizer of cᵀy + √(1 + |y|²) over y₀ + span(z) (or over the whole plane when `z` is `None`, with
/// y₀ = 0): z* = −δβ/√(1 − β²), δ² = 1 + |y₀|², β = the component of c along the flat.
fn stationary_in_flat(y0: P2, z: Option<P2>, c: P2) -> P2 {
    match z {
        None => {
            let cc = dot(c, c);
            if cc >= 1.0 {
                return [f64::NAN; 2];
            }
            let s = -1.0 / (1.0 - cc).sqrt();
            [s * c[0], s * c[1]]
        }
        Some(z) => {
            let beta = dot(z, c);
            if beta * beta >= 1.0 {
                return [f64::NAN; 2];
            }
            let delta = (1.0 + dot(y0, y0)).sqrt();
            let t = -delta * beta / (1.0 - beta * beta).sqrt();
            [y0[0] + t * z[0], y0[1] + t * z[1]]
        }
    }
}

/// Solves [a; b] y = [s; t] for 2-vectors a, b (rows), if well conditioned.
fn solve2(a: P2, b: P2, s: f64, t: f64) -> Option<P2> {
    let det = a[0] * b[1] - a[1] * b[0];
    let scale = (dot(a, a) * dot(b, b)).sqrt();
    if det.abs() <= 1e-12 * scale {
        return None;
    }
    Some([(s * b[1] - t * a[1]) / det, (a[0] * t - b[0] * s) / det])
}

/// An orthonormal basis of the complement of the unit vector `e` in R^r (r = 2, 3), zero-padded: the
/// perpendicular in 2-D (second vector zero); in 3-D the cross products with the coordinate axis least
/// aligned with e.
fn orthonormal_complement(e: &Vector3<f64>, r: usize) -> (Vector3<f64>, Vector3<f64>) {
    if r == 2 {
        (Vector3::new(-e.y, e.x, 0.0), Vector3::zeros())
    } else {
        let a = e.cross(&Vector3::ith(e.iamin(), 1.0)).normalize();
        (a, e.cross(&a))
    }
}
