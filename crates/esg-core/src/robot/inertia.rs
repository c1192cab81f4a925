//! Rigid-body inertia about a frame origin, and the merging of bodies.

use nalgebra::{Matrix3, Vector3};

use super::Pose;

/// The inertia of a rigid body about the origin of the frame it is expressed in:
/// mass m, first moment h = m c (c the centre of mass) and rotational inertia about the origin
/// I_o = I_c + m (|c|² 1 − c cᵀ) (parallel-axis theorem). In this form inertias of bodies fixed to one
/// frame add entry by entry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidInertia {
    /// Mass m \[kg\].
    pub mass: f64,
    /// First moment of mass h = m c [kg m].
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin, in frame axes [kg m²].
    pub inertia_origin: Matrix3<f64>,
}

impl RigidInertia {
    /// No mass at all.
    pub fn zero() -> Self {
        Self { mass: 0.0, first_moment: Vector3::zeros(), inertia_origin: Matrix3::zeros() }
    }

    /// A body of mass `mass` with centre of mass `com` and rotational inertia `inertia_com` about the
    /// centre of mass (both in this frame).
    pub fn from_com(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Self {
        let parallel = (Matrix3::identity() * com.norm_squared() - com * com.transpose()) * mass;
        Self { mass, first_moment: com * mass, inertia_origin: inertia_com + parallel }
    }

    /// Centre of mass (the origin for a massless body).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// Rotational inertia about the centre of mass.
    pub fn inertia_com(&self) -> Matrix3<f64> {
        let c = self.com();
        self.inertia_origin - (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * self.mass
    }

    /// The same body expressed in the parent frame, where `pose` maps this frame into the parent:
    /// c' = R c + p, I_c' = R I_c Rᵀ.
    pub fn transformed(&self, pose: &Pose) -> Self {
        let r = pose.rotation;
        Self::from_com(self.mass, pose.transform_point(&self.com()), r * self.inertia_com() * r.transpose())
    }

    /// Two bodies rigidly joined (both in the same frame).
    pub fn merged(&self, other: &Self) -> Self {
        Self {
            mass: self.mass + other.mass,
            first_moment: self.first_moment + other.first_moment,
            inertia_origin: self.inertia_origin + other.inertia_origin,
        }
    }

    /// Inertia of the body about the line through the frame origin along the unit vector `axis`:
    /// aᵀ I_o a.
    pub fn inertia_about_axis(&self, axis: &Vector3<f64>) -> f64 {
        axis.dot(&(self.inertia_origin * axis))
    }
}
