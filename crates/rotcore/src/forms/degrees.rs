//! Constructors and accessors in degrees. Every other call of the crate
//! takes and returns radians; these convert at the boundary (`x · π/180`),
//! so a value built here is the same as one built from `x.to_radians()`.

use crate::{AxisAngle, Diffractometer, EulerAngleSpec, EulerAngles, Quaternion, Real, Rotation3};
use crate::{RotationError, Vec3};

fn to_radians<T: Real>(degrees: T) -> T {
    degrees * (T::PI / T::from_u32(180))
}

fn to_degrees<T: Real>(radians: T) -> T {
    radians * (T::from_u32(180) / T::PI)
}

impl<T: Real> AxisAngle<T> {
    /// The rotation through `degrees` (right-hand rule) about `axis`, which
    /// is normalised here (as [`AxisAngle::try_from_unnormalized`]).
    ///
    /// ```
    /// use rotcore::{AxisAngle, Vec3};
    /// // 120° about [111] permutes the axes: X → Y → Z → X (active).
    /// let a = AxisAngle::try_from_degrees(Vec3::new(1.0_f64, 1.0, 1.0), 120.0)?;
    /// assert!((a.rotate(Vec3::X) - Vec3::Y).norm() < 1e-15);
    /// assert!((a.angle() - 120f64.to_radians()).abs() < 1e-15);
    /// # Ok::<(), rotcore::RotationError>(())
    /// ```
    ///
    /// # Errors
    /// [`RotationError::NonFinite`] or [`RotationError::Zero`] (zero axis).
    pub fn try_from_degrees(axis: Vec3<T>, degrees: T) -> Result<Self, RotationError> {
        Self::try_from_unnormalized(axis, to_radians(degrees))
    }

    /// The angle in degrees.
    #[must_use]
    pub fn angle_degrees(&self) -> T {
        to_degrees(self.angle())
    }
}

impl<T: Real> EulerAngles<T> {
    /// Angles given in degrees, in the order the letters of `spec` are read.
    ///
    /// ```
    /// use rotcore::{EulerAngleSpec, EulerAngles, Vec3};
    /// // Intrinsic "ZYX" (upper case) with (yaw, pitch, roll): R = Rz Ry Rx,
    /// // so the roll about X is applied to the object first.
    /// let spec: EulerAngleSpec = "ZYX".parse()?;
    /// let e = EulerAngles::try_from_degrees(spec, [90.0_f64, 0.0, 0.0])?;
    /// assert!((e.to_rotation().rotate(Vec3::X) - Vec3::Y).norm() < 1e-15);
    /// # Ok::<(), rotcore::RotationError>(())
    /// ```
    ///
    /// # Errors
    /// [`RotationError::NonFinite`].
    pub fn try_from_degrees(spec: EulerAngleSpec, degrees: [T; 3]) -> Result<Self, RotationError> {
        Self::try_new(spec, degrees.map(to_radians))
    }

    /// The angles in degrees, in reading order.
    #[must_use]
    pub fn angles_degrees(&self) -> [T; 3] {
        self.angles.map(to_degrees)
    }
}

impl<T: Real> Rotation3<T> {
    /// The product of primitive rotations for Euler angles in degrees
    /// (see [`EulerAngles::try_from_degrees`]).
    ///
    /// ```
    /// use rotcore::{Rotation3, Vec3};
    /// // Extrinsic "xyz" (lower case), angles in the order applied:
    /// // R = Rz(0) Ry(90°) Rx(90°): X stays X under Rx, then Ry takes it to −Z.
    /// let r = Rotation3::try_from_euler_degrees("xyz".parse()?, [90.0_f64, 90.0, 0.0])?;
    /// assert!((r.rotate(Vec3::X) + Vec3::Z).norm() < 1e-15);
    /// # Ok::<(), rotcore::RotationError>(())
    /// ```
    ///
    /// # Errors
    /// [`RotationError::NonFinite`].
    pub fn try_from_euler_degrees(
        spec: EulerAngleSpec,
        degrees: [T; 3],
    ) -> Result<Self, RotationError> {
        EulerAngles::try_from_degrees(spec, degrees).map(|e| e.to_rotation())
    }
}

impl<T: Real> Quaternion<T> {
    /// The quaternion of Euler angles in degrees (see
    /// [`EulerAngles::try_from_degrees`]).
    ///
    /// ```
    /// use rotcore::Quaternion;
    /// // 90° about Z: (λ, μ, ν, ρ) = (0, 0, sin 45°, cos 45°), scalar last.
    /// let q = Quaternion::try_from_euler_degrees("zyx".parse()?, [90.0_f64, 0.0, 0.0])?;
    /// let h = 0.5_f64.sqrt();
    /// assert!(q.approx_eq(&Quaternion::try_new(0.0, 0.0, h, h)?, 1e-15));
    /// # Ok::<(), rotcore::RotationError>(())
    /// ```
    ///
    /// # Errors
    /// [`RotationError::NonFinite`].
    pub fn try_from_euler_degrees(
        spec: EulerAngleSpec,
        degrees: [T; 3],
    ) -> Result<Self, RotationError> {
        EulerAngles::try_from_degrees(spec, degrees).map(|e| e.to_quaternion())
    }
}

impl<T: Real> Diffractometer<T> {
    /// A setting (ω, χ, φ) given in degrees.
    ///
    /// ```
    /// use rotcore::{Diffractometer, Vec3};
    /// // R = Rz(−ω) Ry(χ) Rz(−φ): φ (nearest the crystal) turns first, and
    /// // ω, φ turn the crystal clockwise seen from +Z (about −Z).
    /// let d = Diffractometer::try_from_degrees(90.0_f64, 0.0, 0.0)?;
    /// assert!((d.to_rotation().rotate(Vec3::X) + Vec3::Y).norm() < 1e-15);
    /// # Ok::<(), rotcore::RotationError>(())
    /// ```
    ///
    /// # Errors
    /// [`RotationError::NonFinite`].
    pub fn try_from_degrees(omega: T, chi: T, phi: T) -> Result<Self, RotationError> {
        Self::try_new(to_radians(omega), to_radians(chi), to_radians(phi))
    }

    /// (ω, χ, φ) in degrees.
    #[must_use]
    pub fn to_degrees(&self) -> [T; 3] {
        [self.omega, self.chi, self.phi].map(to_degrees)
    }
}
