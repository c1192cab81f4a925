//! Zonotopes — linear images of boxes — and their facets.

use nalgebra::storage::Storage;
use nalgebra::{DMatrix, DVector, Dyn, Vector, Vector3};

use super::nalgebra_sums::norm_squared;
use super::stack_or_heap::stack_or_heap;
use super::{tolerances, Halfspaces, Subspace, RANK_TOLERANCE};
use crate::error::Result;

/// The zonotope Z = { G a : |a_i| ≤ 1 } ⊂ R^D with generators the columns of G — the image of the joint
/// velocity box |q̇_i| ≤ l_i under a Jacobian J, with G = J diag(l).
///
/// Every combinatorial decision about Z — its span, which generators a facet plane contains, whether
/// r − 1 generators are independent — depends only on the *directions* of the generators, not on their
/// lengths: scaling a generator moves facets but never creates or removes one. So these decisions are
/// made on the unit directions ĝᵢ = gᵢ/|gᵢ|, where tolerances are absolute and meaningful whatever the
/// spread of the joint limits (a 300 rad/s joint beside 2 rad/s ones used to push every facet of the
/// others below a threshold relative to the longest generator). Lengths enter only the offsets.
#[derive(Clone, Debug, PartialEq)]
pub struct Zonotope {
    /// D×n generators (no zero columns when built by [`Zonotope::from_box`]).
    pub generators: DMatrix<f64>,
}

impl Zonotope {
    /// The image J·{ |q̇_i| ≤ l_i }. A column of J shorter than `ZERO_COLUMN` times the longest is
    /// rounding noise (a revolute joint whose axis passes through the TCP moves it by ~1e-16 m per
    /// radian) and is left out: it adds nothing to Z, and its direction is meaningless.
    pub fn from_box(jacobian: &DMatrix<f64>, limits: &[f64]) -> Self {
        let (rows, n) = jacobian.shape();
        let (mut stack, mut heap) = ([0.0; 32], Vec::new());
        let norms = stack_or_heap(&mut stack, &mut heap, n, 0.0);
        // Columns read off the column-major storage, their norms summed as nalgebra's `norm`.
        let column = |i: usize| &jacobian.as_slice()[i * rows..(i + 1) * rows];
        for (i, norm) in norms.iter_mut().enumerate() {
            *norm = norm_squared(column(i)).sqrt();
        }
        let norms = &*norms;
        let longest = norms.iter().copied().fold(0.0, f64::max);
        let kept = norms.iter().filter(|&&norm| norm > tolerances::ZERO_COLUMN * longest).count();
        let mut generators = DMatrix::zeros(rows, kept);
        let out = generators.as_mut_slice();
        for (k, i) in (0..n).filter(|&i| norms[i] > tolerances::ZERO_COLUMN * longest).enumerate() {
            for (g, &j) in out[k * rows..(k + 1) * rows].iter_mut().zip(column(i)) {
                *g = j * limits[i];
            }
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
        let signs = (self.generators.tr_mul(d)).map(|x| {
            if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        });
        &self.generators * signs
    }

    /// The unit directions ĝᵢ (zero generators stay zero) and the lengths |gᵢ|.
    pub fn unit_generators(&self) -> (DMatrix<f64>, Vec<f64>) {
        let lengths: Vec<f64> = self.generators.column_iter().map(|g| g.norm()).collect();
        let mut unit = self.generators.clone();
        for (mut col, &len) in unit.column_iter_mut().zip(&lengths) {
            if len > 0.0 {
                col /= len;
            }
        }
        (unit, lengths)
    }

    /// The number of (r − 1)-subsets of generators [`Zonotope::halfspaces`] tries, r the dimension of
    /// the span: at most two facets each.
    /// In the plane and in space the bound over r ≤ D is returned without the rank computation.
    pub fn facet_candidates(&self) -> Result<f64> {
        let n = self.generators.ncols();
        if self.dim() <= 3 {
            return Ok((0..self.dim()).map(|k| binomial(n, k)).fold(0.0, f64::max));
        }
        let (unit, _) = self.unit_generators();
        let r = Subspace::range_of(&unit)?.rank();
        Ok(binomial(n, r.saturating_sub(1)))
    }

    /// The H-representation, facet by facet, in the affine hull of Z.
    ///
    /// In its r-dimensional span (orthonormal basis U of the span of the unit directions, reduced
    /// directions ĝ = UᵀĜ), each facet normal of a zonotope is orthogonal to r − 1 linearly independent
    /// generators. For every such subset S the normal c is their generalized cross product (cofactors
    /// of the r×(r−1) matrix ĝ_S), kept when |c| — the volume spanned by the r − 1 unit directions —
    /// exceeds `tolerances::INDEPENDENT_VOLUME`; the offset is h(c) = Σ_{i ∉ S} |cᵀgᵢ| (`facet_offset`:
    /// the generators of S are orthogonal to c by construction); ±c are both facets.
    /// Lifted back: normal U c, and the complement of U gives the equalities of a flat zonotope. No
    /// general convex-hull step is needed.
    ///
    /// Accuracy: a normal computed from unit directions spanning volume v carries an angular error of
    /// about ε/v (ε the rounding unit), so its offset is off by ~ε/v of the zonotope's size; a subset
    /// left out because v ≤ 1e-8 is a facet within ~1e-8 of the others (its generators are nearly
    /// dependent, and the facets through its neighbours bound Z to that accuracy). Either way the
    /// relative error of a radial value is below ~1e-8 of the zonotope's size. Checked against exact
    /// rational values of strong slices over random chains with limits spread over 1e-3…1e3
    /// (`tests/uneven_magnitudes.rs`, to 1e-10 relative of the radial value itself).
    pub fn halfspaces(&self) -> Result<Halfspaces> {
        if let Some(lengths) = self.full_task_space_lengths()? {
            return Ok(self.task_space_halfspaces(&lengths));
        }
        let dim = self.dim();
        let (unit, lengths) = self.unit_generators();
        let span = Subspace::range_of(&unit)?;
        let r = span.rank();
        // A full-dimensional zonotope keeps its own coordinates: a rotation into an SVD basis would add
        // rounding of ε|g| to every generator and spoil the exact cross products below.
        let (basis, complement) =
            if r == dim { (DMatrix::identity(dim, dim), DMatrix::zeros(dim, 0)) } else { (span.basis, span.complement) };
        let reduced = basis.transpose() * &self.generators;
        let n = reduced.ncols();
        // Each normal with its offset, leaving out the generators it was built from (`facet_offset`).
        let offset = |c: &DVector<f64>, own: &[usize]| facet_offset(reduced.column_iter().map(|g| g.dot(c)), own);
        let mut normals: Vec<(DVector<f64>, f64)> = Vec::new();
        if r == 1 {
            for c in [DVector::from_element(1, 1.0), DVector::from_element(1, -1.0)] {
                let h = offset(&c, &[]);
                normals.push((c, h));
            }
        } else if r >= 2 {
            for subset in combinations(n, r - 1) {
                // Task spaces have r ≤ 3: closed forms without cancellation; above, cofactors of the
                // unit directions.
                let (c, volume) = match (r, subset.as_slice()) {
                    // One non-zero generator spans its line: the perpendicular is exact.
                    (2, &[i]) => (DVector::from_column_slice(&[-reduced[(1, i)], reduced[(0, i)]]), 1.0),
                    (3, &[i, j]) => {
                        let c =
                            accurate_cross(&reduced.fixed_view::<3, 1>(0, i).into_owned(), &reduced.fixed_view::<3, 1>(0, j).into_owned());
                        let volume = c.norm() / (lengths[i] * lengths[j]);
                        (DVector::from_column_slice(c.as_slice()), volume)
                    }
                    _ => {
                        let c = generalized_cross(&(basis.transpose() * unit.select_columns(&subset)));
                        let volume = c.norm();
                        (c, volume)
                    }
                };
                let threshold = if r <= 3 { tolerances::INDEPENDENT_VOLUME_EXACT } else { tolerances::INDEPENDENT_VOLUME };
                if volume > threshold {
                    let c = &c / c.norm();
                    let h = offset(&c, &subset);
                    normals.push((-&c, h));
                    normals.push((c, h));
                }
            }
        }
        let (normals, offsets): (Vec<DVector<f64>>, Vec<f64>) =
            distinct_facets(normals, |(v, _)| v.as_slice(), |(_, h)| *h).into_iter().unzip();
        // Lifted back, one normal per row: (U [c₁ … c_m])ᵀ.
        let lifted = if normals.is_empty() { DMatrix::zeros(0, dim) } else { (&basis * DMatrix::from_columns(&normals)).transpose() };
        Ok(Halfspaces { normals: lifted, offsets: DVector::from_vec(offsets), equalities: complement.transpose() })
    }
}

impl Zonotope {
    /// The lengths |gᵢ| when Z is full-dimensional in the plane or in space — then
    /// [`Zonotope::halfspaces`] are its task-space facets (`task_space_halfspaces`) and
    /// [`Zonotope::task_space_radial`] its radial function; `None` otherwise.
    pub(crate) fn full_task_space_lengths(&self) -> Result<Option<Vec<f64>>> {
        let dim = self.dim();
        if dim != 2 && dim != 3 {
            return Ok(None);
        }
        // The unit directions (as `unit_generators` computes them) on the stack for the usual sizes;
        // the SVD only when the quick test finds no D clearly independent ones.
        let n = self.generators.ncols();
        let lengths: Vec<f64> = self.generators.column_iter().map(|g| g.norm()).collect();
        let (mut stack, mut heap) = ([Vector3::zeros(); 32], Vec::new());
        let unit = stack_or_heap(&mut stack, &mut heap, n, Vector3::zeros());
        for (i, (u, &len)) in unit.iter_mut().zip(&lengths).enumerate() {
            let g = self.generators.column(i);
            *u = Vector3::new(g[0], g[1], if dim == 3 { g[2] } else { 0.0 });
            if len > 0.0 {
                *u /= len;
            }
        }
        let full = spans_task_space(unit, dim) || Subspace::range_of(&self.unit_generators().0)?.rank() == dim;
        Ok(full.then_some(lengths))
    }

    /// The facet pairs ±c of a full-dimensional zonotope in the plane or in space, the task spaces of
    /// every weak set: `facet(c, g, own)` for each unit normal c, with the generators g as 3-vectors
    /// (z = 0 in the plane) for its offset h(c) = Σ_{i ∉ own} |cᵀgᵢ| (`facet_offset`, the same for −c)
    /// and the generators c was built from — perpendiculars of the generators in 2-D, accurate cross
    /// products of pairs in 3-D kept above `tolerances::INDEPENDENT_VOLUME_EXACT`, in the zonotope's
    /// own coordinates and on the stack. Repeats (coplanar generators) are not removed here.
    fn for_each_task_space_facet(&self, lengths: &[f64], mut facet: impl FnMut(&Vector3<f64>, &[Vector3<f64>], &[usize])) {
        let (dim, n) = self.generators.shape();
        let (mut stack, mut heap) = ([Vector3::zeros(); 32], Vec::new());
        let generators = stack_or_heap(&mut stack, &mut heap, n, Vector3::zeros());
        for (i, g) in generators.iter_mut().enumerate() {
            *g = Vector3::new(self.generators[(0, i)], self.generators[(1, i)], if dim == 3 { self.generators[(2, i)] } else { 0.0 });
        }
        let g = &*generators;
        if dim == 2 {
            for i in 0..n {
                let c = Vector3::new(-self.generators[(1, i)], self.generators[(0, i)], 0.0);
                facet(&(c / c.norm()), g, &[i]);
            }
        } else {
            for i in 0..n {
                for j in i + 1..n {
                    let c = accurate_cross(&g[i], &g[j]);
                    let norm = c.norm();
                    if norm / (lengths[i] * lengths[j]) > tolerances::INDEPENDENT_VOLUME_EXACT {
                        facet(&(c / norm), g, &[i, j]);
                    }
                }
            }
        }
    }

    /// The radial function ρ(v) = minᵢ bᵢ / (aᵢᵀv) over the facets with aᵢᵀv > `RANK_TOLERANCE`·|v|
    /// of a zonotope for which [`Zonotope::full_task_space_lengths`] gave `lengths`: the Cyrus–Beck
    /// clip of [`Halfspaces::radial`] against the facets of `task_space_halfspaces`, pair by pair on
    /// the stack, without building (or sorting) the facet list. Each facet's exit bᵢ / (aᵢᵀv) is the
    /// same floating-point number as there; only repeated facets (coplanar generators, normals within
    /// `tolerances::SAME_NORMAL`) are not merged, which moves the minimum by at most that tolerance.
    ///
    /// Of a pair ±c only the normal with aᵀv > 0 can be an exit (the two values of aᵀv differ in sign
    /// only), and its offset sum — non-decreasing term by term — is abandoned once it exceeds the
    /// best exit so far times aᵀv by a margin of 1e-12 relative, well above rounding: that facet's
    /// exit is then larger, and the minimum is unchanged.
    pub(crate) fn task_space_radial<S: Storage<f64, Dyn>>(&self, lengths: &[f64], v: &Vector<f64, Dyn, S>) -> f64 {
        let norm = v.norm();
        let dim = v.len();
        let mut exit = f64::INFINITY;
        self.for_each_task_space_facet(lengths, |c, generators, own| {
            let along: f64 = (0..dim).map(|j| c[j] * v[j]).sum();
            let along = along.abs();
            if along <= RANK_TOLERANCE * norm {
                return;
            }
            let give_up = exit * along * (1.0 + 1e-12);
            let mut h = 0.0;
            for (i, g) in generators.iter().enumerate() {
                if !own.contains(&i) {
                    h += g.dot(c).abs();
                    if h > give_up {
                        return;
                    }
                }
            }
            exit = exit.min(h / along);
        });
        exit
    }

    /// [`Zonotope::halfspaces`] of a full-dimensional zonotope in the plane or in space: the facets of
    /// `for_each_task_space_facet` (−c before c), repeats removed, written into one matrix.
    fn task_space_halfspaces(&self, lengths: &[f64]) -> Halfspaces {
        let (dim, n) = self.generators.shape();
        let mut normals: Vec<(Vector3<f64>, f64)> = Vec::with_capacity(if dim == 2 { 2 * n } else { n * n.saturating_sub(1) });
        self.for_each_task_space_facet(lengths, |c, generators, own| {
            let h = facet_offset(generators.iter().map(|g| g.dot(c)), own);
            normals.extend([(-c, h), (*c, h)]);
        });
        let normals = distinct_facets(normals, |(v, _)| &v.as_slice()[..dim], |(_, h)| *h);
        let mut rows = DMatrix::zeros(normals.len(), dim);
        let mut offsets = DVector::zeros(normals.len());
        for (k, (c, h)) in normals.iter().enumerate() {
            for d in 0..dim {
                rows[(k, d)] = c[d];
            }
            offsets[k] = *h;
        }
        Halfspaces { normals: rows, offsets, equalities: DMatrix::zeros(0, dim) }
    }
}

/// The offset h(c) = Σᵢ |cᵀgᵢ| of the facet with unit normal c, from the projections cᵀgᵢ, without
/// the generators c was built orthogonal to (`own`): their computed projections are rounding, about
/// ε|gᵢ|, and exactly 0 for the true facet. Summed, that rounding times a large limit can outweigh a
/// thin facet's true offset — a strong slice with ρ = 5.6e-5 m/s whose binding facet's offset came
/// from one generator of limit 3.3e-3, beside facet generators of limits up to 277 rad/s, came out
/// 2.7e-8…7.0e-8 relative too large (by another amount for TMP, H2a and H2b, whose exact values are
/// equal; the uneven-magnitudes test, seed 7).
fn facet_offset(projections: impl Iterator<Item = f64>, own: &[usize]) -> f64 {
    projections.enumerate().filter(|(i, _)| !own.contains(i)).map(|(_, p)| p.abs()).sum()
}

/// a × b with each component a₁b₂ − a₂b₁ computed by Kahan's fused-multiply-add algorithm: error
/// below 2 ulp of the component itself, so the normal of two nearly parallel generators is as
/// accurate as that of two orthogonal ones (the naive products lose every digit they share).
fn accurate_cross(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    let det2 = |p: f64, q: f64, r: f64, s: f64| {
        // p q − r s
        let w = r * s;
        let e = (-r).mul_add(s, w);
        p.mul_add(q, -w) + e
    };
    Vector3::new(det2(a.y, b.z, a.z, b.y), det2(a.z, b.x, a.x, b.z), det2(a.x, b.y, a.y, b.x))
}

/// The facets of `facets` without repeats: unit normals (`coordinates`) within
/// `tolerances::SAME_NORMAL` are one facet, found from different subsets of coplanar generators, and
/// the one kept of each group is the one of smallest `offset`. Each is a supporting halfspace, but their
/// normals differ by rounding, which over a long zonotope moves a thin one's offset by much more: three
/// coplanar generators of limits 1e5…1e6 (rotated, so coplanar only to rounding), two of them 1.7e-3
/// from parallel, beside one of 1e-6 across the plane, gave a slab whose first-found normal — of the
/// nearly parallel pair — put its face 3.9 % too far out (the exact value: 1.00025e-6). In
/// O(m log m): sorted by their projection on a fixed generic direction p, repeats are neighbours in
/// that order (|pᵀ(a − b)| ≤ |a − b|), so each normal is compared only with the ones whose projections
/// lie within the tolerance.
pub(crate) fn distinct_facets<V>(facets: Vec<V>, coordinates: impl Fn(&V) -> &[f64], offset: impl Fn(&V) -> f64) -> Vec<V> {
    let Some(first) = facets.first() else { return facets };
    // A fixed direction with irrational-looking, distinct components: ties in it are only repeats.
    let dim = coordinates(first).len();
    let p: Vec<f64> = (0..dim).map(|i| ((i as f64 + 1.0) * 0.754_877_666_246_692_7).fract() + 0.1).collect();
    let p_norm = p.iter().map(|x| x * x).sum::<f64>().sqrt();
    let key = |v: &V| coordinates(v).iter().zip(&p).map(|(a, b)| a * b).sum::<f64>() / p_norm;
    let distance_squared = |a: &V, b: &V| coordinates(a).iter().zip(coordinates(b)).map(|(x, y)| (x - y) * (x - y)).sum::<f64>();
    let mut order: Vec<(f64, usize)> = facets.iter().enumerate().map(|(i, v)| (key(v), i)).collect();
    // A total order (index as the tie-break), so the unstable sort gives the stable sort's result.
    order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let tol = tolerances::SAME_NORMAL;
    // Each group as (the key of its first member, its member of smallest offset so far).
    let mut kept: Vec<(f64, usize)> = Vec::with_capacity(order.len());
    for (key, i) in order {
        let group = kept
            .iter_mut()
            .rev()
            .take_while(|(k, _)| key - *k <= tol)
            .find(|(_, j)| distance_squared(&facets[*j], &facets[i]) <= tol * tol);
        match group {
            Some((_, j)) => {
                if offset(&facets[i]) < offset(&facets[*j]) {
                    *j = i;
                }
            }
            None => kept.push((key, i)),
        }
    }
    // The kept member of each group, in the original order.
    let mut keep = vec![false; facets.len()];
    for (_, i) in kept {
        keep[i] = true;
    }
    facets.into_iter().zip(keep).filter_map(|(v, keep)| keep.then_some(v)).collect()
}

impl Zonotope {
    /// The vertices of Z, one per column: each is a box-corner image Σᵢ sᵢ gᵢ, sᵢ = ±1.
    ///
    /// Every vertex lies on a facet, and the facet with unit normal c is the translate
    /// Σ_{i∉S} sign(cᵀgᵢ) gᵢ + Z_S, with S = { i : |cᵀĝᵢ| ≤ `tolerances::IN_FACET_PLANE` } the generators
    /// in the facet plane and Z_S their zonotope, one dimension lower. In general position S is the
    /// r − 1 independent generators c was built from, the facet a parallelotope, and its 2^(r−1)
    /// corners are vertices; otherwise (coplanar generators) the vertices of Z_S follow by the same
    /// construction on those generators projected onto c^⊥, down to a point (a 2-D face of a 3-D
    /// zonotope directly, by sorting its generators by angle: `zonogon_signs`). The recursion yields sign
    /// vectors, so every vertex is an exact corner image (it meets every facet inequality
    /// cᵀv ≤ Σᵢ|cᵀgᵢ| to rounding), with no vertex enumeration over C(m, r) subsets of facets. Points
    /// closer than 1e-8 of the largest vertex norm are merged (they come from generators that are
    /// coplanar to ~1e-9 only, and are not numerically distinct vertices).
    pub fn vertices(&self) -> Result<DMatrix<f64>> {
        self.vertices_with_facets(&self.halfspaces()?)
    }

    /// [`Zonotope::vertices`] with the facets already computed (`facets` must be `self.halfspaces()`).
    pub(crate) fn vertices_with_facets(&self, facets: &Halfspaces) -> Result<DMatrix<f64>> {
        let (dim, n) = self.generators.shape();
        // Signs depend on directions only: the recursion runs on the unit directions, the corner
        // images use the true generators.
        let (unit, _) = self.unit_generators();
        let mut signs = SignVectors::default();
        let all: Vec<usize> = (0..n).collect();
        collect_vertex_signs(&unit, &all, &mut vec![1; n], tolerances::IN_FACET_PLANE, dim, Some(facets), &mut signs)?;
        let points = signs.distinct_points(&self.generators);
        let radius = 1e-8 * points.iter().map(|p| p.norm()).fold(0.0, f64::max);
        let mut vertices: Vec<DVector<f64>> = Vec::new();
        for p in points {
            if !vertices.iter().any(|v| (v[0] - p[0]).abs() <= radius && distance_squared(v, &p) <= radius * radius) {
                vertices.push(p);
            }
        }
        Ok(if vertices.is_empty() { DMatrix::zeros(dim, 0) } else { DMatrix::from_columns(&vertices) })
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
) -> Result<()> {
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
        return Ok(());
    }
    let g = g.select_columns(&live);
    let idx: Vec<usize> = live.iter().map(|&k| idx[k]).collect();
    let computed;
    let halfspaces = match facets {
        // Negligible generators change no facet (halfspaces() drops their cross products too).
        Some(h) => h,
        _ => {
            computed = Zonotope { generators: g.clone() }.halfspaces()?;
            &computed
        }
    };
    let rank = halfspaces.dim() - halfspaces.equalities.nrows();
    if halfspaces.normals.nrows() == 0 {
        out.push(signs);
        return Ok(());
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
            collect_vertex_signs(&projected, &face_idx, signs, tol, budget.min(rank) - 1, None, out)?;
        }
    }
    Ok(())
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
    if let [first, .., last] = groups.as_mut_slice() {
        if first.unit.cross(&last.first).norm() <= tol {
            let flipped = std::mem::take(&mut last.members).into_iter().map(|(k, o)| (k, -o));
            first.members.extend(flipped);
            groups.pop();
        }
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
        if (j + r + 1).is_multiple_of(2) {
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

/// Whether the n unit directions in ℝᴰ (D = 2 or 3, as 3-vectors with z = 0 in the plane; unit or
/// zero) certainly span ℝᴰ in the sense
/// of [`Subspace::range_of`] (every singular value above `tolerances::RANK` of the largest), decided
/// without the SVD: some D of them span a parallelepiped of volume v = |det| ≥ 1e-6. Then the D×D
/// submatrix has σ_min ≥ v / (√D)^(D−1) (its other singular values are at most √D) and the whole matrix
/// σ_max ≤ √n, so σ_min/σ_max ≥ 1e-6 / (3 √n) — above 1e-9 for any n below 10⁵. When no D-subset is
/// that thick (nearly flat sets, or more than 10⁵ generators) the caller decides by the SVD.
fn spans_task_space(unit: &[Vector3<f64>], dim: usize) -> bool {
    const THICK: f64 = 1e-6;
    let n = unit.len();
    if n >= 100_000 || n < dim {
        return false;
    }
    let col = |i: usize| unit[i];
    for i in 0..n {
        for j in i + 1..n {
            let c = col(i).cross(&col(j));
            if dim == 2 {
                if c.z.abs() >= THICK {
                    return true;
                }
                continue;
            }
            for k in j + 1..n {
                if c.dot(&col(k)).abs() >= THICK {
                    return true;
                }
            }
        }
    }
    false
}
