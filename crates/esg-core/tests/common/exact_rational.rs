//! Exact references in rational arithmetic: the radial function of zonotopes — in 2-D and 3-D, and in
//! any dimension, which gives the strong box sets as slices — and null spaces. Every float is an exact
//! rational, so every product and sum is exact; the only rounding is the final conversion to f64.
//! Nothing here shares code or tolerances with esg's geometry (which decides facets on unit directions
//! in floating point, and null spaces by one-sided Jacobi) or with the cone program (Clarabel).
//!
//! For a zonotope Z = { Σ_k t_k g_k : |t_k| ≤ 1 } with support function h(c) = Σ_k |cᵀg_k|, every c with
//! cᵀu > 0 bounds the radial function from above, ρ(u) ≤ h(c) / cᵀu (u·ρ(u) lies in Z, so
//! ρ(u) cᵀu ≤ h(c)), and the minimum over the facet normals attains it (the ray leaves Z through a
//! facet). The facet normals of a full-dimensional zonotope are the perpendiculars of its generators
//! (2-D) and the cross products of pairs of generators (3-D); for a flat zonotope the extra candidates
//! g_k × e_m (3-D) and e_m supply the normals of the plane or line, so the minimum over all candidates
//! is ρ(u) in every case (a candidate that is not a normal only gives a larger bound).
//!
//! In r dimensions (`zonotope_radials_exact`) the candidates are the null vectors of every r − 1 rows
//! drawn from the generators and a basis of the orthogonal complement of their span: each facet of the
//! zonotope (relative to its span) is perpendicular to r − 1 independent rows of that kind, and the
//! complement's own vectors give the bound 0 for a direction outside the span. The two constructions
//! share nothing but the bound, and the property test requires them to give the same float.

use nalgebra::DMatrix;
use num_rational::BigRational;
use num_traits::{Signed, ToPrimitive, Zero};

fn exact(x: f64) -> BigRational {
    BigRational::from_float(x).expect("finite input")
}

fn dot(a: &[BigRational], b: &[BigRational]) -> BigRational {
    a.iter().zip(b).fold(BigRational::zero(), |s, (x, y)| s + x * y)
}

fn cross(a: &[BigRational], b: &[BigRational]) -> Vec<BigRational> {
    vec![&a[1] * &b[2] - &a[2] * &b[1], &a[2] * &b[0] - &a[0] * &b[2], &a[0] * &b[1] - &a[1] * &b[0]]
}

/// ρ(u) = max { s ≥ 0 : s u ∈ J diag(l) [−1, 1]ⁿ } for a 2×n or 3×n `jacobian`, computed exactly; `u`
/// need not be normalized (the result is for u as given).
pub fn zonotope_radial_exact(jacobian: &DMatrix<f64>, limits: &[f64], u: &[f64]) -> f64 {
    let dim = jacobian.nrows();
    assert!(dim == 2 || dim == 3, "the exact reference is for 2-D and 3-D zonotopes");
    let generators: Vec<Vec<BigRational>> =
        (0..jacobian.ncols()).map(|k| (0..dim).map(|r| exact(jacobian[(r, k)]) * exact(limits[k])).collect()).collect();
    let u: Vec<BigRational> = u.iter().map(|&x| exact(x)).collect();
    let unit =
        |m: usize| (0..dim).map(|r| if r == m { BigRational::from_integer(1.into()) } else { BigRational::zero() }).collect::<Vec<_>>();

    let mut candidates: Vec<Vec<BigRational>> = (0..dim).map(unit).collect();
    for (i, g) in generators.iter().enumerate() {
        if dim == 2 {
            candidates.push(vec![-g[1].clone(), g[0].clone()]);
        } else {
            candidates.extend((0..dim).map(|m| cross(g, &unit(m))));
            candidates.extend(generators[i + 1..].iter().map(|h| cross(g, h)));
        }
    }
    let mut best: Option<BigRational> = None;
    for c in candidates {
        let cu = dot(&c, &u);
        if cu.is_zero() {
            continue;
        }
        let c: Vec<BigRational> = if cu.is_negative() { c.iter().map(|x| -x).collect() } else { c };
        let bound = generators.iter().fold(BigRational::zero(), |s, g| s + dot(&c, g).abs()) / cu.abs();
        if best.as_ref().is_none_or(|b| bound < *b) {
            best = Some(bound);
        }
    }
    best.expect("u ≠ 0 has a candidate with cᵀu ≠ 0").to_f64().expect("a finite rational")
}

/// A basis of the null space of the rational matrix `a` (rows), by Gauss–Jordan elimination: one
/// vector per free column, with a 1 there.
fn null_space_rational(mut a: Vec<Vec<BigRational>>, cols: usize) -> Vec<Vec<BigRational>> {
    let rows = a.len();
    let mut pivots: Vec<usize> = Vec::new();
    let mut row = 0;
    for col in 0..cols {
        if row == rows {
            break;
        }
        let Some(p) = (row..rows).find(|&r| !a[r][col].is_zero()) else { continue };
        a.swap(row, p);
        let pivot = a[row][col].clone();
        a[row].iter_mut().for_each(|x| *x = &*x / &pivot);
        for r in (0..rows).filter(|&r| r != row) {
            let factor = a[r][col].clone();
            if !factor.is_zero() {
                let pivot_row = a[row].clone();
                a[r].iter_mut().zip(&pivot_row).for_each(|(x, p)| *x = &*x - &factor * p);
            }
        }
        pivots.push(col);
        row += 1;
    }
    (0..cols)
        .filter(|c| !pivots.contains(c))
        .map(|f| {
            let mut x = vec![BigRational::zero(); cols];
            x[f] = BigRational::from_integer(1.into());
            for (r, &p) in pivots.iter().enumerate() {
                x[p] = -a[r][f].clone();
            }
            x
        })
        .collect()
}

/// ρ(v) = max { s ≥ 0 : s v ∈ G diag(l) [−1, 1]ⁿ } of an r×n `map` G in any dimension r, exactly, for
/// each of the `limits` vectors l (the candidate normals are shared). With G = [J_v; J_ω] and
/// v = (u, 0) this is the strong box set { J_v w : J_ω w = 0, |w| ≤ l } along u: the ray in the slice
/// ω = 0 is the ray of the whole zonotope along (u, 0). Candidates: C(n + r − s, r − 1) subsets for a
/// span of dimension s, so meant for r ≤ 6 and n ≤ 12.
pub fn zonotope_radials_exact(map: &DMatrix<f64>, limits: &[&[f64]], v: &[f64]) -> Vec<f64> {
    let (r, n) = map.shape();
    let columns: Vec<Vec<BigRational>> = (0..n).map(|k| (0..r).map(|i| exact(map[(i, k)])).collect()).collect();
    let v: Vec<BigRational> = v.iter().map(|&x| exact(x)).collect();
    let mut rows = columns.clone();
    rows.extend(null_space_rational(columns.clone(), r));
    let mut best: Vec<Option<BigRational>> = vec![None; limits.len()];
    let exact_limits: Vec<Vec<BigRational>> = limits.iter().map(|l| l.iter().map(|&x| exact(x)).collect()).collect();
    let mut subset: Vec<usize> = (0..r - 1).collect();
    loop {
        let normals = null_space_rational(subset.iter().map(|&i| rows[i].clone()).collect(), r);
        if let [c] = normals.as_slice() {
            let cv = dot(c, &v);
            if !cv.is_zero() {
                let projections: Vec<BigRational> = columns.iter().map(|g| dot(c, g).abs()).collect();
                for (b, l) in best.iter_mut().zip(&exact_limits) {
                    let bound = dot(&projections, l) / cv.abs();
                    if b.as_ref().is_none_or(|b| bound < *b) {
                        *b = Some(bound);
                    }
                }
            }
        }
        // The next (r − 1)-subset of the rows in lexicographic order.
        let Some(i) = (0..r - 1).rev().find(|&i| subset[i] < rows.len() - (r - 1) + i) else { break };
        subset[i] += 1;
        for j in i + 1..r - 1 {
            subset[j] = subset[j - 1] + 1;
        }
    }
    best.into_iter().map(|b| b.expect("v ≠ 0 has a candidate with cᵀv ≠ 0").to_f64().expect("a finite rational")).collect()
}

/// A basis of the null space of `m` (as stored in floating point: its exact null space), by
/// Gauss–Jordan elimination in rational arithmetic; each basis vector is scaled to unit length when
/// converted to f64. The columns are independent but not orthogonal.
pub fn null_space_exact(m: &DMatrix<f64>) -> DMatrix<f64> {
    let (rows, cols) = m.shape();
    let a: Vec<Vec<BigRational>> = (0..rows).map(|r| (0..cols).map(|c| exact(m[(r, c)])).collect()).collect();
    let null = null_space_rational(a, cols);
    let mut basis = DMatrix::zeros(cols, null.len());
    for (k, x) in null.iter().enumerate() {
        let column: Vec<f64> = x.iter().map(|v| v.to_f64().expect("a finite rational")).collect();
        let norm = column.iter().map(|v| v * v).sum::<f64>().sqrt();
        for (i, v) in column.iter().enumerate() {
            basis[(i, k)] = v / norm;
        }
    }
    basis
}
