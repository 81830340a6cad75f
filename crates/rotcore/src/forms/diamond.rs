//! Diamond's 4×4 matrices S and T (docs/SPEC.md §6): S·S is the homogeneous
//! rotation, T is left multiplication by the quaternion and chains rotations.

use crate::{Matrix4, Quaternion, Real};

/// Diamond's S matrix of (λ, μ, ν, ρ): orthogonal, det S = −1, S² = diag(R, 1).
///
/// In quaternion terms S x = q · x̄, so S S x = q x q̄: applying S twice to the
/// homogeneous point (x, y, z, w) rotates (x, y, z) actively and keeps w.
/// This is the form the GPU path implements.
///
/// # Examples
///
/// ```
/// use rotcore::{DiamondS, Quaternion, Vec3};
/// // S applied twice to (x, y, z, 1) rotates the point: S² = diag(R, 1).
/// let q = Quaternion::try_from_axis_angle(Vec3::new(1.0, 2.0, 2.0), 0.5_f64)?;
/// let s = DiamondS::from_quaternion(q);
/// let p = s.apply_twice([1.0, 2.0, 3.0, 1.0]);
/// let want = q.rotate(Vec3::new(1.0, 2.0, 3.0));
/// assert!((Vec3::new(p[0], p[1], p[2]) - want).norm() < 1e-14);
/// assert!((p[3] - 1.0).abs() < 1e-15);
/// // S itself is improper (det −1); only its square is a rotation.
/// assert!((s.matrix().determinant() + 1.0).abs() < 1e-14);
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiamondS<T> {
    q: Quaternion<T>,
}

/// Diamond's T matrix of (λ, μ, ν, ρ): orthogonal, det T = +1; T(q) p = q · p.
///
/// For rotations 1, 2, …, n applied in that order,
/// `T_n … T_1 (0, 0, 0, 1)ᵀ` is the combined (λ, μ, ν, ρ) ([`t_chain`]).
///
/// # Examples
///
/// ```
/// use rotcore::{t_chain, DiamondT, Quaternion, Vec3};
/// // T is left multiplication by q: rotation 1, then 2, is T2 T1 (0, 0, 0, 1).
/// let q1 = Quaternion::try_from_axis_angle(Vec3::X, 90f64.to_radians())?;
/// let q2 = Quaternion::try_from_axis_angle(Vec3::Y, 90f64.to_radians())?;
/// let t1 = DiamondT::from_quaternion(q1);
/// let t2 = DiamondT::from_quaternion(q2);
/// let q = Quaternion::try_from_array(t2.apply(t1.apply([0.0, 0.0, 0.0, 1.0])))?;
/// assert!(q.approx_eq(&(q2 * q1), 1e-15));
/// // docs/SPEC.md §6: (0.5, 0.5, −0.5, 0.5), 120° about (1, 1, −1)/√3.
/// assert!(t_chain(&[q1, q2]).approx_eq(&Quaternion::try_new(0.5, 0.5, -0.5, 0.5)?, 1e-15));
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiamondT<T> {
    q: Quaternion<T>,
}

impl<T: Real> DiamondS<T> {
    /// S of a rotation.
    #[must_use]
    pub const fn from_quaternion(q: Quaternion<T>) -> Self {
        Self { q }
    }
    /// The rotation it was built from.
    #[must_use]
    pub const fn quaternion(&self) -> Quaternion<T> {
        self.q
    }
    /// The 4×4 matrix of docs/SPEC.md §6 (entries ±λ, ±μ, ±ν, ±ρ).
    #[must_use]
    pub fn matrix(&self) -> Matrix4<T> {
        let [l, m, n, r] = self.q.to_array();
        Matrix4::from_rows([[-r, n, -m, l], [-n, -r, l, m], [m, -l, -r, n], [l, m, n, r]])
    }
    /// `S x` for a homogeneous 4-vector, without forming the matrix.
    #[must_use]
    #[inline]
    pub fn apply(&self, x: [T; 4]) -> [T; 4] {
        let [l, m, n, r] = self.q.to_array();
        [
            -r * x[0] + n * x[1] - m * x[2] + l * x[3],
            -n * x[0] - r * x[1] + l * x[2] + m * x[3],
            m * x[0] - l * x[1] - r * x[2] + n * x[3],
            l * x[0] + m * x[1] + n * x[2] + r * x[3],
        ]
    }
    /// `S S x`: rotates (x, y, z) and keeps w.
    #[must_use]
    #[inline]
    pub fn apply_twice(&self, x: [T; 4]) -> [T; 4] {
        self.apply(self.apply(x))
    }
}

impl<T: Real> DiamondT<T> {
    /// T of a rotation.
    #[must_use]
    pub const fn from_quaternion(q: Quaternion<T>) -> Self {
        Self { q }
    }
    /// The rotation it was built from.
    #[must_use]
    pub const fn quaternion(&self) -> Quaternion<T> {
        self.q
    }
    /// The 4×4 matrix of docs/SPEC.md §6.
    #[must_use]
    pub fn matrix(&self) -> Matrix4<T> {
        let [l, m, n, r] = self.q.to_array();
        Matrix4::from_rows([[r, -n, m, l], [n, r, -l, m], [-m, l, r, n], [-l, -m, -n, r]])
    }
    /// `T p` for a 4-vector `p` (the quaternion product q · p).
    #[must_use]
    #[inline]
    pub fn apply(&self, p: [T; 4]) -> [T; 4] {
        self.matrix().mul_vec4(p)
    }
}

/// Combined rotation of `rotations` applied in slice order (first element
/// first) by the T chain `T_n … T_1 (0, 0, 0, 1)ᵀ`. The result is
/// renormalised once at the end.
///
/// # Examples
///
/// ```
/// use rotcore::{t_chain, Quaternion, Vec3};
/// // Slice order is application order: the first element turns first.
/// let qs = [
///     Quaternion::try_from_axis_angle(Vec3::Z, 0.3_f64)?,
///     Quaternion::try_from_axis_angle(Vec3::X, -1.2)?,
///     Quaternion::try_from_axis_angle(Vec3::Y, 2.0)?,
/// ];
/// assert!(t_chain(&qs).approx_eq(&(qs[2] * qs[1] * qs[0]), 1e-15));
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[must_use]
pub fn t_chain<T: Real>(rotations: &[Quaternion<T>]) -> Quaternion<T> {
    let p = rotations
        .iter()
        .fold([T::ZERO, T::ZERO, T::ZERO, T::ONE], |p, q| {
            DiamondT::from_quaternion(*q).apply(p)
        });
    Quaternion::from_parts_normalized(crate::Vec3::new(p[0], p[1], p[2]), p[3])
}
