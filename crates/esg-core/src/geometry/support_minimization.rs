//! The radial function of P ⊕ ball from support functions, by exact enumeration in up to 3 dimensions.
//!
//! For a convex body S with the origin inside, ρ(e) = min { h_S(d) : dᵀe = 1 }, and support functions
//! add under Minkowski sums: h_{P⊕B}(d) = h_P(d) + ‖d‖ (DESIGN.md §2). On the plane dᵀe = 1, written
//! d = e + Y y with Y an orthonormal basis of e^⊥ (y has p = r − 1 ≤ 2 coordinates), the objective
//! f(y) = h_P(e + Y y) + √(1 + |y|²) is convex and piecewise smooth: h_P is linear where one support
//! point of P stays optimal, with kinks where two tie. Its minimizer is therefore, for some piece
//! c (a vertex of P, or a sign pattern of the zonotope generators) and some flat F of kinks (none,
//! a kink line, or a kink point), the minimizer of the smooth cᵀY y + √(1 + |y|²) over F — which has a
//! closed form: over y = y₀ + Z z (y₀ ⊥ Z, δ² = 1 + |y₀|², β = ZᵀYᵀc, |β| < 1) it is z = −δβ/√(1 − |β|²).
//! Evaluating the true f at every such candidate and taking the minimum is exact; a candidate of a
//! piece that is not active there only gives a larger value.

use nalgebra::{DMatrix, DVector};

use super::ConvexPolytope;

/// Enumerations above this many candidates are left to the GJK–Newton method.
const MAX_CANDIDATES: usize = 20_000;

/// A point or direction in plane coordinates (p ≤ 2; unused entries zero).
type P2 = [f64; 2];

fn dot(a: P2, b: P2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Affine functions α + βᵀy of the plane coordinates: the pieces of h_P on the plane.
struct Pieces {
    alpha: Vec<f64>,
    beta: Vec<P2>,
}

/// ρ(e) of P ⊕ unit ball for a unit vector `e`, by enumeration, or `None` when the dimension exceeds 3
/// or the enumeration would be too large.
pub(crate) fn radial_by_support(polytope: &ConvexPolytope, e: &DVector<f64>) -> Option<f64> {
    let r = e.len();
    if r == 0 || r > 3 {
        return None;
    }
    if r == 1 {
        // The "plane" dᵀe = 1 is the single point d = e.
        return Some(polytope.support(e) + 1.0);
    }
    let basis = orthonormal_complement(e);
    let p = r - 1;
    let columns = match polytope {
        ConvexPolytope::Zonotope(z) => &z.generators,
        ConvexPolytope::Vertices(v) => v,
    };
    // αᵢ = eᵀxᵢ and βᵢ = Yᵀxᵢ for every generator or vertex xᵢ, in two products.
    let alpha_all = columns.tr_mul(e);
    let beta_all = columns.tr_mul(&basis);
    let is_zonotope = matches!(polytope, ConvexPolytope::Zonotope(_));
    let scale = columns.column_iter().map(|c| c.norm_squared()).fold(0.0, f64::max);
    let mut pieces = Pieces { alpha: Vec::with_capacity(columns.ncols()), beta: Vec::with_capacity(columns.ncols()) };
    for (i, col) in columns.column_iter().enumerate() {
        if is_zonotope && col.norm_squared() <= 1e-28 * scale {
            continue; // a zero generator adds nothing to h_P
        }
        pieces.alpha.push(alpha_all[i]);
        pieces.beta.push([beta_all[(i, 0)], if p == 2 { beta_all[(i, 1)] } else { 0.0 }]);
    }
    let m = pieces.alpha.len();
    let objective = |y: P2| -> f64 {
        let support = match polytope {
            ConvexPolytope::Zonotope(_) => (0..m).map(|i| (pieces.alpha[i] + dot(pieces.beta[i], y)).abs()).sum(),
            ConvexPolytope::Vertices(_) => (0..m).map(|i| pieces.alpha[i] + dot(pieces.beta[i], y)).fold(f64::NEG_INFINITY, f64::max),
        };
        support.max(0.0) + (1.0 + dot(y, y)).sqrt()
    };
    let mut best = objective([0.0; 2]);
    let mut consider = |y: P2| {
        if y.iter().all(|v| v.is_finite()) {
            best = best.min(objective(y));
        }
    };
    match polytope {
        ConvexPolytope::Zonotope(_) => {
            let patterns = 1usize.checked_shl(m as u32)?;
            if patterns.saturating_mul(1 + m) > MAX_CANDIDATES {
                return None;
            }
            // Cells: every sign pattern σ gives the piece Σ σᵢ (αᵢ + βᵢᵀy).
            for mask in 0..patterns {
                let c = signed_sum(&pieces.beta, mask, usize::MAX);
                consider(stationary_in_flat([0.0; 2], None, c, p));
            }
            // Kink lines (p = 2) and kink points.
            for i in 0..m {
                let Some((y0, dir)) = kink_flat(pieces.alpha[i], pieces.beta[i], p) else { continue };
                match dir {
                    None => consider(y0),
                    Some(z) => {
                        for mask in 0..patterns / 2 {
                            // Sign patterns of the other generators (generator i vanishes on the line).
                            let full = insert_zero_bit(mask, i);
                            let c = signed_sum(&pieces.beta, full, i);
                            consider(stationary_in_flat(y0, Some(z), c, p));
                        }
                    }
                }
                if p == 2 {
                    for j in i + 1..m {
                        if let Some(y) = solve2(pieces.beta[i], pieces.beta[j], -pieces.alpha[i], -pieces.alpha[j]) {
                            consider(y);
                        }
                    }
                }
            }
        }
        ConvexPolytope::Vertices(_) => {
            let count = m + m * m / 2 + if p == 2 { m * m * m / 6 } else { 0 };
            if count > MAX_CANDIDATES {
                return None;
            }
            for j in 0..m {
                consider(stationary_in_flat([0.0; 2], None, pieces.beta[j], p));
                for l in j + 1..m {
                    let (da, db) = (pieces.alpha[j] - pieces.alpha[l], sub(pieces.beta[j], pieces.beta[l]));
                    let Some((y0, dir)) = kink_flat(da, db, p) else { continue };
                    match dir {
                        None => consider(y0),
                        Some(z) => consider(stationary_in_flat(y0, Some(z), pieces.beta[j], p)),
                    }
                    if p == 2 {
                        for k in l + 1..m {
                            let (ea, eb) = (pieces.alpha[j] - pieces.alpha[k], sub(pieces.beta[j], pieces.beta[k]));
                            if let Some(y) = solve2(db, eb, -da, -ea) {
                                consider(y);
                            }
                        }
                    }
                }
            }
        }
    }
    Some(best)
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
fn stationary_in_flat(y0: P2, z: Option<P2>, c: P2, p: usize) -> P2 {
    match z {
        None => {
            let cc = if p == 1 { c[0] * c[0] } else { dot(c, c) };
            if cc >= 1.0 {
                return [f64::NAN; 2];
            }
            let s = -1.0 / (1.0 - cc).sqrt();
            [s * c[0], if p == 1 { 0.0 } else { s * c[1] }]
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

/// An orthonormal basis (columns) of the complement of the unit vector `e` in R^r, r ≤ 3: the
/// perpendicular in 2-D; in 3-D the cross products with the coordinate axis least aligned with e.
fn orthonormal_complement(e: &DVector<f64>) -> DMatrix<f64> {
    match e.len() {
        1 => DMatrix::zeros(1, 0),
        2 => DMatrix::from_column_slice(2, 1, &[-e[1], e[0]]),
        _ => {
            let e3 = nalgebra::Vector3::new(e[0], e[1], e[2]);
            let axis = e3.iamin();
            let a = e3.cross(&nalgebra::Vector3::ith(axis, 1.0)).normalize();
            let b = e3.cross(&a);
            DMatrix::from_column_slice(3, 2, &[a.x, a.y, a.z, b.x, b.y, b.z])
        }
    }
}
