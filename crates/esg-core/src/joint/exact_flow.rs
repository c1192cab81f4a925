//! The exact solution of the joint's linear dynamics over a step of constant input (no time stepping).

use crate::error::{Error, Result};

/// The flow of ẋ = A x + b u, A = [[−2Dω, ω²], [−1, 0]], b = [2Dω, 1] (paper 001 eq. (8)), for a
/// constant input u, in closed form for every damping ratio D ≥ 0.
///
/// For constant u the state [u, 0] is an equilibrium (A [u, 0] + b u = 0), so
/// x(t) = [u, 0] + e^{At} (x(0) − [u, 0]), and with the characteristic roots −Dω ± ω√(D² − 1):
///
/// ```text
/// e^{At} = e^{−Dωt} ( c(t) I + s(t) (A + Dω I) ),
///   0 ≤ D < 1:  c = cos(ω_d t),   s = sin(ω_d t) / ω_d,   ω_d = ω √(1 − D²)
///   D = 1:      c = 1,            s = t
///   D > 1:      c = cosh(β t),    s = sinh(β t) / β,       β = ω √(D² − 1)
/// ```
///
/// The three cases are one formula in μ = ω²(1 − D²) t²: c = cos √μ, s/t = sin √μ / √μ (cosh, sinh for
/// μ < 0), evaluated by its Taylor series for |μ| < 10⁻³, so the flow is continuous through D = 1 and
/// accurate to rounding on both sides. For μ < −10⁻³ (clearly overdamped) the same matrix is evaluated
/// from the two real exponentials, which avoids the cancellation of e^{−Dωt}(cosh − (Dω/β) sinh) for
/// large D. t may be negative (the flow backward in time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactFlow {
    pub(super) omega: f64,
    pub(super) damping_ratio: f64,
}

impl ExactFlow {
    /// The flow for eigenfrequency ω > 0 [rad/s] and damping ratio D ≥ 0 (any D, also D ≥ 1).
    pub fn new(omega: f64, damping_ratio: f64) -> Result<Self> {
        for (what, value) in [("eigenfrequency omega", omega), ("damping ratio D", damping_ratio)] {
            if !value.is_finite() {
                return Err(Error::NotFinite { what: what.into(), value });
            }
        }
        if omega <= 0.0 {
            return Err(Error::OutOfRange { what: "eigenfrequency omega".into(), requirement: "positive".into(), value: omega });
        }
        if damping_ratio < 0.0 {
            return Err(Error::OutOfRange { what: "damping ratio D".into(), requirement: "non-negative".into(), value: damping_ratio });
        }
        Ok(Self { omega, damping_ratio })
    }

    /// The transition matrix e^{At} (row-major).
    pub fn transition(&self, t: f64) -> [[f64; 2]; 2] {
        let (w, d) = (self.omega, self.damping_ratio);
        let mu = w * w * (1.0 - d * d) * t * t;
        if mu < -1e-3 {
            return self.overdamped(t);
        }
        let (c, s_over_t) = if mu.abs() < 1e-3 {
            // cos √μ and sin √μ / √μ by their series (error below μ⁴/40320 < 3e-17).
            (1.0 - mu / 2.0 * (1.0 - mu / 12.0 * (1.0 - mu / 30.0)), 1.0 - mu / 6.0 * (1.0 - mu / 20.0 * (1.0 - mu / 42.0)))
        } else if mu > 0.0 {
            let r = mu.sqrt();
            (r.cos(), r.sin() / r)
        } else {
            let r = (-mu).sqrt();
            (r.cosh(), r.sinh() / r)
        };
        let s = s_over_t * t;
        let decay = (-d * w * t).exp();
        let dw = d * w;
        [[decay * (c - s * dw), decay * s * w * w], [-decay * s, decay * (c + s * dw)]]
    }

    /// e^{At} for D > 1 from the two real roots λ₊ = −ω/(D + √(D²−1)) (written so, without the
    /// cancellation of −Dω + β) and λ₋ = −ω(D + √(D²−1)): with e± = e^{λ± t} and β = ω√(D²−1),
    /// e^{At} = [[λ₊e₊ − λ₋e₋, ω²(e₊ − e₋)], [e₋ − e₊, λ₊e₋ − λ₋e₊]] / (2β).
    fn overdamped(&self, t: f64) -> [[f64; 2]; 2] {
        let (w, d) = (self.omega, self.damping_ratio);
        let r = (d * d - 1.0).sqrt();
        let (lp, lm, beta) = (-w / (d + r), -w * (d + r), w * r);
        let (ep, em) = ((lp * t).exp(), (lm * t).exp());
        let den = 2.0 * beta;
        [[(lp * ep - lm * em) / den, w * w * (ep - em) / den], [(em - ep) / den, (lp * em - lm * ep) / den]]
    }

    /// The state at time t from x(0) = x under the constant input u: x(t) = [u, 0] + e^{At}(x − [u, 0]).
    pub fn state_at(&self, x: [f64; 2], u: f64, t: f64) -> [f64; 2] {
        let m = self.transition(t);
        let y = [x[0] - u, x[1]];
        [u + m[0][0] * y[0] + m[0][1] * y[1], m[1][0] * y[0] + m[1][1] * y[1]]
    }

    /// The exact zero-order-hold discretization over a step h: x(k+1) = A_d x(k) + b_d u(k) with
    /// A_d = e^{Ah} and b_d = ∫₀ʰ e^{As} b ds = (I − A_d) [1, 0] (because [u, 0] is the equilibrium).
    pub fn zero_order_hold(&self, h: f64) -> ([[f64; 2]; 2], [f64; 2]) {
        let m = self.transition(h);
        (m, [1.0 - m[0][0], -m[1][0]])
    }
}
