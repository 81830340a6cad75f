//! Distances between rotations and comparison with an angle tolerance, for
//! every form.
//!
//! * **Geodesic distance** (the angle of `b a⁻¹`, in `[0, π]`): with unit
//!   quaternions `a`, `b` signed so that `a·b ≥ 0`,
//!   `θ = 4 atan(|a − b| / |a + b|)`. Both lengths keep their relative
//!   accuracy, so the angle is accurate to a few ulps at 0, at π
//!   and everywhere between (an `acos` of the dot product loses half the
//!   digits near 0). The formula is symmetric to the bit: `d(a, b) = d(b, a)`.
//! * **Chordal distance** `‖R_a − R_b‖_F = 2√2 sin(θ/2) = √2 |a − b| |a + b|`.
//! * **Quaternion chordal distance** `min(|a − b|, |a + b|) = 2 sin(θ/4)`.
//!
//! All three are metrics on SO(3) and invariant under left and right
//! multiplication by a common rotation. [`RotationMetric`] offers them on
//! every [`RotationForm`], together with [`RotationMetric::magnitude`] (the
//! rotation angle) and [`RotationMetric::approx_eq_angle`].
//!
//! ```
//! use rotcore::{AxisAngle, RotationMetric, RotationVector, Vec3};
//! let a = AxisAngle::try_new(Vec3::Z, 0.5_f64).unwrap();
//! let b = RotationVector::try_new(Vec3::new(0.0, 0.0, 0.75)).unwrap();
//! assert!((a.angle_between(&b) - 0.25).abs() < 1e-15);
//! assert!(a.approx_eq_angle(&b, 0.3));
//! assert!((b.magnitude() - 0.75).abs() < 1e-15);
//! ```

use crate::{Quaternion, Real, RotationForm};

/// `(|a − b|², |a + b|²)` for `a`, `b` signed so that `a·b ≥ 0`; the
/// second is `4 − |a − b|²` (both unit), in `[2, 4]`, so no accuracy is
/// lost there, while the first is summed from the differences and keeps
/// its relative accuracy for nearby rotations. The first is at most 2
/// (`a·b ≥ 0`): near a half-turn the rounding of the unit quaternions can
/// push the sum past 2, which would give an angle above π, so it is
/// capped there.
#[inline]
fn half_chords_squared<T: Real>(a: &Quaternion<T>, b: &Quaternion<T>) -> (T, T) {
    let (x, y) = (a.to_array(), b.to_array());
    let flip = if a.dot(b) < T::ZERO { -T::ONE } else { T::ONE };
    let d = |i: usize| x[i] - y[i] * flip;
    let d2 = (d(0) * d(0) + d(1) * d(1) + d(2) * d(2) + d(3) * d(3)).min(T::TWO);
    (d2, T::TWO * T::TWO - d2)
}

/// The geodesic distance: the angle in `[0, π]` of the rotation taking `a`
/// to `b`, `4 atan(|a − b| / |a + b|)` (accurate at 0 and π).
#[must_use]
#[inline]
pub fn geodesic_distance<T: Real>(a: &Quaternion<T>, b: &Quaternion<T>) -> T {
    let (d2, s2) = half_chords_squared(a, b);
    T::TWO * T::TWO * (d2 / s2).sqrt().atan()
}

/// The chordal (Frobenius) distance of the matrices, `‖R_a − R_b‖_F =
/// 2√2 sin(θ/2)`, in `[0, 2√2]`.
#[must_use]
pub fn chordal_distance<T: Real>(a: &Quaternion<T>, b: &Quaternion<T>) -> T {
    let (d2, s2) = half_chords_squared(a, b);
    (T::TWO * d2 * s2).sqrt()
}

/// The chordal distance of the quaternions up to sign,
/// `min(|a − b|, |a + b|) = 2 sin(θ/4)`, in `[0, √2]`.
#[must_use]
pub fn quaternion_distance<T: Real>(a: &Quaternion<T>, b: &Quaternion<T>) -> T {
    half_chords_squared(a, b).0.sqrt()
}

/// Distances and comparisons available on every rotation form (blanket
/// implementation over [`RotationForm`]); the two sides may be different
/// forms.
pub trait RotationMetric<T: Real>: RotationForm<T> {
    /// The rotation angle in `[0, π]` (scipy's `magnitude`).
    #[must_use]
    fn magnitude(&self) -> T {
        geodesic_distance(&Quaternion::IDENTITY, &self.to_quaternion())
    }
    /// The geodesic distance to `other`: the angle of the rotation between
    /// them, in `[0, π]`.
    #[must_use]
    fn angle_between<F: RotationForm<T>>(&self, other: &F) -> T {
        geodesic_distance(&self.to_quaternion(), &other.to_quaternion())
    }
    /// The chordal distance `‖R_self − R_other‖_F` to `other`.
    #[must_use]
    fn chordal_distance_to<F: RotationForm<T>>(&self, other: &F) -> T {
        chordal_distance(&self.to_quaternion(), &other.to_quaternion())
    }
    /// `true` when the two rotations differ by at most `angle` radians
    /// (whatever their forms and whatever the sign of their quaternions).
    #[must_use]
    fn approx_eq_angle<F: RotationForm<T>>(&self, other: &F, angle: T) -> bool {
        self.angle_between(other) <= angle
    }
}

impl<T: Real, R: RotationForm<T>> RotationMetric<T> for R {}
