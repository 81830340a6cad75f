//! Conversions to and from other crates' types and the serialisation,
//! each behind its own feature (`glam`, `nalgebra`, `mint`, `serde`,
//! `bytemuck`).
//!
//! The same rules hold in every submodule:
//! * rotcore → other crate is `From` (a rotcore rotation is always valid);
//! * other crate → a rotcore rotation is `TryFrom` with [`RotationError`]:
//!   the input is checked (finite, unit, orthogonal, proper) as by the
//!   `try_*` constructors, because the other crate's types do not carry
//!   that invariant;
//! * plain vectors and matrices convert with `From` both ways;
//! * every conversion is one step (no detour through a third type), and
//!   keeps the active convention: the other crate's matrix turns vectors
//!   the same way as the rotcore value it came from.

use crate::{Matrix3, Matrix4, Real, RigidTransform, Rotation3, RotationError, Vec3};

#[cfg(feature = "bytemuck")]
mod bytemuck;
#[cfg(feature = "glam")]
mod glam;
#[cfg(feature = "mint")]
mod mint;
#[cfg(feature = "nalgebra")]
mod nalgebra;
#[cfg(feature = "serde")]
mod serde;

/// A rigid transform from a 3×3 block that must be a proper rotation and a
/// translation.
#[allow(dead_code)]
pub(crate) fn rigid_from_parts<T: Real>(
    m: Matrix3<T>,
    t: Vec3<T>,
) -> Result<RigidTransform<T>, RotationError> {
    crate::error::check_finite("translation", &t.to_array())?;
    let r = Rotation3::try_from_matrix(m)?;
    Ok(RigidTransform::new(r.to_quaternion(), t))
}

/// A rigid transform from a homogeneous 4×4 matrix `[[R, t], [0, 1]]`: the
/// last row must be (0, 0, 0, 1) within [`Real::TOLERANCE`].
#[allow(dead_code)]
pub(crate) fn rigid_from_matrix4<T: Real>(
    m: &Matrix4<T>,
) -> Result<RigidTransform<T>, RotationError> {
    let flat: [T; 16] = core::array::from_fn(|k| m.m[k / 4][k % 4]);
    crate::error::check_finite("4x4 matrix", &flat)?;
    let last = m.m[3];
    let want = [T::ZERO, T::ZERO, T::ZERO, T::ONE];
    let deviation = (0..4).fold(T::ZERO, |d, j| d.max((last[j] - want[j]).abs()));
    if deviation > T::TOLERANCE {
        return Err(RotationError::NotRigid {
            deviation: deviation.to_f64(),
        });
    }
    let t = Vec3::new(m.m[0][3], m.m[1][3], m.m[2][3]);
    rigid_from_parts(m.upper_left(), t)
}
