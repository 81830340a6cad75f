//! The rotation (Gibbs, Rodrigues) vector r = (l, m, n) tan(θ/2) of
//! docs/SPEC.md §5, with its composition laws for two and three rotations.

use crate::error::check_finite;
use crate::{Matrix3, Quaternion, Real, Rotation3, RotationError, Vec3};

/// A rotation as r = (u, v, w) = (l, m, n) tan(θ/2). Active reading.
///
/// Every rotation except a half-turn (θ = π, r infinite) has one. Conversions
/// that would produce a half-turn return [`RotationError::HalfTurn`] (with the
/// axis), and the composition laws return [`GibbsComposition::HalfTurn`].
///
/// # Examples
///
/// ```
/// use rotcore::{GibbsComposition, GibbsVector, Vec3};
/// // r = axis · tan(θ/2): (1, 0, 0) is 90° about X.
/// let r1 = GibbsVector::try_new(Vec3::new(1.0_f64, 0.0, 0.0))?;
/// assert!((r1.rotate(Vec3::Y) - Vec3::Z).norm() < 1e-15);
/// // r1 first, then r2: (r2 + r1 + r2 × r1) / (1 − r2 · r1) = (1, 1, −1).
/// let r2 = GibbsVector::try_new(Vec3::new(0.0, 1.0, 0.0))?;
/// let r = r1.then(&r2).finite()?;
/// assert!((r.vector() - Vec3::new(1.0, 1.0, -1.0)).norm() < 1e-15);
/// // 90° then 90° about X is a half-turn: r is infinite, and that is a value.
/// assert!(matches!(r1.then(&r1), GibbsComposition::HalfTurn(_)));
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GibbsVector<T> {
    r: Vec3<T>,
}

/// The result of composing rotation vectors: finite, or a half-turn
/// (denominator zero to rounding) carried by its unit axis.
///
/// # Examples
///
/// ```
/// use rotcore::{GibbsComposition, GibbsVector, RotationError, Vec3};
/// let r = GibbsVector::try_new(Vec3::new(0.0_f64, 0.0, 1.0))?; // 90° about Z
/// match r.then(&r) {
///     GibbsComposition::HalfTurn(axis) => assert!((axis - Vec3::Z).norm() < 1e-15),
///     GibbsComposition::Finite(g) => panic!("180° has no finite Gibbs vector: {g:?}"),
/// }
/// assert!(matches!(r.then(&r).finite(), Err(RotationError::HalfTurn { .. })));
/// // The quaternion exists either way.
/// assert!((r.then(&r).to_quaternion().angle() - std::f64::consts::PI).abs() < 1e-15);
/// # Ok::<(), RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GibbsComposition<T> {
    /// An ordinary result.
    Finite(GibbsVector<T>),
    /// A half-turn about this unit axis (r at infinity).
    HalfTurn(Vec3<T>),
}

impl<T: Real> GibbsComposition<T> {
    /// The quaternion of the result (a half-turn has ρ = 0).
    #[must_use]
    pub fn to_quaternion(&self) -> Quaternion<T> {
        match self {
            Self::Finite(g) => g.to_quaternion(),
            Self::HalfTurn(a) => Quaternion::from_parts_normalized(*a, T::ZERO),
        }
    }
    /// The finite result.
    ///
    /// # Errors
    /// [`RotationError::HalfTurn`].
    pub fn finite(self) -> Result<GibbsVector<T>, RotationError> {
        match self {
            Self::Finite(g) => Ok(g),
            Self::HalfTurn(a) => Err(RotationError::HalfTurn {
                axis: a.cast::<f64>().to_array(),
            }),
        }
    }
}

impl<T: Real> GibbsVector<T> {
    /// The null rotation r = 0.
    pub const IDENTITY: Self = Self { r: Vec3::ZERO };

    /// Checked constructor (any length, finite).
    ///
    /// # Errors
    /// [`RotationError::NonFinite`].
    pub fn try_new(r: Vec3<T>) -> Result<Self, RotationError> {
        check_finite("rotation (Gibbs) vector", &r.to_array())?;
        Ok(Self { r })
    }
    /// The vector r.
    #[must_use]
    pub const fn vector(&self) -> Vec3<T> {
        self.r
    }
    /// t² = r·r = tan²(θ/2).
    #[must_use]
    pub fn t_squared(&self) -> T {
        self.r.norm_squared()
    }

    /// From a quaternion: r = (λ, μ, ν)/ρ.
    ///
    /// A |ρ| at or below [`GibbsVector::half_turn_threshold`] (4 ε) is a
    /// half-turn: ρ there is rounding noise (a half-turn built from `π`
    /// has ρ = cos(π/2) ≈ 6e-17 in f64), and dividing by it would give a
    /// vector of 1e16 whose direction and size are noise too.
    ///
    /// # Errors
    /// [`RotationError::HalfTurn`] (with the canonical axis, first non-zero
    /// component positive) when |ρ| ≤ 4 ε.
    pub fn try_from_quaternion(q: &Quaternion<T>) -> Result<Self, RotationError> {
        match composition_of(q) {
            GibbsComposition::Finite(g) => Ok(g),
            h @ GibbsComposition::HalfTurn(_) => h.finite(),
        }
    }
    /// The |ρ| at or below which a quaternion is taken as a half-turn: 4 ε.
    #[must_use]
    pub fn half_turn_threshold() -> T {
        T::TWO * T::TWO * T::EPSILON
    }
    /// (r, 1) / sqrt(1 + t²), computed without overflow for large r.
    #[must_use]
    pub fn to_quaternion(&self) -> Quaternion<T> {
        let big = self.r.max_abs();
        if big > T::ONE {
            // Divide through by the largest component first.
            let v = self.r / big;
            Quaternion::from_parts_normalized(v, big.recip())
        } else {
            Quaternion::from_parts_normalized(self.r, T::ONE)
        }
    }
    /// The matrix of docs/SPEC.md §5:
    /// `R_IJ = [δ_IJ (1 − u_k u_k) + 2 (u_I u_J − ε_IJl u_l)] / (1 + t²)`.
    #[must_use]
    pub fn to_rotation(&self) -> Rotation3<T> {
        if self.r.max_abs() > large::<T>() {
            // t² would overflow (and 1 − t² lose the 1): through the quaternion.
            return self.to_quaternion().to_rotation();
        }
        let r = self.r;
        let t2 = r.norm_squared();
        let d = T::ONE + t2;
        let diag = T::ONE - t2;
        let two = T::TWO;
        let (u, v, w) = (r.x, r.y, r.z);
        Rotation3::from_matrix_unchecked(
            Matrix3::from_rows([
                [diag + two * u * u, two * (u * v - w), two * (u * w + v)],
                [two * (v * u + w), diag + two * v * v, two * (v * w - u)],
                [two * (w * u - v), two * (w * v + u), diag + two * w * w],
            ])
            .scale(d.recip()),
        )
    }
    /// Rotates `d` directly: `R d = d + 2/(1 + t²) (r × d + r × (r × d))`.
    #[must_use]
    pub fn rotate(&self, d: Vec3<T>) -> Vec3<T> {
        if self.r.max_abs() > large::<T>() {
            // t² and r × (r × d) would overflow or lose the rotation.
            return self.to_quaternion().rotate(d);
        }
        let rd = self.r.cross(d);
        d + (rd + self.r.cross(rd)) * (T::TWO / (T::ONE + self.t_squared()))
    }
    /// The inverse (−r).
    #[must_use]
    pub fn inverse(&self) -> Self {
        Self { r: -self.r }
    }

    /// Composition, `self` (r1) first, then `r2`:
    /// `r = (r2 + r1 + r2 × r1) / (1 − r2·r1)`.
    ///
    /// When the denominator is zero to rounding (|1 − r2·r1| ≤ 4ε(1 + |r2·r1|))
    /// the result is a half-turn and is returned as such, never as inf/NaN.
    #[must_use]
    pub fn then(&self, r2: &Self) -> GibbsComposition<T> {
        if self.r.max_abs().max(r2.r.max_abs()) > large::<T>() {
            return composition_of(&(r2.to_quaternion() * self.to_quaternion()));
        }
        let (a, b) = (self.r, r2.r);
        let dot = b.dot(a);
        let num = b + a + b.cross(a);
        let den = T::ONE - dot;
        finish(num, den, T::ONE + dot.abs())
    }

    /// Composition of three, `self` (r1) first, then `r2`, then `r3`
    /// (docs/SPEC.md §5, three-rotation formula). Half-turn handling as
    /// [`GibbsVector::then`].
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{GibbsVector, Vec3};
    /// // r1, then r2, then r3 (docs/SPEC.md §5): (1/3, 1, −1/3).
    /// let r1 = GibbsVector::try_new(Vec3::new(1.0_f64, 0.0, 0.0))?;
    /// let r2 = GibbsVector::try_new(Vec3::new(0.0, 1.0, 0.0))?;
    /// let r3 = GibbsVector::try_new(Vec3::new(0.0, 0.0, 0.5))?;
    /// let r = r1.then_pair(&r2, &r3).finite()?;
    /// assert!((r.vector() - Vec3::new(1.0 / 3.0, 1.0, -1.0 / 3.0)).norm() < 1e-15);
    /// # Ok::<(), rotcore::RotationError>(())
    /// ```
    #[must_use]
    pub fn then_pair(&self, r2: &Self, r3: &Self) -> GibbsComposition<T> {
        if self.r.max_abs().max(r2.r.max_abs()).max(r3.r.max_abs()) > large::<T>() {
            let q = r3.to_quaternion() * r2.to_quaternion() * self.to_quaternion();
            return composition_of(&q);
        }
        let (r1, r2, r3) = (self.r, r2.r, r3.r);
        let num = r3 * (T::ONE - r1.dot(r2))
            + r2 * (T::ONE + r3.dot(r1))
            + r1 * (T::ONE - r3.dot(r2))
            + r3.cross(r2)
            + r3.cross(r1)
            + r2.cross(r1);
        let triple = r3.dot(r2.cross(r1));
        let den = T::ONE - r1.dot(r2) - r2.dot(r3) - r3.dot(r1) - triple;
        let scale = T::ONE + r1.dot(r2).abs() + r2.dot(r3).abs() + r3.dot(r1).abs() + triple.abs();
        finish(num, den, scale)
    }
}

/// Components above 1/√ε: products of two of them lose the sum they are
/// added to and products of three overflow sooner, so the composition laws
/// and the direct rotation go through the quaternion there.
fn large<T: Real>() -> T {
    T::EPSILON.sqrt().recip()
}

/// The Gibbs vector of a unit quaternion, or a half-turn when |ρ| is at or
/// below the threshold (axis made canonical).
fn composition_of<T: Real>(q: &Quaternion<T>) -> GibbsComposition<T> {
    if q.rho().abs() <= GibbsVector::<T>::half_turn_threshold() {
        return half_turn(q.vector());
    }
    let r = q.vector() / q.rho();
    if r.is_finite() {
        GibbsComposition::Finite(GibbsVector { r })
    } else {
        half_turn(q.vector())
    }
}

/// The half-turn about the direction of `v`, with the axis made canonical
/// (first non-zero component positive): the axes ±a are the same
/// half-turn, and the sign of a rounding-level ρ must not choose between
/// them.
fn half_turn<T: Real>(v: Vec3<T>) -> GibbsComposition<T> {
    let a = v.try_normalize().unwrap_or(Vec3::Z);
    let first = [a.x, a.y, a.z]
        .into_iter()
        .find(|c| *c != T::ZERO)
        .unwrap_or(T::ONE);
    GibbsComposition::HalfTurn(if first < T::ZERO { -a } else { a })
}

/// `num / den`, or a half-turn when `den` is zero within rounding of terms of
/// size `scale`.
fn finish<T: Real>(num: Vec3<T>, den: T, scale: T) -> GibbsComposition<T> {
    let four = T::from_u32(4);
    if den.abs() <= four * T::EPSILON * scale {
        return half_turn(num);
    }
    let r = num / den;
    if r.is_finite() {
        GibbsComposition::Finite(GibbsVector { r })
    } else {
        half_turn(num)
    }
}
