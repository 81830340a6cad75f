//! The per-rotation record uploaded to the GPU and used by the CPU path.

use bytemuck::{Pod, Zeroable};
use rotcore::{Quaternion, RigidTransform, Vec3};

/// One rigid transform `p ↦ R p + t` as the shader reads it: the quaternion
/// (λ, μ, ν, ρ) for the S·S kernel and the rows of R with t in the fourth
/// lane for the matrix kernel (64 bytes, `std430`-compatible).
///
/// Built from an f64 [`RigidTransform`], so R is formed once (S·S) in f64
/// and rounded to f32 once per element.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuTransform {
    /// (λ, μ, ν, ρ).
    pub q: [f32; 4],
    /// Rows of R, translation component in `[3]`.
    pub rows: [[f32; 4]; 3],
}

impl GpuTransform {
    /// Packs an f64 rigid transform.
    #[must_use]
    pub fn from_rigid(t: &RigidTransform<f64>) -> Self {
        #[allow(clippy::cast_possible_truncation)]
        let f = |x: f64| x as f32;
        Self {
            q: t.rotation.to_array().map(f),
            rows: t.to_rows().map(|row| row.map(f)),
        }
    }
    /// A pure rotation.
    #[must_use]
    pub fn from_rotation(q: &Quaternion<f64>) -> Self {
        Self::from_rigid(&RigidTransform::from_rotation(*q))
    }
}

/// The f64 reference of one point: `R p + t` in f64 from the f32 input.
#[must_use]
#[inline]
pub fn reference_point(t: &RigidTransform<f64>, p: [f32; 3]) -> [f64; 3] {
    t.transform_point(Vec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
        .to_array()
}
