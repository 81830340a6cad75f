//! Axis and angle (l, m, n, θ) of docs/SPEC.md §2.

use crate::error::{check_finite, check_unit};
use crate::{Matrix3, Quaternion, Real, Rotation3, RotationError, Vec3};

/// A rotation through θ (radians, right-hand rule) about the unit axis
/// (l, m, n). Active reading. (l, m, n, θ) and (−l, −m, −n, −θ) are the same
/// rotation. Conversions *to* this form return θ in [0, π], and at θ = 0 the
/// axis +Z (the axis is arbitrary there).
///
/// # Examples
///
/// ```
/// use rotcore::{AxisAngle, Vec3};
/// // 120° about [111] (normalised by this constructor) is the cyclic
/// // permutation X → Y → Z → X (docs/SPEC.md §2).
/// let a = AxisAngle::try_from_unnormalized(Vec3::new(1.0, 1.0, 1.0), 120f64.to_radians())?;
/// let m = a.to_rotation();
/// assert!((m.element(1, 0) - 1.0).abs() < 1e-15); // column 0 = image of X = Y
/// assert!((a.rotate(Vec3::Y) - Vec3::Z).norm() < 1e-15);
/// // (l, m, n, θ) and (−l, −m, −n, −θ) are the same rotation.
/// let b = AxisAngle::try_new(-a.axis(), -a.angle())?;
/// assert!(b.to_quaternion().approx_eq(&a.to_quaternion(), 1e-15));
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisAngle<T> {
    axis: Vec3<T>,
    angle: T,
}

impl<T: Real> AxisAngle<T> {
    /// Checked constructor: finite, axis unit within [`Real::TOLERANCE`]
    /// (renormalised when accepted).
    ///
    /// # Errors
    /// [`RotationError::NonFinite`] or [`RotationError::NotUnit`].
    pub fn try_new(axis: Vec3<T>, angle: T) -> Result<Self, RotationError> {
        Self::try_new_with_tolerance(axis, angle, T::TOLERANCE)
    }

    /// As [`AxisAngle::try_new`] with an explicit tolerance on `|‖axis‖ − 1|`.
    ///
    /// # Errors
    /// [`RotationError::NonFinite`] or [`RotationError::NotUnit`].
    pub fn try_new_with_tolerance(
        axis: Vec3<T>,
        angle: T,
        tolerance: T,
    ) -> Result<Self, RotationError> {
        check_finite("axis-angle", &[axis.x, axis.y, axis.z, angle])?;
        let n = axis.norm();
        check_unit("axis", n, tolerance)?;
        Ok(Self {
            axis: axis / n,
            angle,
        })
    }

    /// Normalising constructor: any finite non-zero axis.
    ///
    /// # Errors
    /// [`RotationError::NonFinite`] or [`RotationError::Zero`].
    pub fn try_from_unnormalized(axis: Vec3<T>, angle: T) -> Result<Self, RotationError> {
        check_finite("axis-angle", &[axis.x, axis.y, axis.z, angle])?;
        let axis = axis
            .try_normalize()
            .ok_or(RotationError::Zero { what: "axis" })?;
        Ok(Self { axis, angle })
    }

    /// The unit axis (l, m, n).
    #[must_use]
    pub const fn axis(&self) -> Vec3<T> {
        self.axis
    }
    /// The angle θ in radians.
    #[must_use]
    pub const fn angle(&self) -> T {
        self.angle
    }

    /// From a quaternion: θ = 2 atan2(|(λ, μ, ν)|, ρ) in [0, π], accurate at
    /// every angle; axis +Z when θ = 0.
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{AxisAngle, Quaternion, Vec3};
    /// // Angles come back in [0, π]: 270° about Z is 90° about −Z.
    /// let q = Quaternion::try_from_axis_angle(Vec3::Z, 270f64.to_radians())?;
    /// let a = AxisAngle::from_quaternion(&q);
    /// assert!((a.angle() - 90f64.to_radians()).abs() < 1e-14);
    /// assert!((a.axis() + Vec3::Z).norm() < 1e-15);
    /// # Ok::<(), rotcore::RotationError>(())
    /// ```
    #[must_use]
    pub fn from_quaternion(q: &Quaternion<T>) -> Self {
        let q = q.canonical();
        let v = q.vector();
        let s = v.norm();
        if s > T::ZERO {
            Self {
                axis: v / s,
                angle: T::TWO * s.atan2(q.rho()),
            }
        } else {
            Self {
                axis: Vec3::Z,
                angle: T::ZERO,
            }
        }
    }

    /// The quaternion (l s, m s, n s, c), s = sin θ/2, c = cos θ/2.
    #[must_use]
    pub fn to_quaternion(&self) -> Quaternion<T> {
        Quaternion::from_axis_angle_unchecked(self.axis, self.angle)
    }

    /// The matrix by docs/SPEC.md §2:
    /// `R_IJ = (1 − cos θ) l_I l_J + δ_IJ cos θ − ε_IJk l_k sin θ`.
    #[must_use]
    pub fn to_rotation(&self) -> Rotation3<T> {
        let (s, c) = self.angle.sin_cos();
        let (l, m, n) = (self.axis.x, self.axis.y, self.axis.z);
        let t = T::ONE - c;
        Rotation3::from_matrix_unchecked(Matrix3::from_rows([
            [t * l * l + c, t * l * m - n * s, t * n * l + m * s],
            [t * l * m + n * s, t * m * m + c, t * m * n - l * s],
            [t * n * l - m * s, t * m * n + l * s, t * n * n + c],
        ]))
    }

    /// Rotates `d` by Rodrigues' formula `d cos θ + (a × d) sin θ + a (a·d)(1 − cos θ)`.
    #[must_use]
    pub fn rotate(&self, d: Vec3<T>) -> Vec3<T> {
        let (s, c) = self.angle.sin_cos();
        let a = self.axis;
        d * c + a.cross(d) * s + a * (a.dot(d) * (T::ONE - c))
    }

    /// The inverse: same axis, angle negated (the passive reading).
    #[must_use]
    pub fn inverse(&self) -> Self {
        Self {
            axis: self.axis,
            angle: -self.angle,
        }
    }
}
