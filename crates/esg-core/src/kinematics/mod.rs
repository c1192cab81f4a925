//! Forward kinematics and the geometric Jacobian, generic over the scalar type.

pub(crate) mod forward;
pub(crate) mod jacobian;
