//! `VelocitySet::support` (the support function h(d) = max dᵀν over the set) and `max_speeds`,
//! against formulas written here: box image h(d) = Σ lᵢ |(J_vᵀd)ᵢ|, energy ellipsoid
//! h(d) = √(2V dᵀ J_v M⁻¹ J_vᵀ d), Minkowski sum = sum of the two (docs/design.md §2), the strong box image by
//! the linear program of common/mod.rs; and the inequality ρ(u) ≤ h(u) (a point s·u of the set has
//! uᵀ(s·u) = s ≤ h(u)).

mod common;

use common::*;
use esg_core::{max_speeds, AnalysisOptions, ElasticJoints, Hypothesis, Method, Robot, Sense, VelocityAnalysis};
use nalgebra::{DMatrix, DVector};

fn analysis(robot: &Robot, q: &[f64], axes: &str) -> VelocityAnalysis {
    let springs = ElasticJoints::from_stiffness(robot, &[500.0], &[8f64.to_radians()]).unwrap();
    VelocityAnalysis::new(robot, q, &AnalysisOptions::builder().springs(springs).axes(axes.parse().unwrap()).build()).unwrap()
}

/// Hand support functions of the weak sets.
fn weak_support(a: &VelocityAnalysis, h: Hypothesis, d: &DVector<f64>) -> f64 {
    let j = a.task_jacobian();
    let m_inv: DMatrix<f64> = a.mass_matrix().clone().try_inverse().unwrap();
    let jt_d = j.transpose() * d;
    let box_h = |l: &[f64]| jt_d.iter().zip(l).map(|(x, l)| l * x.abs()).sum::<f64>();
    let ell_h = |v: f64| (2.0 * v * jt_d.dot(&(&m_inv * &jt_d))).sqrt();
    let theta = a.motor_limits().to_vec();
    let u: f64 = a.elastic().unwrap().total_energy();
    let v_ch = 0.5 * DVector::from_column_slice(&theta).dot(&(a.mass_matrix() * DVector::from_column_slice(&theta))) + u;
    match h {
        Hypothesis::Tmp => box_h(&theta),
        Hypothesis::H2a | Hypothesis::H2b => box_h(&a.box_limits(h).unwrap()),
        Hypothesis::H1a => ell_h(v_ch),
        Hypothesis::H1b => ell_h(a.ellipsoid_energy(Hypothesis::H1b).unwrap()),
        Hypothesis::H2c => box_h(&theta) + ell_h(u),
        Hypothesis::H2cSimple => unreachable!(),
    }
}

/// Weak sets of arm7 (xyz and xy) and planar3r: support equals the hand formulas (1e-9 relative).
#[test]
fn weak_support_matches_closed_forms() {
    let (arm, planar) = (arm7(), planar3r());
    let mut rng = SeededRng::new(8);
    let cases: Vec<(&Robot, Vec<f64>, &str)> =
        vec![(&arm, rng.vec(7, -2.0, 2.0), "xyz"), (&arm, rng.vec(7, -2.0, 2.0), "xy"), (&planar, deg(&[110.0, -70.0, -70.0]), "xy")];
    for (robot, q, axes) in cases {
        let a = analysis(robot, &q, axes);
        for h in [Hypothesis::Tmp, Hypothesis::H1a, Hypothesis::H1b, Hypothesis::H2a, Hypothesis::H2b, Hypothesis::H2c] {
            let set = a.velocity_set(h, Sense::Weak).unwrap();
            for _ in 0..8 {
                let d = rng.unit(axes.len());
                let got = set.support(&d).unwrap().expect("weak sets have a support function");
                let expected = weak_support(&a, h, &DVector::from_column_slice(&d));
                assert!(close(got, expected, 1e-9, 1e-12), "{axes} weak {h} d = {d:?}: {got} vs {expected}");
                // Support is positively homogeneous of degree 1.
                let d3: Vec<f64> = d.iter().map(|x| 3.0 * x).collect();
                assert!(close(set.support(&d3).unwrap().unwrap(), 3.0 * got, 1e-9, 1e-12), "homogeneity");
            }
        }
    }
}

/// Strong polytope sets (tmp, h2a, h2b): support equals the LP's; strong curved sets report `None`.
#[test]
fn strong_support() {
    let robot = planar3r();
    let a = analysis(&robot, &deg(&[110.0, -70.0, -70.0]), "xy");
    let mut rng = SeededRng::new(9);
    for h in [Hypothesis::Tmp, Hypothesis::H2a, Hypothesis::H2b] {
        let set = a.velocity_set(h, Sense::Strong).unwrap();
        let limits = a.box_limits(h).unwrap();
        for _ in 0..20 {
            let d = rng.unit(2);
            let got = set.support(&d).unwrap().expect("polytope");
            let lp = strong_box_support(&a.task_jacobian(), &a.angular_jacobian(), &limits, &d);
            assert!(close(got, lp, 1e-8, 1e-10), "strong {h} d = {d:?}: {got} vs LP {lp}");
        }
    }
    for h in [Hypothesis::H1a, Hypothesis::H1b, Hypothesis::H2c] {
        assert_eq!(a.velocity_set(h, Sense::Strong).unwrap().support(&[1.0, 0.0]).unwrap(), None, "strong {h}");
    }
}

/// ρ(u) ≤ h(u) wherever the support is defined, both methods, planar3r and arm7.
#[test]
fn radial_never_exceeds_support() {
    let (arm, planar) = (arm7(), planar3r());
    let mut rng = SeededRng::new(10);
    for (robot, q, axes) in [(&planar, deg(&[140.0, -100.0, -100.0]), "xy"), (&arm, rng.vec(7, -2.0, 2.0), "xyz")] {
        let a = analysis(robot, &q, axes);
        for sense in Sense::ALL {
            for h in Hypothesis::ALL.into_iter().filter(|h| h.is_defined_in(sense)) {
                let set = a.velocity_set(h, sense).unwrap();
                for _ in 0..4 {
                    let u = rng.unit(axes.len());
                    let Some(support) = set.support(&u).unwrap() else { continue };
                    for m in [Method::Geometric, Method::Exact] {
                        let r = set.radial_speed(&u, m).unwrap();
                        assert!(r <= support * (1.0 + 1e-9) + 1e-12, "{axes} {sense} {h} {m:?}: ρ = {r} > h = {support}");
                    }
                }
            }
        }
    }
}

/// `max_speeds` equals the per-set radial speeds, normalizes the directions and skips h2c-simple in
/// the weak sense.
#[test]
fn speed_table_matches_individual_sets() {
    let robot = planar3r();
    let a = analysis(&robot, &deg(&[110.0, -70.0, -70.0]), "xy");
    let dirs = vec![vec![2.0, 0.0], vec![0.0, -0.5], vec![3.0, 4.0]];
    let table = max_speeds(&a, &Hypothesis::ALL, &Sense::ALL, &dirs, Method::Geometric).unwrap();
    assert_eq!(table.directions, vec![vec![1.0, 0.0], vec![0.0, -1.0], vec![0.6, 0.8]]);
    assert!(table.get(Sense::Weak, Hypothesis::H2cSimple).is_none());
    for sense in Sense::ALL {
        for h in Hypothesis::ALL.into_iter().filter(|h| h.is_defined_in(sense)) {
            let row = table.get(sense, h).unwrap();
            let set = a.velocity_set(h, sense).unwrap();
            for (v, u) in row.iter().zip(&dirs) {
                assert_eq!(*v, set.radial_speed(u, Method::Geometric).unwrap(), "{sense} {h}");
            }
        }
    }
}
