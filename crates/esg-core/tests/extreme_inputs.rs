//! Regression tests for the reproductions of issue 6 ("never a wrong number"): each input below gave a
//! wrong number with exit 0, a panic or a hang before. Reference values come from the exact cone
//! program (Clarabel) or, for the strong energy ellipsoids, from a closed form computed here with an
//! independent decomposition (null space of J_ω by nalgebra's SVD, the reduced mass matrix NᵀMN and
//! its Cholesky factor).

mod common;

use common::*;
use esg_core::{AnalysisOptions, ChainOptions, ElasticJoints, Error, Hypothesis, Method, Robot, Sense, VelocityAnalysis, VelocitySet};

const Q_ARM7: [f64; 7] = [0.3, -0.6, 0.2, 0.9, -0.4, 1.2, 0.5];

fn set(a: &VelocityAnalysis, h: Hypothesis, s: Sense) -> VelocitySet {
    a.velocity_set(h, s).unwrap()
}

fn both(set: &VelocitySet, u: &[f64]) -> (f64, f64) {
    (set.radial_speed(u, Method::Geometric).unwrap(), set.radial_speed(u, Method::Exact).unwrap())
}

/// Reproduction 1: strong TMP of arm7 with one joint 150× faster than the others printed `inf` in every
/// direction (the facets of the slow joints fell below a threshold relative to the fast generator).
#[test]
fn strong_tmp_with_one_fast_joint_equals_the_cone_program() {
    let robot = arm7();
    let limits = [1.7, 1.75, 1.95, 2.2, 300.0, 2.55, 2.6];
    let a =
        VelocityAnalysis::new(&robot, &Q_ARM7, &AnalysisOptions::builder().motor_velocity(&limits).axes("xyz".parse().unwrap()).build())
            .unwrap();
    let tmp = set(&a, Hypothesis::Tmp, Sense::Strong);
    for u in esg_core::directions(3, 5).unwrap() {
        let (g, e) = both(&tmp, &u);
        assert_close(g, e, 1e-6, 1e-9, &format!("strong tmp along {u:?}"));
    }
    // The polytope output is not empty either: every vertex v lies on the boundary, ρ(v/|v|) = |v|
    // by the cone program.
    let p = tmp.polytope().unwrap().expect("a box set has a polytope");
    assert!(
        p.vertices.ncols() >= 6 && p.halfspaces.normals.nrows() >= 6,
        "{} vertices, {} facets",
        p.vertices.ncols(),
        p.halfspaces.normals.nrows()
    );
    for v in p.vertices.column_iter() {
        let r = tmp.radial_speed(v.as_slice(), Method::Exact).unwrap();
        assert_close(r, v.norm(), 1e-6, 1e-9, "strong tmp vertex on the boundary");
    }
}

/// The same class on every box set, with limit ratios of 1e3 between joints, weak and strong.
#[test]
fn box_sets_with_limit_ratios_of_a_thousand() {
    let robot = arm7();
    let springs = ElasticJoints::from_energy(&robot, &[2.0]).unwrap();
    for fast in 0..7 {
        let mut limits = [2.0; 7];
        limits[fast] = 2000.0;
        let a = VelocityAnalysis::new(
            &robot,
            &Q_ARM7,
            &AnalysisOptions::builder().motor_velocity(&limits).springs(springs.clone()).axes("xyz".parse().unwrap()).build(),
        )
        .unwrap();
        for sense in esg_core::Sense::ALL {
            for h in [Hypothesis::Tmp, Hypothesis::H2a, Hypothesis::H2b, Hypothesis::H2c] {
                let s = set(&a, h, sense);
                for u in esg_core::directions(3, 6).unwrap() {
                    let (g, e) = both(&s, &u);
                    assert_close(g, e, 1e-6, 1e-9, &format!("{sense} {h}, joint {fast} fast, along {u:?}"));
                }
            }
        }
    }
}

/// Reproduction 2: closed-form strong ellipsoids (h1a/h1b) were off by ~1e-4 near singular
/// configurations: singular values below the rank tolerance were cut, so the value jumped as a
/// configuration approached the singularity. arm7 near its straight-column singularity q = 0, at
/// distances 1e-3…1e-7 rad, against the closed form above. (The cone program is no reference here:
/// its feasibility tolerance is relative to the data, and at these configurations it is off by up to
/// ~1e-6 of the set's size along the slow directions, where the closed form and esg agree to 1e-9.)
#[test]
fn strong_energy_ellipsoids_near_a_singularity() {
    let robot = arm7();
    let springs = ElasticJoints::from_energy(&robot, &[3.0]).unwrap();
    let mut rng = SeededRng::new(6);
    for k in 3..=7 {
        let eps = 10f64.powi(-k);
        for _ in 0..4 {
            let q: Vec<f64> = rng.vec(7, -eps, eps);
            let a = VelocityAnalysis::new(
                &robot,
                &q,
                &AnalysisOptions::builder().springs(springs.clone()).axes("xyz".parse().unwrap()).build(),
            )
            .unwrap();
            for h in [Hypothesis::H1a, Hypothesis::H1b] {
                let energy = a.ellipsoid_energy(h).unwrap();
                let s = set(&a, h, Sense::Strong);
                let size = (0..3).map(|i| strong_ellipsoid_closed_form(&a, energy, &unit_vector(3, i))).fold(0.0, f64::max);
                for u in esg_core::directions(3, 8).unwrap() {
                    let g = s.radial_speed(&u, Method::Geometric).unwrap();
                    let reference = strong_ellipsoid_closed_form(&a, energy, &u);
                    assert_close(g, reference, 1e-6, 1e-9 * size, &format!("strong {h} at |q| ≤ {eps:e} along {u:?}"));
                }
            }
        }
    }
}

fn assert_unsupported(r: esg_core::Result<impl std::fmt::Debug>, needle: &str) {
    match r {
        Err(e @ Error::UnsupportedMagnitude { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains(needle) && !msg.contains('\n'), "message {msg:?} should name {needle:?}");
        }
        other => panic!("expected UnsupportedMagnitude naming {needle:?}, got {other:?}"),
    }
}

/// Reproduction 3 and 6: extreme but finite values printed `null`, broke the orderings (h2c below tmp,
/// strong above weak, negative speeds) or hung in the SVD. They are refused up front, naming the value.
#[test]
fn extreme_values_are_refused_naming_the_value() {
    let robot = arm7();
    let analysis = |limits: &[f64], energy: f64| {
        let springs = ElasticJoints::from_energy(&robot, &[energy])?;
        VelocityAnalysis::new(
            &robot,
            &Q_ARM7,
            &AnalysisOptions::builder().motor_velocity(limits).springs(springs).axes("xyz".parse().unwrap()).build(),
        )
    };
    assert_unsupported(analysis(&[1e60], 1.0), "motor velocity limit of joint");
    assert_unsupported(analysis(&[1e300], 1.0), "motor velocity limit of joint");
    assert_unsupported(analysis(&[1e160], 1.0), "motor velocity limit of joint");
    assert_unsupported(analysis(&[1e-320], 1.0), "motor velocity limit of joint");
    assert_unsupported(analysis(&[2.0, 2.0, 2.0, 1e20, 2.0, 2.0, 2.0], 1.0), "joint 'joint4'");
    assert_unsupported(analysis(&[2.0], 1e308), "spring energy of joint");
    assert_unsupported(ElasticJoints::from_stiffness(&robot, &[1e300], &[1e10]), "spring energy");
    let offset = ChainOptions { tcp_offset: Some([1e308, 0.0, 0.0]), ..ChainOptions::default() };
    assert_unsupported(Robot::from_urdf_file(data_path("arm7.urdf"), &offset), "TCP offset");
    // A joint limit of 1e20 in the URDF itself.
    let text = std::fs::read_to_string(data_path("planar3r.urdf")).unwrap().replacen("velocity=\"2.0\"", "velocity=\"1e20\"", 1);
    let planar = Robot::from_urdf_str(&text, &ChainOptions::default()).unwrap();
    assert_unsupported(
        VelocityAnalysis::new(&planar, &[0.1, 0.2, 0.3], &AnalysisOptions::builder().axes("xy".parse().unwrap()).build()),
        "motor velocity limit",
    );
    // Prismatic positions and angles beyond any robot.
    assert_unsupported(
        VelocityAnalysis::new(&planar, &[1e300, 0.2, 0.3], &AnalysisOptions::builder().axes("xy".parse().unwrap()).build()),
        "position of joint",
    );
}

/// Reproduction 3: a link of mass 1e-20 made h2a = 0 while tmp = 1.84. Its H2a bound √(2U/m) is 1e10
/// rad/s: refused, naming the joint and m; tmp and the other sets are unaffected.
#[test]
fn tiny_link_inertia_refuses_h2a_and_keeps_the_rest() {
    let text = std::fs::read_to_string(data_path("planar3r.urdf")).unwrap();
    let light = text.replacen("<mass value=\"2.0\"/>", "<mass value=\"1e-20\"/>", 1);
    assert_ne!(light, text, "planar3r.urdf has the mass element this test edits");
    let robot = Robot::from_urdf_str(&light, &ChainOptions::default()).unwrap();
    let springs = ElasticJoints::from_energy(&robot, &[2.0]).unwrap();
    let a = VelocityAnalysis::new(
        &robot,
        &deg(&[110.0, -70.0, -70.0]),
        &AnalysisOptions::builder().springs(springs).axes("xy".parse().unwrap()).build(),
    )
    .unwrap();
    assert_unsupported(a.velocity_set(Hypothesis::H2a, Sense::Weak), "h2a joint speed bound");
    let tmp = set(&a, Hypothesis::Tmp, Sense::Weak).radial_speed(&[1.0, 0.0], Method::Geometric).unwrap();
    let h2c = set(&a, Hypothesis::H2c, Sense::Weak).radial_speed(&[1.0, 0.0], Method::Geometric).unwrap();
    assert!(tmp > 0.0 && h2c >= tmp, "tmp {tmp}, h2c {h2c}");
}

/// Reproduction 4: `--direction 1e308,1e308,0` normalized to zero and printed `inf`.
#[test]
fn huge_and_tiny_directions_normalize_without_overflow() {
    let robot = arm7();
    let a = VelocityAnalysis::new(&robot, &Q_ARM7, &AnalysisOptions::builder().axes("xyz".parse().unwrap()).build()).unwrap();
    let s = set(&a, Hypothesis::Tmp, Sense::Weak);
    let reference = s.radial_speed(&[1.0, 1.0, 0.0], Method::Geometric).unwrap();
    for u in [[1e308, 1e308, 0.0], [1e-320, 1e-320, 0.0], [f64::MAX, f64::MAX, 0.0]] {
        assert_close(s.radial_speed(&u, Method::Geometric).unwrap(), reference, 1e-14, 0.0, &format!("{u:?}"));
    }
    assert!(matches!(s.radial_speed(&[0.0, 0.0, 0.0], Method::Geometric), Err(Error::ZeroDirection { .. })));
}

/// Reproduction 5: strong h2c-simple with one limit 100× the others panicked (index out of bounds in
/// the support-function minimization, which was handed the empty vertex list of a strong slice whose
/// facets had all been dropped). It equals the cone program now, whichever joint is the fast one.
#[test]
fn strong_h2c_simple_with_one_fast_joint() {
    let robot = arm7();
    let springs = ElasticJoints::from_energy(&robot, &[1.0]).unwrap();
    for fast_joint in 0..7 {
        for ratio in [100.0, 1000.0] {
            let mut limits = [1.7, 1.75, 1.95, 2.2, 2.45, 2.55, 2.6];
            limits[fast_joint] *= ratio;
            let a = VelocityAnalysis::new(
                &robot,
                &Q_ARM7,
                &AnalysisOptions::builder().motor_velocity(&limits).springs(springs.clone()).axes("xyz".parse().unwrap()).build(),
            )
            .unwrap();
            let s = set(&a, Hypothesis::H2cSimple, Sense::Strong);
            for u in esg_core::directions(3, 12).unwrap() {
                let (g, e) = both(&s, &u);
                assert_close(g, e, 1e-6, 1e-9, &format!("strong h2c-simple, joint {} at {ratio}×, along {u:?}", fast_joint + 1));
            }
        }
    }
    let planar = planar3r();
    let springs = ElasticJoints::from_energy(&planar, &[2.0]).unwrap();
    let a = VelocityAnalysis::new(
        &planar,
        &deg(&[110.0, -70.0, -70.0]),
        &AnalysisOptions::builder().motor_velocity(&[2.0, 2.0, 200.0]).springs(springs).axes("xy".parse().unwrap()).build(),
    )
    .unwrap();
    let s = set(&a, Hypothesis::H2cSimple, Sense::Strong);
    for u in esg_core::directions(2, 24).unwrap() {
        let (g, e) = both(&s, &u);
        assert_close(g, e, 1e-6, 1e-9, &format!("planar3r strong h2c-simple along {u:?}"));
    }
}

/// Reproduction 8: strong sets did not scale with the number of joints (h2c-simple refused from 10
/// joints on, strong tmp/h2a/h2b ran for minutes at 30). A 24-joint chain: every set in both senses
/// comes back, equal to the cone program; the strong polytope output, C(24, 5) = 42 504 generator
/// subsets, is refused clearly instead.
#[test]
fn long_chains_give_every_strong_speed() {
    let mut rng = SeededRng::new(30);
    let robot = seeded_chain(&mut rng, 24).robot();
    let q = rng.vec(24, -1.0, 1.0);
    let springs = ElasticJoints::from_energy(&robot, &[1.0]).unwrap();
    let a = VelocityAnalysis::new(&robot, &q, &AnalysisOptions::builder().springs(springs).axes("xyz".parse().unwrap()).build()).unwrap();
    let table =
        esg_core::max_speeds(&a, &Hypothesis::ALL, &esg_core::Sense::ALL, &esg_core::directions(3, 4).unwrap(), Method::Geometric).unwrap();
    for (sense, sets) in &table.speeds {
        for (h, speeds) in sets {
            let s = set(&a, *h, *sense);
            for (u, &g) in table.directions.iter().zip(speeds) {
                let e = s.radial_speed(u, Method::Exact).unwrap();
                assert_close(g, e, 1e-6, 1e-9, &format!("{sense} {h} along {u:?}"));
            }
            if *sense == Sense::Strong {
                let weak = table.get(Sense::Weak, if *h == Hypothesis::H2cSimple { Hypothesis::H2c } else { *h }).unwrap();
                for (s, w) in speeds.iter().zip(weak) {
                    assert!(*s <= w * (1.0 + 1e-9), "{h}: strong {s} > weak {w}");
                }
            }
        }
    }
    match set(&a, Hypothesis::Tmp, Sense::Strong).polytope() {
        Err(e @ Error::TooLarge { .. }) => assert!(e.to_string().contains("linear program"), "{e}"),
        other => panic!("expected TooLarge, got {other:?}"),
    }
    assert!(set(&a, Hypothesis::Tmp, Sense::Weak).polytope().unwrap().is_some());
}

/// Reproduction 4 beyond the velocity sets: the reflected masses, the optimal-control problem and the
/// Safety Map's settings refused a direction 1e-200 long as "zero length" (|d|² underflowed) and one of
/// components 1e200 likewise (|d|² overflowed); they normalize as the velocity sets do now. Reference:
/// the same call along (0.6, −0.8, 0), the direction (3, −4, 0) · 2^e of the calls.
#[test]
fn every_call_taking_a_direction_normalizes_without_overflow() {
    let robot = arm7();
    let mut ws = esg_core::Workspace::new(&robot);
    ws.update(&robot, &Q_ARM7).unwrap();
    let mut reflected =
        esg_core::safety::ReflectedMass::new(&robot, esg_core::safety::RotorInertia::new(&robot, &[0.1; 7]).unwrap()).unwrap();
    reflected.update(&robot, &mut ws).unwrap();
    let base = [0.6, -0.8, 0.0];
    let reference = reflected.along(&base).unwrap();
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0; 7], &[0.1; 7]).unwrap();
    let axes: esg_core::TaskAxes = "xyz".parse().unwrap();
    let problem = |u: &[f64]| esg_core::ocp::OcpProblem::new(&robot, &Q_ARM7, &springs, &[2.0; 7], &axes, u, Sense::Strong);
    let unit = problem(&base).unwrap().direction().to_vec();
    for exponent in [-1070i32, -700, 700, 1020] {
        // (3, −4, 0) · 2^exponent, exact also where it is subnormal (powi would round 2^-1070 to 0).
        let scale = (0..exponent.unsigned_abs()).fold(1.0, |s: f64, _| if exponent < 0 { 0.5 * s } else { 2.0 * s });
        let u: Vec<f64> = [3.0, -4.0, 0.0].iter().map(|x| x * scale).collect();
        let masses = reflected.along(&u).unwrap();
        assert_close(masses.elastic, reference.elastic, 1e-14, 0.0, &format!("elastic mass, 2^{exponent}"));
        assert_close(masses.rigid, reference.rigid, 1e-14, 0.0, &format!("rigid mass, 2^{exponent}"));
        let got = problem(&u).unwrap().direction().to_vec();
        for (g, w) in got.iter().zip(&unit) {
            assert_close(*g, *w, 0.0, 2.0 * f64::EPSILON, &format!("OCP direction, 2^{exponent}"));
        }
        esg_core::safety::SafetyMapSettings::builder().directions(vec![("tiny or huge".to_owned(), u.clone())]).build().unwrap();
    }
    assert!(matches!(reflected.along(&[0.0; 3]), Err(Error::ZeroDirection { .. })));
    assert!(matches!(problem(&[0.0; 3]), Err(Error::ZeroDirection { .. })));
}

/// One visco-elastic joint with K and M of 1e±200 or more: D = D_J / (2√(K M)) came out 0 (K M = inf,
/// a wrong number with exit 0) or was refused as infinite (K M = 0), and D_J = 2 D √(K M) was
/// infinite for K = M = 1e300. References: the hand formulas with K = M = s, so √(K M) = s and
/// ω = 1; the joint's speeds equal those of the same joint with K = M = 1 (the theory depends on D and
/// √e_SL only).
#[test]
fn a_joint_with_extreme_inertia_and_stiffness_keeps_its_damping() {
    use esg_core::{JointDamping, ViscoElasticJoint};
    let unit = ViscoElasticJoint::new(1.0, 1.0, JointDamping::Ratio(0.05), 0.1, 2.0).unwrap();
    for s in [1e-300, 1e-200, 1e200, 1e300] {
        let from_coefficient = ViscoElasticJoint::new(s, s, JointDamping::Coefficient(0.1 * s), 0.1, 2.0).unwrap();
        assert_close(from_coefficient.damping_ratio(), 0.05, 1e-15, 0.0, &format!("D from D_J, K = M = {s:e}"));
        assert_close(from_coefficient.omega(), 1.0, 1e-15, 0.0, &format!("omega, K = M = {s:e}"));
        let from_ratio = ViscoElasticJoint::new(s, s, JointDamping::Ratio(0.05), 0.1, 2.0).unwrap();
        assert_close(from_ratio.damping_coefficient(), 0.1 * s, 1e-15, 0.0, &format!("D_J from D, K = M = {s:e}"));
        assert_close(from_ratio.max_speed().speed, unit.max_speed().speed, 1e-14, 0.0, &format!("max speed, K = M = {s:e}"));
    }
    // ω = √K / √M = 1e200 with φmax 1e-200: √e_SL = 1, in range (K / M overflowed before).
    let stiff = ViscoElasticJoint::new(1e-200, 1e200, JointDamping::Ratio(0.0), 1e-200, 1.0).unwrap();
    assert_close(stiff.sqrt_esl(), 1.0, 1e-15, 0.0, "sqrt(e_SL) with K / M = 1e400");
}

/// `--method exact` with motor limits of 1e-6 and 1e6 rad/s on one arm (within the supported range):
/// Clarabel reported `Solved` for strong H1a at 8.26e5 m/s (and, at its looser tolerance, 0.997 m/s)
/// where the closed form (an exact null space of J_ω, `strong_ellipsoid_closed_form`) gives 9.62e5,
/// and for strong H2c 3.8e-5 relative away from the geometric value — with exit status 0. esg now
/// checks every `Solved` against the weak-duality bound of Clarabel's own multipliers: each exact value
/// is either within 1e-6 of its reference or an error. TMP, whose exact value the rational reference
/// (`zonotope_radials_exact`) gives, keeps one within the floor of 1e-9 of the program's data.
#[test]
fn exact_values_with_limits_twelve_orders_apart_are_certified_or_refused() {
    let robot = arm7();
    let q = [0.1, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0];
    let limits = [1e-6, 1e6, 1.0, 1.0, 1.0, 1.0, 1.0];
    let springs = ElasticJoints::from_energy(&robot, &[1.0; 7]).unwrap();
    let options = AnalysisOptions::builder().springs(springs).motor_velocity(&limits).axes("xyz".parse().unwrap()).build();
    let a = VelocityAnalysis::new(&robot, &q, &options).unwrap();
    let u = [-0.10033096594428814, 0.9949541181746453, 0.0];
    for h in [Hypothesis::H1a, Hypothesis::H1b] {
        let reference = strong_ellipsoid_closed_form(&a, a.ellipsoid_energy(h).unwrap(), &u);
        let geometric = set(&a, h, Sense::Strong).radial_speed(&u, Method::Geometric).unwrap();
        assert_close(geometric, reference, 1e-12, 0.0, &format!("strong {h:?}, geometric against the closed form"));
        match set(&a, h, Sense::Strong).radial_speed(&u, Method::Exact) {
            Ok(exact) => assert_close(exact, reference, 1e-6, 0.0, &format!("strong {h:?}, exact against the closed form")),
            Err(e) => assert!(matches!(e, Error::NotConverged { .. }), "strong {h:?}: {e}"),
        }
    }
    let mut padded = u.to_vec();
    padded.extend([0.0; 3]);
    let tmp = common::exact_rational::zonotope_radials_exact(&a.combined_jacobian(), &[&limits], &padded)[0];
    assert_close(
        set(&a, Hypothesis::Tmp, Sense::Strong).radial_speed(&u, Method::Geometric).unwrap(),
        tmp,
        1e-12,
        0.0,
        "strong TMP, geometric",
    );
    if let Ok(exact) = set(&a, Hypothesis::Tmp, Sense::Strong).radial_speed(&u, Method::Exact) {
        assert_close(exact, tmp, 1e-5, 0.0, "strong TMP, exact against the rational reference");
    }
    let h2c = set(&a, Hypothesis::H2c, Sense::Strong);
    if let Ok(exact) = h2c.radial_speed(&u, Method::Exact) {
        assert_close(exact, h2c.radial_speed(&u, Method::Geometric).unwrap(), 1e-6, 0.0, "strong H2c, exact against geometric");
    }
}
