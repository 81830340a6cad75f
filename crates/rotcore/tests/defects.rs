//! Regression tests for defects found by using the library as a new user
//! would and by mutation testing: overflow in the constructors of unbounded
//! forms, non-unit and NaN results, half-turn thresholds, text-precision
//! matrices, and public functions no other test checked.
//!
//! References are independent: closed forms evaluated directly in f64, the
//! shadow set of an MRP computed by hand, f64 results for f32 inputs.

mod common;
use common::*;
use rotcore::*;

const EPS: f64 = f64::EPSILON;

fn is_unit<T: Real>(q: &Quaternion<T>) -> bool {
    let a = q.to_array().map(Real::to_f64);
    a.iter().all(|x| x.is_finite())
        && (a.iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs() <= 4.0 * T::EPSILON.to_f64()
}

// ---- item 4: unbounded forms near the top of the range -------------------

#[test]
fn mrp_of_huge_length_is_the_identity() {
    for s in [1e200, -1e200, 1e300, f64::MAX / 2.0] {
        let m = Mrp::try_new(Vec3::new(s, 0.0, 0.0)).unwrap();
        let q = m.to_quaternion();
        assert!(is_unit(&q), "{s}: {q:?}");
        assert!(q.angle() <= 4.0 * EPS, "{s}: angle {}", q.angle());
        assert!(mat_diff(&m.to_rotation(), &Rotation3::IDENTITY) <= 4.0 * EPS);
        // Not a half-turn: the Gibbs vector of the identity is 0.
        let g: GibbsVector<f64> = m.convert().unwrap();
        assert!(g.vector().norm() <= 4.0 * EPS, "{s}: {g:?}");
    }
    let m = Mrp::try_new(Vec3::new(0.0f32, 3e30, 0.0)).unwrap();
    assert!(m.to_quaternion().angle() <= 4.0 * f32::EPSILON);
}

#[test]
fn large_mrps_are_their_shadow_set() {
    // σ and −σ/|σ|² are the same rotation; the shadow is computed here by
    // hand and is small, so its quaternion has no overflow risk.
    let dir = Vec3::new(0.48f64, -0.6, 0.64); // unit
    for n in [1.5, 1e3, 1e10, 1e100, 1e300] {
        let m = Mrp::try_new(dir * n).unwrap();
        let shadow = Mrp::try_new(-dir * (1.0 / n)).unwrap();
        let (a, b) = (m.to_quaternion(), shadow.to_quaternion());
        assert!(a.approx_eq(&b, 4.0 * EPS), "{n}: {a:?} vs {b:?}");
        let s = m.shadow().unwrap().vector();
        assert!(vec_diff(s, -dir * (1.0 / n)) <= 4.0 * EPS / n, "{n}: {s:?}");
    }
    // A tiny σ has a shadow too large for f64: None, not inf.
    assert!(Mrp::try_new(Vec3::new(1e-310f64, 0.0, 0.0))
        .unwrap()
        .shadow()
        .is_none());
    assert!(Mrp::try_new(Vec3::<f64>::ZERO).unwrap().shadow().is_none());
}

#[test]
fn rotation_vectors_of_huge_angle_rotate_like_their_quaternion() {
    for theta in [1e10f64, 1e100, 1e300] {
        let v = RotationVector::try_new(Vec3::new(0.0, theta, 0.0)).unwrap();
        let q = v.to_quaternion();
        assert!(is_unit(&q), "{theta}: {q:?}");
        let (s, c) = (theta / 2.0).sin_cos();
        let want = Quaternion::try_new(0.0, s, 0.0, c).unwrap();
        assert!(q.approx_eq(&want, 4.0 * EPS), "{theta}: {q:?} vs {want:?}");
        // The power series reduces the angle first; the reduction must be
        // exact for every size.
        let d = Vec3::new(1.0, 2.0, -3.0);
        let by_series = v.rotate(d);
        assert!(
            vec_diff(by_series, q.rotate(d)) <= 64.0 * EPS,
            "{theta}: {by_series:?} vs {:?}",
            q.rotate(d)
        );
    }
    // |v| overflows: no finite angle.
    let m = f64::MAX;
    assert!(matches!(
        RotationVector::try_new(Vec3::new(m, m, m)),
        Err(RotationError::NonFinite { .. })
    ));
}

#[test]
fn wrap_angle_is_exact_for_any_size() {
    for a in [
        1e300f64,
        -1e300,
        1e20,
        7.0 * core::f64::consts::PI,
        1e16 + 0.5,
    ] {
        let w = a.wrap_angle();
        assert!(
            w > -core::f64::consts::PI && w <= core::f64::consts::PI,
            "{a}: {w}"
        );
        // The remainder by the f64 value of 2π is exact (fmod).
        let r = a % core::f64::consts::TAU;
        assert!(angle_diff(w, r) == 0.0, "{a}: {w} vs {r}");
    }
    let w = 1e30f32.wrap_angle();
    assert!(w.abs() <= core::f32::consts::PI, "{w}");
}

#[test]
fn gibbs_vectors_of_huge_length_are_near_half_turns() {
    // r = 1e200 X is θ = π − 2e-200 about X: the matrix diag(1, −1, −1).
    let g = GibbsVector::try_new(Vec3::new(1e200f64, 0.0, 0.0)).unwrap();
    let half = Rotation3::about_x(core::f64::consts::PI);
    assert!(mat_diff(&g.to_rotation(), &half) <= 4.0 * EPS);
    let y = g.rotate(Vec3::Y);
    assert!(vec_diff(y, -Vec3::Y) <= 4.0 * EPS, "{y:?}");
    // Composition laws: against the quaternion product.
    let small = GibbsVector::try_new(Vec3::new(0.0, 0.25, -0.5)).unwrap();
    let big = GibbsVector::try_new(Vec3::new(3e150, -4e150, 1e150)).unwrap();
    for (a, b) in [(g, small), (small, g), (big, small), (small, big)] {
        let want = b.to_quaternion() * a.to_quaternion();
        let got = a.then(&b).to_quaternion();
        assert!(
            got.approx_eq(&want, 16.0 * EPS),
            "{a:?} then {b:?}: {got:?} vs {want:?}"
        );
        let want3 = small.to_quaternion() * b.to_quaternion() * a.to_quaternion();
        let got3 = a.then_pair(&b, &small).to_quaternion();
        assert!(got3.approx_eq(&want3, 16.0 * EPS), "{got3:?} vs {want3:?}");
    }
    // Two huge vectors in one three-rotation composition: their dot
    // product would overflow in the direct formula.
    for (a, b) in [(g, big), (big, g)] {
        let want3 = small.to_quaternion() * b.to_quaternion() * a.to_quaternion();
        let got3 = a.then_pair(&b, &small).to_quaternion();
        assert!(got3.approx_eq(&want3, 16.0 * EPS), "{got3:?} vs {want3:?}");
    }
    // Two half-turns about the same axis: the identity, finite.
    let id = g.then(&g).finite().unwrap();
    assert!(id.vector().norm() <= 4.0 * EPS, "{id:?}");
}

#[test]
fn gibbs_guard_agrees_on_both_sides_of_its_threshold() {
    // The composition switches to quaternions above 1/√ε; just below and
    // just above, both paths must give the same rotation.
    let k = EPS.sqrt().recip();
    let other = GibbsVector::try_new(Vec3::new(0.3, -0.2, 0.1)).unwrap();
    for f in [0.999, 1.0, 1.001] {
        let g = GibbsVector::try_new(Vec3::new(k * f, 0.5, 0.0)).unwrap();
        let want = other.to_quaternion() * g.to_quaternion();
        let got = g.then(&other).to_quaternion();
        assert!(got.approx_eq(&want, 64.0 * EPS), "{f}: {got:?} vs {want:?}");
        let d = Vec3::new(1.0, -1.0, 2.0);
        assert!(vec_diff(g.rotate(d), g.to_quaternion().rotate(d)) <= 64.0 * EPS);
    }
}

#[test]
fn normalising_constructors_do_not_overflow() {
    let m = 1.7e308f64;
    let q = Quaternion::try_from_unnormalized(m, m, -m, m).unwrap();
    assert_eq!(q.to_array(), [0.5, 0.5, -0.5, 0.5]);
    let a = AxisAngle::try_from_unnormalized(Vec3::new(m, m, m), 1.0).unwrap();
    let k = 3f64.sqrt().recip();
    assert!(vec_diff(a.axis(), Vec3::new(k, k, k)) <= 2.0 * EPS);
    assert!(Vec3::new(m, -m, m).try_normalize().is_some());
    // Tiny but non-zero: still a direction.
    let t = Quaternion::try_from_unnormalized(0.0, 3e-320, 0.0, 4e-320).unwrap();
    assert!(is_unit(&t), "{t:?}");
    assert!(matches!(
        Quaternion::try_from_unnormalized(0.0, 0.0, 0.0, 0.0f64),
        Err(RotationError::Zero { .. })
    ));
}

// ---- item 16: unit quaternions, text-precision matrices, half-turns ------

#[test]
fn checked_axis_angle_normalises_the_axis() {
    // The user's input: axis (1, 1, 1), 120°. |q|² must be 1 (not 2.5), and
    // the rotation takes X to Y.
    let q =
        Quaternion::try_from_axis_angle(Vec3::new(1.0f64, 1.0, 1.0), 120f64.to_radians()).unwrap();
    assert!(is_unit(&q), "{q:?}");
    assert!(vec_diff(q.rotate(Vec3::X), Vec3::Y) <= 4.0 * EPS);
    assert!(matches!(
        Quaternion::try_from_axis_angle(Vec3::<f64>::ZERO, 1.0),
        Err(RotationError::Zero { .. })
    ));
    assert!(matches!(
        Quaternion::try_from_axis_angle(Vec3::new(f64::NAN, 0.0, 1.0), 1.0),
        Err(RotationError::NonFinite { .. })
    ));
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
fn half_turn_from_pi_is_a_half_turn() {
    for axis in [Vec3::X, Vec3::new(0.6, 0.0, -0.8), Vec3::new(0.0, 1.0, 0.0)] {
        let q = Quaternion::from_axis_angle_unchecked(axis, core::f64::consts::PI);
        assert!(q.rho().abs() > 0.0, "ρ = cos(π/2) is rounding noise, not 0");
        match GibbsVector::try_from_quaternion(&q) {
            Err(RotationError::HalfTurn { axis: a }) => {
                let a = Vec3::from_array(a);
                assert!(vec_diff(a, axis) <= 2.0 * EPS || vec_diff(a, -axis) <= 2.0 * EPS);
            }
            other => panic!("{axis:?}: {other:?}"),
        }
    }
}

#[test]
fn half_turn_threshold_is_four_epsilon() {
    let t = GibbsVector::<f64>::half_turn_threshold();
    assert_eq!(t, 4.0 * EPS);
    let at = |rho: f64| {
        let q = Quaternion::try_new((1.0 - rho * rho).sqrt(), 0.0, 0.0, rho).unwrap();
        assert_eq!(q.rho(), rho);
        GibbsVector::try_from_quaternion(&q)
    };
    assert!(matches!(at(t), Err(RotationError::HalfTurn { .. })));
    assert!(matches!(at(-t), Err(RotationError::HalfTurn { .. })));
    let g = at(2.0 * t).unwrap();
    assert!((g.vector().x * 2.0 * t - 1.0).abs() <= 4.0 * EPS, "{g:?}");
}

#[test]
fn half_turn_axes_are_canonical() {
    // q and −q at ρ = 0 are the same half-turn: one axis, first non-zero
    // component positive.
    for v in [[-1.0, 0.0, 0.0], [0.0, -0.6, 0.8], [0.0, 0.6, -0.8]] {
        let q = Quaternion::try_new(v[0], v[1], v[2], 0.0f64).unwrap();
        let want = if v.iter().find(|c| **c != 0.0).unwrap() < &0.0 {
            v.map(|c| -c)
        } else {
            v
        };
        for q in [q, Quaternion::try_new(-v[0], -v[1], -v[2], 0.0).unwrap()] {
            match GibbsVector::try_from_quaternion(&q) {
                Err(RotationError::HalfTurn { axis }) => {
                    assert!(vec_diff(Vec3::from_array(axis), Vec3::from_array(want)) <= 2.0 * EPS);
                }
                other => panic!("{other:?}"),
            }
            // Quaternion::canonical follows the same rule at ρ = 0.
            let c = q.canonical().to_array();
            assert!(vec_diff(Vec3::new(c[0], c[1], c[2]), Vec3::from_array(want)) <= 2.0 * EPS);
            assert_eq!(c[3], 0.0);
        }
    }
    // Composition reaching a half-turn reports the canonical axis too.
    let a = GibbsVector::try_new(Vec3::new(0.0, 0.0, -1.0f64)).unwrap();
    match a.then(&a) {
        GibbsComposition::HalfTurn(axis) => assert_eq!(axis, Vec3::Z),
        other => panic!("{other:?}"),
    }
}

// ---- item 17: NaN-aware checks ---------------------------------------------

#[test]
fn matrix_comparisons_see_nan() {
    let nan = Matrix3::from_row_major([f64::NAN; 9]);
    assert!(nan.max_abs_diff(&Matrix3::IDENTITY).is_nan());
    assert!(Matrix3::IDENTITY.max_abs_diff(&nan).is_nan());
    assert!(nan.orthogonality_deviation().is_nan());
    let mut one = Matrix3::<f64>::IDENTITY;
    one.m[2][1] = f64::NAN;
    assert!(one.max_abs_diff(&Matrix3::IDENTITY).is_nan());
    assert!(one.max_abs().is_nan());
    let n4 = Matrix4::from_rows([[f64::NAN; 4]; 4]);
    assert!(n4.max_abs_diff(&Matrix4::IDENTITY).is_nan());
    // Finite values still give the largest difference.
    let mut m = Matrix3::<f64>::IDENTITY;
    m.m[0][2] = -0.25;
    assert_eq!(m.max_abs_diff(&Matrix3::IDENTITY), 0.25);
    assert_eq!(m.max_abs(), 1.0);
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

// ---- item 17: public functions without a test ---------------------------

#[test]
fn quaternion_accessors_and_conversions() {
    let a = quat::<f64>([0.3, -0.5, 0.7, 0.4]);
    let b = quat::<f64>([-0.1, 0.2, 0.9, -0.3]);
    let (x, y) = (a.to_array(), b.to_array());
    let dot: f64 = (0..4).map(|i| x[i] * y[i]).sum();
    assert!((a.dot(&b) - dot).abs() <= 4.0 * EPS);
    // angle = 2 acos |ρ| (independent formula, fine away from 0 and π).
    assert!((a.angle() - 2.0 * a.rho().abs().acos()).abs() <= 1e-14);
    assert!(a.angle() >= 0.0 && a.angle() <= core::f64::consts::PI);
    // angle_to: the angle of b · a⁻¹, and via the matrix trace.
    let rel = (b.to_rotation() * a.to_rotation().inverse())
        .matrix()
        .trace();
    let want = ((rel - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
    assert!(
        (a.angle_to(&b) - want).abs() <= 1e-7,
        "{} vs {want}",
        a.angle_to(&b)
    );
    assert!((a.angle_to(&b) - b.angle_to(&a)).abs() <= 1e-14);
    assert!(a.angle_to(&a) <= 1e-7);
    // cast: f64 → f32 → f64 within f32 rounding, unit there.
    let f: Quaternion<f32> = a.cast();
    assert!(is_unit(&f));
    for (c, want) in f.to_array().into_iter().zip(x) {
        assert!((c.to_f64() - want).abs() <= 2.0 * f64::from(f32::EPSILON));
    }
    assert!(f.cast::<f64>().approx_eq(&a, 1e-7));
    assert!(!f.cast::<f64>().approx_eq(&a, 1e-12));
    // approx_eq: up to sign, and false for a different rotation.
    let neg = Quaternion::try_new(-x[0], -x[1], -x[2], -x[3]).unwrap();
    assert!(a.approx_eq(&neg, 1e-15));
    assert!(!a.approx_eq(&b, 0.1));
    let near = Quaternion::try_from_unnormalized(x[0] + 1e-9, x[1], x[2], x[3]).unwrap();
    assert!(a.approx_eq(&near, 1e-8) && !a.approx_eq(&near, 1e-11));
    // try_from_array and TryFrom agree with try_new and check unit norm.
    assert_eq!(
        Quaternion::try_from_array(x).unwrap(),
        Quaternion::try_new(x[0], x[1], x[2], x[3]).unwrap()
    );
    assert_eq!(Quaternion::try_from(x).unwrap(), a);
    assert!(matches!(
        Quaternion::try_from_array([1.0, 1.0, 0.0, 0.0f64]),
        Err(RotationError::NotUnit { .. })
    ));
    assert!(Quaternion::<f64>::try_from([0.0, 0.0, 0.0, f64::NAN]).is_err());
    // then/after name the order: a.then(&b) = b * a = b.after(&a).
    assert_eq!(a.then(&b), b * a);
    assert_eq!(b.after(&a), b * a);
    assert!(!(a * b).approx_eq(&(b * a), 1e-3));
}

#[test]
fn renormalisation_makes_every_component_unit_scaled() {
    // An input 1e-10 off unit is accepted and scaled: all four components,
    // not only ρ or ν.
    let k = 1.0 + 1e-10;
    let v = [0.5 * k, -0.5 * k, 0.5 * k, 0.5 * k];
    for q in [
        Quaternion::try_new_with_tolerance(v[0], v[1], v[2], v[3], 1e-9).unwrap(),
        Quaternion::try_from_unnormalized(v[0], v[1], v[2], v[3]).unwrap(),
        Quaternion::try_from_unnormalized(v[0] * 3.0, v[1] * 3.0, v[2] * 3.0, v[3] * 3.0).unwrap(),
    ] {
        let a = q.to_array();
        for (i, want) in [0.5, -0.5, 0.5, 0.5].into_iter().enumerate() {
            assert!((a[i] - want).abs() <= 2.0 * EPS, "{i}: {a:?}");
        }
    }
    let a = AxisAngle::try_new_with_tolerance(Vec3::new(0.0, 0.6 * k, 0.8 * k), 1.0, 1e-9).unwrap();
    assert!(vec_diff(a.axis(), Vec3::new(0.0, 0.6, 0.8)) <= 2.0 * EPS);
}

#[test]
fn rotation3_constructors_and_conversions() {
    let q = quat::<f64>([0.3, -0.5, 0.7, 0.4]);
    let r = q.to_rotation();
    let rm = r.matrix().to_row_major();
    assert_eq!(Rotation3::try_from_row_major(rm).unwrap(), r);
    let mut bad = rm;
    bad[4] += 1e-3;
    assert!(Rotation3::try_from_row_major(bad).is_err());
    assert_eq!(Rotation3::try_from(*r.matrix()).unwrap(), r);
    assert!(Rotation3::try_from(Matrix3::from_row_major(bad)).is_err());
    let back: Matrix3<f64> = r.into();
    assert_eq!(back, *r.matrix());
    // axial vector v_I = ε_Ijk a_jk = −2 sin θ (l, m, n).
    let aa = AxisAngle::from_quaternion(&q);
    let want = aa.axis() * (-2.0 * aa.angle().sin());
    assert!(
        vec_diff(r.axial_vector(), want) <= 8.0 * EPS,
        "{:?} vs {want:?}",
        r.axial_vector()
    );
    // cast: to f32 and back, orthogonal there.
    let f: Rotation3<f32> = r.cast();
    assert!(f.matrix().orthogonality_deviation() <= 8.0 * f32::EPSILON);
    assert!(raw_diff(&f.matrix().cast::<f64>(), r.matrix()) <= 4.0 * f64::from(f32::EPSILON));
    // then/after.
    let s = Rotation3::about_x(0.3);
    assert_eq!(r.then(&s), s * r);
    assert_eq!(s.after(&r), s * r);
}

#[test]
fn inverses_negate_the_rotation() {
    let d = Vec3::new(0.3, -1.2, 2.0);
    let aa = AxisAngle::try_new(Vec3::new(0.0, 0.6, 0.8), 0.9f64).unwrap();
    let inv = aa.inverse();
    assert!(vec_diff(inv.rotate(aa.rotate(d)), d) <= 8.0 * EPS);
    assert!(mat_diff(&inv.to_rotation(), &aa.to_rotation().inverse()) <= 4.0 * EPS);
    assert!(
        vec_diff(inv.rotate(d), d) > 0.1,
        "the inverse must not be the rotation"
    );
    let g = GibbsVector::try_new(Vec3::new(0.2, -0.7, 1.5f64)).unwrap();
    assert_eq!(g.inverse().vector(), -g.vector());
    assert!(mat_diff(&g.inverse().to_rotation(), &g.to_rotation().inverse()) <= 8.0 * EPS);
    let m = Mrp::try_new(Vec3::new(0.1, 0.2, -0.3f64)).unwrap();
    assert!(mat_diff(&m.inverse().to_rotation(), &m.to_rotation().inverse()) <= 8.0 * EPS);
    let v = RotationVector::try_new(Vec3::new(0.1, 2.0, -0.3f64)).unwrap();
    assert!(mat_diff(&v.inverse().to_rotation(), &v.to_rotation().inverse()) <= 8.0 * EPS);
}

#[test]
fn axis_sequence_and_sign_parsers() {
    assert_eq!(Axis::from_index(0), Some(Axis::X));
    assert_eq!(Axis::from_index(1), Some(Axis::Y));
    assert_eq!(Axis::from_index(2), Some(Axis::Z));
    assert_eq!(Axis::from_index(3), None);
    for a in [Axis::X, Axis::Y, Axis::Z] {
        assert_eq!(Axis::from_index(a.index()), Some(a));
    }
    for seq in EulerSequence::ALL {
        for frame in [EulerFrame::Extrinsic, EulerFrame::Intrinsic] {
            let spec = EulerAngleSpec::new(seq, frame);
            let text = spec.to_string();
            let letters: String = seq
                .axes()
                .iter()
                .map(|a| ['x', 'y', 'z'][a.index()])
                .collect();
            let want = match frame {
                EulerFrame::Extrinsic => letters.clone(),
                EulerFrame::Intrinsic => letters.to_uppercase(),
            };
            assert_eq!(text, want);
            assert_eq!(text.parse::<EulerAngleSpec>().unwrap(), spec);
            assert_eq!(seq.to_string(), letters.to_uppercase());
        }
    }
    for bad in ["", "xy", "xyzx", "xYz", "xxz", "abc", "zzz", "x y"] {
        assert!(
            matches!(
                bad.parse::<EulerAngleSpec>(),
                Err(RotationError::InvalidSequence { .. })
            ),
            "{bad:?}"
        );
    }
    assert_eq!(Sign::from_char('+'), Some(Sign::Plus));
    assert_eq!(Sign::from_char('-'), Some(Sign::Minus));
    assert_eq!(Sign::from_char('x'), None);
    for s in [Sign::Plus, Sign::Minus] {
        assert_eq!(Sign::from_char(s.to_char()), Some(s));
    }
}

// ---- item 17: edges never reached --------------------------------------

#[test]
fn series_stops_at_the_documented_term() {
    // The rule: stop after the first term with |d_n| ≤ ε|d|. Recomputed here
    // independently in f64 with the reduced angle.
    let d = Vec3::new(0.3, -1.0, 2.0f64);
    for theta in [
        Vec3::new(1e-3, 0.0, 0.0),
        Vec3::new(0.5, -0.2, 0.1),
        Vec3::new(2.0, 1.0, -1.5),
        Vec3::new(0.0, 3.1, 0.0),
        Vec3::new(20.0, 0.0, 0.0),
    ] {
        let res = series::rotate_by_series(theta, d);
        let t = series::reduce_rotation_vector(theta);
        let (mut term, mut n) = (d, 0u32);
        loop {
            n += 1;
            term = t.cross(term) / f64::from(n);
            if term.norm() <= EPS * d.norm() {
                break;
            }
        }
        assert_eq!(res.terms, n, "{theta:?}");
        assert!(res.terms < series::MAX_TERMS);
        let q = RotationVector::try_new(theta).unwrap().to_quaternion();
        assert!(vec_diff(res.value, q.rotate(d)) <= 32.0 * EPS * d.norm());
    }
    // θ = 0: one (zero) term.
    assert_eq!(series::rotate_by_series(Vec3::ZERO, d).terms, 1);
}

#[test]
fn kappa_reaches_exactly_twice_alpha() {
    let alpha = 50f64.to_radians();
    let k = Kappa::try_new(alpha).unwrap();
    let at = |chi: f64| k.kappa_settings(&Diffractometer::try_new(0.3, chi, -0.2).unwrap());
    let sol = at(2.0 * alpha).expect("χ = 2α is the edge of reach");
    let (t, n) = sol.triples();
    let target = Diffractometer::try_new(0.3, 2.0 * alpha, -0.2)
        .unwrap()
        .to_rotation();
    for s in &t[..n] {
        assert!(mat_diff(&k.axes().rotation_at(*s), &target) <= 1e-9);
    }
    assert!(matches!(
        at(2.0 * alpha + 1e-9),
        Err(RotationError::Unreachable { .. })
    ));
    assert!(matches!(
        at(-(2.0 * alpha + 1e-9)),
        Err(RotationError::Unreachable { .. })
    ));
    assert!(at(2.0 * alpha - 1e-3).is_ok());
}

#[test]
fn edge_of_reach_gives_one_solution_and_inside_gives_two() {
    // Axes z, x, z: a3·R(a2, θ2)a1 = cos θ2; θ2 = 0 is the edge (a1 carried
    // onto a3: the family), so use tilted axes whose edge is a tangency.
    let g = ThreeAxes::try_new(Vec3::new(0.0, 0.6, 0.8f64), Vec3::X, Vec3::Z).unwrap();
    let f = |t: f64| {
        Vec3::Z.dot(goniometer::rotation_about_axis(Vec3::X, t).rotate(Vec3::new(0.0, 0.6, 0.8)))
    };
    // a3·R a1 = 0.8 cos t + 0.6 sin t: extreme at t = atan2(0.6, 0.8).
    let edge = 0.6f64.atan2(0.8);
    assert!((f(edge) - 1.0).abs() <= 4.0 * EPS);
    // At the edge: a1 lands on a3 — a family (θ1, θ3 locked).
    let on = g.solve(&g.rotation_at([0.2, edge, 0.4])).unwrap();
    assert!(matches!(on, AxisSolution::Family { .. }), "{on:?}");
    // A tangency without lock: a3 tilted so that the extreme keeps a1 off a3.
    let a1 = Vec3::new(0.0, 0.6, 0.8f64);
    let a3 = Vec3::new(0.6, 0.0, 0.8f64);
    let g = ThreeAxes::try_new(a1, Vec3::X, a3).unwrap();
    let reach = |t: f64| a3.dot(goniometer::rotation_about_axis(Vec3::X, t).rotate(a1));
    // 0.8 (0.6 sin t + 0.8 cos t) = 0.64 cos t + 0.48 sin t, extreme 0.8 at
    // t = atan2(0.48, 0.64): a1 is then 0.8-aligned with a3, no lock.
    let edge = 0.48f64.atan2(0.64);
    assert!((reach(edge) - 0.8).abs() <= 4.0 * EPS);
    let one = g.solve(&g.rotation_at([0.2, edge, 0.4])).unwrap();
    match one {
        AxisSolution::One(t) => {
            assert!(mat_diff(&g.rotation_at(t), &g.rotation_at([0.2, edge, 0.4])) <= 1e-7);
        }
        other => panic!("at the edge of reach: {other:?}"),
    }
    // Well inside: two distinct solutions, both exact.
    let target = g.rotation_at([0.2, edge + 0.3, 0.4]);
    match g.solve(&target).unwrap() {
        AxisSolution::Two(t) => {
            assert!((t[0][1] - t[1][1]).abs() > 0.1);
            for s in t {
                assert!(mat_diff(&g.rotation_at(s), &target) <= 1e-12);
            }
        }
        other => panic!("inside: {other:?}"),
    }
    // Beyond the edge: a target taking a1 onto a3 (a3·R a1 = 1 > 0.8).
    let far = unreachable_target(a1, a3);
    assert!(matches!(
        g.solve(&far),
        Err(RotationError::Unreachable { .. })
    ));
}

/// The rotation taking unit `a1` onto unit `a3`, outside the reach of axes
/// whose middle axis cannot bring them together.
fn unreachable_target(a1: Vec3<f64>, a3: Vec3<f64>) -> Rotation3<f64> {
    Quaternion::try_from_axis_angle(a1.cross(a3), a1.dot(a3).acos())
        .unwrap()
        .to_rotation()
}

#[test]
fn newton_terminates_on_an_unreachable_target() {
    // Two parallel-ish outer axes reach only a thin set; Newton must stop
    // with an error within its caps rather than loop.
    let a1 = Vec3::new(0.0, 0.6, 0.8f64);
    let a3 = Vec3::new(0.6, 0.0, 0.8f64);
    let g = ThreeAxes::try_new(a1, Vec3::X, a3).unwrap();
    let far = unreachable_target(a1, a3);
    match g.solve_newton(&far, [0.0; 3], 500) {
        Err(RotationError::NoConvergence {
            iterations,
            residual,
        }) => {
            assert!(iterations <= 500);
            assert!(residual > 1e-3, "{residual}");
        }
        other => panic!("{other:?}"),
    }
    // And it converges on a reachable one from far away.
    let target = g.rotation_at([2.0, 0.7, -2.5]);
    let t = g.solve_newton(&target, [0.0; 3], 500).unwrap();
    assert!(mat_diff(&g.rotation_at(t), &target) <= 1e-12);
}

#[test]
fn quaternion_rotation_error_is_within_its_documented_bound() {
    // f32 rotation against the f64 rotation of the same (f32) inputs:
    // |error| ≤ 4 ε₃₂ |d| per component (documented on Quaternion::rotate).
    let mut worst = 0.0f64;
    for i in 0..2000u32 {
        let s = f64::from(i);
        let a = [
            (s * 0.37).sin(),
            (s * 1.13).cos(),
            (s * 0.71).sin(),
            (s * 2.9).cos(),
        ];
        let q = quat::<f32>(a);
        let d = Vec3::new(
            (s * 0.3).sin() * 50.0,
            (s * 0.9).cos() * 20.0,
            (s * 1.7).sin() * 70.0,
        );
        let d32 = d.cast::<f32>();
        let got = q.rotate(d32).cast::<f64>();
        let want = q.cast::<f64>().rotate(d32.cast::<f64>());
        // The f64 cast renormalises; the f32 quaternion is unit to ~ε₃₂.
        let e = vec_diff(got, want) / (d32.cast::<f64>().norm() * f64::from(f32::EPSILON));
        worst = worst.max(e);
    }
    assert!(worst <= 4.0, "worst {worst} ε|d|");
}

// ---- matrices orthogonal only to the tolerance ------------------------------

/// A matrix accepted for being orthogonal to `TOLERANCE` (not to rounding)
/// is held projected, so the conversions that trust a `Rotation3`
/// (Shepperd's quaternion, with no renormalisation) give unit results.
/// Before, `try_from_matrix` kept the matrix as given and its quaternion
/// was off unit by about half the deviation.
#[test]
fn matrices_orthogonal_to_the_tolerance_are_held_projected() {
    fn check<T: Real>(dev: f64) {
        let mut s = 0x5EED_0F0F_u64;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let mut unit = move || next();
        for k in 0..200 {
            let seed = [0, 1, 2, 3].map(|_| (unit() >> 11) as f64 / (1u64 << 52) as f64 - 1.0);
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

/// The half-turn test of the composition laws at its edge: |1 − r2·r1| ≤
/// 4ε(1 + |r2·r1|). Two rotations about X with tan(θ1/2) = 2 and
/// tan(θ2/2) = ½(1 − kε) compose to a half-turn perturbed by kε: the
/// denominator is exactly kε and the scale about 2, so k = 6 is a half-turn
/// and k = 12 is not (earlier tests used a denominator of exactly 0, which
/// any threshold passes).
#[test]
fn composition_half_turn_threshold_is_scaled_at_its_edge() {
    let a = GibbsVector::try_new(Vec3::new(2.0f64, 0.0, 0.0)).unwrap();
    let b = |k: f64| GibbsVector::try_new(Vec3::new(0.5 * (1.0 - k * EPS), 0.0, 0.0)).unwrap();
    assert_eq!(
        1.0 - b(6.0).vector().x * 2.0,
        6.0 * EPS,
        "the denominator is exact"
    );
    assert!(matches!(a.then(&b(6.0)), GibbsComposition::HalfTurn(_)));
    assert!(matches!(b(6.0).then(&a), GibbsComposition::HalfTurn(_)));
    match a.then(&b(12.0)) {
        GibbsComposition::Finite(g) => {
            // r = (r1 + r2)/(1 − r1·r2) = 2.5 / 12ε along X.
            let want = (2.0 + 0.5 * (1.0 - 12.0 * EPS)) / (12.0 * EPS);
            assert!((g.vector().x / want - 1.0).abs() <= 1e-3, "{g:?}");
        }
        h @ GibbsComposition::HalfTurn(_) => panic!("12 ε is above the threshold: {h:?}"),
    }
    // Three rotations: an identity third (r3 = 0) leaves the same
    // denominator 1 − r1·r2 and a scale of 1 + |r1·r2|.
    let zero = GibbsVector::try_new(Vec3::ZERO).unwrap();
    assert!(matches!(
        a.then_pair(&b(6.0), &zero),
        GibbsComposition::HalfTurn(_)
    ));
    assert!(matches!(
        a.then_pair(&b(12.0), &zero),
        GibbsComposition::Finite(_)
    ));
    // r1 and r3 carrying it with r2 = 0: the scale's |r3·r1| term.
    assert!(matches!(
        a.then_pair(&zero, &b(6.0)),
        GibbsComposition::HalfTurn(_)
    ));
    assert!(matches!(
        a.then_pair(&zero, &b(12.0)),
        GibbsComposition::Finite(_)
    ));
    // And r3 carrying the near-cancellation: r1 = 0, r2 = a, r3 = b.
    assert!(matches!(
        zero.then_pair(&a, &b(6.0)),
        GibbsComposition::HalfTurn(_)
    ));
    assert!(matches!(
        zero.then_pair(&a, &b(12.0)),
        GibbsComposition::Finite(_)
    ));
}

/// Matrix3's operators and predicates against element-wise references.
#[test]
fn matrix3_product_operator_and_finiteness() {
    let a = Matrix3::from_rows([[1.0f64, 2.0, -3.0], [0.5, -1.0, 4.0], [2.0, 0.25, 1.0]]);
    let b = Matrix3::from_rows([[-2.0f64, 1.0, 0.0], [3.0, 0.5, -1.0], [1.0, 1.0, 2.0]]);
    let p = a * b;
    for i in 0..3 {
        for j in 0..3 {
            let want: f64 = (0..3).map(|k| a.m[i][k] * b.m[k][j]).sum();
            assert_eq!(p.m[i][j], want, "({i}, {j})");
        }
    }
    assert!(a.is_finite());
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut m = a;
        m.m[2][1] = bad;
        assert!(!m.is_finite(), "{bad}");
    }
}

/// `Orthogonal3::from_rotation` with the inversion is −R, and splits back.
#[test]
fn improper_from_rotation_is_minus_r() {
    let r = Rotation3::about_z(0.7f64) * Rotation3::about_x(-1.2);
    let o = Orthogonal3::from_rotation(&r, Handedness::Improper);
    assert_eq!(o.handedness(), Handedness::Improper);
    assert_eq!(o.matrix(), &r.matrix().scale(-1.0));
    assert_eq!(o.determinant(), -1.0);
    let (back, h) = o.split();
    assert_eq!((back, h), (r, Handedness::Improper));
    let p = Orthogonal3::from_rotation(&r, Handedness::Proper);
    assert_eq!(p.matrix(), r.matrix());
}

/// Mutation survivors among the small public functions (their doctests do
/// not run under the mutation tool's test runner): `renormalized`,
/// `Real::copysign`, `RotationVector::angle` and the zero rotation vector,
/// and the canonical sign of an exact half-turn from a matrix.
#[test]
fn renormalized_copysign_rotvec_angle_and_half_turn_sign() {
    // A quaternion that drifted off unit through products.
    let step = Quaternion::try_from_axis_angle(Vec3::new(1.0_f32, 2.0, 3.0), 0.1).unwrap();
    let mut q = Quaternion::IDENTITY;
    for _ in 0..100_000 {
        q = q.then(&step);
    }
    let norm = |q: &Quaternion<f32>| q.to_array().iter().map(|c| c * c).sum::<f32>().sqrt();
    assert!(
        (norm(&q) - 1.0).abs() > 8.0 * f32::EPSILON,
        "drifted: {}",
        norm(&q)
    );
    let r = q.renormalized();
    assert!((norm(&r) - 1.0).abs() <= f32::EPSILON, "{}", norm(&r));
    assert!(r.approx_eq(&q, 1e-3), "same rotation: {r:?} vs {q:?}");
    // copysign: the sign bit, zeros included.
    for (x, s, want) in [
        (2.0f64, -0.0, -2.0),
        (-2.0, 0.0, 2.0),
        (-3.0, -1.0, -3.0),
        (0.0, -5.0, -0.0),
    ] {
        let got = Real::copysign(x, s);
        assert_eq!(got.to_bits(), f64::to_bits(want), "{x} {s}");
    }
    assert_eq!(Real::copysign(1.5f32, -0.0).to_bits(), (-1.5f32).to_bits());
    // RotationVector: the angle is |v|; the zero vector is the identity.
    let v = RotationVector::try_new(Vec3::new(0.3f64, -0.4, 1.2)).unwrap();
    assert_eq!(v.angle(), 1.3);
    let z = RotationVector::try_new(Vec3::<f64>::ZERO).unwrap();
    assert_eq!(z.angle(), 0.0);
    assert_eq!(z.to_quaternion(), Quaternion::IDENTITY);
    // An exact half-turn (ρ = 0) about (−0.6, 0.8, 0) from its symmetric
    // matrix: canonical, first non-zero component positive.
    let m = Matrix3::from_rows([[-0.28f64, -0.96, 0.0], [-0.96, 0.28, 0.0], [0.0, 0.0, -1.0]]);
    let h = Quaternion::from_orthonormal_matrix(&m);
    assert_eq!(h.rho(), 0.0);
    assert!(h.lambda() > 0.0 && h.mu() < 0.0, "{h:?}");
    assert!((h.lambda() - 0.6).abs() <= 4.0 * EPS && (h.mu() + 0.8).abs() <= 4.0 * EPS);
}

/// `series::reduce_rotation_vector` leaves a vector with |θ| ≤ π unchanged,
/// bit for bit, as documented (a mutant sending it through the quaternion
/// changed its last bits and survived), and reduces a longer one.
#[test]
fn reduce_rotation_vector_keeps_short_vectors_exactly() {
    use rotcore::series::reduce_rotation_vector;
    for v in [
        Vec3::new(0.3f64, -1.1, 2.0),
        Vec3::new(1e-9, 2e-9, -3e-9),
        Vec3::new(0.0, 0.0, core::f64::consts::PI),
        Vec3::new(-1.234_567, 0.765_432_1, 1.1),
    ] {
        assert!(v.norm() <= core::f64::consts::PI);
        assert_eq!(reduce_rotation_vector(v), v);
    }
    // 3π/2 about Z is −π/2 about Z.
    let r = reduce_rotation_vector(Vec3::new(0.0, 0.0, 1.5 * core::f64::consts::PI));
    assert!(
        vec_diff(r, Vec3::new(0.0, 0.0, -core::f64::consts::FRAC_PI_2)) <= 8.0 * EPS,
        "{r:?}"
    );
}

/// Vec3 helpers no other test pinned (mutation survivors): `sum_abs`,
/// `any_perpendicular` (unit and perpendicular for every direction,
/// including each reference axis), the array conversions.
#[test]
fn vec3_helpers() {
    assert_eq!(Vec3::new(1.5f64, -2.0, 0.25).sum_abs(), 3.75);
    assert_eq!(Vec3::new(-3.0f64, 0.0, 0.0).sum_abs(), 3.0);
    for v in [
        Vec3::X,
        Vec3::Y,
        Vec3::Z,
        -Vec3::Z,
        Vec3::new(1.0f64, 1.0, 1.0),
        Vec3::new(1e-3, -2.0, 5.0),
        Vec3::new(7.0, 1e-9, -1e-9),
        Vec3::new(0.0, 3.0, -3.0),
    ] {
        let p = v.any_perpendicular();
        assert!((p.norm() - 1.0).abs() <= 4.0 * EPS, "{v:?} → {p:?}");
        assert!(p.dot(v).abs() <= 4.0 * EPS * v.norm(), "{v:?} → {p:?}");
    }
    let a = [1.0f64, -2.0, 3.5];
    let v: Vec3<f64> = a.into();
    assert_eq!((v.x, v.y, v.z), (1.0, -2.0, 3.5));
    let back: [f64; 3] = v.into();
    assert_eq!(back, a);
}
