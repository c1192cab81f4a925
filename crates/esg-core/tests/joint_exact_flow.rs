//! The exact flow of the joint's linear dynamics (paper 001 eq. (8)) for every damping ratio, against
//! RK4 (written in joint_support, independent of the closed form).

mod joint_support;

use esg_core::joint::ExactFlow;
use joint_support::rk4;

/// Closed form vs RK4 (10⁴ steps) for D below, at and above 1, forward and backward in time.
#[test]
fn flow_matches_rk4_for_every_damping() {
    for &d in &[0.0, 0.05, 0.5, 0.999_999, 1.0, 1.000_001, 1.7, 6.0] {
        for &(omega, t) in &[(3.0, 0.7), (40.0, 0.05), (1.0, -1.3)] {
            let flow = ExactFlow::new(omega, d).expect("valid");
            for &(x, u) in &[([0.3, -0.1], 1.5), ([-2.0, 0.4], -0.7), ([0.0, 0.0], 2.0)] {
                let exact = flow.state_at(x, u, t);
                let reference = rk4(omega, d, x, u, t, 10_000);
                let scale = 1.0 + x[0].abs() + x[1].abs() * omega + u.abs() + reference[0].abs() + reference[1].abs() * omega;
                for i in 0..2 {
                    assert!((exact[i] - reference[i]).abs() < 1e-10 * scale, "D = {d}, ω = {omega}, t = {t}: {exact:?} vs {reference:?}");
                }
            }
        }
    }
}

/// Continuity through D = 1 (the series branch), the group property Φ(s) Φ(t) = Φ(s + t), Φ(−t) = Φ(t)⁻¹,
/// and the zero-order hold b_d = ∫₀ʰ e^{As} b ds (against the flow from the origin with u = 1).
#[test]
fn flow_identities() {
    let omega = 5.0;
    let at = |d: f64| ExactFlow::new(omega, d).expect("valid").transition(0.4);
    let (below, one, above) = (at(1.0 - 1e-9), at(1.0), at(1.0 + 1e-9));
    for i in 0..2 {
        for k in 0..2 {
            assert!((below[i][k] - one[i][k]).abs() < 1e-8 && (above[i][k] - one[i][k]).abs() < 1e-8);
        }
    }
    for &d in &[0.2, 1.0, 3.0] {
        let f = ExactFlow::new(omega, d).expect("valid");
        let x = [0.7, -0.2];
        let two = f.state_at(f.state_at(x, 1.0, 0.3), 1.0, 0.25);
        let one = f.state_at(x, 1.0, 0.55);
        let back = f.state_at(one, 1.0, -0.55);
        // Going back multiplies the forward rounding by the condition number e^{|λ₋| t} of the flow.
        let condition = (omega * (d + (d * d - 1.0f64).max(0.0).sqrt()) * 0.55).exp();
        for i in 0..2 {
            assert!(
                (two[i] - one[i]).abs() < 1e-12 && (back[i] - x[i]).abs() < 1e-14 * condition,
                "D = {d}: {two:?} vs {one:?}, back {back:?}"
            );
        }
        let (ad, bd) = f.zero_order_hold(0.1);
        let from_rest = f.state_at([0.0, 0.0], 1.0, 0.1);
        assert!((bd[0] - from_rest[0]).abs() < 1e-15 && (bd[1] - from_rest[1]).abs() < 1e-15);
        let step = f.state_at(x, -0.5, 0.1);
        for i in 0..2 {
            assert!((ad[i][0] * x[0] + ad[i][1] * x[1] - 0.5 * bd[i] - step[i]).abs() < 1e-14);
        }
    }
    assert!(ExactFlow::new(0.0, 0.1).is_err() && ExactFlow::new(1.0, -0.1).is_err() && ExactFlow::new(f64::NAN, 0.1).is_err());
}
