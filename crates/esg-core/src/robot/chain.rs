//! The base–TCP chain: joints in order, the rigid body each joint moves, and the TCP.

use nalgebra::Vector3;

use super::{Joint, Pose, RigidInertia};
use crate::error::{ensure_finite, ensure_len, Error, Result};
use crate::supported_range;

/// Which part of a URDF tree becomes the chain.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChainOptions {
    /// Base link (default: the URDF root).
    pub base: Option<String>,
    /// TCP link (default: the single leaf below the base).
    pub tcp: Option<String>,
    /// TCP point in the TCP link frame \[m\] (default: the link origin).
    pub tcp_offset: Option<[f64; 3]>,
}

/// The rigid body moved by one joint of the chain: the joint's child link with every link fixed to it
/// (fixed joints merged; branches off the chain frozen at zero joint position), expressed in the joint
/// frame F_i.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// The URDF links lumped into this body, the chain link first.
    pub links: Vec<String>,
    /// Their combined inertia about the origin of F_i. Hypothesis H2a uses it as "the link inertia
    /// about the current axis": a URDF often splits one rigid link into several (flange, tool frames),
    /// so the link is everything joint i moves rigidly, without the links beyond the next joint.
    pub inertia: RigidInertia,
}

/// A serial chain of revolute, continuous and prismatic joints between a base link and a TCP link,
/// with the inertia each joint moves. One model serves every computation of esg.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    pub(crate) name: String,
    pub(crate) base_link: String,
    pub(crate) tcp_link: String,
    pub(crate) joints: Vec<Joint>,
    pub(crate) bodies: Vec<Body>,
    /// TCP link frame in the last joint frame.
    pub(crate) tcp_frame: Pose,
    /// TCP point in the TCP link frame.
    pub(crate) tcp_offset: Vector3<f64>,
}

impl Robot {
    /// Builds a chain from its parts; `bodies[i]` is moved by `joints[i]`.
    ///
    /// Most users load a URDF instead ([`Robot::from_urdf_file`]); this constructor serves robots
    /// described in code.
    pub fn from_parts(
        name: impl Into<String>,
        joints: Vec<Joint>,
        bodies: Vec<Body>,
        tcp_frame: Pose,
        tcp_offset: [f64; 3],
    ) -> Result<Self> {
        if joints.is_empty() {
            return Err(Error::NoMovableJoints { base: "base".into(), tcp: "tcp".into() });
        }
        if bodies.len() != joints.len() {
            return Err(Error::WrongLength { what: "bodies".into(), expected: joints.len(), got: bodies.len() });
        }
        ensure_finite("TCP offset", &tcp_offset)?;
        Ok(Self {
            name: name.into(),
            base_link: "base".into(),
            tcp_link: "tcp".into(),
            joints,
            bodies,
            tcp_frame,
            tcp_offset: Vector3::from(tcp_offset),
        })
    }

    /// Robot name from the URDF.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of movable joints n.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The movable joints, base to TCP.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The body moved by each joint.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Joint names, base to TCP.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Base link name.
    pub fn base_link(&self) -> &str {
        &self.base_link
    }

    /// TCP link name.
    pub fn tcp_link(&self) -> &str {
        &self.tcp_link
    }

    /// TCP point in the TCP link frame.
    pub fn tcp_offset(&self) -> [f64; 3] {
        self.tcp_offset.into()
    }

    /// Total mass moved by the chain (every body) \[kg\].
    pub fn moving_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertia.mass).sum()
    }

    /// Motor velocity limits θ̇max: `overrides` when given (one value for all joints, or one per joint),
    /// else the URDF `<limit velocity>`; every value must be positive and finite.
    pub fn motor_velocity_limits(&self, overrides: Option<&[f64]>) -> Result<Vec<f64>> {
        let limits = match overrides {
            Some(v) => broadcast("motor velocity limits", v, self.dof())?,
            None => self
                .joints
                .iter()
                .map(|j| j.velocity_limit.ok_or_else(|| Error::MissingVelocityLimit { joint: j.name.clone() }))
                .collect::<Result<Vec<_>>>()?,
        };
        ensure_positive("motor velocity limit", &limits)?;
        for (joint, &limit) in self.joints.iter().zip(&limits) {
            if !supported_range::MOTOR_VELOCITY.contains(limit) {
                supported_range::MOTOR_VELOCITY.check(&format!("motor velocity limit of joint '{}'", joint.name), &[limit])?;
            }
        }
        Ok(limits)
    }

    /// Checks a joint position vector: n finite values, angles and prismatic positions within
    /// [`supported_range::ANGLE`] and [`supported_range::LENGTH`].
    pub fn check_configuration(&self, q: &[f64]) -> Result<()> {
        ensure_len("joint positions q", q, self.dof())?;
        ensure_finite("joint position", q)?;
        for (joint, &value) in self.joints.iter().zip(q) {
            let range = if joint.kind.is_rotational() { supported_range::ANGLE } else { supported_range::LENGTH };
            if !range.contains(value) {
                range.check(&format!("position of joint '{}'", joint.name), &[value])?;
            }
        }
        Ok(())
    }
}

/// One value for every joint, or one value per joint.
pub(crate) fn broadcast(what: &str, values: &[f64], n: usize) -> Result<Vec<f64>> {
    ensure_finite(what, values)?;
    match values.len() {
        1 => Ok(vec![values[0]; n]),
        len if len == n => Ok(values.to_vec()),
        got => Err(Error::WrongLength { what: format!("{what} (one value, or one per joint)"), expected: n, got }),
    }
}

/// Every value strictly positive.
pub(crate) fn ensure_positive(what: &str, values: &[f64]) -> Result<()> {
    match values.iter().find(|&&v| v <= 0.0) {
        Some(&value) => Err(Error::OutOfRange { what: what.into(), requirement: "positive".into(), value }),
        None => Ok(()),
    }
}

/// Every value zero or positive.
pub(crate) fn ensure_non_negative(what: &str, values: &[f64]) -> Result<()> {
    match values.iter().find(|&&v| v < 0.0) {
        Some(&value) => Err(Error::OutOfRange { what: what.into(), requirement: "non-negative".into(), value }),
        None => Ok(()),
    }
}
