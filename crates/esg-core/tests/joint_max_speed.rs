//! Maximum speeds of the 1-DOF visco-elastic joint (paper 001 (19)–(24)) against simulations.
//!
//! References: the bang-bang limit cycle and the deflection-bounded strategy are integrated with a
//! fourth-order Runge–Kutta scheme written here (independent of the library's closed-form flow), the
//! peaks located on the RK4 grid and refined by golden section on RK4 sub-steps.

mod joint_support;

use esg_core::joint::{f1, f2, f3, sqrt_esl_r12, JointDamping, MaxSpeedBound, ReachingCase};
use esg_core::ViscoElasticJoint;
use joint_support::{refine_max, rk4, rk4_visit};
use std::f64::consts::PI;

fn joint(m: f64, k: f64, d: f64, phi: f64, u: f64) -> ViscoElasticJoint {
    ViscoElasticJoint::new(m, k, JointDamping::Ratio(d), phi, u).expect("valid joint")
}

/// Peak q̇ over the arc of input u from x lasting t (RK4, `steps` steps, refined around the best step).
fn arc_peak(j: &ViscoElasticJoint, x: [f64; 2], u: f64, t: f64, steps: usize) -> (f64, [f64; 2]) {
    let (w, d) = (j.omega(), j.damping_ratio());
    let mut best = (f64::NEG_INFINITY, 0usize, x);
    let mut i = 0;
    let mut prev = x;
    let mut at = x;
    rk4_visit(w, d, x, u, t, steps, |y| {
        i += 1;
        if y[0] > best.0 {
            best = (y[0], i, prev);
            at = y;
        }
        prev = y;
    });
    let h = t / steps as f64;
    let start = best.2; // state one step before the best grid point
    let peak = refine_max(|s| rk4(w, d, start, u, s, 8)[0], 0.0, 2.0 * h);
    (peak.max(best.0), at)
}

/// Bang-bang from rest, switching every π/ω_d, until the switching points repeat to 1e-13; returns the
/// peak speed of the last (periodic) arc of u = +u_max and the largest deflection on it.
fn limit_cycle_peak(j: &ViscoElasticJoint) -> (f64, f64) {
    let (w, d, u) = (j.omega(), j.damping_ratio(), j.u_max());
    let ts = j.switching_time();
    let steps = 2000;
    let mut x = [0.0, 0.0];
    let mut sign = 1.0;
    let mut last = f64::NAN;
    for _ in 0..20_000 {
        let next = rk4(w, d, x, sign * u, ts, steps);
        let periodic = (next[0].abs() - last).abs() <= 1e-13 * u;
        last = next[0].abs();
        if periodic && sign > 0.0 {
            let (peak, _) = arc_peak(j, x, u, ts, steps);
            let mut phi_max: f64 = 0.0;
            rk4_visit(w, d, x, u, ts, steps, |y| phi_max = phi_max.max(y[1].abs()));
            return (peak, phi_max);
        }
        x = next;
        sign = -sign;
    }
    panic!("no limit cycle for D = {d}");
}

/// (19)–(21): the simulated limit-cycle peak equals u_max (1 + 2F₁/(1 − F₂)), F₁ with the whole product
/// in the exponent (design §4); its largest deflection is 2 u_max F₃ / (ω(1 − F₂)).
#[test]
fn limit_cycle_peak_matches_19() {
    for &(m, k, d, u) in
        &[(1.0, 1.0, 0.05, 1.0), (0.3, 50.0, 0.2, 2.5), (2.0, 800.0, 0.5, 0.7), (1.0, 10.0, 0.8, 1.0), (0.05, 3.0, 0.95, 4.0)]
    {
        let j = joint(m, k, d, 1e3, u); // φmax far above the limit cycle: case r1
        let (peak, phi) = limit_cycle_peak(&j);
        let formula = j.max_speed_limit_cycle().expect("D > 0");
        let rel = (peak - formula).abs() / formula;
        println!("D = {d}: simulated peak {peak:.12}, (19) {formula:.12}, relative error {rel:.2e}");
        assert!(rel < 1e-9, "D = {d}: simulated {peak}, (19) {formula}");
        let phi_lc = j.limit_cycle_max_deflection().expect("D > 0");
        assert!((phi - phi_lc).abs() / phi_lc < 1e-6, "D = {d}: limit-cycle deflection {phi} vs {phi_lc}");
        // The literal reading of (20) (exponential times the bracket) is far off.
        let literal = u
            * (1.0
                + 2.0 * (-d / (1.0 - d * d).sqrt()).exp() * (PI - (2.0 * d * (1.0 - d * d).sqrt()).atan2(1.0 - 2.0 * d * d))
                    / (1.0 - f2(d)));
        assert!((literal - peak).abs() / peak > 1e-3, "D = {d}: the literal reading of (20) would also match");
    }
}

/// (22)–(24): from rest the reaching law brings the joint to x_ch = [u_max, φmax] (cases r2, r3); then
/// u = u_max; the RK4 peak equals u_max (1 + √e_SL F₃(D)) and occurs at the deflection (24).
#[test]
fn deflection_bounded_peak_matches_22_and_24() {
    for &(m, k, d, phi, u) in
        &[(1.0, 100.0, 0.1, 0.05, 1.0), (0.5, 20.0, 0.3, 0.4, 2.0), (2.0, 500.0, 0.0, 0.02, 0.8), (1.0, 1.0, 0.6, 0.2, 1.0)]
    {
        let j = joint(m, k, d, phi, u);
        assert_ne!(j.reaching_case(), ReachingCase::R1);
        assert_eq!(j.max_speed().bound, MaxSpeedBound::Deflection);
        let x_ch = [u, phi];
        let traj = j.simulate_reaching(x_ch).expect("x_ch is reachable in r2, r3");
        assert!((traj.end[0] - u).abs() < 1e-8 * u && (traj.end[1] - phi).abs() < 1e-8 * phi, "end {:?}", traj.end);
        for (_, x, input) in traj.sample(&j, 2000) {
            assert!(x[1].abs() <= phi * (1.0 + 1e-9) && input.abs() <= u * (1.0 + 1e-12));
        }
        // u = u_max from x_ch: the speed peaks within acos(D)/ω_d < π/ω_d.
        let (peak, at) = arc_peak(&j, x_ch, u, j.switching_time(), 20_000);
        let formula = j.max_speed_deflection_bounded();
        let rel = (peak - formula).abs() / formula;
        println!("D = {d}, sqrt(e_SL) = {:.3}: simulated {peak:.12}, (22) {formula:.12}, relative error {rel:.2e}", j.sqrt_esl());
        assert!(rel < 1e-9, "simulated {peak}, (22) {formula}");
        assert!(
            (at[1] - j.deflection_at_max_speed()).abs() <= 1e-4 * phi,
            "deflection at the peak {} vs (24) {}",
            at[1],
            j.deflection_at_max_speed()
        );
        assert!((j.max_speed().speed - formula).abs() == 0.0);
    }
}

/// D = 0: no limit cycle, maximum speed u_max + ω φmax = u_max + √(2U/M) (paper 000 eq. (2)), at zero
/// deflection.
#[test]
fn undamped_maximum_speed() {
    for &(m, k, phi, u) in &[(1.0, 100.0, 0.1, 1.0), (0.2, 3000.0, 0.01, 3.0), (5.0, 2.0, 1.0, 0.1)] {
        let j = joint(m, k, 0.0, phi, u);
        assert!(j.max_speed_limit_cycle().is_none());
        let energy = 0.5 * k * phi * phi;
        let expected = u + (2.0 * energy / m).sqrt();
        let got = j.max_speed();
        assert_eq!(got.bound, MaxSpeedBound::Deflection);
        assert!((got.speed - expected).abs() <= 1e-14 * expected, "{} vs {expected}", got.speed);
        assert!((got.speed - (u + j.omega() * phi)).abs() <= 1e-14 * expected);
        assert_eq!(j.deflection_at_max_speed(), 0.0);
    }
}

/// The closed forms fit together: F₁ = F₃², (25) = 2F₃/(1 − F₂) is where (19) = (22) and where the
/// limit cycle's deflection is φmax; the binding maximum is continuous across (25) and equals the largest
/// q̇ on the reachable set's boundary polyline.
#[test]
fn closed_forms_are_consistent() {
    for i in 1..40 {
        let d = i as f64 / 40.0;
        assert!((f1(d) - f3(d) * f3(d)).abs() < 1e-14);
        let r12 = sqrt_esl_r12(d);
        assert!((r12 - 2.0 * f3(d) / (1.0 - f2(d))).abs() < 1e-12 * r12);
        // √e_SL = ω φmax / u_max with ω = 1, u_max = 1.
        let below = joint(1.0, 1.0, d, r12 * (1.0 - 1e-9), 1.0);
        let above = joint(1.0, 1.0, d, r12 * (1.0 + 1e-9), 1.0);
        assert_eq!(below.reaching_case(), ReachingCase::R2);
        assert_eq!(above.reaching_case(), ReachingCase::R1);
        assert!((below.max_speed().speed - above.max_speed().speed).abs() < 1e-8 * above.max_speed().speed);
        let lc = above.limit_cycle_max_deflection().expect("D > 0");
        assert!((lc - r12).abs() < 1e-8 * r12);
        for j in [below, above, joint(1.0, 1.0, d, 0.3, 1.0)] {
            let sup = j.reachable_boundary(400).iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (sup - j.max_speed().speed).abs() < 1e-5 * j.max_speed().speed,
                "D = {d}: polyline max {sup} vs {}",
                j.max_speed().speed
            );
        }
    }
}
