//! Zonotopes — linear images of boxes — and their facets.

use nalgebra::{DMatrix, DVector, Vector3};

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
            if !normals.iter().any(|m| (m[0] - c[0]).abs() < 1e-10 && distance_squared(m, &c) < 1e-20) {
                normals.push(c);
            }
        };
        if r == 1 {
            push_unique(DVector::from_element(1, 1.0));
            push_unique(DVector::from_element(1, -1.0));
        } else if r >= 2 {
            let scale = reduced.column_iter().map(|g| g.norm()).fold(0.0, f64::max);
            for subset in combinations(n, r - 1) {
                // Task spaces have r ≤ 3: closed forms (the same cofactors) without allocating minors.
                let c = match (r, subset.as_slice()) {
                    (2, &[i]) => DVector::from_column_slice(&[-reduced[(1, i)], reduced[(0, i)]]),
                    (3, &[i, j]) => {
                        let (u, v) = (reduced.fixed_view::<3, 1>(0, i), reduced.fixed_view::<3, 1>(0, j));
                        DVector::from_column_slice(u.cross(&v).as_slice())
                    }
                    _ => generalized_cross(&reduced.select_columns(&subset)),
                };
                let norm = c.norm();
                if norm > super::RANK_TOLERANCE * scale.powi(r as i32 - 1) {
                    let c = c / norm;
                    push_unique(-&c);
                    push_unique(c);
                }
            }
        }
        let offsets: Vec<f64> =
            normals.iter().map(|c| reduced.column_iter().map(|g| g.dot(c).abs()).sum()).collect();
        // Lifted back, one normal per row: (U [c₁ … c_m])ᵀ.
        let lifted = if normals.is_empty() { DMatrix::zeros(0, dim) } else { (&span.basis * DMatrix::from_columns(&normals)).transpose() };
        Halfspaces {
            normals: lifted,
            offsets: DVector::from_vec(offsets),
            equalities: span.complement.transpose(),
        }
    }
}

impl Zonotope {
    /// The vertices of Z, one per column: each is a box-corner image Σᵢ sᵢ gᵢ, sᵢ = ±1.
    ///
    /// Every vertex lies on a facet, and the facet with unit normal c is the translate
    /// Σ_{i∉S} sign(cᵀgᵢ) gᵢ + Z_S, with S = { i : |cᵀgᵢ| ≤ `RANK_TOLERANCE`·max|gᵢ| } the generators
    /// in the facet plane and Z_S their zonotope, one dimension lower. In general position S is the
    /// r − 1 independent generators c was built from, the facet a parallelotope, and its 2^(r−1)
    /// corners are vertices; otherwise (coplanar generators) the vertices of Z_S follow by the same
    /// construction on those generators projected onto c^⊥, down to a point (a 2-D face of a 3-D
    /// zonotope directly, by sorting its generators by angle: `zonogon_signs`). The recursion yields sign
    /// vectors, so every vertex is an exact corner image (it meets every facet inequality
    /// cᵀv ≤ Σᵢ|cᵀgᵢ| to rounding), with no vertex enumeration over C(m, r) subsets of facets. Points
    /// closer than 1e-8 of the largest vertex norm are merged (they come from generators that are
    /// coplanar to ~1e-9 only, and are not numerically distinct vertices).
    pub fn vertices(&self) -> DMatrix<f64> {
        self.vertices_with_facets(&self.halfspaces())
    }

    /// [`Zonotope::vertices`] with the facets already computed (`facets` must be `self.halfspaces()`).
    pub(crate) fn vertices_with_facets(&self, facets: &Halfspaces) -> DMatrix<f64> {
        let (dim, n) = self.generators.shape();
        let scale = self.generators.column_iter().map(|g| g.norm()).fold(0.0, f64::max);
        let tol = super::RANK_TOLERANCE * scale;
        let mut signs = SignVectors::default();
        let all: Vec<usize> = (0..n).collect();
        collect_vertex_signs(&self.generators, &all, &mut vec![1; n], tol, dim, Some(facets), &mut signs);
        let points = signs.distinct_points(&self.generators);
        let radius = 1e-8 * points.iter().map(|p| p.norm()).fold(0.0, f64::max);
        let mut vertices: Vec<DVector<f64>> = Vec::new();
        for p in points {
            if !vertices.iter().any(|v| (v[0] - p[0]).abs() <= radius && distance_squared(v, &p) <= radius * radius) {
                vertices.push(p);
            }
        }
        if vertices.is_empty() {
            DMatrix::zeros(dim, 0)
        } else {
            DMatrix::from_columns(&vertices)
        }
    }
}

/// Sign vectors collected with repeats (as bit masks, bit i set for sᵢ = +1, for up to 128
/// generators); `distinct` sorts them and drops the repeats.
#[derive(Default)]
struct SignVectors {
    masks: Vec<u128>,
    long: Vec<Vec<i8>>,
}

impl SignVectors {
    fn push(&mut self, s: &[i8]) {
        if s.len() <= 128 {
            self.masks.push(s.iter().enumerate().fold(0u128, |m, (i, &x)| if x > 0 { m | 1 << i } else { m }));
        } else {
            self.long.push(s.to_vec());
        }
    }

    /// The distinct corner images Σᵢ sᵢ gᵢ.
    fn distinct_points(mut self, generators: &DMatrix<f64>) -> Vec<DVector<f64>> {
        let point = |sign: &dyn Fn(usize) -> f64| {
            let mut p = DVector::zeros(generators.nrows());
            for (i, g) in generators.column_iter().enumerate() {
                p.axpy(sign(i), &g, 1.0);
            }
            p
        };
        if generators.ncols() > 128 {
            self.long.sort_unstable();
            self.long.dedup();
            return self.long.iter().map(|s| point(&|i| f64::from(s[i]))).collect();
        }
        self.masks.sort_unstable();
        self.masks.dedup();
        self.masks.iter().map(|&m| point(&|i| if m >> i & 1 == 1 { 1.0 } else { -1.0 })).collect()
    }
}

/// Appends to `out` the sign vectors of the vertices of the zonotope of `g` (the generators `idx` of
/// the top-level zonotope, possibly projected), with the signs of the other generators as in `signs`.
/// `budget` bounds the dimension of this face (it drops by one per level, so the recursion ends);
/// `facets`, when given, are the halfspaces of the zonotope of `g`.
fn collect_vertex_signs(
    g: &DMatrix<f64>,
    idx: &[usize],
    signs: &mut [i8],
    tol: f64,
    budget: usize,
    facets: Option<&Halfspaces>,
    out: &mut SignVectors,
) {
    // Generators of negligible length count as zero: any sign.
    let live: Vec<usize> = (0..idx.len()).filter(|&k| g.column(k).norm() > tol).collect();
    for k in (0..idx.len()).filter(|k| !live.contains(k)) {
        signs[idx[k]] = 1;
    }
    if live.is_empty() || budget == 0 {
        for &k in &live {
            signs[idx[k]] = 1;
        }
        out.push(signs);
        return;
    }
    let g = g.select_columns(&live);
    let idx: Vec<usize> = live.iter().map(|&k| idx[k]).collect();
    let computed;
    let halfspaces = match facets {
        // Negligible generators change no facet (halfspaces() drops their cross products too).
        Some(h) => h,
        _ => {
            computed = Zonotope { generators: g.clone() }.halfspaces();
            &computed
        }
    };
    let rank = halfspaces.dim() - halfspaces.equalities.nrows();
    if halfspaces.normals.nrows() == 0 {
        out.push(signs);
        return;
    }
    for c in halfspaces.normals.row_iter() {
        let mut inside = Vec::new();
        for (k, t) in g.column_iter().map(|col| col.iter().zip(c.iter()).map(|(a, b)| a * b).sum::<f64>()).enumerate() {
            if t.abs() <= tol {
                inside.push(k);
            } else {
                signs[idx[k]] = if t > 0.0 { 1 } else { -1 };
            }
        }
        if inside.len() + 1 == rank {
            // A parallelotope facet: the r − 1 independent generators c was built from.
            for mask in 0..1usize << inside.len() {
                for (bit, &k) in inside.iter().enumerate() {
                    signs[idx[k]] = if mask & (1 << bit) != 0 { 1 } else { -1 };
                }
                out.push(signs);
            }
        } else if rank == 3 && g.nrows() == 3 {
            let normal = Vector3::new(c[0], c[1], c[2]);
            zonogon_signs(&g, &normal, &inside, &idx, signs, tol, out);
        } else {
            let face = g.select_columns(&inside);
            let projected = &face - c.transpose() * (c * &face);
            let face_idx: Vec<usize> = inside.iter().map(|&k| idx[k]).collect();
            collect_vertex_signs(&projected, &face_idx, signs, tol, budget.min(rank) - 1, None, out);
        }
    }
}

/// The vertex sign vectors of a 2-D face (a zonogon) of a 3-D zonotope: the generators `inside`
/// (columns of `g`, top-level indices `idx`) projected onto the face plane ⊥ `normal` and oriented
/// to angles in [0, π) there. With the m directions in angular order (parallel generators grouped),
/// the 2m vertices switch the groups from − to + one at a time, then back from + to −: the support
/// point of a direction turning once around the plane.
fn zonogon_signs(
    g: &DMatrix<f64>,
    normal: &Vector3<f64>,
    inside: &[usize],
    idx: &[usize],
    signs: &mut [i8],
    tol: f64,
    out: &mut SignVectors,
) {
    let mut items: Vec<(usize, Vector3<f64>)> = Vec::new();
    for &k in inside {
        let p = g.fixed_view::<3, 1>(0, k).into_owned();
        let p = p - normal * normal.dot(&p);
        if p.norm() > tol {
            items.push((k, p));
        } else {
            signs[idx[k]] = 1;
        }
    }
    let Some(longest) = items.iter().map(|(_, p)| *p).max_by(|a, b| a.norm().total_cmp(&b.norm())) else {
        out.push(signs);
        return;
    };
    let u = longest.normalize();
    let v = normal.cross(&u);
    // (angle in [0, π), generator, orientation ±1, oriented direction)
    let mut oriented: Vec<(f64, usize, i8, Vector3<f64>)> = items
        .iter()
        .map(|&(k, p)| {
            let (x, y) = (u.dot(&p), v.dot(&p));
            let flip = y < 0.0 || (y == 0.0 && x < 0.0);
            let (x, y, o) = if flip { (-x, -y, -1) } else { (x, y, 1) };
            (y.atan2(x), k, o, if flip { -p } else { p })
        })
        .collect();
    oriented.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Group parallel directions: a generator within `tol` of the group's line joins it.
    struct Direction {
        unit: Vector3<f64>,
        first: Vector3<f64>,
        members: Vec<(usize, i8)>,
    }
    let mut groups: Vec<Direction> = Vec::new();
    for (_, k, o, p) in oriented {
        match groups.last_mut() {
            Some(dir) if dir.unit.cross(&p).norm() <= tol => dir.members.push((k, o)),
            _ => groups.push(Direction { unit: p.normalize(), first: p, members: vec![(k, o)] }),
        }
    }
    // Angles just below π are parallel to angles near 0: merge the last group into the first, flipped.
    if groups.len() > 1 && groups[0].unit.cross(&groups[groups.len() - 1].first).norm() <= tol {
        let last = groups.pop().expect("two groups");
        groups[0].members.extend(last.members.into_iter().map(|(k, o)| (k, -o)));
    }
    let m = groups.len();
    let set = |signs: &mut [i8], positive: &dyn Fn(usize) -> bool| {
        for (j, dir) in groups.iter().enumerate() {
            for &(k, o) in &dir.members {
                signs[idx[k]] = if positive(j) { o } else { -o };
            }
        }
    };
    for j in 0..=m {
        set(signs, &|group| group < j);
        out.push(signs);
    }
    for j in 1..m {
        set(signs, &|group| group >= j);
        out.push(signs);
    }
}

/// |a − b|² without allocating.
fn distance_squared(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    a.iter().zip(b.iter()).map(|(x, y)| (x - y) * (x - y)).sum()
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
