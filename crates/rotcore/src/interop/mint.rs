//! mint (feature `mint`), the interchange types many math and graphics
//! crates accept. `mint::Quaternion` is `{ v: (x, y, z), s }` = (λ, μ, ν, ρ);
//! `RowMatrix*` holds rows and `ColumnMatrix*` columns, and both convert to
//! the same rotcore matrix (rows are rows, columns are columns).
//!
//! | rotcore | mint |
//! |---|---|
//! | [`Vec3`] | `Vector3`, `Point3` |
//! | [`Matrix3`] | `RowMatrix3`, `ColumnMatrix3` |
//! | [`Matrix4`] | `RowMatrix4`, `ColumnMatrix4` |
//! | [`Quaternion`] | `Quaternion` |
//! | [`Rotation3`] | `RowMatrix3`, `ColumnMatrix3` |
//! | [`RigidTransform`] | `RowMatrix4`, `ColumnMatrix4` |

use super::rigid_from_matrix4;
use crate::{Matrix3, Matrix4, Quaternion, Real, RigidTransform, Rotation3, RotationError, Vec3};

impl<T: Real> From<Vec3<T>> for mint::Vector3<T> {
    fn from(v: Vec3<T>) -> Self {
        v.to_array().into()
    }
}
impl<T: Real> From<mint::Vector3<T>> for Vec3<T> {
    fn from(v: mint::Vector3<T>) -> Self {
        Vec3::new(v.x, v.y, v.z)
    }
}
impl<T: Real> From<Vec3<T>> for mint::Point3<T> {
    fn from(v: Vec3<T>) -> Self {
        v.to_array().into()
    }
}
impl<T: Real> From<mint::Point3<T>> for Vec3<T> {
    fn from(v: mint::Point3<T>) -> Self {
        Vec3::new(v.x, v.y, v.z)
    }
}

impl<T: Real> From<Matrix3<T>> for mint::RowMatrix3<T> {
    fn from(m: Matrix3<T>) -> Self {
        m.m.into()
    }
}
impl<T: Real> From<mint::RowMatrix3<T>> for Matrix3<T> {
    fn from(m: mint::RowMatrix3<T>) -> Self {
        Matrix3::from_rows(m.into())
    }
}
impl<T: Real> From<Matrix3<T>> for mint::ColumnMatrix3<T> {
    fn from(m: Matrix3<T>) -> Self {
        m.transpose().m.into()
    }
}
impl<T: Real> From<mint::ColumnMatrix3<T>> for Matrix3<T> {
    fn from(m: mint::ColumnMatrix3<T>) -> Self {
        Matrix3::from_rows(m.into()).transpose()
    }
}
impl<T: Real> From<Matrix4<T>> for mint::RowMatrix4<T> {
    fn from(m: Matrix4<T>) -> Self {
        m.m.into()
    }
}
impl<T: Real> From<mint::RowMatrix4<T>> for Matrix4<T> {
    fn from(m: mint::RowMatrix4<T>) -> Self {
        Matrix4::from_rows(m.into())
    }
}
impl<T: Real> From<Matrix4<T>> for mint::ColumnMatrix4<T> {
    fn from(m: Matrix4<T>) -> Self {
        m.transpose().m.into()
    }
}
impl<T: Real> From<mint::ColumnMatrix4<T>> for Matrix4<T> {
    fn from(m: mint::ColumnMatrix4<T>) -> Self {
        Matrix4::from_rows(m.into()).transpose()
    }
}

impl<T: Real> From<Quaternion<T>> for mint::Quaternion<T> {
    fn from(q: Quaternion<T>) -> Self {
        mint::Quaternion {
            v: q.vector().into(),
            s: q.rho(),
        }
    }
}
impl<T: Real> TryFrom<mint::Quaternion<T>> for Quaternion<T> {
    type Error = RotationError;
    /// Checked: finite and unit within [`Real::TOLERANCE`].
    fn try_from(q: mint::Quaternion<T>) -> Result<Self, Self::Error> {
        Quaternion::try_new(q.v.x, q.v.y, q.v.z, q.s)
    }
}

macro_rules! rotation_matrix {
    ($mint:ident) => {
        impl<T: Real> From<Rotation3<T>> for mint::$mint<T> {
            fn from(r: Rotation3<T>) -> Self {
                (*r.matrix()).into()
            }
        }
        impl<T: Real> TryFrom<mint::$mint<T>> for Rotation3<T> {
            type Error = RotationError;
            /// Checked: finite, orthogonal within [`Real::TOLERANCE`], proper.
            fn try_from(m: mint::$mint<T>) -> Result<Self, Self::Error> {
                Rotation3::try_from_matrix(m.into())
            }
        }
    };
}
rotation_matrix!(RowMatrix3);
rotation_matrix!(ColumnMatrix3);

macro_rules! rigid_matrix {
    ($mint:ident) => {
        impl<T: Real> From<RigidTransform<T>> for mint::$mint<T> {
            fn from(t: RigidTransform<T>) -> Self {
                t.to_matrix4().into()
            }
        }
        impl<T: Real> TryFrom<mint::$mint<T>> for RigidTransform<T> {
            type Error = RotationError;
            /// Checked: last row (0, 0, 0, 1), upper-left block a proper
            /// rotation, all finite.
            fn try_from(m: mint::$mint<T>) -> Result<Self, Self::Error> {
                rigid_from_matrix4(&m.into())
            }
        }
    };
}
rigid_matrix!(RowMatrix4);
rigid_matrix!(ColumnMatrix4);
