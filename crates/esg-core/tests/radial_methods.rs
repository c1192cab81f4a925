//! The two radial-speed methods against each other, and (for planar weak sets) against a third
//! computation written here: the radial function from the support function,
//! ρ(u) = min over dᵀu = 1 of h(d), minimized by golden-section search along d = u + t u⊥.
//!
//! `Method::Geometric` (facets + Cyrus–Beck clipping, closed-form ellipsoids, GJK + Newton for sums)
//! and `Method::Exact` (Clarabel SOCP in joint space) share no code beyond J and M, so their agreement
//! to 1e-6 is a real cross-check.

mod common;

use common::*;
use esg_core::{directions, AnalysisOptions, ElasticJoints, Hypothesis, Method, Robot, Sense, TaskAxes, VelocityAnalysis};
use nalgebra::{DMatrix, DVector};

const REL: f64 = 1e-6;
const ABS: f64 = 1e-9;

/// Geometric vs exact radial speed for every hypothesis in every sense where it is defined.
fn compare_methods(analysis: &VelocityAnalysis, dirs: &[Vec<f64>], label: &str) -> usize {
    let mut count = 0;
    for sense in Sense::ALL {
        for h in Hypothesis::ALL.into_iter().filter(|h| h.is_defined_in(sense)) {
            let set = analysis.velocity_set(h, sense).unwrap();
            for u in dirs {
                let g = set.radial_speed(u, Method::Geometric).unwrap();
                let e = set
                    .radial_speed(u, Method::Exact)
                    .unwrap_or_else(|err| panic!("{label} {sense} {h} u = {u:?}: exact method failed: {err} (geometric {g})"));
                assert!(
                    close(g, e, REL, ABS),
                    "{label} {sense} {h} u = {u:?}: geometric {g} vs exact {e} (rel {:.2e})",
                    (g - e).abs() / e.abs().max(1e-300)
                );
                count += 1;
            }
        }
    }
    count
}

fn planar3r_analysis(robot: &Robot, q: &[f64]) -> VelocityAnalysis {
    let springs = ElasticJoints::from_energy(robot, &[2.0]).unwrap();
    VelocityAnalysis::new(robot, q, &AnalysisOptions::builder().springs(springs).axes("xy".parse().unwrap()).build()).unwrap()
}

fn arm7_analysis(robot: &Robot, q: &[f64], axes: &str) -> VelocityAnalysis {
    let springs = ElasticJoints::from_stiffness(robot, &[500.0], &[8f64.to_radians()]).unwrap();
    VelocityAnalysis::new(robot, q, &AnalysisOptions::builder().springs(springs).axes(axes.parse::<TaskAxes>().unwrap()).build()).unwrap()
}

fn arm7_configurations() -> Vec<Vec<f64>> {
    let mut rng = SeededRng::new(2024);
    (0..3).map(|_| rng.vec(7, -2.0, 2.0)).collect()
}

/// planar3r, axes xy, 2 J per joint, the paper's three configurations, 24 directions: geometric and
/// exact agree to relative 1e-6 (absolute 1e-9 near zero), all 13 (hypothesis, sense) pairs.
#[test]
fn planar3r_geometric_matches_exact() {
    let robot = planar3r();
    let dirs = directions(2, 24).unwrap();
    let mut n = 0;
    for q in paper_configurations() {
        n += compare_methods(&planar3r_analysis(&robot, &q), &dirs, &format!("planar3r q = {q:?}"));
    }
    assert_eq!(n, 3 * 24 * 13);
}

/// arm7, axes xyz, springs K = 500 Nm/rad, φmax = 8°, three random configurations, 12 Fibonacci
/// directions.
#[test]
fn arm7_xyz_geometric_matches_exact() {
    let robot = arm7();
    let dirs = directions(3, 12).unwrap();
    for q in arm7_configurations() {
        compare_methods(&arm7_analysis(&robot, &q, "xyz"), &dirs, &format!("arm7 xyz q = {q:?}"));
    }
}

/// arm7 with task axes xy (the strong sense still constrains all of ω).
#[test]
fn arm7_xy_geometric_matches_exact() {
    let robot = arm7();
    let dirs = directions(2, 12).unwrap();
    for q in arm7_configurations() {
        compare_methods(&arm7_analysis(&robot, &q, "xy"), &dirs, &format!("arm7 xy q = {q:?}"));
    }
}

/// Support function of the weak sets, written here from the joint-space descriptions (paper 000,
/// docs/design.md §2): box image h(d) = Σ l_i |(J_vᵀd)_i|, energy ellipsoid h(d) = sqrt(2V dᵀ J_v M⁻¹ J_vᵀ d),
/// H2c the sum of the motor box and the spring ellipsoid of energy U.
fn weak_support(
    h: Hypothesis,
    j: &DMatrix<f64>,
    m_inv: &DMatrix<f64>,
    theta: &[f64],
    boxes: &[f64],
    v: f64,
    u: f64,
) -> impl Fn(&DVector<f64>) -> f64 {
    let j = j.clone();
    let m_inv = m_inv.clone();
    let theta = theta.to_vec();
    let boxes = boxes.to_vec();
    move |d: &DVector<f64>| {
        let jt_d = j.transpose() * d;
        let box_h = |l: &[f64]| jt_d.iter().zip(l).map(|(x, l)| l * x.abs()).sum::<f64>();
        let ell_h = |energy: f64| (2.0 * energy * jt_d.dot(&(&m_inv * &jt_d))).max(0.0).sqrt();
        match h {
            Hypothesis::Tmp => box_h(&theta),
            Hypothesis::H2a | Hypothesis::H2b => box_h(&boxes),
            Hypothesis::H1a | Hypothesis::H1b => ell_h(v),
            Hypothesis::H2c => box_h(&theta) + ell_h(u),
            Hypothesis::H2cSimple => unreachable!(),
        }
    }
}

/// ρ(u) = min_t h(u + t u⊥) (h convex, so golden-section search converges).
fn radial_from_support(support: impl Fn(&DVector<f64>) -> f64, u: &[f64]) -> f64 {
    let u = DVector::from_column_slice(u);
    let perp = DVector::from_column_slice(&[-u[1], u[0]]);
    let f = |t: f64| support(&(&u + &perp * t));
    let (mut a, mut b) = (-50.0, 50.0);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..120 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    f(0.5 * (a + b))
}

/// Third method for the weak planar sets: the support-function minimization above, with J and M taken
/// from the analysis (both checked against closed forms in planar3r_closed_form.rs), V and the box
/// half-widths from the hand formulas of the paper. Both library methods agree with it to 1e-7.
#[test]
fn planar3r_weak_radial_matches_support_function_minimum() {
    let robot = planar3r();
    for q in paper_configurations() {
        let analysis = planar3r_analysis(&robot, &q);
        let j = analysis.task_jacobian();
        let m = analysis.mass_matrix().clone();
        let m_inv = m.clone().try_inverse().unwrap();
        let theta = vec![2.0; 3];
        let u_total = 6.0;
        let th = DVector::from_column_slice(&theta);
        let v_ch = 0.5 * th.dot(&(&m * &th)) + u_total;
        let eig = m.clone().symmetric_eigen();
        let sqrt_2m = &eig.eigenvectors * DMatrix::from_diagonal(&eig.eigenvalues.map(|l| (2.0 * l).sqrt())) * eig.eigenvectors.transpose();
        let v_f = v_ch + th.dot(&(sqrt_2m * DVector::from_element(3, 2f64.sqrt())));
        for h in [Hypothesis::Tmp, Hypothesis::H1a, Hypothesis::H1b, Hypothesis::H2a, Hypothesis::H2b, Hypothesis::H2c] {
            let boxes: Vec<f64> = (0..3)
                .map(|i| {
                    let inertia: f64 = if h == Hypothesis::H2b { m[(i, i)] } else { 0.5 };
                    2.0 + (2.0 * 2.0 / inertia).sqrt()
                })
                .collect();
            let v = if h == Hypothesis::H1b { v_f } else { v_ch };
            let set = analysis.velocity_set(h, Sense::Weak).unwrap();
            for u in directions(2, 24).unwrap() {
                let reference = radial_from_support(weak_support(h, &j, &m_inv, &theta, &boxes, v, u_total), &u);
                for method in [Method::Geometric, Method::Exact] {
                    let got = set.radial_speed(&u, method).unwrap();
                    assert!(close(got, reference, 1e-7, 1e-12), "{h} {method:?} u = {u:?}: {got} vs support-function minimum {reference}");
                }
            }
        }
    }
}

/// The radial function is positively homogeneous of degree 0 in the direction: a scaled direction
/// (not unit length) gives the same speed for both methods.
#[test]
fn radial_speed_normalizes_direction() {
    let robot = planar3r();
    let analysis = planar3r_analysis(&robot, &deg(&[110.0, -70.0, -70.0]));
    for sense in Sense::ALL {
        for h in Hypothesis::ALL.into_iter().filter(|h| h.is_defined_in(sense)) {
            let set = analysis.velocity_set(h, sense).unwrap();
            for method in [Method::Geometric, Method::Exact] {
                let a = set.radial_speed(&[0.6, -0.8], method).unwrap();
                let b = set.radial_speed(&[3.0, -4.0], method).unwrap();
                assert!(close(a, b, 1e-9, 1e-12), "{sense} {h} {method:?}: {a} vs {b}");
            }
        }
    }
}
