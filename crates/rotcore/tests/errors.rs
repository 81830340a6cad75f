//! Every error path of the checked constructors, and the nearest-rotation
//! projection for noisy and far-from-orthogonal matrices.

mod common;
use common::*;
use proptest::prelude::*;
use rotcore::*;

#[test]
fn non_finite_inputs_are_rejected_everywhere() {
    fn check<T: Real>() {
        let nan = T::from_f64(f64::NAN);
        let inf = T::from_f64(f64::INFINITY);
        let one = T::ONE;
        let z = T::ZERO;
        let is_nf = |e: RotationError| matches!(e, RotationError::NonFinite { .. });
        assert!(is_nf(Quaternion::try_new(nan, z, z, one).unwrap_err()));
        assert!(is_nf(
            Quaternion::try_from_unnormalized(inf, z, z, one).unwrap_err()
        ));
        assert!(is_nf(
            AxisAngle::try_new(Vec3::new(one, z, z), nan).unwrap_err()
        ));
        assert!(is_nf(
            AxisAngle::try_from_unnormalized(Vec3::new(inf, z, z), one).unwrap_err()
        ));
        let mut m = Matrix3::<T>::IDENTITY;
        m.m[1][2] = nan;
        assert!(is_nf(Rotation3::try_from_matrix(m).unwrap_err()));
        assert!(is_nf(Orthogonal3::try_from_matrix(m).unwrap_err()));
        assert!(is_nf(Rotation3::try_nearest(&m).unwrap_err()));
        assert!(is_nf(
            GibbsVector::try_new(Vec3::new(z, inf, z)).unwrap_err()
        ));
        assert!(is_nf(
            RotationVector::try_new(Vec3::new(z, nan, z)).unwrap_err()
        ));
        assert!(is_nf(Mrp::try_new(Vec3::new(nan, z, z)).unwrap_err()));
        assert!(is_nf(Pqr::try_new(nan, z, z, [Sign::Plus; 4]).unwrap_err()));
        let spec = EulerAngleSpec::new(EulerSequence::ZYZ, EulerFrame::Extrinsic);
        assert!(is_nf(EulerAngles::try_new(spec, [z, inf, z]).unwrap_err()));
        assert!(is_nf(Diffractometer::try_new(z, z, nan).unwrap_err()));
    }
    check::<f32>();
    check::<f64>();
}

#[test]
fn non_unit_quaternions_and_axes_report_their_norm() {
    fn check<T: Real>() {
        let f = T::from_f64;
        match Quaternion::try_new(f(0.0), f(0.0), f(0.0), f(1.1)) {
            Err(RotationError::NotUnit {
                norm, tolerance, ..
            }) => {
                assert!((norm - 1.1).abs() < 1e-6);
                assert_eq!(tolerance, T::TOLERANCE.to_f64());
            }
            other => panic!("{other:?}"),
        }
        // Within the tolerance: accepted and renormalised.
        let q =
            Quaternion::try_new(f(0.0), f(0.0), f(0.0), T::ONE + T::TOLERANCE * f(0.5)).unwrap();
        assert_eq!(q.rho(), T::ONE);
        // The normalising constructor accepts any non-zero 4-vector.
        let q = Quaternion::try_from_unnormalized(f(0.0), f(0.0), f(3.0), f(4.0)).unwrap();
        assert!((q.nu().to_f64() - 0.6).abs() <= eps::<T>(2.0));
        assert!(matches!(
            Quaternion::try_from_unnormalized(f(0.0), f(0.0), f(0.0), f(0.0)),
            Err(RotationError::Zero { .. })
        ));
        assert!(matches!(
            AxisAngle::try_new(Vec3::new(f(1.0), f(1.0), f(0.0)), f(0.3)),
            Err(RotationError::NotUnit { .. })
        ));
        assert!(matches!(
            AxisAngle::try_from_unnormalized(Vec3::ZERO, f(0.3)),
            Err(RotationError::Zero { .. })
        ));
        let e = Quaternion::try_new(f(0.0), f(0.0), f(0.0), f(2.0)).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("norm is 2"), "{msg}");
        assert!(msg.contains("normalising constructor"), "{msg}");
    }
    check::<f32>();
    check::<f64>();
}

#[test]
fn non_orthogonal_and_improper_matrices() {
    fn check<T: Real>() {
        let f = T::from_f64;
        let mut m = Matrix3::<T>::IDENTITY;
        m.m[0][1] = f(0.01);
        match Rotation3::try_from_matrix(m) {
            Err(RotationError::NotOrthogonal { deviation, .. }) => {
                assert!((deviation - 0.01).abs() < 1e-6, "{deviation}");
            }
            other => panic!("{other:?}"),
        }
        let msg = Rotation3::try_from_matrix(m).unwrap_err().to_string();
        assert!(
            msg.contains("not orthogonal") && msg.contains("exceeds"),
            "{msg}"
        );
        // With a looser tolerance it passes the orthogonality check.
        assert!(Rotation3::try_from_matrix_with_tolerance(m, f(0.1)).is_ok());
        // Improper: rejected as a rotation, accepted and split as orthogonal.
        let r = Rotation3::about_y(f(0.4));
        let inv = r.matrix().scale(-T::ONE);
        match Rotation3::try_from_matrix(inv) {
            Err(RotationError::Improper { determinant }) => {
                assert!((determinant + 1.0).abs() < 1e-5)
            }
            other => panic!("{other:?}"),
        }
        let o = Orthogonal3::try_from_matrix(inv).unwrap();
        assert_eq!(o.handedness(), Handedness::Improper);
        assert_eq!(o.determinant(), -T::ONE);
        let (proper, h) = o.split();
        assert_eq!(h, Handedness::Improper);
        assert!(mat_diff(&proper, &r) <= eps::<T>(1.0));
        // Volumes change sign: V' = det(M) V.
        let (u, v, w) = (Vec3::<T>::X, Vec3::Y, Vec3::Z);
        let vol = o.transform(u).dot(o.transform(v).cross(o.transform(w)));
        assert!((vol + T::ONE).abs().to_f64() <= eps::<T>(8.0));
        // A reflection (det −1) composed with itself is proper.
        assert_eq!(o.after(&o).handedness(), Handedness::Proper);
        assert!(matches!(
            o.try_into_proper(),
            Err(RotationError::Improper { .. })
        ));
        assert!(matches!(
            Rotation3::try_nearest(&Matrix3::<T>::default()),
            Err(RotationError::Zero { .. })
        ));
    }
    check::<f32>();
    check::<f64>();
}

proptest! {
    #[test]
    fn nearest_rotation_of_a_rounded_matrix(seed in quat_seed(), noise in prop::array::uniform9(-5e-4f64..5e-4)) {
        // A matrix printed with 4 significant digits: elements off by ≤ 5e-4.
        fn check<T: Real>(seed: [f64; 4], noise: [f64; 9]) -> Result<(), TestCaseError> {
            let r = quat::<T>(seed).to_rotation();
            let mut a = r.matrix().to_row_major();
            for (x, n) in a.iter_mut().zip(noise) { *x += T::from_f64(n); }
            let m = Matrix3::from_row_major(a);
            prop_assert!(Rotation3::try_from_matrix(m).is_err());
            let p = Rotation3::try_nearest(&m).unwrap();
            // The projection is orthogonal to rounding and no farther from
            // the truth than the noise.
            prop_assert!(p.matrix().orthogonality_deviation().to_f64() <= eps::<T>(16.0));
            prop_assert!(mat_diff(&p, &r) <= 1.5e-3);
            Ok(())
        }
        both!(check(seed, noise));
    }

    #[test]
    fn nearest_rotation_far_from_orthogonal(seed in quat_seed(), frame in quat_seed(), s in prop::array::uniform3(0.05f64..5.0)) {
        // M = R · Qᵀ diag(s) Q (R times a symmetric positive-definite
        // stretch): the polar factor, hence the nearest rotation, is R.
        fn check<T: Real>(seed: [f64; 4], frame: [f64; 4], s: [f64; 3]) -> Result<(), TestCaseError> {
            let r = quat::<f64>(seed).to_rotation();
            let qm = *quat::<f64>(frame).to_rotation().matrix();
            let mut d = Matrix3::IDENTITY;
            for (i, si) in s.iter().enumerate() { d.m[i][i] = *si; }
            let spd = qm.transpose().mul_mat(&d).mul_mat(&qm);
            let m = r.matrix().mul_mat(&spd).cast::<T>();
            let p = Rotation3::try_nearest(&m).unwrap();
            // Conditioning of the polar factor: 2 / (σ_min + σ_mid).
            let mut ss = s; ss.sort_by(f64::total_cmp);
            let cond = 2.0 / (ss[0] + ss[1]) * ss[2];
            let err = p.matrix().cast::<f64>().max_abs_diff(r.matrix());
            prop_assert!(err <= eps::<T>(64.0) * cond, "{}: {err}", T::NAME);
            Ok(())
        }
        both!(check(seed, frame, s));
    }
}
