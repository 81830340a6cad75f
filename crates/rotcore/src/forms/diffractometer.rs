//! Four-circle diffractometer angles (ω, χ, φ) of docs/SPEC.md §3.

use crate::error::check_finite;
use crate::forms::euler::{EulerAngleSpec, EulerAngles, EulerFrame, EulerSequence, GimbalLock};
use crate::{Quaternion, Real, Rotation3, RotationError};

/// Eulerian-cradle angles: `R = Rz(−ω) Ry(χ) Rz(−φ)` (φ nearest the crystal,
/// applied first), i.e. extrinsic ZYZ with θ1 = −φ, θ2 = χ, θ3 = −ω.
///
/// Factorisations return χ in [0, π] and ω, φ in (−π, π];
/// [`Diffractometer::alternative`] gives (ω + π, −χ, φ + π). At χ = 0 the ω
/// and φ axes coincide: only ω + φ is determinate and φ is set to 0; at
/// χ = π only φ − ω is, and again φ = 0.
///
/// # Examples
///
/// ```
/// use rotcore::{Diffractometer, Rotation3};
/// // R = Rz(−ω) Ry(χ) Rz(−φ): φ turns first (it is nearest the crystal).
/// let d = Diffractometer::try_new(0.3_f64, 0.4, 0.5)?;
/// let want = Rotation3::about_z(-0.3) * Rotation3::about_y(0.4) * Rotation3::about_z(-0.5);
/// assert!(d.to_rotation().matrix().max_abs_diff(want.matrix()) < 1e-15);
/// let f = Diffractometer::factorize(&want);
/// assert!((f.angles.omega - 0.3).abs() < 1e-14 && (f.angles.phi - 0.5).abs() < 1e-14);
/// // The other solution (ω + π, −χ, φ + π) is the same rotation.
/// let alt = f.angles.alternative();
/// assert!(alt.to_rotation().matrix().max_abs_diff(want.matrix()) < 1e-14);
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diffractometer<T> {
    /// ω (radians).
    pub omega: T,
    /// χ (radians).
    pub chi: T,
    /// φ (radians).
    pub phi: T,
}

/// A factorised diffractometer setting and its lock status.
///
/// # Examples
///
/// ```
/// use rotcore::{Diffractometer, Rotation3};
/// // χ = 0: the ω and φ axes coincide and only ω + φ is determinate.
/// let f = Diffractometer::factorize(&Rotation3::about_z(-0.9_f64));
/// assert!(f.gimbal_lock.is_some());
/// assert!((f.angles.omega + f.angles.phi - 0.9).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffractometerFactorization<T> {
    /// One solution.
    pub angles: Diffractometer<T>,
    /// `Some` at χ = 0 or π, in terms of the ZYZ angles (θ1 = −φ, θ3 = −ω).
    pub gimbal_lock: Option<GimbalLock<T>>,
}

impl<T: Real> Diffractometer<T> {
    /// Checked constructor (finite).
    ///
    /// # Errors
    /// [`RotationError::NonFinite`].
    pub fn try_new(omega: T, chi: T, phi: T) -> Result<Self, RotationError> {
        check_finite("diffractometer angles", &[omega, chi, phi])?;
        Ok(Self { omega, chi, phi })
    }
    fn spec() -> EulerAngleSpec {
        EulerAngleSpec::new(EulerSequence::ZYZ, EulerFrame::Extrinsic)
    }
    /// As extrinsic ZYZ angles (θ1, θ2, θ3) = (−φ, χ, −ω).
    #[must_use]
    pub fn to_euler(&self) -> EulerAngles<T> {
        EulerAngles {
            spec: Self::spec(),
            angles: [-self.phi, self.chi, -self.omega],
        }
    }
    /// `Rz(−ω) Ry(χ) Rz(−φ)`.
    #[must_use]
    pub fn to_rotation(&self) -> Rotation3<T> {
        self.to_euler().to_rotation()
    }
    /// The quaternion of the product.
    #[must_use]
    pub fn to_quaternion(&self) -> Quaternion<T> {
        self.to_euler().to_quaternion()
    }
    /// The other solution (ω + π, −χ, φ + π), wrapped.
    #[must_use]
    pub fn alternative(&self) -> Self {
        Self {
            omega: (self.omega + T::PI).wrap_angle(),
            chi: (-self.chi).wrap_angle(),
            phi: (self.phi + T::PI).wrap_angle(),
        }
    }
    /// Factorises a rotation (closed form, docs/SPEC.md §3).
    #[must_use]
    pub fn factorize(r: &Rotation3<T>) -> DiffractometerFactorization<T> {
        let f = EulerAngles::factorize(Self::spec(), r);
        let [t1, t2, t3] = f.angles.angles;
        DiffractometerFactorization {
            angles: Self {
                omega: (-t3).wrap_angle(),
                chi: t2,
                phi: (-t1).wrap_angle(),
            },
            gimbal_lock: f.gimbal_lock,
        }
    }
}
