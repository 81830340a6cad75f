//! bytemuck (feature `bytemuck`): zero-copy views of coordinate arrays.
//!
//! * [`Vec3`], [`Matrix3`] and [`Matrix4`] of `f32`/`f64` are plain data
//!   with no invariant: `Pod` and `Zeroable`, so `&[[f32; 3]]`, `&[f32]` and
//!   `&[Vec3<f32>]` cast into one another for free.
//! * [`Quaternion`], [`Rotation3`] and [`RigidTransform`] carry an invariant
//!   (unit, orthogonal): they are only `NoUninit` — they can be viewed as
//!   bytes or scalars (to upload to a GPU, say) but never built from
//!   arbitrary bytes or zeroes; read them back through their checked
//!   constructors.
//!
//! Every type involved is `#[repr(C)]` with fields of one scalar type, so it
//! has no padding: `Vec3<T>` is `[T; 3]`, `Matrix3<T>` `[[T; 3]; 3]` (rows),
//! `Matrix4<T>` `[[T; 4]; 4]`, `Quaternion<T>` `[λ, μ, ν, ρ]`,
//! `Rotation3<T>` a `Matrix3<T>`, `RigidTransform<T>` the quaternion then the
//! translation (7 scalars).
#![allow(unsafe_code)]

use crate::{Matrix3, Matrix4, Quaternion, RigidTransform, Rotation3, Vec3};
use bytemuck::{NoUninit, Pod, Zeroable};

macro_rules! plain_data {
    ($($t:ty),*) => {$(
        // SAFETY: `#[repr(C)]`, every field is `$t` (or an array or
        // `#[repr(C)]` struct of `$t`), so there is no padding, every bit
        // pattern is a valid value (no invariant), and all-zero is valid.
        unsafe impl Zeroable for Vec3<$t> {}
        unsafe impl Pod for Vec3<$t> {}
        unsafe impl Zeroable for Matrix3<$t> {}
        unsafe impl Pod for Matrix3<$t> {}
        unsafe impl Zeroable for Matrix4<$t> {}
        unsafe impl Pod for Matrix4<$t> {}
        // SAFETY: `#[repr(C)]` with fields of `$t` only (a `Vec3<$t>` and a
        // `$t`; a `Matrix3<$t>`; a `Quaternion<$t>` and a `Vec3<$t>`): no
        // padding, no uninitialised bytes. Only reading as bytes is allowed
        // (not `Pod`), so the invariants cannot be broken through bytemuck.
        unsafe impl NoUninit for Quaternion<$t> {}
        unsafe impl NoUninit for Rotation3<$t> {}
        unsafe impl NoUninit for RigidTransform<$t> {}
    )*};
}

plain_data!(f32, f64);

// The layouts the SAFETY comments rely on.
const _: () = {
    use core::mem::size_of;
    assert!(size_of::<Vec3<f32>>() == 12);
    assert!(size_of::<Matrix3<f64>>() == 72);
    assert!(size_of::<Matrix4<f32>>() == 64);
    assert!(size_of::<Quaternion<f64>>() == 32);
    assert!(size_of::<Rotation3<f32>>() == 36);
    assert!(size_of::<RigidTransform<f64>>() == 56);
    assert!(size_of::<RigidTransform<f32>>() == 28);
};
