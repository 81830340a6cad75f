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
            let min = p.pqrs().iter().fold(2.0f64, |m, x| m.min(x.to_f64().abs()));
            (p.to_quaternion(), p.to_rotation(), 1.0 / min.max(1e-300))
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
