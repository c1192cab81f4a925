//! Per-joint springs: the elastic energy that can be exploited.

use crate::error::{ensure_finite, Result};
use crate::robot::Robot;
use crate::supported_range;

/// The springs of the elastic joints: the exploitable energy U_i of every joint (paper 000 Sec. II:
/// U_S,dyn,i), and, when the springs were given as linear springs, their stiffness K_i and maximum
/// deflection φmax_i (U_i = ½ K_i φmax_i²) and optionally a joint damping D_i (the visco-elastic
/// joints of paper 001; the optimal-control verifier and the braking controller need them).
#[derive(Clone, Debug, PartialEq)]
pub struct ElasticJoints {
    energy: Vec<f64>,
    linear: Option<LinearSprings>,
}

/// Linear springs τ_J = K (θ − q) + D (θ̇ − q̇) with |θ − q| ≤ φmax.
#[derive(Clone, Debug, PartialEq)]
struct LinearSprings {
    stiffness: Vec<f64>,
    max_deflection: Vec<f64>,
    damping: Option<Vec<f64>>,
}

impl ElasticJoints {
    /// Spring energies U_i \[J\]: one value for every joint, or one per joint; all ≥ 0.
    pub fn from_energy(robot: &Robot, energy: &[f64]) -> Result<Self> {
        let energy = crate::robot::chain::broadcast("spring energy", energy, robot.dof())?;
        crate::robot::chain::ensure_non_negative("spring energy", &energy)?;
        Self::checked(robot, energy, None)
    }

    /// Linear springs of stiffness K_i [Nm/rad or N/m] and maximum deflection φmax_i [rad or m]:
    /// U_i = ½ K_i φmax_i². Each argument is one value for every joint, or one per joint.
    pub fn from_stiffness(robot: &Robot, stiffness: &[f64], phi_max: &[f64]) -> Result<Self> {
        let n = robot.dof();
        let k = crate::robot::chain::broadcast("stiffness", stiffness, n)?;
        let phi = crate::robot::chain::broadcast("maximum deflection", phi_max, n)?;
        crate::robot::chain::ensure_non_negative("stiffness", &k)?;
        crate::robot::chain::ensure_non_negative("maximum deflection", &phi)?;
        ensure_finite("stiffness", &k)?;
        let energy = k.iter().zip(&phi).map(|(k, p)| 0.5 * k * p * p).collect();
        Self::checked(robot, energy, Some(LinearSprings { stiffness: k, max_deflection: phi, damping: None }))
    }

    /// The same springs with joint damping D_i [Nms/rad or Ns/m] (one value, or one per joint, ≥ 0).
    /// Only linear springs ([`ElasticJoints::from_stiffness`]) have a damping: springs given by their
    /// energy alone are refused.
    pub fn with_damping(mut self, robot: &Robot, damping: &[f64]) -> Result<Self> {
        let d = crate::robot::chain::broadcast("joint damping", damping, robot.dof())?;
        crate::robot::chain::ensure_non_negative("joint damping", &d)?;
        match self.linear.as_mut() {
            Some(linear) => linear.damping = Some(d),
            None => {
                return Err(crate::error::Error::OutOfRange {
                    what: "joint damping".into(),
                    requirement: "given with linear springs (stiffness and maximum deflection), not with energies alone".into(),
                    value: damping.first().copied().unwrap_or(f64::NAN),
                })
            }
        }
        Ok(self)
    }

    /// Every U_i within [`supported_range::SPRING_ENERGY`].
    fn checked(robot: &Robot, energy: Vec<f64>, linear: Option<LinearSprings>) -> Result<Self> {
        for (joint, &u) in robot.joints().iter().zip(&energy) {
            supported_range::SPRING_ENERGY.check(&format!("spring energy of joint '{}'", joint.name), &[u])?;
        }
        Ok(Self { energy, linear })
    }

    /// Stiffness K_i per joint [Nm/rad or N/m], for linear springs.
    pub fn stiffness(&self) -> Option<&[f64]> {
        self.linear.as_ref().map(|l| l.stiffness.as_slice())
    }

    /// Maximum spring deflection φmax_i per joint [rad or m], for linear springs.
    pub fn max_deflection(&self) -> Option<&[f64]> {
        self.linear.as_ref().map(|l| l.max_deflection.as_slice())
    }

    /// Joint damping D_i per joint, when given ([`ElasticJoints::with_damping`]).
    pub fn damping(&self) -> Option<&[f64]> {
        self.linear.as_ref().and_then(|l| l.damping.as_deref())
    }

    /// U_i per joint \[J\].
    pub fn energy(&self) -> &[f64] {
        &self.energy
    }

    /// U = Σ U_i \[J\].
    pub fn total_energy(&self) -> f64 {
        self.energy.iter().sum()
    }
}
