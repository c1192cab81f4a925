//! The kinematics of a serial chain differentiated along its joint positions by rigid motions,
//! without running the forward kinematics on dual numbers.
//!
//! # Why
//!
//! `Workspace::<Dual64>::update_kinematics` at q + ε e_k gives the derivative along q_k of every
//! frame, motion axis, body inertia and the TCP pose, but it pays for it with the whole forward
//! kinematics in dual arithmetic: the dual sine and cosine of every joint, two 3 × 3 products per
//! joint for the frames and two more per body for R I Rᵀ. The Euler-model Hessians of `esg verify`
//! take n dual and n(n + 1)/2 hyper-dual such passes per evaluation. The same derivatives follow
//! from the f64 kinematics at q alone, by the rule below, with cross products and one commutator
//! per body. (The stage Jacobians need only first derivatives of the inverse dynamics, which
//! `dynamics/rnea_derivatives.rs` takes from the same rule without dual numbers at all.)
//!
//! # The rule
//!
//! Moving joint k by δ moves the bodies k, k + 1, … and the TCP rigidly, by the screw of the joint's
//! world twist S_k = (ω, v) (the motion axis of [`Workspace`]: (z, p × z) for a rotation about the axis
//! z through p, (0, z) for a translation along z); the bodies before k stay. For each body j ≥ k,
//! written in world coordinates (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, §2.9, §2.13):
//!
//! ```text
//!   ∂R_j/∂q_k = [ω]× R_j,   ∂p_j/∂q_k = ω × p_j + v,   ∂S_j/∂q_k = S_k ×ₘ S_j,
//!   ∂I_j/∂q_k = the rate of the world inertia I_j under the twist S_k (WorldInertia::rate),
//! ```
//!
//! and 0 for j < k. Second derivatives follow from the same rule, because S_k does not depend on
//! q_l for l ≥ k: for k ≤ l and j ≥ l, ∂²X_j/∂q_k∂q_l = S_k · (S_l · X_j), the action of S_l on X_j
//! and then that of S_k on the result (where X is a point, the second action drops the v term: it
//! acts on a displacement). For k < l this is the product rule on S_l · X_j together with the
//! Jacobi identity (S_k ×ₘ S_l) · X = S_k · (S_l · X) − S_l · (S_k · X); for j < l it is 0.
//!
//! The results equal those of the dual-number kinematics to rounding (this module's tests).

use nalgebra::{Matrix3, RealField, Vector3};
use num_dual::{Dual64, HyperDual64};

use super::Workspace;
use crate::dynamics::spatial::{Motion, WorldInertia};
use crate::error::{Error, Result};
use crate::robot::{Pose, Robot};

/// The rate of a pose (or of a pose's rate) under a twist.
#[derive(Clone, Copy, Debug)]
struct PoseRate {
    rotation: Matrix3<f64>,
    translation: Vector3<f64>,
}

impl PoseRate {
    fn zero() -> Self {
        Self { rotation: Matrix3::zeros(), translation: Vector3::zeros() }
    }

    /// The rate of the pose under `twist` = (ω, v): ([ω]× R, ω × p + v).
    fn of_pose(pose: &Pose<f64>, twist: &Motion<f64>) -> Self {
        Self { rotation: twist.angular.cross_matrix() * pose.rotation, translation: twist.angular.cross(&pose.translation) + twist.linear }
    }

    /// The rate of this rate under `twist`: ([ω]× Ṙ, ω × ṗ) — a displacement is not moved by v.
    fn under(&self, twist: &Motion<f64>) -> Self {
        Self { rotation: twist.angular.cross_matrix() * self.rotation, translation: twist.angular.cross(&self.translation) }
    }
}

/// The rates of one body's entries of a workspace: its joint frame, motion axis and world inertia.
#[derive(Clone, Copy, Debug)]
struct BodyRate {
    frame: PoseRate,
    axis: Motion<f64>,
    inertia: WorldInertia<f64>,
}

impl BodyRate {
    fn zero() -> Self {
        Self { frame: PoseRate::zero(), axis: Motion::zero(), inertia: WorldInertia::zero() }
    }

    /// The rates of body `j` of `at` under `twist`.
    fn of_body(at: &Workspace<f64>, j: usize, twist: &Motion<f64>) -> Self {
        Self { frame: PoseRate::of_pose(&at.frames[j], twist), axis: twist.cross_motion(&at.axes[j]), inertia: at.inertias[j].rate(twist) }
    }

    /// The rates of these rates under `twist` (the second-order term of the module documentation).
    fn under(&self, twist: &Motion<f64>) -> Self {
        Self { frame: self.frame.under(twist), axis: twist.cross_motion(&self.axis), inertia: self.inertia.rate(twist) }
    }
}

/// A scalar carrying a value and up to two derivative directions with their mixed second
/// derivative: Dual64 keeps the first direction only, HyperDual64 all four parts.
trait TangentScalar: RealField + Copy {
    fn from_parts(value: f64, first: f64, second: f64, mixed: f64) -> Self;
}

impl TangentScalar for Dual64 {
    fn from_parts(value: f64, first: f64, _second: f64, _mixed: f64) -> Self {
        Dual64::new(value, first)
    }
}

impl TangentScalar for HyperDual64 {
    fn from_parts(value: f64, first: f64, second: f64, mixed: f64) -> Self {
        HyperDual64::new(value, first, second, mixed)
    }
}

/// The value, the two first-order and the mixed rate of one quantity.
type Parts<'a, X> = (&'a X, &'a X, &'a X, &'a X);

fn lift_vector<T: TangentScalar>((a, b, c, d): Parts<'_, Vector3<f64>>) -> Vector3<T> {
    Vector3::from_fn(|i, _| T::from_parts(a[i], b[i], c[i], d[i]))
}

fn lift_matrix<T: TangentScalar>((a, b, c, d): Parts<'_, Matrix3<f64>>) -> Matrix3<T> {
    Matrix3::from_fn(|i, j| T::from_parts(a[(i, j)], b[(i, j)], c[(i, j)], d[(i, j)]))
}

fn lift_pose<T: TangentScalar>(value: &Pose<f64>, rates: [&PoseRate; 3]) -> Pose<T> {
    let [a, b, c] = rates;
    Pose {
        rotation: lift_matrix((&value.rotation, &a.rotation, &b.rotation, &c.rotation)),
        translation: lift_vector((&value.translation, &a.translation, &b.translation, &c.translation)),
    }
}

fn lift_motion<T: TangentScalar>(value: &Motion<f64>, rates: [&Motion<f64>; 3]) -> Motion<T> {
    let [a, b, c] = rates;
    Motion {
        angular: lift_vector((&value.angular, &a.angular, &b.angular, &c.angular)),
        linear: lift_vector((&value.linear, &a.linear, &b.linear, &c.linear)),
    }
}

fn lift_inertia<T: TangentScalar>(value: &WorldInertia<f64>, rates: [&WorldInertia<f64>; 3]) -> WorldInertia<T> {
    let [a, b, c] = rates;
    WorldInertia {
        mass: T::from_parts(value.mass, a.mass, b.mass, c.mass),
        first_moment: lift_vector((&value.first_moment, &a.first_moment, &b.first_moment, &c.first_moment)),
        inertia_origin: lift_matrix((&value.inertia_origin, &a.inertia_origin, &b.inertia_origin, &c.inertia_origin)),
    }
}

/// Writes into `ws` the kinematics of `at` with the derivative parts along joints `first` and, if
/// `second_order`, `second` and their mixed part, from the rule of the module documentation.
fn lift_kinematics<T: TangentScalar>(
    ws: &mut Workspace<T>,
    robot: &Robot,
    at: &Workspace<f64>,
    first: usize,
    second: usize,
    second_order: bool,
) -> Result<()> {
    let n = ws.dof();
    crate::error::ensure_count("joints of the robot for this workspace", robot.dof(), n)?;
    crate::error::ensure_count("joints of the workspace to differentiate", at.dof(), n)?;
    if first >= n || second >= n {
        return Err(Error::Internal { what: format!("joint tangent along joints {first} and {second} of a {n}-joint chain") });
    }
    let (twist_first, twist_second) = (at.axes[first], at.axes[second]);
    let (upstream, downstream) = if first <= second { (twist_first, twist_second) } else { (twist_second, twist_first) };
    let last_moved = first.max(second);
    let zero = BodyRate::zero();
    for j in 0..n {
        let along_first = if j >= first { BodyRate::of_body(at, j, &twist_first) } else { zero };
        let along_second = match (second_order, j >= second) {
            (true, true) if second == first => along_first,
            (true, true) => BodyRate::of_body(at, j, &twist_second),
            _ => zero,
        };
        let mixed = if second_order && j >= last_moved { BodyRate::of_body(at, j, &downstream).under(&upstream) } else { zero };
        ws.frames[j] = lift_pose(&at.frames[j], [&along_first.frame, &along_second.frame, &mixed.frame]);
        ws.axes[j] = lift_motion(&at.axes[j], [&along_first.axis, &along_second.axis, &mixed.axis]);
        ws.inertias[j] = lift_inertia(&at.inertias[j], [&along_first.inertia, &along_second.inertia, &mixed.inertia]);
    }
    let tcp_first = PoseRate::of_pose(&at.tcp, &twist_first);
    let (tcp_second, tcp_mixed) = if second_order {
        (PoseRate::of_pose(&at.tcp, &twist_second), PoseRate::of_pose(&at.tcp, &downstream).under(&upstream))
    } else {
        (PoseRate::zero(), PoseRate::zero())
    };
    ws.tcp = lift_pose(&at.tcp, [&tcp_first, &tcp_second, &tcp_mixed]);
    ws.factored = false;
    Ok(())
}

impl Workspace<Dual64> {
    /// What `update_kinematics` gives at the dual configuration q + ε e_`joint` (frames, motion axes,
    /// body inertias, TCP pose: values and their derivatives along q_`joint`), computed from `at`, an
    /// f64 workspace after `update_kinematics` at q, by the rigid-motion rule of the
    /// [module documentation](self) instead of dual-number forward kinematics.
    pub(crate) fn update_kinematics_along(&mut self, robot: &Robot, at: &Workspace<f64>, joint: usize) -> Result<()> {
        lift_kinematics(self, robot, at, joint, joint, false)
    }
}

impl Workspace<HyperDual64> {
    /// What `update_kinematics` gives at the hyper-dual configuration q + ε₁ e_`first` + ε₂ e_`second`
    /// (the ε₁ε₂ parts: the second derivatives along q_`first`, q_`second`), from the f64 workspace
    /// `at` after `update_kinematics` at q, by the rule of the [module documentation](self).
    pub(crate) fn update_kinematics_along_pair(&mut self, robot: &Robot, at: &Workspace<f64>, first: usize, second: usize) -> Result<()> {
        lift_kinematics(self, robot, at, first, second, true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_chains::{arm7, mixed_chain};

    fn configurations(n: usize) -> Vec<Vec<f64>> {
        (0..4).map(|s| (0..n).map(|i| (0.7 * (i as f64 + 1.0) * (s as f64 + 1.3)).sin() * 1.4).collect()).collect()
    }

    /// Largest |a − b| over the parts `part` of two workspaces' frames, axes, inertias and TCP.
    fn largest_difference<T: RealField + Copy>(a: &Workspace<T>, b: &Workspace<T>, part: impl Fn(&T) -> f64) -> f64 {
        let mut out = 0.0f64;
        let mut cmp = |x: &[T], y: &[T]| {
            for (u, v) in x.iter().zip(y) {
                out = out.max((part(u) - part(v)).abs());
            }
        };
        for j in 0..a.dof() {
            cmp(a.frames[j].rotation.as_slice(), b.frames[j].rotation.as_slice());
            cmp(a.frames[j].translation.as_slice(), b.frames[j].translation.as_slice());
            cmp(a.axes[j].angular.as_slice(), b.axes[j].angular.as_slice());
            cmp(a.axes[j].linear.as_slice(), b.axes[j].linear.as_slice());
            cmp(&[a.inertias[j].mass], &[b.inertias[j].mass]);
            cmp(a.inertias[j].first_moment.as_slice(), b.inertias[j].first_moment.as_slice());
            cmp(a.inertias[j].inertia_origin.as_slice(), b.inertias[j].inertia_origin.as_slice());
        }
        cmp(a.tcp.rotation.as_slice(), b.tcp.rotation.as_slice());
        cmp(a.tcp.translation.as_slice(), b.tcp.translation.as_slice());
        out
    }

    /// First order: against `update_kinematics` on dual numbers seeded along each joint (the
    /// reference, forward-mode AD through the forward kinematics), for the kinematics, M(q) and the
    /// inverse dynamics built from them.
    #[test]
    fn dual_tangent_equals_dual_forward_kinematics() {
        for robot in [mixed_chain(), arm7()] {
            let n = robot.dof();
            for q in configurations(n) {
                let mut at: Workspace<f64> = Workspace::new(&robot);
                at.update_kinematics(&robot, &q).unwrap();
                let (mut tangent, mut reference): (Workspace<Dual64>, Workspace<Dual64>) = (Workspace::new(&robot), Workspace::new(&robot));
                let qd: Vec<Dual64> = (0..n).map(|i| Dual64::from_re(0.5 - 0.3 * i as f64)).collect();
                let qdd: Vec<Dual64> = (0..n).map(|i| Dual64::from_re(0.2 * i as f64 - 0.4)).collect();
                for k in 0..n {
                    tangent.update_kinematics_along(&robot, &at, k).unwrap();
                    let seeded: Vec<Dual64> = q
                        .iter()
                        .enumerate()
                        .map(|(i, &v)| if i == k { Dual64::from_re(v).derivative() } else { Dual64::from_re(v) })
                        .collect();
                    reference.update_kinematics(&robot, &seeded).unwrap();
                    assert!(largest_difference(&tangent, &reference, |d| d.re) < 1e-14, "values, joint {k}");
                    let eps = largest_difference(&tangent, &reference, |d| d.eps);
                    assert!(eps < 1e-12, "derivatives along joint {k} differ by {eps:e}");
                    for ws in [&mut tangent, &mut reference] {
                        ws.compute_mass_matrix();
                    }
                    let dm = (tangent.mass_matrix().map(|d| d.eps) - reference.mass_matrix().map(|d| d.eps)).amax();
                    assert!(dm < 1e-12, "∂M/∂q_{k} differs by {dm:e}");
                    let id_tangent = tangent.inverse_dynamics(&qd, Some(&qdd)).unwrap().map(|d| d.eps);
                    let id_reference = reference.inverse_dynamics(&qd, Some(&qdd)).unwrap().map(|d| d.eps);
                    assert!((id_tangent - id_reference).amax() < 1e-12, "∂ID/∂q_{k}");
                }
            }
        }
    }

    /// Second order: against `update_kinematics` on hyper-dual numbers seeded along each pair, in both
    /// orders of the pair, for the kinematics and M(q).
    #[test]
    fn hyper_dual_tangent_equals_hyper_dual_forward_kinematics() {
        for robot in [mixed_chain(), arm7()] {
            let n = robot.dof();
            for q in configurations(n).into_iter().take(2) {
                let mut at: Workspace<f64> = Workspace::new(&robot);
                at.update_kinematics(&robot, &q).unwrap();
                let mut tangent: Workspace<HyperDual64> = Workspace::new(&robot);
                let mut reference: Workspace<HyperDual64> = Workspace::new(&robot);
                for first in 0..n {
                    for second in 0..n {
                        tangent.update_kinematics_along_pair(&robot, &at, first, second).unwrap();
                        let seeded: Vec<HyperDual64> = q
                            .iter()
                            .enumerate()
                            .map(|(i, &v)| {
                                let mut x = HyperDual64::from_re(v);
                                if i == first {
                                    x = x.derivative1();
                                }
                                if i == second {
                                    x = x.derivative2();
                                }
                                x
                            })
                            .collect();
                        reference.update_kinematics(&robot, &seeded).unwrap();
                        for (name, part) in [
                            ("value", (|d: &HyperDual64| d.re) as fn(&HyperDual64) -> f64),
                            ("ε₁", |d: &HyperDual64| d.eps1),
                            ("ε₂", |d: &HyperDual64| d.eps2),
                            ("ε₁ε₂", |d: &HyperDual64| d.eps1eps2),
                        ] {
                            let difference = largest_difference(&tangent, &reference, part);
                            assert!(difference < 1e-12, "{name} along joints ({first}, {second}) differs by {difference:e}");
                        }
                        tangent.compute_mass_matrix();
                        reference.compute_mass_matrix();
                        let dm = (tangent.mass_matrix().map(|d| d.eps1eps2) - reference.mass_matrix().map(|d| d.eps1eps2)).amax();
                        assert!(dm < 1e-12, "∂²M/∂q_{first}∂q_{second} differs by {dm:e}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_joint_beyond_the_chain_is_an_internal_error() {
        let robot = mixed_chain();
        let mut at: Workspace<f64> = Workspace::new(&robot);
        at.update_kinematics(&robot, &[0.1; 4]).unwrap();
        let mut tangent: Workspace<Dual64> = Workspace::new(&robot);
        assert!(matches!(tangent.update_kinematics_along(&robot, &at, 4), Err(Error::Internal { .. })));
    }
}
