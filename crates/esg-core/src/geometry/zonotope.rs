//! Zonotopes — linear images of boxes — and their facets.

use nalgebra::{DMatrix, DVector};

use super::{Halfspaces, Subspace};

/// The zonotope Z = { G a : |a_i| ≤ 1 } ⊂ R^D with generators the columns of G — the image of the joint
/// velocity box |q̇_i| ≤ l_i under a Jacobian J, with G = J diag(l).
#[derive(Clone, Debug, PartialEq)]
pub struct Zonotope {
    /// D×n generators.
    pub generators: DMatrix<f64>,
}

impl Zonotope {
    /// The image J·{ |q̇_i| ≤ l_i }.
    pub fn from_box(jacobian: &DMatrix<f64>, limits: &[f64]) -> Self {
        let mut generators = jacobian.clone();
        for (mut col, &l) in generators.column_iter_mut().zip(limits) {
            col *= l;
        }
        Self { generators }
    }

    /// Ambient dimension D.
    pub fn dim(&self) -> usize {
        self.generators.nrows()
    }

    /// Support function h(d) = max_{x∈Z} dᵀx = Σᵢ |gᵢᵀd|.
    pub fn support(&self, d: &DVector<f64>) -> f64 {
        (self.generators.tr_mul(d)).abs().sum()
    }

    /// A support point: Σᵢ sign(gᵢᵀd) gᵢ.
    pub fn support_point(&self, d: &DVector<f64>) -> DVector<f64> {
        let signs = (self.generators.tr_mul(d)).map(|x| if x > 0.0 { 1.0 } else if x < 0.0 { -1.0 } else { 0.0 });
        &self.generators * signs
    }

    /// The H-representation, facet by facet, in the affine hull of Z.
    ///
    /// In its r-dimensional span (orthonormal basis U, reduced generators Ĝ = UᵀG), each facet normal of
    /// a zonotope is orthogonal to r − 1 linearly independent generators. For every such subset S the
    /// normal c is their generalized cross product (cofactors of the r×(r−1) matrix Ĝ_S) and the
    /// offset is h(c) = Σᵢ |cᵀĝᵢ|; ±c are both facets. Lifted back: normal U c, and the complement of
    /// U gives the equalities of a flat zonotope. No general convex-hull step is needed.
    pub fn halfspaces(&self) -> Halfspaces {
        let dim = self.dim();
        let span = Subspace::range_of(&self.generators);
        let r = span.rank();
        let reduced = span.basis.transpose() * &self.generators;
        let n = reduced.ncols();
        let mut normals: Vec<DVector<f64>> = Vec::new();
        let mut push_unique = |c: DVector<f64>| {
            if !normals.iter().any(|m| (m - &c).norm() < 1e-10) {
                normals.push(c);
            }
        };
        if r == 1 {
            push_unique(DVector::from_element(1, 1.0));
            push_unique(DVector::from_element(1, -1.0));
        } else if r >= 2 {
            let scale = reduced.column_iter().map(|g| g.norm()).fold(0.0, f64::max);
            for subset in combinations(n, r - 1) {
                let gs = reduced.select_columns(&subset);
                let c = generalized_cross(&gs);
                let norm = c.norm();
                if norm > super::RANK_TOLERANCE * scale.powi(r as i32 - 1) {
                    let c = c / norm;
                    push_unique(-&c);
                    push_unique(c);
                }
            }
        }
        let offsets: Vec<f64> = normals.iter().map(|c| (reduced.tr_mul(c)).abs().sum()).collect();
        let lifted: Vec<_> = normals.iter().map(|c| (&span.basis * c).transpose()).collect();
        Halfspaces {
            normals: if lifted.is_empty() { DMatrix::zeros(0, dim) } else { DMatrix::from_rows(&lifted) },
            offsets: DVector::from_vec(offsets),
            equalities: span.complement.transpose(),
        }
    }
}

/// The vector orthogonal to the r−1 columns of the r×(r−1) matrix `a`: its j-th entry is
/// (−1)^j det(a without row j) (cofactor expansion of det[a | e_j]); zero when the columns are dependent.
fn generalized_cross(a: &DMatrix<f64>) -> DVector<f64> {
    let r = a.nrows();
    DVector::from_fn(r, |j, _| {
        let minor = a.clone().remove_row(j);
        let det = if minor.nrows() == 0 { 1.0 } else { minor.determinant() };
        if (j + r + 1) % 2 == 0 {
            det
        } else {
            -det
        }
    })
}

/// All k-subsets of 0..n in lexicographic order.
pub(crate) fn combinations(n: usize, k: usize) -> impl Iterator<Item = Vec<usize>> {
    let mut current: Option<Vec<usize>> = (k <= n).then(|| (0..k).collect());
    std::iter::from_fn(move || {
        let out = current.clone()?;
        let mut next = out.clone();
        let mut i = k;
        current = loop {
            if i == 0 {
                break None;
            }
            i -= 1;
            if next[i] < n - k + i {
                next[i] += 1;
                for j in i + 1..k {
                    next[j] = next[j - 1] + 1;
                }
                break Some(next);
            }
        };
        Some(out)
    })
}

/// Binomial coefficient C(n, k) as f64 (for size guards).
pub(crate) fn binomial(n: usize, k: usize) -> f64 {
    (0..k.min(n)).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}
