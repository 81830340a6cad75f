//! A general 3×3 matrix (row-major), the raw material of the matrix forms.

use crate::{Real, Vec3};
use core::ops::Mul;

/// A general 3×3 matrix stored row-major: `m[i][j]` is row `i`, column `j`.
///
/// It carries no promise of orthogonality; [`crate::Rotation3`] and
/// [`crate::Orthogonal3`] are the checked forms.
///
/// # Examples
///
/// ```
/// use rotcore::{Matrix3, Vec3};
/// // Stored by rows, acting on column vectors: v' = M v.
/// let m = Matrix3::from_rows([[0.0_f64, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
/// assert_eq!(m.mul_vec(Vec3::X), Vec3::Y);
/// assert_eq!(m.col(0), Vec3::Y); // column J is the image of axis J
/// assert_eq!(m.row(0), Vec3::new(0.0, -1.0, 0.0));
/// assert_eq!(m.determinant(), 1.0);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Matrix3<T> {
    /// Rows.
    pub m: [[T; 3]; 3],
}

impl<T: Real> Matrix3<T> {
    /// The identity matrix.
    pub const IDENTITY: Self = Self::from_rows([
        [T::ONE, T::ZERO, T::ZERO],
        [T::ZERO, T::ONE, T::ZERO],
        [T::ZERO, T::ZERO, T::ONE],
    ]);

    /// Builds a matrix from its rows.
    #[must_use]
    #[inline]
    pub const fn from_rows(m: [[T; 3]; 3]) -> Self {
        Self { m }
    }
    /// Builds a matrix from nine numbers in row-major order.
    #[must_use]
    pub const fn from_row_major(a: [T; 9]) -> Self {
        Self::from_rows([[a[0], a[1], a[2]], [a[3], a[4], a[5]], [a[6], a[7], a[8]]])
    }
    /// The nine elements in row-major order.
    #[must_use]
    pub const fn to_row_major(&self) -> [T; 9] {
        let m = &self.m;
        [
            m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
        ]
    }
    /// Builds a matrix whose columns are `a`, `b`, `c`.
    #[must_use]
    pub const fn from_cols(a: Vec3<T>, b: Vec3<T>, c: Vec3<T>) -> Self {
        Self::from_rows([[a.x, b.x, c.x], [a.y, b.y, c.y], [a.z, b.z, c.z]])
    }
    /// Row `i` as a vector.
    #[must_use]
    pub const fn row(&self, i: usize) -> Vec3<T> {
        Vec3::from_array(self.m[i])
    }
    /// Column `j` as a vector.
    #[must_use]
    pub const fn col(&self, j: usize) -> Vec3<T> {
        Vec3::new(self.m[0][j], self.m[1][j], self.m[2][j])
    }
    /// The transpose.
    #[must_use]
    pub const fn transpose(&self) -> Self {
        let m = &self.m;
        Self::from_rows([
            [m[0][0], m[1][0], m[2][0]],
            [m[0][1], m[1][1], m[2][1]],
            [m[0][2], m[1][2], m[2][2]],
        ])
    }
    /// The determinant.
    #[must_use]
    pub fn determinant(&self) -> T {
        self.row(0).dot(self.row(1).cross(self.row(2)))
    }
    /// The trace.
    #[must_use]
    pub fn trace(&self) -> T {
        self.m[0][0] + self.m[1][1] + self.m[2][2]
    }
    /// Matrix × column vector.
    #[must_use]
    #[inline]
    pub fn mul_vec(&self, v: Vec3<T>) -> Vec3<T> {
        let m = &self.m;
        Vec3::new(
            m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
        )
    }
    /// Matrix product `self · o`.
    #[must_use]
    pub fn mul_mat(&self, o: &Self) -> Self {
        let mut r = [[T::ZERO; 3]; 3];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate() {
                *e = self.m[i][0] * o.m[0][j] + self.m[i][1] * o.m[1][j] + self.m[i][2] * o.m[2][j];
            }
        }
        Self::from_rows(r)
    }
    /// Every element multiplied by `s`.
    #[must_use]
    pub fn scale(&self, s: T) -> Self {
        Self::from_rows(self.m.map(|r| r.map(|e| e * s)))
    }
    /// `true` when every element is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.m.iter().flatten().all(|e| e.is_finite())
    }
    /// Largest absolute element of `Mᵀ M − I`: how far the matrix is from
    /// orthogonal. NaN when any element is NaN (never 0 for a NaN matrix).
    #[must_use]
    pub fn orthogonality_deviation(&self) -> T {
        let p = self.transpose().mul_mat(self);
        (p - Self::IDENTITY).max_abs()
    }
    /// Largest absolute element of `self − o`; NaN when any difference is
    /// NaN, so a comparison `diff <= tol` fails for a NaN matrix.
    #[must_use]
    pub fn max_abs_diff(&self, o: &Self) -> T {
        (*self - *o).max_abs()
    }
    /// Largest absolute element, NaN-propagating.
    #[must_use]
    pub fn max_abs(&self) -> T {
        crate::linalg::real::max_abs_nan(self.m.iter().flatten().copied())
    }
    /// The angle of the matrix taken as a rotation about the unit `axis`:
    /// `atan2(a · vee(M − Mᵀ), tr M − aᵀ M a)`. The cosine term is the trace
    /// of the block acting in the plane normal to the axis, so for a
    /// reference axis it reads only that 2×2 block.
    #[must_use]
    pub(crate) fn angle_about(&self, axis: Vec3<T>) -> T {
        let a = &self.m;
        let vee = Vec3::new(a[2][1] - a[1][2], a[0][2] - a[2][0], a[1][0] - a[0][1]);
        axis.dot(vee)
            .atan2(self.trace() - axis.dot(self.mul_vec(axis)))
    }
    /// Converts every element to another scalar type.
    #[must_use]
    pub fn cast<U: Real>(&self) -> Matrix3<U> {
        Matrix3::from_rows(self.m.map(|r| r.map(|e| U::from_f64(e.to_f64()))))
    }
}

impl<T: Real> core::ops::Sub for Matrix3<T> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::from_rows(core::array::from_fn(|i| {
            core::array::from_fn(|j| self.m[i][j] - o.m[i][j])
        }))
    }
}
impl<T: Real> Mul for Matrix3<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        self.mul_mat(&o)
    }
}
impl<T: Real> Mul<Vec3<T>> for Matrix3<T> {
    type Output = Vec3<T>;
    fn mul(self, v: Vec3<T>) -> Vec3<T> {
        self.mul_vec(v)
    }
}
