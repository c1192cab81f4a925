//! Per-joint springs: the elastic energy that can be exploited.

use crate::error::{ensure_finite, Result};
use crate::robot::Robot;
use crate::supported_range;

/// The exploitable spring energy U_i of every joint (paper 000 Sec. II: U_S,dyn,i), for a linear spring
/// U_i = ½ K_i φmax_i².
#[derive(Clone, Debug, PartialEq)]
pub struct ElasticJoints {
    energy: Vec<f64>,
}

impl ElasticJoints {
    /// Spring energies U_i [J]: one value for every joint, or one per joint; all ≥ 0.
    pub fn from_energy(robot: &Robot, energy: &[f64]) -> Result<Self> {
        let energy = crate::robot::chain::broadcast("spring energy", energy, robot.dof())?;
        crate::robot::chain::ensure_non_negative("spring energy", &energy)?;
        Self::checked(robot, energy)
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
        Self::checked(robot, k.iter().zip(&phi).map(|(k, p)| 0.5 * k * p * p).collect())
    }

    /// Every U_i within [`supported_range::SPRING_ENERGY`].
    fn checked(robot: &Robot, energy: Vec<f64>) -> Result<Self> {
        for (joint, &u) in robot.joints().iter().zip(&energy) {
            supported_range::SPRING_ENERGY.check(&format!("spring energy of joint '{}'", joint.name), &[u])?;
        }
        Ok(Self { energy })
    }

    /// U_i per joint [J].
    pub fn energy(&self) -> &[f64] {
        &self.energy
    }

    /// U = Σ U_i [J].
    pub fn total_energy(&self) -> f64 {
        self.energy.iter().sum()
    }
}
