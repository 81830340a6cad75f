//! Modified Rodrigues parameters σ = axis · tan(θ/4).

use crate::error::check_finite;
use crate::{Quaternion, Real, RotationError, Vec3};

/// A rotation as the modified Rodrigues parameters σ = (l, m, n) tan(θ/4).
///
/// Finite for every rotation except a full turn; σ and its *shadow*
/// −σ/|σ|² are the same rotation. Conversions to this form return |σ| ≤ 1
/// (θ in [0, π]).
///
/// # Examples
///
/// ```
/// use rotcore::{Mrp, Quaternion, Vec3};
/// // σ = axis · tan(θ/4): 90° about Z is (0, 0, tan 22.5°).
/// let q = Quaternion::try_from_axis_angle(Vec3::Z, 90f64.to_radians())?;
/// let s = Mrp::from_quaternion(&q);
/// assert!((s.vector().z - 22.5f64.to_radians().tan()).abs() < 1e-15);
/// // The shadow set −σ/|σ|² is the same rotation.
/// assert!(s.shadow().unwrap().to_quaternion().approx_eq(&q, 1e-15));
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mrp<T> {
    s: Vec3<T>,
}

impl<T: Real> Mrp<T> {
    /// Checked constructor (finite).
    ///
    /// # Errors
    /// [`RotationError::NonFinite`].
    pub fn try_new(s: Vec3<T>) -> Result<Self, RotationError> {
        check_finite("modified Rodrigues parameters", &s.to_array())?;
        Ok(Self { s })
    }
    /// The vector σ.
    #[must_use]
    pub const fn vector(&self) -> Vec3<T> {
        self.s
    }
    /// The shadow set −σ/|σ|² (same rotation), computed as −(σ/|σ|)/|σ| so
    /// that it neither overflows nor underflows in the square; `None` for
    /// σ = 0 or when the shadow is too large for the scalar type.
    #[must_use]
    pub fn shadow(&self) -> Option<Self> {
        let n = self.s.norm();
        let s = -(self.s / n) / n;
        (n > T::ZERO && s.is_finite()).then_some(Self { s })
    }
    /// q = (2σ, 1 − σ²) / (1 + σ²). For |σ| > 1 the shadow set is used
    /// instead (q of the shadow is −q, the same rotation), so σ² never
    /// overflows: as |σ| → ∞ the rotation tends to the full turn, the
    /// identity, and σ = 1e200 gives it to rounding.
    #[must_use]
    pub fn to_quaternion(&self) -> Quaternion<T> {
        let n = self.s.norm();
        let s = if n > T::ONE {
            -(self.s / n) / n
        } else {
            self.s
        };
        // (2σ, 1 − σ²) has norm 1 + σ² exactly; the renormalisation
        // divides by it.
        let n2 = s.norm_squared();
        Quaternion::from_parts_normalized(s * T::TWO, T::ONE - n2)
    }
    /// σ = (λ, μ, ν) / (1 + ρ) from the canonical quaternion (ρ ≥ 0): |σ| ≤ 1.
    #[must_use]
    pub fn from_quaternion(q: &Quaternion<T>) -> Self {
        let q = q.canonical();
        Self {
            s: q.vector() / (T::ONE + q.rho()),
        }
    }
    /// The inverse rotation (−σ).
    #[must_use]
    pub fn inverse(&self) -> Self {
        Self { s: -self.s }
    }
}
