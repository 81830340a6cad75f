//! The four parameters (λ, μ, ν, ρ) of docs/SPEC.md §6: Euler–Rodrigues parameters,
//! i.e. the unit quaternion. This is the hub every other form converts through.

use crate::error::{check_finite, check_unit};
use crate::{Matrix3, Real, RotationError, Vec3};
use core::ops::Mul;

/// A rotation as the unit quaternion (λ, μ, ν, ρ) = (l s, m s, n s, c) with
/// s = sin(θ/2), c = cos(θ/2) (docs/SPEC.md §6).
///
/// * Storage order is **scalar last**: (λ, μ, ν) is the vector part, ρ the scalar.
/// * **Active** reading: [`Quaternion::rotate`] turns the vector, axes fixed
///   (`v' = q v q̄`). The passive reading is [`Quaternion::inverse`].
/// * **Product order**: `q2 * q1` applies `q1` first, like the matrix product
///   `R2 R1`.
/// * `q` and `−q` are the same rotation; [`Quaternion::canonical`] picks ρ ≥ 0.
///
/// The value is always unit (to rounding): constructors check or normalise.
///
/// # Examples
///
/// ```
/// use rotcore::{Quaternion, Vec3};
/// // Scalar last: (λ, μ, ν, ρ) = (axis · sin θ/2, cos θ/2). 90° about Z:
/// let h = 0.5f64.sqrt();
/// let qz = Quaternion::try_new(0.0, 0.0, h, h)?;
/// assert!((qz.rotate(Vec3::X) - Vec3::Y).norm() < 1e-15); // active
/// assert!((qz.to_array()[3] - h).abs() < 1e-15); // ρ, the scalar, is last
/// // `qz * qx` applies qx first (like R2 R1); `qx.then(&qz)` is the same.
/// let qx = Quaternion::try_from_axis_angle(Vec3::X, 90f64.to_radians())?;
/// assert_eq!(qx.then(&qz), qz * qx);
/// let v = Vec3::new(1.0, 2.0, 3.0);
/// assert!(((qz * qx).rotate(v) - qz.rotate(qx.rotate(v))).norm() < 1e-14);
/// // q and −q are the same rotation; `canonical` picks ρ ≥ 0.
/// assert_eq!(Quaternion::try_new(0.0, 0.0, -h, -h)?.canonical(), qz);
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Quaternion<T> {
    v: Vec3<T>,
    w: T,
}

impl<T: Real> Default for Quaternion<T> {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl<T: Real> Quaternion<T> {
    /// The null rotation (0, 0, 0, 1).
    pub const IDENTITY: Self = Self {
        v: Vec3::ZERO,
        w: T::ONE,
    };

    /// Checked constructor from (λ, μ, ν, ρ): finite and unit within
    /// [`Real::TOLERANCE`]; the accepted value is renormalised (kept as
    /// given when it is unit to 4 ε already).
    ///
    /// # Errors
    /// [`RotationError::NonFinite`] or [`RotationError::NotUnit`].
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::Quaternion;
    /// assert!(Quaternion::try_new(0.0_f64, 0.0, 0.0, 2.0).is_err()); // not unit
    /// // Normalising on purpose is a different constructor:
    /// let q = Quaternion::try_from_unnormalized(0.0_f64, 0.0, 0.0, 2.0)?;
    /// assert_eq!(q, Quaternion::IDENTITY);
    /// # Ok::<(), rotcore::RotationError>(())
    /// ```
    pub fn try_new(lambda: T, mu: T, nu: T, rho: T) -> Result<Self, RotationError> {
        Self::try_new_with_tolerance(lambda, mu, nu, rho, T::TOLERANCE)
    }

    /// As [`Quaternion::try_new`] with an explicit tolerance on `|norm − 1|`.
    ///
    /// # Errors
    /// [`RotationError::NonFinite`] or [`RotationError::NotUnit`].
    pub fn try_new_with_tolerance(
        lambda: T,
        mu: T,
        nu: T,
        rho: T,
        tolerance: T,
    ) -> Result<Self, RotationError> {
        check_finite("quaternion", &[lambda, mu, nu, rho])?;
        // A sum of squares that overflows or underflows is far from unit.
        let n2 = (lambda * lambda + mu * mu) + (nu * nu + rho * rho);
        let n = n2.sqrt();
        check_unit("quaternion", n, tolerance)?;
        if (n2 - T::ONE).abs() <= T::from_u32(4) * T::EPSILON {
            // Unit to rounding already: kept bit for bit (so a quaternion
            // read back from its own components is the same value).
            Ok(Self::from_raw(Vec3::new(lambda, mu, nu), rho))
        } else {
            Ok(Self::from_raw(Vec3::new(lambda, mu, nu) / n, rho / n))
        }
    }

    /// Normalising constructor: any finite non-zero 4-vector, scaled to unit.
    ///
    /// # Errors
    /// [`RotationError::NonFinite`] or [`RotationError::Zero`].
    pub fn try_from_unnormalized(lambda: T, mu: T, nu: T, rho: T) -> Result<Self, RotationError> {
        let n2 = (lambda * lambda + mu * mu) + (nu * nu + rho * rho);
        // Fast path: a finite norm² well inside the normal range. Above the
        // lower bound the largest component's square is 1/ε² above the
        // smallest normal, so squares that underflow weigh nothing; NaN,
        // infinite, tiny and huge input take the scaled path below.
        let low = T::MIN_POSITIVE / (T::EPSILON * T::EPSILON);
        if n2 >= low && n2 <= T::MIN_POSITIVE.recip() {
            let k = n2.sqrt();
            return Ok(Self::from_raw(Vec3::new(lambda, mu, nu) / k, rho / k));
        }
        Self::from_unnormalized_scaled(lambda, mu, nu, rho)
    }

    /// [`Quaternion::try_from_unnormalized`] for any input: divides by the
    /// largest component first (the norm of four components near the top of
    /// the range overflows, near the bottom it underflows).
    fn from_unnormalized_scaled(lambda: T, mu: T, nu: T, rho: T) -> Result<Self, RotationError> {
        check_finite("quaternion", &[lambda, mu, nu, rho])?;
        let big = lambda.abs().max(mu.abs()).max(nu.abs()).max(rho.abs());
        if crate::linalg::real::at_most(big, T::ZERO) {
            return Err(RotationError::Zero { what: "quaternion" });
        }
        let (l, m, n, r) = (lambda / big, mu / big, nu / big, rho / big);
        // The largest is ±1 now: the sum of squares is in [1, 4].
        let k = ((l * l + m * m) + (n * n + r * r)).sqrt();
        Ok(Self::from_raw(Vec3::new(l, m, n) / k, r / k))
    }

    /// Checked constructor from `[λ, μ, ν, ρ]`.
    ///
    /// # Errors
    /// As [`Quaternion::try_new`].
    pub fn try_from_array(a: [T; 4]) -> Result<Self, RotationError> {
        Self::try_new(a[0], a[1], a[2], a[3])
    }

    /// Builds from parts that the caller guarantees form a unit quaternion.
    #[must_use]
    #[inline]
    pub(crate) const fn from_raw(v: Vec3<T>, w: T) -> Self {
        Self { v, w }
    }

    /// Builds from a vector part and scalar part that are unit to rounding,
    /// renormalising (for internal conversions whose output is unit by
    /// construction).
    #[must_use]
    pub(crate) fn from_parts_normalized(v: Vec3<T>, w: T) -> Self {
        let k = (v.norm_squared() + w * w).sqrt().recip();
        Self::from_raw(v * k, w * k)
    }

    /// The rotation through `angle` (radians, right-hand rule) about `axis`,
    /// which the caller guarantees to be unit (a reference axis, or one
    /// already normalised); [`Quaternion::try_from_axis_angle`] is the
    /// checked form.
    #[must_use]
    #[inline]
    pub fn from_axis_angle_unchecked(axis: Vec3<T>, angle: T) -> Self {
        debug_assert!(
            (axis.norm() - T::ONE).abs() <= T::TOLERANCE,
            "from_axis_angle_unchecked needs a unit axis; use try_from_axis_angle"
        );
        let (s, c) = (angle * T::HALF).sin_cos();
        Self::from_raw(axis * s, c)
    }

    /// The rotation through `angle` (radians, right-hand rule) about `axis`,
    /// normalised here.
    ///
    /// # Errors
    /// [`RotationError::NonFinite`] or [`RotationError::Zero`] (zero axis).
    pub fn try_from_axis_angle(axis: Vec3<T>, angle: T) -> Result<Self, RotationError> {
        crate::AxisAngle::try_from_unnormalized(axis, angle).map(|a| a.to_quaternion())
    }

    /// λ (= l sin θ/2).
    #[must_use]
    pub const fn lambda(&self) -> T {
        self.v.x
    }
    /// μ (= m sin θ/2).
    #[must_use]
    pub const fn mu(&self) -> T {
        self.v.y
    }
    /// ν (= n sin θ/2).
    #[must_use]
    pub const fn nu(&self) -> T {
        self.v.z
    }
    /// ρ (= cos θ/2), the scalar part.
    #[must_use]
    pub const fn rho(&self) -> T {
        self.w
    }
    /// The vector part (λ, μ, ν).
    #[must_use]
    pub const fn vector(&self) -> Vec3<T> {
        self.v
    }
    /// `[λ, μ, ν, ρ]`, scalar last.
    #[must_use]
    pub const fn to_array(&self) -> [T; 4] {
        [self.v.x, self.v.y, self.v.z, self.w]
    }

    /// The same rotation with ρ ≥ 0 (for ρ = 0, the first non-zero vector
    /// component is made positive), so that equal rotations compare equal.
    #[must_use]
    pub fn canonical(&self) -> Self {
        let flip = if self.w == T::ZERO {
            let first = [self.v.x, self.v.y, self.v.z]
                .into_iter()
                .find(|c| *c != T::ZERO)
                .unwrap_or(T::ZERO);
            first < T::ZERO
        } else {
            self.w < T::ZERO
        };
        if flip {
            Self::from_raw(-self.v, -self.w)
        } else {
            *self
        }
    }

    /// The conjugate, which is the inverse rotation (the passive reading).
    #[must_use]
    pub fn inverse(&self) -> Self {
        Self::from_raw(-self.v, self.w)
    }

    /// Dot product of the two 4-vectors (|dot| = cos of half the angle between).
    #[must_use]
    pub fn dot(&self, o: &Self) -> T {
        self.v.dot(o.v) + self.w * o.w
    }

    /// Rotation angle θ in [0, π] (accurate at every angle: `atan2`).
    #[must_use]
    pub fn angle(&self) -> T {
        T::TWO * self.v.norm().atan2(self.w.abs())
    }

    /// Angle in [0, π] of the rotation `o · self⁻¹` taking `self` to `o`.
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{Quaternion, Vec3};
    /// let a = Quaternion::try_from_axis_angle(Vec3::Z, 0.25_f64)?;
    /// let b = Quaternion::try_from_axis_angle(Vec3::Z, 1.0)?;
    /// assert!((a.angle_to(&b) - 0.75).abs() < 1e-15);
    /// # Ok::<(), rotcore::RotationError>(())
    /// ```
    #[must_use]
    pub fn angle_to(&self, o: &Self) -> T {
        (*o * self.inverse()).angle()
    }

    /// Hamilton product `self · o` = `self * o`: `o` is applied first, then
    /// `self`.
    #[must_use]
    #[inline]
    pub fn after(&self, o: &Self) -> Self {
        let [x, y, z, w] = T::quaternion_product(self.to_array(), o.to_array());
        Self::from_raw(Vec3::new(x, y, z), w)
    }

    /// `next · self` = `next * self`: `self` is applied first, then `next`.
    #[must_use]
    #[inline]
    pub fn then(&self, next: &Self) -> Self {
        next.after(self)
    }

    /// Rotates `d` actively: `d + 2ρ (u × d) + 2 u × (u × d)` with u = (λ, μ, ν).
    ///
    /// Error: at most 4 ε |d| per component (measured ≤ 3.4 ε |d| in f64
    /// against exact rational arithmetic, as for the matrix product `R d`),
    /// so a chain of transforms errs in proportion to the sizes of the
    /// vectors it passes through, not by a fixed number of ε.
    #[must_use]
    #[inline]
    pub fn rotate(&self, d: Vec3<T>) -> Vec3<T> {
        let t = self.v.cross(d) * T::TWO;
        d + t * self.w + self.v.cross(t)
    }

    /// The 3×3 matrix of docs/SPEC.md §6. Its diagonal `λ² − μ² − ν² + ρ²` is
    /// evaluated as `1 − 2(μ² + ν²)`, equal for the unit quaternions this
    /// type holds and cheaper (nine products).
    #[must_use]
    pub fn to_matrix(&self) -> Matrix3<T> {
        let (l, m, n, r) = (self.v.x, self.v.y, self.v.z, self.w);
        let (l2, m2, n2) = (l + l, m + m, n + n);
        let (ll, lm, ln) = (l * l2, l * m2, l * n2);
        let (mm, mn, nn) = (m * m2, m * n2, n * n2);
        let (rl, rm, rn) = (r * l2, r * m2, r * n2);
        let one = T::ONE;
        Matrix3::from_rows([
            [one - (mm + nn), lm - rn, ln + rm],
            [lm + rn, one - (ll + nn), mn - rl],
            [ln - rm, mn + rl, one - (ll + mm)],
        ])
    }

    /// Quaternion of a matrix that is orthogonal and proper to rounding
    /// (Shepperd's method: accurate at every angle, including θ = π).
    ///
    /// The result is canonical (ρ ≥ 0), and unit to a few ε plus half the
    /// matrix's orthogonality deviation: the matrix is trusted (finite,
    /// orthogonal to rounding, proper), as every [`crate::Rotation3`] is.
    /// Check another with
    /// [`crate::Rotation3::try_from_matrix`] or project it with
    /// [`crate::Rotation3::try_nearest`] first.
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{Quaternion, Rotation3};
    /// // Next to a half-turn, where the antisymmetric part of R is tiny.
    /// let theta = std::f64::consts::PI - 1e-9;
    /// let q = Quaternion::from_orthonormal_matrix(Rotation3::about_y(theta).matrix());
    /// assert!((q.angle() - theta).abs() < 1e-14);
    /// assert!(q.rho() >= 0.0);
    /// ```
    #[must_use]
    #[inline]
    pub fn from_orthonormal_matrix(a: &Matrix3<T>) -> Self {
        debug_assert!(
            a.is_finite(),
            "from_orthonormal_matrix needs a finite matrix"
        );
        // Shepperd's choice of the largest component in Day's branch order
        // (two comparisons): t = 4 × (that component)² ≥ 1, so nothing
        // cancels in it and every other component is a sum or difference
        // of off-diagonal elements scaled by 1/(2√t).
        let m = &a.m;
        let one = T::ONE;
        // t in two levels of adds (1 ∓ m22 beside m00 ∓ m11), the same
        // differences deciding the branch.
        let (t, [x, y, z, w]) = if m[2][2] < T::ZERO {
            let (c, d) = (one - m[2][2], m[0][0] - m[1][1]);
            if d > T::ZERO {
                let t = c + d;
                (
                    t,
                    [t, m[0][1] + m[1][0], m[2][0] + m[0][2], m[2][1] - m[1][2]],
                )
            } else {
                let t = c - d;
                (
                    t,
                    [m[0][1] + m[1][0], t, m[1][2] + m[2][1], m[0][2] - m[2][0]],
                )
            }
        } else {
            let (c, e) = (one + m[2][2], m[0][0] + m[1][1]);
            if e < T::ZERO {
                let t = c - e;
                (
                    t,
                    [m[2][0] + m[0][2], m[1][2] + m[2][1], t, m[1][0] - m[0][1]],
                )
            } else {
                let t = c + e;
                (
                    t,
                    [m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1], t],
                )
            }
        };
        // Shepperd's scale 1/(2√t), carrying the sign that makes ρ ≥ 0 (a
        // sign-bit copy, not a branch on the data). The result is unit to a
        // few ε because the matrix is orthogonal to rounding; one that is
        // orthogonal only to a tolerance is projected when a `Rotation3` is
        // built from it, once, not here at every conversion.
        let k = (T::HALF / t.sqrt()).copysign(w);
        let q = Self::from_raw(Vec3::new(x * k, y * k, z * k), w * k);
        if w == T::ZERO {
            q.canonical()
        } else {
            q
        }
    }

    /// The same rotation rescaled to unit norm: for a quaternion that has
    /// been through a long chain of products (each adds a few ε of norm
    /// drift) or came from a matrix orthogonal only to a tolerance.
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{Quaternion, Vec3};
    /// let step = Quaternion::try_from_axis_angle(Vec3::new(1.0_f32, 2.0, 3.0), 0.1)?;
    /// let mut q = Quaternion::IDENTITY;
    /// for _ in 0..100_000 {
    ///     q = q.then(&step);
    /// }
    /// let norm = |q: &Quaternion<f32>| q.dot(q).sqrt();
    /// assert!((norm(&q.renormalized()) - 1.0).abs() <= f32::EPSILON);
    /// # Ok::<(), rotcore::RotationError>(())
    /// ```
    #[must_use]
    pub fn renormalized(&self) -> Self {
        Self::from_parts_normalized(self.v, self.w)
    }

    /// Converts to another scalar type (renormalised there).
    #[must_use]
    pub fn cast<U: Real>(&self) -> Quaternion<U> {
        Quaternion::from_parts_normalized(self.v.cast(), U::from_f64(self.w.to_f64()))
    }

    /// `true` when both represent the same rotation within `tol` on the
    /// 4-vector (up to the sign of q).
    #[must_use]
    pub fn approx_eq(&self, o: &Self, tol: T) -> bool {
        let d = self.to_array();
        let e = o.to_array();
        let plus = (0..4).all(|i| (d[i] - e[i]).abs() <= tol);
        let minus = (0..4).all(|i| (d[i] + e[i]).abs() <= tol);
        plus || minus
    }
}

impl<T: Real> Mul for Quaternion<T> {
    type Output = Self;
    /// `q2 * q1`: apply `q1` first, then `q2`.
    #[inline]
    fn mul(self, o: Self) -> Self {
        self.after(&o)
    }
}

impl<T: Real> Mul<Vec3<T>> for Quaternion<T> {
    type Output = Vec3<T>;
    #[inline]
    fn mul(self, v: Vec3<T>) -> Vec3<T> {
        self.rotate(v)
    }
}

impl<T: Real> TryFrom<[T; 4]> for Quaternion<T> {
    type Error = RotationError;
    fn try_from(a: [T; 4]) -> Result<Self, RotationError> {
        Self::try_from_array(a)
    }
}
