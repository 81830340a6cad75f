//! A rigid transform (rotation then translation) and its homogeneous 4×4 form.

use crate::{Matrix4, Quaternion, Real, Vec3};
use core::ops::Mul;

/// `p ↦ R p + t`: the rotation first, then the translation (active reading).
///
/// `b * a` applies `a` first. [`RigidTransform::inverse`] is the passive
/// reading, `p ↦ Rᵀ (p − t)`.
///
/// # Examples
///
/// ```
/// use rotcore::{Quaternion, RigidTransform, Vec3};
/// // p ↦ R p + t: the rotation first, then the translation.
/// let q = Quaternion::try_from_axis_angle(Vec3::Z, 90f64.to_radians())?;
/// let a = RigidTransform::new(q, Vec3::new(1.0, 0.0, 0.0));
/// assert!((a.transform_point(Vec3::X) - Vec3::new(1.0, 1.0, 0.0)).norm() < 1e-15);
/// assert!((a.transform_vector(Vec3::X) - Vec3::Y).norm() < 1e-15); // not translated
/// // `a.then(&b)` applies a first; it is the product b * a.
/// let b = RigidTransform::new(Quaternion::IDENTITY, Vec3::new(0.0, 0.0, 5.0));
/// let p = Vec3::new(0.5, -1.0, 2.0);
/// assert!((a.then(&b).transform_point(p) - b.transform_point(a.transform_point(p))).norm() < 1e-14);
/// // Turning about a centre keeps the centre where it is.
/// let c = Vec3::new(3.0, 4.0, 5.0);
/// let about = RigidTransform::rotation_about_point(q, c);
/// assert!((about.transform_point(c) - c).norm() < 1e-14);
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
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
    pub fn rotation_about_point(rotation: Quaternion<T>, centre: Vec3<T>) -> Self {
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
    /// `next · self` = `next * self`: `self` is applied first, then `next`.
    #[must_use]
    pub fn then(&self, next: &Self) -> Self {
        next.after(self)
    }
    /// `self · o` = `self * o`: `o` is applied first, then `self`.
    #[must_use]
    pub fn after(&self, o: &Self) -> Self {
        Self::new(
            self.rotation * o.rotation,
            self.rotation.rotate(o.translation) + self.translation,
        )
    }
    /// The three rows `[R | t]` of the affine map: `rows[i] = [R_i0, R_i1,
    /// R_i2, t_i]`. This is the one packing every consumer (the 4×4 form,
    /// the GPU records) is built from.
    #[must_use]
    pub fn to_rows(&self) -> [[T; 4]; 3] {
        let r = self.rotation.to_matrix();
        let t = self.translation.to_array();
        core::array::from_fn(|i| [r.m[i][0], r.m[i][1], r.m[i][2], t[i]])
    }
    /// The homogeneous 4×4 matrix [[R, t], [0, 1]].
    #[must_use]
    pub fn to_matrix4(&self) -> Matrix4<T> {
        Matrix4::from_affine_rows(self.to_rows())
    }
}

impl<T: Real> Mul for RigidTransform<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        self.after(&o)
    }
}
