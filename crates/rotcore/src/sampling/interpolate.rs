//! Interpolation of rotations: slerp between two, and the keyframe
//! interpolator [`Slerp`] (scipy's `Slerp` semantics).
//!
//! **slerp.** `a.slerp(&b, t) = a · (a⁻¹ b)^t` on the shortest-arc branch
//! ([`Quaternion::powf`]): constant angular rate, the end points `a`
//! (t = 0) and `b` (t = 1, up to the sign of the quaternion and rounding).
//! It is evaluated on the great circle of S³ through `a` and `b` (with
//! `b` signed so that `a·b ≥ 0`): with `u = b − (a·b) a` (length sin φ)
//! and `φ = atan2(|u|, a·b)`, `q(t) = a cos(tφ) + u sin(tφ)/|u|` — one
//! `sin_cos`, no `acos` of a dot product (inaccurate near 0 and 1), no
//! `1/sin φ` blow-up and no switch to linear interpolation for tiny
//! angles: the error stays a few ε at every angle. Rotations a half-turn
//! apart (φ = π/2) have two shortest arcs; the one towards `b` as given is
//! taken.

use crate::{Quaternion, Real, Vec3};
use core::fmt;

impl<T: Real> Quaternion<T> {
    /// Spherical linear interpolation from `self` (t = 0) to `other` (t = 1)
    /// along the shortest arc; `t` outside `[0, 1]` extrapolates along the
    /// same great circle.
    ///
    /// ```
    /// use rotcore::{Quaternion, RotationMetric, Vec3};
    /// let a = Quaternion::exp(Vec3::new(0.2_f64, 0.0, 0.0));
    /// let b = Quaternion::exp(Vec3::new(0.2_f64, 1.0, 0.0));
    /// let m = a.slerp(&b, 0.25);
    /// let d = a.angle_between(&b);
    /// assert!((a.angle_between(&m) - 0.25 * d).abs() < 1e-15);
    /// ```
    #[must_use]
    #[inline]
    pub fn slerp(&self, other: &Self, t: T) -> Self {
        let (a, mut b) = (self.to_array(), other.to_array());
        let mut d = self.dot(other);
        if d < T::ZERO {
            b = b.map(|x| -x);
            d = -d;
        }
        // u = b − (a·b) a: the direction of travel, |u| = sin φ.
        let u = [0, 1, 2, 3].map(|i| b[i] - d * a[i]);
        let s = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2] + u[3] * u[3]).sqrt();
        if s == T::ZERO {
            return *self;
        }
        let phi = s.atan2(d);
        let (sn, c) = (t * phi).sin_cos();
        let k = sn / s;
        let q = [0, 1, 2, 3].map(|i| a[i] * c + u[i] * k);
        Self::from_raw(Vec3::new(q[0], q[1], q[2]), q[3])
    }
}

/// Why a keyframe interpolator could not be built or evaluated.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum InterpolationError {
    /// Fewer keyframes than the interpolator needs.
    TooFewKeyframes {
        /// How many were given.
        given: usize,
        /// How many are needed.
        needed: usize,
    },
    /// `times` and `rotations` differ in length.
    LengthMismatch {
        /// Number of times.
        times: usize,
        /// Number of rotations.
        rotations: usize,
    },
    /// The keyframe times are not finite and strictly increasing.
    NotIncreasing {
        /// Index of the first time that is not greater than the previous one
        /// (or not finite).
        index: usize,
    },
    /// A requested time lies outside `[first, last]` keyframe time (or is
    /// not finite).
    OutOfRange {
        /// The time asked for.
        time: f64,
        /// The first keyframe time.
        first: f64,
        /// The last keyframe time.
        last: f64,
    },
    /// The non-linear solve of a spline did not settle.
    NoConvergence {
        /// Passes made.
        passes: u32,
        /// Relative change of the rates in the last pass.
        change: f64,
    },
}

impl fmt::Display for InterpolationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::TooFewKeyframes { given, needed } => {
                write!(f, "{given} keyframe(s) given; at least {needed} are needed")
            }
            Self::LengthMismatch { times, rotations } => {
                write!(f, "{times} times but {rotations} rotations")
            }
            Self::NotIncreasing { index } => write!(
                f,
                "keyframe times must be finite and strictly increasing (keyframe {index} is not)"
            ),
            Self::OutOfRange { time, first, last } => {
                write!(
                    f,
                    "time {time} is outside the keyframe range [{first}, {last}]"
                )
            }
            Self::NoConvergence { passes, change } => write!(
                f,
                "the spline's rates did not settle after {passes} passes (last change {change:e}); \
                 the keyframes turn too fast for a smooth spline"
            ),
        }
    }
}

impl core::error::Error for InterpolationError {}

/// Checks keyframe times and rotations: same length, at least `needed`,
/// finite and strictly increasing.
pub(crate) fn check_keyframes<T: Real>(
    times: &[T],
    rotations: usize,
    needed: usize,
) -> Result<(), InterpolationError> {
    if times.len() != rotations {
        return Err(InterpolationError::LengthMismatch {
            times: times.len(),
            rotations,
        });
    }
    if times.len() < needed {
        return Err(InterpolationError::TooFewKeyframes {
            given: times.len(),
            needed,
        });
    }
    for (i, t) in times.iter().enumerate() {
        if !t.is_finite() || (i > 0 && *t <= times[i - 1]) {
            return Err(InterpolationError::NotIncreasing { index: i });
        }
    }
    Ok(())
}

/// The keyframe interval holding `t` (`times` checked): `(i, fraction)`
/// with `times[i] ≤ t ≤ times[i + 1]`.
pub(crate) fn locate<T: Real>(times: &[T], t: T) -> Result<(usize, T), InterpolationError> {
    let (first, last) = (times[0], times[times.len() - 1]);
    if !(t >= first && t <= last) {
        return Err(InterpolationError::OutOfRange {
            time: t.to_f64(),
            first: first.to_f64(),
            last: last.to_f64(),
        });
    }
    // First index whose time exceeds t, kept inside the last interval.
    let upper = times.partition_point(|x| *x <= t).clamp(1, times.len() - 1);
    let i = upper - 1;
    Ok((i, (t - times[i]) / (times[i + 1] - times[i])))
}

/// Piecewise slerp through keyframes at increasing times (scipy's
/// `Slerp`): at `t` in `[tᵢ, tᵢ₊₁]`, `qᵢ.slerp(qᵢ₊₁, (t − tᵢ)/(tᵢ₊₁ − tᵢ))`.
/// A time outside the keyframes is an error, not an extrapolation.
///
/// ```
/// use rotcore::{Quaternion, RotationMetric, Slerp, Vec3};
/// let times = [0.0, 1.0, 3.0_f64];
/// let keys = [Quaternion::IDENTITY,
///             Quaternion::exp(Vec3::new(0.0, 0.0, 1.0)),
///             Quaternion::exp(Vec3::new(0.0, 1.0, 1.0))];
/// let s = Slerp::try_new(&times, &keys).unwrap();
/// assert!(s.at(1.0).unwrap().angle_between(&keys[1]) < 1e-15);
/// assert!((s.at(0.5).unwrap().magnitude() - 0.5).abs() < 1e-15);
/// assert!(s.at(3.5).is_err());
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Slerp<'a, T> {
    times: &'a [T],
    rotations: &'a [Quaternion<T>],
}

impl<'a, T: Real> Slerp<'a, T> {
    /// Checks the keyframes: at least two, as many times as rotations,
    /// times finite and strictly increasing.
    ///
    /// # Errors
    /// [`InterpolationError::TooFewKeyframes`],
    /// [`InterpolationError::LengthMismatch`] or
    /// [`InterpolationError::NotIncreasing`].
    pub fn try_new(
        times: &'a [T],
        rotations: &'a [Quaternion<T>],
    ) -> Result<Self, InterpolationError> {
        check_keyframes(times, rotations.len(), 2)?;
        Ok(Self { times, rotations })
    }

    /// The keyframe times.
    #[must_use]
    pub const fn times(&self) -> &'a [T] {
        self.times
    }

    /// The rotation at time `t`.
    ///
    /// # Errors
    /// [`InterpolationError::OutOfRange`] outside `[t₀, tₙ₋₁]`.
    pub fn at(&self, t: T) -> Result<Quaternion<T>, InterpolationError> {
        let (i, f) = locate(self.times, t)?;
        Ok(self.rotations[i].slerp(&self.rotations[i + 1], f))
    }
}
