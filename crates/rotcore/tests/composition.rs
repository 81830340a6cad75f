//! Every composition rule against the matrix product, and Diamond's S and T.
//!
//! Tolerances: a product of two or three rotation matrices accumulates
//! ≈ 3 ε per element per product; 32 ε covers three products plus the
//! conversions. The Gibbs formulas divide by `1 − r2·r1` (or the
//! three-rotation denominator D): rounding in numerator and denominator is
//! relative to `scale = 1 + Σ|ri||rj| (+ |r1||r2||r3|)`, so the result
//! carries `scale / |D|` times ε; the tolerance is 32 ε · max(1, scale/|D|).

mod common;
use common::*;
use proptest::prelude::*;
use rotcore::*;

fn check_round_trip<T: Real>(a: [f64; 4], b: [f64; 4]) -> Result<(), TestCaseError> {
    for (q, t) in [
        (quat::<T>(a), [1.0, -2.0, 3.0]),
        (quat::<T>(b), [-40.0, 25.0, 7.5]),
    ] {
        let ra = RigidTransform::new(q, vec3::<T>(t));
        for p in [[3.0, 1.0, -7.0], [120.5, -80.25, 33.0], [1e-3, 2e-3, 0.0]] {
            let p = vec3::<T>(p);
            let back = ra.inverse().transform_point(ra.transform_point(p));
            let size = p.norm().to_f64() + ra.translation.norm().to_f64();
            prop_assert!(
                vec_diff(back, p) <= eps::<T>(10.0) * size,
                "{}: {} ε for |p| + |t| = {size}",
                T::NAME,
                vec_diff(back, p) / eps::<T>(1.0)
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn quaternion_and_matrix_products_agree(a in quat_seed(), b in quat_seed(), c in quat_seed()) {
        fn check<T: Real>(a: [f64; 4], b: [f64; 4], c: [f64; 4]) -> Result<(), TestCaseError> {
            let (q1, q2, q3) = (quat::<T>(a), quat::<T>(b), quat::<T>(c));
            let m = q3.to_rotation() * q2.to_rotation() * q1.to_rotation();
            let tol = eps::<T>(32.0);
            prop_assert!(mat_diff(&(q3 * q2 * q1).to_rotation(), &m) <= tol, "quaternion product");
            prop_assert!(mat_diff(&t_chain(&[q1, q2, q3]).to_rotation(), &m) <= tol, "T chain");
            // T matrices multiply like the rotations: T3 T2 T1 = T(q3 q2 q1).
            let tt = DiamondT::from_quaternion(q3).matrix()
                * DiamondT::from_quaternion(q2).matrix()
                * DiamondT::from_quaternion(q1).matrix();
            let t = DiamondT::from_quaternion(q3 * q2 * q1).matrix();
            prop_assert!(tt.max_abs_diff(&t).to_f64() <= tol, "T product");
            // Inverse.
            let id = (q1.inverse() * q1).to_rotation();
            prop_assert!(mat_diff(&id, &Rotation3::IDENTITY) <= tol);
            prop_assert!(mat_diff(&q1.to_rotation().inverse(), &q1.inverse().to_rotation()) <= tol);
            // Rigid transforms compose like their 4×4 matrices.
            let ra = RigidTransform::new(q1, vec3::<T>([1.0, -2.0, 3.0]));
            let rb = RigidTransform::new(q2, vec3::<T>([-0.5, 4.0, 0.25]));
            let lhs = (rb * ra).to_matrix4();
            let rhs = rb.to_matrix4() * ra.to_matrix4();
            prop_assert!(lhs.max_abs_diff(&rhs).to_f64() <= eps::<T>(64.0));
            // `then` applies `self` first: ra.then(rb) = rb · ra.
            prop_assert!(ra.then(&rb).to_matrix4().max_abs_diff(&rhs).to_f64() <= eps::<T>(64.0), "then");
            // About a point c: T(c) · R · T(−c), which leaves c where it is.
            let c = vec3::<T>([2.0, -1.0, 0.5]);
            let shift = |v: Vec3<T>| RigidTransform::new(Quaternion::IDENTITY, v).to_matrix4();
            let want = shift(c) * RigidTransform::from_rotation(q1).to_matrix4() * shift(-c);
            let about = RigidTransform::rotation_about_point(q1, c);
            prop_assert!(about.to_matrix4().max_abs_diff(&want).to_f64() <= eps::<T>(64.0), "about a point");
            prop_assert!(vec_diff(about.transform_point(c), c) <= eps::<T>(32.0), "the centre moved");
            // Round trip: each rotation errs by ≤ 4 ε |d| (documented on
            // Quaternion::rotate), each sum by ½ ε of its size; with the
            // inverse's translation −Rᵀt that is ≈ ε (9|p| + 9.5|t|). An
            // absolute 64 ε does not scale with |p| and |t| and failed for
            // q1 ≈ (0.833, 0.522, 0.108, −0.086) (72 ε).
            let p = vec3::<T>([3.0, 1.0, -7.0]);
            let back = ra.inverse().transform_point(ra.transform_point(p));
            let size = p.norm().to_f64() + ra.translation.norm().to_f64();
            prop_assert!(vec_diff(back, p) <= eps::<T>(10.0) * size);
            Ok(())
        }
        both!(check(a, b, c));
    }

    #[test]
    fn rigid_round_trip_of_the_reported_rotation(b in quat_seed()) {
        let a = [0.833, 0.522, 0.108, -0.086];
        both!(check_round_trip(a, b));
    }

    #[test]
    fn gibbs_two_and_three_rotation_laws(a in quat_seed(), b in quat_seed(), c in quat_seed()) {
        fn check<T: Real>(a: [f64; 4], b: [f64; 4], c: [f64; 4]) -> Result<(), TestCaseError> {
            let (q1, q2, q3) = (quat::<T>(a), quat::<T>(b), quat::<T>(c));
            let (Ok(g1), Ok(g2), Ok(g3)) = (
                GibbsVector::try_from_quaternion(&q1),
                GibbsVector::try_from_quaternion(&q2),
                GibbsVector::try_from_quaternion(&q3),
            ) else {
                return Ok(());
            };
            let n = |g: &GibbsVector<T>| g.vector().norm().to_f64();
            let (r1, r2, r3) = (g1.vector(), g2.vector(), g3.vector());

            let m2 = q2.to_rotation() * q1.to_rotation();
            let den2 = (T::ONE - r2.dot(r1)).to_f64().abs();
            let scale2 = 1.0 + n(&g1) * n(&g2);
            let tol2 = eps::<T>(32.0) * (scale2 / den2).max(1.0);
            let got2 = g1.then(&g2).to_quaternion().to_rotation();
            prop_assert!(mat_diff(&got2, &m2) <= tol2, "two: {} > {tol2}", mat_diff(&got2, &m2));
            // Reversing the order flips only the cross product.
            let rev = g2.then(&g1);
            let m_rev = q1.to_rotation() * q2.to_rotation();
            prop_assert!(mat_diff(&rev.to_quaternion().to_rotation(), &m_rev) <= tol2);

            let m3 = q3.to_rotation() * m2;
            let den3 = (T::ONE - r1.dot(r2) - r2.dot(r3) - r3.dot(r1) - r3.dot(r2.cross(r1)))
                .to_f64()
                .abs();
            let scale3 = 1.0 + n(&g1) * n(&g2) + n(&g2) * n(&g3) + n(&g3) * n(&g1)
                + n(&g1) * n(&g2) * n(&g3);
            let tol3 = eps::<T>(32.0) * (scale3 / den3).max(1.0);
            let got3 = g1.then_pair(&g2, &g3).to_quaternion().to_rotation();
            prop_assert!(mat_diff(&got3, &m3) <= tol3, "three: {} > {tol3}", mat_diff(&got3, &m3));
            Ok(())
        }
        both!(check(a, b, c));
    }

    #[test]
    fn primitive_products_agree_with_matrices(angles in prop::array::uniform3(-7.0f64..7.0)) {
        fn check<T: Real>(angles: [f64; 3]) -> Result<(), TestCaseError> {
            let a = angles.map(T::from_f64);
            for seq in EulerSequence::ALL {
                let [x1, x2, x3] = seq.axes();
                let ext = EulerAngles::try_new(EulerAngleSpec::new(seq, EulerFrame::Extrinsic), a).unwrap();
                let int = EulerAngles::try_new(EulerAngleSpec::new(seq, EulerFrame::Intrinsic), a).unwrap();
                let m_ext = x3.rotation(a[2]) * x2.rotation(a[1]) * x1.rotation(a[0]);
                let m_int = x1.rotation(a[0]) * x2.rotation(a[1]) * x3.rotation(a[2]);
                let tol = eps::<T>(32.0);
                prop_assert!(mat_diff(&ext.to_rotation(), &m_ext) <= tol);
                prop_assert!(mat_diff(&ext.to_quaternion().to_rotation(), &m_ext) <= tol);
                prop_assert!(mat_diff(&int.to_rotation(), &m_int) <= tol);
                prop_assert!(mat_diff(&int.to_quaternion().to_rotation(), &m_int) <= tol);
            }
            Ok(())
        }
        both!(check(angles));
    }

    #[test]
    fn diamond_s_and_t_properties(a in quat_seed(), p in vec_seed(50.0), w in -3.0f64..3.0) {
        fn check<T: Real>(a: [f64; 4], p: [f64; 3], w: f64) -> Result<(), TestCaseError> {
            let q = quat::<T>(a);
            let s = DiamondS::from_quaternion(q).matrix();
            let t = DiamondT::from_quaternion(q).matrix();
            let r = q.to_rotation();
            let tol = eps::<T>(16.0);
            // S² = diag(R, 1).
            let want = RigidTransform::from_rotation(q).to_matrix4();
            prop_assert!((s * s).max_abs_diff(&want).to_f64() <= tol, "S^2");
            prop_assert!((s.determinant().to_f64() + 1.0).abs() <= tol, "det S = -1");
            prop_assert!((t.determinant().to_f64() - 1.0).abs() <= tol, "det T = +1");
            prop_assert!((s.transpose() * s).max_abs_diff(&Matrix4::IDENTITY).to_f64() <= tol);
            prop_assert!((t.transpose() * t).max_abs_diff(&Matrix4::IDENTITY).to_f64() <= tol);
            // S S (x, y, z, w) rotates (x, y, z) and keeps w, for any w.
            let (pv, wt) = (vec3::<T>(p), T::from_f64(w));
            let out = DiamondS::from_quaternion(q).apply_twice([pv.x, pv.y, pv.z, wt]);
            let want = r.rotate(pv);
            let tol_p = eps::<T>(32.0) * (pv.sum_abs().to_f64() + w.abs());
            prop_assert!(vec_diff(Vec3::new(out[0], out[1], out[2]), want) <= tol_p);
            prop_assert!((out[3] - wt).abs().to_f64() <= tol_p);
            Ok(())
        }
        both!(check(a, p, w));
    }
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
    // The triple product carrying it: r1 = 2Y, r2 = ½(1 − kε)X, r3 = Z have
    // no dot products, r3·(r2 × r1) = 1 − kε exactly, so the denominator is
    // kε and the scale 1 + |triple| about 2 (a scale without the triple's
    // term called k = 6 finite).
    let y2 = GibbsVector::try_new(Vec3::new(0.0f64, 2.0, 0.0)).unwrap();
    let z1 = GibbsVector::try_new(Vec3::new(0.0f64, 0.0, 1.0)).unwrap();
    match y2.then_pair(&b(6.0), &z1) {
        GibbsComposition::HalfTurn(axis) => {
            // The quaternions' product: the same half-turn.
            let q = z1.to_quaternion() * b(6.0).to_quaternion() * y2.to_quaternion();
            assert!(q.rho().abs() <= 8.0 * EPS, "{q:?}");
            let v = q.vector() / q.vector().norm();
            assert!(
                (axis - v).norm().min((axis + v).norm()) <= 1e-12,
                "{axis:?} {v:?}"
            );
        }
        g => panic!("6 ε with the triple product is below the threshold: {g:?}"),
    }
    assert!(matches!(
        y2.then_pair(&b(12.0), &z1),
        GibbsComposition::Finite(_)
    ));
}

#[test]
fn the_twist_exponential_is_the_matrix_exponential() {
    // At and near zero, either side of the closed form's switch to its
    // series at θ = 1/4, and at large angles; a pure translation is itself.
    // v mostly across the axis, so the [ω]×² term (the series' last
    // coefficients at θ just below 1/4) carries weight.
    let axis = [0.36, -0.48, 0.8];
    let v = [20.0, 15.0, 3.0];
    for theta in [
        0.0, 1e-8, 1e-3, 0.1, 0.2, 0.2499, 0.25, 0.2501, 0.5, 0.9, 0.99, 1.0, 2.5,
    ] {
        let w = axis.map(|a| a * theta);
        let got = RigidTransform::exp(vec3::<f64>(w), vec3::<f64>(v)).translation;
        let want = twist_exp_series(w, v);
        for k in 0..3 {
            assert!(
                (got[k] - want[k]).abs() < 16.0 * EPS * 26.0,
                "θ = {theta}: {got:?} against {want:?}"
            );
        }
    }
    let pure = RigidTransform::exp(Vec3::new(0.0, 0.0, 0.0), vec3::<f64>(v));
    assert_eq!(pure.translation, vec3::<f64>(v));
}

#[test]
fn the_twist_logarithm_inverts_the_matrix_exponential() {
    // The transform is built from the series (not from `RigidTransform::exp`),
    // so `log` is checked against an independent exponential: at and near
    // zero, on both sides of its switch to the series at θ = 1/4, and up to
    // just below π. The twist lies mostly across the axis and is long, so
    // the [ω]×² coefficient's last series terms show.
    let axis = [0.36, -0.48, 0.8];
    let v = [20.0, 15.0, 3.0];
    for theta in [
        0.0, 1e-8, 1e-3, 0.1, 0.2, 0.2499, 0.25, 0.2501, 0.5, 0.9, 1.0, 2.5, 3.1,
    ] {
        let w = axis.map(|a| a * theta);
        let x = RigidTransform::new(
            Quaternion::exp(vec3::<f64>(w)),
            vec3::<f64>(twist_exp_series(w, v)),
        );
        let (w2, v2) = x.log();
        for k in 0..3 {
            assert!(
                (w2[k] - w[k]).abs() < 1e-15 * 4.0,
                "θ = {theta}: ω {w2:?} against {w:?}"
            );
            assert!(
                (v2[k] - v[k]).abs() < 16.0 * EPS * 26.0,
                "θ = {theta}: v {v2:?} against {v:?}"
            );
        }
    }
}

/// `RigidTransform::powf` follows the screw motion: `t` times the twist,
/// exponentiated by the series (not by the closed form under test), and
/// `interpolate` is `a · (a⁻¹ b)^t`, from `a` at 0 to `b` at 1.
#[test]
fn rigid_powers_and_interpolation_follow_the_twist() {
    let check = |got: &RigidTransform<f64>, rot: Quaternion<f64>, tr: [f64; 3], what: &str| {
        assert!(got.rotation.angle_to(&rot) < 1e-13, "{what}: rotation");
        for k in 0..3 {
            assert!(
                (got.translation[k] - tr[k]).abs() < 1e-12,
                "{what}: {:?} against {tr:?}",
                got.translation
            );
        }
    };
    let x = RigidTransform::new(
        quat::<f64>([0.2, -0.5, 0.3, 0.7]),
        vec3::<f64>([3.0, -1.0, 4.0]),
    );
    let (w, v) = x.log();
    let (w, v) = ([w[0], w[1], w[2]], [v[0], v[1], v[2]]);
    for t in [-1.0, 0.0, 0.3, 1.0, 2.5] {
        let (wt, vt) = (w.map(|c| c * t), v.map(|c| c * t));
        check(
            &x.powf(t),
            Quaternion::exp(vec3::<f64>(wt)),
            twist_exp_series(wt, vt),
            &format!("x^{t}"),
        );
    }
    let a = RigidTransform::new(
        quat::<f64>([-0.1, 0.4, 0.8, 0.2]),
        vec3::<f64>([-2.0, 5.0, 1.0]),
    );
    let b = x;
    let (w, v) = (a.inverse() * b).log();
    let (w, v) = ([w[0], w[1], w[2]], [v[0], v[1], v[2]]);
    for t in [0.0, 0.25, 0.5, 1.0, 1.5] {
        let (wt, vt) = (w.map(|c| c * t), v.map(|c| c * t));
        let step = RigidTransform::new(
            Quaternion::exp(vec3::<f64>(wt)),
            vec3::<f64>(twist_exp_series(wt, vt)),
        );
        let want = a * step;
        check(
            &a.interpolate(&b, t),
            want.rotation,
            [
                want.translation[0],
                want.translation[1],
                want.translation[2],
            ],
            &format!("t = {t}"),
        );
    }
    check(
        &a.interpolate(&b, 0.0),
        a.rotation,
        [-2.0, 5.0, 1.0],
        "at 0",
    );
    check(
        &a.interpolate(&b, 1.0),
        b.rotation,
        [3.0, -1.0, 4.0],
        "at 1",
    );
}
