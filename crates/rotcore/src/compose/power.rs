//! Powers, exponential and logarithm of rotations and rigid transforms.
//!
//! **Rotations.** [`Quaternion::exp`] maps a rotation vector θ⃗ (axis ×
//! angle, radians) to `(sin(θ/2) θ⃗/θ, cos(θ/2))`; [`Quaternion::log`] is
//! its inverse on the principal branch, `|θ⃗| ≤ π`. Applied to a vector `d`,
//! `exp(θ⃗)` is exactly the sum of the power series of docs/SPEC.md §7,
//! `d + θ⃗ × d + θ⃗ × (θ⃗ × d)/2! + …` ([`crate::compose::series`]), summed in closed
//! form: the series is the matrix exponential of the cross-product matrix
//! `[θ⃗]×`, and its even and odd terms collapse to Rodrigues' formula
//! `I + sin θ [n]× + (1 − cos θ)[n]×²`.
//!
//! [`Quaternion::powf`] is `exp(t log q)`: the rotation about the same axis
//! through `t` times the angle, on the shortest-arc branch (angle in
//! `[0, π]` before scaling). Within that branch powers compose,
//! `q^a q^b = q^(a+b)`. [`Quaternion::powi`] multiplies by repeated
//! squaring (⌈log₂ n⌉ products, no trigonometry), so integer powers
//! follow the sign of `q` and need no branch.
//!
//! **Rigid transforms** (SE(3)). A twist `(ω, v)` maps to `(R, t) =
//! (exp ω, V(ω) v)` with
//! `V = I + (1 − cos θ)/θ² [ω]× + (θ − sin θ)/θ³ [ω]×²` and back with
//! `V⁻¹ = I − ½[ω]× + (1 − (θ/2) cot(θ/2))/θ² [ω]×²`; near θ = 0 the
//! coefficients switch to their Taylor series (below θ = 1/4, where the
//! omitted terms are below 10⁻¹⁶). [`RigidTransform::powf`] and
//! [`RigidTransform::interpolate`] follow the screw motion.
//!
//! ```
//! use rotcore::{Quaternion, Vec3};
//! let q = Quaternion::exp(Vec3::new(0.0, 0.0, 0.3_f64));
//! assert!((q.powi(5).log() - Vec3::new(0.0, 0.0, 1.5)).norm() < 1e-15);
//! assert!((q.powf(2.5).log() - Vec3::new(0.0, 0.0, 0.75)).norm() < 1e-15);
//! ```

use crate::{Quaternion, Real, RigidTransform, Vec3};

impl<T: Real> Quaternion<T> {
    /// The exponential map: the rotation through `|v|` radians about `v`.
    #[must_use]
    pub fn exp(v: Vec3<T>) -> Self {
        let theta = v.norm();
        let (s, c) = (theta * T::HALF).sin_cos();
        // sin(θ/2)/θ keeps relative accuracy for every θ > 0.
        let k = if theta > T::ZERO { s / theta } else { T::HALF };
        Self::from_parts_normalized(v * k, c)
    }

    /// The logarithm map: the rotation vector θ⃗ with `|θ⃗| ∈ [0, π]`
    /// (`2 atan2(|u|, ρ)` along the vector part of the canonical quaternion,
    /// accurate at every angle).
    #[must_use]
    pub fn log(&self) -> Vec3<T> {
        let q = self.canonical();
        let u = q.vector();
        let s = u.norm();
        if s > T::ZERO {
            u * (T::TWO * s.atan2(q.rho()) / s)
        } else {
            Vec3::ZERO
        }
    }

    /// `q^t = exp(t log q)`: the same axis, `t` times the angle (the angle
    /// taken in `[0, π]`, i.e. the shortest-arc branch). `t` may be any real
    /// number, including negative (`q^-1` is the inverse).
    #[must_use]
    pub fn powf(&self, t: T) -> Self {
        let q = self.canonical();
        let u = q.vector();
        let s = u.norm();
        let half = s.atan2(q.rho());
        let (sn, c) = (t * half).sin_cos();
        // sin(t·half)/s → t/ρ as s → 0, both factors accurate.
        let k = if s > T::ZERO { sn / s } else { t };
        // |u k|² + c² = sin² + cos²: unit to rounding.
        Self::from_raw(u * k, c)
    }

    /// `q^n` by repeated squaring (exact composition: products only,
    /// renormalised once at the end). `n < 0` gives powers of the inverse.
    #[must_use]
    pub fn powi(&self, n: i32) -> Self {
        let mut base = if n < 0 { self.inverse() } else { *self };
        let mut e = n.unsigned_abs();
        let mut acc = Self::IDENTITY;
        while e > 0 {
            if e & 1 == 1 {
                acc = acc * base;
            }
            e >>= 1;
            if e > 0 {
                base = base * base;
            }
        }
        let a = acc.to_array();
        Self::from_parts_normalized(Vec3::new(a[0], a[1], a[2]), a[3])
    }
}

/// `(B, C)` of `V = I + B[ω]× + C[ω]×²` for angle `theta`.
pub(crate) fn v_coefficients<T: Real>(theta: T) -> (T, T) {
    let t2 = theta * theta;
    let quarter = T::HALF * T::HALF;
    // B = (1 − cos θ)/θ² = ½ (sin(θ/2)/(θ/2))², accurate at every θ.
    let h = theta * T::HALF;
    let sinc = if h > T::ZERO { h.sin() / h } else { T::ONE };
    let b = T::HALF * sinc * sinc;
    let c = if theta < quarter {
        // (θ − sin θ)/θ³ = 1/6 − θ²/120 + θ⁴/5040 − θ⁶/362880 + θ⁸/39916800
        let f = |x: f64| T::from_f64(x);
        f(1.0 / 6.0)
            - t2 * (f(1.0 / 120.0)
                - t2 * (f(1.0 / 5040.0) - t2 * (f(1.0 / 362_880.0) - t2 * f(1.0 / 39_916_800.0))))
    } else {
        (theta - theta.sin()) / (t2 * theta)
    };
    (b, c)
}

/// `D` of `V⁻¹ = I − ½[ω]× + D[ω]×²` for angle `theta ∈ [0, π]`.
pub(crate) fn v_inverse_coefficient<T: Real>(theta: T) -> T {
    let t2 = theta * theta;
    if theta < T::HALF * T::HALF {
        // (1 − (θ/2) cot(θ/2))/θ² = 1/12 + θ²/720 + θ⁴/30240 + θ⁶/1209600 + …
        let f = |x: f64| T::from_f64(x);
        f(1.0 / 12.0)
            + t2 * (f(1.0 / 720.0)
                + t2 * (f(1.0 / 30_240.0)
                    + t2 * (f(1.0 / 1_209_600.0) + t2 * f(1.0 / 47_900_160.0))))
    } else {
        let h = theta * T::HALF;
        let (s, c) = h.sin_cos();
        (T::ONE - h * c / s) / t2
    }
}

impl<T: Real> RigidTransform<T> {
    /// The exponential of the twist `(omega, v)`: rotation `exp(ω)` and
    /// translation `V(ω) v`, the screw motion about a fixed line traversed
    /// at constant rate for unit time.
    ///
    /// ```
    /// use rotcore::{RigidTransform, Vec3};
    /// let w = Vec3::new(0.0, 0.0, 1.0_f64);
    /// let v = Vec3::new(0.5, -0.25, 2.0);
    /// let (w2, v2) = RigidTransform::exp(w, v).log();
    /// assert!((w2 - w).norm() < 1e-15 && (v2 - v).norm() < 1e-15);
    /// ```
    #[must_use]
    pub fn exp(omega: Vec3<T>, v: Vec3<T>) -> Self {
        let theta = omega.norm();
        let (b, c) = v_coefficients(theta);
        let wv = omega.cross(v);
        let t = v + wv * b + omega.cross(wv) * c;
        Self::new(Quaternion::exp(omega), t)
    }

    /// The logarithm: the twist `(ω, v)` with `|ω| ≤ π` whose
    /// [`RigidTransform::exp`] is `self`.
    #[must_use]
    pub fn log(&self) -> (Vec3<T>, Vec3<T>) {
        let omega = self.rotation.log();
        let d = v_inverse_coefficient(omega.norm());
        let wt = omega.cross(self.translation);
        let v = self.translation - wt * T::HALF + omega.cross(wt) * d;
        (omega, v)
    }

    /// `self^t = exp(t log self)`: `t` of the way along the screw motion
    /// from the identity (shortest-arc branch of the rotation).
    #[must_use]
    pub fn powf(&self, t: T) -> Self {
        let (w, v) = self.log();
        Self::exp(w * t, v * t)
    }

    /// Screw-motion interpolation: `self · (self⁻¹ · other)^t`, the identity
    /// path of constant twist from `self` (t = 0) to `other` (t = 1).
    ///
    /// ```
    /// use rotcore::{Quaternion, RigidTransform, Vec3};
    /// let a = RigidTransform::IDENTITY;
    /// let b = RigidTransform::new(Quaternion::exp(Vec3::new(0.0, 0.0, 1.0_f64)),
    ///                             Vec3::new(0.0, 0.0, 2.0));
    /// let m = a.interpolate(&b, 0.5);
    /// // Half the turn and half the advance along the screw axis.
    /// assert!((m.rotation.log() - Vec3::new(0.0, 0.0, 0.5)).norm() < 1e-15);
    /// assert!((m.translation - Vec3::new(0.0, 0.0, 1.0)).norm() < 1e-15);
    /// ```
    #[must_use]
    pub fn interpolate(&self, other: &Self, t: T) -> Self {
        *self * (self.inverse() * *other).powf(t)
    }
}
