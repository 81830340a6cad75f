//! `align_vectors` (Wahba's problem): exact recovery, optimality of noisy
//! fits (zero gradient, no better rotation nearby), the primary vector, the
//! sensitivity matrix against the finite-difference Hessian, and errors.

mod common;
use common::*;
use proptest::prelude::*;
use rotcore::*;

/// ½ Σ w ‖a − C b‖² over normalised directions.
fn cost(a: &[Vec3<f64>], b: &[Vec3<f64>], w: &[f64], c: &Quaternion<f64>) -> f64 {
    a.iter()
        .zip(b)
        .zip(w)
        .map(|((a, b), w)| {
            let (a, b) = (a.try_normalize().unwrap(), b.try_normalize().unwrap());
            0.5 * w * (a - c.rotate(b)).norm_squared()
        })
        .sum()
}

fn exact<T: Real>(c: [f64; 4], bs: Vec<[f64; 3]>) -> Result<(), TestCaseError> {
    let c = quat::<T>(c);
    let b: Vec<Vec3<T>> = bs.iter().map(|v| vec3::<T>(*v)).collect();
    if b.iter().any(|v| v.norm().to_f64() < 0.1) {
        return Ok(());
    }
    let a: Vec<Vec3<T>> = b.iter().map(|v| c.rotate(*v) * T::from_f64(2.5)).collect();
    let fit = align_vectors(&a, &b, None).unwrap();
    // Directions that span at least a plane determine the rotation.
    let n0 = b[0].cast::<f64>().try_normalize().unwrap();
    let spread = b
        .iter()
        .map(|v| v.cast::<f64>().try_normalize().unwrap().cross(n0).norm())
        .fold(0.0, f64::max);
    // The error grows as the directions close up (conditioning 1/spread²).
    if spread > 0.2 {
        let tol = eps::<T>(256.0) / (spread * spread);
        let err = fit.rotation.angle_between(&c).to_f64();
        prop_assert!(err < tol, "{err} > {tol} at spread {spread}");
        prop_assert!(fit.rssd.to_f64() < tol);
    }
    Ok(())
}

proptest! {
    #[test]
    fn exact_directions_are_recovered(c in quat_seed(), bs in prop::collection::vec(vec_seed(1.0), 2..8)) {
        both!(exact(c, bs.clone()));
    }

    #[test]
    fn noisy_fit_is_optimal(c in quat_seed(), bs in prop::collection::vec(vec_seed(1.0), 3..10), noise in prop::collection::vec(vec_seed(0.2), 10), ws in prop::collection::vec(0.1f64..3.0, 10)) {
        let c = quat::<f64>(c);
        let b: Vec<Vec3<f64>> = bs.iter().map(|v| Vec3::from_array(*v)).collect();
        if b.iter().any(|v| v.norm() < 0.1) { return Ok(()); }
        let a: Vec<Vec3<f64>> = b.iter().zip(&noise).map(|(v, n)| c.rotate(*v).try_normalize().unwrap() + Vec3::from_array(*n)).collect();
        if a.iter().any(|v| v.norm() < 0.1) { return Ok(()); }
        let w = &ws[..b.len()];
        let fit = align_vectors(&a, &b, Some(w)).unwrap();
        let c0 = cost(&a, &b, w, &fit.rotation);
        prop_assert!((fit.rssd.powi(2) - 2.0 * c0).abs() < 1e-12);
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            for s in [1e-4, -1e-4, 0.05, -0.05] {
                let other = Quaternion::exp(axis * s) * fit.rotation;
                prop_assert!(cost(&a, &b, w, &other) >= c0 - 1e-15);
            }
        }
        // Sensitivity = mean(w) · H⁻¹ with H the Hessian of the cost in a
        // rotation vector δ of frame A (C → exp(δ) C), by finite differences.
        let Some(sens) = fit.sensitivity else { return Ok(()); };
        let h = 1e-4;
        let f = |d: Vec3<f64>| cost(&a, &b, w, &(Quaternion::exp(d) * fit.rotation));
        let mut hess = Matrix3::IDENTITY;
        for i in 0..3 {
            for j in 0..3 {
                let (ei, ej) = (Vec3::unit(i) * h, Vec3::unit(j) * h);
                hess.m[i][j] = (f(ei + ej) - f(ei - ej) - f(ej - ei) + f(-ei - ej)) / (4.0 * h * h);
            }
        }
        let mean_w = w.iter().sum::<f64>() / w.len() as f64;
        let prod = sens.mul_mat(&hess).scale(1.0 / mean_w);
        prop_assert!(prod.max_abs_diff(&Matrix3::IDENTITY) < 1e-5, "{prod:?}");
    }

    #[test]
    fn primary_vector_is_exact(c in quat_seed(), bs in prop::collection::vec(vec_seed(1.0), 1..6), noise in prop::collection::vec(vec_seed(0.3), 6)) {
        let c = quat::<f64>(c);
        let b: Vec<Vec3<f64>> = bs.iter().map(|v| Vec3::from_array(*v)).collect();
        if b.iter().any(|v| v.norm() < 0.1) { return Ok(()); }
        let a: Vec<Vec3<f64>> = b.iter().zip(&noise).map(|(v, n)| c.rotate(*v) + Vec3::from_array(*n)).collect();
        if a.iter().any(|v| v.norm() < 0.1) { return Ok(()); }
        let mut w = vec![1.0; b.len()];
        w[0] = f64::INFINITY;
        let fit = align_vectors(&a, &b, Some(&w)).unwrap();
        let (a0, b0) = (a[0].try_normalize().unwrap(), b[0].try_normalize().unwrap());
        prop_assert!((fit.rotation.rotate(b0) - a0).max_abs() < 1e-14);
        prop_assert!(fit.sensitivity.is_none());
        // Among rotations keeping the primary pair, it is best for the rest.
        let rest = |q: &Quaternion<f64>| cost(&a[1..], &b[1..], &w[1..], q);
        let c0 = rest(&fit.rotation);
        for s in [1e-3, -1e-3, 0.1, -0.1] {
            let other = Quaternion::exp(a0 * s) * fit.rotation;
            prop_assert!(rest(&other) >= c0 - 1e-14);
        }
    }
}

#[test]
fn one_pair_and_antiparallel_pairs() {
    let fit = align_vectors(&[Vec3::Y], &[Vec3::X], Some(&[f64::INFINITY])).unwrap();
    assert!((fit.rotation.rotate(Vec3::X) - Vec3::Y).max_abs() < 1e-15);
    assert!((fit.rotation.magnitude() - core::f64::consts::FRAC_PI_2).abs() < 1e-15);
    let fit = align_vectors(&[-Vec3::X], &[Vec3::X], Some(&[f64::INFINITY])).unwrap();
    assert!((fit.rotation.rotate(Vec3::X) + Vec3::X).max_abs() < 1e-15);
    // A single pair without a primary weight: aligned, but not determined.
    let fit = align_vectors::<f64>(&[Vec3::Y], &[Vec3::X], None).unwrap();
    assert!((fit.rotation.rotate(Vec3::X) - Vec3::Y).max_abs() < 1e-12);
    assert!(fit.sensitivity.is_none());
}

#[test]
fn align_errors() {
    let v = [Vec3::X, Vec3::Y];
    assert_eq!(align_vectors::<f64>(&[], &[], None), Err(AlignError::Empty));
    assert!(matches!(
        align_vectors(&v, &v[..1], None),
        Err(AlignError::LengthMismatch { .. })
    ));
    assert!(matches!(
        align_vectors(&v, &v, Some(&[1.0])),
        Err(AlignError::LengthMismatch { .. })
    ));
    assert_eq!(
        align_vectors(&[Vec3::X, Vec3::ZERO], &v, None),
        Err(AlignError::BadVector { index: 1 })
    );
    assert_eq!(
        align_vectors(&v, &v, Some(&[1.0, -1.0])),
        Err(AlignError::BadWeight { index: 1 })
    );
    assert_eq!(
        align_vectors(&v, &v, Some(&[0.0, 0.0])),
        Err(AlignError::BadWeight { index: 2 })
    );
    assert_eq!(
        align_vectors(&v, &v, Some(&[f64::INFINITY, f64::INFINITY])),
        Err(AlignError::SeveralPrimary)
    );
    assert_eq!(
        align_vectors(&[Vec3::new(f64::NAN, 0.0, 0.0)], &[Vec3::X], None),
        Err(AlignError::BadVector { index: 0 })
    );
}

#[test]
fn align_errors_say_what_is_wrong() {
    let text = |e: AlignError| e.to_string();
    assert_eq!(text(AlignError::Empty), "no vector pairs to align");
    assert_eq!(
        text(AlignError::LengthMismatch {
            a: 3,
            b: 2,
            weights: 1
        }),
        "3 vectors a, 2 vectors b and 1 weights"
    );
    assert_eq!(
        text(AlignError::BadVector { index: 5 }),
        "vector pair 5 has a zero or non-finite vector"
    );
    assert_eq!(
        text(AlignError::BadWeight { index: 2 }),
        "weight 2 is not usable (weights must be non-negative, not all zero; one may be infinite)"
    );
    assert_eq!(
        text(AlignError::SeveralPrimary),
        "at most one weight may be infinite (the primary vector)"
    );
}

/// `mean(w) · H⁻¹` with `H = Σ wᵢ (I − âᵢ âᵢᵀ)`, the Hessian of the cost at an
/// exact fit, written out here (independently of the solver's `tr(S) I − sym(S)`).
fn exact_fit_hessian(a: &[Vec3<f64>], w: &[f64]) -> Matrix3<f64> {
    let mut h = Matrix3::from_rows([[0.0; 3]; 3]);
    for (a, w) in a.iter().zip(w) {
        let u = a.try_normalize().unwrap().to_array();
        for i in 0..3 {
            for j in 0..3 {
                h.m[i][j] += w * (f64::from(u8::from(i == j)) - u[i] * u[j]);
            }
        }
    }
    h
}

/// The sensitivity matrix is `mean(w) · H⁻¹`, and H and `mean(w)` scale
/// alike with the weights, so scaling every weight changes neither the
/// matrix nor whether it exists: directions that span space have one at any
/// scale, directions within 1e-8 rad of one line have none at any scale.
#[test]
fn sensitivity_is_unchanged_by_the_scale_of_the_weights() {
    let c = Quaternion::exp(Vec3::new(0.3, -0.2, 0.5));
    let spread = |e: f64| {
        let b = [
            Vec3::Z,
            Vec3::new(e, 0.0, 1.0),
            Vec3::new(0.0, e, 1.0),
            Vec3::new(-e, -e, 1.0),
        ];
        let a: Vec<Vec3<f64>> = b.iter().map(|v| c.rotate(*v)).collect();
        (a, b)
    };
    let w = [1.0, 2.0, 0.5, 1.5];
    let mean_w = w.iter().sum::<f64>() / 4.0;
    for e in [1.0, 1e-3] {
        let (a, b) = spread(e);
        let h = exact_fit_hessian(&a, &w);
        let base = align_vectors(&a, &b, Some(&w)).unwrap().sensitivity;
        let base = base.unwrap_or_else(|| panic!("spread {e}: directions span space"));
        let prod = base.mul_mat(&h).scale(1.0 / mean_w);
        // H's condition number grows as 1/e².
        let tol = 1e-12 / (e * e);
        assert!(
            prod.max_abs_diff(&Matrix3::IDENTITY) < tol,
            "spread {e}: {prod:?}"
        );
        for k in [1e-9, 1e-3, 1e3, 1e9] {
            let wk = w.map(|w| w * k);
            let s = align_vectors(&a, &b, Some(&wk)).unwrap().sensitivity;
            let s = s.unwrap_or_else(|| panic!("spread {e}, weights × {k}: none"));
            let scale = base.m.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(s.max_abs_diff(&base) < tol * scale, "spread {e}, × {k}");
        }
    }
    let (a, b) = spread(1e-8);
    for k in [1e-9, 1.0, 1e9] {
        let wk = w.map(|w| w * k);
        let s = align_vectors(&a, &b, Some(&wk)).unwrap().sensitivity;
        assert!(s.is_none(), "a line's directions, weights × {k}: {s:?}");
    }
}

/// With the primary pair fixed, the turn about it is exact where one of its
/// two sums vanishes exactly: a quarter turn (Σ cos = 0) and a half turn
/// (Σ sin = 0, Σ cos < 0) about the primary direction.
#[test]
fn primary_vector_with_exact_quarter_and_half_turns() {
    let w = [f64::INFINITY, 1.0];
    for (b1, a1, angle) in [
        (Vec3::X, Vec3::Y, core::f64::consts::FRAC_PI_2),
        (Vec3::X, -Vec3::Y, -core::f64::consts::FRAC_PI_2),
        (Vec3::X, -Vec3::X, core::f64::consts::PI),
        (Vec3::X, Vec3::X, 0.0),
    ] {
        let fit = align_vectors(&[Vec3::Z, a1], &[Vec3::Z, b1], Some(&w)).unwrap();
        let want = Quaternion::from_axis_angle_unchecked(Vec3::Z, angle);
        assert!(
            (fit.rotation.rotate(b1) - a1).max_abs() < 1e-15,
            "{b1:?} → {a1:?}"
        );
        let diff = fit.rotation.to_matrix().max_abs_diff(&want.to_matrix());
        assert!(diff < 1e-15, "{angle}: {:?}", fit.rotation);
        assert!(fit.rssd < 1e-15);
    }
}
