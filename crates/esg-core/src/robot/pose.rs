//! Rigid transforms, generic over the scalar type.

use nalgebra::{Matrix3, RealField, Vector3};

/// A rigid transform `x ↦ R x + p`, generic over the scalar so that kinematics and dynamics can be
/// evaluated with dual numbers for forward-mode derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose<T: RealField + Copy = f64> {
    /// Rotation matrix R.
    pub rotation: Matrix3<T>,
    /// Translation p.
    pub translation: Vector3<T>,
}

impl<T: RealField + Copy> Pose<T> {
    /// The identity transform.
    pub fn identity() -> Self {
        Self { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }

    /// A pure translation.
    pub fn from_translation(translation: Vector3<T>) -> Self {
        Self { rotation: Matrix3::identity(), translation }
    }

    /// A rotation by `angle` about the unit `axis` (Rodrigues' formula
    /// R = I + sin(a) \[k\]× + (1 − cos(a)) \[k\]×²).
    pub fn from_axis_angle(axis: &Vector3<T>, angle: T) -> Self {
        let (s, c) = (angle.sin(), angle.cos());
        let v = T::one() - c;
        let (x, y, z) = (axis.x, axis.y, axis.z);
        #[rustfmt::skip]
        let rotation = Matrix3::new(
            c + v * x * x,     v * x * y - s * z, v * x * z + s * y,
            v * x * y + s * z, c + v * y * y,     v * y * z - s * x,
            v * x * z - s * y, v * y * z + s * x, c + v * z * z,
        );
        Self { rotation, translation: Vector3::zeros() }
    }

    /// The URDF `<origin xyz rpy>`: R = Rz(yaw) Ry(pitch) Rx(roll), then the translation.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let c = |x: f64| nalgebra::convert::<f64, T>(x);
        let rot = nalgebra::Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        Self { rotation: rot.matrix().map(c), translation: Vector3::new(c(xyz[0]), c(xyz[1]), c(xyz[2])) }
    }

    /// Composition `self ∘ other` (apply `other` first).
    pub fn compose(&self, other: &Self) -> Self {
        Self { rotation: self.rotation * other.rotation, translation: self.rotation * other.translation + self.translation }
    }

    /// Applies the transform to a point.
    pub fn transform_point(&self, p: &Vector3<T>) -> Vector3<T> {
        self.rotation * p + self.translation
    }

    /// The 4×4 homogeneous matrix.
    pub fn to_homogeneous(&self) -> nalgebra::Matrix4<T> {
        let mut h = nalgebra::Matrix4::identity();
        h.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        h.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        h
    }
}

impl Pose<f64> {
    /// The same transform in another scalar type (e.g. dual numbers).
    pub fn cast<S: RealField + Copy>(&self) -> Pose<S> {
        Pose { rotation: self.rotation.map(nalgebra::convert), translation: self.translation.map(nalgebra::convert) }
    }
}
