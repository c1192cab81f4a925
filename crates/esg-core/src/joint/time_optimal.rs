//! Time-optimal control: the feedback laws that bring a reachable state from rest and a brakable state to
//! rest in minimum time (paper 001 Sec. III), the minimum times, and the simulator that runs a law with
//! the exact flow between switches.
//!
//! # The synthesis
//!
//! Both problems are solved by one state feedback run in a "synthesis time": braking forward in time
//! towards the origin, reaching backward in time from the target towards the origin (the reached
//! trajectory is that run reversed). With σ = +1 (braking) or −1 (reaching) and unit coordinates
//! (spiral.rs), at a state x:
//!
//! 1. the bang-bang input v = ±1 of the unconstrained synthesis, from the side of S_b or S_r
//!    (switching.rs; paper 001 Figs. 2, 7);
//! 2. the deflection constraint this input drives towards is φ = σ v e (e = φmax). On it (and driving
//!    outward), the boundary control u_b = q̇ of (18) is applied — the quasi-singular arc of r3/b2 —
//!    which keeps φ constant; it is left where the unconstrained synthesis turns the input around, i.e. on
//!    S (its switching function vanishes there). Boundary control needs |q̇| ≤ u_max;
//! 3. the corner [−v, σ v e] of that constraint is where boundary control ends (|q̇| = u_max); beyond it
//!    the arc of v would cross the constraint with no admissible way to stay on it. The arc of −v that
//!    touches the constraint tangentially at the corner is a curved part of the set's boundary (B's arc
//!    into x_ch⁻ = [u_max, −φmax], R's arc out of x_ch = [u_max, φmax]). The input v is kept until the
//!    state reaches that arc; then −v follows it into the corner, where boundary control takes over.
//!
//! Step 1 alone is the time-optimal bang-bang control of paper 001 (cases r1, r2, b1: no state strictly
//! inside the set touches the constraint). Steps 2 and 3 are esg's reading of the paper's
//! "quasi-singular" subcases r3,2, r3,3, b2,2, b2,3 (bang-singular-bang, bang-singular-bang-bang,
//! bang-bang-singular-bang), which the paper describes only in words and pictures. Step 3 was found by
//! solving the linear program of the tests for such states: its optimum keeps v, then reaches the
//! constraint tangentially at the corner with −v (an earlier switch to −v, the first guess, was up to
//! 20 % slower). The tests compare the minimum times with the linear program in every case (400 random
//! states with `ESG_JOINT_LONG=1`: the program's minimum exceeds the law's by 0 to 0.94 grid steps).
//!
//! # The simulator
//!
//! Between events the input is constant (or the boundary control, under which q̇ changes linearly and φ
//! stays put), and the state follows the exact flow. The first event of an arc is found by bracketing the
//! change of the law's decision on a grid of t_s/32 and bisecting to machine precision; contacts with the
//! constraint exactly, on the monotone pieces of φ between its closed-form extrema. After a switch on S
//! the rest is known exactly (switching.rs): the chain lands on the next piece after exactly t_s, and the
//! last arc ends at the origin after δ/ω_d; arcs into the corner likewise. The simulator therefore never
//! steps through a switching instant.

use super::spiral::{Arc, Unit};
use super::switching::{bang_input, Chain, SwitchingCurve};
use super::ViscoElasticJoint;
use std::f64::consts::PI;

/// What a piece of an optimal trajectory does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ArcKind {
    /// u = ±u_max.
    Bang,
    /// The boundary control u_b = q̇ on |φ| = φmax (a quasi-singular arc of paper 001).
    Boundary,
}

/// One piece of an optimal trajectory, in physical units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Bang or boundary arc.
    pub kind: ArcKind,
    /// The input: ±u_max on a bang arc; on a boundary arc the input at its start (u = q̇(t) throughout).
    pub input: f64,
    /// The state [q̇, φ] at the start.
    pub start: [f64; 2],
    /// Duration in seconds.
    pub duration: f64,
}

/// A time-optimal trajectory: consecutive segments forward in time.
#[derive(Clone, Debug, PartialEq)]
pub struct OptimalTrajectory {
    /// The segments in time order.
    pub segments: Vec<Segment>,
    /// The total time in seconds (the minimum time).
    pub time: f64,
    /// The final state (the origin for braking, the target for reaching), by the exact flow.
    pub end: [f64; 2],
}

/// What the law does at a state (unit coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Action {
    /// Input ±1.
    Bang(f64),
    /// Boundary control on φ = side · e.
    Ride(f64),
    /// At the origin.
    Rest,
}

/// The feedback synthesis of one problem (see the module documentation).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Synthesis {
    unit: Unit,
    which: SwitchingCurve,
    chain: Chain,
    sigma: f64,
    /// Tolerances of "at rest" in q̇ (1e-10 of the speed scale 1 + e) and of "on the constraint" and "at
    /// rest" in φ (1e-10 of φmax = e), unit coordinates.
    tol_q: f64,
    tol_phi: f64,
}

/// Known remaining time of an arc started on a switching curve or on a corner arc.
#[derive(Clone, Copy, Debug)]
enum Mode {
    Generic,
    /// On piece `piece` of S at travelled angle `delta`; the next input is `v`.
    Chain {
        piece: usize,
        delta: f64,
        v: f64,
    },
    /// On the corner arc of input `v`, `time` before the corner.
    Corner {
        v: f64,
        time: f64,
    },
}

/// Most segments of one stored simulation (near the limit cycle of case r1 the number of switches grows
/// as log(distance)/log F₂; an undamped joint loses 2 u_max of speed per half period, so √e_SL = 10⁵
/// needs 5·10⁴ switches).
const MAX_SEGMENTS: usize = 20_000;

/// Most segments when only the minimum time is wanted (nothing is stored; about a microsecond each).
const MAX_SEGMENTS_TIME: usize = 2_000_000;

impl Synthesis {
    pub fn new(unit: Unit, which: SwitchingCurve) -> Self {
        let sigma = match which {
            SwitchingCurve::Braking => 1.0,
            SwitchingCurve::Reaching => -1.0,
        };
        Self { unit, which, chain: Chain::new(&unit, which), sigma, tol_q: 1e-10 * (1.0 + unit.e), tol_phi: 1e-10 * unit.e }
    }

    /// The corner arc of input w: the trajectory of w that touches the constraint tangentially at the
    /// corner [w, −σ w e] (φ' = σ(w − q̇) = 0 there), traced back from the corner to φ = 0 — a curved part of
    /// the boundary of B (σ = +1, the arc into x_ch⁻) or of R (σ = −1, the arc out of x_ch). Only for
    /// w = +1; w = −1 is its mirror image.
    fn corner_arc(&self) -> Arc {
        Arc::new(&self.unit, 1.0, [1.0, -self.sigma * self.unit.e], -self.sigma, PI / 2.0 - self.sigma * self.unit.k.atan())
    }

    /// (ln ρ/ρ_arc, travelled angle) of x relative to the corner arc of input w, if x is in its sector.
    fn corner_excess(&self, w: f64, x: [f64; 2]) -> Option<(f64, f64)> {
        let y = if w > 0.0 { x } else { [-x[0], -x[1]] };
        self.corner_arc().excess(&self.unit, y)
    }

    /// The law's decision at x.
    pub fn action(&self, x: [f64; 2]) -> Action {
        let e = self.unit.e;
        if x[0].abs() <= self.tol_q && x[1].abs() <= self.tol_phi {
            return Action::Rest;
        }
        let (v, _) = bang_input(&self.unit, &self.chain, self.which, x);
        if v == 0.0 {
            return Action::Rest;
        }
        let side = self.sigma * v;
        // Driving outward (synthesis-time φ' = σ(v − q̇) has the sign of `side`) while on the constraint.
        if side * x[1] >= e - self.tol_phi && v * x[0] < 1.0 {
            return Action::Ride(side);
        }
        // On the corner arc of −v (the boundary of the set): the arc of v would cross the constraint where
        // boundary control is impossible; follow the corner arc into the corner instead.
        if self.corner_excess(-v, x).is_some_and(|(ex, _)| ex >= -1e-9) && self.corner_allowed() {
            return Action::Bang(-v);
        }
        Action::Bang(v)
    }

    /// Whether the set has corners: always for B; for R only in cases r2, r3 (in r1 R stays off the
    /// constraint).
    fn corner_allowed(&self) -> bool {
        self.sigma > 0.0 || self.unit.e <= super::sqrt_esl_r12(self.unit.d)
    }

    /// The input of an action at x (unit coordinates).
    pub fn input(action: Action, x: [f64; 2]) -> f64 {
        match action {
            Action::Bang(v) => v,
            Action::Ride(_) => x[0].clamp(-1.0, 1.0),
            Action::Rest => 0.0,
        }
    }

    fn flow(&self, x: [f64; 2], v: f64, tau: f64) -> [f64; 2] {
        self.unit.flow(x, v, self.sigma * tau)
    }

    /// The first τ in (lo, t_max] at which the law's decision along `path` differs from `act`: grid of
    /// `steps` intervals, then bisection; returns the first τ with the new decision.
    fn first_change(&self, path: impl Fn(f64) -> [f64; 2], act: Action, lo: f64, t_max: f64, steps: usize) -> Option<f64> {
        self.first_change_to(path, act, lo, t_max, steps, 100)
    }

    /// [`Synthesis::first_change`] with at most `iterations` bisections.
    fn first_change_to(
        &self,
        path: impl Fn(f64) -> [f64; 2],
        act: Action,
        lo: f64,
        t_max: f64,
        steps: usize,
        iterations: usize,
    ) -> Option<f64> {
        let mut a = lo;
        for i in 1..=steps {
            let b = lo + (t_max - lo) * i as f64 / steps as f64;
            if self.action(path(b)) != act {
                let (mut l, mut h) = (a, b);
                for _ in 0..iterations {
                    let m = 0.5 * (l + h);
                    if m <= l || m >= h {
                        break;
                    }
                    if self.action(path(m)) == act {
                        l = m;
                    } else {
                        h = m;
                    }
                }
                return Some(h);
            }
            a = b;
        }
        None
    }

    /// The first τ in (0, t_max] at which the arc of input v from x reaches the band |φ| ≥ e − tol_phi from
    /// inside, exactly: φ along the arc is ρ e^{−Dτ} cos(α − ω_d τ) (spiral.rs), monotone between its
    /// extrema at ω_d τ = α − atan(k) − nπ, so each monotone piece is checked at its ends and bisected.
    fn first_constraint_hit(&self, x: [f64; 2], v: f64, t_max: f64) -> Option<f64> {
        let unit = &self.unit;
        let level = unit.e - self.tol_phi;
        let (_, alpha) = unit.polar(x, v);
        // Synthesis time runs the real flow in direction σ: the angle changes by −σ ω_d τ.
        let first = ((self.sigma * (alpha - unit.k.atan())).rem_euclid(PI)) / unit.wd;
        let step = PI / unit.wd;
        let g = |t: f64| self.flow(x, v, t)[1].abs() - level;
        let mut a = 0.0;
        let mut b = if first > 0.0 { first } else { step };
        loop {
            let b_clamped = b.min(t_max);
            if g(a) < 0.0 && g(b_clamped) >= 0.0 {
                let (mut l, mut h) = (a, b_clamped);
                for _ in 0..100 {
                    let m = 0.5 * (l + h);
                    if m <= l || m >= h {
                        break;
                    }
                    if g(m) >= 0.0 {
                        h = m;
                    } else {
                        l = m;
                    }
                }
                return Some(h);
            }
            if b >= t_max {
                return None;
            }
            a = b;
            b += step;
        }
    }

    /// The mode after arriving at x with the next action `next`: on a switching curve (the rest of the
    /// chain is known), on a corner arc (the time to the corner is known), or generic.
    fn classify(&self, x: [f64; 2], next: Action) -> Mode {
        if let Action::Bang(v) = next {
            let (bv, side) = bang_input(&self.unit, &self.chain, self.which, x);
            if let Some(s) = side {
                if s.excess.abs() < 1e-7 {
                    // On the curve the input is the one of its outer side.
                    let on = if s.excess < 0.0 { -bv } else { bv };
                    return Mode::Chain { piece: s.piece, delta: s.delta, v: on };
                }
            }
            if self.corner_allowed() {
                if let Some((ex, delta)) = self.corner_excess(v, x) {
                    if ex.abs() < 1e-7 {
                        return Mode::Corner { v, time: delta / self.unit.wd };
                    }
                }
            }
        }
        Mode::Generic
    }

    /// Runs the law from x0 (unit coordinates) in synthesis time until the origin: the segments
    /// (action, start, duration in unit time), or `None` if the law leaves the admissible set (x0 not in
    /// the set) or needs more than [`MAX_SEGMENTS`] segments.
    pub fn run(&self, x0: [f64; 2]) -> Option<Vec<(Action, [f64; 2], f64)>> {
        let mut out = Vec::new();
        self.run_into(x0, MAX_SEGMENTS, |seg| out.push(seg))?;
        Some(out)
    }

    /// The total synthesis time of [`Synthesis::run`], storing nothing (up to [`MAX_SEGMENTS_TIME`]).
    pub fn time(&self, x0: [f64; 2]) -> Option<f64> {
        let mut total = 0.0;
        self.run_into(x0, MAX_SEGMENTS_TIME, |seg| total += seg.2)?;
        Some(total)
    }

    /// [`Synthesis::run`] handing each segment to `sink`, at most `max_segments` of them.
    fn run_into(&self, x0: [f64; 2], max_segments: usize, mut sink: impl FnMut((Action, [f64; 2], f64))) -> Option<()> {
        let (unit, e, ts) = (&self.unit, self.unit.e, self.unit.ts);
        let mut x = x0;
        let mut mode = self.classify(x, self.action(x));
        let mut out = |seg: (Action, [f64; 2], f64)| sink(seg);
        for _ in 0..max_segments {
            let act = match mode {
                Mode::Chain { v, .. } | Mode::Corner { v, .. } => Action::Bang(v),
                Mode::Generic => self.action(x),
            };
            match act {
                Action::Rest => return Some(()),
                Action::Ride(side) => {
                    if x[0].abs() > 1.0 + 1e-9 {
                        return None;
                    }
                    x[1] = side * e;
                    // On the constraint q̇ changes at the rate σ · side · e (q̈ = ω² φ); riding ends where the
                    // law leaves the constraint, at the latest at |q̇| = 1.
                    let rate = self.sigma * side * e;
                    let t_end = ((rate.signum() - x[0]) / rate).max(0.0);
                    let start = x;
                    let path = |t: f64| [start[0] + rate * t, start[1]];
                    let t = self.first_change(path, act, 0.0, t_end, 64).unwrap_or(t_end);
                    out((act, start, t));
                    x = path(t);
                    x[1] = side * e;
                    let next = self.action(x);
                    mode = self.classify(x, next);
                }
                Action::Bang(v) => {
                    let start = x;
                    let path = |t: f64| self.flow(start, v, t);
                    let known = match mode {
                        Mode::Chain { piece, delta, .. } => Some(if piece <= 1 { delta / unit.wd } else { ts }),
                        Mode::Corner { time, .. } => Some(time),
                        Mode::Generic => None,
                    };
                    match known {
                        Some(t_known) => {
                            // Interrupted only by the constraint (the chain's higher pieces may exceed φmax); a
                            // corner arc touches it only at its end, tangentially.
                            let hit = match mode {
                                Mode::Chain { .. } => self.first_constraint_hit(start, v, t_known).filter(|&t| t < t_known * (1.0 - 1e-9)),
                                _ => None,
                            };
                            if let Some(h) = hit {
                                out((act, start, h));
                                x = path(h);
                                mode = Mode::Generic;
                                continue;
                            }
                            out((act, start, t_known));
                            x = path(t_known);
                            mode = match mode {
                                Mode::Chain { piece, delta, v } if piece > 1 => Mode::Chain { piece: piece - 1, delta, v: -v },
                                Mode::Chain { .. } => {
                                    x = [0.0, 0.0];
                                    Mode::Generic
                                }
                                _ => {
                                    x = [v, -self.sigma * v * e];
                                    Mode::Generic
                                }
                            };
                        }
                        None => {
                            // The law's first change, or the constraint if it comes first (a graze of the
                            // constraint can be shorter than the grid of the law's search).
                            let hit = self.first_constraint_hit(start, v, 4.0 * ts);
                            let t = match (self.first_change(path, act, 0.0, hit.unwrap_or(4.0 * ts), 128), hit) {
                                (Some(t), _) => t,
                                (None, Some(h)) => h,
                                (None, None) => return None,
                            };
                            out((act, start, t));
                            x = path(t);
                            let next = self.action(x);
                            mode = self.classify(x, next);
                        }
                    }
                }
            }
        }
        None
    }
}

impl ViscoElasticJoint {
    fn brake_synthesis(&self) -> Synthesis {
        Synthesis::new(self.unit, SwitchingCurve::Braking)
    }
    fn reach_synthesis(&self) -> Synthesis {
        Synthesis::new(self.unit, SwitchingCurve::Reaching)
    }

    /// The time-optimal braking input u at the state x = [q̇, φ] (see the module documentation): ±u_max by
    /// S_b, or the boundary control u_b = q̇ on |φ| = φmax, or 0 at rest. Allocation-free; a few
    /// microseconds at most. For a state outside B the value is still within [−u_max, u_max] but no
    /// input brakes it without violating |φ| ≤ φmax (check [`ViscoElasticJoint::is_brakable`]).
    pub fn braking_control(&self, x: [f64; 2]) -> f64 {
        let xu = self.to_unit(x);
        if !xu.iter().all(|v| v.is_finite()) {
            return 0.0;
        }
        Synthesis::input(self.brake_synthesis().action(xu), xu) * self.u_max()
    }

    /// The braking input to hold over a control step of `dt` seconds (sampled-data use, e.g. a 1 ms
    /// controller), allocation-free:
    ///
    /// 1. the step's average of the continuous law's input: if the law switches within the step (found
    ///    by following the exact flow to the step's end and, only then, bisecting for the switch), the
    ///    inputs before and after the switch are averaged by duration — holding the law's value at the
    ///    sample instead would chatter around the switching curve and brake slower;
    /// 2. if holding that input would end the step beyond |φ| = φmax (a bang arc meets the constraint
    ///    between samples), the input that ends it exactly on the constraint: the end deflection is affine
    ///    in the held input, φ(dt) = e₂ᵀ e^{A dt} (x − [u, 0]).
    ///
    /// 3. near rest, the two-step deadbeat input: when inputs v₀, v₁ within the limits bring the state
    ///    exactly to rest in two steps (x₂ = A_d² x + A_d b_d v₀ + b_d v₁ = 0, a 2×2 system), v₀. A
    ///    bang-bang input held over whole steps cannot stop exactly and would circle the origin.
    ///
    /// The result lies in [−u_max, u_max].
    pub fn braking_control_sampled(&self, x: [f64; 2], dt: f64) -> f64 {
        let xu = self.to_unit(x);
        if !(dt > 0.0 && dt.is_finite() && xu.iter().all(|v| v.is_finite())) {
            return self.braking_control(x);
        }
        let tau = dt * self.omega();
        // 3. Two-step deadbeat near rest.
        {
            let unit_flow = super::ExactFlow { omega: 1.0, damping_ratio: self.damping_ratio() };
            let (ad, bd) = unit_flow.zero_order_hold(tau);
            let mul = |m: [[f64; 2]; 2], y: [f64; 2]| [m[0][0] * y[0] + m[0][1] * y[1], m[1][0] * y[0] + m[1][1] * y[1]];
            let free = mul(ad, mul(ad, xu));
            let c0 = mul(ad, bd);
            // [c0 bd] [v0 v1]ᵀ = −free
            let det = c0[0] * bd[1] - c0[1] * bd[0];
            if det != 0.0 {
                let v0 = (-free[0] * bd[1] + free[1] * bd[0]) / det;
                let v1 = (-c0[0] * free[1] + c0[1] * free[0]) / det;
                // The intermediate state must respect |φ| ≤ φmax (the final one is rest).
                let mid = mul(ad, xu)[1] + bd[1] * v0;
                if v0.abs() <= 1.0 && v1.abs() <= 1.0 && mid.abs() <= self.sqrt_esl() {
                    return v0 * self.u_max();
                }
            }
        }
        let syn = self.brake_synthesis();
        let act = syn.action(xu);
        let v = match act {
            Action::Bang(v) => {
                let path = |t: f64| syn.flow(xu, v, t);
                if syn.action(path(tau)) == act {
                    v
                } else {
                    // 20 bisections: the switch to 1e-6 of the step, plenty for an average.
                    match syn.first_change_to(path, act, 0.0, tau, 1, 20) {
                        Some(t) => {
                            let after = Synthesis::input(syn.action(path(t)), path(t));
                            (v * t + after * (tau - t)) / tau
                        }
                        None => v,
                    }
                }
            }
            _ => Synthesis::input(act, xu),
        };
        let u = v * self.u_max();
        let m = self.flow().transition(dt);
        // φ(dt; u) = m₁₀ (q̇ − u) + m₁₁ φ.
        let end = m[1][0] * (x[0] - u) + m[1][1] * x[1];
        let limit = self.phi_max();
        if end.abs() <= limit || m[1][0] == 0.0 {
            return u.clamp(-self.u_max(), self.u_max());
        }
        let target = limit * end.signum();
        ((m[1][0] * x[0] + m[1][1] * x[1] - target) / m[1][0]).clamp(-self.u_max(), self.u_max())
    }

    /// The input with which the time-optimal trajectory from rest enters the state x (the reaching law
    /// evaluated backward in time from the target): ±u_max by S_r, or the boundary control on |φ| = φmax.
    pub fn reaching_control(&self, x: [f64; 2]) -> f64 {
        let xu = self.to_unit(x);
        if !xu.iter().all(|v| v.is_finite()) {
            return 0.0;
        }
        Synthesis::input(self.reach_synthesis().action(xu), xu) * self.u_max()
    }

    fn trajectory_from(&self, segs: &[(Action, [f64; 2], f64)], reverse: bool) -> OptimalTrajectory {
        let mut segments = Vec::with_capacity(segs.len());
        let w = self.omega();
        let mut x = if reverse { [0.0, 0.0] } else { segs.first().map_or([0.0, 0.0], |s| s.1) };
        let order: Box<dyn Iterator<Item = &(Action, [f64; 2], f64)>> =
            if reverse { Box::new(segs.iter().rev()) } else { Box::new(segs.iter()) };
        let mut time = 0.0;
        for &(act, synthesis_start, tau) in order {
            // Braking runs forward: its segment starts (snapped onto the constraint, the corner, the
            // origin) are the states. Reaching is re-integrated forward from the origin.
            let mut start = if reverse { x } else { synthesis_start };
            if let Action::Ride(side) = act {
                start[1] = side * self.unit.e;
            }
            let (kind, input) = match act {
                Action::Bang(v) => (ArcKind::Bang, v),
                _ => (ArcKind::Boundary, start[0].clamp(-1.0, 1.0)),
            };
            x = match act {
                Action::Ride(side) => [start[0] + side * self.unit.e * tau, start[1]],
                _ => self.unit.flow(start, input, tau),
            };
            segments.push(Segment { kind, input: input * self.u_max(), start: self.from_unit(start), duration: tau / w });
            time += tau / w;
        }
        OptimalTrajectory { segments, time, end: self.from_unit(x) }
    }

    /// Runs the braking law from x0 with the exact flow (see the module documentation): the time-optimal
    /// trajectory to rest, or `None` if x0 is not brakable (or needs more than 20 000 segments, e.g. an
    /// undamped joint with √e_SL ~ 10⁵, which loses only 2 u_max of speed per half period;
    /// [`ViscoElasticJoint::min_time_to_brake`] still answers there).
    pub fn simulate_braking(&self, x0: [f64; 2]) -> Option<OptimalTrajectory> {
        if !self.is_brakable(x0) {
            return None;
        }
        let segs = self.brake_synthesis().run(self.to_unit(x0))?;
        Some(self.trajectory_from(&segs, false))
    }

    /// The minimum time to brake x0 to rest in seconds, `None` if x0 is not brakable: the law run as in
    /// [`ViscoElasticJoint::simulate_braking`] without storing the trajectory (up to 2·10⁶ segments).
    pub fn min_time_to_brake(&self, x0: [f64; 2]) -> Option<f64> {
        if !self.is_brakable(x0) {
            return None;
        }
        self.brake_synthesis().time(self.to_unit(x0)).map(|t| t / self.omega())
    }

    /// The time-optimal trajectory from rest to x_d (the reaching law run backward from x_d, then
    /// reversed and re-integrated forward from the origin with the exact flow), or `None` if x_d is not
    /// reachable (or, in case r1, so close to the limit cycle that more than 20000 switches are needed).
    pub fn simulate_reaching(&self, x_d: [f64; 2]) -> Option<OptimalTrajectory> {
        if !self.is_reachable(x_d) {
            return None;
        }
        let segs = self.reach_synthesis().run(self.to_unit(x_d))?;
        Some(self.trajectory_from(&segs, true))
    }

    /// The minimum time to reach x_d from rest in seconds, `None` if x_d is not reachable (or, in case r1,
    /// needs more than 2·10⁶ switches so close to the limit cycle).
    pub fn min_time_to_reach(&self, x_d: [f64; 2]) -> Option<f64> {
        if !self.is_reachable(x_d) {
            return None;
        }
        self.reach_synthesis().time(self.to_unit(x_d)).map(|t| t / self.omega())
    }
}

/// The subregion of a state in the quasi-singular cases (paper 001 Figs. 5 and 8), by the structure of
/// its time-optimal trajectory.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Subregion {
    /// r3,1 / b2,1: bang-bang.
    First,
    /// r3,2: bang-singular-bang; b2,2: bang-singular-bang (a boundary arc with at most one bang arc after
    /// it when reaching, before it when braking).
    Second,
    /// r3,3: bang-singular-bang-bang; b2,3: bang-bang-singular-bang.
    Third,
}

impl Subregion {
    /// From the segments: `after` counts the bang arcs after the boundary arc (reaching), otherwise
    /// those before it (braking).
    fn of(segments: &[Segment], after: bool) -> Self {
        let Some(first) = segments.iter().position(|s| s.kind == ArcKind::Boundary) else {
            return Self::First;
        };
        let last = segments.iter().rposition(|s| s.kind == ArcKind::Boundary).unwrap_or(first);
        let bangs = |s: &[Segment]| s.iter().filter(|s| s.kind == ArcKind::Bang && s.duration > 0.0).count();
        let n = if after { bangs(&segments[last + 1..]) } else { bangs(&segments[..first]) };
        if n <= 1 {
            Self::Second
        } else {
            Self::Third
        }
    }
}

impl ViscoElasticJoint {
    /// In case r3, the subregion r3,1, r3,2 or r3,3 of a reachable state (paper 001 Fig. 5); `None` in the
    /// other cases or for a state that is not reachable.
    pub fn reaching_subregion(&self, x_d: [f64; 2]) -> Option<Subregion> {
        if self.reaching_case() != super::ReachingCase::R3 {
            return None;
        }
        self.simulate_reaching(x_d).map(|t| Subregion::of(&t.segments, true))
    }

    /// In case b2, the subregion b2,1, b2,2 or b2,3 of a brakable state (paper 001 Fig. 8); `None` in case
    /// b1 or for a state that is not brakable.
    pub fn braking_subregion(&self, x0: [f64; 2]) -> Option<Subregion> {
        if self.braking_case() != super::BrakingCase::B2 {
            return None;
        }
        self.simulate_braking(x0).map(|t| Subregion::of(&t.segments, false))
    }
}

impl OptimalTrajectory {
    /// The structure in the paper's words, e.g. "bang-singular-bang" (a boundary arc is "singular").
    pub fn structure(&self) -> String {
        let mut words: Vec<&str> = Vec::new();
        for s in &self.segments {
            let w = match s.kind {
                ArcKind::Bang => "bang",
                ArcKind::Boundary => "singular",
            };
            // Consecutive boundary arcs (split where the law was re-evaluated) are one arc.
            if words.last() == Some(&w) && w == "singular" {
                continue;
            }
            words.push(w);
        }
        words.join("-")
    }

    /// The state and input at `n` equally spaced instants from 0 to the total time, by the exact flow of
    /// each segment: (t, [q̇, φ], u).
    pub fn sample(&self, joint: &ViscoElasticJoint, n: usize) -> Vec<(f64, [f64; 2], f64)> {
        let n = n.max(2);
        let flow = joint.flow();
        let mut out = Vec::with_capacity(n);
        let mut seg = 0;
        let mut t0 = 0.0;
        for i in 0..n {
            let t = self.time * i as f64 / (n - 1) as f64;
            while seg + 1 < self.segments.len() && t > t0 + self.segments[seg].duration {
                t0 += self.segments[seg].duration;
                seg += 1;
            }
            match self.segments.get(seg) {
                None => out.push((t, self.end, 0.0)),
                Some(s) => {
                    let dt = (t - t0).clamp(0.0, s.duration);
                    match s.kind {
                        ArcKind::Bang => out.push((t, flow.state_at(s.start, s.input, dt), s.input)),
                        ArcKind::Boundary => {
                            let w2 = joint.omega() * joint.omega();
                            let qd = s.start[0] + w2 * s.start[1] * dt;
                            out.push((t, [qd, s.start[1]], qd));
                        }
                    }
                }
            }
        }
        out
    }
}
