//! V- and H-representations of the polytope sets (`VelocitySet::polytope`), checked against the
//! definition of a zonotope computed here: the 2ⁿ box corners mapped by J_v diag(l), zonotope
//! combinatorics (in 2-D: 2n vertices and edges for n pairwise non-parallel generators; in 3-D: each
//! plane spanned by generators carries two facets, each a 2k-gon for its k generator directions, and
//! Euler's formula gives the vertices — 2·C(n,2) facets and 2 + n(n−1) vertices in general
//! position), and for the strong sense the exact cone program (a vertex v of the strong set lies on
//! its boundary: ρ(v/|v|) = |v|) and a linear program written in common/mod.rs for its support
//! function. Vertices must be distinct (pairwise ≥ 1e-6 · scale); the support function of the vertex
//! list must equal the zonotope's Σ l_i |(J_vᵀd)_i| (weak) or the LP value (strong).
//!
//! Tolerances, relative to the largest vertex norm: 1e-9 for weak sets, except 1e-8 for arm7, whose
//! nearly coplanar shoulder generators (see `arm7_weak_xyz_tmp_zonotope`) put vertices up to 1.5e-9
//! (relative) from the corner images. Strong sets are slices of a
//! (d+3)-dimensional zonotope whose facet normals carry rounding errors that slicing amplifies; on
//! arm7 (strong h2b) the vertices exceed their own halfspaces by up to 1.5e-10 and the LP's support by
//! up to 8.9e-10 (relative), so strong sets use 1e-9 (halfspaces) and 5e-9 (support). (Before facet
//! offsets left out the facet's own generators, 3.7e-10 and 5.5e-9, and earlier 2.4e-9 and 2.1e-8,
//! under tolerances of 1e-8 and 1e-7.)

mod common;

use common::*;
use esg_core::geometry::Polytope;
use esg_core::{AnalysisOptions, ElasticJoints, Hypothesis, Method, Robot, Sense, VelocityAnalysis};
use nalgebra::{DMatrix, DVector};

fn analysis(robot: &Robot, q: &[f64], axes: &str) -> VelocityAnalysis {
    let springs = ElasticJoints::from_energy(robot, &[2.0]).unwrap();
    VelocityAnalysis::new(robot, q, &AnalysisOptions::builder().springs(springs).axes(axes.parse().unwrap()).build()).unwrap()
}

fn polytope(a: &VelocityAnalysis, h: Hypothesis, sense: Sense) -> Polytope {
    a.velocity_set(h, sense).unwrap().polytope().unwrap().expect("a box hypothesis is a polytope")
}

/// The images J_v diag(l) s of the 2ⁿ sign vectors s ∈ {−1, 1}ⁿ.
fn corner_images(j: &DMatrix<f64>, limits: &[f64]) -> Vec<DVector<f64>> {
    let n = j.ncols();
    (0..1usize << n)
        .map(|mask| {
            let s = DVector::from_fn(n, |i, _| if mask & (1 << i) != 0 { limits[i] } else { -limits[i] });
            j * s
        })
        .collect()
}

/// The largest vertex norm.
fn scale_of(p: &Polytope) -> f64 {
    p.vertices.column_iter().map(|v| v.norm()).fold(0.0f64, f64::max).max(1e-12)
}

/// max over the vertices of dᵀv.
fn vertex_support(p: &Polytope, d: &[f64]) -> f64 {
    let d = DVector::from_column_slice(d);
    p.vertices.column_iter().map(|v| v.dot(&d)).fold(f64::NEG_INFINITY, f64::max)
}

fn check_distinct(p: &Polytope, label: &str) {
    let scale = scale_of(p);
    let vs: Vec<DVector<f64>> = p.vertices.column_iter().map(|v| v.into_owned()).collect();
    for i in 0..vs.len() {
        for j in 0..i {
            let d = (&vs[i] - &vs[j]).norm();
            assert!(d > 1e-6 * scale, "{label}: vertices {j} and {i} are {d:e} apart (duplicates)");
        }
    }
}

/// Facet and vertex counts of the 3-D zonotope with generators the columns of `g`, by hand
/// combinatorics: zero generators dropped, parallel ones merged into directions; every plane spanned by
/// two directions carries two facets (2k-gons, k = directions in the plane); each edge lies on two
/// facets, so e = Σ_planes 2k, and v = 2 − f + e.
fn zonotope_counts_3d(g: &DMatrix<f64>) -> (usize, usize) {
    let scale = g.column_iter().map(|c| c.norm()).fold(0.0, f64::max);
    let mut dirs: Vec<nalgebra::Vector3<f64>> = Vec::new();
    for c in g.column_iter() {
        let c = nalgebra::Vector3::new(c[0], c[1], c[2]);
        if c.norm() <= 1e-9 * scale {
            continue;
        }
        let u = c.normalize();
        if !dirs.iter().any(|d| d.cross(&u).norm() <= 1e-9) {
            dirs.push(u);
        }
    }
    let mut planes: Vec<(nalgebra::Vector3<f64>, usize)> = Vec::new();
    for i in 0..dirs.len() {
        for j in 0..i {
            let n = dirs[i].cross(&dirs[j]).normalize();
            if !planes.iter().any(|(m, _)| m.cross(&n).norm() <= 1e-9) {
                let k = dirs.iter().filter(|d| d.dot(&n).abs() <= 1e-9).count();
                planes.push((n, k));
            }
        }
    }
    let f = 2 * planes.len();
    let e: usize = planes.iter().map(|(_, k)| 2 * k).sum();
    (f, 2 + e - f)
}

/// A v ≤ b + tol and E v = 0 for `v`.
fn satisfies(p: &Polytope, v: &DVector<f64>, tol: f64) -> bool {
    let h = &p.halfspaces;
    (&h.normals * v - &h.offsets).iter().all(|r| *r <= tol) && (&h.equalities * v).iter().all(|r| r.abs() <= tol)
}

/// Weak-sense checks: every vertex satisfies every halfspace, every corner image too, every vertex is
/// a corner image, and every facet is tight at ≥ d vertices (d the dimension).
fn check_weak(p: &Polytope, j: &DMatrix<f64>, limits: &[f64], tol_rel: f64, label: &str) {
    let tol = tol_rel * scale_of(p);
    let corners = corner_images(j, limits);
    let d = j.nrows();
    assert_eq!(p.vertices.nrows(), d, "{label}: vertex dimension");
    for (k, v) in p.vertices.column_iter().enumerate() {
        let v = v.into_owned();
        assert!(satisfies(p, &v, tol), "{label}: vertex {k} = {v} violates a halfspace");
        let nearest = corners.iter().map(|c| (c - &v).norm()).fold(f64::INFINITY, f64::min);
        assert!(nearest <= tol, "{label}: vertex {k} = {v} is {nearest:e} from every box-corner image");
    }
    for c in &corners {
        assert!(satisfies(p, c, tol), "{label}: box-corner image {c} violates a halfspace");
    }
    // Support function of the vertex list = zonotope support Σ l_i |(Jᵀd)_i| (no vertex missing),
    // and every facet offset is the support value in its normal.
    let zonotope_support = |d: &DVector<f64>| (j.transpose() * d).iter().zip(limits).map(|(x, l)| l * x.abs()).sum::<f64>();
    let mut rng = SeededRng::new(17);
    for _ in 0..60 {
        let d = DVector::from_vec(rng.unit(j.nrows()));
        assert_close(vertex_support(p, d.as_slice()), zonotope_support(&d), 0.0, tol, &format!("{label}: support along {d}"));
    }
    for (i, row) in p.halfspaces.normals.row_iter().enumerate() {
        let n = row.transpose();
        assert_close(p.halfspaces.offsets[i], zonotope_support(&n), 0.0, tol, &format!("{label}: offset of facet {i}"));
    }
    let h = &p.halfspaces;
    let affine_dim = d - h.equalities.nrows();
    for (i, row) in h.normals.row_iter().enumerate() {
        assert_close(row.norm(), 1.0, 0.0, 1e-12, "unit facet normal");
        let tight = p.vertices.column_iter().filter(|v| ((row * v)[0] - h.offsets[i]).abs() <= tol).count();
        assert!(tight >= affine_dim, "{label}: facet {i} touches only {tight} vertices");
    }
    check_distinct(p, label);
}

/// Strong-sense checks: every vertex satisfies every halfspace and lies on the boundary of the strong
/// set according to the exact cone program: ρ_exact(v/|v|) = |v|.
fn check_strong(a: &VelocityAnalysis, h: Hypothesis, p: &Polytope, label: &str) {
    let tol = 1e-9 * scale_of(p);
    let limits = a.box_limits(h).unwrap();
    let mut rng = SeededRng::new(3);
    for _ in 0..40 {
        let d = rng.unit(p.vertices.nrows());
        let from_vertices = vertex_support(p, &d);
        let lp = strong_box_support(&a.task_jacobian(), &a.angular_jacobian(), &limits, &d);
        assert_close(from_vertices, lp, 0.0, 5e-9 * scale_of(p), &format!("{label}: support along {d:?} (vertices vs LP)"));
    }
    let set = a.velocity_set(h, Sense::Strong).unwrap();
    assert!(p.vertices.ncols() >= 3, "{label}: only {} strong vertices", p.vertices.ncols());
    check_distinct(p, label);
    for (k, v) in p.vertices.column_iter().enumerate() {
        let v = v.into_owned();
        assert!(satisfies(p, &v, tol), "{label}: strong vertex {k} violates a halfspace");
        let r = set.radial_speed(v.as_slice(), Method::Exact).unwrap();
        assert_close(r, v.norm(), 1e-6, 0.0, &format!("{label}: exact radial speed through strong vertex {k}"));
    }
}

/// planar3r weak tmp at the paper's configurations: a hexagon (2n = 6 vertices and facets; the paper's
/// Fig. 1 TMP), with the checks above.
#[test]
fn planar3r_weak_tmp_is_hexagon() {
    let robot = planar3r();
    for q in paper_configurations() {
        let a = analysis(&robot, &q, "xy");
        let p = polytope(&a, Hypothesis::Tmp, Sense::Weak);
        assert_eq!(p.vertices.ncols(), 6, "hexagon vertices at q = {q:?}");
        assert_eq!(p.halfspaces.normals.nrows(), 6, "hexagon edges at q = {q:?}");
        assert_eq!(p.halfspaces.equalities.nrows(), 0, "full-dimensional");
        check_weak(&p, &a.task_jacobian(), &[2.0; 3], 1e-9, &format!("planar3r weak tmp q = {q:?}"));
    }
}

/// planar3r weak h2a: a hexagon with the hand half-widths 2 + √(2·2/0.5) (module planar3r_closed_form).
#[test]
fn planar3r_weak_h2a_corners() {
    let robot = planar3r();
    let q = deg(&[110.0, -70.0, -70.0]);
    let a = analysis(&robot, &q, "xy");
    let p = polytope(&a, Hypothesis::H2a, Sense::Weak);
    assert_eq!(p.vertices.ncols(), 6);
    check_weak(&p, &a.task_jacobian(), &[2.0 + 8f64.sqrt(); 3], 1e-9, "planar3r weak h2a");
    assert_eq!(a.box_limits(Hypothesis::H2a).unwrap(), vec![2.0 + 8f64.sqrt(); 3]);
}

/// planar3r strong tmp, h2a, h2b: vertices on the boundary per the exact method, and inside the weak
/// polytope of the same hypothesis.
#[test]
fn planar3r_strong_vertices_are_on_the_exact_boundary() {
    let robot = planar3r();
    for q in paper_configurations() {
        let a = analysis(&robot, &q, "xy");
        for h in [Hypothesis::Tmp, Hypothesis::H2a, Hypothesis::H2b] {
            let p = polytope(&a, h, Sense::Strong);
            check_strong(&a, h, &p, &format!("planar3r strong {h} q = {q:?}"));
            let weak = polytope(&a, h, Sense::Weak);
            for v in p.vertices.column_iter() {
                assert!(satisfies(&weak, &v.into_owned(), 1e-9 * scale_of(&weak)), "strong {h} vertex outside the weak set");
            }
        }
    }
}

/// arm7 weak xyz tmp at random configurations: every vertex a corner image, all 128 corner images
/// inside, support and facet offsets equal to the zonotope's. (No vertex count: arm7 is far from
/// general position — the TCP lies on joint 7's axis, so that generator is zero; axes 3, 4, 5 meet at
/// the elbow and 1, 2, 3 at the shoulder, so those generators are coplanar, the shoulder only to
/// ~1e-9 because the URDF writes π/2 as 1.5707963, which leaves facets and vertices that differ by
/// ~1e-9 and are not numerically resolvable. Before the fix in vertex_enumeration.rs six points
/// 0.37–0.49 m/s away from every corner image, in the middle of such a facet, were listed as vertices.)
#[test]
fn arm7_weak_xyz_tmp_zonotope() {
    let robot = arm7();
    let limits = robot.motor_velocity_limits(None).unwrap();
    assert_eq!(limits, vec![1.7, 1.75, 1.95, 2.2, 2.45, 2.55, 2.6], "limits of data/arm7.urdf");
    let mut rng = SeededRng::new(99);
    for _ in 0..3 {
        let q = rng.vec(7, -2.0, 2.0);
        let a = analysis(&robot, &q, "xyz");
        let p = polytope(&a, Hypothesis::Tmp, Sense::Weak);
        check_weak(&p, &a.task_jacobian(), &limits, 1e-8, &format!("arm7 weak tmp q = {q:?}"));
    }
}

/// The same checks on the general vertex enumeration (`Halfspaces::to_polytope`) applied to the
/// zonotope facets directly, whichever path `VelocitySet::polytope` takes for weak sets.
#[test]
fn arm7_weak_xyz_vertex_enumeration() {
    use esg_core::geometry::Zonotope;
    let robot = arm7();
    let limits = robot.motor_velocity_limits(None).unwrap();
    let mut rng = SeededRng::new(99);
    for _ in 0..3 {
        let q = rng.vec(7, -2.0, 2.0);
        let a = analysis(&robot, &q, "xyz");
        let j = a.task_jacobian();
        let p = Zonotope::from_box(&j, &limits).halfspaces().unwrap().to_polytope().unwrap();
        check_weak(&p, &j, &limits, 1e-8, &format!("arm7 zonotope facets → vertices q = {q:?}"));
    }
}

/// A 5-joint chain without special structure (seeded random axes and offsets): general position, so
/// 2·C(5,2) = 20 facets and 2 + 5·4 = 22 vertices; corner checks.
#[test]
fn generic_chain_weak_xyz_tmp_zonotope() {
    let mut rng = SeededRng::new(4242);
    let chain = seeded_chain(&mut rng, 5);
    let robot = chain.robot();
    let limits = robot.motor_velocity_limits(None).unwrap();
    for _ in 0..3 {
        let q = rng.vec(5, -3.0, 3.0);
        let a = analysis(&robot, &q, "xyz");
        let j = a.task_jacobian();
        assert_eq!(zonotope_counts_3d(&j), (20, 22), "general position");
        let p = polytope(&a, Hypothesis::Tmp, Sense::Weak);
        assert_eq!(p.halfspaces.normals.nrows(), 20, "facets at q = {q:?}");
        assert_eq!(p.vertices.ncols(), 22, "vertices at q = {q:?}");
        check_weak(&p, &j, &limits, 1e-9, &format!("generic chain q = {q:?}"));
    }
}

/// arm7 strong xyz tmp and h2b (null(J_ω) is 4-dimensional, so the strong set is a 3-D polytope):
/// distinct vertices, on the exact boundary, support equal to the LP's. (Before the fixes in
/// vertex_enumeration.rs, q from seed 7 gave 88 vertices for tmp, 28 of them copies of others within
/// 5e-8, and 22 more points that are not extreme.)
#[test]
fn arm7_strong_xyz_vertices() {
    let robot = arm7();
    for seed in [7, 8] {
        let q = SeededRng::new(seed).vec(7, -2.0, 2.0);
        let a = analysis(&robot, &q, "xyz");
        for h in [Hypothesis::Tmp, Hypothesis::H2b] {
            let p = polytope(&a, h, Sense::Strong);
            assert_eq!(p.halfspaces.equalities.nrows(), 0, "the strong set is full-dimensional");
            check_strong(&a, h, &p, &format!("arm7 strong {h} q = {q:?}"));
        }
    }
}

/// Sets with curved boundary have no polytope.
#[test]
fn curved_sets_have_no_polytope() {
    let robot = planar3r();
    let a = analysis(&robot, &deg(&[110.0, -70.0, -70.0]), "xy");
    for sense in Sense::ALL {
        for h in [Hypothesis::H1a, Hypothesis::H1b, Hypothesis::H2c] {
            assert!(a.velocity_set(h, sense).unwrap().polytope().unwrap().is_none(), "{sense} {h}");
        }
    }
}

/// planar3r at q = 0 (stretched): the weak tmp set is the segment {0} × [−6, 6] — two vertices,
/// one equality (the x-axis is flat), and the corner checks.
#[test]
fn planar3r_stretched_weak_tmp_is_a_segment() {
    let robot = planar3r();
    let a = analysis(&robot, &[0.0; 3], "xy");
    let p = polytope(&a, Hypothesis::Tmp, Sense::Weak);
    assert_eq!(p.vertices.ncols(), 2);
    assert_eq!(p.halfspaces.equalities.nrows(), 1);
    let mut ys: Vec<f64> = p.vertices.column_iter().map(|v| v[1]).collect();
    ys.sort_by(f64::total_cmp);
    assert_close(ys[0], -6.0, 0.0, 1e-12, "lower end");
    assert_close(ys[1], 6.0, 0.0, 1e-12, "upper end");
    check_weak(&p, &a.task_jacobian(), &[2.0; 3], 1e-9, "planar3r q = 0");
}

/// Vertex enumeration on hand-written halfspaces: the segment −1.978 ≤ x ≤ 1.978 on the x-axis of
/// R² (equality y = 0), with redundant rows x ≤ 3.358, −x ≤ 2.622 listed first, and a nearly
/// irrelevant row (normal ~(1, −1e-10)) with offset 8e8 — the shape of arm7's strong TMP slice at
/// q = 0. The vertices must be exactly ±1.978, whatever the row order.
#[test]
fn vertex_enumeration_ignores_far_redundant_rows() {
    use esg_core::geometry::Halfspaces;
    use nalgebra::DMatrix;
    let rows: [([f64; 2], f64); 6] = [
        ([-1.0, 0.0], 2.622),
        ([1.0, 0.0], 3.358),
        ([1.0, -1e-10], 8.16e8),
        ([-1.0, 0.0], 1.978),
        ([1.0, 0.0], 1.978),
        ([-1.0, 1e-10], 8.16e8),
    ];
    for rotation in 0..rows.len() {
        let order: Vec<_> = (0..rows.len()).map(|i| rows[(i + rotation) % rows.len()]).collect();
        let normals = DMatrix::from_fn(order.len(), 2, |i, j| order[i].0[j]);
        let offsets = DVector::from_iterator(order.len(), order.iter().map(|r| r.1));
        let h = Halfspaces { normals, offsets, equalities: DMatrix::from_row_slice(1, 2, &[0.0, 1.0]) };
        let p = h.to_polytope().unwrap();
        let mut xs: Vec<f64> = p.vertices.column_iter().map(|v| v[0]).collect();
        xs.sort_by(f64::total_cmp);
        assert_eq!(xs.len(), 2, "order {rotation}: vertices {xs:?}");
        assert_close(xs[0], -1.978, 0.0, 1e-12, &format!("order {rotation}: lower end"));
        assert_close(xs[1], 1.978, 0.0, 1e-12, &format!("order {rotation}: upper end"));
    }
}
