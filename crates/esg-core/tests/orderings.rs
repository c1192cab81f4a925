//! Set inclusions that hold by construction (docs/design.md §2 "Expected orderings"), as property tests over
//! random configurations of planar3r and of random planar and spatial robots written as URDF text:
//!
//! - strong ≤ weak for every hypothesis (the strong set is a subset of the weak one);
//! - tmp ≤ h2b ≤ h2a (box half-widths θ̇max ≤ θ̇max + √(2U/M_ii) ≤ θ̇max + √(2U/m_i), since
//!   M_ii ≥ m_i: M_ii adds the inertia of the outer bodies about axis i);
//! - tmp ≤ h2c (box ⊂ box ⊕ ellipsoid, 0 in the ellipsoid);
//! - h2c-simple ≤ h2c in the strong sense (strong(a) + strong(b) is a strong (a + b));
//! - h1a and h1b are the same ellipsoid scaled: ρ_h1b / ρ_h1a = √(V_f / V_ch), with V_ch and V_f computed
//!   here (matrix square root by the Denman–Beavers iteration);
//! - every set is symmetric: ρ(u) = ρ(−u); every ρ is finite and ≥ 0.
//!
//! h1a ≤ h1b (V_ch ≤ V_f, claimed by paper 000 after eq. (4); docs/design.md §2) does NOT hold in general:
//! the cross term θ̇maxᵀ √(2M) √u of eq. (4b) is negative when √(2M) has negative off-diagonal entries
//! (e.g. two joints with opposite axis signs). It is checked on planar3r (where it holds) and in a
//! separate ignored property test that shows the counterexamples.
//!
//! Inequalities are checked as a ≤ b + 1e-9 (1 + |b|). Method::Geometric throughout; every 8th case
//! is also compared against Method::Exact (relative 1e-6, absolute 1e-9).

mod common;

use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};

use common::*;
use esg_core::{AnalysisOptions, ElasticJoints, Hypothesis, Method, Robot, Sense, TaskAxes, VelocityAnalysis};
use nalgebra::DVector;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

static CASE: AtomicUsize = AtomicUsize::new(0);

fn ok<T>(r: esg_core::Result<T>) -> Result<T, TestCaseError> {
    r.map_err(|e| TestCaseError::fail(format!("esg error: {e}")))
}

fn le(a: f64, b: f64) -> bool {
    a <= b + 1e-9 * (1.0 + b.abs())
}

/// Checks every property at (robot, q) along u and −u.
fn check_orderings(robot: &Robot, q: &[f64], energies: &[f64], axes: &str, u: &[f64]) -> Result<(), TestCaseError> {
    let springs = ok(ElasticJoints::from_energy(robot, energies))?;
    let analysis =
        ok(VelocityAnalysis::new(robot, q, &AnalysisOptions::builder().springs(springs).axes(ok(axes.parse::<TaskAxes>())?).build()))?;
    let (v_ch, v_f) = hand_energies(&analysis, energies);
    let compare_exact = CASE.fetch_add(1, Ordering::Relaxed).is_multiple_of(8);
    let mut rho: HashMap<(Sense, Hypothesis), f64> = HashMap::new();
    for sense in Sense::ALL {
        for h in Hypothesis::ALL.into_iter().filter(|h| h.is_defined_in(sense)) {
            let set = ok(analysis.velocity_set(h, sense))?;
            let r = ok(set.radial_speed(u, Method::Geometric))?;
            let r_neg = ok(set.radial_speed(&neg(u), Method::Geometric))?;
            prop_assert!(r.is_finite() && r >= 0.0, "{sense} {h}: ρ(u) = {r}");
            prop_assert!(r_neg.is_finite() && r_neg >= 0.0, "{sense} {h}: ρ(−u) = {r_neg}");
            prop_assert!(close(r, r_neg, 1e-9, 1e-12), "{sense} {h}: ρ(u) = {r} ≠ ρ(−u) = {r_neg}");
            if compare_exact {
                let e = ok(set.radial_speed(u, Method::Exact))?;
                prop_assert!(close(r, e, 1e-6, 1e-9), "{sense} {h} u = {u:?}: geometric {r} vs exact {e}");
            }
            rho.insert((sense, h), r);
        }
    }
    let get = |s: Sense, h: Hypothesis| rho[&(s, h)];
    use Hypothesis::*;
    for h in [Tmp, H1a, H1b, H2a, H2b, H2c] {
        prop_assert!(
            le(get(Sense::Strong, h), get(Sense::Weak, h)),
            "{h}: strong {} > weak {}",
            get(Sense::Strong, h),
            get(Sense::Weak, h)
        );
    }
    for s in Sense::ALL {
        prop_assert!(le(get(s, Tmp), get(s, H2b)), "{s}: tmp {} > h2b {}", get(s, Tmp), get(s, H2b));
        prop_assert!(le(get(s, H2b), get(s, H2a)), "{s}: h2b {} > h2a {}", get(s, H2b), get(s, H2a));
        prop_assert!(le(get(s, Tmp), get(s, H2c)), "{s}: tmp {} > h2c {}", get(s, Tmp), get(s, H2c));
        // Homothety of the two energy ellipsoids.
        let (a, b) = (get(s, H1a), get(s, H1b));
        prop_assert!(
            close(b * v_ch.sqrt(), a * v_f.sqrt(), 1e-9, 1e-12),
            "{s}: h1b {b} vs h1a {a} · √(V_f/V_ch) = {}",
            a * (v_f / v_ch).sqrt()
        );
    }
    prop_assert!(
        le(get(Sense::Strong, H2cSimple), get(Sense::Strong, H2c)),
        "strong: h2c-simple {} > h2c {}",
        get(Sense::Strong, H2cSimple),
        get(Sense::Strong, H2c)
    );
    Ok(())
}

/// V_ch = ½ θ̇maxᵀ M θ̇max + U and V_f = V_ch + θ̇maxᵀ √(2M) √u (paper 000 eq. (4)), with M from the
/// analysis and the square root by Denman–Beavers.
fn hand_energies(analysis: &VelocityAnalysis, energies: &[f64]) -> (f64, f64) {
    let m = analysis.mass_matrix();
    let theta = DVector::from_column_slice(analysis.motor_limits());
    let v_ch = 0.5 * theta.dot(&(m * &theta)) + energies.iter().sum::<f64>();
    let sqrt_u = DVector::from_iterator(energies.len(), energies.iter().map(|u| u.sqrt()));
    let v_f = v_ch + theta.dot(&(sqrtm_spd(&(m * 2.0)) * sqrt_u));
    (v_ch, v_f)
}

/// Checks ρ_h1a ≤ ρ_h1b in both senses.
fn check_h1a_le_h1b(robot: &Robot, q: &[f64], energies: &[f64], axes: &str, u: &[f64]) -> Result<(), TestCaseError> {
    let springs = ok(ElasticJoints::from_energy(robot, energies))?;
    let analysis =
        ok(VelocityAnalysis::new(robot, q, &AnalysisOptions::builder().springs(springs).axes(ok(axes.parse::<TaskAxes>())?).build()))?;
    for sense in Sense::ALL {
        let a = ok(ok(analysis.velocity_set(Hypothesis::H1a, sense))?.radial_speed(u, Method::Geometric))?;
        let b = ok(ok(analysis.velocity_set(Hypothesis::H1b, sense))?.radial_speed(u, Method::Geometric))?;
        prop_assert!(le(a, b), "{sense}: h1a {a} > h1b {b}");
    }
    Ok(())
}

/// h1a ≤ h1b on planar3r at the paper's configurations and random ones (all axes +z, M has positive
/// entries there, so the cross term of V_f is positive).
#[test]
fn planar3r_h1a_le_h1b() {
    let robot = planar3r();
    let mut rng = SeededRng::new(5);
    let mut qs = paper_configurations();
    qs.extend((0..20).map(|_| rng.vec(3, -3.1, 3.1)));
    for q in qs {
        for u in esg_core::directions(2, 16).unwrap() {
            check_h1a_le_h1b(&robot, &q, &[2.0], "xy", &u).unwrap();
        }
    }
}

/// Task axes for a random spatial robot.
fn arb_axes() -> impl Strategy<Value = &'static str> {
    prop_oneof![Just("xyz"), Just("xy"), Just("xz"), Just("yz")]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// planar3r at random q, random spring energies per joint, random direction in the xy-plane.
    #[test]
    fn planar3r_orderings(
        q in prop::collection::vec(-std::f64::consts::PI..std::f64::consts::PI, 3),
        energies in prop::collection::vec(0.0..5.0f64, 3),
        u in arb_direction(2),
    ) {
        check_orderings(&planar3r(), &q, &energies, "xy", &u)?;
    }

    /// Random planar robots (2–5 revolute joints about ±z, random lengths, masses, inertias, limits,
    /// energies).
    #[test]
    fn random_planar_robot_orderings(r in arb_robot(true, false), u in arb_direction(2)) {
        check_orderings(&r.chain.robot(), &r.q, &r.energies, "xy", &u)?;
    }

    /// Random spatial robots (2–5 revolute or continuous joints with random axes and origins), with
    /// random task axes. With ≤ 3 joints the strong sets are usually {0}, which satisfies every
    /// inequality.
    #[test]
    fn random_spatial_robot_orderings(
        (r, axes, u) in (arb_robot(false, false), arb_axes()).prop_flat_map(|(r, axes)| {
            let dim = axes.len();
            (Just(r), Just(axes), arb_direction(dim))
        })
    ) {
        check_orderings(&r.chain.robot(), &r.q, &r.energies, axes, &u)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// h1a ≤ h1b on random planar robots (paper 000 expects it; docs/design.md §2). Fails: V_f < V_ch when the cross term
    /// θ̇maxᵀ √(2M) √u of paper 000 eq. (4b) is negative, e.g. 2 joints with axes −z, +z, q2 ≈ −131°,
    /// energies [0, 0.1] J (proptest's shrunk case, saved in orderings.proptest-regressions).
    #[test]
    #[ignore = "h1a ≤ h1b is false in general: eq. (4b)'s cross term θ̇maxᵀ√(2M)√u can be negative (and depends on the joint-axis sign convention); a modelling question, not a coding bug"]
    fn random_planar_robot_h1a_le_h1b(r in arb_robot(true, false), u in arb_direction(2)) {
        check_h1a_le_h1b(&r.chain.robot(), &r.q, &r.energies, "xy", &u)?;
    }
}
