//! Time-optimal reaching and braking of the 1-DOF visco-elastic joint (paper 001 Sec. III): the minimum
//! times of the library's feedback laws against an independent computation, and the laws' constraints.
//!
//! Reference: the minimum time of a linear program (joint_support: exact zero-order-hold discretization
//! on a grid of N steps, |u| ≤ u_max, |φ| ≤ φmax at the grid points, terminal error minimized by
//! Clarabel). The law's time T is confirmed when the program is infeasible at T − 2h and feasible at
//! T + 2h, h = T/N the grid step; `ESG_JOINT_LONG=1` also bisects the program's minimum time to h/8 and
//! prints it next to the law's.

mod joint_support;

use esg_core::joint::{ArcKind, JointDamping, Subregion};
use esg_core::ViscoElasticJoint;
use joint_support::MinTimeLp;

const STEPS: usize = 120;

/// A joint (D, √e_SL) and states (q̇/u_max, φ/φmax).
type Case = (f64, f64, &'static [(f64, f64)]);
const FEASIBLE: f64 = 1e-6;

fn joint(d: f64, e: f64) -> ViscoElasticJoint {
    // ω = 4, u_max = 2: unit coordinates are q̇/2, 2φ; √e_SL = e.
    ViscoElasticJoint::new(0.5, 8.0, JointDamping::Ratio(d), e * 2.0 / 4.0, 2.0).expect("valid joint")
}

fn long() -> bool {
    std::env::var_os("ESG_JOINT_LONG").is_some()
}

/// Checks the law's time t_law (seconds) against the program: infeasible at t − 2h, feasible at t + 2h.
fn check_against_lp(j: &ViscoElasticJoint, lp: &MinTimeLp, t_law: f64, what: &str) {
    let t = t_law * j.omega(); // unit time
    let h = t / STEPS as f64;
    let below = lp.terminal_error(t - 2.0 * h).expect("Clarabel solves the program");
    let above = lp.terminal_error(t + 2.0 * h).expect("Clarabel solves the program");
    if long() {
        let t_lp = lp.min_time(t - 6.0 * h, t + 6.0 * h, h / 8.0, FEASIBLE);
        println!("{what}: law {t:.5}, LP {t_lp:.5} (h = {h:.5}), difference {:+.5}", t_lp - t);
    }
    assert!(below > FEASIBLE, "{what}: the program reaches the target in t − 2h (law t = {t}, h = {h}, error {below:e})");
    assert!(above <= FEASIBLE, "{what}: the program cannot reach the target in t + 2h (law t = {t}, h = {h}, error {above:e})");
}

/// Checks a law's trajectory: |u| ≤ u_max, |φ| ≤ φmax (1e-9 relative) at 2000 instants, each boundary arc
/// on |φ| = φmax with |q̇| ≤ u_max, and the end state.
fn check_trajectory(j: &ViscoElasticJoint, traj: &esg_core::OptimalTrajectory, end: [f64; 2]) {
    let (u, phi) = (j.u_max(), j.phi_max());
    for (_, x, input) in traj.sample(j, 2000) {
        assert!(input.abs() <= u * (1.0 + 1e-12), "input {input}");
        assert!(x[1].abs() <= phi * (1.0 + 1e-9), "deflection {} > {phi}", x[1]);
    }
    for s in &traj.segments {
        assert!(s.duration >= 0.0);
        if s.kind == ArcKind::Boundary {
            assert!(
                (s.start[1].abs() - phi).abs() <= 1e-9 * phi && s.start[0].abs() <= u * (1.0 + 1e-9),
                "boundary arc from {:?}",
                s.start
            );
        }
    }
    let scale = [u, phi];
    for i in 0..2 {
        assert!((traj.end[i] - end[i]).abs() <= 1e-7 * scale[i], "end {:?}, expected {end:?}", traj.end);
    }
}

/// Unit-coordinate states (q̇/u_max, φ/φmax) mapped to physical ones.
fn state(j: &ViscoElasticJoint, qd: f64, phi_frac: f64) -> [f64; 2] {
    [qd * j.u_max(), phi_frac * j.phi_max()]
}

#[test]
fn braking_times_match_the_linear_program() {
    // b1 (D = 0.1, √e_SL = 3 and D = 0, √e_SL = 2) and b2 (D = 0.1, √e_SL = 0.7; D = 0.5, √e_SL = 0.5),
    // states with bang-bang, bang-singular-bang and bang-bang-singular-bang (corner) solutions.
    let cases: &[Case] = &[
        (0.1, 3.0, &[(1.0, 0.0), (0.0, 0.9), (3.7, 0.0)]),
        (0.0, 2.0, &[(0.5, -0.5), (0.9, -1.0)]),
        (0.1, 0.7, &[(1.0, 0.0), (-1.5, 0.3), (1.63, 0.0)]),
        (0.5, 0.5, &[(0.5, -0.5), (1.45, 0.0)]),
    ];
    let mut structures = std::collections::BTreeSet::new();
    for &(d, e, states) in cases {
        let j = joint(d, e);
        for &(qd, pf) in states {
            let x = state(&j, qd, pf);
            assert!(j.is_brakable(x), "D = {d}, e = {e}: {x:?} should be brakable");
            let traj = j.simulate_braking(x).expect("brakable");
            check_trajectory(&j, &traj, [0.0, 0.0]);
            assert_eq!(j.min_time_to_brake(x), Some(traj.time));
            assert!(
                (j.braking_control(x) - traj.segments[0].input).abs() <= 1e-12 * j.u_max() || traj.segments[0].kind == ArcKind::Boundary
            );
            structures.insert(format!("{:?} {}", j.braking_case(), traj.structure()));
            check_against_lp(
                &j,
                &MinTimeLp::braking(&j, x, STEPS),
                traj.time,
                &format!("brake D = {d}, e = {e}, x = {x:?} ({})", traj.structure()),
            );
        }
    }
    println!("{structures:?}");
    for s in ["B1 bang-bang", "B2 bang-singular-bang", "B2 bang-bang-singular-bang"] {
        assert!(structures.contains(s), "no {s} solution among {structures:?}");
    }
}

#[test]
fn reaching_times_match_the_linear_program() {
    // r1 (D = 0.3, √e_SL = 3), r2 (D = 0.1, √e_SL = 3), r3 (D = 0.1, √e_SL = 0.5; D = 0, √e_SL = 0.6).
    let cases: &[Case] = &[
        (0.3, 3.0, &[(1.2, 0.0), (0.3, 0.5), (-1.7, 0.0)]),
        (0.1, 3.0, &[(1.8, 0.0), (1.0, 1.0), (0.2, -0.95)]),
        (0.1, 0.5, &[(0.7, 0.0), (1.29, 0.1), (-0.5, -0.8)]),
        (0.0, 0.6, &[(1.0, 1.0), (1.58, 0.0)]),
    ];
    let mut structures = std::collections::BTreeSet::new();
    for &(d, e, states) in cases {
        let j = joint(d, e);
        for &(qd, pf) in states {
            let x = state(&j, qd, pf);
            assert!(j.is_reachable(x), "D = {d}, e = {e}: {x:?} should be reachable");
            let traj = j.simulate_reaching(x).expect("reachable");
            check_trajectory(&j, &traj, x);
            structures.insert(format!("{:?} {}", j.reaching_case(), traj.structure()));
            check_against_lp(
                &j,
                &MinTimeLp::reaching(&j, x, STEPS),
                traj.time,
                &format!("reach D = {d}, e = {e}, x = {x:?} ({})", traj.structure()),
            );
        }
    }
    println!("{structures:?}");
    for s in ["R1 bang-bang", "R3 bang-singular-bang", "R3 bang-singular-bang-bang"] {
        assert!(structures.contains(s), "no {s} solution among {structures:?}");
    }
    assert!(structures.iter().any(|s| s.starts_with("R2")));
}

/// The law as a sampled-data controller (what a braking controller does): the input of
/// `braking_control_sampled` held for steps of T/400 (T the minimum time), the exact flow in between.
/// The deflection stays within φmax at every sample, the input within u_max, and the joint is near rest
/// (|q̇| ≤ 1% u_max, |φ| ≤ 1% φmax) within T + 1% — the price of sampling. Not for states whose optimal
/// trajectory follows a corner arc (b2,3): that arc is the boundary of B, and a sampled input that leaves
/// it outward cannot return (such states are only just brakable).
#[test]
fn sampled_braking() {
    for &(d, e, qd, pf) in
        &[(0.1, 3.0, 3.7, 0.0), (0.1, 0.7, 1.0, 0.0), (0.5, 0.5, 1.45, 0.0), (0.0, 2.0, 0.9, -1.0), (0.1, 0.7, 0.5, -0.5)]
    {
        let j = joint(d, e);
        let x0 = state(&j, qd, pf);
        let t_min = j.min_time_to_brake(x0).expect("brakable");
        let dt = t_min / 400.0;
        let flow = j.flow();
        let mut x = x0;
        let mut stopped = None;
        for k in 0..800 {
            let u = j.braking_control_sampled(x, dt);
            assert!(u.abs() <= j.u_max());
            x = flow.state_at(x, u, dt);
            assert!(x[1].abs() <= j.phi_max() * (1.0 + 1e-9), "D = {d}, e = {e}: deflection {} at step {k}", x[1]);
            if stopped.is_none() && x[0].abs() <= 0.01 * j.u_max() && x[1].abs() <= 0.01 * j.phi_max() {
                stopped = Some((k + 1) as f64 * dt);
            }
        }
        let t = stopped.expect("stops");
        // And it stays at rest (no drift or limit cycle of the sampled law).
        println!("   after 2T: {x:?}");
        assert!(x[0].abs() <= 1e-3 * j.u_max() && x[1].abs() <= 1e-3 * j.phi_max(), "D = {d}, e = {e}: {x:?} after 2T");
        println!("D = {d}, e = {e}, x0 = {x0:?}: sampled {t:.5} s, minimum {t_min:.5} s");
        assert!(t <= t_min * 1.01, "D = {d}, e = {e}: sampled braking takes {t} s, minimum {t_min} s");
    }
}

/// The subregions of Figs. 5 and 8 from the structure of the optimal trajectory.
#[test]
fn subregions() {
    let j = joint(0.1, 0.5); // r3, b2
    for &(qd, pf, sub) in &[(0.05, 0.2, Subregion::First), (0.7, 0.0, Subregion::Second), (1.29, 0.1, Subregion::Third)] {
        assert_eq!(j.reaching_subregion(state(&j, qd, pf)), Some(sub), "reach ({qd}, {pf})");
    }
    let j = joint(0.1, 0.7); // r3, b2
    for &(qd, pf, sub) in &[(0.0, 0.9, Subregion::First), (1.0, 0.0, Subregion::Second), (1.63, 0.0, Subregion::Third)] {
        assert_eq!(j.braking_subregion(state(&j, qd, pf)), Some(sub), "brake ({qd}, {pf})");
    }
    let j = joint(0.1, 3.0); // r2, b1: no subregions
    assert_eq!(j.reaching_subregion(state(&j, 0.5, 0.0)), None);
    assert_eq!(j.braking_subregion(state(&j, 0.5, 0.0)), None);
    assert_eq!(
        (j.reaching_case().to_string(), j.braking_case().to_string(), j.design_region().to_string()),
        ("r2".into(), "b1".into(), "V".into())
    );
}

/// States outside the sets: no trajectory, no time; the braking input stays within the motor limit.
#[test]
fn states_outside_the_sets() {
    for &(d, e) in &[(0.1, 0.7), (0.3, 3.0), (0.0, 2.0)] {
        let j = joint(d, e);
        let (u, phi) = (j.u_max(), j.phi_max());
        let q = j.max_speed().speed;
        for x in [[1.01 * q, 0.0], [0.0, 1.01 * phi], [-1.01 * q, 0.0]] {
            if !j.is_brakable(x) {
                assert!(j.simulate_braking(x).is_none() && j.min_time_to_brake(x).is_none());
            }
            assert!(!j.is_reachable(x), "D = {d}, e = {e}: {x:?} reachable?");
            assert!(j.simulate_reaching(x).is_none() && j.min_time_to_reach(x).is_none());
            assert!(j.braking_control(x).abs() <= u);
        }
        // Just right of the corner x_ch⁻ = [u_max, −φmax] nothing brakes: φ must decrease there.
        assert!(!j.is_brakable([u * 1.001, -phi]));
        assert!(j.simulate_braking([u * 1.001, -phi]).is_none());
        assert!(j.is_brakable([u * 0.999, -phi]));
        assert_eq!(j.braking_control([f64::NAN, 0.0]), 0.0);
    }
}

/// Long sweep (`ESG_JOINT_LONG=1`, `ESG_JOINT_CASES` = number of random cases, default 200): random
/// joints and states in every case; the law's minimum times against the program as above.
#[test]
fn random_states_match_the_linear_program() {
    if !long() {
        return;
    }
    let cases: usize = std::env::var("ESG_JOINT_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(200);
    // A small deterministic generator (xorshift), so that a failure names its case number.
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut done = 0;
    while done < cases {
        let d = 0.9 * next();
        let e = 0.1 * 40f64.powf(next());
        let j = joint(d, e);
        let x = [j.max_speed().speed * 1.2 * (2.0 * next() - 1.0), j.phi_max() * (2.0 * next() - 1.0)];
        let brake = next() < 0.5;
        let traj = if brake { j.simulate_braking(x) } else { j.simulate_reaching(x) };
        let Some(traj) = traj else { continue };
        if traj.time * j.omega() > 40.0 {
            continue; // near the limit cycle: the grid of the program would be too coarse
        }
        let lp = if brake { MinTimeLp::braking(&j, x, STEPS) } else { MinTimeLp::reaching(&j, x, STEPS) };
        let what = format!(
            "case {done}: {} D = {d:.4}, e = {e:.4}, x = {x:?} ({:?}/{:?}, {})",
            if brake { "brake" } else { "reach" },
            j.reaching_case(),
            j.braking_case(),
            traj.structure()
        );
        check_trajectory(&j, &traj, if brake { [0.0, 0.0] } else { x });
        check_against_lp(&j, &lp, traj.time, &what);
        done += 1;
    }
}
