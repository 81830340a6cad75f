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
