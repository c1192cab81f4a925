//! Every velocity set under uneven and extreme magnitudes (issue 6): random spatial robots of 2–12
//! joints (revolute, continuous and prismatic, random axes, origins and inertias) with motor limits
//! spread log-uniformly over 1e-3…1e3 and spring energies over 1e-6…1e3 (some exactly zero).
//!
//! For every set and sense along a random direction and its opposite:
//! - the geometric value is finite, non-negative and symmetric (ρ(u) = ρ(−u) to 1e-8 relative: the
//!   vertices of strong slices, from which H2c-simple is built, are accurate to ~1e-9 of their norm);
//! - weak box sets (TMP, H2a, H2b) equal an exact reference in rational arithmetic
//!   (`common/exact_rational.rs`) to 1e-10 relative; so do the strong ones, as the zonotope of
//!   [J_v; J_ω] along (u, 0) (every facet normal from r − 1 of its generators, exactly). That found a
//!   wrong number (seed 7, 2000 cases; saved): on a 6-joint chain whose strong slice is 1.6e-7 of its
//!   data (ρ = 5.6e-5 m/s), esg's strong TMP, H2a and H2b were 7.0e-8, 4.6e-8 and 2.7e-8 relative too
//!   large — each by another amount, where the exact value is the same for all three, so strong H2b
//!   came out above strong H2a — because the facet offsets summed the rounding of the facet's own
//!   generators (limits up to 277 rad/s) against a true offset from one generator of limit 3.3e-3.
//!   Without those terms (`Zonotope`'s `facet_offset`) esg is within 5.5e-13 of exact there, below the
//!   problem's own conditioning (perturbing the Jacobian by 1 ulp moves the exact value by 1.9e-12);
//! - it equals the exact cone program (Clarabel) wherever that solves, to 1e-6 relative with an
//!   absolute floor of 1e-9 of the program's data: the larger of the extent of the weak set of the
//!   same hypothesis (its largest support value over ±eᵢ; H2c for H2c-simple) and the scale the
//!   program itself uses (`program_scale`, with the angular rows in the strong sense). Its tolerances
//!   are relative to that data — a needle-shaped zonotope (a 668 m/s generator, ρ = 5.9e-3 m/s across
//!   it) came back 1.4e-6 relative off from Clarabel, 6e-15 from the exact value. Where a weak set's
//!   cone program is off by more, the support function minimized over the plane cᵀu = 1 (golden
//!   section, `radial_by_support_minimization`) is the reference instead: on a 12-joint chain (limits
//!   over 1e-3…7e2, found with seed 1 among 1000 random cases, saved as a regression) Clarabel was 1.2e-6
//!   relative low on weak H1a and H1b where the geometric value and the minimization agreed to 2e-16;
//! - strong H1a/H1b equal their closed form (`strong_ellipsoid_closed_form`, an exact null space of
//!   J_ω): near singular strong programs the cone program is only accurate to ~1e-5; where another
//!   strong set's cone program is off by more, the references are the exact strong box values above,
//!   0 where u lies outside the span J_v null(J_ω) of every strong set (`strong_sets_flat_across`;
//!   on a 5-joint chain whose prismatic joints span null(J_ω), seed 7, saved, Clarabel gave 4.6e-8 for
//!   strong TMP, esg 0), and for H2c-simple its support function minimized over cᵀu = 1;
//! - the orderings of docs/design.md §2 hold: tmp ≤ h2b ≤ h2a, tmp ≤ h2c, strong ≤ weak, h2c-simple ≤ h2c
//!   (as a ≤ b + 1e-8 · max(a, sizes)).
//!
//! `ESG_PROPTEST_CASES` sets the number of cases (default 64), `ESG_PROPTEST_SEED` the seed (fixed by
//! default so that CI is reproducible; `random` for a new one). Long random runs found a wrong number
//! this way: nalgebra's SVD (dimforge/nalgebra#1172) decomposed a strong ellipsoid's shape matrix
//! wrongly (strong H1a 0.1 % low); esg's subspaces use one-sided Jacobi since (`geometry/jacobi_svd.rs`).
//! 1500 + 2000 random cases passed after it (`ESG_PROPTEST_SEED=random ESG_PROPTEST_CASES=2000 cargo
//! test --release -p esg-core --test uneven_magnitudes`).

mod common;

use std::collections::HashMap;

use common::exact_rational::{zonotope_radial_exact, zonotope_radials_exact};
use common::*;
use esg_core::{AnalysisOptions, ElasticJoints, Hypothesis, Method, Robot, Sense, TaskAxes, VelocityAnalysis};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

fn ok<T>(r: esg_core::Result<T>) -> Result<T, TestCaseError> {
    r.map_err(|e| TestCaseError::fail(format!("esg error: {e}")))
}

/// ρ(u) = min { h(c) : cᵀu = 1 } for a support function `h` of a convex set with the origin in its
/// interior (2 or 3 dimensions): golden-section search along each direction of the plane's offsets
/// c = u + Σ tₖ bₖ (bₖ an orthonormal basis of u⊥), nested in 3-D — a minimization of a convex
/// function, sharing nothing with esg's radial algorithms but the support function.
fn radial_by_support_minimization(h: impl Fn(&[f64]) -> f64, u: &[f64]) -> f64 {
    fn golden(f: &dyn Fn(f64) -> f64) -> (f64, f64) {
        let (mut a, mut b) = (-1.0f64, 1.0f64);
        while f(a) <= f(0.5 * (a + b)) && a > -1e12 {
            a *= 2.0;
        }
        while f(b) <= f(0.5 * (a + b)) && b < 1e12 {
            b *= 2.0;
        }
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..120 {
            let (c, d) = (b - g * (b - a), a + g * (b - a));
            if f(c) < f(d) {
                b = d;
            } else {
                a = c;
            }
        }
        let t = 0.5 * (a + b);
        (t, f(t))
    }
    let norm = u.iter().map(|v| v * v).sum::<f64>().sqrt();
    let u: Vec<f64> = u.iter().map(|v| v / norm).collect();
    // An orthonormal basis of u⊥.
    let basis: Vec<Vec<f64>> = match u.len() {
        2 => vec![vec![-u[1], u[0]]],
        _ => {
            let u3 = nalgebra::Vector3::new(u[0], u[1], u[2]);
            let k = u3.iamin();
            let a = u3.cross(&nalgebra::Vector3::ith(k, 1.0)).normalize();
            let b = u3.cross(&a);
            vec![a.as_slice().to_vec(), b.as_slice().to_vec()]
        }
    };
    let at = |t: &[f64]| {
        let c: Vec<f64> = (0..u.len()).map(|r| u[r] + t.iter().zip(&basis).map(|(tk, bk)| tk * bk[r]).sum::<f64>()).collect();
        h(&c)
    };
    match u.len() {
        2 => golden(&|t| at(&[t])).1,
        3 => golden(&|s| golden(&|t| at(&[s, t])).1).1,
        d => panic!("support minimization in {d} dimensions"),
    }
}

/// The random seed: fixed (so that CI runs the same cases every time) unless `ESG_PROPTEST_SEED` is
/// set to another number or to `random`.
fn seed() -> proptest::test_runner::RngSeed {
    use proptest::test_runner::RngSeed;
    match std::env::var("ESG_PROPTEST_SEED").ok().as_deref() {
        Some("random") => RngSeed::Random,
        Some(s) => s.parse().map_or(RngSeed::Random, RngSeed::Fixed),
        None => RngSeed::Fixed(20_261_215),
    }
}

fn cases() -> u32 {
    std::env::var("ESG_PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(64)
}

/// A random spatial chain of 2–12 joints with limits 10^U(−3, 3), energies 10^U(−6, 3) or 0, and a
/// configuration in [−π, π]ⁿ (prismatic positions in [−0.5, 0.5] m).
fn arb_uneven_robot() -> impl Strategy<Value = (RandomRobot, Vec<f64>)> {
    prop::collection::vec(arb_joint(false, true), 2..=12).prop_flat_map(|joints| {
        let n = joints.len();
        (
            Just(joints),
            prop::array::uniform3(-0.3..0.3f64),
            prop::collection::vec(-3.0..3.0f64, n),
            prop::collection::vec(prop_oneof![1 => Just(f64::NEG_INFINITY), 5 => -6.0..3.0f64], n),
            prop::collection::vec(-std::f64::consts::PI..std::f64::consts::PI, n),
        )
            .prop_map(|(joints, tcp, log_limits, log_energies, q)| {
                let q = q.iter().zip(&joints).map(|(&q, j)| if j.kind == "prismatic" { q / 6.0 } else { q }).collect();
                let energies = log_energies.iter().map(|e| if e.is_finite() { 10f64.powf(*e) } else { 0.0 }).collect();
                let limits = log_limits.iter().map(|l| 10f64.powf(*l)).collect();
                (RandomRobot { chain: ChainSpec { joints, tcp_xyz: tcp }, energies, q, planar: false }, limits)
            })
    })
}

/// The size of the cone program's data, as the program scales itself (`geometry/socp_radial.rs`): the
/// box part Σ_j ‖T_j‖ l_j and the ellipsoid part √(2V) ‖L⁻¹Tᵀ‖_F, with T the task rows, and in the
/// strong sense (but for H2c-simple, which constrains the null space instead) the angular rows too. A
/// strong set can be far smaller than its data: a segment along one joint's task column beside a
/// 965 rad/s joint that only turns the TCP (Clarabel: 4.6e-7 m/s, 4.7e-10 of this scale, across a
/// segment of exact radial value 0).
fn program_scale(analysis: &VelocityAnalysis, h: Hypothesis, sense: Sense) -> esg_core::Result<f64> {
    let t = if sense == Sense::Strong && h != Hypothesis::H2cSimple { analysis.combined_jacobian() } else { analysis.task_jacobian() };
    let box_part = match h {
        Hypothesis::H1a | Hypothesis::H1b => 0.0,
        _ => analysis.box_limits(h)?.iter().enumerate().map(|(j, l)| t.column(j).norm() * l).sum(),
    };
    let ellipsoid_part = match h {
        Hypothesis::H1a | Hypothesis::H1b | Hypothesis::H2c | Hypothesis::H2cSimple => {
            let x = analysis.cholesky_l().solve_lower_triangular(&t.transpose()).expect("a Cholesky factor has a positive diagonal");
            (2.0 * analysis.ellipsoid_energy(h)?).sqrt() * x.norm()
        }
        _ => 0.0,
    };
    Ok(box_part.max(ellipsoid_part))
}

fn check(robot: &Robot, q: &[f64], limits: &[f64], energies: &[f64], axes: &str, u: &[f64]) -> Result<(), TestCaseError> {
    let springs = ok(ElasticJoints::from_energy(robot, energies))?;
    let analysis = match VelocityAnalysis::new(
        robot,
        q,
        &AnalysisOptions::builder().motor_velocity(limits).springs(springs).axes(ok(axes.parse::<TaskAxes>())?).build(),
    ) {
        Ok(a) => a,
        // A random chain may have a joint that moves no inertia at q (e.g. a prismatic joint along a
        // massless link): that is an error to report, not a set to test.
        Err(esg_core::Error::SingularMassMatrix { .. }) => return Ok(()),
        Err(e) => return Err(TestCaseError::fail(format!("esg error: {e}"))),
    };
    let dim = axes.len();
    // The box sets exactly, in rational arithmetic: weak ones as the zonotope of J_v along u, strong
    // ones as the zonotope of [J_v; J_ω] along (u, 0). The weak ones also by the 2-D/3-D construction
    // (cross products, no row subsets): the two are one rational number, so the same float.
    let boxes = [Hypothesis::Tmp, Hypothesis::H2a, Hypothesis::H2b];
    let box_limits: Vec<Vec<f64>> = boxes.iter().map(|&h| ok(analysis.box_limits(h))).collect::<Result<_, _>>()?;
    let box_exact: HashMap<(Sense, Hypothesis), f64> = {
        let limits: Vec<&[f64]> = box_limits.iter().map(Vec::as_slice).collect();
        let padded: Vec<f64> = u.iter().copied().chain([0.0; 3]).collect();
        let weak = zonotope_radials_exact(&analysis.task_jacobian(), &limits, u);
        let strong = zonotope_radials_exact(&analysis.combined_jacobian(), &limits, &padded);
        let pairs = |sense: Sense, values: Vec<f64>| boxes.into_iter().map(move |h| (sense, h)).zip(values);
        pairs(Sense::Weak, weak).chain(pairs(Sense::Strong, strong)).collect()
    };
    for (h, limits) in boxes.iter().zip(&box_limits) {
        let reference = zonotope_radial_exact(&analysis.task_jacobian(), limits, u);
        let general = box_exact[&(Sense::Weak, *h)];
        prop_assert_eq!(reference, general, "{} u = {:?}: the two exact references differ", h, u);
    }
    let mut rho: HashMap<(Sense, Hypothesis), (f64, f64)> = HashMap::new();
    // The extent of each weak set: its largest support value over ±eᵢ. The cone program's data (its
    // generators) has this size, and its tolerances are relative to it.
    let mut extent: HashMap<Hypothesis, f64> = HashMap::new();
    let mut exact: Vec<(Sense, Hypothesis, f64)> = Vec::new();
    for sense in Sense::ALL {
        for h in Hypothesis::ALL.into_iter().filter(|h| h.is_defined_in(sense)) {
            let set = ok(analysis.velocity_set(h, sense))?;
            let coordinate_size = (0..dim)
                .map(|i| ok(set.radial_speed(&unit_vector(dim, i), Method::Geometric)))
                .collect::<Result<Vec<_>, _>>()?
                .into_iter()
                .fold(0.0, f64::max);
            if sense == Sense::Weak {
                let mut e = 0.0f64;
                for i in 0..dim {
                    for d in [unit_vector(dim, i), neg(&unit_vector(dim, i))] {
                        e = e.max(ok(set.support(&d))?.expect("a weak set has a support function"));
                    }
                }
                extent.insert(h, e);
            }
            let r = ok(set.radial_speed(u, Method::Geometric))?;
            let r_neg = ok(set.radial_speed(&neg(u), Method::Geometric))?;
            let size = coordinate_size.max(r);
            prop_assert!(r.is_finite() && r >= 0.0, "{sense} {h}: ρ(u) = {r}");
            prop_assert!(close(r, r_neg, 1e-8, 1e-12 * size), "{sense} {h}: ρ(u) = {r} ≠ ρ(−u) = {r_neg}");
            // Box sets against their exact values (no tolerance but esg's dropping of Jacobian columns
            // below 1e-11 of the longest): above a floor of the weak set's extent, or for the strong sets
            // the program's own scale (it carries the angular rows).
            if let Some(&reference) = box_exact.get(&(sense, h)) {
                let floor = if sense == Sense::Weak { extent[&h] } else { ok(program_scale(&analysis, h, sense))? };
                prop_assert!(
                    close(r, reference, 1e-10, 1e-11 * floor),
                    "{sense} {h} u = {u:?}: geometric {r} vs exact rational {reference} (data scale {floor})"
                );
            }
            if let Ok(e) = set.radial_speed(u, Method::Exact) {
                exact.push((sense, h, e));
            }
            rho.insert((sense, h), (r, size));
        }
    }
    // Against the cone program: 1e-6 relative, with an absolute floor of 1e-9 of the extent of the
    // weak set of the same hypothesis (H2c for H2c-simple), whose generators are the program's data in
    // either sense. Clarabel's tolerances are relative to that data: on a needle-shaped zonotope
    // (a generator of 668 m/s, ρ(u) = 5.9e-3 m/s across it) it was 8e-9 m/s off (1.2e-11 of the data,
    // 1.4e-6 of ρ) where esg matched the exact rational value to 6e-15.
    for (sense, h, e) in exact {
        let (r, _) = rho[&(sense, h)];
        // The strong energy ellipsoids are checked against their closed form (common/mod.rs, an
        // independent decomposition): near singular strong programs the cone program is only accurate
        // to ~1e-5 relative (its answer moves that much with the scaling of the program).
        let e = if sense == Sense::Strong && matches!(h, Hypothesis::H1a | Hypothesis::H1b) {
            strong_ellipsoid_closed_form(&analysis, ok(analysis.ellipsoid_energy(h))?, u)
        } else {
            e
        };
        let weak = if h == Hypothesis::H2cSimple { Hypothesis::H2c } else { h };
        let scale = extent[&weak].max(ok(program_scale(&analysis, h, sense))?);
        // Where the cone program is further off than its tolerance, a weak set has a second,
        // independent reference: its support function minimized over the plane cᵀu = 1 (ρ(u) =
        // min h(c) there, for a convex set with the origin inside). On a 12-joint chain with limits
        // over 1e-3…7e2 the cone program came back 1.2e-6 relative low on H1a and H1b while the
        // geometric value and this minimization agreed to 2e-16.
        // A strong set has one for the value 0: where u is outside the span J_v null(J_ω) that every
        // strong set lies in, ρ(u) = 0 exactly. On a 5-joint chain whose two prismatic joints span
        // null(J_ω), the cone program gave 4.6e-8 (9e-9 of its data, about its tolerance) for 0.
        let e = if close(r, e, 1e-6, 1e-9 * scale + 1e-15) {
            e
        } else if sense == Sense::Weak {
            let set = ok(analysis.velocity_set(h, sense))?;
            radial_by_support_minimization(|c| set.support(c).ok().flatten().unwrap_or(f64::NAN), u)
        } else if let Some(&reference) = box_exact.get(&(sense, h)) {
            // (seed 7: strong H2a 2.0574e-4 against the cone program's 2.0449e-4, data scale 365)
            reference
        } else if strong_sets_flat_across(&analysis, u) {
            0.0
        } else if h == Hypothesis::H2cSimple {
            // H2c-simple is strong(motor box) ⊕ strong(spring ellipsoid): the sum of the two support
            // functions, the box's a linear program of the test's own (`strong_box_support`, Clarabel
            // at 1e-11), minimized over cᵀu = 1 as for weak sets.
            let (j_v, j_w, limits) = (analysis.task_jacobian(), analysis.angular_jacobian(), ok(analysis.box_limits(h))?);
            let energy = ok(analysis.ellipsoid_energy(h))?;
            let shape = strong_ellipsoid_shape(&analysis);
            radial_by_support_minimization(
                |c| {
                    strong_box_support(&j_v, &j_w, &limits, c)
                        + shape.as_ref().map_or(0.0, |shape| strong_ellipsoid_support(shape, energy, c))
                },
                u,
            )
        } else {
            e
        };
        prop_assert!(close(r, e, 1e-6, 1e-9 * scale + 1e-15), "{sense} {h} u = {u:?}: geometric {r} vs exact {e} (data scale {scale})");
    }
    let le = |a: (f64, f64), b: (f64, f64)| a.0 <= b.0 + 1e-8 * a.0.max(a.1).max(b.1);
    let get = |s: Sense, h: Hypothesis| rho[&(s, h)];
    use Hypothesis::*;
    for h in [Tmp, H1a, H1b, H2a, H2b, H2c] {
        prop_assert!(
            le(get(Sense::Strong, h), get(Sense::Weak, h)),
            "{h}: strong {:?} > weak {:?}",
            get(Sense::Strong, h),
            get(Sense::Weak, h)
        );
    }
    for s in Sense::ALL {
        prop_assert!(le(get(s, Tmp), get(s, H2b)), "{s}: tmp {:?} > h2b {:?}", get(s, Tmp), get(s, H2b));
        prop_assert!(le(get(s, H2b), get(s, H2a)), "{s}: h2b {:?} > h2a {:?}", get(s, H2b), get(s, H2a));
        prop_assert!(le(get(s, Tmp), get(s, H2c)), "{s}: tmp {:?} > h2c {:?}", get(s, Tmp), get(s, H2c));
    }
    prop_assert!(
        le(get(Sense::Strong, H2cSimple), get(Sense::Strong, H2c)),
        "h2c-simple {:?} > h2c {:?}",
        get(Sense::Strong, H2cSimple),
        get(Sense::Strong, H2c)
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), rng_seed: seed(), ..ProptestConfig::default() })]

    /// Random 2–12 joint spatial robots with limits over 1e-3…1e3 and energies over 1e-6…1e3.
    #[test]
    fn uneven_limits_and_energies(
        ((r, limits), axes, u) in (arb_uneven_robot(), prop_oneof![Just("xyz"), Just("xy"), Just("yz")])
            .prop_flat_map(|(r, axes)| (Just(r), Just(axes), arb_direction(axes.len())))
    ) {
        check(&r.chain.robot(), &r.q, &limits, &r.energies, axes, &u)?;
    }
}
