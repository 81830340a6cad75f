//! The rotation vector θ·axis (exponential map), the form of the power series
//! (docs/SPEC.md §7) and of many external tools.

use crate::error::check_finite;
use crate::{Quaternion, Real, RotationError, Vec3};

/// A rotation as the vector along the axis whose length is the angle in
/// radians (right-hand rule, active). Conversions to this form return
/// |θ| in [0, π].
///
/// # Examples
///
/// ```
/// use rotcore::{Quaternion, RotationVector, Vec3};
/// // θ · axis in radians (scipy's rotvec): a quarter turn about Z.
/// let v = RotationVector::try_new(Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2))?;
/// assert!((v.rotate(Vec3::X) - Vec3::Y).norm() < 1e-15);
/// // Conversions return |θ| ≤ π: 270° about Z comes back as 90° about −Z.
/// let q = Quaternion::try_from_axis_angle(Vec3::Z, 270f64.to_radians())?;
/// let back = RotationVector::from_quaternion(&q).vector();
/// assert!((back - Vec3::new(0.0, 0.0, -std::f64::consts::FRAC_PI_2)).norm() < 1e-14);
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotationVector<T> {
    v: Vec3<T>,
}

impl<T: Real> RotationVector<T> {
    /// Checked constructor (any length whose angle |v| is finite: three
    /// components of 1e300 are accepted, three of 1.7e308 are not).
    ///
    /// # Errors
    /// [`RotationError::NonFinite`].
    pub fn try_new(v: Vec3<T>) -> Result<Self, RotationError> {
        check_finite("rotation vector", &v.to_array())?;
        check_finite("rotation vector angle |v|", &[v.norm()])?;
        Ok(Self { v })
    }
    /// The vector θ·axis.
    #[must_use]
    pub const fn vector(&self) -> Vec3<T> {
        self.v
    }
    /// The angle |θ|.
    #[must_use]
    pub fn angle(&self) -> T {
        self.v.norm()
    }
    /// The exponential map: q = (sin(θ/2)/θ · v, cos(θ/2)).
    #[must_use]
    pub fn to_quaternion(&self) -> Quaternion<T> {
        let theta = self.v.norm();
        let (s, c) = sin_cos_first_quadrant(theta * T::HALF);
        // sin(θ/2)/θ is accurate for every θ > 0 (both factors carry
        // relative error only); θ = 0 is the identity.
        let k = if theta > T::ZERO { s / theta } else { T::HALF };
        // |v| k = sin(θ/2): unit to rounding without renormalising.
        Quaternion::from_raw(self.v * k, c)
    }
    /// The logarithm map of a quaternion, |θ| in [0, π].
    #[must_use]
    pub fn from_quaternion(q: &Quaternion<T>) -> Self {
        let q = q.canonical();
        let u = q.vector();
        let s = u.norm();
        let theta = T::TWO * s.atan2(q.rho());
        // θ / sin(θ/2): atan2 keeps relative accuracy for tiny s; s = 0 is
        // the identity.
        let k = if s > T::ZERO { theta / s } else { T::TWO };
        Self { v: u * k }
    }
    /// The inverse rotation (−v).
    #[must_use]
    pub fn inverse(&self) -> Self {
        Self { v: -self.v }
    }
    /// Rotates `d` by the power series of docs/SPEC.md §7 (see [`crate::compose::series`]).
    #[must_use]
    pub fn rotate(&self, d: Vec3<T>) -> Vec3<T> {
        crate::compose::series::rotate_by_series(self.v, d).value
    }
}

/// `(sin h, cos h)` for `h ≥ 0` with one trigonometric call where
/// `h ≤ π/2`: the smaller of the two as `sin x` (x = h, or π/2 − h, exact by
/// Sterbenz, off by the rounding of π/2 only: ≤ 0.4 ε of the value), the
/// larger (≥ 1/√2) as `√((1 − a)(1 + a))`, within 2.5 ε of the exact value
/// (the derived one's error is at most the computed one's, times
/// a²/(1 − a²) ≤ 1, plus four roundings halved by the root). No branch on
/// which of the two is smaller (random angles would mispredict it). Beyond
/// π/2 both from libm.
fn sin_cos_first_quadrant<T: Real>(h: T) -> (T, T) {
    if h <= T::FRAC_PI_2 {
        let far = h > T::FRAC_PI_2 * T::HALF;
        let a = if far { T::FRAC_PI_2 - h } else { h }.sin();
        let b = ((T::ONE - a) * (T::ONE + a)).sqrt();
        if far {
            (b, a)
        } else {
            (a, b)
        }
    } else {
        h.sin_cos()
    }
}
