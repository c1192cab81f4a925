//! Spatial (6-D) motion and force vectors in world coordinates, Plücker coordinates about the world
//! origin (Featherstone, Rigid Body Dynamics Algorithms, ch. 2).

use nalgebra::{Matrix3, RealField, Vector3};

use crate::robot::{Pose, RigidInertia};

/// A twist: angular velocity ω and the velocity v of the body point at the world origin.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Motion<T: RealField + Copy> {
    pub angular: Vector3<T>,
    pub linear: Vector3<T>,
}

/// A wrench: moment n about the world origin and force f.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Force<T: RealField + Copy> {
    pub moment: Vector3<T>,
    pub force: Vector3<T>,
}

impl<T: RealField + Copy> Motion<T> {
    pub fn zero() -> Self {
        Self { angular: Vector3::zeros(), linear: Vector3::zeros() }
    }

    pub fn scaled(&self, s: T) -> Self {
        Self { angular: self.angular * s, linear: self.linear * s }
    }

    pub fn add(&self, o: &Self) -> Self {
        Self { angular: self.angular + o.angular, linear: self.linear + o.linear }
    }

    /// Motion cross product v ×ₘ m = (ω × ω₂, ω × v₂ + v × ω₂).
    pub fn cross_motion(&self, o: &Self) -> Self {
        Self { angular: self.angular.cross(&o.angular), linear: self.angular.cross(&o.linear) + self.linear.cross(&o.angular) }
    }

    /// Force cross product v ×_f f = (ω × n + v × f, ω × f).
    pub fn cross_force(&self, f: &Force<T>) -> Force<T> {
        Force { moment: self.angular.cross(&f.moment) + self.linear.cross(&f.force), force: self.angular.cross(&f.force) }
    }

    /// The power pairing mᵀ f = ω·n + v·f.
    pub fn dot(&self, f: &Force<T>) -> T {
        self.angular.dot(&f.moment) + self.linear.dot(&f.force)
    }
}

impl<T: RealField + Copy> Force<T> {
    pub fn zero() -> Self {
        Self { moment: Vector3::zeros(), force: Vector3::zeros() }
    }

    pub fn add(&self, o: &Self) -> Self {
        Self { moment: self.moment + o.moment, force: self.force + o.force }
    }
}

/// A body inertia in world coordinates about the world origin: mass m, first moment h = m c,
/// rotational inertia I_o. Sums of bodies add entry by entry (composite inertias).
#[derive(Clone, Copy, Debug)]
pub(crate) struct WorldInertia<T: RealField + Copy> {
    pub mass: T,
    pub first_moment: Vector3<T>,
    pub inertia_origin: Matrix3<T>,
}

impl<T: RealField + Copy> WorldInertia<T> {
    pub fn zero() -> Self {
        Self { mass: T::zero(), first_moment: Vector3::zeros(), inertia_origin: Matrix3::zeros() }
    }

    /// The body inertia `local` (about the origin of `frame`) in world coordinates.
    pub fn from_local(local: &RigidInertia, frame: &Pose<T>) -> Self {
        let mass: T = nalgebra::convert(local.mass);
        let com_local: Vector3<T> = local.com().map(nalgebra::convert);
        let inertia_com: Matrix3<T> = local.inertia_com().map(nalgebra::convert);
        let c = frame.transform_point(&com_local);
        let r = frame.rotation;
        let parallel = (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * mass;
        Self { mass, first_moment: c * mass, inertia_origin: r * inertia_com * r.transpose() + parallel }
    }

    pub fn add(&self, o: &Self) -> Self {
        Self {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            inertia_origin: self.inertia_origin + o.inertia_origin,
        }
    }

    /// The rate of change of this inertia when its body moves rigidly with the world twist
    /// (ω, v) (v the velocity of the body point at the world origin): a point p of the body moves at
    /// ṗ = ω × p + v, so ṁ = 0, ḣ = ω × h + m v and, from I_o = Σ mₚ(|p|² 1 − p pᵀ),
    ///
    /// ```text
    ///   İ_o = [ω]× I_o − I_o [ω]× + 2 (h · v) 1 − v hᵀ − h vᵀ.
    /// ```
    ///
    /// Linear in (m, h, I_o): applied to a rate (m = 0) it gives the rate of that rate under a second
    /// twist, as the second derivatives of `crate::workspace`'s joint tangents need.
    pub fn rate(&self, twist: &Motion<T>) -> Self {
        let (omega, v) = (twist.angular, twist.linear);
        let h = self.first_moment;
        let spin = omega.cross_matrix();
        let two: T = nalgebra::convert(2.0);
        Self {
            mass: T::zero(),
            first_moment: omega.cross(&h) + v * self.mass,
            inertia_origin: spin * self.inertia_origin - self.inertia_origin * spin + Matrix3::identity() * (two * h.dot(&v))
                - v * h.transpose()
                - h * v.transpose(),
        }
    }

    /// Momentum I·v = (I_o ω + h × v, m v + ω × h).
    pub fn apply(&self, m: &Motion<T>) -> Force<T> {
        Force {
            moment: self.inertia_origin * m.angular + self.first_moment.cross(&m.linear),
            force: m.linear * self.mass + m.angular.cross(&self.first_moment),
        }
    }
}

/// The world-frame motion subspace S_i of each joint, into `axes`: (z, p × z) for rotation about the
/// axis z through p, (0, z) for translation along z.
pub(crate) fn joint_axes_into<T: RealField + Copy>(robot: &crate::Robot, frames: &[Pose<T>], axes: &mut [Motion<T>]) {
    for ((joint, frame), out) in robot.joints().iter().zip(frames).zip(axes.iter_mut()) {
        let z: Vector3<T> = frame.rotation * joint.axis.into_inner().map(nalgebra::convert::<f64, T>);
        *out = if joint.kind.is_rotational() {
            Motion { angular: z, linear: frame.translation.cross(&z) }
        } else {
            Motion { angular: Vector3::zeros(), linear: z }
        };
    }
}

/// World inertia of every body at the given joint frames, into `inertias`.
pub(crate) fn body_inertias_into<T: RealField + Copy>(robot: &crate::Robot, frames: &[Pose<T>], inertias: &mut [WorldInertia<T>]) {
    for ((body, frame), out) in robot.bodies().iter().zip(frames).zip(inertias.iter_mut()) {
        *out = WorldInertia::from_local(&body.inertia, frame);
    }
}
