//! Every form converted to every other and back, for f32 and f64.
//!
//! Tolerances (elements of a rotation matrix, all of magnitude ≤ 1):
//! * quaternion → matrix: each element is a sum of four products of numbers
//!   ≤ 1 plus rounding of the inputs: ≤ 8 ε.
//! * every well-conditioned form (matrix, axis–angle, Gibbs, rotation
//!   vector, MRP, Euler, diffractometer, S, T) adds a few roundings of
//!   trigonometric or rational maps: a chain of two conversions stays within
//!   32 ε (≈ 4 ε per step, two conversions and two matrix builds).
//! * (p, q, r): P = √(1 + p − q − r) amplifies an error δ ≈ 4 ε in the
//!   radicand to δ / (2P); the matrix error is bounded by
//!   32 ε / min(|P|, |Q|, |R|, |S|) (docs/SPEC.md §4: the form suits substantial
//!   rotations only).

mod common;
use common::*;
use proptest::prelude::*;
use rotcore::*;

/// Every form, as a conversion from a quaternion and back.
#[derive(Clone, Copy, Debug)]
enum Form {
    Matrix,
    AxisAngle,
    Gibbs,
    Pqr,
    RotVec,
    Mrp,
    Diffractometer,
    Euler(EulerAngleSpec),
    S,
    T,
}

fn all_forms() -> Vec<Form> {
    let mut v = vec![
        Form::Matrix,
        Form::AxisAngle,
        Form::Gibbs,
        Form::Pqr,
        Form::RotVec,
        Form::Mrp,
        Form::Diffractometer,
        Form::S,
        Form::T,
    ];
    for s in EulerSequence::ALL {
        for f in [EulerFrame::Extrinsic, EulerFrame::Intrinsic] {
            v.push(Form::Euler(EulerAngleSpec::new(s, f)));
        }
    }
    v
}

/// Converts `q` into `form` and back; also returns the matrix the form builds
/// directly (its own formula) and the condition factor of the form.
fn through<T: Real>(form: Form, q: &Quaternion<T>) -> (Quaternion<T>, Rotation3<T>, f64) {
    match form {
        Form::Matrix => {
            let r = q.to_rotation();
            (r.to_quaternion(), r, 1.0)
        }
        Form::AxisAngle => {
            let a = AxisAngle::from_quaternion(q);
            (a.to_quaternion(), a.to_rotation(), 1.0)
        }
        Form::Gibbs => {
            match GibbsVector::try_from_quaternion(q) {
                Ok(g) => (g.to_quaternion(), g.to_rotation(), 1.0),
                Err(RotationError::HalfTurn { .. }) => {
                    // Only a true half-turn may be refused; it is carried by its axis.
                    assert_eq!(q.rho(), T::ZERO);
                    let h = GibbsComposition::HalfTurn(q.vector()).to_quaternion();
                    (h, h.to_rotation(), 1.0)
                }
                Err(e) => panic!("{e}"),
            }
        }
        Form::Pqr => {
            let p = Pqr::from_quaternion(q);
            (p.to_quaternion(), p.to_rotation(), pqr_condition(&p))
        }
        Form::RotVec => {
            let v = RotationVector::from_quaternion(q);
            let back = v.to_quaternion();
            (back, back.to_rotation(), 1.0)
        }
        Form::Mrp => {
            let m = Mrp::from_quaternion(q);
            let back = m.to_quaternion();
            (back, back.to_rotation(), 1.0)
        }
        Form::Diffractometer => {
            let d = Diffractometer::factorize(&q.to_rotation()).angles;
            (d.to_quaternion(), d.to_rotation(), 1.0)
        }
        Form::Euler(spec) => {
            let e = EulerAngles::factorize_quaternion(spec, q).angles;
            (e.to_quaternion(), e.to_rotation(), 1.0)
        }
        Form::S => {
            let s = DiamondS::from_quaternion(*q);
            // Read the rotation back off S·S = diag(R, 1).
            let ss = s.matrix() * s.matrix();
            let r = Rotation3::from_matrix_unchecked(ss.upper_left());
            (r.to_quaternion(), r, 1.0)
        }
        Form::T => {
            // T (0,0,0,1) is the last column: the quaternion itself.
            let t = DiamondT::from_quaternion(*q).matrix();
            let back = Quaternion::try_new(t.m[0][3], t.m[1][3], t.m[2][3], t.m[3][3]).unwrap();
            (back, back.to_rotation(), 1.0)
        }
    }
}

fn check_all_pairs<T: Real>(seed: [f64; 4]) -> Result<(), TestCaseError> {
    let q = quat::<T>(seed);
    let reference = q.to_rotation();
    let forms = all_forms();
    for &a in &forms {
        let (qa, direct, cond_a) = through(a, &q);
        let tol_a = eps::<T>(32.0) * cond_a;
        prop_assert!(
            mat_diff(&direct, &reference) <= tol_a,
            "{a:?} direct matrix off by {} > {tol_a} ({})",
            mat_diff(&direct, &reference),
            T::NAME
        );
        prop_assert!(
            mat_diff(&qa.to_rotation(), &reference) <= tol_a,
            "{a:?} round trip"
        );
        for &b in &forms {
            let (qb, _, cond_b) = through(b, &qa);
            let tol = eps::<T>(32.0) * (cond_a + cond_b);
            let d = mat_diff(&qb.to_rotation(), &reference);
            prop_assert!(d <= tol, "{a:?} -> {b:?}: {d} > {tol} ({})", T::NAME);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn every_form_through_every_other(seed in quat_seed()) {
        both!(check_all_pairs(seed));
    }

    #[test]
    fn every_form_is_the_same_rotation_through_the_trait(seed in quat_seed()) {
        both!(check_all_forms(seed));
    }

    #[test]
    fn generic_convert_matches_direct(seed in quat_seed()) {
        fn check<T: Real>(seed: [f64; 4]) -> Result<(), TestCaseError> {
            let q = quat::<T>(seed);
            let r = q.to_rotation();
            let aa: AxisAngle<T> = r.convert().unwrap();
            let g: GibbsVector<T> = aa.convert().unwrap();
            let m: Mrp<T> = g.convert().unwrap();
            let v: RotationVector<T> = m.convert().unwrap();
            let p: Pqr<T> = v.convert().unwrap();
            let d: Diffractometer<T> = p.convert().unwrap();
            let e: EulerAngles<T> = d.convert().unwrap();
            let back: Rotation3<T> = e.convert().unwrap();
            let min = p.pqrs().iter().fold(2.0f64, |m, x| m.min(x.to_f64().abs()));
            let tol = eps::<T>(64.0) / min;
            prop_assert!(mat_diff(&back, &r) <= tol);
            Ok(())
        }
        both!(check(seed));
    }

    #[test]
    fn every_form_rotates_vectors_like_the_matrix(seed in quat_seed(), v in vec_seed(100.0)) {
        fn check<T: Real>(seed: [f64; 4], v: [f64; 3]) -> Result<(), TestCaseError> {
            let q = quat::<T>(seed);
            let d = vec3::<T>(v);
            let r = q.to_rotation();
            let want = r.rotate(d);
            // ≤ 3 products of ≤ 1 by |d| per component, a few roundings each.
            let tol = eps::<T>(32.0) * d.sum_abs().to_f64();
            let aa = AxisAngle::from_quaternion(&q);
            let g = GibbsVector::try_from_quaternion(&q).unwrap_or(GibbsVector::IDENTITY);
            let g_want = if q.rho() == T::ZERO { d } else { want };
            let rv = RotationVector::from_quaternion(&q);
            let e = EulerAngles::factorize_quaternion(
                EulerAngleSpec::new(EulerSequence::XYZ, EulerFrame::Intrinsic), &q).angles;
            let s = DiamondS::from_quaternion(q).apply_twice([d.x, d.y, d.z, T::ONE]);
            let got = [
                ("quaternion", q.rotate(d)),
                ("axis-angle", aa.rotate(d)),
                ("series", rv.rotate(d)),
                ("euler", e.rotate(d)),
                ("S·S", Vec3::new(s[0], s[1], s[2])),
                ("rigid", RigidTransform::from_rotation(q).transform_point(d)),
            ];
            for (name, x) in got {
                prop_assert!(vec_diff(x, want) <= tol, "{name}: {} > {tol}", vec_diff(x, want));
            }
            prop_assert!(vec_diff(g.rotate(d), g_want) <= tol, "gibbs");
            // w' mixes with x, y, z in the intermediate S x, so its error scales with |d|.
            prop_assert!((s[3] - T::ONE).abs().to_f64() <= tol + eps::<T>(8.0), "S·S keeps w");
            Ok(())
        }
        both!(check(seed, v));
    }

    #[test]
    fn axis_angle_matches_levi_civita_form(axis in vec_seed(1.0), angle in -7.0f64..7.0) {
        fn check<T: Real>(axis: [f64; 3], angle: f64) -> Result<(), TestCaseError> {
            let Ok(aa) = AxisAngle::try_from_unnormalized(vec3::<T>(axis), T::from_f64(angle)) else {
                return Ok(());
            };
            let l = aa.axis();
            let (s, c) = aa.angle().sin_cos();
            // R_IJ = (1 − cos θ) l_I l_J + δ_IJ cos θ − ε_IJk l_k sin θ
            let mut m = [[T::ZERO; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    let mut e = (T::ONE - c) * l[i] * l[j];
                    if i == j { e += c; }
                    for k in 0..3 {
                        e -= T::from_f64(f64::from(levi_civita(i, j, k))) * l[k] * s;
                    }
                    m[i][j] = e;
                }
            }
            let d = raw_diff(aa.to_rotation().matrix(), &Matrix3::from_rows(m));
            prop_assert!(d <= eps::<T>(8.0));
            Ok(())
        }
        both!(check(axis, angle));
    }
}

#[test]
fn levi_civita_identity() {
    // ε_iJK ε_iLM = δ_JL δ_KM − δ_JM δ_KL, and ε_IJK = (I−J)(J−K)(K−I)/2.
    let d = |a: usize, b: usize| i32::from(a == b);
    for j in 0..3 {
        for k in 0..3 {
            for l in 0..3 {
                for m in 0..3 {
                    let lhs: i32 = (0..3)
                        .map(|i| levi_civita(i, j, k) * levi_civita(i, l, m))
                        .sum();
                    assert_eq!(lhs, d(j, l) * d(k, m) - d(j, m) * d(k, l));
                }
            }
        }
    }
    assert_eq!(levi_civita(0, 1, 2), 1);
    assert_eq!(levi_civita(1, 0, 2), -1);
    assert_eq!(levi_civita(0, 0, 2), 0);
}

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
    // |σ| = 1 exactly (a half-turn) is below the switch: q = (2σ, 1 − σ²) / (1 + σ²) = (σ, 0)
    // itself, not its shadow's −q.
    for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
        let half = Mrp::try_new(axis).unwrap().to_quaternion();
        assert_eq!(half.to_array(), [axis.x, axis.y, axis.z, 0.0], "{axis:?}");
    }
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

/// `v` normalised by plain f64 arithmetic after exact scaling by a power of
/// two that puts its largest component in [1, 2) (the reference for
/// `try_from_unnormalized` at any magnitude).
fn normalised_by_power_of_two(v: [f64; 4]) -> [f64; 4] {
    let big = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut e = 0i32;
    let mut b = big;
    while b >= 2.0 {
        b *= 0.5;
        e -= 1;
    }
    while b < 1.0 {
        b *= 2.0;
        e += 1;
    }
    // Two steps so that 2^e itself stays representable.
    let (h, r) = (e / 2, e - e / 2);
    let w = v.map(|x| x * 2f64.powi(h) * 2f64.powi(r));
    let k = w.iter().map(|x| x * x).sum::<f64>().sqrt();
    w.map(|x| x / k)
}

#[test]
fn normalising_a_quaternion_is_right_at_every_magnitude() {
    let unit = [0.3, -0.5, 0.7, 0.4];
    // Across the fast path's range edges (norm² 2^-918 and 2^1022 for f64),
    // tiny, huge and subnormal.
    let scales = [
        1.0, 1e-200, 1e200, 1e-150, 1e-138, 1e-137, 1e153, 1e154, 1e-300, 1e-310, 3e-322, 1e307,
        1.7e308,
    ];
    for s in scales {
        for v in [
            unit,
            [unit[0], 0.0, 0.0, unit[3]],
            [1e-30, 0.0, -1.0, 1e-20],
        ] {
            let v = v.map(|x| x * s);
            let q = Quaternion::try_from_unnormalized(v[0], v[1], v[2], v[3]).unwrap();
            let want = normalised_by_power_of_two(v);
            for (i, (a, b)) in q.to_array().into_iter().zip(want).enumerate() {
                assert!(
                    (a - b).abs() <= 4.0 * EPS,
                    "scale {s:e}, {v:?}: [{i}] {a} vs {b}"
                );
            }
            assert!(is_unit(&q), "scale {s:e}: {q:?}");
        }
    }
    let (inf, nan) = (f64::INFINITY, f64::NAN);
    for v in [
        [inf, 0.0, 0.0, 1.0],
        [0.0, -inf, 0.0, 0.0],
        [nan, 0.0, 0.0, 1.0],
        [1e300, 1e300, 0.0, nan],
    ] {
        let e = Quaternion::try_from_unnormalized(v[0], v[1], v[2], v[3]).unwrap_err();
        assert!(matches!(e, RotationError::NonFinite { .. }), "{v:?}: {e:?}");
    }
    for z in [0.0, -0.0] {
        let e = Quaternion::try_from_unnormalized(z, 0.0, -0.0, z).unwrap_err();
        assert!(matches!(e, RotationError::Zero { .. }), "{e:?}");
    }
    // f32: the same edges of its range.
    for s in [1e-30f32, 1e-20, 1e-19, 1e18, 1e19, 1e-40, 3e38] {
        let v = [0.3f32 * s, -0.5 * s, 0.7 * s, 0.4 * s];
        let q = Quaternion::try_from_unnormalized(v[0], v[1], v[2], v[3]).unwrap();
        let want = normalised_by_power_of_two(v.map(f64::from));
        for (a, b) in q.to_array().into_iter().zip(want) {
            assert!(
                (f64::from(a) - b).abs() <= 4.0 * f64::from(f32::EPSILON),
                "f32 {s:e}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn rotation_vector_exponential_matches_libm_sine_and_cosine() {
    // θ over [0, 3π] densely, and at the branch points θ = π/2 and π: each
    // component of q against sin(θ/2)/θ · v and cos(θ/2) from libm.
    let axis = Vec3::new(0.36f64, -0.48, 0.8);
    let mut thetas: Vec<f64> = (0..=30_000)
        .map(|i| f64::from(i) * 3.0 * std::f64::consts::PI / 30_000.0)
        .collect();
    for t in [std::f64::consts::FRAC_PI_2, std::f64::consts::PI] {
        let mut x = t;
        for _ in 0..4 {
            thetas.extend([x, -x + 2.0 * t]);
            x = x.next_up();
        }
    }
    thetas.extend([1e-300, 1e-8, 5e-324]);
    for theta in thetas {
        let v = axis * theta;
        let q = RotationVector::try_new(v).unwrap().to_quaternion();
        let n = v.norm();
        let (s, c) = ((n / 2.0).sin(), (n / 2.0).cos());
        let k = if n > 0.0 { s / n } else { 0.5 };
        let want = [v.x * k, v.y * k, v.z * k, c];
        for (i, (a, b)) in q.to_array().into_iter().zip(want).enumerate() {
            assert!(
                (a - b).abs() <= 3.0 * EPS,
                "θ = {theta:e}: [{i}] {a} vs {b}"
            );
        }
    }
    // f32 against the f64 exponential of the same vector; f32's own |v|
    // is off by up to ~1.5 ε θ, which moves q by ~θ ε (|dq/dθ| ≤ 1/2).
    for i in 0..=3000 {
        let theta = f64::from(i) * 3.0 * std::f64::consts::PI / 3000.0;
        let v = Vec3::new(0.36f32, -0.48, 0.8) * theta as f32;
        let q = RotationVector::try_new(v).unwrap().to_quaternion();
        let w = RotationVector::try_new(v.cast::<f64>())
            .unwrap()
            .to_quaternion();
        for (a, b) in q.to_array().into_iter().zip(w.to_array()) {
            assert!(
                (f64::from(a) - b).abs() <= (3.0 + theta) * f64::from(f32::EPSILON),
                "θ = {theta}: {a} vs {b}"
            );
        }
    }
}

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

/// How much less accurate than ε a Pqr is: its off-diagonal signs and roots lose accuracy
/// as 1 / min |P, Q, R, S| (capped where a component is zero).
fn pqr_condition<T: Real>(p: &Pqr<T>) -> f64 {
    let min = p.pqrs().iter().fold(2.0f64, |m, x| m.min(x.to_f64().abs()));
    1.0 / min.max(1e-300)
}

/// One form through the `RotationForm` trait: built from `q`, it is the same rotation as
/// a quaternion, as a matrix (against `q`'s matrix written out from its components) and
/// applied to a vector; and it converts to a quaternion and back through the trait. `cond`
/// scales the tolerance where the form itself is ill-conditioned (as in `through`).
fn check_form<T: Real, F: RotationForm<T>>(
    q: Quaternion<T>,
    name: &str,
    cond: f64,
) -> Result<F, TestCaseError> {
    let f = F::try_from_quaternion(&q).map_err(|e| TestCaseError::fail(format!("{name}: {e}")))?;
    let tol = eps::<T>(256.0) * cond;
    prop_assert!(
        f.to_quaternion().angle_between(&q).to_f64() <= 16.0 * tol.sqrt(),
        "{name}: quaternion"
    );
    let want = testkit::quaternion_matrix(q.to_array().map(|c| c.to_f64()));
    let got = f.to_rotation();
    let v = [0.3, -1.2, 2.0];
    let moved = f.rotate_vector(vec3::<T>(v));
    for ((row, want_row), m) in got.matrix().m.iter().zip(&want).zip(moved.to_array()) {
        for (g, w) in row.iter().zip(want_row) {
            prop_assert!((g.to_f64() - w).abs() <= tol, "{name}: matrix");
        }
        let wv: f64 = want_row.iter().zip(v).map(|(a, b)| a * b).sum();
        prop_assert!(
            (m.to_f64() - wv).abs() <= 4.0 * tol,
            "{name}: rotate_vector"
        );
    }
    let back: Quaternion<T> = f.convert().unwrap();
    prop_assert!(
        back.angle_between(&q).to_f64() <= 16.0 * tol.sqrt(),
        "{name}: convert"
    );
    Ok(f)
}

fn check_all_forms<T: Real>(a: [f64; 4]) -> Result<(), TestCaseError> {
    let q = quat::<T>(a);
    check_form::<T, Quaternion<T>>(q, "Quaternion", 1.0)?;
    check_form::<T, Rotation3<T>>(q, "Rotation3", 1.0)?;
    check_form::<T, AxisAngle<T>>(q, "AxisAngle", 1.0)?;
    if q.rho().abs().to_f64() > 1e-2 {
        check_form::<T, GibbsVector<T>>(q, "GibbsVector", 1.0)?;
    }
    check_form::<T, Pqr<T>>(q, "Pqr", pqr_condition(&Pqr::from_quaternion(&q)))?;
    check_form::<T, RotationVector<T>>(q, "RotationVector", 1.0)?;
    check_form::<T, Mrp<T>>(q, "Mrp", 1.0)?;
    check_form::<T, Diffractometer<T>>(q, "Diffractometer", 1.0)?;
    let e = check_form::<T, EulerAngles<T>>(q, "EulerAngles", 1.0)?;
    prop_assert_eq!(
        e.spec,
        EulerAngleSpec::new(EulerSequence::ZYZ, EulerFrame::Extrinsic)
    );
    Ok(())
}

/// A quaternion read back from its own components is the same value, bit for bit, as
/// `try_new` documents (unit to rounding: kept, not renormalised), over 2,000 quaternions
/// normalised from arbitrary 4-vectors, f32 and f64.
#[test]
fn a_quaternion_read_back_from_its_components_is_kept_bit_for_bit() {
    fn check<T: Real>() {
        let mut g = testkit::SplitMix64(12345);
        for _ in 0..2000 {
            let [a, b, c, d] = [g.unit(), g.unit(), g.unit(), g.unit()].map(T::from_f64);
            let q = Quaternion::try_from_unnormalized(a, b, c, d).unwrap();
            let [l, m, n, r] = q.to_array();
            let back = Quaternion::try_new(l, m, n, r).unwrap();
            assert_eq!(back.to_array(), q.to_array(), "{}", T::NAME);
        }
    }
    check::<f32>();
    check::<f64>();
}

/// `Pqr::axis_sin_cos` against the quaternion it came from, f32 and f64,
/// the reference in f64: the axis v/|v| and sin θ, cos θ with θ = 2 atan2(|v|, ρ), ρ ≥ 0 (the
/// tolerance conditioned by 1 / min |P, Q, R, S| as for the other Pqr
/// conversions, and the axis also by 1/|v|), half-turns included; `None`
/// for the identity only. No test called it before.
#[test]
fn pqr_axis_sin_cos_is_the_quaternions() {
    fn check<T: Real>() {
        let mut g = testkit::SplitMix64(2718);
        for i in 0..3000 {
            let mut a = [g.unit(), g.unit(), g.unit(), g.unit()];
            if i % 10 == 0 {
                a[3] = 0.0; // half-turns
            }
            let q = quat::<T>(a).canonical();
            let [l, m, n, r] = q.to_array().map(Real::to_f64);
            let s = (l * l + m * m + n * n).sqrt();
            let p = Pqr::from_quaternion(&q);
            let tol = eps::<T>(64.0) * pqr_condition(&p);
            let (axis, sin, cos) = p.axis_sin_cos().expect("not the identity");
            let theta = 2.0 * s.atan2(r);
            assert!((sin.to_f64() - theta.sin()).abs() <= tol, "{a:?}: sin");
            assert!((cos.to_f64() - theta.cos()).abs() <= tol, "{a:?}: cos");
            let want = [l / s, m / s, n / s];
            let got = [axis.x, axis.y, axis.z].map(Real::to_f64);
            for (x, y) in got.iter().zip(want) {
                assert!((x - y).abs() <= tol / s, "{a:?}: axis {got:?} vs {want:?}");
            }
        }
        assert!(Pqr::from_quaternion(&Quaternion::<T>::IDENTITY)
            .axis_sin_cos()
            .is_none());
    }
    check::<f32>();
    check::<f64>();
}
