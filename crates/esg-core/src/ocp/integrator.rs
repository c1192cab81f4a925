//! The reduced elastic-joint dynamics and the RK4 integrator of one shooting interval, with its
//! exact first and second derivatives.
//!
//! # Dynamics
//!
//! The motors are velocity sources (DESIGN.md §3; paper 000, Sec. IV): with the state
//! x = [θ, q, q̇] ∈ ℝ³ⁿ and the control w = θ̇ ∈ ℝⁿ,
//!
//! ```text
//!   ẋ = f(x, w) = [ w,  q̇,  M(q)⁻¹ (K(θ − q) + D(w − q̇) − C(q, q̇) q̇) ]
//! ```
//!
//! gravity-free like all of esg's dynamics; M⁻¹(…) is [`Workspace::forward_dynamics`] (composite
//! rigid body algorithm, recursive Newton–Euler and a Cholesky solve), generic over the scalar.
//!
//! # Integrator
//!
//! On interval k of N (scaled time τ ∈ [k/N, (k+1)/N], t = τ t_f) the control is constant and
//! the classical fourth-order Runge–Kutta method (Hairer, Nørsett & Wanner, *Solving Ordinary
//! Differential Equations I*, 2nd ed., §II.1, Table 1.2) takes S equal steps h = t_f / (N S):
//!
//! ```text
//!   k₁ = f(x, w),  k₂ = f(x + h/2 k₁, w),  k₃ = f(x + h/2 k₂, w),  k₄ = f(x + h k₃, w)
//!   x ← x + h/6 (k₁ + 2k₂ + 2k₃ + k₄)
//! ```
//!
//! The result is the map x_{k+1} = F(x_k, w_k, t_f). A second output s(x_k, w_k, t_f), for the
//! path constraint between nodes, holds the deflections φ = θ − q at the 2S − 1 interior check
//! points of the interval: the middle of every step, by cubic Hermite interpolation from the
//! step's end values and slopes φ̇ = w − q̇, φ(h/2) ≈ (φ₀ + φ₁)/2 + h(φ̇₀ − φ̇₁)/8 (Hairer et al.,
//! §II.6, dense output), and the ends of steps 1 … S − 1. Between check points h/2 apart the
//! deflection overshoots its largest check value by about (ωh/2)²/8 relative (ω the spring's
//! natural frequency): 0.2 % at ωh = 0.25.
//!
//! # Sensitivities
//!
//! The derivatives are those of the discrete map F (not of the exact flow), which is what the
//! Newton-type SQP needs ("internal numerical differentiation", Bock 1981), all exact to rounding:
//! - [`ElasticDynamics::sensitivities`], the SQP's: the chain rule through the RK4 stages (the
//!   discrete variational equations), with each stage's Jacobian of f from one value pass and f64
//!   tangent passes of Newton–Euler (`dynamics/rnea_derivatives.rs`);
//! - [`ElasticDynamics::sensitivities_forward_mode`], its reference: forward-mode automatic
//!   differentiation through the whole interval, the same arithmetic run on the dual numbers of
//!   [`num_dual`], one pass per input direction (m = 4n + 1 inputs: x, w, t_f);
//! - second derivatives contracted with weights (the multipliers): hyper-dual numbers (Fike &
//!   Alonso, *The development of hyper-dual numbers for exact second-derivative calculations*, AIAA
//!   2011-886), one pass per pair i ≤ j in [`ElasticDynamics::weighted_hessian`] (the reference),
//!   and only where a block can be nonzero, on kinematics from `crate::workspace`'s joint tangents,
//!   in [`ElasticDynamics::weighted_euler_hessian`] (the SQP's default model) and
//!   [`ElasticDynamics::weighted_rk4_hessian`].

use std::sync::Arc;

use nalgebra::{DMatrix, DVector, RealField};
use num_dual::{Dual64, HyperDual64};

use crate::error::{ensure_finite, ensure_len, Result};
use crate::robot::Robot;
use crate::workspace::Workspace;

/// The elastic-joint dynamics f(x, w) of the [module documentation](self) for one robot and its
/// springs, with the RK4 interval map and its derivatives. Owns its workspaces (f64, dual and
/// hyper-dual), hence the `&mut self` of the evaluations.
#[derive(Clone, Debug)]
pub struct ElasticDynamics {
    robot: Arc<Robot>,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    ws: Workspace<f64>,
    ws_dual: Workspace<Dual64>,
    ws_hyper: Workspace<HyperDual64>,
    scratch: StageScratch,
}

/// The temporaries of one stage Jacobian (`stage_jacobian`), kept between calls.
#[derive(Clone, Debug)]
struct StageScratch {
    /// The value pass of Newton–Euler and its tangents.
    newton_euler: crate::dynamics::rnea_derivatives::RneaDerivatives,
    /// ∂ID/∂q and ∂ID/∂q̇ (n × n each).
    d_q: DMatrix<f64>,
    d_qd: DMatrix<f64>,
    /// M⁻¹ (n × n).
    inverse: DMatrix<f64>,
    /// The right-hand sides of the q̈ rows' q and q̇ columns (n × 2n).
    rhs: DMatrix<f64>,
    column: nalgebra::DVector<f64>,
}

impl StageScratch {
    fn new(n: usize) -> Self {
        Self {
            newton_euler: crate::dynamics::rnea_derivatives::RneaDerivatives::new(n),
            d_q: DMatrix::zeros(n, n),
            d_qd: DMatrix::zeros(n, n),
            inverse: DMatrix::zeros(n, n),
            rhs: DMatrix::zeros(n, 2 * n),
            column: nalgebra::DVector::zeros(n),
        }
    }
}

/// dk = J_f · E for a stage (J_f 3n × 4n, E 4n × m, dk 3n × m), written in place and using the
/// structure of J_f: its θ̇ rows pick the w rows of E (θ̇ = w) and its q rows the q̇ rows of E, so
/// only the q̈ rows are a product.
fn stage_product(jf: &DMatrix<f64>, ext: &DMatrix<f64>, n: usize, dk: &mut DMatrix<f64>) {
    dk.rows_mut(0, n).copy_from(&ext.rows(3 * n, n));
    dk.rows_mut(n, n).copy_from(&ext.rows(2 * n, n));
    dk.rows_mut(2 * n, n).gemm(1.0, &jf.rows(2 * n, n), ext, 0.0);
}

/// F(x, w, t_f) of one interval and its first derivatives, the columns ordered as the inputs
/// z = [x (3n), w (n), t_f (1)].
#[derive(Clone, Debug, PartialEq)]
pub struct IntervalSensitivities {
    /// The state at the end of the interval, F (3n).
    pub end: Vec<f64>,
    /// ∂F/∂z (3n × (4n + 1)).
    pub d_end: DMatrix<f64>,
    /// The deflections θ − q at the interior check points: for each step its middle (Hermite), then
    /// its end except for the last step ((2S − 1) n).
    pub sub: Vec<f64>,
    /// ∂s/∂z ((2S − 1) n × (4n + 1)).
    pub d_sub: DMatrix<f64>,
}

impl ElasticDynamics {
    /// The dynamics of `robot` with spring stiffness K and joint damping D (one value per joint;
    /// finite, non-negative: not checked for sign here, [`crate::ocp::OcpProblem`] does).
    pub fn new(robot: Arc<Robot>, stiffness: &[f64], damping: &[f64]) -> Result<Self> {
        let n = robot.dof();
        ensure_len("stiffness", stiffness, n)?;
        ensure_len("joint damping", damping, n)?;
        ensure_finite("stiffness", stiffness)?;
        ensure_finite("joint damping", damping)?;
        Ok(Self {
            ws: Workspace::new(&robot),
            ws_dual: Workspace::new(&robot),
            ws_hyper: Workspace::new(&robot),
            scratch: StageScratch::new(n),
            robot,
            stiffness: stiffness.to_vec(),
            damping: damping.to_vec(),
        })
    }

    /// Number of joints n.
    pub fn dof(&self) -> usize {
        self.stiffness.len()
    }

    /// The modal inertias mᵢ of M(q) q̈ = K (θ − q) at the configuration `q`: QᵀKQ = I,
    /// QᵀM(q)Q = diag(mᵢ) ([`crate::control::Decoupling`], paper 001 (31)); mode i vibrates at
    /// ωᵢ = 1 / √mᵢ.
    pub fn modal_inertias(&self, q: &[f64]) -> Result<Vec<f64>> {
        let mass = self.robot.mass_matrix(q)?;
        let mut modes = crate::control::Decoupling::new(self.dof());
        modes.compute(&mass, &self.stiffness)?;
        Ok(modes.modal_inertia().to_vec())
    }

    /// The period 2π √m_min (s) of the fastest vibration mode at the configuration `q`
    /// ([`ElasticDynamics::modal_inertias`]).
    pub fn fastest_period(&self, q: &[f64]) -> Result<f64> {
        let m_min = self.modal_inertias(q)?.into_iter().fold(f64::INFINITY, f64::min);
        Ok(2.0 * std::f64::consts::PI * m_min.sqrt())
    }

    /// ẋ = f(x, w) (3n) at a state x (3n) and control w (n).
    pub fn rhs(&mut self, x: &[f64], w: &[f64]) -> Result<Vec<f64>> {
        self.check(x, w, 1.0)?;
        let mut out = vec![0.0; x.len()];
        rhs(&self.robot, &self.stiffness, &self.damping, &mut self.ws, x, w, &mut out)?;
        Ok(out)
    }

    /// One interval of `substeps` RK4 steps of length h = t_f / (`intervals` · `substeps`): the end
    /// state F and the interior deflections s (see [`IntervalSensitivities`]).
    pub fn interval(&mut self, x: &[f64], w: &[f64], tf: f64, intervals: usize, substeps: usize) -> Result<(Vec<f64>, Vec<f64>)> {
        self.check(x, w, tf)?;
        let n = self.dof();
        let mut end = vec![0.0; 3 * n];
        let mut sub = vec![0.0; (2 * substeps - 1) * n];
        let h = tf / (intervals * substeps) as f64;
        rk4_interval(&self.robot, &self.stiffness, &self.damping, &mut self.ws, x, w, h, substeps, &mut end, &mut sub)?;
        Ok((end, sub))
    }

    /// [`ElasticDynamics::interval`] with its first derivatives by forward-mode dual numbers
    /// through the whole interval (4n + 1 passes): the reference for
    /// [`ElasticDynamics::sensitivities`], which gives the same numbers about 6× as fast on the 3R
    /// (`tests/ocp_integrator.rs::timing_per_interval`, release: 39 against 250 µs for 4 RK4 steps).
    pub fn sensitivities_forward_mode(
        &mut self,
        x: &[f64],
        w: &[f64],
        tf: f64,
        intervals: usize,
        substeps: usize,
    ) -> Result<IntervalSensitivities> {
        self.check(x, w, tf)?;
        let n = self.dof();
        let m = 4 * n + 1;
        let ns = (2 * substeps - 1) * n;
        let scale = 1.0 / (intervals * substeps) as f64;
        let mut out = IntervalSensitivities {
            end: vec![0.0; 3 * n],
            d_end: DMatrix::zeros(3 * n, m),
            sub: vec![0.0; ns],
            d_sub: DMatrix::zeros(ns, m),
        };
        let inputs: Vec<f64> = x.iter().chain(w).copied().chain(std::iter::once(tf)).collect();
        let mut z = vec![Dual64::from_re(0.0); m];
        let mut end = vec![Dual64::from_re(0.0); 3 * n];
        let mut sub = vec![Dual64::from_re(0.0); ns];
        for j in 0..m {
            for (i, zi) in z.iter_mut().enumerate() {
                *zi = if i == j { Dual64::from_re(inputs[i]).derivative() } else { Dual64::from_re(inputs[i]) };
            }
            let h = z[m - 1] * scale;
            rk4_interval(
                &self.robot,
                &self.stiffness,
                &self.damping,
                &mut self.ws_dual,
                &z[..3 * n],
                &z[3 * n..4 * n],
                h,
                substeps,
                &mut end,
                &mut sub,
            )?;
            for (a, e) in end.iter().enumerate() {
                out.d_end[(a, j)] = e.eps;
            }
            for (b, s) in sub.iter().enumerate() {
                out.d_sub[(b, j)] = s.eps;
            }
        }
        for (o, e) in out.end.iter_mut().zip(&end) {
            *o = e.re;
        }
        for (o, s) in out.sub.iter_mut().zip(&sub) {
            *o = s.re;
        }
        Ok(out)
    }

    /// [`ElasticDynamics::interval`] with its first derivatives ∂F/∂z, ∂s/∂z, by the chain rule
    /// through the RK4 stages (the discrete variational equations; Hairer et al., §II.6 — the
    /// exact derivative of the discrete map, as forward mode gives it). With P = ∂x/∂z at the start
    /// of a step (P = [I 0 0] at the start of the interval), dh/dz = e_{t_f}ᵀ / (N S) and
    /// J_f = [∂f/∂x ∂f/∂w] at each stage point y_s:
    ///
    /// ```text
    ///   dy₁ = P,  dy₂ = P + h/2 dk₁ + k₁/2 dh,  dy₃ = P + h/2 dk₂ + k₂/2 dh,  dy₄ = P + h dk₃ + k₃ dh
    ///   dk_s = J_f(y_s) [dy_s; dw/dz]
    ///   P ← P + h/6 (dk₁ + 2dk₂ + 2dk₃ + dk₄) + (k₁ + 2k₂ + 2k₃ + k₄)/6 dh
    /// ```
    ///
    /// J_f: θ̇ = w and the q rows are constant; for a = q̈, ∂a/∂θ = M⁻¹K and ∂a/∂w = M⁻¹D from M⁻¹
    /// (n Cholesky solves), ∂a/∂q and ∂a/∂q̇ from one value pass and 2n f64 tangent passes of
    /// Newton–Euler (see `stage_jacobian`), where [`ElasticDynamics::sensitivities_forward_mode`]
    /// runs the whole interval 4n + 1 times on dual numbers.
    pub fn sensitivities(&mut self, x: &[f64], w: &[f64], tf: f64, intervals: usize, substeps: usize) -> Result<IntervalSensitivities> {
        self.check(x, w, tf)?;
        let n = self.dof();
        let dim = 3 * n;
        let m = 4 * n + 1;
        let ns = (2 * substeps - 1) * n;
        let h = tf / (intervals * substeps) as f64;
        let dh = 1.0 / (intervals * substeps) as f64;
        let mut state = DVector::from_column_slice(x);
        let mut p = DMatrix::zeros(dim, m);
        for a in 0..dim {
            p[(a, a)] = 1.0;
        }
        let mut d_sub = DMatrix::zeros(ns, m);
        let mut sub = vec![0.0; ns];
        let mut jf = DMatrix::zeros(dim, 4 * n);
        let mut ks: Vec<DVector<f64>> = vec![DVector::zeros(dim); 4];
        let mut dks: Vec<DMatrix<f64>> = vec![DMatrix::zeros(dim, m); 4];
        let mut y = DVector::zeros(dim);
        let (mut previous, mut p_previous) = (state.clone(), p.clone());
        // [dy; dw/dz]: the stage point's derivative in the top rows, the constant dw/dz below.
        let mut ext = DMatrix::zeros(4 * n, m);
        for i in 0..n {
            ext[(3 * n + i, 3 * n + i)] = 1.0;
        }
        for step in 0..substeps {
            previous.copy_from(&state);
            p_previous.copy_from(&p);
            for s in 0..4 {
                let (c, k_prev) = match s {
                    0 => (0.0, None),
                    1 | 2 => (0.5, Some(s - 1)),
                    _ => (1.0, Some(2)),
                };
                y.copy_from(&state);
                let mut dy = ext.rows_mut(0, dim);
                dy.copy_from(&p);
                if let Some(r) = k_prev {
                    y.axpy(c * h, &ks[r], 1.0);
                    dy.zip_apply(&dks[r], |d, k| *d += c * h * k);
                    dy.column_mut(m - 1).axpy(c * dh, &ks[r], 1.0);
                }
                self.stage_jacobian(y.as_slice(), w, &mut jf, ks[s].as_mut_slice())?;
                stage_product(&jf, &ext, n, &mut dks[s]);
            }
            let k_sum = &ks[0] + 2.0 * &ks[1] + 2.0 * &ks[2] + &ks[3];
            state.axpy(h / 6.0, &k_sum, 1.0);
            for (dk, weight) in dks.iter().zip([h / 6.0, h / 3.0, h / 3.0, h / 6.0]) {
                p.zip_apply(dk, |d, k| *d += weight * k);
            }
            p.column_mut(m - 1).axpy(dh / 6.0, &k_sum, 1.0);
            // Interior check points: the Hermite midpoint and the step end (see rk4_interval). The
            // rates' derivatives are dw/dz − dq̇/dz; dw/dz cancels in their difference.
            for i in 0..n {
                let (phi0, phi1) = (previous[i] - previous[n + i], state[i] - state[n + i]);
                let (rate0, rate1) = (w[i] - previous[2 * n + i], w[i] - state[2 * n + i]);
                let row = 2 * step * n + i;
                sub[row] = 0.5 * (phi0 + phi1) + 0.125 * h * (rate0 - rate1);
                for j in 0..m {
                    let dphi0 = p_previous[(i, j)] - p_previous[(n + i, j)];
                    let dphi1 = p[(i, j)] - p[(n + i, j)];
                    d_sub[(row, j)] = 0.5 * (dphi0 + dphi1) + 0.125 * h * (p[(2 * n + i, j)] - p_previous[(2 * n + i, j)]);
                }
                d_sub[(row, m - 1)] += 0.125 * dh * (rate0 - rate1);
                if step + 1 < substeps {
                    let row = (2 * step + 1) * n + i;
                    sub[row] = phi1;
                    for j in 0..m {
                        d_sub[(row, j)] = p[(i, j)] - p[(n + i, j)];
                    }
                }
            }
        }
        Ok(IntervalSensitivities { end: state.as_slice().to_vec(), d_end: p, sub, d_sub })
    }

    /// f(y, w) and J_f = [∂f/∂x ∂f/∂w] (3n × 4n) at one stage point.
    ///
    /// The θ̇ and q̇ rows are constant. For a = q̈ = M(q)⁻¹(τ − C(q, q̇)q̇), τ = K(θ − q) + D(w − q̇):
    /// - ∂a/∂θ = M⁻¹K and ∂a/∂w = M⁻¹D, with M⁻¹ from n Cholesky solves; the q and q̇ columns
    ///   below are M⁻¹ times their right-hand sides, in one matrix product;
    /// - ∂a/∂q_k = M⁻¹(−K_k e_k − ∂ID/∂q_k), the q_k-derivative of M a + C q̇ = τ, and
    ///   ∂a/∂q̇ⱼ = M⁻¹(−Dⱼeⱼ − ∂ID/∂q̇ⱼ), with the inverse dynamics ID(q, q̇, a) = M(q)a + C(q, q̇)q̇
    ///   differentiated at a held fixed: one value pass of Newton–Euler and one f64 tangent pass
    ///   per column ([`crate::dynamics::rnea_derivatives`]: along q_k the bodies beyond joint k move
    ///   rigidly with its twist), no dual numbers.
    ///
    /// Writes f into `f`; the temporaries are the dynamics' own scratch (no allocation here).
    fn stage_jacobian(&mut self, y: &[f64], w: &[f64], jf: &mut DMatrix<f64>, f: &mut [f64]) -> Result<()> {
        let n = self.dof();
        rhs(&self.robot, &self.stiffness, &self.damping, &mut self.ws, y, w, f)?;
        jf.fill(0.0);
        for i in 0..n {
            jf[(i, 3 * n + i)] = 1.0;
            jf[(n + i, 2 * n + i)] = 1.0;
        }
        let scratch = &mut self.scratch;
        let Some(cholesky) = self.ws.cholesky_factor() else {
            return Err(crate::Error::Internal { what: "the stage's mass matrix was not factorized".to_owned() });
        };
        // M⁻¹ from the Cholesky factor of the f64 evaluation, a column per solve; M⁻¹K and M⁻¹D are
        // its columns scaled. The q and q̇ columns below are M⁻¹ times right-hand sides gathered in
        // `scratch.rhs`: one product at the end instead of 2n more triangular solves.
        let e = &mut scratch.column;
        for i in 0..n {
            e.fill(0.0);
            e[i] = 1.0;
            crate::dynamics::cholesky::cholesky_solve_in_place(cholesky, e);
            scratch.inverse.set_column(i, e);
            for r in 0..n {
                jf[(2 * n + r, i)] = self.stiffness[i] * e[r];
                jf[(2 * n + r, 3 * n + i)] = self.damping[i] * e[r];
            }
        }
        // ∂ID/∂q and ∂ID/∂q̇ at q̈ held fixed, ID(q, q̇, a) = M(q)a + c(q, q̇): the tangent passes of
        // Newton–Euler at the kinematics of the evaluation above (`dynamics::rnea_derivatives`).
        // The q_k-derivative of M q̈ + c = τ gives ∂q̈/∂q_k = M⁻¹(−K_k e_k − ∂ID/∂q_k), the
        // q̇ⱼ-derivative ∂q̈/∂q̇ⱼ = M⁻¹(−Dⱼeⱼ − ∂ID/∂q̇ⱼ) (∂(Mq̈)/∂q̇ = 0).
        self.ws.inverse_dynamics_derivatives(&mut scratch.newton_euler, &y[2 * n..], &f[2 * n..], &mut scratch.d_q, &mut scratch.d_qd)?;
        let rhs = &mut scratch.rhs;
        for c in 0..n {
            for r in 0..n {
                rhs[(r, c)] = -scratch.d_q[(r, c)];
                rhs[(r, n + c)] = -scratch.d_qd[(r, c)];
            }
            rhs[(c, c)] -= self.stiffness[c];
            rhs[(c, n + c)] -= self.damping[c];
        }
        // The q̈ rows' q and q̇ columns (adjacent in J_f): M⁻¹ [R_q R_q̇].
        jf.view_mut((2 * n, n), (n, 2 * n)).gemm(1.0, &scratch.inverse, rhs, 0.0);
        Ok(())
    }

    /// The Hessian (m × m, m = 4n + 1, full symmetric) with respect to z = [x, w, t_f] of the
    /// weighted sum Σₐ αₐ Fₐ(z) + Σ_b β_b s_b(z), by hyper-dual numbers (m(m + 1)/2 passes).
    #[allow(clippy::too_many_arguments)]
    pub fn weighted_hessian(
        &mut self,
        x: &[f64],
        w: &[f64],
        tf: f64,
        intervals: usize,
        substeps: usize,
        end_weights: &[f64],
        sub_weights: &[f64],
    ) -> Result<DMatrix<f64>> {
        self.check(x, w, tf)?;
        let n = self.dof();
        let m = 4 * n + 1;
        let ns = (2 * substeps - 1) * n;
        ensure_len("end-state weights", end_weights, 3 * n)?;
        ensure_len("sub-step weights", sub_weights, ns)?;
        let scale = 1.0 / (intervals * substeps) as f64;
        let inputs: Vec<f64> = x.iter().chain(w).copied().chain(std::iter::once(tf)).collect();
        let mut z = vec![HyperDual64::from_re(0.0); m];
        let mut end = vec![HyperDual64::from_re(0.0); 3 * n];
        let mut sub = vec![HyperDual64::from_re(0.0); ns];
        let mut hessian = DMatrix::zeros(m, m);
        for i in 0..m {
            for j in i..m {
                for (k, zk) in z.iter_mut().enumerate() {
                    let mut v = HyperDual64::from_re(inputs[k]);
                    if k == i {
                        v = v.derivative1();
                    }
                    if k == j {
                        v = v.derivative2();
                    }
                    *zk = v;
                }
                let h = z[m - 1] * scale;
                rk4_interval(
                    &self.robot,
                    &self.stiffness,
                    &self.damping,
                    &mut self.ws_hyper,
                    &z[..3 * n],
                    &z[3 * n..4 * n],
                    h,
                    substeps,
                    &mut end,
                    &mut sub,
                )?;
                let value: f64 = end.iter().zip(end_weights).map(|(e, a)| a * e.eps1eps2).sum::<f64>()
                    + sub.iter().zip(sub_weights).map(|(s, b)| b * s.eps1eps2).sum::<f64>();
                hessian[(i, j)] = value;
                hessian[(j, i)] = value;
            }
        }
        Ok(hessian)
    }

    /// [`ElasticDynamics::weighted_hessian`] for one RK4 step per interval and no sub-step weights —
    /// the Hessian (m × m) of αᵀΦ(z), Φ the RK4 step of length h = t_f/N — by the second-order
    /// adjoint of the step instead of one hyper-dual pass of the whole step per pair of variables.
    ///
    /// With the stages y₁ = x, y_{s+1} = x + c_{s+1} h k_s (c = ½, ½, 1), k_s = f(y_s, w),
    /// Φ = x + (h/6) Σ b_s k_s (b = 1, 2, 2, 1), the only nonlinear operations are the four f
    /// evaluations and the four products h·k_s. Their adjoints, from the last stage back,
    ///
    /// ```text
    ///   μ_s = (b_s/6) α + c_{s+1} ȳ_{s+1}   (μ₄ = α/6),   ν_s = h μ_s,   ȳ_s = (∂f/∂y)(y_s)ᵀ ν_s,
    /// ```
    ///
    /// give (Griewank & Walther, *Evaluating Derivatives*, 2nd ed., SIAM 2008, §5.4)
    ///
    /// ```text
    ///   ∇²(αᵀΦ) = Σ_s E_sᵀ ∇²_{(y,w)}(ν_sᵀ f)(y_s, w) E_s + (1/N) Σ_s (e_T μ_sᵀ dk_s + dk_sᵀ μ_s e_Tᵀ),
    /// ```
    ///
    /// E_s = ∂(y_s, w)/∂z and dk_s = ∂k_s/∂z the first-order sensitivities of the stages (as in
    /// [`ElasticDynamics::sensitivities`]), and ∇²(ν_sᵀ f) the structured Hessian of the right-hand
    /// side of [`ElasticDynamics::weighted_euler_hessian`]: 4 n(2n + 1) hyper-dual and 4n dual passes
    /// of f where the pass per pair costs 2 (4n + 1)(2n + 1) passes of the whole step — 3.8× fewer
    /// right-hand sides for n = 3, 3.9× for n = 7.
    pub fn weighted_rk4_hessian(&mut self, x: &[f64], w: &[f64], tf: f64, intervals: usize, end_weights: &[f64]) -> Result<DMatrix<f64>> {
        self.check(x, w, tf)?;
        let n = self.dof();
        let (dim, m) = (3 * n, 4 * n + 1);
        ensure_len("end-state weights", end_weights, dim)?;
        let dh = 1.0 / intervals as f64;
        let h = tf * dh;
        let alpha = nalgebra::DVector::from_column_slice(end_weights);
        // Forward: the stages, their Jacobians J_f = ∂f/∂(y, w) and the sensitivities E_s, dk_s.
        let mut jfs: Vec<DMatrix<f64>> = Vec::with_capacity(4);
        let mut exts: Vec<DMatrix<f64>> = Vec::with_capacity(4);
        let mut dks: Vec<DMatrix<f64>> = Vec::with_capacity(4);
        let mut ys: Vec<Vec<f64>> = Vec::with_capacity(4);
        let mut ks: Vec<Vec<f64>> = Vec::with_capacity(4);
        for s in 0..4 {
            let c = [0.0, 0.5, 0.5, 1.0][s];
            let mut y = x.to_vec();
            let mut ext = DMatrix::zeros(4 * n, m);
            for a in 0..dim {
                ext[(a, a)] = 1.0;
            }
            for i in 0..n {
                ext[(dim + i, dim + i)] = 1.0;
            }
            if s > 0 {
                let (k, dk) = (&ks[s - 1], &dks[s - 1]);
                for a in 0..dim {
                    y[a] += c * h * k[a];
                    for j in 0..m {
                        ext[(a, j)] += c * h * dk[(a, j)];
                    }
                    ext[(a, m - 1)] += c * k[a] * dh;
                }
            }
            let mut jf = DMatrix::zeros(dim, 4 * n);
            let mut k = vec![0.0; dim];
            self.stage_jacobian(&y, w, &mut jf, &mut k)?;
            dks.push(&jf * &ext);
            jfs.push(jf);
            exts.push(ext);
            ys.push(y);
            ks.push(k);
        }
        // Backward: the adjoints μ_s of the products h·k_s (ν_s = h μ_s of the f evaluations).
        let b = [1.0, 2.0, 2.0, 1.0];
        let c_next = [0.5, 0.5, 1.0, 0.0];
        let mut mus = vec![nalgebra::DVector::zeros(dim); 4];
        let mut y_bar_next = nalgebra::DVector::zeros(dim);
        for s in (0..4).rev() {
            let mu = &alpha * (b[s] / 6.0) + &y_bar_next * c_next[s];
            let nu = &mu * h;
            y_bar_next = jfs[s].columns(0, dim).tr_mul(&nu);
            mus[s] = mu;
        }
        // ∇²(αᵀΦ).
        let mut hessian = DMatrix::zeros(m, m);
        for s in 0..4 {
            let nu: Vec<f64> = mus[s].iter().map(|v| v * h).collect();
            // ∇²_{(y,w)}(νᵀf): the (x, w) block of the Euler-model Hessian with t_f/N = 1.
            let full = self.weighted_euler_hessian(&ys[s][..], w, 1.0, 1, &nu)?;
            let f_hessian = full.view((0, 0), (4 * n, 4 * n));
            let ext = &exts[s];
            hessian += ext.transpose() * (f_hessian * ext);
            let row = dks[s].tr_mul(&mus[s]) * dh;
            for j in 0..m {
                hessian[(m - 1, j)] += row[j];
                hessian[(j, m - 1)] += row[j];
            }
        }
        Ok((&hessian + hessian.transpose()) * 0.5)
    }

    /// The Hessian (m × m) with respect to z = [x, w, t_f] of Σₐ αₐ F^E_a(z) for the explicit-Euler
    /// model of the interval, F^E = x + (t_f / N) f(x, w): a cheap model of the curvature of the
    /// RK4 map (one right-hand side per pass instead of 4S).
    ///
    /// With αᵀf = α_θᵀw + α_qᵀq̇ + g, g = α_q̇ᵀq̈, q̈ = M(q)⁻¹(τ − c(q, q̇)), c(q, q̇) = C(q, q̇)q̇,
    /// τ = K(θ − q) + D(w − q̇) linear in (θ, q, q̇, w), and λ = M(q)⁻¹α_q̇ (so g = λᵀ(τ − c)), only
    /// these entries can be nonzero:
    /// - (q, q): (t_f/N) ∂²g/∂qᵢ∂qⱼ, one hyper-dual pass of q̈ per pair, n(n + 1)/2 passes (the
    ///   mass matrix, its Cholesky factor and Newton–Euler in hyper-dual numbers, on the kinematics
    ///   that the f64 ones give by `crate::workspace`'s joint tangents, without hyper-dual
    ///   trigonometry).
    /// - (q̇, q̇): c is a quadratic form in q̇, c(q, v) = Γ_q(v, v) with Γ_q symmetric bilinear, so
    ///   ∂²g/∂q̇ᵢ∂q̇ⱼ = −λᵀ∂²c/∂vᵢ∂vⱼ = −Pᵢⱼ, constant in q̇, with the polarization
    ///   Pᵢⱼ = λᵀ(c(eᵢ + eⱼ) − c(eᵢ) − c(eⱼ)) (i ≠ j), Pᵢᵢ = 2λᵀc(eᵢ): n(n + 1)/2 f64 Newton–Euler
    ///   passes at the node's kinematics, exact up to rounding.
    /// - (q, q̇): ∂g/∂q̇ⱼ = −Dⱼλⱼ − λᵀ∂c/∂vⱼ(q, q̇), and ∂c/∂vⱼ = (c(q̇ + s eⱼ) − c(q̇ − s eⱼ)) / 2s
    ///   exactly (a quadratic's central difference; s = max(1, ‖q̇‖∞) keeps the rounding at a few ε):
    ///   its derivative in q_k from one dual-number pass of M and λ per q_k (the dual kinematics
    ///   from the joint tangents as well) and 2n
    ///   dual Newton–Euler passes at that kinematics (no mass matrix), n passes for the block.
    /// - (θⱼ, q_k) and (wⱼ, q_k): ∂g/∂θⱼ = Kⱼλⱼ and ∂g/∂wⱼ = Dⱼλⱼ, so the entries are
    ///   (t_f/N) Kⱼ ∂λⱼ/∂q_k and (t_f/N) Dⱼ ∂λⱼ/∂q_k, from the same dual passes of λ.
    /// - (θ, θ), (θ, w), (w, w), (θ, q̇), (w, q̇): zero (q̈ is linear in τ, whose coefficient M⁻¹
    ///   depends on q alone).
    /// - (t_f, zᵢ) = (1/N) αᵀ∂f/∂zᵢ, a first derivative: from the hyper-dual passes' ε parts for q,
    ///   (α_q,ⱼ − Dⱼλⱼ − Σᵢ Pᵢⱼ q̇ᵢ) / N for q̇ⱼ, Kⱼλⱼ / N for θⱼ, (α_θⱼ + Dⱼλⱼ) / N for wⱼ;
    ///   (t_f, t_f) = 0.
    ///
    /// For n = 7: 28 hyper-dual passes of q̈, 7 dual passes of M, 98 dual and 28
    /// f64 Newton–Euler passes, where one hyper-dual pass per pair of the m = 29 inputs would be 435
    /// (the reference of this module's tests).
    pub fn weighted_euler_hessian(&mut self, x: &[f64], w: &[f64], tf: f64, intervals: usize, end_weights: &[f64]) -> Result<DMatrix<f64>> {
        self.check(x, w, tf)?;
        let n = self.dof();
        let m = 4 * n + 1;
        ensure_len("end-state weights", end_weights, 3 * n)?;
        let scale = 1.0 / intervals as f64;
        let step = tf * scale;
        let (theta, q, qd) = (&x[..n], &x[n..2 * n], &x[2 * n..3 * n]);
        let alpha_qd = &end_weights[2 * n..];
        let mut hessian = DMatrix::zeros(m, m);
        // The node's kinematics and M(q) in f64, from which the dual and hyper-dual kinematics below
        // follow by the rigid motion of the bodies beyond a joint (`crate::workspace`'s joint tangents).
        self.ws.update_kinematics(&self.robot, q)?;
        self.ws.compute_mass_matrix();
        // (q, q) by hyper-dual passes of q̈ = M⁻¹(τ − c) (the θ̇ and q rows of f, w and q̇, do not
        // depend on q), seeded along qᵢ (ε₁) and qⱼ (ε₂): τ's parts −Kᵢ and −Kⱼ; the t_f entries
        // of q from the ε₁ parts.
        let qd_hyper: Vec<HyperDual64> = qd.iter().map(|&v| HyperDual64::from_re(v)).collect();
        let tau_value: Vec<f64> = (0..n).map(|r| self.stiffness[r] * (theta[r] - q[r]) + self.damping[r] * (w[r] - qd[r])).collect();
        let mut tau = vec![HyperDual64::from_re(0.0); n];
        for i in 0..n {
            for j in i..n {
                self.ws_hyper.update_kinematics_along_pair(&self.robot, &self.ws, i, j)?;
                self.ws_hyper.compute_mass_matrix();
                for (r, t) in tau.iter_mut().enumerate() {
                    let k = self.stiffness[r];
                    *t = HyperDual64::new(tau_value[r], if r == i { -k } else { 0.0 }, if r == j { -k } else { 0.0 }, 0.0);
                }
                let qdd = self.ws_hyper.forward_dynamics(&self.robot, &qd_hyper, &tau)?;
                let value: f64 = step * qdd.iter().zip(alpha_qd).map(|(a, weight)| weight * a.eps1eps2).sum::<f64>();
                hessian[(n + i, n + j)] = value;
                hessian[(n + j, n + i)] = value;
                if j == i {
                    let value: f64 = scale * qdd.iter().zip(alpha_qd).map(|(a, weight)| weight * a.eps1).sum::<f64>();
                    hessian[(n + i, 4 * n)] = value;
                    hessian[(4 * n, n + i)] = value;
                }
            }
        }
        // λ = M(q)⁻¹ α_q̇ at the node; the θ, w part of the t_f row.
        let mut lambda = nalgebra::DVector::from_column_slice(alpha_qd);
        crate::dynamics::cholesky::cholesky_solve_in_place(self.ws.cholesky(&self.robot)?, &mut lambda);
        for j in 0..n {
            let value = scale * self.stiffness[j] * lambda[j];
            hessian[(j, 4 * n)] = value;
            hessian[(4 * n, j)] = value;
            let value = scale * (end_weights[j] + self.damping[j] * lambda[j]);
            hessian[(3 * n + j, 4 * n)] = value;
            hessian[(4 * n, 3 * n + j)] = value;
        }
        // (q̇, q̇) and the q̇ part of the t_f row from the polarization P of λᵀc(q, ·).
        let mut unit = vec![0.0; n];
        let mut single = vec![0.0; n];
        for i in 0..n {
            unit[i] = 1.0;
            single[i] = lambda.dot(self.ws.coriolis(&unit)?);
            unit[i] = 0.0;
        }
        let mut polarization = DMatrix::zeros(n, n);
        for i in 0..n {
            polarization[(i, i)] = 2.0 * single[i];
            for j in i + 1..n {
                unit[i] = 1.0;
                unit[j] = 1.0;
                let value = lambda.dot(self.ws.coriolis(&unit)?) - single[i] - single[j];
                unit[i] = 0.0;
                unit[j] = 0.0;
                polarization[(i, j)] = value;
                polarization[(j, i)] = value;
            }
        }
        for j in 0..n {
            for i in 0..n {
                hessian[(2 * n + i, 2 * n + j)] = -step * polarization[(i, j)];
            }
            let along: f64 = (0..n).map(|i| polarization[(i, j)] * qd[i]).sum();
            let value = scale * (end_weights[n + j] - self.damping[j] * lambda[j] - along);
            hessian[(2 * n + j, 4 * n)] = value;
            hessian[(4 * n, 2 * n + j)] = value;
        }
        // Per q_k, one dual pass of M and λ: the (θ, q), (w, q) and (q, q̇) blocks.
        let shift = qd.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        let mut qd_dual: Vec<Dual64> = qd.iter().map(|&v| Dual64::from_re(v)).collect();
        let mut lambda_dual = nalgebra::DVector::from_element(n, Dual64::from_re(0.0));
        for k in 0..n {
            self.ws_dual.update_kinematics_along(&self.robot, &self.ws, k)?;
            self.ws_dual.compute_mass_matrix();
            for (l, &a) in lambda_dual.iter_mut().zip(alpha_qd) {
                *l = Dual64::from_re(a);
            }
            crate::dynamics::cholesky::cholesky_solve_in_place(self.ws_dual.cholesky(&self.robot)?, &mut lambda_dual);
            for j in 0..n {
                let d_lambda = step * lambda_dual[j].eps;
                let (theta_q, w_q) = (self.stiffness[j] * d_lambda, self.damping[j] * d_lambda);
                hessian[(j, n + k)] = theta_q;
                hessian[(n + k, j)] = theta_q;
                hessian[(3 * n + j, n + k)] = w_q;
                hessian[(n + k, 3 * n + j)] = w_q;
                // ∂/∂q_k of −Dⱼλⱼ − λᵀ∂c/∂vⱼ.
                qd_dual[j] = Dual64::from_re(qd[j] + shift);
                let plus = lambda_dual.dot(self.ws_dual.coriolis(&qd_dual)?);
                qd_dual[j] = Dual64::from_re(qd[j] - shift);
                let minus = lambda_dual.dot(self.ws_dual.coriolis(&qd_dual)?);
                qd_dual[j] = Dual64::from_re(qd[j]);
                let value = step * (-self.damping[j] * lambda_dual[j].eps - (plus.eps - minus.eps) / (2.0 * shift));
                hessian[(n + k, 2 * n + j)] = value;
                hessian[(2 * n + j, n + k)] = value;
            }
        }
        Ok(hessian)
    }

    fn check(&self, x: &[f64], w: &[f64], tf: f64) -> Result<()> {
        let n = self.dof();
        ensure_len("state x = [θ, q, q̇]", x, 3 * n)?;
        ensure_len("motor velocities w", w, n)?;
        ensure_finite("state", x)?;
        ensure_finite("motor velocity", w)?;
        ensure_finite("final time", &[tf])
    }
}

/// f(x, w) on any scalar (see the module documentation).
fn rhs<T: RealField + Copy>(
    robot: &Robot,
    stiffness: &[f64],
    damping: &[f64],
    ws: &mut Workspace<T>,
    x: &[T],
    w: &[T],
    out: &mut [T],
) -> Result<()> {
    let n = w.len();
    let (theta, rest) = x.split_at(n);
    let (q, qd) = rest.split_at(n);
    let tau: Vec<T> = (0..n)
        .map(|i| {
            let k: T = nalgebra::convert(stiffness[i]);
            let d: T = nalgebra::convert(damping[i]);
            k * (theta[i] - q[i]) + d * (w[i] - qd[i])
        })
        .collect();
    ws.update_kinematics(robot, q)?;
    ws.compute_mass_matrix();
    let qdd = ws.forward_dynamics(robot, qd, &tau)?;
    out[..n].copy_from_slice(w);
    out[n..2 * n].copy_from_slice(qd);
    for (o, a) in out[2 * n..].iter_mut().zip(qdd.iter()) {
        *o = *a;
    }
    Ok(())
}

/// `substeps` RK4 steps of length h from x with control w: the end state into `end`, the
/// deflections θ − q after the interior steps into `sub`.
#[allow(clippy::too_many_arguments)]
fn rk4_interval<T: RealField + Copy>(
    robot: &Robot,
    stiffness: &[f64],
    damping: &[f64],
    ws: &mut Workspace<T>,
    x: &[T],
    w: &[T],
    h: T,
    substeps: usize,
    end: &mut [T],
    sub: &mut [T],
) -> Result<()> {
    let n = w.len();
    let dim = 3 * n;
    let zero: T = T::zero();
    let half: T = nalgebra::convert(0.5);
    let two: T = nalgebra::convert(2.0);
    let sixth: T = nalgebra::convert(1.0 / 6.0);
    let mut state = x.to_vec();
    let mut stage = vec![zero; dim];
    let mut k1 = vec![zero; dim];
    let mut k2 = vec![zero; dim];
    let mut k3 = vec![zero; dim];
    let mut k4 = vec![zero; dim];
    let mut previous = state.clone();
    for step in 0..substeps {
        previous.copy_from_slice(&state);
        rhs(robot, stiffness, damping, ws, &state, w, &mut k1)?;
        for a in 0..dim {
            stage[a] = state[a] + half * h * k1[a];
        }
        rhs(robot, stiffness, damping, ws, &stage, w, &mut k2)?;
        for a in 0..dim {
            stage[a] = state[a] + half * h * k2[a];
        }
        rhs(robot, stiffness, damping, ws, &stage, w, &mut k3)?;
        for a in 0..dim {
            stage[a] = state[a] + h * k3[a];
        }
        rhs(robot, stiffness, damping, ws, &stage, w, &mut k4)?;
        for a in 0..dim {
            state[a] += sixth * h * (k1[a] + two * k2[a] + two * k3[a] + k4[a]);
        }
        // Cubic Hermite interpolation of φ = θ − q at the middle of the step from its values and
        // slopes φ̇ = w − q̇ at both ends: φ(h/2) ≈ (φ₀ + φ₁)/2 + h (φ̇₀ − φ̇₁)/8 (error O(h⁴)).
        let eighth: T = nalgebra::convert(0.125);
        for i in 0..n {
            let (phi0, phi1) = (previous[i] - previous[n + i], state[i] - state[n + i]);
            let (rate0, rate1) = (w[i] - previous[2 * n + i], w[i] - state[2 * n + i]);
            sub[2 * step * n + i] = half * (phi0 + phi1) + eighth * h * (rate0 - rate1);
        }
        if step + 1 < substeps {
            for i in 0..n {
                sub[(2 * step + 1) * n + i] = state[i] - state[n + i];
            }
        }
    }
    end.copy_from_slice(&state);
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::robot::ChainOptions;

    /// The Euler-model Hessian by one hyper-dual pass for every pair (i, j), i ≤ j, of the m
    /// block variables: the reference the pass-saving version must equal exactly.
    fn euler_hessian_every_pair(
        dynamics: &mut ElasticDynamics,
        x: &[f64],
        w: &[f64],
        tf: f64,
        intervals: usize,
        alpha: &[f64],
    ) -> DMatrix<f64> {
        let n = dynamics.dof();
        let m = 4 * n + 1;
        let inputs: Vec<f64> = x.iter().chain(w).copied().chain(std::iter::once(tf)).collect();
        let mut f = vec![HyperDual64::from_re(0.0); 3 * n];
        let mut hessian = DMatrix::zeros(m, m);
        for i in 0..m {
            for j in i..m {
                let z: Vec<HyperDual64> = (0..m)
                    .map(|k| {
                        let mut v = HyperDual64::from_re(inputs[k]);
                        if k == i {
                            v = v.derivative1();
                        }
                        if k == j {
                            v = v.derivative2();
                        }
                        v
                    })
                    .collect();
                let h = z[m - 1] * (1.0 / intervals as f64);
                rhs(&dynamics.robot, &dynamics.stiffness, &dynamics.damping, &mut dynamics.ws_hyper, &z[..3 * n], &z[3 * n..4 * n], &mut f)
                    .unwrap();
                let value: f64 = f.iter().zip(alpha).map(|(fa, a)| a * (h * *fa).eps1eps2).sum();
                hessian[(i, j)] = value;
                hessian[(j, i)] = value;
            }
        }
        hessian
    }

    /// A shipped robot's file name, the robot, a state x near a configuration, a control w and
    /// end-state weights α.
    type TestPoint = (&'static str, Arc<Robot>, Vec<f64>, Vec<f64>, Vec<f64>);

    /// The test points: the 7-DOF arm and the 3R.
    fn test_points() -> Vec<TestPoint> {
        [("arm7.urdf", vec![0.3, 0.6, -0.2, -1.2, 0.4, 0.8, 0.1]), ("planar3r.urdf", vec![1.9, -1.2, -1.2])]
            .into_iter()
            .map(|(file, q)| {
                let urdf = format!("{}/../../data/{file}", env!("CARGO_MANIFEST_DIR"));
                let robot = Arc::new(Robot::from_urdf_file(&urdf, &ChainOptions::default()).unwrap());
                let n = robot.dof();
                let x: Vec<f64> = q.iter().map(|v| v + 0.03).chain(q.iter().copied()).chain((0..n).map(|i| 0.2 * i as f64 - 0.5)).collect();
                let w: Vec<f64> = (0..n).map(|i| 1.0 - 0.3 * i as f64).collect();
                let alpha: Vec<f64> = (0..3 * n).map(|a| 0.4 - 0.05 * a as f64).collect();
                (file, robot, x, w, alpha)
            })
            .collect()
    }

    #[test]
    fn euler_hessian_equals_one_pass_per_pair() {
        for (file, robot, x, w, alpha) in test_points() {
            let n = robot.dof();
            for damping in [vec![0.0; n], vec![2.0; n]] {
                let mut dynamics = ElasticDynamics::new(robot.clone(), &vec![500.0; n], &damping).unwrap();
                let fast = dynamics.weighted_euler_hessian(&x, &w, 0.7, 40, &alpha).unwrap();
                let every = euler_hessian_every_pair(&mut dynamics, &x, &w, 0.7, 40, &alpha);
                // Equal to rounding: the (q, q) block (hyper-dual q̈ on the joint tangents' kinematics
                // against hyper-dual forward kinematics), λ's dual passes, the polarization of the
                // Coriolis quadratic form, the closed forms and the structural zeros.
                let largest = every.amax();
                for i in 0..fast.nrows() {
                    for j in 0..fast.ncols() {
                        let (a, b) = (fast[(i, j)], every[(i, j)]);
                        assert!((a - b).abs() <= 1e-12 * largest, "{file}, damping {}: H[{i},{j}] {a} vs every pair {b}", damping[0]);
                    }
                }
                assert!(fast.iter().filter(|v| **v != 0.0).count() > 3 * n * n, "the test must see nonzero curvature");
            }
        }
    }

    /// The second-order adjoint of one RK4 step against one hyper-dual pass of the whole step per
    /// pair of variables ([`ElasticDynamics::weighted_hessian`], an independent computation), on the
    /// 7-DOF arm with and without damping and on the 3R.
    #[test]
    fn rk4_adjoint_hessian_equals_one_pass_per_pair() {
        for (file, robot, x, w, alpha) in test_points() {
            let n = robot.dof();
            for damping in [vec![0.0; n], vec![2.0; n]] {
                let mut dynamics = ElasticDynamics::new(robot.clone(), &vec![500.0; n], &damping).unwrap();
                let adjoint = dynamics.weighted_rk4_hessian(&x, &w, 0.7, 40, &alpha).unwrap();
                let every = dynamics.weighted_hessian(&x, &w, 0.7, 40, 1, &alpha, &vec![0.0; n]).unwrap();
                let largest = every.amax();
                let error = (&adjoint - &every).amax();
                assert!(error <= 1e-11 * largest, "{file}, damping {}: max error {error:e} of {largest:e}", damping[0]);
                assert!(
                    every.iter().filter(|v| v.abs() > 1e-9 * largest).count() > (4 * n) * (4 * n) / 2,
                    "the test must see dense curvature"
                );
            }
        }
    }
}
