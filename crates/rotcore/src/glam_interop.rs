//! Conversions to and from glam's types (feature `glam`). glam's quaternions
//! are (x, y, z, w) = (λ, μ, ν, ρ) with the same active convention.

use crate::{Matrix3, Quaternion, Rotation3, Vec3};

macro_rules! glam_interop {
    ($t:ty, $vec:ty, $quat:ty, $mat:ty) => {
        impl From<Vec3<$t>> for $vec {
            fn from(v: Vec3<$t>) -> Self {
                <$vec>::new(v.x, v.y, v.z)
            }
        }
        impl From<$vec> for Vec3<$t> {
            fn from(v: $vec) -> Self {
                Vec3::new(v.x, v.y, v.z)
            }
        }
        impl From<Quaternion<$t>> for $quat {
            fn from(q: Quaternion<$t>) -> Self {
                <$quat>::from_xyzw(q.lambda(), q.mu(), q.nu(), q.rho())
            }
        }
        impl TryFrom<$quat> for Quaternion<$t> {
            type Error = crate::RotationError;
            fn try_from(q: $quat) -> Result<Self, Self::Error> {
                Quaternion::try_new(q.x, q.y, q.z, q.w)
            }
        }
        impl From<Rotation3<$t>> for $mat {
            fn from(r: Rotation3<$t>) -> Self {
                // glam is column-major: columns are our matrix's columns.
                let m = r.matrix();
                <$mat>::from_cols(m.col(0).into(), m.col(1).into(), m.col(2).into())
            }
        }
        impl From<$mat> for Matrix3<$t> {
            fn from(m: $mat) -> Self {
                Matrix3::from_cols(m.x_axis.into(), m.y_axis.into(), m.z_axis.into())
            }
        }
    };
}

glam_interop!(f32, glam::Vec3, glam::Quat, glam::Mat3);
glam_interop!(f64, glam::DVec3, glam::DQuat, glam::DMat3);
