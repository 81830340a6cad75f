//! The 3×4 form `[R | t]` of a transform — the one packing of rows that the
//! CPU kernels, the shaders' records and the expansion operators share.

use rotcore::{RigidTransform, Vec3};

/// Rows of `[R | t]` in f64: `rows[i] = [R_i0, R_i1, R_i2, t_i]`, mapping
/// `p ↦ R p + t`. Any affine operator fits (symmetry operators with an
/// improper R too), not only rigid transforms.
pub type AffineRows = [[f64; 4]; 3];

/// [`AffineRows`] rounded to f32, element by element (what the f32 kernels
/// apply).
pub(crate) type Rows32 = [[f32; 4]; 3];

/// The rows of a rigid transform: R formed once (S·S, docs/SPEC.md §6) in f64.
///
/// # Examples
///
/// ```
/// use rotcore::{Quaternion, RigidTransform, Vec3};
/// use rotgpu::affine_rows;
/// // rows[i] = [R_i0, R_i1, R_i2, t_i]: 90° about Z, then shift by (5, 0, 0).
/// let q = Quaternion::from_axis_angle_unchecked(Vec3::Z, std::f64::consts::FRAC_PI_2);
/// let rows = affine_rows(&RigidTransform::new(q, Vec3::new(5.0, 0.0, 0.0)));
/// assert!((rows[1][0] - 1.0).abs() < 1e-15); // column 0 = image of X = Y
/// assert_eq!(rows[0][3], 5.0);
/// ```
#[must_use]
pub fn affine_rows(t: &RigidTransform<f64>) -> AffineRows {
    t.to_rows()
}

/// Each element rounded to f32 once.
#[allow(clippy::cast_possible_truncation)]
pub(crate) fn round_rows(r: &AffineRows) -> Rows32 {
    r.map(|row| row.map(|x| x as f32))
}

/// `a ∘ b` (b applied first): `[R_a R_b | R_a t_b + t_a]`, in f64.
pub(crate) fn compose_rows(a: &AffineRows, b: &AffineRows) -> AffineRows {
    core::array::from_fn(|i| {
        let mut row = [0.0; 4];
        for (j, e) in row.iter_mut().enumerate() {
            *e = (0..3).map(|k| a[i][k] * b[k][j]).sum::<f64>();
        }
        row[3] += a[i][3];
        row
    })
}

/// The identity rows.
pub(crate) const IDENTITY: AffineRows = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
];

/// The f64 reference of one f32 point: `R p + t` in f64.
#[must_use]
#[inline]
pub(crate) fn reference_point(t: &RigidTransform<f64>, p: [f32; 3]) -> [f64; 3] {
    t.transform_point(Vec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
        .to_array()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rotcore::Quaternion;

    #[test]
    fn composed_rows_apply_b_first() {
        let a = RigidTransform::new(
            Quaternion::try_from_unnormalized(0.1, 0.2, 0.3, 0.9).unwrap(),
            Vec3::new(1.0, -2.0, 3.0),
        );
        let b = RigidTransform::new(
            Quaternion::try_from_unnormalized(-0.4, 0.2, 0.1, 0.5).unwrap(),
            Vec3::new(-5.0, 0.5, 2.0),
        );
        let ab = compose_rows(&affine_rows(&a), &affine_rows(&b));
        let p = Vec3::new(0.7, -1.1, 2.5);
        let want = a.transform_point(b.transform_point(p)).to_array();
        let p = p.to_array();
        for i in 0..3 {
            let got = ab[i][0] * p[0] + ab[i][1] * p[1] + ab[i][2] * p[2] + ab[i][3];
            assert!((got - want[i]).abs() < 1e-12, "{got} {want:?}");
        }
    }
}
