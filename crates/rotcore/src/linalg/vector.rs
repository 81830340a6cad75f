//! A minimal 3-vector used by every rotation form.

use crate::Real;
use core::ops::{Add, AddAssign, Div, Index, IndexMut, Mul, Neg, Sub, SubAssign};

/// A column 3-vector `(x, y, z)` in the right-handed Cartesian frame of docs/SPEC.md.
///
/// # Examples
///
/// ```
/// use rotcore::Vec3;
/// // Right-handed axes: X × Y = Z.
/// assert_eq!(Vec3::<f64>::X.cross(Vec3::Y), Vec3::Z);
/// let v = Vec3::new(3.0_f64, 4.0, 0.0);
/// assert_eq!(v.norm(), 5.0);
/// assert_eq!(v.to_array(), [3.0, 4.0, 0.0]);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Vec3<T> {
    /// X component.
    pub x: T,
    /// Y component.
    pub y: T,
    /// Z component.
    pub z: T,
}

impl<T: Real> Vec3<T> {
    /// The zero vector.
    pub const ZERO: Self = Self::new(T::ZERO, T::ZERO, T::ZERO);
    /// Unit vector along X.
    pub const X: Self = Self::new(T::ONE, T::ZERO, T::ZERO);
    /// Unit vector along Y.
    pub const Y: Self = Self::new(T::ZERO, T::ONE, T::ZERO);
    /// Unit vector along Z.
    pub const Z: Self = Self::new(T::ZERO, T::ZERO, T::ONE);

    /// Builds a vector from its components.
    #[must_use]
    #[inline]
    pub const fn new(x: T, y: T, z: T) -> Self {
        Self { x, y, z }
    }
    /// Builds a vector from an array `[x, y, z]`.
    #[must_use]
    #[inline]
    pub const fn from_array(a: [T; 3]) -> Self {
        Self::new(a[0], a[1], a[2])
    }
    /// The components as `[x, y, z]`.
    #[must_use]
    #[inline]
    pub const fn to_array(self) -> [T; 3] {
        [self.x, self.y, self.z]
    }
    /// Unit vector along reference axis `i` (0 = X, 1 = Y, 2 = Z).
    ///
    /// # Panics
    /// If `i > 2`.
    #[must_use]
    pub fn unit(i: usize) -> Self {
        let mut v = Self::ZERO;
        v[i] = T::ONE;
        v
    }
    /// Dot product.
    #[must_use]
    #[inline]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Cross product `self × o`.
    #[must_use]
    #[inline]
    pub fn cross(self, o: Self) -> Self {
        Self::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    /// Squared Euclidean length.
    #[must_use]
    #[inline]
    pub fn norm_squared(self) -> T {
        self.dot(self)
    }
    /// Euclidean length: `sqrt(x² + y² + z²)`, falling back to `hypot`
    /// (no overflow or underflow) when the squares leave the normal range.
    #[must_use]
    #[inline]
    pub fn norm(self) -> T {
        let n2 = self.norm_squared();
        if n2.is_finite() && n2 >= T::MIN_POSITIVE / T::EPSILON {
            n2.sqrt()
        } else {
            self.x.hypot(self.y).hypot(self.z)
        }
    }
    /// Largest absolute component; NaN when a component is NaN (so that
    /// `v.max_abs() <= tol` fails for a NaN vector).
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::Vec3;
    /// assert_eq!(Vec3::new(1.0, -3.0, 2.0).max_abs(), 3.0);
    /// assert!(Vec3::new(0.0, f64::NAN, 1.0).max_abs().is_nan());
    /// ```
    #[must_use]
    pub fn max_abs(self) -> T {
        crate::linalg::real::max_abs_nan([self.x, self.y, self.z])
    }
    /// Sum of absolute components.
    #[must_use]
    pub fn sum_abs(self) -> T {
        self.x.abs() + self.y.abs() + self.z.abs()
    }
    /// The unit vector along `self`, or `None` for a zero or non-finite vector.
    #[must_use]
    pub fn try_normalize(self) -> Option<Self> {
        if !self.is_finite() {
            return None;
        }
        // Dividing by the largest component first keeps the norm finite for
        // components near the top of the range (three of 1.7e308).
        let big = self.max_abs();
        if crate::linalg::real::at_most(big, T::ZERO) {
            return None;
        }
        let v = self / big;
        Some(v / v.norm())
    }
    /// `true` when every component is finite.
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
    /// Converts every component to another scalar type.
    #[must_use]
    pub fn cast<U: Real>(self) -> Vec3<U> {
        Vec3::new(
            U::from_f64(self.x.to_f64()),
            U::from_f64(self.y.to_f64()),
            U::from_f64(self.z.to_f64()),
        )
    }
    /// Some unit vector perpendicular to `self` (which need not be unit).
    #[must_use]
    pub fn any_perpendicular(self) -> Self {
        let a = self.abs_components();
        let other = if a.x <= a.y && a.x <= a.z {
            Self::X
        } else if a.y <= a.z {
            Self::Y
        } else {
            Self::Z
        };
        self.cross(other).try_normalize().unwrap_or(Self::X)
    }
    fn abs_components(self) -> Self {
        Self::new(self.x.abs(), self.y.abs(), self.z.abs())
    }
}

impl<T: Real> Index<usize> for Vec3<T> {
    type Output = T;
    fn index(&self, i: usize) -> &T {
        match i {
            0 => &self.x,
            1 => &self.y,
            2 => &self.z,
            _ => panic!("Vec3 index {i} out of range"),
        }
    }
}
impl<T: Real> IndexMut<usize> for Vec3<T> {
    fn index_mut(&mut self, i: usize) -> &mut T {
        match i {
            0 => &mut self.x,
            1 => &mut self.y,
            2 => &mut self.z,
            _ => panic!("Vec3 index {i} out of range"),
        }
    }
}
impl<T: Real> Add for Vec3<T> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl<T: Real> AddAssign for Vec3<T> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<T: Real> Sub for Vec3<T> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl<T: Real> SubAssign for Vec3<T> {
    #[inline]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}
impl<T: Real> Neg for Vec3<T> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}
impl<T: Real> Mul<T> for Vec3<T> {
    type Output = Self;
    #[inline]
    fn mul(self, s: T) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}
impl<T: Real> Div<T> for Vec3<T> {
    type Output = Self;
    #[inline]
    fn div(self, s: T) -> Self {
        Self::new(self.x / s, self.y / s, self.z / s)
    }
}
impl<T: Real> From<[T; 3]> for Vec3<T> {
    fn from(a: [T; 3]) -> Self {
        Self::from_array(a)
    }
}
impl<T: Real> From<Vec3<T>> for [T; 3] {
    fn from(v: Vec3<T>) -> Self {
        v.to_array()
    }
}
