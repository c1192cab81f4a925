//! Movable joints of the chain.

use nalgebra::{RealField, Unit, Vector3};

use super::Pose;

/// How a joint moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// Rotation about the axis, with position limits.
    Revolute,
    /// Rotation about the axis, unlimited.
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

impl JointKind {
    /// Whether the joint rotates (revolute or continuous).
    pub fn is_rotational(self) -> bool {
        !matches!(self, JointKind::Prismatic)
    }
}

impl std::fmt::Display for JointKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        })
    }
}

/// One movable joint of the base–TCP chain.
///
/// Its frame F_i is `F_{i-1} · origin · motion(q_i)`: `origin` is the fixed transform from the previous
/// joint frame (all fixed joints between them already folded in), and the motion is a rotation about,
/// or a translation along, the unit `axis` expressed in F_i.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// Fixed transform from the previous joint frame (or the base link) to this joint's frame at q = 0.
    pub origin: Pose,
    /// Unit joint axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Motor velocity limit from `<limit velocity>` [rad/s or m/s]; `None` when the URDF has none.
    pub velocity_limit: Option<f64>,
    /// Position limits (lower, upper); `None` for continuous joints.
    pub position_limits: Option<(f64, f64)>,
}

impl Joint {
    /// The joint motion at position `q`: rotation about, or translation along, the axis.
    pub fn motion<T: RealField + Copy>(&self, q: T) -> Pose<T> {
        let axis: Vector3<T> = self.axis.into_inner().map(nalgebra::convert);
        match self.kind {
            JointKind::Prismatic => Pose::from_translation(axis * q),
            JointKind::Revolute | JointKind::Continuous => Pose::from_axis_angle(&axis, q),
        }
    }
}
