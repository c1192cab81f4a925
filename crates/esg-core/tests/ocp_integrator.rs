//! The RK4 interval map of the optimal-control verifier and its derivatives
//! (`esg_core::ocp::ElasticDynamics`), on the paper's planar 3R (data/planar3r.urdf) and on a
//! 1-joint robot (a point mass m = 2 kg at a lever arm l = 0.5 m, written below).
//!
//! References: the first derivatives against central finite differences of the f64 map
//! (step 1e-6 relative, error O(h²) ≈ 1e-10 relative to the entries' scale); the weighted second
//! derivatives against central differences of the (exact, dual-number) first derivatives; the
//! 1-joint dynamics against the closed form m l² q̈ = K(θ − q) (no Coriolis term for one joint).

mod common;

use std::sync::Arc;

use esg_core::ocp::ElasticDynamics;
use esg_core::{ChainOptions, Robot};

use common::ONE_JOINT_URDF as ONE_JOINT;

fn one_joint() -> Robot {
    Robot::from_urdf_str(ONE_JOINT, &ChainOptions::default()).unwrap()
}

/// Checks ∂F/∂z and ∂s/∂z against central differences at (x, w, t_f).
fn check_first_derivatives(robot: Robot, k: &[f64], d: &[f64], x: &[f64], w: &[f64], tf: f64) {
    let n = robot.dof();
    let (intervals, substeps) = (10, 3);
    let mut dynamics = ElasticDynamics::new(Arc::new(robot), k, d).unwrap();
    let sens = dynamics.sensitivities(x, w, tf, intervals, substeps).unwrap();
    let (end, sub) = dynamics.interval(x, w, tf, intervals, substeps).unwrap();
    // The chain rule through the stages and forward mode through the whole interval agree.
    let reference = dynamics.sensitivities_forward_mode(x, w, tf, intervals, substeps).unwrap();
    let scale = reference.d_end.amax().max(1.0);
    assert!((&sens.d_end - &reference.d_end).amax() < 1e-11 * scale, "{:e}", (&sens.d_end - &reference.d_end).amax());
    assert!((&sens.d_sub - &reference.d_sub).amax() < 1e-11 * scale, "{:e}", (&sens.d_sub - &reference.d_sub).amax());
    for (a, b) in end.iter().zip(&sens.end) {
        assert!((a - b).abs() <= 1e-13 * (1.0 + a.abs()), "dual and f64 values differ: {a} vs {b}");
    }
    assert_eq!(sub.len(), 5 * n);
    let z: Vec<f64> = x.iter().chain(w).copied().chain([tf]).collect();
    let mut worst: f64 = 0.0;
    for j in 0..z.len() {
        let h = 1e-6 * (1.0 + z[j].abs());
        let eval = |sign: f64, dynamics: &mut ElasticDynamics| {
            let mut zz = z.clone();
            zz[j] += sign * h;
            dynamics.interval(&zz[..3 * n], &zz[3 * n..4 * n], zz[4 * n], intervals, substeps).unwrap()
        };
        let (ep, sp) = eval(1.0, &mut dynamics);
        let (em, sm) = eval(-1.0, &mut dynamics);
        for a in 0..3 * n {
            let fd = (ep[a] - em[a]) / (2.0 * h);
            let err = (fd - sens.d_end[(a, j)]).abs() / (1.0 + fd.abs());
            worst = worst.max(err);
            assert!(err < 1e-6, "dF[{a}]/dz[{j}]: dual {} vs central difference {fd}", sens.d_end[(a, j)]);
        }
        for b in 0..sub.len() {
            let fd = (sp[b] - sm[b]) / (2.0 * h);
            assert!((fd - sens.d_sub[(b, j)]).abs() < 1e-6 * (1.0 + fd.abs()), "ds[{b}]/dz[{j}]: {} vs {fd}", sens.d_sub[(b, j)]);
        }
    }
    println!("n = {n}: largest relative difference dual vs central differences {worst:.2e}");

    // Weighted second derivatives: ∇²(αᵀF + βᵀs) against central differences of ∇(αᵀF + βᵀs).
    let alpha: Vec<f64> = (0..3 * n).map(|a| 0.3 + 0.1 * a as f64).collect();
    let beta: Vec<f64> = (0..sub.len()).map(|b| -0.2 + 0.05 * b as f64).collect();
    let hessian = dynamics.weighted_hessian(x, w, tf, intervals, substeps, &alpha, &beta).unwrap();
    let weighted_gradient = |zz: &[f64], dynamics: &mut ElasticDynamics| -> Vec<f64> {
        let s = dynamics.sensitivities(&zz[..3 * n], &zz[3 * n..4 * n], zz[4 * n], intervals, substeps).unwrap();
        (0..zz.len())
            .map(|j| {
                (0..3 * n).map(|a| alpha[a] * s.d_end[(a, j)]).sum::<f64>()
                    + (0..beta.len()).map(|b| beta[b] * s.d_sub[(b, j)]).sum::<f64>()
            })
            .collect()
    };
    for j in 0..z.len() {
        let h = 1e-5 * (1.0 + z[j].abs());
        let mut zp = z.clone();
        zp[j] += h;
        let mut zm = z.clone();
        zm[j] -= h;
        let (gp, gm) = (weighted_gradient(&zp, &mut dynamics), weighted_gradient(&zm, &mut dynamics));
        for i in 0..z.len() {
            let fd = (gp[i] - gm[i]) / (2.0 * h);
            assert!(
                (fd - hessian[(i, j)]).abs() < 1e-5 * (1.0 + fd.abs()),
                "H[{i},{j}]: hyper-dual {} vs differences {fd}",
                hessian[(i, j)]
            );
        }
    }
}

#[test]
fn sensitivities_match_finite_differences_planar3r() {
    let robot = common::planar3r();
    let q = common::deg(&[110.0, -70.0, -70.0]);
    let theta: Vec<f64> = q.iter().map(|v| v + 0.05).collect();
    let x: Vec<f64> = theta.iter().chain(&q).copied().chain([0.4, -0.7, 1.1]).collect();
    check_first_derivatives(robot, &[500.0; 3], &[0.0; 3], &x, &[1.5, -2.0, 0.3], 0.8);
}

#[test]
fn sensitivities_match_finite_differences_planar3r_damped() {
    let robot = common::planar3r();
    let q = common::deg(&[70.0, 30.0, 30.0]);
    let x: Vec<f64> = q.iter().map(|v| v - 0.1).chain(q.iter().copied()).chain([-0.4, 0.2, 0.9]).collect();
    check_first_derivatives(robot, &[500.0, 300.0, 200.0], &[2.0, 1.0, 0.5], &x, &[-1.0, 2.0, 0.5], 0.6);
}

/// The 7-DOF arm, damped, with joint velocities above 1 rad/s (the step of the q̇ difference).
#[test]
fn sensitivities_match_finite_differences_arm7_damped() {
    let robot = common::arm7();
    let q = [0.3, 0.6, -0.2, -1.2, 0.4, 0.8, 0.1];
    let x: Vec<f64> = q.iter().map(|v| v + 0.05).chain(q).chain([1.5, -0.7, 2.2, 0.3, -1.8, 0.9, -0.4]).collect();
    let w = [1.0, -1.5, 0.5, 1.7, -0.2, 0.8, -1.1];
    // t_f = 0.05 s: RK4 steps of 1.7 ms, inside the stability region of the stiff wrist (K = 500 Nm/rad
    // on small link inertias; at 0.4 s the interval diverges).
    check_first_derivatives(robot, &[500.0; 7], &[1.0; 7], &x, &w, 0.05);
}

#[test]
fn sensitivities_match_finite_differences_one_joint() {
    check_first_derivatives(one_joint(), &[500.0], &[0.0], &[0.1, -0.05, 0.7], &[1.8], 0.5);
}

/// One joint: m l² q̈ = K(θ − q), θ̇ = w — the right-hand side in closed form.
#[test]
fn one_joint_dynamics_in_closed_form() {
    let mut dynamics = ElasticDynamics::new(Arc::new(one_joint()), &[500.0], &[0.0]).unwrap();
    let f = dynamics.rhs(&[0.1, -0.05, 0.7], &[1.8]).unwrap();
    let inertia = 2.0 * 0.5 * 0.5;
    assert!((f[0] - 1.8).abs() < 1e-15 && (f[1] - 0.7).abs() < 1e-15);
    assert!((f[2] - 500.0 * 0.15 / inertia).abs() < 1e-10, "{} vs {}", f[2], 500.0 * 0.15 / inertia);
}

/// Timing of one interval's evaluations (printed, not asserted; run with `--release --nocapture`).
#[test]
fn timing_per_interval() {
    let robot = common::planar3r();
    let q = common::deg(&[110.0, -70.0, -70.0]);
    let x: Vec<f64> = q.iter().map(|v| v + 0.05).chain(q.iter().copied()).chain([0.4, -0.7, 1.1]).collect();
    let mut dynamics = ElasticDynamics::new(Arc::new(robot), &[500.0; 3], &[0.0; 3]).unwrap();
    let reps = 20;
    let t = std::time::Instant::now();
    for _ in 0..reps {
        dynamics.interval(&x, &[1.0, 2.0, -1.0], 0.6, 40, 4).unwrap();
    }
    let value = t.elapsed().as_secs_f64() / reps as f64;
    let t = std::time::Instant::now();
    for _ in 0..reps {
        dynamics.sensitivities(&x, &[1.0, 2.0, -1.0], 0.6, 40, 4).unwrap();
    }
    let first = t.elapsed().as_secs_f64() / reps as f64;
    let t = std::time::Instant::now();
    for _ in 0..reps {
        dynamics.sensitivities_forward_mode(&x, &[1.0, 2.0, -1.0], 0.6, 40, 4).unwrap();
    }
    let forward_mode = t.elapsed().as_secs_f64() / reps as f64;
    let t = std::time::Instant::now();
    dynamics.weighted_euler_hessian(&x, &[1.0, 2.0, -1.0], 0.6, 40, &[1.0; 9]).unwrap();
    let euler = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    dynamics.weighted_hessian(&x, &[1.0, 2.0, -1.0], 0.6, 40, 4, &[1.0; 9], &[1.0; 21]).unwrap();
    let second = t.elapsed().as_secs_f64();
    println!(
        "3R, 4 RK4 steps: values {:.1} us, first derivatives {:.1} us (forward mode through the interval {:.1} us), weighted Hessian {:.1} us, Euler-model Hessian {:.1} us",
        1e6 * value,
        1e6 * first,
        1e6 * forward_mode,
        1e6 * second,
        1e6 * euler
    );
}

/// The Euler-model Hessian ∇²(αᵀ(x + (t_f/N) f(x, w))) against central differences of its exact
/// gradient αᵀ(∂x/∂z + ∂((t_f/N) f)/∂z), the latter from central differences of `rhs` — all by
/// differences of f64 evaluations (fourth-order-accurate second differences would be noisier).
#[test]
fn euler_model_hessian_matches_finite_differences() {
    let robot = common::planar3r();
    let n = 3;
    let q = common::deg(&[110.0, -70.0, -70.0]);
    let x: Vec<f64> = q.iter().map(|v| v + 0.05).chain(q.iter().copied()).chain([0.4, -0.7, 1.1]).collect();
    let (w, tf, intervals) = ([1.5, -2.0, 0.3], 0.8, 10);
    let robot = Arc::new(robot);
    // With damping every structurally nonzero block is present; without it, (w, q) vanishes too.
    for damping in [[1.0; 3], [0.0; 3]] {
        let mut dynamics = ElasticDynamics::new(robot.clone(), &[500.0; 3], &damping).unwrap();
        let alpha: Vec<f64> = (0..3 * n).map(|a| 0.3 - 0.1 * a as f64).collect();
        let hessian = dynamics.weighted_euler_hessian(&x, &w, tf, intervals, &alpha).unwrap();
        let z: Vec<f64> = x.iter().chain(&w).copied().chain([tf]).collect();
        let phi = |zz: &[f64], dynamics: &mut ElasticDynamics| -> f64 {
            let f = dynamics.rhs(&zz[..3 * n], &zz[3 * n..4 * n]).unwrap();
            (0..3 * n).map(|a| alpha[a] * (zz[a] + zz[4 * n] / intervals as f64 * f[a])).sum()
        };
        let h = 1e-4;
        for i in 0..z.len() {
            for j in 0..z.len() {
                let mut second = 0.0;
                for (si, sj, sign) in [(1.0, 1.0, 1.0), (1.0, -1.0, -1.0), (-1.0, 1.0, -1.0), (-1.0, -1.0, 1.0)] {
                    let mut zz = z.clone();
                    zz[i] += si * h;
                    zz[j] += sj * h;
                    second += sign * phi(&zz, &mut dynamics);
                }
                second /= 4.0 * h * h;
                assert!(
                    (second - hessian[(i, j)]).abs() < 1e-4 * (1.0 + second.abs()),
                    "H[{i},{j}] (damping {damping:?}): hyper-dual {} vs differences {second}",
                    hessian[(i, j)]
                );
            }
        }
    }
}
