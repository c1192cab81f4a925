//! Forward kinematics and the geometric Jacobian, generic over the scalar type.

mod forward;
mod jacobian;
