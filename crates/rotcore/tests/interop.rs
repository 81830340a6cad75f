//! Conversions to other crates' types (features `glam`, `nalgebra`, `mint`,
//! `serde`, `bytemuck`; run with `--all-features`). Each conversion is held
//! to the other crate's own arithmetic: the converted value must rotate (or
//! transform) vectors as the rotcore value does, within 8 ε of the scalar
//! type times the size of the vector; checked conversions must refuse what
//! the checked constructors refuse.
#![allow(unused_imports, dead_code)]

mod common;

use common::{quat, quat_seed, vec3, vec_seed};
use proptest::prelude::*;
use rotcore::{Matrix3, Matrix4, Quaternion, RigidTransform, Rotation3, RotationError, Vec3};

fn close(a: Vec3<f64>, b: Vec3<f64>, tol: f64) -> bool {
    (a - b).max_abs() <= tol
}

#[cfg(feature = "glam")]
mod glam_tests {
    use super::*;

    proptest! {
        #[test]
        fn glam_types_rotate_as_ours(q in quat_seed(), t in vec_seed(10.0), p in vec_seed(10.0)) {
            // f64: every pair of types, both ways.
            let q: Quaternion<f64> = quat(q);
            let (t, p) = (vec3::<f64>(t), vec3::<f64>(p));
            let rt = RigidTransform::new(q, t);
            let want = q.rotate(p);
            let tol = 8.0 * f64::EPSILON * (1.0 + p.norm() + t.norm());
            let gp = glam::DVec3::from(p);
            prop_assert!(close((glam::DQuat::from(q) * gp).into(), want, tol));
            prop_assert!(close((glam::DMat3::from(q) * gp).into(), want, tol));
            prop_assert!(close((glam::DMat3::from(q.to_rotation()) * gp).into(), want, tol));
            prop_assert!(close((glam::DQuat::from(q.to_rotation()) * gp).into(), want, tol));
            let want_t = rt.transform_point(p);
            prop_assert!(close(glam::DAffine3::from(rt).transform_point3(gp).into(), want_t, tol));
            prop_assert!(close(glam::DMat4::from(rt).transform_point3(gp).into(), want_t, tol));
            prop_assert!(close(glam::DMat4::from(rt.to_matrix4()).transform_point3(gp).into(), want_t, tol));
            // Back again.
            let back = Rotation3::<f64>::try_from(glam::DMat3::from(q)).unwrap();
            prop_assert!(back.matrix().max_abs_diff(&q.to_matrix()) <= 4.0 * f64::EPSILON);
            let back = Quaternion::<f64>::try_from(glam::DQuat::from(q)).unwrap();
            prop_assert!(back.approx_eq(&q, 4.0 * f64::EPSILON));
            let back = Quaternion::<f64>::try_from(glam::DMat3::from(q)).unwrap();
            prop_assert!(back.approx_eq(&q, 16.0 * f64::EPSILON));
            // The checked quaternion is renormalised (|Δq| ≤ 1.5 ε), and each
            // matrix element moves by at most 4|Δq|: 8 ε.
            let back = Rotation3::<f64>::try_from(glam::DQuat::from(q)).unwrap();
            prop_assert!(back.matrix().max_abs_diff(&q.to_matrix()) <= 8.0 * f64::EPSILON);
            for back in [
                RigidTransform::<f64>::try_from(glam::DAffine3::from(rt)).unwrap(),
                RigidTransform::<f64>::try_from(glam::DMat4::from(rt)).unwrap(),
            ] {
                prop_assert!(close(back.transform_point(p), want_t, tol));
            }
            let m4 = rt.to_matrix4();
            prop_assert_eq!(Matrix4::from(glam::DMat4::from(m4)), m4);
            prop_assert_eq!(Matrix3::from(glam::DMat3::from(q.to_matrix())), q.to_matrix());

            // f32, with glam's SIMD-aligned types.
            let q32 = q.cast::<f32>();
            let rt32 = RigidTransform::new(q32, t.cast::<f32>());
            let p32 = p.cast::<f32>();
            let tol32 = 8.0 * f64::from(f32::EPSILON) * (1.0 + p.norm() + t.norm());
            let got: Vec3<f32> = glam::Affine3A::from(rt32).transform_point3a(p32.into()).into();
            prop_assert!(close(got.cast(), rt32.transform_point(p32).cast(), tol32));
            let got: Vec3<f32> = (glam::Quat::from(q32) * glam::Vec3::from(p32)).into();
            prop_assert!(close(got.cast(), q32.rotate(p32).cast(), tol32));
            let back = RigidTransform::<f32>::try_from(glam::Affine3A::from(rt32)).unwrap();
            prop_assert!(close(back.transform_point(p32).cast(), rt32.transform_point(p32).cast(), tol32));
            let back = RigidTransform::<f32>::try_from(glam::Mat4::from(rt32)).unwrap();
            prop_assert!(close(back.transform_point(p32).cast(), rt32.transform_point(p32).cast(), tol32));
        }
    }

    #[test]
    fn glam_values_that_are_not_rotations_are_refused() {
        let scaled = glam::DMat3::from_diagonal(glam::DVec3::splat(2.0));
        assert!(matches!(
            Rotation3::<f64>::try_from(scaled),
            Err(RotationError::NotOrthogonal { .. })
        ));
        assert!(matches!(
            Quaternion::<f64>::try_from(-glam::DMat3::IDENTITY),
            Err(RotationError::Improper { .. })
        ));
        assert!(Quaternion::<f32>::try_from(glam::Quat::from_xyzw(0.0, 0.0, 0.0, 2.0)).is_err());
        let sheared = glam::Affine3A::from_scale(glam::Vec3::new(1.0, 1.0, 1.5));
        assert!(RigidTransform::<f32>::try_from(sheared).is_err());
        let mut projective = glam::DMat4::IDENTITY;
        projective.x_axis.w = 0.5; // last row (0.5, 0, 0, 1)
        assert!(matches!(
            RigidTransform::<f64>::try_from(projective),
            Err(RotationError::NotRigid { .. })
        ));
        let nan = glam::DAffine3::from_translation(glam::DVec3::new(f64::NAN, 0.0, 0.0));
        assert!(matches!(
            RigidTransform::<f64>::try_from(nan),
            Err(RotationError::NonFinite { .. })
        ));
    }

    #[test]
    fn a_non_finite_value_anywhere_in_a_4x4_is_refused_as_such() {
        // Every one of the 16 places, the last row's included (a NaN there
        // would slip through the last-row tolerance test, since max
        // ignores NaN): NonFinite, by glam and by mint.
        let rt = RigidTransform::new(
            Quaternion::<f64>::from_axis_angle_unchecked(
                Vec3::new(1.0, 2.0, 2.0) * (1.0 / 3.0),
                0.7,
            ),
            Vec3::new(1.0, -2.0, 3.0),
        );
        for bad in [f64::NAN, f64::INFINITY] {
            for (r, c) in (0..4).flat_map(|r| (0..4).map(move |c| (r, c))) {
                let mut m = rt.to_matrix4();
                m.m[r][c] = bad;
                let g = glam::DMat4::from(m);
                assert!(
                    matches!(
                        RigidTransform::<f64>::try_from(g),
                        Err(RotationError::NonFinite { .. })
                    ),
                    "glam: {bad} at ({r}, {c})"
                );
                #[cfg(feature = "mint")]
                {
                    let mi = mint::RowMatrix4::from(m.m);
                    assert!(
                        matches!(
                            RigidTransform::<f64>::try_from(mi),
                            Err(RotationError::NonFinite { .. })
                        ),
                        "mint: {bad} at ({r}, {c})"
                    );
                }
            }
        }
    }

    #[test]
    fn the_last_row_is_held_to_the_stated_tolerance_inclusive() {
        // "(0, 0, 0, 1) within Real::TOLERANCE": a deviation of exactly the
        // tolerance passes, the next value up does not, in every place.
        let tol = <f64 as rotcore::Real>::TOLERANCE;
        // (In the w place 1 + tol is not exact: half and twice it there.)
        let edge = [
            (tol, true),
            (tol * (1.0 + f64::EPSILON), false),
            (-tol, true),
        ];
        let w = [(tol / 2.0, true), (-tol / 2.0, true), (2.0 * tol, false)];
        for c in 0..4 {
            for (dev, ok) in if c < 3 { edge } else { w } {
                let mut m = glam::DMat4::IDENTITY;
                m.col_mut(c).w += dev;
                let got = RigidTransform::<f64>::try_from(m);
                assert_eq!(got.is_ok(), ok, "deviation {dev:e} at column {c}: {got:?}");
                if !ok {
                    assert!(matches!(got, Err(RotationError::NotRigid { .. })));
                }
            }
        }
    }
}

#[cfg(feature = "nalgebra")]
mod nalgebra_tests {
    use super::*;
    use nalgebra as na;

    proptest! {
        #[test]
        fn nalgebra_types_rotate_as_ours(q in quat_seed(), t in vec_seed(10.0), p in vec_seed(10.0)) {
            let q: Quaternion<f64> = quat(q);
            let (t, p) = (vec3::<f64>(t), vec3::<f64>(p));
            let rt = RigidTransform::new(q, t);
            let tol = 8.0 * f64::EPSILON * (1.0 + p.norm() + t.norm());
            let np = na::Vector3::from(p);
            let want = q.rotate(p);
            let uq = na::UnitQuaternion::from(q);
            prop_assert!(close((uq * np).into(), want, tol));
            prop_assert!(close((na::Rotation3::from(q.to_rotation()) * np).into(), want, tol));
            prop_assert!(close((na::Rotation3::from(q) * np).into(), want, tol));
            prop_assert!(close((na::UnitQuaternion::from(q.to_rotation()) * np).into(), want, tol));
            prop_assert!(close((na::Matrix3::from(q.to_matrix()) * np).into(), want, tol));
            let iso = na::Isometry3::from(rt);
            let got: Vec3<f64> = (iso * na::Point3::from(p)).into();
            prop_assert!(close(got, rt.transform_point(p), tol));
            let h = na::Matrix4::from(rt.to_matrix4()) * na::Vector4::new(p.x, p.y, p.z, 1.0);
            prop_assert!(close(Vec3::new(h.x, h.y, h.z), rt.transform_point(p), tol));
            // Back again.
            prop_assert!(Quaternion::<f64>::try_from(uq).unwrap().approx_eq(&q, 4.0 * f64::EPSILON));
            let back = Rotation3::<f64>::try_from(na::Rotation3::from(q.to_rotation())).unwrap();
            prop_assert_eq!(back, q.to_rotation());
            let back = Quaternion::<f64>::try_from(na::Rotation3::from(q)).unwrap();
            prop_assert!(back.approx_eq(&q, 16.0 * f64::EPSILON));
            let back = RigidTransform::<f64>::try_from(iso).unwrap();
            prop_assert!(close(back.transform_point(p), rt.transform_point(p), tol));
            prop_assert_eq!(Matrix4::from(na::Matrix4::from(rt.to_matrix4())), rt.to_matrix4());
        }
    }

    #[test]
    fn nalgebra_scalar_first_constructor_is_not_our_order() {
        // 90° about Z is (λ, μ, ν, ρ) = (0, 0, h, h); nalgebra must see the
        // same rotation, whose coords are also stored (i, j, k, w).
        let h = 0.5f64.sqrt();
        let q = Quaternion::try_new(0.0, 0.0, h, h).unwrap();
        let uq = na::UnitQuaternion::from(q);
        assert!((uq.angle() - core::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((uq.axis().unwrap().z - 1.0).abs() < 1e-15);
        assert_eq!(uq.coords.as_slice(), &q.to_array());
        // A `new_unchecked` value that is not unit is refused.
        let bad = na::UnitQuaternion::new_unchecked(na::Quaternion::new(2.0, 0.0, 0.0, 0.0));
        assert!(matches!(
            Quaternion::<f64>::try_from(bad),
            Err(RotationError::NotUnit { .. })
        ));
        let bad = na::Rotation3::from_matrix_unchecked(na::Matrix3::from_diagonal_element(-1.0f32));
        assert!(Rotation3::<f32>::try_from(bad).is_err());
    }
}

#[cfg(feature = "mint")]
mod mint_tests {
    use super::*;

    #[test]
    fn mint_rows_and_columns_mean_the_same_matrix() {
        let q = quat::<f64>([0.3, -0.5, 0.7, 0.4]);
        let r = q.to_rotation();
        let rows: mint::RowMatrix3<f64> = r.into();
        let cols: mint::ColumnMatrix3<f64> = r.into();
        // Column x of the active matrix is the image of the X axis.
        let x = r.rotate(Vec3::X);
        assert_eq!(Vec3::from(cols.x), x);
        assert_eq!([rows.x.x, rows.y.x, rows.z.x], x.to_array());
        assert_eq!(Rotation3::try_from(rows).unwrap(), r);
        assert_eq!(Rotation3::try_from(cols).unwrap(), r);
        let mq: mint::Quaternion<f64> = q.into();
        assert_eq!([mq.v.x, mq.v.y, mq.v.z, mq.s], q.to_array());
        assert_eq!(Quaternion::try_from(mq).unwrap(), q);
        let rt = RigidTransform::new(q, Vec3::new(1.0, -2.0, 3.0));
        let c4: mint::ColumnMatrix4<f64> = rt.into();
        assert_eq!([c4.w.x, c4.w.y, c4.w.z, c4.w.w], [1.0, -2.0, 3.0, 1.0]);
        let back = RigidTransform::try_from(c4).unwrap();
        let p = Vec3::new(0.5, 0.25, -4.0);
        assert!(close(back.transform_point(p), rt.transform_point(p), 1e-14));
        let r4: mint::RowMatrix4<f64> = rt.into();
        assert_eq!(Matrix4::from(r4), rt.to_matrix4());
        let v: mint::Point3<f32> = Vec3::new(1.0f32, 2.0, 3.0).into();
        assert_eq!(Vec3::from(v), Vec3::new(1.0, 2.0, 3.0));
        assert!(Quaternion::try_from(mint::Quaternion {
            v: [0.0f32; 3].into(),
            s: 0.5
        })
        .is_err());
        let mut bad: mint::RowMatrix4<f64> = rt.into();
        bad.w.x = 1.0;
        assert!(matches!(
            RigidTransform::try_from(bad),
            Err(RotationError::NotRigid { .. })
        ));
    }
}

#[cfg(feature = "serde")]
mod serde_tests {
    use super::*;
    use rotcore::{
        AxisAngle, Diffractometer, EulerAngleSpec, EulerAngles, EulerFrame, EulerSequence,
        GibbsVector, Handedness, Mrp, Orthogonal3, Pqr, RotationVector,
    };
    use serde::{de::DeserializeOwned, Serialize};

    /// Writes `v` as JSON and reads it back.
    fn json<T: Serialize + DeserializeOwned>(v: &T) -> T {
        serde_json::from_str(&serde_json::to_string(v).unwrap()).unwrap()
    }

    proptest! {
        #[test]
        fn every_form_round_trips_through_json(q in quat_seed(), t in vec_seed(10.0)) {
            let q: Quaternion<f64> = quat(q);
            // Forms stored as given come back bit for bit.
            let r = q.to_rotation();
            prop_assert_eq!(json(&r), r);
            let o = Orthogonal3::from_rotation(&r, Handedness::Improper);
            prop_assert_eq!(json(&o), o);
            let v = RotationVector::from_quaternion(&q);
            prop_assert_eq!(json(&v), v);
            let m = Mrp::from_quaternion(&q);
            prop_assert_eq!(json(&m), m);
            let p = Pqr::from_quaternion(&q);
            prop_assert_eq!(json(&p), p);
            if let Ok(g) = GibbsVector::try_from_quaternion(&q) {
                prop_assert_eq!(json(&g), g);
            }
            for spec in ["ZYX", "zyz", "XZX"] {
                let e = EulerAngles::factorize(spec.parse().unwrap(), &r).angles;
                prop_assert_eq!(json(&e), e);
            }
            let d = Diffractometer::factorize(&r).angles;
            prop_assert_eq!(json(&d), d);
            prop_assert_eq!(json(&q.to_matrix()), q.to_matrix());
            let rt = RigidTransform::new(q, vec3::<f64>(t));
            prop_assert_eq!(json(&rt.to_matrix4()), rt.to_matrix4());
            // Unit forms are renormalised when read: equal to rounding.
            prop_assert!(json(&q).approx_eq(&q, 2.0 * f64::EPSILON));
            let back = json(&rt);
            prop_assert!(back.rotation.approx_eq(&q, 2.0 * f64::EPSILON));
            prop_assert_eq!(back.translation, rt.translation);
            let a = AxisAngle::from_quaternion(&q);
            let back = json(&a);
            prop_assert!((back.axis() - a.axis()).max_abs() <= 2.0 * f64::EPSILON);
            prop_assert_eq!(back.angle(), a.angle());
        }
    }

    #[test]
    fn serialised_layout_is_scalar_last_rows_and_radians() {
        let h = 0.5f64.sqrt();
        let q = Quaternion::try_new(0.0, 0.0, h, h).unwrap();
        let json = serde_json::to_value(q).unwrap();
        assert_eq!(json, serde_json::json!([0.0, 0.0, h, h]));
        let r = serde_json::to_value(q.to_rotation()).unwrap();
        // Row 0 of 90° about Z is (0, −1, 0) (to rounding).
        assert!((r[0][1].as_f64().unwrap() + 1.0).abs() < 1e-15);
        let e =
            EulerAngles::try_from_degrees("ZYX".parse().unwrap(), [30.0f64, 20.0, 10.0]).unwrap();
        let v = serde_json::to_value(e).unwrap();
        assert_eq!(v["spec"], "ZYX");
        assert!((v["angles"][0].as_f64().unwrap() - 30f64.to_radians()).abs() < 1e-15);
        assert_eq!(serde_json::to_value(EulerSequence::XZX).unwrap(), "XZX");
        assert_eq!(
            serde_json::to_value(EulerFrame::Intrinsic).unwrap(),
            "intrinsic"
        );
        let p = Pqr::from_quaternion(&q);
        let v = serde_json::to_value(p).unwrap();
        assert_eq!(v["signs"], "++++");
        let a: AxisAngle<f64> =
            serde_json::from_str(r#"{"axis": [0.0, 0.0, 1.0], "angle": 1.0}"#).unwrap();
        assert!((a.angle() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn invalid_values_are_refused_when_read() {
        let refuse = |what: &str, err: Result<(), serde_json::Error>| {
            let e = err.expect_err(what).to_string();
            assert!(!e.is_empty(), "{what}");
            e
        };
        let e = refuse(
            "non-unit quaternion",
            serde_json::from_str::<Quaternion<f64>>("[0, 0, 0, 2]").map(drop),
        );
        assert!(e.contains("unit"), "{e}");
        refuse(
            "scaled matrix",
            serde_json::from_str::<Rotation3<f64>>("[[2,0,0],[0,2,0],[0,0,2]]").map(drop),
        );
        refuse(
            "improper matrix",
            serde_json::from_str::<Rotation3<f64>>("[[-1,0,0],[0,-1,0],[0,0,-1]]").map(drop),
        );
        refuse(
            "non-unit axis",
            serde_json::from_str::<AxisAngle<f64>>(r#"{"axis":[0,0,2],"angle":1}"#).map(drop),
        );
        refuse(
            "outside tetrahedron",
            serde_json::from_str::<Pqr<f64>>(r#"{"diagonal":[1,1,-1],"signs":"++++"}"#).map(drop),
        );
        refuse(
            "bad signs",
            serde_json::from_str::<Pqr<f64>>(r#"{"diagonal":[0,0,0],"signs":"+++"}"#).map(drop),
        );
        refuse(
            "bad sequence",
            serde_json::from_str::<EulerAngles<f64>>(r#"{"spec":"ZZX","angles":[0,0,0]}"#)
                .map(drop),
        );
        refuse(
            "mixed case",
            serde_json::from_str::<EulerAngleSpec>(r#""ZyX""#).map(drop),
        );
        let e = refuse(
            "bad frame",
            serde_json::from_str::<EulerFrame>(r#""sideways""#).map(drop),
        );
        // The message says what was expected.
        assert!(e.contains("\"extrinsic\" or \"intrinsic\""), "{e}");
        // So does the message for a value of the wrong type.
        let e = refuse(
            "frame of the wrong type",
            serde_json::from_str::<EulerFrame>("3").map(drop),
        );
        assert!(e.contains("\"extrinsic\" or \"intrinsic\""), "{e}");
        // Both frames read back as written.
        for f in [EulerFrame::Extrinsic, EulerFrame::Intrinsic] {
            let text = serde_json::to_string(&f).unwrap();
            assert_eq!(
                serde_json::from_str::<EulerFrame>(&text).unwrap(),
                f,
                "{text}"
            );
        }
        refuse(
            "bad rigid rotation",
            serde_json::from_str::<RigidTransform<f64>>(
                r#"{"rotation":[0,0,0,0],"translation":[0,0,0]}"#,
            )
            .map(drop),
        );
    }
}

#[cfg(feature = "bytemuck")]
mod bytemuck_tests {
    use super::*;

    #[test]
    fn coordinate_arrays_cast_without_copies() {
        let packed: Vec<[f32; 3]> = (0..10).map(|i| [i as f32, 2.0 * i as f32, -1.0]).collect();
        let vs: &[Vec3<f32>] = bytemuck::cast_slice(&packed);
        assert_eq!(vs.len(), 10);
        assert_eq!(vs[7], Vec3::new(7.0, 14.0, -1.0));
        let flat: &[f32] = bytemuck::cast_slice(vs);
        assert_eq!(flat[3 * 7 + 1], 14.0);
        let z: Matrix3<f64> = bytemuck::Zeroable::zeroed();
        assert_eq!(z, Matrix3::from_rows([[0.0; 3]; 3]));
        let m = quat::<f64>([0.3, -0.5, 0.7, 0.4]).to_matrix();
        let rows: &[f64; 9] = bytemuck::cast_ref(&m);
        assert_eq!(rows, &m.to_row_major());
        let m4 = Matrix4::<f32>::IDENTITY;
        assert_eq!(bytemuck::cast::<_, [f32; 16]>(m4)[5], 1.0);
    }

    #[test]
    fn rotations_can_be_read_as_scalars_but_not_built_from_bytes() {
        let q = quat::<f64>([0.3, -0.5, 0.7, 0.4]);
        let qs = [q, q.inverse()];
        let flat: &[f64] = bytemuck::cast_slice(&qs);
        assert_eq!(&flat[..4], &q.to_array()); // scalar last
        assert_eq!(&flat[4..], &q.inverse().to_array());
        let r = q.to_rotation();
        assert_eq!(bytemuck::bytes_of(&r).len(), 72);
        let t = RigidTransform::new(q.cast::<f32>(), Vec3::new(1.0, 2.0, 3.0));
        let f: &[f32] = bytemuck::cast_slice(core::slice::from_ref(&t));
        assert_eq!(&f[4..], &[1.0, 2.0, 3.0]);
    }
}
