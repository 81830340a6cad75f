//! The C² rotation spline: through every keyframe, angular rate and
//! acceleration continuous at the keyframes and consistent with finite
//! differences of the rotation, zero acceleration at the ends, f32 and f64.

mod common;
use common::*;
use proptest::prelude::*;
use rotcore::*;

/// Keyframes: increasing times with gaps in [0.3, 2], rotations a random
/// walk with steps of up to `step` radians.
fn keyframes<T: Real>(gaps: &[f64], steps: &[[f64; 3]], step: f64) -> (Vec<T>, Vec<Quaternion<T>>) {
    let mut t = 0.0;
    let mut q = Quaternion::<f64>::IDENTITY;
    let mut times = vec![T::ZERO];
    let mut keys = vec![q.cast::<T>()];
    for (g, s) in gaps.iter().zip(steps) {
        t += g;
        q = q * Quaternion::exp(Vec3::from_array(*s) * step);
        times.push(T::from_f64(t));
        keys.push(q.cast::<T>());
    }
    (times, keys)
}

/// Keyframe rotations from the identity, each turned by the next rotation vector
/// (body frame): q_{k+1} = q_k · exp(s_k).
fn walk(steps: &[[f64; 3]]) -> Vec<Quaternion<f64>> {
    let mut keys = vec![Quaternion::<f64>::IDENTITY];
    for s in steps {
        keys.push(*keys.last().unwrap() * Quaternion::exp(Vec3::from_array(*s)));
    }
    keys
}

/// Space angular velocity from central differences of R(t): Ṙ Rᵀ = [ω]×.
fn fd_rate(s: &RotationSpline<f64>, t: f64, h: f64) -> Vec3<f64> {
    let (p, m) = (s.at(t + h).unwrap().rotation, s.at(t - h).unwrap().rotation);
    // R(t+h) R(t−h)ᵀ ≈ exp(2h ω).
    (p * m.inverse()).log() / (2.0 * h)
}

fn spline_props<T: Real>(
    gaps: Vec<f64>,
    steps: Vec<[f64; 3]>,
    step: f64,
) -> Result<(), TestCaseError> {
    let (times, keys) = keyframes::<T>(&gaps, &steps, step);
    let s = RotationSpline::try_new(&times, &keys).unwrap();
    let tol = eps::<T>(1024.0);
    for (t, k) in times.iter().zip(&keys) {
        let d = s.at(*t).unwrap().rotation.angle_between(k).to_f64();
        prop_assert!(d <= tol, "{}: keyframe off by {d}", T::NAME);
    }
    // Ends: natural spline.
    let scale = 1.0 + s.at(times[0]).unwrap().angular_rate.norm().to_f64();
    for t in [times[0], times[times.len() - 1]] {
        let a = s.at(t).unwrap().angular_acceleration.norm().to_f64();
        prop_assert!(
            a <= tol * 64.0 * scale * scale,
            "{}: end acceleration {a}",
            T::NAME
        );
    }
    prop_assert!(s.passes() < 400);
    Ok(())
}

proptest! {
    #[test]
    fn spline_passes_through_keyframes(gaps in prop::collection::vec(0.3f64..2.0, 1..8), steps in prop::collection::vec(vec_seed(1.0), 8), step in 0.01f64..1.7) {
        both!(spline_props(gaps.clone(), steps.clone(), step));
    }

    #[test]
    fn rate_and_acceleration_are_continuous_and_consistent(gaps in prop::collection::vec(0.3f64..2.0, 2..7), steps in prop::collection::vec(vec_seed(1.0), 7), step in 0.05f64..1.7) {
        let (times, keys) = keyframes::<f64>(&gaps, &steps, step);
        let s = RotationSpline::try_new(&times, &keys).unwrap();
        let h = 1e-8;
        for (k, tk) in times.iter().enumerate().take(times.len() - 1).skip(1) {
            let (l, r) = (s.at(tk - h).unwrap(), s.at(tk + h).unwrap());
            // Jumps would be O(1); smooth functions change by O(h).
            let scale = 1.0 + l.angular_acceleration.norm();
            prop_assert!((l.angular_rate - r.angular_rate).norm() < 1e-6 * scale, "rate jump at {k}");
            prop_assert!((l.angular_acceleration - r.angular_acceleration).norm() < 1e-5 * scale, "acceleration jump at {k}: {:?} {:?}", l.angular_acceleration, r.angular_acceleration);
        }
        // Rate = derivative of the rotation, acceleration = derivative of
        // the rate, inside intervals.
        for i in 0..times.len() - 1 {
            for f in [0.2, 0.5, 0.9] {
                let t = times[i] + f * (times[i + 1] - times[i]);
                let x = s.at(t).unwrap();
                let fd = fd_rate(&s, t, 1e-5);
                prop_assert!((x.angular_rate - fd).norm() < 1e-7 * (1.0 + fd.norm()), "rate {:?} vs {fd:?}", x.angular_rate);
                let h = 1e-5;
                let fda = (s.at(t + h).unwrap().angular_rate - s.at(t - h).unwrap().angular_rate) / (2.0 * h);
                prop_assert!((x.angular_acceleration - fda).norm() < 1e-6 * (1.0 + fda.norm()), "acceleration {:?} vs {fda:?}", x.angular_acceleration);
            }
        }
    }
}

#[test]
fn rotation_about_one_axis_is_the_natural_cubic_spline() {
    // Keyframes about a fixed axis: the spline is the scalar natural cubic
    // spline of the angle (J_r acts as the identity on the axis).
    let times = [0.0, 1.0, 2.0, 4.0_f64];
    let angles = [0.0, 0.5, 0.3, 1.5];
    let keys = angles.map(|a| Quaternion::exp(Vec3::new(0.0, 0.0, a)));
    let s = RotationSpline::try_new(&times, &keys).unwrap();
    // Natural cubic spline second derivatives M: tridiagonal in M1, M2.
    // h = [1, 1, 2]; 2(h0+h1) M1 + h1 M2 = 6((y2−y1)/h1 − (y1−y0)/h0),
    // h1 M1 + 2(h1+h2) M2 = 6((y3−y2)/h2 − (y2−y1)/h1).
    let (r1, r2) = (
        6.0 * ((0.3 - 0.5) / 1.0 - 0.5),
        6.0 * ((1.5 - 0.3) / 2.0 - (0.3 - 0.5)),
    );
    let det = 4.0 * 6.0 - 1.0;
    let m1 = (r1 * 6.0 - r2) / det;
    let m2 = (4.0 * r2 - r1) / det;
    let value = |t: f64| {
        // Segment 1 (t in [1, 2]).
        let (a, b) = (2.0 - t, t - 1.0);
        a * 0.5 + b * 0.3 + ((a * a * a - a) * m1 + (b * b * b - b) * m2) / 6.0
    };
    for t in [1.2, 1.5, 1.9] {
        let got = s.at(t).unwrap().rotation.log();
        assert!(
            (got.z - value(t)).abs() < 1e-12 && got.x.abs() < 1e-15,
            "{t}: {got:?}"
        );
    }
    assert!(s.passes() <= 2);
}

#[test]
fn spline_errors() {
    let q = [Quaternion::<f64>::IDENTITY; 2];
    assert!(matches!(
        RotationSpline::try_new(&[0.0], &q[..1]),
        Err(InterpolationError::TooFewKeyframes { .. })
    ));
    assert!(matches!(
        RotationSpline::try_new(&[1.0, 0.0], &q),
        Err(InterpolationError::NotIncreasing { index: 1 })
    ));
    let s = RotationSpline::try_new(&[0.0, 1.0], &q).unwrap();
    assert!(matches!(
        s.at(1.5),
        Err(InterpolationError::OutOfRange { .. })
    ));
}

/// Turns of about 2 rad between keyframes as close as 0.04 apart: the natural spline's
/// rates never settle, so building stops after the documented 400 passes with the last
/// change (well above the 1e-10 it needs), while the scipy-compatible build makes its 10
/// plain passes (scipy's limit), unsettled, and still returns a spline through the keyframes.
#[test]
fn violent_motion_is_refused_after_400_passes() {
    let times = [0.0, 0.44, 0.48, 0.86, 0.92, 2.67];
    let steps = [
        [-1.19, -1.13, 1.19],
        [-1.48, 1.02, -0.94],
        [-1.08, -0.74, 1.55],
        [1.44, 1.23, -0.72],
        [-1.42, -1.29, 0.65],
    ];
    let keys = walk(&steps);
    match RotationSpline::try_new(&times, &keys) {
        Err(InterpolationError::NoConvergence { passes, change }) => {
            assert_eq!(passes, 400);
            assert!(change > 1e-8 && change.is_finite(), "{change}");
        }
        other => panic!("{other:?}"),
    }
    let scipy = RotationSpline::try_new_scipy(&times, &keys).unwrap();
    assert_eq!(scipy.passes(), 10);
    for (t, q) in times.iter().zip(&keys) {
        assert!(scipy.at(*t).unwrap().rotation.angle_between(q) < 1e-12);
    }
}

/// Turns of nearly 3 rad between keyframes: the plain fixed point oscillates, so the
/// rates need the damped update for a couple of hundred passes, and must still settle (the
/// stopping rule measures the step actually taken) to a spline through the keyframes with
/// continuous acceleration.
#[test]
fn damped_turns_of_nearly_three_radians_still_build() {
    let times = [0.0, 1.34, 1.82, 3.8];
    let steps = [[2.17, -1.23, 1.49], [-1.92, 1.53, 1.55], [2.73, 0.0, -1.0]];
    let keys = walk(&steps);
    let s = RotationSpline::try_new(&times, &keys).unwrap();
    assert!(s.passes() > 50 && s.passes() < 400, "{}", s.passes());
    for (k, (t, q)) in times.iter().zip(&keys).enumerate() {
        assert!(s.at(*t).unwrap().rotation.angle_between(q) < 1e-12);
        if k > 0 && k + 1 < times.len() {
            let (a, b) = (s.at(t - 1e-9).unwrap(), s.at(t + 1e-9).unwrap());
            let scale = 1.0 + a.angular_acceleration.norm();
            let jump = (a.angular_acceleration - b.angular_acceleration).norm();
            assert!(
                jump < 1e-6 * scale,
                "acceleration jumps by {jump} at keyframe {k}"
            );
        }
    }
}

#[test]
fn scipy_spline_has_chord_rates_at_the_ends_and_continuous_rates() {
    let times = [0.0, 0.7, 1.5, 2.0, 3.1_f64];
    let steps = [
        [0.3, -0.2, 0.5],
        [0.1, 0.4, -0.3],
        [-0.5, 0.2, 0.1],
        [0.2, 0.2, 0.6],
    ];
    let keys = walk(&steps);
    let s = RotationSpline::try_new_scipy(&times, &keys).unwrap();
    // Gentle motion: the rates settle (to 1e-9) within scipy's 10 passes.
    assert!((1..10).contains(&s.passes()), "{}", s.passes());
    // End rates (space frame) are the chord rates R θ/Δ of the end intervals.
    let n = times.len();
    for (i, k) in [(0, 0), (n - 2, n - 1)] {
        let theta = (keys[i].inverse() * keys[i + 1]).log() / (times[i + 1] - times[i]);
        let want = keys[k].rotate(theta);
        let got = s.at(times[k]).unwrap().angular_rate;
        assert!((got - want).norm() < 1e-12, "end {k}: {got:?} vs {want:?}");
    }
    for (t, k) in times.iter().zip(&keys) {
        assert!(s.at(*t).unwrap().rotation.angle_between(k) < 1e-14);
    }
    // The rate, and the acceleration (the interior rates are solved for
    // it, as scipy's are), are continuous across the interior keyframes.
    let h = 1e-9;
    for tk in &times[1..n - 1] {
        let (l, r) = (s.at(tk - h).unwrap(), s.at(tk + h).unwrap());
        assert!((l.angular_rate - r.angular_rate).norm() < 1e-6);
        let scale = 1.0 + l.angular_acceleration.norm();
        assert!(
            (l.angular_acceleration - r.angular_acceleration).norm() < 1e-6 * scale,
            "acceleration jump at {tk}: {:?} {:?}",
            l.angular_acceleration,
            r.angular_acceleration
        );
    }
    // Two keyframes: the constant-rate turn (slerp).
    let two = RotationSpline::try_new_scipy(&times[..2], &keys[..2]).unwrap();
    let mid = two.at(0.35).unwrap().rotation;
    let want = keys[0].slerp(&keys[1], 0.5);
    assert!(mid.angle_between(&want) < 1e-14 && two.passes() == 0);
}

proptest! {
    /// At every keyframe, one-sided differences of the rotation from the
    /// left and from the right give the same angular rate (C¹), and
    /// one-sided differences of the rate the same acceleration (C²), both
    /// equal to the sample reported at the keyframe; the rotation there is
    /// the keyframe. Properties of any C² interpolating spline.
    #[test]
    fn one_sided_differences_agree_at_the_keyframes(gaps in prop::collection::vec(0.3f64..2.0, 2..6), steps in prop::collection::vec(vec_seed(1.0), 6), step in 0.05f64..1.5) {
        let (times, keys) = keyframes::<f64>(&gaps, &steps, step);
        let s = RotationSpline::try_new(&times, &keys).unwrap();
        prop_assert_eq!(s.times(), &times[..]);
        let h = 1e-6;
        for (k, tk) in times.iter().enumerate() {
            let at = s.at(*tk).unwrap();
            prop_assert!(at.rotation.angle_between(&keys[k]) < 1e-12, "keyframe {k}");
            let scale = 1.0 + at.angular_acceleration.norm() + at.angular_rate.norm().powi(2);
            if k > 0 {
                let before = s.at(tk - h).unwrap();
                let rate = (at.rotation * before.rotation.inverse()).log() / h;
                prop_assert!((rate - at.angular_rate).norm() < 1e-5 * scale, "left rate at {k}: {rate:?} vs {:?}", at.angular_rate);
                let acc = (at.angular_rate - before.angular_rate) / h;
                prop_assert!((acc - at.angular_acceleration).norm() < 1e-4 * scale, "left acceleration at {k}");
            }
            if k + 1 < times.len() {
                let after = s.at(tk + h).unwrap();
                let rate = (after.rotation * at.rotation.inverse()).log() / h;
                prop_assert!((rate - at.angular_rate).norm() < 1e-5 * scale, "right rate at {k}: {rate:?} vs {:?}", at.angular_rate);
                let acc = (after.angular_rate - at.angular_rate) / h;
                prop_assert!((acc - at.angular_acceleration).norm() < 1e-4 * scale, "right acceleration at {k}");
            }
        }
        // Outside the keyframes: errors at both ends.
        let (first, last) = (times[0], times[times.len() - 1]);
        prop_assert!(s.at(first - 1e-9).is_err());
        prop_assert!(s.at(last + 1e-9).is_err());
        prop_assert!(s.at(f64::NAN).is_err());
    }
}

/// The scipy-compatible spline against scipy's own values (`data/splines.py` writes
/// `data/splines.txt`): rotation, body-frame rate and acceleration at every keyframe and
/// between them, from gentle turns (settled in a few passes) to fast ones (stopped
/// unsettled after 10), so both the pass limit and the stopping rule show in the values.
#[test]
fn scipy_spline_matches_scipy() {
    let text = include_str!("data/splines.txt");
    let nums = |f: &str| -> Vec<f64> { f.split(' ').map(|x| x.parse().unwrap()).collect() };
    let v3 = |v: &[f64]| Vec3::from_array([v[0], v[1], v[2]]);
    let mut spline = None;
    let (mut cases, mut samples) = (0, 0);
    for line in text.lines() {
        let f: Vec<&str> = line.split('|').collect();
        match f[0] {
            "C" => {
                let times = nums(f[1]);
                let keys: Vec<_> = nums(f[2])
                    .chunks(3)
                    .map(|v| Quaternion::exp(v3(v)))
                    .collect();
                spline = Some(RotationSpline::try_new_scipy(&times, &keys).unwrap());
                cases += 1;
            }
            "E" => {
                let s = spline.as_ref().unwrap();
                let at = s.at(nums(f[1])[0]).unwrap();
                let (want_q, want_w, want_a) = (
                    Quaternion::exp(v3(&nums(f[2]))),
                    v3(&nums(f[3])),
                    v3(&nums(f[4])),
                );
                let inv = at.rotation.inverse();
                let (w, a) = (
                    inv.rotate(at.angular_rate),
                    inv.rotate(at.angular_acceleration),
                );
                let dq = at.rotation.angle_between(&want_q);
                let dw = (w - want_w).norm() / (1.0 + want_w.norm());
                let da = (a - want_a).norm() / (1.0 + want_a.norm());
                // Agreement is about 1e-14; a pass more or fewer moves the rates by up to
                // scipy's 1e-9 stopping tolerance.
                assert!(
                    dq.max(dw).max(da) < 1e-12,
                    "case {cases} at {}: {dq:e} {dw:e} {da:e}",
                    f[1]
                );
                samples += 1;
            }
            _ => panic!("{line}"),
        }
    }
    assert_eq!((cases, samples), (8, 176));
}
