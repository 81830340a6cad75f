//! glam (feature `glam`). glam's quaternions are (x, y, z, w) = (λ, μ, ν, ρ),
//! scalar last like ours, and its matrices act on column vectors with the
//! same active convention; glam stores matrices column-major, which the
//! conversions handle (a glam matrix and the rotcore value it came from
//! rotate every vector the same way).
//!
//! | rotcore | glam (f32) | glam (f64) |
//! |---|---|---|
//! | [`Vec3`] | `Vec3`, `Vec3A` | `DVec3` |
//! | [`Matrix3`] | `Mat3` | `DMat3` |
//! | [`Matrix4`] | `Mat4` | `DMat4` |
//! | [`Quaternion`] | `Quat`, `Mat3` | `DQuat`, `DMat3` |
//! | [`Rotation3`] | `Mat3`, `Quat` | `DMat3`, `DQuat` |
//! | [`RigidTransform`] | `Affine3A`, `Mat4` | `DAffine3`, `DMat4` |

use super::{rigid_from_matrix4, rigid_from_parts};
use crate::{Matrix3, Matrix4, Quaternion, RigidTransform, Rotation3, RotationError, Vec3};

macro_rules! glam_interop {
    ($t:ty, $vec:ty, $quat:ty, $mat:ty, $mat4:ty) => {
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
        impl From<Matrix3<$t>> for $mat {
            fn from(m: Matrix3<$t>) -> Self {
                // glam is column-major: its columns are our columns.
                <$mat>::from_cols(m.col(0).into(), m.col(1).into(), m.col(2).into())
            }
        }
        impl From<$mat> for Matrix3<$t> {
            fn from(m: $mat) -> Self {
                Matrix3::from_cols(m.x_axis.into(), m.y_axis.into(), m.z_axis.into())
            }
        }
        impl From<Matrix4<$t>> for $mat4 {
            fn from(m: Matrix4<$t>) -> Self {
                <$mat4>::from_cols_array_2d(&Matrix4::transpose(&m).m)
            }
        }
        impl From<$mat4> for Matrix4<$t> {
            fn from(m: $mat4) -> Self {
                Matrix4::from_rows(m.to_cols_array_2d()).transpose()
            }
        }
        impl From<Quaternion<$t>> for $quat {
            fn from(q: Quaternion<$t>) -> Self {
                <$quat>::from_xyzw(q.lambda(), q.mu(), q.nu(), q.rho())
            }
        }
        impl TryFrom<$quat> for Quaternion<$t> {
            type Error = RotationError;
            /// Checked: finite and unit within `Real::TOLERANCE`.
            fn try_from(q: $quat) -> Result<Self, Self::Error> {
                Quaternion::try_new(q.x, q.y, q.z, q.w)
            }
        }
        impl From<Quaternion<$t>> for $mat {
            fn from(q: Quaternion<$t>) -> Self {
                q.to_matrix().into()
            }
        }
        impl TryFrom<$mat> for Quaternion<$t> {
            type Error = RotationError;
            /// Checked: finite, orthogonal within `Real::TOLERANCE`, proper.
            fn try_from(m: $mat) -> Result<Self, Self::Error> {
                Rotation3::try_from(m).map(|r| r.to_quaternion())
            }
        }
        impl From<Rotation3<$t>> for $mat {
            fn from(r: Rotation3<$t>) -> Self {
                (*r.matrix()).into()
            }
        }
        impl TryFrom<$mat> for Rotation3<$t> {
            type Error = RotationError;
            /// Checked: finite, orthogonal within `Real::TOLERANCE`, proper.
            fn try_from(m: $mat) -> Result<Self, Self::Error> {
                Rotation3::try_from_matrix(m.into())
            }
        }
        impl From<Rotation3<$t>> for $quat {
            fn from(r: Rotation3<$t>) -> Self {
                r.to_quaternion().into()
            }
        }
        impl TryFrom<$quat> for Rotation3<$t> {
            type Error = RotationError;
            /// Checked: finite and unit within `Real::TOLERANCE`.
            fn try_from(q: $quat) -> Result<Self, Self::Error> {
                Quaternion::try_from(q).map(|q| q.to_rotation())
            }
        }
        impl From<RigidTransform<$t>> for $mat4 {
            fn from(t: RigidTransform<$t>) -> Self {
                t.to_matrix4().into()
            }
        }
        impl TryFrom<$mat4> for RigidTransform<$t> {
            type Error = RotationError;
            /// Checked: last row (0, 0, 0, 1), upper-left block a proper
            /// rotation, all finite.
            fn try_from(m: $mat4) -> Result<Self, Self::Error> {
                rigid_from_matrix4(&m.into())
            }
        }
    };
}

glam_interop!(f32, glam::Vec3, glam::Quat, glam::Mat3, glam::Mat4);
glam_interop!(f64, glam::DVec3, glam::DQuat, glam::DMat3, glam::DMat4);

impl From<Vec3<f32>> for glam::Vec3A {
    fn from(v: Vec3<f32>) -> Self {
        glam::Vec3A::new(v.x, v.y, v.z)
    }
}
impl From<glam::Vec3A> for Vec3<f32> {
    fn from(v: glam::Vec3A) -> Self {
        Vec3::new(v.x, v.y, v.z)
    }
}

impl From<RigidTransform<f32>> for glam::Affine3A {
    fn from(t: RigidTransform<f32>) -> Self {
        glam::Affine3A::from_rotation_translation(t.rotation.into(), t.translation.into())
    }
}
impl TryFrom<glam::Affine3A> for RigidTransform<f32> {
    type Error = RotationError;
    /// Checked: the linear part must be a proper rotation (no scale or
    /// shear), all finite.
    fn try_from(a: glam::Affine3A) -> Result<Self, Self::Error> {
        rigid_from_parts(glam::Mat3::from(a.matrix3).into(), a.translation.into())
    }
}
impl From<RigidTransform<f64>> for glam::DAffine3 {
    fn from(t: RigidTransform<f64>) -> Self {
        glam::DAffine3::from_rotation_translation(t.rotation.into(), t.translation.into())
    }
}
impl TryFrom<glam::DAffine3> for RigidTransform<f64> {
    type Error = RotationError;
    /// Checked: the linear part must be a proper rotation (no scale or
    /// shear), all finite.
    fn try_from(a: glam::DAffine3) -> Result<Self, Self::Error> {
        rigid_from_parts(a.matrix3.into(), a.translation.into())
    }
}
