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

/// A rotation rounded to `d` decimals, as a PDB BIOMT/MTRIX record holds it.
fn rounded(r: &Rotation3<f64>, d: i32) -> Matrix3<f64> {
    let k = 10f64.powi(d);
    Matrix3::from_row_major(r.matrix().to_row_major().map(|x| (x * k).round() / k))
}

#[test]
fn six_decimal_matrices_are_accepted_by_their_precision() {
    let q = Quaternion::try_from_unnormalized(0.3, -0.5, 0.7, 0.4).unwrap();
    let m = rounded(&q.to_rotation(), 6);
    let dev = m.orthogonality_deviation();
    assert!(
        dev > 1e-9,
        "the rounded matrix must be off by more than 1e-9: {dev:e}"
    );
    // The default f64 tolerance rejects it, and the message names the
    // constructors to use.
    let err = Rotation3::try_from_matrix(m).unwrap_err();
    let text = err.to_string();
    assert!(text.contains("Rotation3::try_from_rounded"), "{text}");
    assert!(text.contains("Rotation3::try_nearest"), "{text}");
    // The precision of its digits accepts it, projected to orthogonal.
    let r = Rotation3::try_from_rounded(m, 6).unwrap();
    assert!(r.matrix().orthogonality_deviation() <= 8.0 * EPS);
    assert!(raw_diff(r.matrix(), &m) <= 1e-6);
    assert!(mat_diff(&r, &q.to_rotation()) <= 1e-6);
    // 3 decimals: likewise at its own tolerance.
    let m3 = rounded(&q.to_rotation(), 3);
    assert!(Rotation3::try_from_rounded(m3, 3).is_ok());
    assert!(Rotation3::try_from_rounded(m3, 6).is_err());
    // Really not orthogonal (scaled by 1.001): rejected at 6 decimals.
    let scaled = q.to_rotation().matrix().scale(1.001);
    assert!(matches!(
        Rotation3::try_from_rounded(scaled, 6),
        Err(RotationError::NotOrthogonal { .. })
    ));
    // Improper: rejected.
    let improper = m.scale(-1.0);
    assert!(matches!(
        Rotation3::try_from_rounded(improper, 6),
        Err(RotationError::Improper { .. })
    ));
    // The tolerance: 4h + 3h², never below the type's.
    let h = 0.5e-6;
    assert!((Rotation3::<f64>::rounded_tolerance(6) - (4.0 * h + 3.0 * h * h)).abs() <= 1e-20);
    assert_eq!(Rotation3::<f64>::rounded_tolerance(40), f64::TOLERANCE);
}

#[test]
fn validation_rejects_a_nan_tolerance_or_deviation() {
    // A NaN tolerance accepted everything before (deviation > NaN is false).
    let id = Matrix3::<f64>::IDENTITY;
    assert!(Rotation3::try_from_matrix_with_tolerance(id, f64::NAN).is_err());
    assert!(Orthogonal3::try_from_matrix_with_tolerance(id, f64::NAN).is_err());
    assert!(Quaternion::try_new_with_tolerance(0.0, 0.0, 0.0, 1.0, f64::NAN).is_err());
    assert!(AxisAngle::try_new_with_tolerance(Vec3::Z, 1.0, f64::NAN).is_err());
    // Non-finite input.
    let mut m = id;
    m.m[1][1] = f64::INFINITY;
    assert!(matches!(
        Rotation3::try_from_matrix(m),
        Err(RotationError::NonFinite { .. })
    ));
    assert!(Rotation3::try_nearest(&m).is_err());
    assert!(Pqr::try_new(f64::NAN, 0.0, 0.0, [Sign::Plus; 4]).is_err());
}

#[test]
fn nearest_rotation_is_never_nan() {
    for m in [
        Matrix3::from_row_major([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0f64]),
        Matrix3::from_row_major([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        Matrix3::from_row_major([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0]),
    ] {
        let r = Rotation3::try_nearest(&m).unwrap();
        let d = r.matrix().orthogonality_deviation();
        assert!(d <= 16.0 * EPS, "{m:?}: {d}");
        assert!((r.matrix().determinant() - 1.0).abs() <= 16.0 * EPS);
        assert!(is_unit(&r.to_quaternion()));
    }
}

/// A matrix accepted for being orthogonal to `TOLERANCE` (not to rounding)
/// is held projected, so the conversions that trust a `Rotation3`
/// (Shepperd's quaternion, with no renormalisation) give unit results.
/// Before, `try_from_matrix` kept the matrix as given and its quaternion
/// was off unit by about half the deviation.
#[test]
fn matrices_orthogonal_to_the_tolerance_are_held_projected() {
    fn check<T: Real>(dev: f64) {
        let mut g = testkit::SplitMix64(0x5EED_0F0F);
        for k in 0..200 {
            let seed = [0; 4].map(|_| g.unit());
            let r = quat::<f64>(seed).to_matrix();
            // Off orthogonal by about `dev` (one element perturbed), still
            // within the tolerance.
            let mut a = r.m;
            a[k % 3][(k / 3) % 3] += dev;
            let m = Matrix3::from_rows(a.map(|row| row.map(T::from_f64)));
            let dev_in = m.orthogonality_deviation().to_f64();
            assert!(dev_in > 16.0 * T::EPSILON.to_f64(), "{dev_in}");
            let rot = Rotation3::try_from_matrix(m).expect("within the tolerance");
            let held = rot.matrix().orthogonality_deviation().to_f64();
            // A quaternion's own matrix is off by up to 10 ε, so a held
            // matrix is at most 16 ε off (the projection threshold).
            assert!(
                held <= 16.0 * T::EPSILON.to_f64(),
                "{}: held {held}",
                T::NAME
            );
            // Still the same rotation to about the perturbation.
            let as_f64 = |m: &Matrix3<T>| Matrix3::from_rows(m.m.map(|row| row.map(Real::to_f64)));
            let far = raw_diff(&as_f64(rot.matrix()), &r);
            assert!(far <= 2.0 * dev + 64.0 * T::EPSILON.to_f64(), "{far}");
            let p = rot.to_quaternion().to_array().map(Real::to_f64);
            let norm = p.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() <= 12.0 * T::EPSILON.to_f64(), "{norm}");
            // The improper twin is held projected as well, still improper.
            let o = Orthogonal3::try_from_matrix(m.scale(-T::ONE)).expect("orthogonal");
            assert_eq!(o.handedness(), Handedness::Improper);
            let held = o.matrix().orthogonality_deviation().to_f64();
            assert!(held <= 16.0 * T::EPSILON.to_f64(), "improper: held {held}");
            // ... and is −R: the nearest matrix of the same handedness.
            let det = o.matrix().determinant().to_f64();
            assert!((det + 1.0).abs() <= 64.0 * T::EPSILON.to_f64(), "det {det}");
            let far = raw_diff(&as_f64(o.matrix()), &r.scale(-1.0));
            assert!(
                far <= 2.0 * dev + 64.0 * T::EPSILON.to_f64(),
                "improper: {far}"
            );
        }
    }
    check::<f64>(4e-10);
    check::<f32>(4e-6);
}

/// A tolerance of 1/3 or more lets singular matrices through the
/// orthogonality test (the zero matrix is 1 from orthogonal): they have no
/// handedness, so they are refused as singular. Before, the zero matrix and
/// diag(1, 1, 0) at tolerance 1 became improper `Orthogonal3`s (the
/// determinant's sign taken from `det > 0`), and `try_from_rounded` with 0
/// decimals (tolerance 2.75) called diag(1, 1, 0) improper.
#[test]
fn singular_matrices_are_refused_at_any_tolerance() {
    let zero = Matrix3::<f64>::from_row_major([0.0; 9]);
    let flat = Matrix3::from_row_major([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
    // Full rank with a determinant of ±1e-300: within tolerance 1 and not
    // singular, so its handedness is the determinant's sign.
    let near = Matrix3::from_row_major([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1e-300]);
    for (m, deviation) in [(zero, 1.0), (flat, 1.0)] {
        for tol in [1.0, 2.75, 1e300] {
            match Orthogonal3::try_from_matrix_with_tolerance(m, tol) {
                Err(RotationError::Singular { deviation: d }) => assert_eq!(d, deviation),
                other => panic!("tolerance {tol}: {other:?}"),
            }
            assert!(matches!(
                Rotation3::try_from_matrix_with_tolerance(m, tol),
                Err(RotationError::Singular { .. })
            ));
        }
        let e = Rotation3::try_from_rounded(m, 0).unwrap_err();
        assert!(matches!(e, RotationError::Singular { .. }), "{e:?}");
        assert!(e.to_string().contains("singular"), "{e}");
        // Below 1/3 the test itself refuses them.
        assert!(matches!(
            Orthogonal3::try_from_matrix_with_tolerance(m, 0.3),
            Err(RotationError::NotOrthogonal { .. })
        ));
    }
    let o = Orthogonal3::try_from_matrix_with_tolerance(near, 1.0).unwrap();
    assert_eq!(o.handedness(), Handedness::Proper);
    let o = Orthogonal3::try_from_matrix_with_tolerance(near.scale(-1.0), 1.0).unwrap();
    assert_eq!(o.handedness(), Handedness::Improper);
    // f32 as well.
    let zero32 = Matrix3::<f32>::from_row_major([0.0; 9]);
    assert!(matches!(
        Orthogonal3::try_from_matrix_with_tolerance(zero32, 1.0),
        Err(RotationError::Singular { .. })
    ));
}
