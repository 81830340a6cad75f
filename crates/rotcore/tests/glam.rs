//! glam interop (feature `glam`): same storage order and active convention.
#![cfg(feature = "glam")]

use rotcore::{Matrix3, Quaternion, Rotation3, Vec3};

#[test]
fn quaternions_and_matrices_agree_with_glam() {
    let q = Quaternion::try_from_unnormalized(0.3f32, -0.5, 0.7, 0.4).unwrap();
    let g: glam::Quat = q.into();
    let v = Vec3::new(1.5f32, -2.0, 0.25);
    let a = q.rotate(v);
    let b = g * glam::Vec3::from(v);
    assert!((a - Vec3::from(b)).max_abs() < 1e-6);
    let m: glam::Mat3 = q.to_rotation().into();
    assert!((Vec3::from(m * glam::Vec3::from(v)) - a).max_abs() < 1e-6);
    let back = Rotation3::try_from_matrix(Matrix3::from(m)).unwrap();
    assert!(back.matrix().max_abs_diff(q.to_rotation().matrix()) < 1e-6);
    let q64 = Quaternion::<f64>::try_from(glam::DQuat::from_rotation_z(0.5)).unwrap();
    assert!((q64.angle() - 0.5).abs() < 1e-15);
    assert!(Quaternion::<f64>::try_from(glam::DQuat::from_xyzw(0.0, 0.0, 0.0, 2.0)).is_err());
}
