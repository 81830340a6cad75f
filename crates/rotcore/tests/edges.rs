//! The edge cases of docs/SPEC.md §8 and the worked examples, for f32 and f64.

mod common;
use common::*;
use proptest::prelude::*;
use rotcore::*;

/// Axis error of `matrix → axis-angle` near θ = π. The matrix is built in
/// f64 and rounded to `T`, so its elements carry ≤ 1 ulp; Shepperd's
/// method keeps the axis within a few ε of the truth (tolerance 16 ε),
/// where the antisymmetric part alone would give ε / sin θ.
fn near_pi_axis<T: Real>(axis: [f64; 3], gap: f64) -> Result<(), TestCaseError> {
    let Ok(a64) =
        AxisAngle::try_from_unnormalized(Vec3::from_array(axis), std::f64::consts::PI - gap)
    else {
        return Ok(());
    };
    let m = a64.to_rotation().matrix().cast::<T>();
    let r = Rotation3::try_from_matrix(m).unwrap();
    let got = r.to_axis_angle();
    let ax = got.axis().cast::<f64>();
    let err = (ax - a64.axis()).max_abs().min((ax + a64.axis()).max_abs());
    prop_assert!(
        err <= eps::<T>(16.0),
        "{}: axis error {err} at gap {gap}",
        T::NAME
    );
    prop_assert!(
        (got.angle().to_f64() - a64.angle()).abs() <= eps::<T>(16.0),
        "angle {} vs {}",
        got.angle(),
        a64.angle()
    );
    Ok(())
}

proptest! {
    #[test]
    fn axis_stays_accurate_at_and_near_pi(axis in vec_seed(1.0), k in 0usize..4) {
        let gap = [0.0, 1e-12, 1e-7, 1e-4][k];
        both!(near_pi_axis(axis, gap));
    }

    #[test]
    fn tiny_angles_keep_relative_accuracy(axis in vec_seed(1.0), e in -30.0f64..-1.0) {
        fn check<T: Real>(axis: [f64; 3], e: f64) -> Result<(), TestCaseError> {
            let Ok(a) = AxisAngle::try_from_unnormalized(vec3::<T>(axis), T::from_f64(10f64.powf(e)))
            else { return Ok(()) };
            let q = a.to_quaternion();
            // Through the quaternion: θ and the axis come back to a few ε relative.
            let back = AxisAngle::from_quaternion(&q);
            let rel = (back.angle() - a.angle()).abs().to_f64() / a.angle().to_f64();
            prop_assert!(rel <= eps::<T>(8.0), "angle rel {rel}");
            prop_assert!(vec_diff(back.axis(), a.axis()) <= eps::<T>(8.0));
            let rv = RotationVector::from_quaternion(&q);
            let rel = vec_diff(rv.vector(), a.axis() * a.angle()) / a.angle().to_f64();
            prop_assert!(rel <= eps::<T>(8.0), "rotvec rel {rel}");
            let g = GibbsVector::try_from_quaternion(&q).unwrap();
            let t = (a.angle().to_f64() / 2.0).tan();
            let rel = (g.vector().cast::<f64>() - a.axis().cast::<f64>() * t).max_abs() / t;
            prop_assert!(rel <= eps::<T>(8.0), "gibbs rel {rel}");
            Ok(())
        }
        both!(check(axis, e));
    }

    #[test]
    fn gimbal_lock_in_every_sequence(a in -3.1f64..3.1, c in -3.1f64..3.1, k in 0usize..2) {
        fn check<T: Real>(a: f64, c: f64, k: usize) -> Result<(), TestCaseError> {
            for seq in EulerSequence::ALL {
                for frame in [EulerFrame::Extrinsic, EulerFrame::Intrinsic] {
                    let spec = EulerAngleSpec::new(seq, frame);
                    let b = if seq.is_proper_euler() {
                        [0.0, std::f64::consts::PI][k]
                    } else {
                        [std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2][k]
                    };
                    let input = EulerAngles::try_new(spec, [a, b, c].map(T::from_f64)).unwrap();
                    let r = input.to_rotation();
                    let f = EulerAngles::factorize(spec, &r);
                    let lock = f.gimbal_lock;
                    prop_assert!(lock.is_some(), "{spec} at b = {b}: lock not reported");
                    let lock = lock.unwrap();
                    // The determinate combination of the input angles is reported.
                    let want = match lock.combination {
                        LockedCombination::Sum => a + c,
                        LockedCombination::Difference => c - a,
                    };
                    // Angles are rounded to T, and the locked middle angle's
                    // own rounding (≈ ε) enters the combination.
                    prop_assert!(angle_diff(lock.value.to_f64(), want) <= eps::<T>(64.0) * 8.0,
                        "{spec}: {:?} {} vs {want}", lock.combination, lock.value);
                    // The documented choice: the angle applied first is 0.
                    let first_applied = match frame { EulerFrame::Extrinsic => 0, EulerFrame::Intrinsic => 2 };
                    prop_assert_eq!(f.angles.angles[first_applied], T::ZERO);
                    prop_assert!(f.angles.angles.iter().all(|x| x.is_finite()));
                    prop_assert!(mat_diff(&f.angles.to_rotation(), &r) <= eps::<T>(32.0));
                }
            }
            Ok(())
        }
        both!(check(a, c, k));
    }

    #[test]
    fn euler_factorisation_ranges_and_both_solutions(seed in quat_seed()) {
        fn check<T: Real>(seed: [f64; 4]) -> Result<(), TestCaseError> {
            let r = quat::<T>(seed).to_rotation();
            for seq in EulerSequence::ALL {
                for frame in [EulerFrame::Extrinsic, EulerFrame::Intrinsic] {
                    let spec = EulerAngleSpec::new(seq, frame);
                    let f = EulerAngles::factorize(spec, &r);
                    let [x, y, z] = f.angles.angles.map(|v| v.to_f64());
                    let pi = std::f64::consts::PI;
                    prop_assert!(x > -pi - 1e-6 && x <= pi + 1e-6 && z > -pi - 1e-6 && z <= pi + 1e-6);
                    if seq.is_proper_euler() {
                        prop_assert!((0.0..=pi).contains(&y));
                    } else {
                        prop_assert!((-pi / 2.0..=pi / 2.0).contains(&y));
                    }
                    // Within 1e-3 of lock the first angle is ill-conditioned
                    // (error ε / distance); the product is not.
                    let tol = eps::<T>(32.0);
                    prop_assert!(mat_diff(&f.angles.to_rotation(), &r) <= tol, "{spec}");
                    prop_assert!(mat_diff(&f.angles.alternative().to_rotation(), &r) <= tol, "{spec} alt");
                }
            }
            let d = Diffractometer::factorize(&r);
            prop_assert!(mat_diff(&d.angles.to_rotation(), &r) <= eps::<T>(32.0));
            prop_assert!(mat_diff(&d.angles.alternative().to_rotation(), &r) <= eps::<T>(32.0));
            Ok(())
        }
        both!(check(seed));
    }

    #[test]
    fn power_series_is_accurate_at_large_angles(axis in vec_seed(1.0), angle in -60.0f64..60.0, d in vec_seed(10.0)) {
        fn check<T: Real>(axis: [f64; 3], angle: f64, d: [f64; 3]) -> Result<(), TestCaseError> {
            let Some(u) = Vec3::from_array(axis).try_normalize() else { return Ok(()) };
            let theta = vec3::<T>((u * angle).to_array());
            let dv = vec3::<T>(d);
            let res = series::rotate_by_series(theta, dv);
            // Reference in f64 from the same (rounded) inputs.
            let t64 = theta.cast::<f64>();
            let want = AxisAngle::try_from_unnormalized(t64, t64.norm())
                .map(|a| a.rotate(dv.cast()))
                .unwrap_or(dv.cast());
            // Documented bound: 23·N·ε|d| rounding (+ ε|θ||d| from the angle
            // reduction); measured errors stay far below it.
            let n = f64::from(res.terms);
            let bound = eps::<T>(23.0 * n) * dv.norm().to_f64() * (1.0 + t64.norm());
            let err = (res.value.cast::<f64>() - want).norm();
            prop_assert!(err <= bound, "{}: {err} > {bound}", T::NAME);
            prop_assert!(res.terms < series::MAX_TERMS);
            Ok(())
        }
        both!(check(axis, angle, d));
    }
}

#[test]
fn worked_examples() {
    fn check<T: Real>() {
        let tol = eps::<T>(8.0);
        // r = (1, 0, 0) is 90° about X.
        let g = GibbsVector::try_new(Vec3::<T>::X).unwrap();
        let aa = AxisAngle::from_quaternion(&g.to_quaternion());
        assert!((aa.angle() - T::FRAC_PI_2).abs().to_f64() <= tol);
        assert!(vec_diff(aa.axis(), Vec3::X) <= tol);
        assert!(mat_diff(&g.to_rotation(), &Rotation3::about_x(T::FRAC_PI_2)) <= tol);
        // r = (1, 1, 1) is 120° about [111]: it permutes the axes X → Y → Z.
        let g = GibbsVector::try_new(Vec3::new(T::ONE, T::ONE, T::ONE)).unwrap();
        let aa = AxisAngle::from_quaternion(&g.to_quaternion());
        assert!((aa.angle().to_f64() - 120f64.to_radians()).abs() <= tol);
        let third = T::ONE / T::from_u32(3).sqrt();
        assert!(vec_diff(aa.axis(), Vec3::new(third, third, third)) <= tol);
        assert!(vec_diff(g.rotate(Vec3::X), Vec3::Y) <= tol);
        assert!(vec_diff(g.rotate(Vec3::Y), Vec3::Z) <= tol);
        // Positive angle is the right-hand rule: Rz(90°) takes X to Y.
        assert!(vec_diff(Rotation3::about_z(T::FRAC_PI_2).rotate(Vec3::X), Vec3::Y) <= tol);
        // docs/SPEC.md §3: Rz(θ3) Ry(θ2) Rz(θ1), element a13 = c3 s2.
        let (t1, t2, t3) = (T::from_f64(0.3), T::from_f64(0.7), T::from_f64(-1.1));
        let r = Rotation3::about_z(t3) * Rotation3::about_y(t2) * Rotation3::about_z(t1);
        assert!((r.element(0, 2) - t3.cos() * t2.sin()).abs().to_f64() <= tol);
        assert!((r.element(2, 0) + t2.sin() * t1.cos()).abs().to_f64() <= tol);
        let f = EulerAngles::factorize(
            EulerAngleSpec::new(EulerSequence::ZYZ, EulerFrame::Extrinsic),
            &r,
        );
        for (got, want) in f.angles.angles.iter().zip([t1, t2, t3]) {
            assert!((*got - want).abs().to_f64() <= eps::<T>(32.0));
        }
        // Diffractometer: R = Rz(−ω) Ry(χ) Rz(−φ).
        let d = Diffractometer::try_new(t3, t2, t1).unwrap();
        let want = Rotation3::about_z(-t3) * Rotation3::about_y(t2) * Rotation3::about_z(-t1);
        assert!(mat_diff(&d.to_rotation(), &want) <= tol);
        let back = Diffractometer::factorize(&want).angles;
        assert!((back.omega - t3).abs().to_f64() <= eps::<T>(32.0));
        assert!((back.chi - t2).abs().to_f64() <= eps::<T>(32.0));
        assert!((back.phi - t1).abs().to_f64() <= eps::<T>(32.0));
    }
    check::<f32>();
    check::<f64>();
}

#[test]
fn identity_and_half_turns() {
    fn check<T: Real>() {
        let tol = eps::<T>(8.0);
        let id = Rotation3::<T>::IDENTITY;
        let aa = id.to_axis_angle();
        assert_eq!(aa.angle(), T::ZERO);
        assert!(aa.axis().is_finite());
        assert_eq!(
            RotationVector::from_quaternion(&id.to_quaternion()).vector(),
            Vec3::ZERO
        );
        for axis in 0..3 {
            // The exact half-turn diag(±1) (Rz(fl(π)) is not one: sin fl(π) ≠ 0).
            let mut m = Matrix3::IDENTITY.scale(-T::ONE);
            m.m[axis][axis] = T::ONE;
            let r = Rotation3::try_from_matrix(m).unwrap();
            let aa = r.to_axis_angle();
            assert!((aa.angle() - T::PI).abs().to_f64() <= tol);
            assert!((aa.axis()[axis].abs() - T::ONE).abs().to_f64() <= tol);
            let q = r.to_quaternion();
            assert!(matches!(
                GibbsVector::try_from_quaternion(&q),
                Err(RotationError::HalfTurn { .. })
            ));
            // MRP stays finite at a half-turn (|σ| = 1).
            assert!(
                (Mrp::from_quaternion(&q).vector().norm() - T::ONE)
                    .abs()
                    .to_f64()
                    <= tol
            );
            let p = Pqr::from_quaternion(&q);
            assert!(p.pqrs()[3].abs().to_f64() <= tol, "S = 0 at a half-turn");
            assert!(mat_diff(&p.to_rotation(), &r) <= tol);
        }
    }
    check::<f32>();
    check::<f64>();
}

#[test]
fn gibbs_composition_to_a_half_turn() {
    fn check<T: Real>() {
        // r1·r2 = 1: r1 = (1, 0, 0) (90° about X), r2 = (1, 1, 0).
        let r1 = GibbsVector::try_new(Vec3::<T>::X).unwrap();
        let r2 = GibbsVector::try_new(Vec3::new(T::ONE, T::ONE, T::ZERO)).unwrap();
        let c = r1.then(&r2);
        let GibbsComposition::HalfTurn(axis) = c else {
            panic!("expected a half-turn, got {c:?}");
        };
        assert!(matches!(c.finite(), Err(RotationError::HalfTurn { .. })));
        let want = r2.to_quaternion() * r1.to_quaternion();
        assert!(want.rho().abs().to_f64() <= eps::<T>(4.0));
        assert!(c
            .to_quaternion()
            .approx_eq(&want, T::from_f64(eps::<T>(8.0))));
        assert!((axis.norm() - T::ONE).abs().to_f64() <= eps::<T>(4.0));
        // Three rotations whose product is a half-turn: r1, r2 then identity.
        let c3 = r1.then_pair(&r2, &GibbsVector::IDENTITY);
        assert!(matches!(c3, GibbsComposition::HalfTurn(_)));
    }
    check::<f32>();
    check::<f64>();
}

#[test]
fn pqr_tetrahedron_vertices_faces_and_outside() {
    fn check<T: Real>() {
        let f = T::from_f64;
        let plus = [Sign::Plus; 4];
        let tol = eps::<T>(8.0);
        // Vertices: identity and the half-turns about X, Y, Z.
        let id = Pqr::try_new(f(1.0), f(1.0), f(1.0), plus).unwrap();
        assert!(mat_diff(&id.to_rotation(), &Rotation3::IDENTITY) <= tol);
        assert!(id.axis_sin_cos().is_none());
        for (i, v) in [[1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]]
            .iter()
            .enumerate()
        {
            let p = Pqr::try_new(f(v[0]), f(v[1]), f(v[2]), plus).unwrap();
            assert!(mat_diff(&p.to_rotation(), &Rotation3::about_reference_axis(i, T::PI)) <= tol);
        }
        // On the face 1 + p + q + r = 0 (S = 0): half-turns; all 16 sign
        // choices give proper orthogonal matrices.
        let third = f(-1.0 / 3.0);
        for bits in 0..16u8 {
            let signs: [Sign; 4] = core::array::from_fn(|i| {
                if bits >> i & 1 == 1 {
                    Sign::Minus
                } else {
                    Sign::Plus
                }
            });
            for (p, q, r) in [
                (third, third, third),
                (f(0.2), f(-0.1), f(0.3)),
                (f(1.0), f(0.0), f(0.0)),
            ] {
                let Ok(x) = Pqr::try_new(p, q, r, signs) else {
                    continue;
                };
                let m = *x.to_rotation().matrix();
                assert!(m.orthogonality_deviation().to_f64() <= eps::<T>(16.0));
                assert!((m.determinant() - T::ONE).abs().to_f64() <= eps::<T>(16.0));
                assert!(
                    (m.m[0][0] - p).abs().to_f64() <= tol && (m.m[2][2] - r).abs().to_f64() <= tol
                );
                // The axis/sine/cosine read-out agrees with the matrix.
                if let Some((axis, s, c)) = x.axis_sin_cos() {
                    let aa = AxisAngle::try_new(axis, s.atan2(c)).unwrap();
                    assert!(mat_diff(&aa.to_rotation(), &x.to_rotation()) <= eps::<T>(64.0));
                }
                // Negating all four signs gives the same matrix.
                let neg = signs.map(|s| {
                    if s == Sign::Plus {
                        Sign::Minus
                    } else {
                        Sign::Plus
                    }
                });
                let y = Pqr::try_new(p, q, r, neg).unwrap();
                assert!(mat_diff(&y.to_rotation(), &x.to_rotation()) <= tol);
            }
        }
        // Outside: rejected with the offending radicand.
        match Pqr::try_new(f(1.0), f(1.0), f(1.1), plus) {
            Err(RotationError::OutsideTetrahedron { worst, .. }) => assert!(worst < 0.0),
            other => panic!("expected OutsideTetrahedron, got {other:?}"),
        }
        assert!(Pqr::try_new(f(-1.0), f(-1.0), f(-1.0), plus).is_err());
        assert!(Pqr::try_new(f(0.9), f(0.9), f(-0.9), plus).is_err());
    }
    check::<f32>();
    check::<f64>();
}

/// Near a half-turn the exponential map's scalar part cos(θ/2) is small, and it is
/// computed as sin(π/2 − θ/2), where the difference is exact: it is off by the rounding of
/// π/2 only (6.1e-17), not by the rounding of a sum near π (up to 2.2e-16). The reference
/// is libm's cos(θ/2), correct to half an ulp of a value below 0.1.
#[test]
fn rotation_vector_scalar_part_is_accurate_near_a_half_turn() {
    let mut worst = 0.0_f64;
    for k in 0..=2000 {
        let theta = std::f64::consts::PI - 0.2 * f64::from(k) / 2000.0;
        let q = RotationVector::try_new(Vec3::new(0.0, 0.0, theta))
            .unwrap()
            .to_quaternion();
        worst = worst.max((q.rho() - (theta / 2.0).cos()).abs());
    }
    assert!(worst <= 1e-16, "{worst:e}");
}
