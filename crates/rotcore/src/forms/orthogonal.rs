//! Orthogonal matrices, proper or improper (docs/SPEC.md §1): an improper matrix
//! splits into a proper rotation times the inversion through the origin.

use crate::error::check_finite;
use crate::{Matrix3, Real, Rotation3, RotationError, Vec3};

/// Whether an orthogonal matrix includes the inversion through the origin.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Handedness {
    /// det = +1: a proper rotation.
    Proper,
    /// det = −1: a proper rotation × inversion (−I).
    Improper,
}

/// An orthogonal 3×3 matrix, proper (det = +1) or improper (det = −1).
///
/// Active reading as [`Rotation3`]. An improper matrix `M` is `R · (−I)`
/// with `R = −M` proper; [`Orthogonal3::split`] returns that pair.
/// Volumes transform as `V' = det(M) V`.
///
/// # Examples
///
/// ```
/// use rotcore::{Handedness, Matrix3, Orthogonal3, Rotation3};
/// // The mirror through the xy plane: orthogonal, improper (det −1) ...
/// let m = Matrix3::from_rows([[1.0_f64, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]);
/// let o = Orthogonal3::try_from_matrix(m)?;
/// assert_eq!(o.handedness(), Handedness::Improper);
/// assert!(Rotation3::try_from_matrix(m).is_err());
/// // ... = a half-turn about Z times the inversion −I.
/// let (r, h) = o.split();
/// assert_eq!(h, Handedness::Improper);
/// assert!(r.matrix().max_abs_diff(Rotation3::about_z(std::f64::consts::PI).matrix()) < 1e-15);
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orthogonal3<T> {
    m: Matrix3<T>,
    handedness: Handedness,
}

impl<T: Real> Orthogonal3<T> {
    /// Checked constructor: finite and orthogonal within [`Real::TOLERANCE`].
    /// A matrix further than 16 ε from orthogonal (e.g. one read from text)
    /// is replaced by the nearest orthogonal matrix of its determinant's
    /// sign, so the value held is orthogonal to rounding.
    ///
    /// # Errors
    /// [`RotationError::NonFinite`] or [`RotationError::NotOrthogonal`].
    pub fn try_from_matrix(m: Matrix3<T>) -> Result<Self, RotationError> {
        Self::try_from_matrix_with_tolerance(m, T::TOLERANCE)
    }

    /// As [`Orthogonal3::try_from_matrix`] with an explicit tolerance on
    /// max |MᵀM − I|.
    ///
    /// # Errors
    /// As [`Orthogonal3::try_from_matrix`], and [`RotationError::Singular`]
    /// for a matrix of determinant 0 (which only a tolerance of 1/3 or more
    /// lets through).
    pub fn try_from_matrix_with_tolerance(
        m: Matrix3<T>,
        tolerance: T,
    ) -> Result<Self, RotationError> {
        check_finite("matrix", &m.to_row_major())?;
        let deviation = m.orthogonality_deviation();
        // Written so that a NaN deviation is rejected too.
        if !crate::linalg::real::at_most(deviation, tolerance) {
            return Err(RotationError::NotOrthogonal {
                deviation: deviation.to_f64(),
                tolerance: tolerance.to_f64(),
            });
        }
        // Within a tolerance below 1/3 the determinant is near ±1; a looser
        // one admits singular matrices, which have no handedness.
        let det = m.determinant();
        if det == T::ZERO {
            return Err(RotationError::Singular {
                deviation: deviation.to_f64(),
            });
        }
        let (handedness, sign) = if det > T::ZERO {
            (Handedness::Proper, T::ONE)
        } else {
            (Handedness::Improper, -T::ONE)
        };
        // A matrix that is orthogonal only to the tolerance is held as the
        // nearest orthogonal matrix of its handedness, so that every
        // `Orthogonal3` and `Rotation3` is orthogonal to rounding and the
        // conversions that trust it (`to_quaternion`) are exact to a few ε.
        let m = if deviation > T::from_u32(16) * T::EPSILON {
            crate::nearest_rotation_quaternion(&m.scale(sign))
                .to_matrix()
                .scale(sign)
        } else {
            m
        };
        Ok(Self { m, handedness })
    }

    /// `R` (proper) or `R · (−I)` (improper).
    #[must_use]
    pub fn from_rotation(r: &Rotation3<T>, handedness: Handedness) -> Self {
        let m = match handedness {
            Handedness::Proper => *r.matrix(),
            Handedness::Improper => r.matrix().scale(-T::ONE),
        };
        Self { m, handedness }
    }

    /// The matrix.
    #[must_use]
    pub const fn matrix(&self) -> &Matrix3<T> {
        &self.m
    }
    /// Proper or improper.
    #[must_use]
    pub const fn handedness(&self) -> Handedness {
        self.handedness
    }
    /// The determinant, exactly ±1.
    #[must_use]
    pub fn determinant(&self) -> T {
        match self.handedness {
            Handedness::Proper => T::ONE,
            Handedness::Improper => -T::ONE,
        }
    }
    /// Splits into (proper rotation, handedness): `M = R` or `M = R · (−I)`.
    #[must_use]
    pub fn split(&self) -> (Rotation3<T>, Handedness) {
        let r = match self.handedness {
            Handedness::Proper => self.m,
            Handedness::Improper => self.m.scale(-T::ONE),
        };
        (Rotation3::from_matrix_unchecked(r), self.handedness)
    }
    /// The proper rotation, or an error for an improper matrix.
    ///
    /// # Errors
    /// [`RotationError::Improper`].
    pub fn try_into_proper(self) -> Result<Rotation3<T>, RotationError> {
        match self.handedness {
            Handedness::Proper => Ok(Rotation3::from_matrix_unchecked(self.m)),
            Handedness::Improper => Err(RotationError::Improper {
                determinant: self.m.determinant().to_f64(),
            }),
        }
    }
    /// Applies the matrix to a vector.
    #[must_use]
    pub fn transform(&self, v: Vec3<T>) -> Vec3<T> {
        self.m.mul_vec(v)
    }
    /// The inverse (= transpose), with the same handedness.
    #[must_use]
    pub fn inverse(&self) -> Self {
        Self {
            m: self.m.transpose(),
            handedness: self.handedness,
        }
    }
    /// `next · self`: `self` is applied first, then `next`.
    #[must_use]
    pub fn then(&self, next: &Self) -> Self {
        next.after(self)
    }
    /// `self · o`: `o` is applied first, then `self`; handedness multiplies
    /// like the sign of the determinant.
    #[must_use]
    pub fn after(&self, o: &Self) -> Self {
        let handedness = if self.handedness == o.handedness {
            Handedness::Proper
        } else {
            Handedness::Improper
        };
        Self {
            m: self.m.mul_mat(&o.m),
            handedness,
        }
    }
}

impl<T: Real> From<Rotation3<T>> for Orthogonal3<T> {
    fn from(r: Rotation3<T>) -> Self {
        Self::from_rotation(&r, Handedness::Proper)
    }
}
impl<T: Real> TryFrom<Matrix3<T>> for Orthogonal3<T> {
    type Error = RotationError;
    fn try_from(m: Matrix3<T>) -> Result<Self, RotationError> {
        Self::try_from_matrix(m)
    }
}
