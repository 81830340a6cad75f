//! The proper rotation matrix (SPEC.md §1–2): construction, checks,
//! conversion, composition and vector rotation.

use crate::error::check_finite;
use crate::nearest::nearest_rotation_quaternion;
use crate::{AxisAngle, Matrix3, Quaternion, Real, RotationError, Vec3};
use core::ops::Mul;

/// A proper orthogonal 3×3 matrix (det = +1), **active**: `v' = R v` turns
/// the object with the axes fixed. Rows are the new axes expressed on the old
/// ones (SPEC.md §1). `R2 * R1` applies `R1` first. The passive reading of the
/// same physical rotation is [`Rotation3::inverse`] (the transpose).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Rotation3<T> {
    m: Matrix3<T>,
}

impl<T: Real> Default for Rotation3<T> {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl<T: Real> Rotation3<T> {
    /// The identity.
    pub const IDENTITY: Self = Self {
        m: Matrix3::IDENTITY,
    };

    /// Checked constructor: finite, orthogonal within [`Real::TOLERANCE`]
    /// (max |MᵀM − I|) and proper.
    ///
    /// # Errors
    /// [`RotationError::NonFinite`], [`RotationError::NotOrthogonal`] (with
    /// the deviation) or [`RotationError::Improper`].
    pub fn try_from_matrix(m: Matrix3<T>) -> Result<Self, RotationError> {
        Self::try_from_matrix_with_tolerance(m, T::TOLERANCE)
    }

    /// As [`Rotation3::try_from_matrix`] with an explicit tolerance.
    ///
    /// # Errors
    /// As [`Rotation3::try_from_matrix`].
    pub fn try_from_matrix_with_tolerance(
        m: Matrix3<T>,
        tolerance: T,
    ) -> Result<Self, RotationError> {
        let o = crate::Orthogonal3::try_from_matrix_with_tolerance(m, tolerance)?;
        o.try_into_proper()
    }

    /// Checked constructor from nine numbers, row-major.
    ///
    /// # Errors
    /// As [`Rotation3::try_from_matrix`].
    pub fn try_from_row_major(a: [T; 9]) -> Result<Self, RotationError> {
        Self::try_from_matrix(Matrix3::from_row_major(a))
    }

    /// Wraps a matrix the caller guarantees to be a proper rotation.
    #[must_use]
    pub const fn from_matrix_unchecked(m: Matrix3<T>) -> Self {
        Self { m }
    }

    /// The proper rotation nearest to `m` in the Frobenius norm, however far
    /// `m` is from orthogonal (quaternion eigenvector method). An improper
    /// input gives the nearest *proper* rotation.
    ///
    /// # Errors
    /// [`RotationError::NonFinite`]; [`RotationError::Zero`] for a matrix of
    /// all zeros.
    pub fn try_nearest(m: &Matrix3<T>) -> Result<Self, RotationError> {
        check_finite("matrix", &m.to_row_major())?;
        if m.m.iter().flatten().all(|e| *e == T::ZERO) {
            return Err(RotationError::Zero { what: "matrix" });
        }
        Ok(nearest_rotation_quaternion(m).to_rotation())
    }

    /// Primitive rotation through `angle` about reference axis `axis`
    /// (0 = X, 1 = Y, 2 = Z), the Rx, Ry, Rz of SPEC.md §3.
    ///
    /// # Panics
    /// If `axis > 2`.
    #[must_use]
    pub fn about_reference_axis(axis: usize, angle: T) -> Self {
        assert!(axis < 3, "reference axis index must be 0, 1 or 2");
        let (s, c) = angle.sin_cos();
        let (j, k) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut m = Matrix3::IDENTITY;
        m.m[j][j] = c;
        m.m[k][k] = c;
        m.m[j][k] = -s;
        m.m[k][j] = s;
        Self { m }
    }

    /// Rx(θ).
    #[must_use]
    pub fn about_x(angle: T) -> Self {
        Self::about_reference_axis(0, angle)
    }
    /// Ry(θ).
    #[must_use]
    pub fn about_y(angle: T) -> Self {
        Self::about_reference_axis(1, angle)
    }
    /// Rz(θ).
    #[must_use]
    pub fn about_z(angle: T) -> Self {
        Self::about_reference_axis(2, angle)
    }

    /// The underlying matrix.
    #[must_use]
    pub const fn matrix(&self) -> &Matrix3<T> {
        &self.m
    }
    /// Element `a_IJ`: the cosine between new axis I and old axis J.
    #[must_use]
    pub const fn element(&self, i: usize, j: usize) -> T {
        self.m.m[i][j]
    }
    /// The inverse = transpose (the passive reading).
    #[must_use]
    pub fn inverse(&self) -> Self {
        Self {
            m: self.m.transpose(),
        }
    }
    /// `self · o` = `self * o`: `o` is applied first, then `self`.
    #[must_use]
    pub fn after(&self, o: &Self) -> Self {
        Self {
            m: self.m.mul_mat(&o.m),
        }
    }
    /// `next · self` = `next * self`: `self` is applied first, then `next`.
    #[must_use]
    pub fn then(&self, next: &Self) -> Self {
        next.after(self)
    }
    /// Rotates a vector: `R v`.
    #[must_use]
    #[inline]
    pub fn rotate(&self, v: Vec3<T>) -> Vec3<T> {
        self.m.mul_vec(v)
    }
    /// The unit quaternion (λ, μ, ν, ρ) with ρ ≥ 0, by Shepperd's method
    /// (accurate at θ = π and near it).
    #[must_use]
    pub fn to_quaternion(&self) -> Quaternion<T> {
        Quaternion::from_orthonormal_matrix(&self.m)
    }
    /// Axis and angle, θ in [0, π] (through the quaternion, so accurate near π).
    #[must_use]
    pub fn to_axis_angle(&self) -> AxisAngle<T> {
        AxisAngle::from_quaternion(&self.to_quaternion())
    }
    /// The axial vector `v_I = ε_Ijk a_jk = −2 sin θ (l, m, n)` of SPEC.md §2
    /// (tiny near θ = 0 and θ = π, which is why conversions do not use it alone).
    #[must_use]
    pub fn axial_vector(&self) -> Vec3<T> {
        let a = &self.m.m;
        Vec3::new(a[1][2] - a[2][1], a[2][0] - a[0][2], a[0][1] - a[1][0])
    }
    /// Converts to another scalar type (re-projected to exactly orthogonal
    /// through the quaternion).
    #[must_use]
    pub fn cast<U: Real>(&self) -> Rotation3<U> {
        self.to_quaternion().cast::<U>().to_rotation()
    }
}

impl<T: Real> Quaternion<T> {
    /// The rotation matrix of SPEC.md §6.
    #[must_use]
    pub fn to_rotation(&self) -> Rotation3<T> {
        Rotation3::from_matrix_unchecked(self.to_matrix())
    }
}

impl<T: Real> Mul for Rotation3<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        self.after(&o)
    }
}
impl<T: Real> Mul<Vec3<T>> for Rotation3<T> {
    type Output = Vec3<T>;
    fn mul(self, v: Vec3<T>) -> Vec3<T> {
        self.rotate(v)
    }
}
impl<T: Real> TryFrom<Matrix3<T>> for Rotation3<T> {
    type Error = RotationError;
    fn try_from(m: Matrix3<T>) -> Result<Self, RotationError> {
        Self::try_from_matrix(m)
    }
}
impl<T: Real> From<Rotation3<T>> for Matrix3<T> {
    fn from(r: Rotation3<T>) -> Self {
        r.m
    }
}
