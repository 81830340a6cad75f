//! A general 4×4 matrix (row-major) acting on homogeneous column 4-vectors.

use crate::{Matrix3, Real};
use core::ops::Mul;

/// A 4×4 matrix stored row-major, acting on column vectors `(x, y, z, w)`.
///
/// # Examples
///
/// ```
/// use rotcore::{Quaternion, RigidTransform, Vec3};
/// // Homogeneous: the point (x, y, z, 1) is rotated, then translated.
/// let t = RigidTransform::new(Quaternion::<f64>::IDENTITY, Vec3::new(1.0, 2.0, 3.0));
/// let m = t.to_matrix4();
/// assert_eq!(m.mul_vec4([1.0, 1.0, 1.0, 1.0]), [2.0, 3.0, 4.0, 1.0]);
/// assert_eq!(m.mul_vec4([1.0, 1.0, 1.0, 0.0]), [1.0, 1.0, 1.0, 0.0]); // a direction
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Matrix4<T> {
    /// Rows.
    pub m: [[T; 4]; 4],
}

impl<T: Real> Matrix4<T> {
    /// The identity matrix.
    pub const IDENTITY: Self = Self::from_rows([
        [T::ONE, T::ZERO, T::ZERO, T::ZERO],
        [T::ZERO, T::ONE, T::ZERO, T::ZERO],
        [T::ZERO, T::ZERO, T::ONE, T::ZERO],
        [T::ZERO, T::ZERO, T::ZERO, T::ONE],
    ]);

    /// Builds a matrix from its rows.
    #[must_use]
    #[inline]
    pub const fn from_rows(m: [[T; 4]; 4]) -> Self {
        Self { m }
    }
    /// The homogeneous matrix with the three affine rows `[A | t]` on top of
    /// `(0, 0, 0, 1)` (see [`crate::RigidTransform::to_rows`]).
    #[must_use]
    pub const fn from_affine_rows(rows: [[T; 4]; 3]) -> Self {
        Self::from_rows([
            rows[0],
            rows[1],
            rows[2],
            [T::ZERO, T::ZERO, T::ZERO, T::ONE],
        ])
    }
    /// The upper-left 3×3 block.
    #[must_use]
    pub fn upper_left(&self) -> Matrix3<T> {
        let m = &self.m;
        Matrix3::from_rows([
            [m[0][0], m[0][1], m[0][2]],
            [m[1][0], m[1][1], m[1][2]],
            [m[2][0], m[2][1], m[2][2]],
        ])
    }
    /// The transpose.
    #[must_use]
    pub fn transpose(&self) -> Self {
        let mut r = [[T::ZERO; 4]; 4];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate() {
                *e = self.m[j][i];
            }
        }
        Self::from_rows(r)
    }
    /// Matrix × column 4-vector.
    #[must_use]
    #[inline]
    pub fn mul_vec4(&self, v: [T; 4]) -> [T; 4] {
        let m = &self.m;
        core::array::from_fn(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2] + m[i][3] * v[3])
    }
    /// Matrix product `self · o`.
    #[must_use]
    pub fn mul_mat(&self, o: &Self) -> Self {
        let mut r = [[T::ZERO; 4]; 4];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate() {
                *e = (0..4).fold(T::ZERO, |acc, k| acc + self.m[i][k] * o.m[k][j]);
            }
        }
        Self::from_rows(r)
    }
    /// The determinant (cofactor expansion along the first row).
    #[must_use]
    pub fn determinant(&self) -> T {
        let m = &self.m;
        let minor = |c: usize| {
            let cols: [usize; 3] = match c {
                0 => [1, 2, 3],
                1 => [0, 2, 3],
                2 => [0, 1, 3],
                _ => [0, 1, 2],
            };
            Matrix3::from_rows(core::array::from_fn(|i| cols.map(|j| m[i + 1][j]))).determinant()
        };
        m[0][0] * minor(0) - m[0][1] * minor(1) + m[0][2] * minor(2) - m[0][3] * minor(3)
    }
    /// Largest absolute element of `self − o`; NaN when any difference is NaN.
    #[must_use]
    pub fn max_abs_diff(&self, o: &Self) -> T {
        crate::linalg::real::max_abs_nan(
            self.m
                .iter()
                .flatten()
                .zip(o.m.iter().flatten())
                .map(|(a, b)| *a - *b),
        )
    }
}

impl<T: Real> Mul for Matrix4<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        self.mul_mat(&o)
    }
}
