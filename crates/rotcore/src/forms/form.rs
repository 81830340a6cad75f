//! The common interface of the rotation forms, so any form converts to any
//! other through (λ, μ, ν, ρ).

use crate::{
    AxisAngle, Diffractometer, GibbsVector, Mrp, Pqr, Quaternion, Real, Rotation3, RotationError,
    RotationVector, Vec3,
};

/// A representation of a proper rotation.
///
/// `to_quaternion` and `try_from_quaternion` make every form convertible to
/// every other ([`RotationForm::convert`]); forms with a direct formula to
/// the matrix or to a rotated vector override the defaults.
///
/// # Examples
///
/// ```
/// use rotcore::{GibbsVector, Mrp, RotationForm, Vec3};
/// // Any form converts to any other (through the quaternion).
/// fn angle_of<F: RotationForm<f64>>(f: &F) -> f64 {
///     f.to_quaternion().angle()
/// }
/// let g = GibbsVector::try_new(Vec3::new(1.0, 1.0, 1.0))?;
/// let m: Mrp<f64> = g.convert()?;
/// assert!((angle_of(&m) - 120f64.to_radians()).abs() < 1e-14);
/// # Ok::<(), rotcore::RotationError>(())
/// ```
pub trait RotationForm<T: Real>: Sized {
    /// The unit quaternion (λ, μ, ν, ρ).
    #[must_use]
    fn to_quaternion(&self) -> Quaternion<T>;
    /// From a unit quaternion.
    ///
    /// # Errors
    /// Where the form cannot hold the rotation (a half-turn as a Gibbs vector).
    fn try_from_quaternion(q: &Quaternion<T>) -> Result<Self, RotationError>;
    /// The rotation matrix.
    #[must_use]
    fn to_rotation(&self) -> Rotation3<T> {
        self.to_quaternion().to_rotation()
    }
    /// Rotates a vector (actively).
    #[must_use]
    fn rotate_vector(&self, v: Vec3<T>) -> Vec3<T> {
        self.to_quaternion().rotate(v)
    }
    /// Converts to another form.
    ///
    /// # Errors
    /// As the target's [`RotationForm::try_from_quaternion`].
    fn convert<F: RotationForm<T>>(&self) -> Result<F, RotationError> {
        F::try_from_quaternion(&self.to_quaternion())
    }
}

impl<T: Real> RotationForm<T> for Quaternion<T> {
    fn to_quaternion(&self) -> Quaternion<T> {
        *self
    }
    fn try_from_quaternion(q: &Quaternion<T>) -> Result<Self, RotationError> {
        Ok(*q)
    }
    fn rotate_vector(&self, v: Vec3<T>) -> Vec3<T> {
        self.rotate(v)
    }
}

impl<T: Real> RotationForm<T> for Rotation3<T> {
    fn to_quaternion(&self) -> Quaternion<T> {
        Rotation3::to_quaternion(self)
    }
    fn try_from_quaternion(q: &Quaternion<T>) -> Result<Self, RotationError> {
        Ok(q.to_rotation())
    }
    fn to_rotation(&self) -> Rotation3<T> {
        *self
    }
    fn rotate_vector(&self, v: Vec3<T>) -> Vec3<T> {
        self.rotate(v)
    }
}

impl<T: Real> RotationForm<T> for AxisAngle<T> {
    fn to_quaternion(&self) -> Quaternion<T> {
        AxisAngle::to_quaternion(self)
    }
    fn try_from_quaternion(q: &Quaternion<T>) -> Result<Self, RotationError> {
        Ok(Self::from_quaternion(q))
    }
    fn to_rotation(&self) -> Rotation3<T> {
        AxisAngle::to_rotation(self)
    }
    fn rotate_vector(&self, v: Vec3<T>) -> Vec3<T> {
        self.rotate(v)
    }
}

impl<T: Real> RotationForm<T> for GibbsVector<T> {
    fn to_quaternion(&self) -> Quaternion<T> {
        GibbsVector::to_quaternion(self)
    }
    fn try_from_quaternion(q: &Quaternion<T>) -> Result<Self, RotationError> {
        Self::try_from_quaternion(q)
    }
    fn to_rotation(&self) -> Rotation3<T> {
        GibbsVector::to_rotation(self)
    }
    fn rotate_vector(&self, v: Vec3<T>) -> Vec3<T> {
        self.rotate(v)
    }
}

impl<T: Real> RotationForm<T> for Pqr<T> {
    fn to_quaternion(&self) -> Quaternion<T> {
        Pqr::to_quaternion(self)
    }
    fn try_from_quaternion(q: &Quaternion<T>) -> Result<Self, RotationError> {
        Ok(Self::from_quaternion(q))
    }
    fn to_rotation(&self) -> Rotation3<T> {
        Pqr::to_rotation(self)
    }
}

impl<T: Real> RotationForm<T> for RotationVector<T> {
    fn to_quaternion(&self) -> Quaternion<T> {
        RotationVector::to_quaternion(self)
    }
    fn try_from_quaternion(q: &Quaternion<T>) -> Result<Self, RotationError> {
        Ok(Self::from_quaternion(q))
    }
    fn rotate_vector(&self, v: Vec3<T>) -> Vec3<T> {
        self.rotate(v)
    }
}

impl<T: Real> RotationForm<T> for Mrp<T> {
    fn to_quaternion(&self) -> Quaternion<T> {
        Mrp::to_quaternion(self)
    }
    fn try_from_quaternion(q: &Quaternion<T>) -> Result<Self, RotationError> {
        Ok(Self::from_quaternion(q))
    }
}

impl<T: Real> RotationForm<T> for Diffractometer<T> {
    fn to_quaternion(&self) -> Quaternion<T> {
        Diffractometer::to_quaternion(self)
    }
    fn try_from_quaternion(q: &Quaternion<T>) -> Result<Self, RotationError> {
        Ok(Self::factorize(&q.to_rotation()).angles)
    }
    fn to_rotation(&self) -> Rotation3<T> {
        Diffractometer::to_rotation(self)
    }
}

impl<T: Real> RotationForm<T> for crate::EulerAngles<T> {
    fn to_quaternion(&self) -> Quaternion<T> {
        crate::EulerAngles::to_quaternion(self)
    }
    /// Factorises into the ZYZ extrinsic sequence (use
    /// [`crate::EulerAngles::factorize`] to choose another).
    fn try_from_quaternion(q: &Quaternion<T>) -> Result<Self, RotationError> {
        let spec =
            crate::EulerAngleSpec::new(crate::EulerSequence::ZYZ, crate::EulerFrame::Extrinsic);
        Ok(Self::factorize_quaternion(spec, q).angles)
    }
    fn to_rotation(&self) -> Rotation3<T> {
        crate::EulerAngles::to_rotation(self)
    }
    fn rotate_vector(&self, v: Vec3<T>) -> Vec3<T> {
        self.rotate(v)
    }
}
