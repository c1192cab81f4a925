//! The reachable set R and the brakable set B of the 1-DOF visco-elastic joint (paper 001 Sec. III):
//! boundaries against the linear program, exact membership against the polylines, and property tests
//! over random joints.
//!
//! References: the linear program of joint_support (a state is in the set when the program reaches its
//! target) and point-in-polygon on the boundary polylines (ray casting, written here).

mod joint_support;

use esg_core::joint::{ArcKind, JointDamping, ReachingCase};
use esg_core::ViscoElasticJoint;
use joint_support::MinTimeLp;
use proptest::prelude::*;

const STEPS: usize = 120;

fn joint(d: f64, e: f64) -> ViscoElasticJoint {
    ViscoElasticJoint::new(0.5, 8.0, JointDamping::Ratio(d), e * 2.0 / 4.0, 2.0).expect("valid joint")
}

/// Ray casting: whether p is inside the closed polyline.
fn in_polygon(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    for w in poly.windows(2) {
        let (a, b) = (w[0], w[1]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if x > p[0] {
                inside = !inside;
            }
        }
    }
    inside
}

/// Boundary points (on the arcs, not at the corners) are on the boundary: the program reaches the target
/// from the point pulled 0.5% inward within the law's time + 2h (on the boundary itself only the exact
/// extremal input arrives, which a grid with fixed switching instants cannot reproduce), and not at all
/// (within twice that time) from the point pushed 2% outward (R and B are convex and contain the origin).
#[test]
fn boundary_points_are_on_the_boundary() {
    for &(d, e) in &[(0.1, 3.0), (0.1, 0.7), (0.5, 0.5), (0.0, 2.0)] {
        let j = joint(d, e);
        let b = j.brakable_boundary(9);
        let r = j.reachable_boundary(9);
        // Interior points of the two arcs of the first half: indices 2, 6 (first arc), 11, 15 (second).
        for &i in &[3usize, 12] {
            let x = [b[i][0] * 0.995, b[i][1] * 0.995];
            let t = j.min_time_to_brake(x).expect("boundary point of B is brakable") * j.omega();
            let h = t / STEPS as f64;
            assert!(MinTimeLp::braking(&j, x, STEPS).terminal_error(t + 2.0 * h).unwrap() <= 1e-6, "B point {x:?}");
            let out = [b[i][0] * 1.02, b[i][1] * 1.02];
            assert!(j.is_brakable(b[i]) && !j.is_brakable(out));
            assert!(MinTimeLp::braking(&j, out, STEPS).terminal_error(2.0 * t).unwrap() > 1e-6, "pushed-out B point {out:?} brakable");
            if j.reaching_case() != ReachingCase::R1 {
                let x = [r[i][0] * 0.995, r[i][1] * 0.995];
                let t = j.min_time_to_reach(x).expect("boundary point of R is reachable") * j.omega();
                let h = t / STEPS as f64;
                assert!(MinTimeLp::reaching(&j, x, STEPS).terminal_error(t + 2.0 * h).unwrap() <= 1e-6, "R point {x:?}");
                let out = [r[i][0] * 1.02, r[i][1] * 1.02];
                assert!(j.is_reachable(r[i]) && !j.is_reachable(out));
                assert!(
                    MinTimeLp::reaching(&j, out, STEPS).terminal_error(2.0 * t).unwrap() > 1e-6,
                    "pushed-out R point {out:?} reachable"
                );
            }
        }
    }
    // Case r1: the limit cycle is approached only asymptotically; 2% inside it is reachable, 2% outside
    // not within a long time.
    let j = joint(0.3, 3.0);
    let r = j.reachable_boundary(9);
    let x = [r[4][0] * 0.98, r[4][1] * 0.98];
    let t = j.min_time_to_reach(x).expect("inside the limit cycle") * j.omega();
    assert!(MinTimeLp::reaching(&j, x, STEPS).terminal_error(t + 2.0 * t / STEPS as f64).unwrap() <= 1e-6);
    let out = [r[4][0] * 1.02, r[4][1] * 1.02];
    assert!(!j.is_reachable(out) && j.min_time_to_reach(out).is_none());
    assert!(MinTimeLp::reaching(&j, out, 200).terminal_error(3.0 * t).unwrap() > 1e-6);
}

/// The exact membership tests agree with point-in-polygon on fine polylines, and the polylines are convex.
#[test]
fn membership_agrees_with_the_polylines() {
    for &(d, e) in &[(0.1, 3.0), (0.3, 3.0), (0.1, 0.7), (0.5, 0.5), (0.0, 2.0), (0.9, 0.2)] {
        let j = joint(d, e);
        for (poly, test) in [
            (j.brakable_boundary(400), &(|x| j.is_brakable(x)) as &dyn Fn([f64; 2]) -> bool),
            (j.reachable_boundary(400), &(|x| j.is_reachable(x)) as &dyn Fn([f64; 2]) -> bool),
        ] {
            // Convex: all turns of the closed polyline have the same orientation.
            let mut signs = [0usize; 2];
            for w in poly.windows(3) {
                let c = (w[1][0] - w[0][0]) * (w[2][1] - w[1][1]) - (w[1][1] - w[0][1]) * (w[2][0] - w[1][0]);
                let scale = ((w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])) * ((w[2][0] - w[1][0]).hypot(w[2][1] - w[1][1]));
                if c.abs() > 1e-9 * scale {
                    signs[usize::from(c > 0.0)] += 1;
                }
            }
            assert!(signs[0] == 0 || signs[1] == 0, "D = {d}, e = {e}: not convex ({signs:?})");
            let (xmax, ymax) = poly.iter().fold((0.0f64, 0.0f64), |(a, b), p| (a.max(p[0].abs()), b.max(p[1].abs())));
            let mut agree = 0;
            for i in 0..31 {
                for k in 0..31 {
                    let p = [xmax * 1.2 * (i as f64 / 15.0 - 1.0), ymax * 1.1 * (k as f64 / 15.0 - 1.0) + 1e-7];
                    let near = poly.windows(2).any(|w| {
                        let (a, b) = (w[0], w[1]);
                        let t = (((p[0] - a[0]) * (b[0] - a[0]) + (p[1] - a[1]) * (b[1] - a[1]))
                            / ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)))
                        .clamp(0.0, 1.0);
                        ((p[0] - a[0] - t * (b[0] - a[0])) / xmax).hypot((p[1] - a[1] - t * (b[1] - a[1])) / ymax) < 1e-4
                    });
                    if !near {
                        assert_eq!(test(p), in_polygon(&poly, p), "D = {d}, e = {e}: {p:?}");
                        agree += 1;
                    }
                }
            }
            assert!(agree > 850, "only {agree} grid points away from the boundary");
        }
    }
}

fn random_joint() -> impl Strategy<Value = ViscoElasticJoint> {
    (0.05f64..5.0, 1.0f64..2000.0, 0.0f64..0.95, 0.002f64..0.5, 0.1f64..5.0).prop_filter_map(
        "sqrt(e_SL) in [0.05, 6]",
        |(m, k, d, phi, u)| {
            let j = ViscoElasticJoint::new(m, k, JointDamping::Ratio(d), phi, u).ok()?;
            (0.05..6.0).contains(&j.sqrt_esl()).then_some(j)
        },
    )
}

/// 48 random cases; 1000 with `ESG_JOINT_LONG=1`.
fn cases() -> u32 {
    if std::env::var_os("ESG_JOINT_LONG").is_some() {
        1000
    } else {
        48
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    /// Over random joints and states: a brakable state is braked by the law within the constraints, every
    /// state along the way is brakable, and from the state at any instant the law needs exactly the
    /// remaining time (the principle of optimality); a reachable state is reached from rest within the
    /// constraints through reachable states; R ⊂ B exactly when the library says so; the maximum speed is
    /// continuous in √e_SL.
    #[test]
    fn sets_and_laws_are_consistent(j in random_joint(), a in -1.0f64..1.0, b in -1.0f64..1.0, s in 0.1f64..0.9) {
        let (u, phi) = (j.u_max(), j.phi_max());
        let q = j.max_speed().speed * 1.3;
        let x = [a * q, b * phi];
        if j.is_brakable(x) {
            let traj = j.simulate_braking(x).expect("brakable state");
            prop_assert!(traj.end[0].abs() < 1e-7 * u && traj.end[1].abs() < 1e-7 * phi, "end {:?}", traj.end);
            let samples = traj.sample(&j, 400);
            for &(_, y, input) in &samples {
                prop_assert!(input.abs() <= u * (1.0 + 1e-12) && y[1].abs() <= phi * (1.0 + 1e-9));
                prop_assert!(j.is_brakable([y[0] * (1.0 - 1e-7), y[1] * (1.0 - 1e-7)]), "{y:?} on the way is not brakable");
            }
            let k = (s * 399.0) as usize;
            let (t_k, y_k, _) = samples[k];
            let rest = j.min_time_to_brake(y_k).expect("brakable on the way");
            prop_assert!((rest - (traj.time - t_k)).abs() <= 1e-6 * traj.time + 1e-9, "from {y_k:?}: {rest} vs remaining {}", traj.time - t_k);
            // The feedback law at the middle of every segment is the segment's input — but not on the last
            // one (it runs on the first curve of S_b) nor on arcs into a corner (|q̇| = u_max, |φ| = φmax):
            // these run on the curves where the law's two inputs meet.
            let flow = j.flow();
            let n_seg = traj.segments.len();
            let into_corner = |seg: &esg_core::joint::Segment| {
                let end = flow.state_at(seg.start, seg.input, seg.duration);
                seg.kind == ArcKind::Bang && (end[0].abs() - u).abs() <= 1e-7 * u && (end[1].abs() - phi).abs() <= 1e-7 * phi
            };
            for seg in traj.segments.iter().take(n_seg.saturating_sub(1)).filter(|seg| seg.duration > 1e-6 * traj.time && !into_corner(seg)) {
                let (mid, input) = match seg.kind {
                    ArcKind::Bang => (flow.state_at(seg.start, seg.input, 0.5 * seg.duration), seg.input),
                    ArcKind::Boundary => {
                        let qd = seg.start[0] + j.omega() * j.omega() * seg.start[1] * 0.5 * seg.duration;
                        ([qd, seg.start[1]], qd)
                    }
                };
                prop_assert!((j.braking_control(mid) - input).abs() <= 1e-9 * u, "law at {mid:?}: {} vs segment input {input}", j.braking_control(mid));
            }
        } else {
            prop_assert!(j.simulate_braking(x).is_none());
        }
        if j.is_reachable(x) {
            if let Some(traj) = j.simulate_reaching(x) {
                prop_assert!((traj.end[0] - x[0]).abs() < 1e-7 * q && (traj.end[1] - x[1]).abs() < 1e-7 * phi, "end {:?} for {x:?}", traj.end);
                let samples = traj.sample(&j, 400);
                for &(_, y, input) in &samples {
                    prop_assert!(input.abs() <= u * (1.0 + 1e-12) && y[1].abs() <= phi * (1.0 + 1e-9));
                    prop_assert!(j.is_reachable([y[0] * (1.0 - 1e-7), y[1] * (1.0 - 1e-7)]), "{y:?} on the way is not reachable");
                }
                // Principle of optimality: the state at time t on the way is reached in exactly t.
                let (t_k, y_k, _) = samples[(s * 399.0) as usize];
                if let Some(t_y) = j.min_time_to_reach(y_k) {
                    prop_assert!((t_y - t_k).abs() <= 1e-6 * traj.time + 1e-9, "{y_k:?} on the way at {t_k}: reached in {t_y}");
                }
            } else {
                // Only states so close to the limit cycle (case r1) that 20000 switches do not suffice.
                prop_assert_eq!(j.reaching_case(), ReachingCase::R1);
            }
            if j.reachable_subset_of_brakable() {
                prop_assert!(j.is_brakable(x));
            }
        }
        if !j.reachable_subset_of_brakable() {
            prop_assert!(j.reachable_boundary(64).iter().any(|&p| !j.is_brakable(p)));
        }
        let e = j.sqrt_esl();
        let near = ViscoElasticJoint::new(j.inertia(), j.stiffness(), JointDamping::Ratio(j.damping_ratio()), phi * (1.0 + 1e-7), u).expect("valid");
        prop_assert!((near.max_speed().speed - j.max_speed().speed).abs() <= 1e-6 * j.max_speed().speed, "jump of the maximum speed at sqrt(e_SL) = {e}");
    }
}

/// Extreme parameters (√e_SL from 1e-5 to 1e5, D up to 0.999): finite polylines, and for states inside
/// the sets trajectories within the constraints that end where they should.
#[test]
fn extreme_parameters() {
    for &(d, e) in &[(0.0, 1e-5), (0.5, 1e-5), (0.999, 1e-3), (0.999, 10.0), (0.0, 1e5), (0.3, 1e5), (0.9999, 0.5), (1e-6, 3.0)] {
        let j = ViscoElasticJoint::new(1.0, 1.0, JointDamping::Ratio(d), e, 1.0).expect("valid");
        let (u, phi) = (j.u_max(), j.phi_max());
        for poly in [j.reachable_boundary(50), j.brakable_boundary(50)] {
            assert!(poly.iter().all(|p| p[0].is_finite() && p[1].is_finite()), "D = {d}, e = {e}");
        }
        let q = j.max_speed().speed;
        let mut braked = 0;
        for i in 0..25 {
            let x = [q * (0.37 * i as f64).sin(), phi * (0.91 * i as f64).cos()];
            assert!(j.braking_control(x).abs() <= u);
            assert_eq!(j.min_time_to_brake(x).is_some(), j.is_brakable(x), "D = {d}, e = {e}, x = {x:?}");
            braked += usize::from(j.min_time_to_brake(x).is_some());
            if let Some(t) = j.simulate_braking(x) {
                assert!((t.time - j.min_time_to_brake(x).unwrap_or(f64::NAN)).abs() <= 1e-12 * t.time);
                assert!(t.end[0].abs() <= 1e-6 * (u + q) && t.end[1].abs() <= 1e-6 * phi, "D = {d}, e = {e}, x = {x:?}: end {:?}", t.end);
                assert!(t.sample(&j, 200).iter().all(|s| s.1[1].abs() <= phi * (1.0 + 1e-8) && s.2.abs() <= u * (1.0 + 1e-12)));
            }
            if let Some(t) = j.simulate_reaching(x) {
                assert!(
                    (t.end[0] - x[0]).abs() <= 1e-6 * (u + q) && (t.end[1] - x[1]).abs() <= 1e-6 * phi,
                    "D = {d}, e = {e}, x = {x:?}: end {:?}",
                    t.end
                );
                assert!(t.sample(&j, 200).iter().all(|s| s.1[1].abs() <= phi * (1.0 + 1e-8) && s.2.abs() <= u * (1.0 + 1e-12)));
            }
        }
        assert!(braked >= 5, "D = {d}, e = {e}: only {braked} of 25 states brakable");
    }
}
