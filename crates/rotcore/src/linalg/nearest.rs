//! Nearest proper rotation to an arbitrary 3×3 matrix (the quaternion
//! eigenvector method of Bar-Itzhack / Horn), valid however far the input is
//! from orthogonal.

use crate::{Matrix3, Quaternion, Real, Vec3};

/// The unit quaternion of the proper rotation `R` that maximises `tr(Rᵀ M)`,
/// i.e. the rotation nearest to `M` in the Frobenius norm.
///
/// Builds Horn's symmetric 4×4 matrix `N(M)` and returns the eigenvector of
/// its largest eigenvalue, found by cyclic Jacobi sweeps (unconditionally
/// convergent and accurate for symmetric matrices). For `M` of rank < 2 the
/// answer is not unique and one of the maximisers is returned.
#[must_use]
pub fn nearest_rotation_quaternion<T: Real>(m: &Matrix3<T>) -> Quaternion<T> {
    let a = &m.m;
    let (xx, xy, xz) = (a[0][0], a[0][1], a[0][2]);
    let (yx, yy, yz) = (a[1][0], a[1][1], a[1][2]);
    let (zx, zy, zz) = (a[2][0], a[2][1], a[2][2]);
    // Order (w, x, y, z).
    let mut n = [
        [xx + yy + zz, zy - yz, xz - zx, yx - xy],
        [zy - yz, xx - yy - zz, xy + yx, zx + xz],
        [xz - zx, xy + yx, -xx + yy - zz, yz + zy],
        [yx - xy, zx + xz, yz + zy, -xx - yy + zz],
    ];
    let mut v = [[T::ZERO; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = T::ONE;
    }
    jacobi_eigen4(&mut n, &mut v);
    let best = (0..4)
        .max_by(|&i, &j| {
            n[i][i]
                .partial_cmp(&n[j][j])
                .unwrap_or(core::cmp::Ordering::Equal)
        })
        .unwrap_or(0);
    let q = [v[0][best], v[1][best], v[2][best], v[3][best]];
    Quaternion::from_parts_normalized(Vec3::new(q[1], q[2], q[3]), q[0]).canonical()
}

/// Diagonalises the symmetric matrix `a` in place (eigenvalues on the
/// diagonal), accumulating the eigenvectors as the columns of `v`.
#[allow(clippy::needless_range_loop)]
pub(crate) fn jacobi_eigen4<T: Real>(a: &mut [[T; 4]; 4], v: &mut [[T; 4]; 4]) {
    for _sweep in 0..50 {
        let mut off = T::ZERO;
        let mut scale = T::ZERO;
        for (i, row) in a.iter().enumerate() {
            for (j, e) in row.iter().enumerate() {
                if i == j {
                    scale += *e * *e;
                } else {
                    off += *e * *e;
                }
            }
        }
        if off <= T::EPSILON * T::EPSILON * (scale + off) * T::HALF * T::HALF || off == T::ZERO {
            return;
        }
        for p in 0..3 {
            for q in p + 1..4 {
                if a[p][q] == T::ZERO {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (T::TWO * a[p][q]);
                let t = {
                    let sgn = if theta < T::ZERO { -T::ONE } else { T::ONE };
                    sgn / (theta.abs() + (theta * theta + T::ONE).sqrt())
                };
                let t = if theta.is_finite() { t } else { T::ZERO };
                let c = (t * t + T::ONE).sqrt().recip();
                let s = t * c;
                for k in 0..4 {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..4 {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
}
