//! Case boundaries (25), (27), (28), reaching/braking cases and design regions of paper 001, and the
//! validation of the joint's parameters.
//!
//! References: the first curves of S_r and S_b are traced here with RK4 (forward, resp. backward in time
//! from the origin for π/ω_d), independent of the library's flow and switching curves.

mod joint_support;

use esg_core::joint::{
    sqrt_esl_b12, sqrt_esl_r23, sqrt_esl_subset_boundary, BrakingCase, DesignRegion, JointDamping, ReachingCase, SwitchingCurve,
};
use esg_core::{Error, ViscoElasticJoint};
use joint_support::rk4_visit;
use std::collections::BTreeSet;

fn joint(d: f64, e: f64) -> ViscoElasticJoint {
    // ω = 2, u_max = 1.5, so φmax = e u_max / ω gives √e_SL = e.
    ViscoElasticJoint::new(0.25, 1.0, JointDamping::Ratio(d), e * 1.5 / 2.0, 1.5).expect("valid joint")
}

/// (26)/(27): the largest deflection of the first curve of S_r (u_max from rest for π/ω_d) is u_max F₃/ω;
/// (28): the largest |φ| of the first curve of S_b (u_max backward from rest for π/ω_d) is
/// u_max √e_SL,b12 / ω. Also against the library's traced switching curves.
#[test]
fn first_switching_curves_match_27_and_28() {
    for i in 0..20 {
        let d = i as f64 * 0.05;
        let j = joint(d, 1.0);
        let (w, u) = (j.omega(), j.u_max());
        let mut sr: f64 = 0.0;
        rk4_visit(w, d, [0.0, 0.0], u, j.switching_time(), 20_000, |x| sr = sr.max(x[1].abs()));
        let mut sb: f64 = 0.0;
        rk4_visit(w, d, [0.0, 0.0], u, -j.switching_time(), 20_000, |x| sb = sb.max(x[1].abs()));
        let r23 = sqrt_esl_r23(d) * u / w;
        let b12 = sqrt_esl_b12(d) * u / w;
        assert!((sr - r23).abs() < 1e-6 * r23, "D = {d}: S_r first curve {sr} vs (27) {r23}");
        assert!((sb - b12).abs() < 1e-6 * b12, "D = {d}: S_b first curve {sb} vs (28) {b12}");
        let lib_r = j.switching_curve(SwitchingCurve::Reaching, 1, 4000)[0].iter().map(|p| p[1].abs()).fold(0.0, f64::max);
        let lib_b = j.switching_curve(SwitchingCurve::Braking, 1, 4000)[0].iter().map(|p| p[1].abs()).fold(0.0, f64::max);
        assert!((lib_r - r23).abs() < 1e-5 * r23 && (lib_b - b12).abs() < 1e-5 * b12, "D = {d}: library curves {lib_r}, {lib_b}");
    }
}

/// The cases switch exactly at the boundaries.
#[test]
fn cases_switch_at_the_boundaries() {
    for i in 0..20 {
        let d = i as f64 * 0.05;
        let r23 = sqrt_esl_r23(d);
        assert_eq!(joint(d, r23 * 0.999).reaching_case(), ReachingCase::R3);
        assert_eq!(joint(d, r23 * 1.001).reaching_case(), ReachingCase::R2);
        let b12 = sqrt_esl_b12(d);
        assert_eq!(joint(d, b12 * 0.999).braking_case(), BrakingCase::B2);
        assert_eq!(joint(d, b12 * 1.001).braking_case(), BrakingCase::B1);
    }
    // Undamped: no limit cycle, r1 never; (27) = (28) = 1.
    assert_eq!(joint(0.0, 1e5).reaching_case(), ReachingCase::R2);
    assert_eq!((sqrt_esl_r23(0.0), sqrt_esl_b12(0.0)), (1.0, 1.0));
}

/// Sweeping D ∈ [0, 1) and √e_SL ∈ [0.05, 4.2]: exactly the eight regions occur, each with the
/// combination the paper's text allows (I, II: r3 and b2; III–VIII: r1 or r2; V–VII: b1); the numerical
/// R ⊂ B agrees with the criterion q̇(P) ≤ u_max on the lower edge; V occurs at the lowest damping of the
/// b1 regions.
#[test]
fn design_regions() {
    let mut seen = BTreeSet::new();
    let mut lowest_d_b1 = (f64::INFINITY, None);
    for di in 0..20 {
        let d = di as f64 * 0.05;
        let threshold = sqrt_esl_subset_boundary(d);
        for ei in 0..40 {
            let e = 0.05 * 1.12f64.powi(ei);
            let j = joint(d, e);
            let region = j.design_region();
            let (r, b, subset) = (j.reaching_case(), j.braking_case(), j.reachable_subset_of_brakable());
            seen.insert(format!("{region:?}"));
            match region {
                DesignRegion::I | DesignRegion::II => assert!(r == ReachingCase::R3 && b == BrakingCase::B2),
                _ => assert_ne!(r, ReachingCase::R3),
            }
            let bang_bang_braking = matches!(region, DesignRegion::V | DesignRegion::VI | DesignRegion::VII);
            assert_eq!(bang_bang_braking, b == BrakingCase::B1, "{region:?} at D = {d}, e = {e}");
            if let Some(p) = j.reach_lower_corner_speed() {
                assert_eq!(subset, p <= j.u_max() * (1.0 + 1e-9), "R ⊂ B criterion at D = {d}, e = {e}");
            } else {
                assert!(subset, "r1: the limit cycle lies in B");
            }
            // One threshold in √e_SL separates R ⊄ B (below) from R ⊂ B (above).
            match threshold {
                Some(t) if (e / t - 1.0).abs() > 1e-9 => assert_eq!(subset, e > t, "D = {d}, e = {e}, threshold {t}"),
                None => assert!(!subset),
                _ => {}
            }
            if b == BrakingCase::B1 && d < lowest_d_b1.0 {
                lowest_d_b1 = (d, Some(region));
            }
        }
    }
    assert_eq!(seen.len(), 8, "regions seen: {seen:?}");
    assert_eq!(lowest_d_b1.1, Some(DesignRegion::V));
}

/// Invalid parameters are refused with the error variant naming the value.
#[test]
fn invalid_parameters() {
    let r = |m, k, d, phi, u| ViscoElasticJoint::new(m, k, d, phi, u);
    assert!(matches!(r(f64::NAN, 1.0, JointDamping::Ratio(0.1), 0.1, 1.0), Err(Error::NotFinite { .. })));
    assert!(matches!(r(1.0, -1.0, JointDamping::Ratio(0.1), 0.1, 1.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(r(1.0, 1.0, JointDamping::Ratio(1.0), 0.1, 1.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(r(1.0, 1.0, JointDamping::Ratio(-0.1), 0.1, 1.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(r(1.0, 1.0, JointDamping::Coefficient(f64::INFINITY), 0.1, 1.0), Err(Error::NotFinite { .. })));
    assert!(matches!(r(1.0, 1.0, JointDamping::Coefficient(5.0), 0.1, 1.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(r(1.0, 1.0, JointDamping::Ratio(0.1), 0.0, 1.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(r(1.0, 1.0, JointDamping::Ratio(0.1), 0.1, 0.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(r(1.0, 1.0, JointDamping::Ratio(0.1), 1e-12, 1.0), Err(Error::OutOfRange { .. })));
    // Damping coefficient and ratio agree: D = D_J / (2√(K M)).
    let j = r(2.0, 8.0, JointDamping::Coefficient(1.6), 0.1, 1.0).expect("valid");
    assert!((j.damping_ratio() - 0.2).abs() < 1e-15);
    assert!((j.damping_coefficient() - 1.6).abs() < 1e-15);
    assert!((j.omega() - 2.0).abs() < 1e-15 && (j.sqrt_esl() - 0.2).abs() < 1e-15);
}
