//! The diagonal form (p, q, r) with its sign choice (docs/SPEC.md §4).

use crate::error::check_finite;
use crate::{Matrix3, Quaternion, Real, Rotation3, RotationError, Vec3};

/// The sign of one of P, Q, R, S.
///
/// # Examples
///
/// ```
/// use rotcore::Sign;
/// assert_eq!(Sign::of(-0.0_f64), Sign::Minus); // the sign bit counts
/// assert_eq!(Sign::from_char('+'), Some(Sign::Plus));
/// assert_eq!(Sign::Minus.value::<f32>(), -1.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Sign {
    /// Non-negative.
    #[default]
    Plus,
    /// Negative.
    Minus,
}

impl Sign {
    /// `+1` or `−1` in the scalar type.
    #[must_use]
    pub fn value<T: Real>(self) -> T {
        match self {
            Self::Plus => T::ONE,
            Self::Minus => -T::ONE,
        }
    }
    /// The sign of `x` (`Plus` for +0, `Minus` for −0 and negatives).
    #[must_use]
    pub fn of<T: Real>(x: T) -> Self {
        if x.is_sign_negative() {
            Self::Minus
        } else {
            Self::Plus
        }
    }
    /// `'+'` or `'-'`.
    #[must_use]
    pub const fn to_char(self) -> char {
        match self {
            Self::Plus => '+',
            Self::Minus => '-',
        }
    }
    /// Parses `'+'` or `'-'`.
    #[must_use]
    pub const fn from_char(c: char) -> Option<Self> {
        match c {
            '+' => Some(Self::Plus),
            '-' => Some(Self::Minus),
            _ => None,
        }
    }
}

/// A rotation as its diagonal (p, q, r) plus the signs of (P, Q, R, S), the
/// signs of l, m, n and sin θ (docs/SPEC.md §4). P, Q, R, S = 2λ, 2μ, 2ν, 2ρ.
///
/// Real (P, Q, R, S) confine (p, q, r) to the tetrahedron with vertices
/// (1,1,1), (1,−1,−1), (−1,1,−1), (−1,−1,1); points outside are rejected.
/// The signs (P,Q,R,S) and (−P,−Q,−R,−S) give the same matrix; conversions
/// to this form return S ≥ 0. The form is ill-conditioned where a radicand is
/// near zero (a component of q near 0, e.g. near the identity): there a
/// rounding error δ in p, q, r becomes an error of order √δ in the rotation.
///
/// # Examples
///
/// ```
/// use rotcore::{Pqr, Quaternion, RotationError, Sign};
/// // 120° about [111]: diagonal (0, 0, 0), P = Q = R = S = 1 (docs/SPEC.md §4).
/// let p = Pqr::try_new(0.0_f64, 0.0, 0.0, [Sign::Plus; 4])?;
/// assert!(p.to_quaternion().approx_eq(&Quaternion::try_new(0.5, 0.5, 0.5, 0.5)?, 1e-15));
/// // Outside the tetrahedron no rotation has that diagonal.
/// assert!(matches!(
///     Pqr::try_new(1.0, 1.0, -1.0, [Sign::Plus; 4]),
///     Err(RotationError::OutsideTetrahedron { .. })
/// ));
/// # Ok::<(), RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pqr<T> {
    diag: Vec3<T>,
    signs: [Sign; 4],
}

impl<T: Real> Pqr<T> {
    /// Checked constructor: finite and inside the tetrahedron (each radicand
    /// ≥ −[`Real::TOLERANCE`]; radicands within the tolerance below zero are
    /// taken as zero, i.e. on a face).
    ///
    /// # Errors
    /// [`RotationError::NonFinite`] or [`RotationError::OutsideTetrahedron`].
    pub fn try_new(p: T, q: T, r: T, signs: [Sign; 4]) -> Result<Self, RotationError> {
        check_finite("(p, q, r)", &[p, q, r])?;
        let this = Self {
            diag: Vec3::new(p, q, r),
            signs,
        };
        let rad = this.radicands();
        let worst = rad.iter().fold(rad[0], |a, b| a.min(*b));
        if !crate::linalg::real::at_most(-T::TOLERANCE, worst) {
            return Err(RotationError::OutsideTetrahedron {
                pqr: [p.to_f64(), q.to_f64(), r.to_f64()],
                worst: worst.to_f64(),
            });
        }
        Ok(this)
    }
    /// The diagonal (p, q, r).
    #[must_use]
    pub const fn diagonal(&self) -> Vec3<T> {
        self.diag
    }
    /// The signs of (P, Q, R, S).
    #[must_use]
    pub const fn signs(&self) -> [Sign; 4] {
        self.signs
    }
    /// `1+p−q−r, 1−p+q−r, 1−p−q+r, 1+p+q+r` (= P², Q², R², S²).
    #[must_use]
    pub fn radicands(&self) -> [T; 4] {
        let Vec3 { x: p, y: q, z: r } = self.diag;
        [
            T::ONE + p - q - r,
            T::ONE - p + q - r,
            T::ONE - p - q + r,
            T::ONE + p + q + r,
        ]
    }
    /// (P, Q, R, S) with their signs.
    #[must_use]
    pub fn pqrs(&self) -> [T; 4] {
        let rad = self.radicands();
        core::array::from_fn(|i| self.signs[i].value::<T>() * rad[i].max(T::ZERO).sqrt())
    }
    /// The quaternion (P, Q, R, S)/2.
    #[must_use]
    pub fn to_quaternion(&self) -> Quaternion<T> {
        let [pp, qq, rr, ss] = self.pqrs();
        Quaternion::from_parts_normalized(Vec3::new(pp, qq, rr), ss)
    }
    /// From a quaternion: p, q, r are the diagonal of its matrix; signs from
    /// the canonical quaternion (ρ ≥ 0).
    #[must_use]
    pub fn from_quaternion(q: &Quaternion<T>) -> Self {
        let q = q.canonical();
        let m = q.to_matrix();
        Self {
            diag: Vec3::new(m.m[0][0], m.m[1][1], m.m[2][2]),
            signs: q.to_array().map(Sign::of),
        }
    }
    /// The matrix M of docs/SPEC.md §4 built from P, Q, R, S.
    #[must_use]
    pub fn to_rotation(&self) -> Rotation3<T> {
        let [pp, qq, rr, ss] = self.pqrs();
        let Vec3 { x: p, y: q, z: r } = self.diag;
        let h = T::HALF;
        Rotation3::from_matrix_unchecked(Matrix3::from_rows([
            [p, (pp * qq - rr * ss) * h, (pp * rr + qq * ss) * h],
            [(pp * qq + rr * ss) * h, q, (qq * rr - pp * ss) * h],
            [(pp * rr - qq * ss) * h, (qq * rr + pp * ss) * h, r],
        ]))
    }
    /// Axis (l, m, n) = (P, Q, R)/T and sin θ = S T/2, cos θ = S²/2 − 1,
    /// with T = +√(4 − S²); `None` for the identity (T = 0).
    #[must_use]
    pub fn axis_sin_cos(&self) -> Option<(Vec3<T>, T, T)> {
        let [pp, qq, rr, ss] = self.pqrs();
        let four = T::TWO * T::TWO;
        let t = (four - ss * ss).max(T::ZERO).sqrt();
        (t > T::ZERO).then(|| {
            (
                Vec3::new(pp / t, qq / t, rr / t),
                ss * t * T::HALF,
                ss * ss * T::HALF - T::ONE,
            )
        })
    }
}
