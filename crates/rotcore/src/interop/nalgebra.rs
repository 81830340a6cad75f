//! nalgebra (feature `nalgebra`). nalgebra's `Quaternion::new(w, i, j, k)`
//! takes the scalar **first**, but stores `coords = (i, j, k, w)` scalar
//! last like ours; the conversions go through the named parts, never the
//! argument order. nalgebra's matrices act on column vectors with the same
//! active convention, and `Isometry3` is `p ↦ R p + t` like
//! [`RigidTransform`].
//!
//! | rotcore | nalgebra |
//! |---|---|
//! | [`Vec3`] | `Vector3`, `Point3` |
//! | [`Matrix3`] | `Matrix3` |
//! | [`Matrix4`] | `Matrix4` |
//! | [`Quaternion`] | `UnitQuaternion`, `Rotation3` |
//! | [`Rotation3`] | `Rotation3`, `UnitQuaternion` |
//! | [`RigidTransform`] | `Isometry3` |

use crate::{Matrix3, Matrix4, Quaternion, RigidTransform, Rotation3, RotationError, Vec3};
use nalgebra as na;

macro_rules! nalgebra_interop {
    ($t:ty) => {
        impl From<Vec3<$t>> for na::Vector3<$t> {
            fn from(v: Vec3<$t>) -> Self {
                na::Vector3::new(v.x, v.y, v.z)
            }
        }
        impl From<na::Vector3<$t>> for Vec3<$t> {
            fn from(v: na::Vector3<$t>) -> Self {
                Vec3::new(v.x, v.y, v.z)
            }
        }
        impl From<Vec3<$t>> for na::Point3<$t> {
            fn from(v: Vec3<$t>) -> Self {
                na::Point3::new(v.x, v.y, v.z)
            }
        }
        impl From<na::Point3<$t>> for Vec3<$t> {
            fn from(p: na::Point3<$t>) -> Self {
                Vec3::new(p.x, p.y, p.z)
            }
        }
        impl From<Matrix3<$t>> for na::Matrix3<$t> {
            fn from(m: Matrix3<$t>) -> Self {
                na::Matrix3::from_fn(|i, j| m.m[i][j])
            }
        }
        impl From<na::Matrix3<$t>> for Matrix3<$t> {
            fn from(m: na::Matrix3<$t>) -> Self {
                Matrix3::from_rows(core::array::from_fn(|i| {
                    core::array::from_fn(|j| m[(i, j)])
                }))
            }
        }
        impl From<Matrix4<$t>> for na::Matrix4<$t> {
            fn from(m: Matrix4<$t>) -> Self {
                na::Matrix4::from_fn(|i, j| m.m[i][j])
            }
        }
        impl From<na::Matrix4<$t>> for Matrix4<$t> {
            fn from(m: na::Matrix4<$t>) -> Self {
                Matrix4::from_rows(core::array::from_fn(|i| {
                    core::array::from_fn(|j| m[(i, j)])
                }))
            }
        }

        impl From<Quaternion<$t>> for na::UnitQuaternion<$t> {
            fn from(q: Quaternion<$t>) -> Self {
                // Scalar first in nalgebra's constructor.
                na::UnitQuaternion::new_unchecked(na::Quaternion::new(
                    q.rho(),
                    q.lambda(),
                    q.mu(),
                    q.nu(),
                ))
            }
        }
        impl TryFrom<na::UnitQuaternion<$t>> for Quaternion<$t> {
            type Error = RotationError;
            /// Checked: finite and unit within `Real::TOLERANCE` (a
            /// `Unit::new_unchecked` value need not be unit).
            fn try_from(q: na::UnitQuaternion<$t>) -> Result<Self, Self::Error> {
                Quaternion::try_new(q.i, q.j, q.k, q.w)
            }
        }
        impl From<Rotation3<$t>> for na::Rotation3<$t> {
            fn from(r: Rotation3<$t>) -> Self {
                na::Rotation3::from_matrix_unchecked((*r.matrix()).into())
            }
        }
        impl TryFrom<na::Rotation3<$t>> for Rotation3<$t> {
            type Error = RotationError;
            /// Checked: finite, orthogonal within `Real::TOLERANCE`, proper.
            fn try_from(r: na::Rotation3<$t>) -> Result<Self, Self::Error> {
                Rotation3::try_from_matrix((*r.matrix()).into())
            }
        }
        impl From<Rotation3<$t>> for na::UnitQuaternion<$t> {
            fn from(r: Rotation3<$t>) -> Self {
                r.to_quaternion().into()
            }
        }
        impl TryFrom<na::UnitQuaternion<$t>> for Rotation3<$t> {
            type Error = RotationError;
            /// Checked: finite and unit within `Real::TOLERANCE`.
            fn try_from(q: na::UnitQuaternion<$t>) -> Result<Self, Self::Error> {
                Quaternion::try_from(q).map(|q| q.to_rotation())
            }
        }
        impl From<Quaternion<$t>> for na::Rotation3<$t> {
            fn from(q: Quaternion<$t>) -> Self {
                q.to_rotation().into()
            }
        }
        impl TryFrom<na::Rotation3<$t>> for Quaternion<$t> {
            type Error = RotationError;
            /// Checked: finite, orthogonal within `Real::TOLERANCE`, proper.
            fn try_from(r: na::Rotation3<$t>) -> Result<Self, Self::Error> {
                Rotation3::try_from(r).map(|r| r.to_quaternion())
            }
        }
        impl From<RigidTransform<$t>> for na::Isometry3<$t> {
            fn from(t: RigidTransform<$t>) -> Self {
                na::Isometry3::from_parts(
                    na::Translation3::new(t.translation.x, t.translation.y, t.translation.z),
                    t.rotation.into(),
                )
            }
        }
        impl TryFrom<na::Isometry3<$t>> for RigidTransform<$t> {
            type Error = RotationError;
            /// Checked: finite, unit rotation within `Real::TOLERANCE`.
            fn try_from(iso: na::Isometry3<$t>) -> Result<Self, Self::Error> {
                let t = iso.translation.vector;
                crate::error::check_finite("translation", &[t.x, t.y, t.z])?;
                Ok(RigidTransform::new(iso.rotation.try_into()?, t.into()))
            }
        }
    };
}

nalgebra_interop!(f32);
nalgebra_interop!(f64);
