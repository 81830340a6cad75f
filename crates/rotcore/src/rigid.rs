//! A rigid transform (rotation then translation) and its homogeneous 4×4 form.

use crate::{Matrix4, Quaternion, Real, Vec3};
use core::ops::Mul;

/// `p ↦ R p + t`: the rotation first, then the translation (active reading).
///
/// `b * a` applies `a` first. [`RigidTransform::inverse`] is the passive
/// reading, `p ↦ Rᵀ (p − t)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidTransform<T> {
    /// The rotation.
    pub rotation: Quaternion<T>,
    /// The translation, applied after the rotation.
    pub translation: Vec3<T>,
}

impl<T: Real> Default for RigidTransform<T> {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl<T: Real> RigidTransform<T> {
    /// The identity transform.
    pub const IDENTITY: Self = Self {
        rotation: Quaternion::IDENTITY,
        translation: Vec3::ZERO,
    };
    /// Builds from a rotation and a translation.
    #[must_use]
    pub const fn new(rotation: Quaternion<T>, translation: Vec3<T>) -> Self {
        Self {
            rotation,
            translation,
        }
    }
    /// A pure rotation.
    #[must_use]
    pub const fn from_rotation(rotation: Quaternion<T>) -> Self {
        Self::new(rotation, Vec3::ZERO)
    }
    /// Rotation about the point `centre`: `p ↦ R (p − c) + c`.
    #[must_use]
    pub fn rotation_about(rotation: Quaternion<T>, centre: Vec3<T>) -> Self {
        Self::new(rotation, centre - rotation.rotate(centre))
    }
    /// Applies the transform to a point.
    #[must_use]
    #[inline]
    pub fn transform_point(&self, p: Vec3<T>) -> Vec3<T> {
        self.rotation.rotate(p) + self.translation
    }
    /// Applies only the rotation (directions are not translated).
    #[must_use]
    pub fn transform_vector(&self, v: Vec3<T>) -> Vec3<T> {
        self.rotation.rotate(v)
    }
    /// The inverse transform `p ↦ Rᵀ (p − t)`.
    #[must_use]
    pub fn inverse(&self) -> Self {
        let r = self.rotation.inverse();
        Self::new(r, -r.rotate(self.translation))
    }
    /// `self · o`: `o` first.
    #[must_use]
    pub fn compose(&self, o: &Self) -> Self {
        Self::new(
            self.rotation * o.rotation,
            self.rotation.rotate(o.translation) + self.translation,
        )
    }
    /// The homogeneous 4×4 matrix [[R, t], [0, 1]].
    #[must_use]
    pub fn to_matrix4(&self) -> Matrix4<T> {
        Matrix4::from_rotation_translation(&self.rotation.to_matrix(), self.translation)
    }
}

impl<T: Real> Mul for RigidTransform<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        self.compose(&o)
    }
}
