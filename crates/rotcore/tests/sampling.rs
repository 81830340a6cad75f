//! Random rotations, distances, powers, slerp and means, in f32 and f64.
//!
//! Tolerances (written as multiples of the machine epsilon ε of the type
//! under test): angles and distances 64 ε (they pass through a product of
//! two quaternions and an `atan2`); powers, slerp and means 256 ε (a
//! logarithm, an exponential and up to three products). The statistical
//! tests use 10⁵ samples from a fixed-seed generator and the
//! Kolmogorov–Smirnov critical value at α = 10⁻³, 1.95/√n.

mod common;
use common::*;
use proptest::prelude::*;
use rotcore::*;
use std::f64::consts::PI;

use testkit::SplitMix64 as SplitMix;

/// Kolmogorov–Smirnov statistic of `x` against the continuous CDF `cdf`.
fn ks(mut x: Vec<f64>, cdf: impl Fn(f64) -> f64) -> f64 {
    x.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = x.len() as f64;
    x.iter()
        .enumerate()
        .map(|(i, &v)| {
            let f = cdf(v);
            (f - i as f64 / n).abs().max(((i + 1) as f64 / n - f).abs())
        })
        .fold(0.0, f64::max)
}

const N: usize = 100_000;

fn ks_critical() -> f64 {
    1.95 / (N as f64).sqrt()
}

/// CDF of the rotation angle of a uniform rotation: density (1 − cos θ)/π.
fn angle_cdf(t: f64) -> f64 {
    (t - t.sin()) / PI
}

fn uniformity<T: Real>() {
    let mut g = SplitMix(0x5EED);
    let mut src = || T::from_f64(g.next_f64());
    let qs: Vec<Quaternion<T>> = (0..N).map(|_| Quaternion::random(&mut src)).collect();
    let angles: Vec<f64> = qs.iter().map(|q| q.magnitude().to_f64()).collect();
    let d = ks(angles, angle_cdf);
    assert!(d < ks_critical(), "{}: angle KS {d}", T::NAME);
    // Axis uniform on S²: z uniform on [−1, 1], azimuth uniform on (−π, π].
    let axes: Vec<Vec3<f64>> = qs
        .iter()
        .map(|q| q.vector().cast::<f64>().try_normalize().unwrap())
        .collect();
    let d = ks(axes.iter().map(|a| a.z).collect(), |z| (z + 1.0) / 2.0);
    assert!(d < ks_critical(), "{}: axis z KS {d}", T::NAME);
    let d = ks(axes.iter().map(|a| a.y.atan2(a.x)).collect(), |p| {
        (p + PI) / (2.0 * PI)
    });
    assert!(d < ks_critical(), "{}: axis azimuth KS {d}", T::NAME);
    // A rotated fixed vector is uniform on S² too.
    let d = ks(
        qs.iter()
            .map(|q| q.rotate(Vec3::X).cast::<f64>().y)
            .collect(),
        |z| (z + 1.0) / 2.0,
    );
    assert!(d < ks_critical(), "{}: image of X KS {d}", T::NAME);
}

#[test]
fn random_rotations_are_uniform_ks() {
    uniformity::<f32>();
    uniformity::<f64>();
}

#[test]
fn uniform_euler_angles_are_not_uniform_rotations() {
    // The check above has the power to see the classic bias.
    let mut g = SplitMix(7);
    let spec = EulerAngleSpec::new(EulerSequence::ZYZ, EulerFrame::Extrinsic);
    let angles: Vec<f64> = (0..N)
        .map(|_| {
            let a = [g.next_f64(), g.next_f64(), g.next_f64()].map(|u| (u * 2.0 - 1.0) * PI);
            let e = EulerAngles::try_new(spec, [a[0], a[1] / 2.0 + PI / 2.0, a[2]]).unwrap();
            e.magnitude()
        })
        .collect();
    let d = ks(angles, angle_cdf);
    assert!(
        d > 10.0 * ks_critical(),
        "Euler sampling KS {d} should be large"
    );
}

#[test]
fn random_from_a_sloppy_source_is_unit() {
    let mut k = -3.7_f64;
    let mut src = || {
        k += 1.3;
        k
    };
    for _ in 0..20 {
        let q = Quaternion::random(&mut src);
        let n: f64 = q.to_array().iter().map(|x| x * x).sum();
        assert!((n - 1.0).abs() < 1e-15);
    }
    let q = Quaternion::from_uniforms(f64::NAN, f64::INFINITY, 1.0);
    assert!(q.to_array().iter().all(|x| x.is_finite()));
}

fn metric<T: Real>(
    a: [f64; 4],
    b: [f64; 4],
    c: [f64; 4],
    g: [f64; 4],
) -> Result<(), TestCaseError> {
    let (a, b, c, g) = (quat::<T>(a), quat::<T>(b), quat::<T>(c), quat::<T>(g));
    let tol = eps::<T>(64.0);
    let dab = a.angle_between(&b).to_f64();
    prop_assert_eq!(dab, b.angle_between(&a).to_f64());
    prop_assert!(a.angle_between(&a).to_f64() <= tol);
    prop_assert!((0.0..=PI).contains(&dab));
    let (dbc, dac) = (b.angle_between(&c).to_f64(), a.angle_between(&c).to_f64());
    prop_assert!(dac <= dab + dbc + tol, "triangle {dac} > {dab} + {dbc}");
    // Invariance under left and right multiplication.
    let l = (g * a).angle_between(&(g * b)).to_f64();
    let r = (a * g).angle_between(&(b * g)).to_f64();
    prop_assert!(
        (l - dab).abs() <= tol && (r - dab).abs() <= tol,
        "{l} {r} {dab}"
    );
    // Against the f64 reference: angle of b a⁻¹ from its matrix trace.
    let (a64, b64) = (a.cast::<f64>(), b.cast::<f64>());
    let rel = (b64 * a64.inverse()).to_rotation();
    let reference = 2.0 * (rel.to_quaternion().vector().norm()).atan2(rel.to_quaternion().rho());
    prop_assert!((dab - reference).abs() <= tol, "{dab} vs {reference}");
    // Chordal distances agree with the matrices and with the angle.
    let fro = {
        let (ma, mb) = (a64.to_matrix(), b64.to_matrix());
        let mut s = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                s += (ma.m[i][j] - mb.m[i][j]).powi(2);
            }
        }
        s.sqrt()
    };
    prop_assert!((a.chordal_distance_to(&b).to_f64() - fro).abs() <= tol * 4.0);
    prop_assert!(
        (quaternion_distance(&a, &b).to_f64() - 2.0 * (reference / 4.0).sin()).abs() <= tol
    );
    prop_assert!(a.approx_eq_angle(&b, T::from_f64(dab + tol)));
    prop_assert!(dab <= tol || !a.approx_eq_angle(&b, T::from_f64(dab * 0.5)));
    // The same rotation in another form compares equal.
    let aa: AxisAngle<T> = a.convert().unwrap();
    prop_assert!(aa.approx_eq_angle(&a, T::from_f64(tol)));
    prop_assert!((aa.magnitude().to_f64() - a.magnitude().to_f64()).abs() <= tol);
    Ok(())
}

/// Small angles: the distance keeps its relative accuracy (an acos would not).
fn tiny_and_half_turn<T: Real>(axis: [f64; 3], k: usize) -> Result<(), TestCaseError> {
    let Some(n) = Vec3::from_array(axis).try_normalize() else {
        return Ok(());
    };
    let n = n.cast::<T>();
    let theta = [1e-3, 1e-5, 3e-4, 1.0][k];
    let a = Quaternion::exp(n * T::from_f64(0.7));
    let b = a * Quaternion::exp(n * T::from_f64(theta));
    let d = a.angle_between(&b).to_f64();
    let actual = b.cast::<f64>().angle_between(&a.cast::<f64>());
    prop_assert!(
        (d - actual).abs() <= 8.0 * T::EPSILON.to_f64() * (1.0 + actual),
        "{d} vs {actual}"
    );
    // Near a half-turn apart.
    let c = a * Quaternion::exp(n * T::from_f64(PI - theta));
    let d = a.angle_between(&c).to_f64();
    let actual = c.cast::<f64>().angle_between(&a.cast::<f64>());
    prop_assert!((d - actual).abs() <= eps::<T>(16.0), "{d} vs {actual}");
    prop_assert!(d <= PI);
    Ok(())
}

fn powers<T: Real>(q: [f64; 4], a: f64, b: f64, n: i32) -> Result<(), TestCaseError> {
    let q = quat::<T>(q);
    let tol = eps::<T>(256.0);
    let (ta, tb) = (T::from_f64(a), T::from_f64(b));
    let lhs = q.powf(ta) * q.powf(tb);
    let rhs = q.powf(ta + tb);
    prop_assert!(lhs.angle_between(&rhs).to_f64() <= tol * (1.0 + a.abs() + b.abs()));
    prop_assert!(q.powf(T::ONE).angle_between(&q).to_f64() <= tol);
    prop_assert!(q.powf(T::ZERO).magnitude().to_f64() <= tol);
    prop_assert!(q.powf(-T::ONE).angle_between(&q.inverse()).to_f64() <= tol);
    // Integer powers by squaring agree with repeated products.
    let mut p = Quaternion::IDENTITY;
    let base = if n < 0 { q.inverse() } else { q };
    for _ in 0..n.unsigned_abs() {
        p = p * base;
    }
    let err = q.powi(n).angle_between(&p).to_f64();
    prop_assert!(
        err <= tol * (1.0 + f64::from(n.unsigned_abs())),
        "powi {n}: {err}"
    );
    // exp ∘ log is the identity; log has |θ| ≤ π.
    let l = q.log();
    prop_assert!(l.norm().to_f64() <= PI + tol);
    prop_assert!(Quaternion::exp(l).angle_between(&q).to_f64() <= tol);
    // exp applied to a vector is the power series of docs/SPEC.md §7.
    let d = Vec3::new(T::ONE, -T::HALF, T::from_f64(0.25));
    let series = rotcore::series::rotate_by_series(l, d).value;
    prop_assert!(vec_diff(series, Quaternion::exp(l).rotate(d)) <= tol);
    Ok(())
}

fn slerps<T: Real>(a: [f64; 4], b: [f64; 4], t: f64) -> Result<(), TestCaseError> {
    let (a, b) = (quat::<T>(a), quat::<T>(b));
    let tol = eps::<T>(256.0);
    prop_assert!(a.slerp(&b, T::ZERO).angle_between(&a).to_f64() <= tol);
    prop_assert!(a.slerp(&b, T::ONE).angle_between(&b).to_f64() <= tol);
    // Constant angular rate along the shortest arc.
    let d = a.angle_between(&b).to_f64();
    let m = a.slerp(&b, T::from_f64(t));
    prop_assert!(
        (a.angle_between(&m).to_f64() - t * d).abs() <= tol,
        "{t} {d}"
    );
    prop_assert!((m.angle_between(&b).to_f64() - (1.0 - t) * d).abs() <= tol);
    // Same relative axis: m a⁻¹ is a power of b a⁻¹.
    let rel = b * a.inverse();
    let expected = rel.powf(T::from_f64(t)) * a;
    prop_assert!(m.angle_between(&expected).to_f64() <= tol);
    // The sign of either end does not matter.
    let neg = Quaternion::try_new(-b.lambda(), -b.mu(), -b.nu(), -b.rho()).unwrap();
    prop_assert!(a.slerp(&neg, T::from_f64(t)).angle_between(&m).to_f64() <= tol);
    Ok(())
}

fn means<T: Real>(
    qs: Vec<[f64; 3]>,
    g: [f64; 4],
    spread: f64,
    shift: usize,
) -> Result<(), TestCaseError> {
    let tol = eps::<T>(256.0);
    let g = quat::<T>(g);
    // Rotations scattered within `spread` of g.
    let qs: Vec<Quaternion<T>> = qs
        .iter()
        .map(|s| {
            let v = Vec3::new(s[0], s[1], s[2]).cast::<T>() * T::from_f64(spread);
            g * Quaternion::exp(v)
        })
        .collect();
    let weights: Vec<T> = (0..qs.len()).map(|i| T::from_f64(0.5 + i as f64)).collect();
    let m = chordal_mean(&qs, Some(&weights)).unwrap();
    // Invariant under relabelling.
    let mut rq = qs.clone();
    let mut rw = weights.clone();
    rq.rotate_left(shift % qs.len());
    rw.rotate_left(shift % qs.len());
    let m2 = chordal_mean(&rq, Some(&rw)).unwrap();
    prop_assert!(m.rotation.angle_between(&m2.rotation).to_f64() <= tol);
    // Equivariant under left and right multiplication.
    let left: Vec<_> = qs.iter().map(|q| g * *q).collect();
    let ml = chordal_mean(&left, Some(&weights)).unwrap();
    prop_assert!(ml.rotation.angle_between(&(g * m.rotation)).to_f64() <= tol * 4.0);
    // It minimises Σ w ‖R − Rᵢ‖²: nudging it in any direction costs more.
    let cost = |r: &Quaternion<T>| -> f64 {
        qs.iter()
            .zip(&weights)
            .map(|(q, w)| w.to_f64() * r.chordal_distance_to(q).to_f64().powi(2))
            .sum()
    };
    let c0 = cost(&m.rotation);
    for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
        for s in [1.0, -1.0] {
            let nudged = m.rotation * Quaternion::exp(axis * T::from_f64(s * 1e-2));
            prop_assert!(cost(&nudged) >= c0, "{} < {c0}", cost(&nudged));
        }
    }
    // The geodesic mean zeroes the weighted sum of logarithms.
    let k = geodesic_mean(&qs, Some(&weights), T::from_f64(eps::<T>(64.0)), 100).unwrap();
    let mut grad = Vec3::<f64>::ZERO;
    for (q, w) in qs.iter().zip(&weights) {
        grad += (k.rotation.inverse() * *q).log().cast::<f64>() * w.to_f64();
    }
    prop_assert!(
        grad.norm() <= tol * 64.0 * qs.len() as f64,
        "gradient {grad:?}"
    );
    // A rotation repeated is its own mean, whatever the quaternion signs.
    let rep: Vec<_> = (0..5)
        .map(|i| {
            if i % 2 == 0 {
                qs[0]
            } else {
                Quaternion::try_new(-qs[0].lambda(), -qs[0].mu(), -qs[0].nu(), -qs[0].rho())
                    .unwrap()
            }
        })
        .collect();
    let mr = chordal_mean(&rep, None).unwrap();
    prop_assert!(mr.rotation.angle_between(&qs[0]).to_f64() <= tol);
    prop_assert!((mr.gap.to_f64() - 1.0).abs() <= tol);
    let kr = geodesic_mean(&rep, None, T::from_f64(eps::<T>(64.0)), 10).unwrap();
    prop_assert!(kr.rotation.angle_between(&qs[0]).to_f64() <= tol);
    Ok(())
}

proptest! {
    #[test]
    fn distance_is_an_invariant_metric(a in quat_seed(), b in quat_seed(), c in quat_seed(), g in quat_seed()) {
        both!(metric(a, b, c, g));
    }

    #[test]
    fn distance_is_accurate_at_zero_and_pi(axis in vec_seed(1.0), k in 0usize..4) {
        both!(tiny_and_half_turn(axis, k));
    }

    #[test]
    fn powers_compose(q in quat_seed(), a in -3.0f64..3.0, b in -3.0f64..3.0, n in -40i32..40) {
        both!(powers(q, a, b, n));
    }

    #[test]
    fn slerp_has_exact_ends_and_constant_rate(a in quat_seed(), b in quat_seed(), t in 0.0f64..1.0) {
        both!(slerps(a, b, t));
    }

    #[test]
    fn means_are_invariant_and_optimal(
        qs in prop::collection::vec(vec_seed(1.0), 2..12),
        g in quat_seed(),
        spread in 0.01f64..1.0,
        shift in 0usize..12,
    ) {
        both!(means(qs.clone(), g, spread, shift));
    }
}

#[test]
fn slerp_is_stable_for_tiny_and_antipodal_pairs() {
    let a = Quaternion::exp(Vec3::new(0.3, -0.2, 0.9_f64));
    for theta in [1e-300, 1e-20, 1e-9, PI - 1e-9, PI] {
        let b = a * Quaternion::exp(Vec3::new(0.0, 0.0, theta));
        let m = a.slerp(&b, 0.5);
        let d = a.angle_between(&m);
        assert!(
            (d - theta / 2.0).abs() <= 1e-15 * (1.0 + theta),
            "{theta}: {d}"
        );
        assert!(m.to_array().iter().all(|x| x.is_finite()));
    }
    let a = Quaternion::exp(Vec3::new(0.3, -0.2, 0.9_f32));
    let b = a * Quaternion::exp(Vec3::new(0.0, 0.0, 1e-30_f32));
    assert!(a.slerp(&b, 0.5).angle_between(&a) <= 1e-6);
}

#[test]
fn ambiguous_means_are_reported() {
    // The identity and a half-turn: every rotation about X by an angle in
    // [0, π]... has the same cost; the mean is not unique.
    let q = [
        Quaternion::IDENTITY,
        Quaternion::exp(Vec3::new(PI, 0.0, 0.0_f64)),
    ];
    assert!(matches!(
        chordal_mean(&q, None),
        Err(MeanError::Ambiguous { .. })
    ));
    // Unequal weights make it determinate again.
    let m = chordal_mean(&q, Some(&[2.0, 1.0])).unwrap();
    assert!(m.rotation.magnitude() < 1e-15);
    // Four rotations spread evenly: a uniform spread is ambiguous too.
    let t: Vec<Quaternion<f64>> = [Vec3::X, Vec3::Y, Vec3::Z]
        .iter()
        .map(|a| Quaternion::exp(*a * PI))
        .chain([Quaternion::IDENTITY])
        .collect();
    assert!(matches!(
        chordal_mean(&t, None),
        Err(MeanError::Ambiguous { .. })
    ));
    assert!(matches!(
        geodesic_mean(&t, None, 1e-12, 50),
        Err(MeanError::Ambiguous { .. })
    ));
}

#[test]
fn mean_input_errors() {
    let q = [Quaternion::<f64>::IDENTITY; 2];
    assert_eq!(chordal_mean::<f64>(&[], None), Err(MeanError::Empty));
    assert_eq!(chordal_mean(&q, Some(&[0.0, 0.0])), Err(MeanError::Empty));
    assert!(matches!(
        chordal_mean(&q, Some(&[1.0])),
        Err(MeanError::LengthMismatch { .. })
    ));
    assert!(matches!(
        chordal_mean(&q, Some(&[1.0, -1.0])),
        Err(MeanError::BadWeight { index: 1, .. })
    ));
    assert!(matches!(
        chordal_mean(&q, Some(&[f64::NAN, 1.0])),
        Err(MeanError::BadWeight { index: 0, .. })
    ));
}

#[test]
fn keyframe_slerp_follows_scipy_semantics() {
    let times = [0.0, 1.0, 1.5, 4.0_f64];
    let keys: Vec<Quaternion<f64>> = [
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.5, 0.0, 1.0],
        [0.0, 2.0, 0.0],
    ]
    .iter()
    .map(|v| Quaternion::exp(Vec3::from_array(*v)))
    .collect();
    let s = Slerp::try_new(&times, &keys).unwrap();
    for (t, k) in times.iter().zip(&keys) {
        assert!(s.at(*t).unwrap().angle_between(k) < 1e-15, "at {t}");
    }
    let m = s.at(2.75).unwrap();
    assert!(m.angle_between(&keys[2].slerp(&keys[3], 0.5)) < 1e-15);
    assert!(matches!(
        s.at(-0.1),
        Err(InterpolationError::OutOfRange { .. })
    ));
    assert!(matches!(
        s.at(f64::NAN),
        Err(InterpolationError::OutOfRange { .. })
    ));
    assert!(matches!(
        Slerp::try_new(&[0.0, 0.0], &keys[..2]),
        Err(InterpolationError::NotIncreasing { index: 1 })
    ));
    assert!(matches!(
        Slerp::try_new(&[0.0], &keys[..1]),
        Err(InterpolationError::TooFewKeyframes { .. })
    ));
    assert!(matches!(
        Slerp::try_new(&times[..3], &keys),
        Err(InterpolationError::LengthMismatch { .. })
    ));
}

fn screw<T: Real>(w: [f64; 3], v: [f64; 3], t: f64) -> Result<(), TestCaseError> {
    let (w, v) = (vec3::<T>(w), vec3::<T>(v));
    let tol = eps::<T>(256.0) * (1.0 + v.norm().to_f64());
    let x = RigidTransform::exp(w, v);
    let (w2, v2) = x.log();
    prop_assert!(
        vec_diff(w, w2) <= tol && vec_diff(v, v2) <= tol,
        "{w2:?} {v2:?}"
    );
    // exp agrees with the f64 matrix exponential of the 4×4 twist (series).
    let (w64, v64) = (w.cast::<f64>(), v.cast::<f64>());
    let want = twist_exp_series(w64.to_array(), v64.to_array());
    let tr = x.translation.cast::<f64>();
    prop_assert!((tr - Vec3::new(want[0], want[1], want[2])).max_abs() <= tol * 4.0);
    // Screw interpolation: ends exact, constant twist in between.
    let a = RigidTransform::new(
        Quaternion::exp(vec3::<T>([0.3, 0.1, -0.2])),
        vec3([1.0, 2.0, 3.0]),
    );
    let b = a * x;
    let tt = T::from_f64(t);
    let m = a.interpolate(&b, tt);
    let expected = a * RigidTransform::exp(w * tt, v * tt);
    prop_assert!(m.rotation.angle_between(&expected.rotation).to_f64() <= tol);
    prop_assert!(vec_diff(m.translation, expected.translation) <= tol * 8.0);
    let end = a.interpolate(&b, T::ONE);
    prop_assert!(vec_diff(end.translation, b.translation) <= tol * 8.0);
    Ok(())
}

proptest! {
    #[test]
    fn screw_motion_exp_log_and_interpolation(w in vec_seed(1.8), v in vec_seed(3.0), t in 0.0f64..1.0) {
        both!(screw(w, v, t));
    }
}

/// At a dot product of exactly 0 (rotations a half-turn apart) both arcs
/// are equally short; slerp travels towards `other` as given (no sign
/// flip), so halfway from the identity to (1, 0, 0, 0) is +90° about X.
#[test]
fn slerp_at_zero_dot_keeps_the_given_sign() {
    let a = Quaternion::<f64>::IDENTITY;
    let b = Quaternion::try_new(1.0, 0.0, 0.0, 0.0).unwrap();
    assert_eq!(a.dot(&b), 0.0);
    for t in [0.25, 0.5, 0.75] {
        let m = a.slerp(&b, t);
        let want = Quaternion::try_from_axis_angle(Vec3::X, t * PI).unwrap();
        assert!(m.approx_eq(&want, 1e-12), "{t}: {m:?} vs {want:?}");
        // Not the other arc (about −X).
        let other = Quaternion::try_from_axis_angle(-Vec3::X, t * PI).unwrap();
        assert!(!m.approx_eq(&other, 1e-3));
    }
    // A negative dot product is flipped: the shorter arc.
    let c = Quaternion::try_new(-0.6, 0.0, 0.0, -0.8).unwrap();
    let m = a.slerp(&c, 1.0);
    assert!(m.approx_eq(&c, 1e-12));
    assert!(m.rho() > 0.0, "travelled via −c: {m:?}");
}

/// Shoemake's map evaluated here: (λ, μ, ν, ρ) = (r1 sin t1, r1 cos t1,
/// r2 sin t2, r2 cos t2), r1 = √(1 − u1), r2 = √u1, t = 2π u; inputs
/// outside [0, 1) taken modulo 1, non-finite ones as 0.
#[test]
fn from_uniforms_is_shoemakes_map() {
    let shoemake = |u: [f64; 3]| {
        let (r1, r2) = ((1.0 - u[0]).sqrt(), u[0].sqrt());
        let (t1, t2) = (2.0 * PI * u[1], 2.0 * PI * u[2]);
        [r1 * t1.sin(), r1 * t1.cos(), r2 * t2.sin(), r2 * t2.cos()]
    };
    let close = |q: Quaternion<f64>, w: [f64; 4]| {
        let a = q.to_array();
        (0..4).all(|i| (a[i] - w[i]).abs() < 1e-12)
    };
    let mut g = SplitMix(99);
    for _ in 0..200 {
        let u = [g.next_f64(), g.next_f64(), g.next_f64()];
        let q = Quaternion::<f64>::from_uniforms(u[0], u[1], u[2]);
        assert!(close(q, shoemake(u)), "{u:?}: {q:?}");
        // Shifted by whole numbers: the same rotation components.
        let q2 = Quaternion::<f64>::from_uniforms(u[0] + 3.0, u[1] - 2.0, u[2] + 1.0);
        assert!(close(q2, shoemake(u)), "{u:?} shifted: {q2:?}");
    }
    for (inp, want) in [
        ([1.25, -0.25, 0.5], [0.25, 0.75, 0.5]),
        ([1.0, 0.0, -1.0], [0.0, 0.0, 0.0]),
        (
            [f64::NAN, f64::INFINITY, f64::NEG_INFINITY],
            [0.0, 0.0, 0.0],
        ),
        ([0.999_999, 0.5, 0.25], [0.999_999, 0.5, 0.25]),
    ] {
        let q = Quaternion::<f64>::from_uniforms(inp[0], inp[1], inp[2]);
        assert!(close(q, shoemake(want)), "{inp:?}: {q:?}");
    }
    // f32 as the f64 map of the same inputs.
    let q = Quaternion::<f32>::from_uniforms(0.3, 0.6, 0.9);
    let w = shoemake([0.3f32, 0.6, 0.9].map(f64::from));
    for (a, b) in q.to_array().iter().zip(w) {
        assert!((f64::from(*a) - b).abs() < 1e-6);
    }
}

/// `random` draws three uniforms in order; `random_rotations` repeats it.
#[test]
fn random_takes_three_uniforms_in_order() {
    let mut a = SplitMix(5);
    let mut b = SplitMix(5);
    let mut src = || a.next_f64();
    let it: Vec<Quaternion<f64>> = random_rotations(&mut src).take(5).collect();
    assert_eq!(it.len(), 5, "an endless iterator");
    for q in it {
        let u = [b.next_f64(), b.next_f64(), b.next_f64()];
        assert_eq!(q, Quaternion::from_uniforms(u[0], u[1], u[2]));
    }
    let mut c = SplitMix(5);
    let mut src = || c.next_f64();
    let mut d = SplitMix(5);
    let first = Quaternion::<f64>::random(&mut src);
    let u = [d.next_f64(), d.next_f64(), d.next_f64()];
    assert_eq!(first, Quaternion::from_uniforms(u[0], u[1], u[2]));
}

/// The angle of the relative rotation from the matrices alone:
/// `R = R_b R_aᵀ`, `cos θ = (tr R − 1)/2`, `sin θ = |vee(R − Rᵀ)|/2`.
fn matrix_angle(a: &Quaternion<f64>, b: &Quaternion<f64>) -> f64 {
    let r = b.to_matrix().mul_mat(&a.to_matrix().transpose());
    let m = &r.m;
    let v = Vec3::new(m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1]);
    (v.norm() / 2.0).atan2((r.trace() - 1.0) / 2.0)
}

fn distances_from_matrices<T: Real>(a: [f64; 4], b: [f64; 4]) -> Result<(), TestCaseError> {
    let (a, b) = (quat::<T>(a), quat::<T>(b));
    let (a64, b64) = (a.cast::<f64>(), b.cast::<f64>());
    let theta = matrix_angle(&a64, &b64);
    let tol = eps::<T>(64.0) + 1e-14;
    prop_assert!((geodesic_distance(&a, &b).to_f64() - theta).abs() <= tol);
    prop_assert!((b.angle_between(&a).to_f64() - theta).abs() <= tol);
    prop_assert!((a.magnitude().to_f64() - matrix_angle(&Quaternion::IDENTITY, &a64)).abs() <= tol);
    // Chordal = ‖R_a − R_b‖_F = 2√2 sin(θ/2); quaternion chordal = 2 sin(θ/4).
    let fro = (a64.to_matrix() - b64.to_matrix())
        .to_row_major()
        .iter()
        .map(|x| x * x)
        .sum::<f64>()
        .sqrt();
    prop_assert!((chordal_distance(&a, &b).to_f64() - fro).abs() <= 4.0 * tol);
    prop_assert!((fro - 2.0 * 2f64.sqrt() * (theta / 2.0).sin()).abs() <= 1e-14);
    let qd = quaternion_distance(&a, &b).to_f64();
    prop_assert!((qd - 2.0 * (theta / 4.0).sin()).abs() <= tol);
    let (x, y) = (a64.to_array(), b64.to_array());
    let minus = (0..4).map(|i| (x[i] - y[i]).powi(2)).sum::<f64>().sqrt();
    let plus = (0..4).map(|i| (x[i] + y[i]).powi(2)).sum::<f64>().sqrt();
    prop_assert!((qd - minus.min(plus)).abs() <= tol);
    // Distances are blind to the sign of either quaternion.
    let neg = Quaternion::try_from_array(b.to_array().map(|x| -x)).unwrap();
    prop_assert_eq!(geodesic_distance(&a, &neg), geodesic_distance(&a, &b));
    prop_assert_eq!(chordal_distance(&a, &neg), chordal_distance(&a, &b));
    prop_assert_eq!(quaternion_distance(&a, &neg), quaternion_distance(&a, &b));
    // Forms convert to the same distances.
    let ra: Rotation3<T> = a.convert().unwrap();
    prop_assert!((ra.chordal_distance_to(&b).to_f64() - fro).abs() <= 8.0 * tol);
    Ok(())
}

proptest! {
    #[test]
    fn distances_agree_with_the_matrices(a in quat_seed(), b in quat_seed()) {
        both!(distances_from_matrices(a, b));
    }
}

/// Distance at the ends of its range: 0 for equal rotations (either sign),
/// π, 2√2 and √2 for a half-turn apart, each to the last bit or two.
#[test]
fn distances_at_zero_and_a_half_turn() {
    let a = Quaternion::exp(Vec3::new(0.3, -0.4, 1.1_f64));
    let neg = Quaternion::try_from_array(a.to_array().map(|x| -x)).unwrap();
    assert_eq!(geodesic_distance(&a, &a), 0.0);
    assert_eq!(geodesic_distance(&a, &neg), 0.0);
    assert_eq!(chordal_distance(&a, &neg), 0.0);
    assert_eq!(quaternion_distance(&a, &neg), 0.0);
    let b = a * Quaternion::try_new(0.0, 0.6, 0.8, 0.0).unwrap();
    assert!((geodesic_distance(&a, &b) - PI).abs() < 1e-15);
    assert!((chordal_distance(&a, &b) - 8f64.sqrt()).abs() < 4e-15);
    assert!((quaternion_distance(&a, &b) - 2f64.sqrt()).abs() < 4e-16);
    // Never outside the documented ranges [0, π] and [0, √2], however the
    // rounding of the product falls.
    assert!(
        geodesic_distance(&a, &b) <= PI,
        "{} > π",
        geodesic_distance(&a, &b)
    );
    assert!(quaternion_distance(&a, &b) <= 2f64.sqrt());
    assert!(b.angle_between(&a) <= PI && a.magnitude() <= PI);
    assert!(a.approx_eq_angle(&b, PI));
    assert!(!a.approx_eq_angle(&b, PI - 1e-3));
    assert!(a.approx_eq_angle(&neg, 0.0));
    // approx_eq_angle is ≤ at its edge, whatever the forms.
    let c = Quaternion::exp(Vec3::new(0.0, 0.0, 0.5_f64));
    let d = AxisAngle::try_new(Vec3::Z, 0.75_f64).unwrap();
    let gap = c.angle_between(&d);
    assert!(c.approx_eq_angle(&d, gap) && !c.approx_eq_angle(&d, gap * (1.0 - 1e-15)));
}

/// Exponential and logarithm at 0 and π, and the SE(3) power law:
/// `X^0 = I`, `X^1 = X`, `X^2 = X X`, `(X^½)² = X`, `X^a X^b = X^(a+b)`
/// (the same screw), interpolation from `a` at 0 to `b` at 1.
fn rigid_powers<T: Real>(w: [f64; 3], v: [f64; 3], a: f64, b: f64) -> Result<(), TestCaseError> {
    let (w, v) = (vec3::<T>(w), vec3::<T>(v));
    let x = RigidTransform::exp(w, v);
    let tol = eps::<T>(512.0) * (1.0 + v.norm().to_f64());
    let close = |p: &RigidTransform<T>, q: &RigidTransform<T>| {
        p.rotation.angle_between(&q.rotation).to_f64() <= tol
            && vec_diff(p.translation, q.translation) <= tol * 4.0
    };
    prop_assert!(close(&x.powf(T::ZERO), &RigidTransform::IDENTITY));
    prop_assert!(close(&x.powf(T::ONE), &x));
    prop_assert!(close(&x.powf(T::TWO), &(x * x)));
    let h = x.powf(T::HALF);
    prop_assert!(close(&(h * h), &x));
    let (ta, tb) = (T::from_f64(a), T::from_f64(b));
    prop_assert!(close(&(x.powf(ta) * x.powf(tb)), &x.powf(ta + tb)));
    let (wp, vp) = x.powf(ta).log();
    prop_assert!(vec_diff(wp, w * ta) <= tol && vec_diff(vp, v * ta) <= tol * 4.0);
    let start = RigidTransform::new(
        Quaternion::exp(vec3::<T>([0.7, -0.2, 0.1])),
        vec3([-1.0, 0.5, 2.0]),
    );
    let end = start * x;
    prop_assert!(close(&start.interpolate(&end, T::ZERO), &start));
    prop_assert!(close(&start.interpolate(&end, T::ONE), &end));
    Ok(())
}

proptest! {
    #[test]
    fn rigid_powers_follow_the_screw(w in vec_seed(1.7), v in vec_seed(3.0), a in -1.0f64..1.0, b in -1.0f64..1.0) {
        both!(rigid_powers(w, v, a, b));
    }
}

#[test]
fn exp_log_and_powers_at_the_ends() {
    assert_eq!(Quaternion::exp(Vec3::<f64>::ZERO), Quaternion::IDENTITY);
    assert_eq!(Quaternion::<f64>::IDENTITY.log(), Vec3::ZERO);
    assert_eq!(Quaternion::<f64>::IDENTITY.powf(2.5), Quaternion::IDENTITY);
    assert_eq!(Quaternion::<f64>::IDENTITY.powi(-7), Quaternion::IDENTITY);
    let q = Quaternion::exp(Vec3::new(0.0, 0.3, 0.0_f64));
    assert_eq!(q.powi(0), Quaternion::IDENTITY);
    assert_eq!(q.powi(1), q);
    // Tiny angles keep their relative accuracy through exp, log and powf.
    let v = Vec3::new(3e-20, -4e-20, 0.0_f64);
    let t = Quaternion::exp(v);
    assert_eq!(t.vector(), v * 0.5);
    assert_eq!(t.log(), v);
    assert!((t.powf(3.0).log() - v * 3.0).max_abs() < 1e-35);
    // log of the negated quaternion is the same rotation vector, and the
    // half-turn has |log| = π.
    let neg = Quaternion::try_from_array(q.to_array().map(|x| -x)).unwrap();
    assert!((neg.log() - q.log()).max_abs() < 1e-16);
    assert!((neg.powf(0.5).log() - q.log() * 0.5).max_abs() < 1e-16);
    let half = Quaternion::try_new(0.0, 0.0, 1.0, 0.0_f64).unwrap();
    assert!((half.log() - Vec3::new(0.0, 0.0, PI)).max_abs() < 1e-15);
    assert!((half.powf(0.5).log() - Vec3::new(0.0, 0.0, PI / 2.0)).max_abs() < 1e-15);
    // Negative integer powers are powers of the inverse.
    let r = Quaternion::exp(Vec3::new(0.4, -0.1, 0.2_f64));
    let cube = r.inverse() * r.inverse() * r.inverse();
    assert!(r.powi(-3).angle_between(&cube) < 4e-15);
    assert!(r.powi(6).angle_between(&r.powf(6.0)) < 1e-14);
    assert!(r.powi(5).angle_between(&r.powf(5.0)) < 1e-14);
}

/// Keyframe slerp: each keyframe (the last one included), the interval
/// chosen at and between keyframe times, constant angular rate within an
/// interval, and the errors with their fields and messages.
#[test]
fn keyframe_slerp_intervals_and_errors() {
    let times = [0.0, 0.5, 2.0, 2.25_f64];
    let keys: Vec<Quaternion<f64>> = [0.0, 1.0, -0.5, 0.25]
        .iter()
        .map(|a| Quaternion::exp(Vec3::new(0.0, 0.0, *a)))
        .collect();
    let s = Slerp::try_new(&times, &keys).unwrap();
    assert_eq!(s.times(), &times);
    // About one axis the angle is piecewise linear in t.
    let angle = |t: f64| {
        let i = (0..3).find(|&i| t <= times[i + 1]).unwrap();
        let f = (t - times[i]) / (times[i + 1] - times[i]);
        let a = [0.0, 1.0, -0.5, 0.25];
        a[i] + f * (a[i + 1] - a[i])
    };
    for k in 0..=90 {
        let t = 2.25 * f64::from(k) / 90.0;
        let got = s.at(t).unwrap().log().z;
        assert!((got - angle(t)).abs() < 1e-15, "{t}: {got} vs {}", angle(t));
    }
    assert!((s.at(2.25).unwrap().log().z - 0.25).abs() < 1e-15);
    for (t, k) in times.iter().zip(&keys) {
        assert!(s.at(*t).unwrap().angle_between(k) < 2e-15, "at {t}");
    }
    assert_eq!(
        s.at(2.5),
        Err(InterpolationError::OutOfRange {
            time: 2.5,
            first: 0.0,
            last: 2.25
        })
    );
    assert!(s.at(f64::INFINITY).is_err());
    assert_eq!(
        Slerp::try_new(&[0.0, f64::NAN, 1.0], &keys[..3]).unwrap_err(),
        InterpolationError::NotIncreasing { index: 1 }
    );
    assert_eq!(
        Slerp::try_new(&[f64::NEG_INFINITY, 0.0], &keys[..2]).unwrap_err(),
        InterpolationError::NotIncreasing { index: 0 }
    );
    assert_eq!(
        Slerp::try_new(&[0.0, 1.0, 1.0], &keys[..3]).unwrap_err(),
        InterpolationError::NotIncreasing { index: 2 }
    );
    assert_eq!(
        Slerp::try_new(&[0.0], &keys[..1]).unwrap_err(),
        InterpolationError::TooFewKeyframes {
            given: 1,
            needed: 2
        }
    );
    assert_eq!(
        Slerp::try_new(&times, &keys[..3]).unwrap_err(),
        InterpolationError::LengthMismatch {
            times: 4,
            rotations: 3
        }
    );
    let messages = [
        (
            InterpolationError::TooFewKeyframes {
                given: 1,
                needed: 2,
            },
            "1 keyframe(s) given; at least 2",
        ),
        (
            InterpolationError::LengthMismatch {
                times: 4,
                rotations: 3,
            },
            "4 times but 3 rotations",
        ),
        (
            InterpolationError::NotIncreasing { index: 2 },
            "(keyframe 2 is not)",
        ),
        (
            InterpolationError::OutOfRange {
                time: 2.5,
                first: 0.0,
                last: 2.25,
            },
            "time 2.5 is outside the keyframe range [0, 2.25]",
        ),
        (
            InterpolationError::NoConvergence {
                passes: 9,
                change: 0.25,
            },
            "after 9 passes (last change 2.5e-1)",
        ),
    ];
    for (e, text) in messages {
        assert!(e.to_string().contains(text), "{e}");
    }
}

/// slerp between quaternions 90° apart on S³ (rotations a half-turn apart,
/// dot product 0): the arc towards `other` as given, at constant angular
/// speed, for a general pair (not only the identity), in f32 and f64.
#[test]
fn slerp_at_zero_dot_constant_speed() {
    let a = Quaternion::exp(Vec3::new(0.3, -0.7, 0.2_f64));
    let b = a * Quaternion::try_new(0.0, 0.6, 0.8, 0.0).unwrap();
    assert!(a.dot(&b).abs() < 1e-16);
    let axis = Vec3::new(0.0, 0.6, 0.8);
    for k in 0..=8 {
        let t = f64::from(k) / 8.0;
        let m = a.slerp(&b, t);
        let want = a * Quaternion::exp(axis * (t * PI));
        assert!(m.approx_eq(&want, 1e-15), "{t}: {m:?} vs {want:?}");
        assert!((a.angle_between(&m) - t * PI).abs() < 1e-15);
    }
    let (a32, b32) = (a.cast::<f32>(), b.cast::<f32>());
    let m = a32.slerp(&b32, 0.25).cast::<f64>();
    assert!(m.approx_eq(&(a * Quaternion::exp(axis * (0.25 * PI))), 1e-6));
}

/// Near and at a half-turn the rounding of unit quaternions can make
/// `|a − b|² > 2`; the distances still stay in their documented ranges
/// (an angle above π would be no rotation angle at all).
fn half_turn_ranges<T: Real>(a: [f64; 4], axis: [f64; 3]) -> Result<(), TestCaseError> {
    let Some(n) = Vec3::from_array(axis).try_normalize() else {
        return Ok(());
    };
    let a = quat::<T>(a);
    let n = n.cast::<T>();
    let half = Quaternion::from_axis_angle_unchecked(n, T::PI);
    let (pi, root2) = (T::PI, T::TWO.sqrt());
    prop_assert!(half.magnitude() <= pi, "{}", half.magnitude());
    for b in [
        a * half,
        half * a,
        a * Quaternion::exp(n * (T::PI - T::EPSILON)),
    ] {
        prop_assert!(a.angle_between(&b) <= pi, "{} > π", a.angle_between(&b));
        prop_assert!(b.angle_between(&a) <= pi);
        prop_assert!(geodesic_distance(&a, &b) <= pi);
        prop_assert!(quaternion_distance(&a, &b) <= root2);
        prop_assert!(chordal_distance(&a, &b) <= T::TWO * root2);
        prop_assert!((pi - a.angle_between(&b)).to_f64() <= eps::<T>(8.0));
    }
    Ok(())
}

proptest! {
    #[test]
    fn distances_stay_in_range_at_a_half_turn(a in quat_seed(), axis in vec_seed(1.0)) {
        both!(half_turn_ranges(a, axis));
    }
}

/// A `rand_core` generator that replays fixed words, for `RandSource`.
#[cfg(feature = "rand")]
struct Replay(Vec<u64>);

#[cfg(feature = "rand")]
impl rand_core::TryRng for Replay {
    type Error = core::convert::Infallible;
    fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
        Ok((self.0.remove(0) >> 32) as u32)
    }
    fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
        Ok(self.0.remove(0))
    }
    fn try_fill_bytes(&mut self, _: &mut [u8]) -> Result<(), Self::Error> {
        unimplemented!("RandSource draws words only")
    }
}

/// `RandSource` maps the top 53 (f64) or 24 (f32) bits of each word to
/// k / 2⁵³ or k / 2²⁴: every value in [0, 1), the low bits ignored, and
/// `Quaternion::random` is `from_uniforms` of three such draws.
#[cfg(feature = "rand")]
#[test]
fn rand_source_uses_the_top_bits_of_each_word() {
    let two53 = 9_007_199_254_740_992.0_f64;
    let words = [0, 0x7ff, 1 << 11, 1 << 63, (1 << 63) | 0x7ff, u64::MAX];
    let want64 = [0.0, 0.0, 1.0 / two53, 0.5, 0.5, 1.0 - 1.0 / two53];
    let mut src = RandSource(Replay(words.to_vec()));
    for w in want64 {
        assert_eq!(UniformSource::<f64>::next_uniform(&mut src), w);
    }
    // next_u32 is the word's high half here: its top 24 bits are used.
    let two24 = 16_777_216.0_f32;
    let words32 = [0u64, 0xff << 32, 0x100 << 32, 1 << 63, u64::MAX];
    let want32 = [0.0, 0.0, 1.0 / two24, 0.5, 1.0 - 1.0 / two24];
    let mut src = RandSource(Replay(words32.to_vec()));
    for w in want32 {
        assert_eq!(UniformSource::<f32>::next_uniform(&mut src), w);
    }
    let u = [0.25, 0.5, 0.875];
    let words: Vec<u64> = u.iter().map(|x| (x * 2f64.powi(64)) as u64).collect();
    let q = Quaternion::<f64>::random(&mut RandSource(Replay(words)));
    assert_eq!(q, Quaternion::from_uniforms(u[0], u[1], u[2]));
}
