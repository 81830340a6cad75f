//! The plain linear algebra: Matrix3/Matrix4 products and NaN-aware
//! comparisons, Orthogonal3, Vec3 helpers and angle wrapping, against
//! element-wise references computed here.

mod common;
use common::*;
use rotcore::*;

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

/// The nearest rotation does not depend on the matrix's scale: s·M for s from 1e-150 to
/// 1e150 gives M's nearest rotation (the eigen-solver's stopping rule is relative to the
/// matrix's own size), here for a rotation perturbed by 1e-3 in every element.
#[test]
fn the_nearest_rotation_is_scale_free() {
    let r = Quaternion::try_from_unnormalized(0.3f64, -0.5, 0.7, 0.4)
        .unwrap()
        .to_rotation();
    let mut m = *r.matrix();
    for (k, e) in m.m.iter_mut().flatten().enumerate() {
        *e += 1e-3 * ((k as f64) * 0.7).sin();
    }
    let base = Rotation3::try_nearest(&m).unwrap();
    for s in [1e-150, 1e-20, 1e-8, 1e8, 1e20, 1e150] {
        let mut ms = m;
        for e in ms.m.iter_mut().flatten() {
            *e *= s;
        }
        let got = Rotation3::try_nearest(&ms).unwrap();
        let d = got.matrix().max_abs_diff(base.matrix());
        assert!(d < 1e-13, "scale {s}: {d:e}");
    }
}

/// A rotation whose diagonal is zero (the cyclic permutation x → y → z → x, 120° about
/// (1, 1, 1)): the 4×4 eigenproblem behind the nearest rotation then starts with a zero
/// diagonal, and must still be diagonalised; the nearest rotation of a rotation is itself.
#[test]
fn the_nearest_rotation_of_a_zero_diagonal_rotation_is_itself() {
    let m = Matrix3::from_rows([[0.0f64, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let got = Rotation3::try_nearest(&m).unwrap();
    assert!(got.matrix().max_abs_diff(&m) < 1e-15, "{got}");
}

/// Vec3's operators, each against its components written out (the compound
/// assignments against the operators they stand for, and `[i]` / `[i] =`
/// against x, y, z): `-=` had no test, so a `-=` that did nothing or added
/// passed every test.
#[test]
fn vec3_operators_are_componentwise() {
    fn check<T: Real>() {
        let mut g = testkit::SplitMix64(31);
        for _ in 0..200 {
            let mut draw = || T::from_f64(8.0 * g.unit() - 4.0);
            let a = Vec3::new(draw(), draw(), draw());
            let b = Vec3::new(draw(), draw(), draw());
            let k = T::from_f64(g.unit() + 0.5);
            let parts = |v: Vec3<T>| [v.x, v.y, v.z];
            let (pa, pb) = (parts(a), parts(b));
            let each = |f: &dyn Fn(T, T) -> T| core::array::from_fn::<T, 3, _>(|i| f(pa[i], pb[i]));
            assert_eq!(parts(a + b), each(&|x, y| x + y));
            assert_eq!(parts(a - b), each(&|x, y| x - y));
            assert_eq!(parts(-a), pa.map(|x| -x));
            assert_eq!(parts(a * k), pa.map(|x| x * k));
            assert_eq!(parts(a / k), pa.map(|x| x / k));
            let mut c = a;
            c += b;
            assert_eq!(parts(c), parts(a + b));
            let mut c = a;
            c -= b;
            assert_eq!(parts(c), parts(a - b));
            let mut c = a;
            for i in 0..3 {
                assert_eq!(c[i], pa[i]);
                c[i] = pb[i];
            }
            assert_eq!(parts(c), pb);
        }
    }
    check::<f32>();
    check::<f64>();
}
