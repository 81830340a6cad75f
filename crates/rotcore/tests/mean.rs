//! Means of rotations against independent references: the chordal mean
//! against nalgebra's symmetric eigen-solver of `M = Σ wᵢ qᵢ qᵢᵀ` (f64) and
//! against the cost `Σ wᵢ ‖R − Rᵢ‖²_F` summed from the matrices; the
//! eigenvalue gap against nalgebra's eigenvalues; ties at the `√ε`
//! threshold; the streaming accumulator against the batch function; the
//! geodesic mean against its first-order condition `Σ wᵢ log(R̄⁻¹ Rᵢ) = 0`
//! and, about one axis, the weighted mean angle.

mod common;
use common::*;
use proptest::prelude::*;
use rotcore::*;
use testkit::nalgebra::{Matrix4, SymmetricEigen};

/// `(eigenvector of the largest eigenvalue, (λ₁ − λ₂) / Σ w)` of
/// `Σ wᵢ qᵢ qᵢᵀ` by nalgebra, in f64.
fn reference_mean(qs: &[Quaternion<f64>], w: &[f64]) -> (Quaternion<f64>, f64) {
    let mut m = Matrix4::<f64>::zeros();
    for (q, w) in qs.iter().zip(w) {
        let a = q.to_array();
        for i in 0..4 {
            for j in 0..4 {
                m[(i, j)] += w * a[i] * a[j];
            }
        }
    }
    let e = SymmetricEigen::new(m);
    let mut order = [0usize, 1, 2, 3];
    order.sort_by(|&i, &j| e.eigenvalues[j].total_cmp(&e.eigenvalues[i]));
    let v = e.eigenvectors.column(order[0]);
    let q = Quaternion::try_from_unnormalized(v[0], v[1], v[2], v[3]).unwrap();
    let total: f64 = w.iter().sum();
    (
        q,
        (e.eigenvalues[order[0]] - e.eigenvalues[order[1]]) / total,
    )
}

/// `Σ wᵢ ‖R − Rᵢ‖²_F` from the rotation matrices.
fn chordal_cost(r: &Quaternion<f64>, qs: &[Quaternion<f64>], w: &[f64]) -> f64 {
    let m = r.to_matrix();
    qs.iter()
        .zip(w)
        .map(|(q, w)| {
            let d = m - q.to_matrix();
            w * d.to_row_major().iter().map(|x| x * x).sum::<f64>()
        })
        .sum()
}

/// Rotations scattered around `g` by rotation vectors `spread · sᵢ`,
/// each given with a random quaternion sign.
fn scatter(g: [f64; 4], seeds: &[[f64; 3]], spread: f64) -> Vec<Quaternion<f64>> {
    let g = quat::<f64>(g);
    seeds
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let q = g * Quaternion::exp(Vec3::from_array(*s) * spread);
            if i % 3 == 1 {
                let a = q.to_array().map(|x| -x);
                Quaternion::try_from_array(a).unwrap()
            } else {
                q
            }
        })
        .collect()
}

fn check_chordal<T: Real>(qs: &[Quaternion<f64>], w: &[f64]) -> Result<(), TestCaseError> {
    let (want, gap) = reference_mean(qs, w);
    let q: Vec<Quaternion<T>> = qs.iter().map(Quaternion::cast::<T>).collect();
    let wt: Vec<T> = w.iter().map(|x| T::from_f64(*x)).collect();
    let m = chordal_mean(&q, Some(&wt)).unwrap();
    let tol = eps::<T>(1024.0) / gap;
    let got = m.rotation.cast::<f64>();
    prop_assert!(
        got.angle_between(&want) <= tol,
        "{} vs nalgebra: {}",
        T::NAME,
        got.angle_between(&want)
    );
    prop_assert!(got.rho() >= 0.0, "not canonical: {got:?}");
    prop_assert!(
        (m.gap.to_f64() - gap).abs() <= eps::<T>(64.0),
        "gap {} vs {gap}",
        m.gap.to_f64()
    );
    prop_assert_eq!(m.iterations, 0);
    // The cost from the matrices: no rotation nearby is better.
    let c0 = chordal_cost(&got, qs, w);
    for axis in [Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(0.6, 0.0, 0.8)] {
        for s in [1e-3, -1e-3, 0.3, -0.3] {
            let nudged = got * Quaternion::exp(axis * s);
            prop_assert!(chordal_cost(&nudged, qs, w) >= c0 * (1.0 - eps::<T>(64.0)));
        }
    }
    Ok(())
}

proptest! {
    #[test]
    fn chordal_mean_is_the_dominant_eigenvector(
        seeds in prop::collection::vec(vec_seed(1.0), 1..10),
        weights in prop::collection::vec(0.1f64..3.0, 10),
        g in quat_seed(),
        spread in 0.0f64..1.2,
    ) {
        let qs = scatter(g, &seeds, spread);
        let w = &weights[..qs.len()];
        prop_assume!(reference_mean(&qs, w).1 > 1e-3);
        check_chordal::<f64>(&qs, w)?;
        check_chordal::<f32>(&qs, w)?;
    }

    /// Adding one at a time is the batch mean (the same sums, to the bit);
    /// a refused weight leaves the accumulator as it was.
    #[test]
    fn streaming_is_batch(seeds in prop::collection::vec(vec_seed(1.0), 1..10), g in quat_seed(), spread in 0.0f64..1.0) {
        let qs = scatter(g, &seeds, spread);
        let w: Vec<f64> = (0..qs.len()).map(|i| 1.0 + (i % 4) as f64).collect();
        let mut acc = ChordalMean::new();
        let mut default = ChordalMean::<f64>::default();
        for (i, (q, wi)) in qs.iter().zip(&w).enumerate() {
            acc.add(q, *wi).unwrap();
            default.add(q, *wi).unwrap();
            prop_assert_eq!(acc.add(q, -1.0), Err(MeanError::BadWeight { index: i + 1, value: -1.0 }));
        }
        let batch = chordal_mean(&qs, Some(&w));
        prop_assert_eq!(acc.finish(), batch);
        prop_assert_eq!(default.finish(), batch);
        // Unit weights are the default.
        let ones = vec![1.0; qs.len()];
        prop_assert_eq!(chordal_mean(&qs, None), chordal_mean(&qs, Some(&ones)));
        // An integer weight counts as that many copies.
        let mut copies = Vec::new();
        for (q, wi) in qs.iter().zip(&w) {
            copies.extend(std::iter::repeat_n(*q, *wi as usize));
        }
        let (a, b) = (batch.unwrap(), chordal_mean(&copies, None).unwrap());
        prop_assert!(a.rotation.angle_between(&b.rotation) < 1e-13);
        prop_assert!((a.gap - b.gap).abs() < 1e-13);
    }

    /// The geodesic mean: `Σ wᵢ log(R̄⁻¹ Rᵢ) = 0`, no nearby rotation has a
    /// smaller `Σ wᵢ θᵢ²`, the chordal mean's gap, at least one step.
    #[test]
    fn geodesic_mean_first_order_condition(seeds in prop::collection::vec(vec_seed(1.0), 2..10), g in quat_seed(), spread in 0.05f64..1.0) {
        let qs = scatter(g, &seeds, spread);
        let w: Vec<f64> = (0..qs.len()).map(|i| 0.5 + (i % 3) as f64).collect();
        let chordal = chordal_mean(&qs, Some(&w)).unwrap();
        let k = geodesic_mean(&qs, Some(&w), 1e-13, 100).unwrap();
        prop_assert!(k.iterations >= 1);
        prop_assert_eq!(k.gap, chordal.gap);
        prop_assert!(k.rotation.rho() >= 0.0);
        let grad = qs.iter().zip(&w).fold(Vec3::ZERO, |s, (q, wi)| s + (k.rotation.inverse() * *q).log() * *wi);
        prop_assert!(grad.norm() < 1e-11, "gradient {grad:?}");
        let cost = |r: &Quaternion<f64>| -> f64 {
            qs.iter().zip(&w).map(|(q, wi)| wi * r.angle_between(q).powi(2)).sum()
        };
        let c0 = cost(&k.rotation);
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            for s in [1e-3, -1e-3] {
                prop_assert!(cost(&(k.rotation * Quaternion::exp(axis * s))) >= c0);
            }
        }
    }

    /// About one axis, angles within ±1.4 rad: the geodesic mean is the
    /// weighted mean angle, the chordal mean the angle `atan2(Σ wᵢ sin aᵢ,
    /// Σ wᵢ cos aᵢ)` (the half angle β maximising `Σ wᵢ cos²(β − aᵢ/2)`).
    #[test]
    fn means_about_one_axis(angles in prop::collection::vec(-1.4f64..1.4, 1..8), weights in prop::collection::vec(0.1f64..2.0, 8), axis in vec_seed(1.0)) {
        let Some(n) = Vec3::from_array(axis).try_normalize() else { return Ok(()) };
        let w = &weights[..angles.len()];
        let qs: Vec<_> = angles.iter().map(|a| Quaternion::exp(n * *a)).collect();
        let total: f64 = w.iter().sum();
        let mean: f64 = angles.iter().zip(w).map(|(a, w)| a * w).sum::<f64>() / total;
        let k = geodesic_mean(&qs, Some(w), 1e-14, 100).unwrap();
        prop_assert!(k.rotation.angle_between(&Quaternion::exp(n * mean)) < 1e-12);
        let (s, c) = angles.iter().zip(w).fold((0.0, 0.0), |(s, c), (a, w)| (s + w * a.sin(), c + w * a.cos()));
        let chordal = s.atan2(c);
        let m = chordal_mean(&qs, Some(w)).unwrap();
        prop_assert!(m.rotation.angle_between(&Quaternion::exp(n * chordal)) < 1e-12);
    }
}

/// The tie threshold: the identity with weight 1 + δ and a half-turn with
/// weight 1 have `M = diag` with eigenvalues 1 + δ and 1, a gap of
/// δ/(2 + δ). Above `√ε` (≈ 1.5e-8) the mean is the identity with that gap;
/// below, `Ambiguous` with it.
#[test]
fn ties_are_reported_at_the_threshold() {
    let half = Quaternion::exp(Vec3::new(0.0, std::f64::consts::PI, 0.0));
    let q = [Quaternion::IDENTITY, half];
    for (delta, ambiguous) in [
        (1e-7, false),
        (4e-8, false),
        (2e-8, true),
        (1e-8, true),
        (0.0, true),
    ] {
        let gap = delta / (2.0 + delta);
        match chordal_mean(&q, Some(&[1.0 + delta, 1.0])) {
            Ok(m) => {
                assert!(!ambiguous, "δ = {delta}: a mean with gap {}", m.gap);
                assert!(
                    (m.gap - gap).abs() < 1e-15,
                    "δ = {delta}: gap {} vs {gap}",
                    m.gap
                );
                assert!(m.rotation.magnitude() < 1e-12);
            }
            Err(MeanError::Ambiguous { gap: g }) => {
                assert!(ambiguous, "δ = {delta}: ambiguous with gap {g}");
                assert!((g - gap).abs() < 1e-15, "δ = {delta}: gap {g} vs {gap}");
            }
            Err(e) => panic!("δ = {delta}: {e}"),
        }
        // Swapping the weights makes the half-turn the mean.
        if !ambiguous {
            let m = chordal_mean(&q, Some(&[1.0, 1.0 + delta])).unwrap();
            assert!(m.rotation.angle_between(&half) < 1e-12);
        }
    }
    // The geodesic mean reports the chordal one's tie.
    assert!(matches!(
        geodesic_mean(&q, None, 1e-12, 10),
        Err(MeanError::Ambiguous { gap }) if gap < 1e-15
    ));
}

#[test]
fn geodesic_mean_stops_at_the_iteration_limit() {
    let q = [0.1, 0.5, 1.2].map(|a| Quaternion::exp(Vec3::new(a, 0.0, 0.3)));
    assert_eq!(
        geodesic_mean(&q, None, 1e-12, 0),
        Err(MeanError::NoConvergence {
            iterations: 0,
            step: 0.0
        })
    );
    match geodesic_mean(&q, None, 0.0, 1) {
        Err(MeanError::NoConvergence {
            iterations: 1,
            step,
        }) => {
            // The first step moves the chordal mean towards the Karcher one.
            let c = chordal_mean(&q, None).unwrap().rotation;
            let k = geodesic_mean(&q, None, 1e-15, 100).unwrap().rotation;
            let d = c.angle_between(&k);
            assert!(
                step > 0.5 * d && step < 2.0 * d,
                "first step {step}, distance {d}"
            );
        }
        other => panic!("{other:?}"),
    }
    // Converged with room to spare: a step count within the limit.
    let k = geodesic_mean(&q, None, 1e-12, 100).unwrap();
    assert!((1..100).contains(&k.iterations));
    let again = geodesic_mean(&q, None, 1e-12, k.iterations).unwrap();
    assert_eq!(again, k);
    assert!(geodesic_mean(&q, None, 1e-12, k.iterations - 1).is_err());
}

#[test]
fn mean_error_messages() {
    let cases = [
        (MeanError::Empty, "no rotations"),
        (
            MeanError::LengthMismatch {
                rotations: 3,
                weights: 2,
            },
            "3 rotations but 2 weights",
        ),
        (
            MeanError::BadWeight {
                index: 4,
                value: -2.0,
            },
            "weight 4 is -2",
        ),
        (MeanError::Ambiguous { gap: 1e-9 }, "eigenvalue gap 1e-9"),
        (
            MeanError::NoConvergence {
                iterations: 7,
                step: 0.5,
            },
            "after 7 steps (last step 5e-1 rad)",
        ),
    ];
    for (e, text) in cases {
        let s = e.to_string();
        assert!(s.contains(text), "{s:?} lacks {text:?}");
    }
    let q = [Quaternion::<f64>::IDENTITY; 3];
    assert_eq!(
        chordal_mean(&q, Some(&[1.0, 2.0])),
        Err(MeanError::LengthMismatch {
            rotations: 3,
            weights: 2
        })
    );
    assert_eq!(
        geodesic_mean(&q, Some(&[1.0, f64::INFINITY, 1.0]), 1e-12, 5),
        Err(MeanError::BadWeight {
            index: 1,
            value: f64::INFINITY
        })
    );
    assert_eq!(ChordalMean::<f64>::new().finish(), Err(MeanError::Empty));
    // Weights that are all zero but counted: still empty.
    let mut acc = ChordalMean::new();
    acc.add(&Quaternion::<f64>::IDENTITY, 0.0).unwrap();
    assert_eq!(acc.finish(), Err(MeanError::Empty));
    // A zero weight among others leaves its rotation out.
    let far = Quaternion::exp(Vec3::new(2.0, 0.0, 0.0));
    let m = chordal_mean(&[Quaternion::IDENTITY, far], Some(&[1.0, 0.0])).unwrap();
    assert_eq!(m.gap, 1.0);
    assert!(m.rotation.magnitude() < 1e-15);
}
