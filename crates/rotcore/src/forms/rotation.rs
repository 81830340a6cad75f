//! The proper rotation matrix (docs/SPEC.md §1–2): construction, checks,
//! conversion, composition and vector rotation.

use crate::error::check_finite;
use crate::linalg::nearest::nearest_rotation_quaternion;
use crate::{AxisAngle, Matrix3, Quaternion, Real, RotationError, Vec3};
use core::ops::Mul;

/// A proper orthogonal 3×3 matrix (det = +1), **active**: `v' = R v` turns
/// the object with the axes fixed (docs/SPEC.md, Conventions and §1).
///
/// * Column J is the image `R e_J` of the J-th axis; element `(I, J)` is its
///   I-th component, the cosine between the fixed axis I and the rotated
///   axis J. Row I holds the I-th components of the three rotated axes.
/// * `R2 * R1` applies `R1` first; `r1.then(&r2)` is the same product.
/// * The passive reading — the axes turned by `R`, the object fixed — is
///   [`Rotation3::inverse`] (the transpose): it maps a point's coordinates
///   on the fixed axes to its coordinates on the turned ones, whose rows are
///   the turned axes written on the fixed ones.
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
    /// (max |MᵀM − I|) and proper. A matrix further than 16 ε from
    /// orthogonal is replaced by the nearest rotation, so every `Rotation3`
    /// is orthogonal to rounding (and [`Rotation3::to_quaternion`] unit to a
    /// few ε).
    ///
    /// # Errors
    /// [`RotationError::NonFinite`], [`RotationError::NotOrthogonal`] (with
    /// the deviation) or [`RotationError::Improper`].
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{Matrix3, Rotation3, RotationError};
    /// let m = Matrix3::from_rows([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
    /// let r = Rotation3::try_from_matrix(m)?; // 90° about Z
    /// assert!((r.to_axis_angle().angle() - 90f64.to_radians()).abs() < 1e-15);
    /// assert!(matches!(
    ///     Rotation3::try_from_matrix(m.scale(2.0)),
    ///     Err(RotationError::NotOrthogonal { .. })
    /// ));
    /// assert!(matches!(
    ///     Rotation3::try_from_matrix(m.scale(-1.0)), // orthogonal, det −1
    ///     Err(RotationError::Improper { .. })
    /// ));
    /// # Ok::<(), RotationError>(())
    /// ```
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

    /// A matrix read from text with `decimals` digits after the decimal
    /// point (a PDB `BIOMT`/`MTRIX` record has 6, `SCALE` 6, an mmCIF value
    /// as many as it shows): accepted when it is orthogonal to the precision
    /// of those digits, then projected to the nearest rotation (so the value
    /// held is exactly orthogonal to rounding).
    ///
    /// Each element is within `h = ½·10^−decimals` of the true rotation's,
    /// so every element of `MᵀM − I` is within `2√3 h + 3h²`; the tolerance is
    /// [`Rotation3::rounded_tolerance`] `= 4h + 3h²` (never below
    /// [`Real::TOLERANCE`]). [`Matrix3::orthogonality_deviation`] reports how
    /// far a matrix is, so a caller can say by how much it was projected.
    ///
    /// # Errors
    /// [`RotationError::NonFinite`], [`RotationError::NotOrthogonal`] (the
    /// matrix is not a rounded rotation), [`RotationError::Singular`] (a
    /// singular matrix within the tolerance of 0 decimals), or
    /// [`RotationError::Improper`].
    pub fn try_from_rounded(m: Matrix3<T>, decimals: u32) -> Result<Self, RotationError> {
        let o = crate::Orthogonal3::try_from_matrix_with_tolerance(
            m,
            Self::rounded_tolerance(decimals),
        )?;
        let proper = o.try_into_proper()?;
        Self::try_nearest(proper.matrix())
    }

    /// The orthogonality tolerance of [`Rotation3::try_from_rounded`] for
    /// `decimals` digits: `4h + 3h²` with `h = ½·10^−decimals`, at least
    /// [`Real::TOLERANCE`].
    #[must_use]
    pub fn rounded_tolerance(decimals: u32) -> T {
        let h = (0..decimals.min(400)).fold(0.5f64, |h, _| h / 10.0);
        T::from_f64(4.0 * h + 3.0 * h * h).max(T::TOLERANCE)
    }

    /// Checked constructor from nine numbers, row-major.
    ///
    /// # Errors
    /// As [`Rotation3::try_from_matrix`].
    pub fn try_from_row_major(a: [T; 9]) -> Result<Self, RotationError> {
        Self::try_from_matrix(Matrix3::from_row_major(a))
    }

    /// Wraps a matrix the caller guarantees to be a proper rotation,
    /// orthogonal to rounding (conversions from it trust that).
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
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{Matrix3, Rotation3};
    /// // A rotation read with too few digits, or measured with noise.
    /// let noisy = Matrix3::from_rows([[1.0, 0.01, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.99]]);
    /// assert!(Rotation3::try_from_matrix(noisy).is_err());
    /// let r = Rotation3::try_nearest(&noisy)?;
    /// assert!(r.matrix().orthogonality_deviation() < 1e-15);
    /// # Ok::<(), rotcore::RotationError>(())
    /// ```
    pub fn try_nearest(m: &Matrix3<T>) -> Result<Self, RotationError> {
        check_finite("matrix", &m.to_row_major())?;
        if m.m.iter().flatten().all(|e| *e == T::ZERO) {
            return Err(RotationError::Zero { what: "matrix" });
        }
        Ok(nearest_rotation_quaternion(m).to_rotation())
    }

    /// Primitive rotation through `angle` about reference axis `axis`
    /// (0 = X, 1 = Y, 2 = Z), the Rx, Ry, Rz of docs/SPEC.md §3.
    ///
    /// # Panics
    /// If `axis > 2`.
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{Rotation3, Vec3};
    /// // Rx, Ry, Rz of docs/SPEC.md §3, right-hand rule: Ry(90°) takes Z to X.
    /// let ry = Rotation3::about_reference_axis(1, 90f64.to_radians());
    /// assert_eq!(ry, Rotation3::about_y(90f64.to_radians()));
    /// assert!((ry.rotate(Vec3::Z) - Vec3::X).norm() < 1e-15);
    /// ```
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
    /// Element `(I, J)` (0-based row I, column J): the I-th component of
    /// the image of axis J, i.e. the cosine between fixed axis I and rotated
    /// axis J (active reading; the passive one is the transpose).
    #[must_use]
    pub const fn element(&self, i: usize, j: usize) -> T {
        self.m.m[i][j]
    }
    /// The inverse rotation, the transpose. Read passively it is the same
    /// physical rotation: coordinates on the fixed axes → on the turned axes.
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
    #[inline]
    pub fn to_quaternion(&self) -> Quaternion<T> {
        Quaternion::from_orthonormal_matrix(&self.m)
    }
    /// Axis and angle, θ in [0, π] (through the quaternion, so accurate near π).
    #[must_use]
    pub fn to_axis_angle(&self) -> AxisAngle<T> {
        AxisAngle::from_quaternion(&self.to_quaternion())
    }
    /// The axial vector `v_I = ε_Ijk a_jk = −2 sin θ (l, m, n)` of docs/SPEC.md §2
    /// (tiny near θ = 0 and θ = π, which is why conversions do not use it alone).
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{Rotation3, Vec3};
    /// // −2 sin θ (l, m, n): for 30° about Z, (0, 0, −1).
    /// let v = Rotation3::about_z(30f64.to_radians()).axial_vector();
    /// assert!((v - Vec3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
    /// ```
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
    /// The rotation matrix of docs/SPEC.md §6.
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
